"""What runs on a sweep's worker: one batch of points through the task function.

A point whose function raises is a row with status ``"failed"`` and the error text (the
last :data:`MAX_ERROR_CHARS` characters); the other points of the batch go on.  Every row
records the elastocap version of the worker that computed it.
"""

from __future__ import annotations

import math
import time
import traceback

import numpy as np

from .records import columns_of_rows, concat_columns
from .tasks import resolve

__all__ = ["run_batch", "run_chunk", "error_text", "worker_version", "MAX_ERROR_CHARS"]

#: longest error text kept per point (the traceback's last lines)
MAX_ERROR_CHARS = 2000


def error_text(exc: BaseException) -> str:
    text = "".join(traceback.format_exception_only(type(exc), exc)).strip()
    return text[-MAX_ERROR_CHARS:]


def worker_version() -> str:
    from .._version import __version__

    return __version__


def run_batch(target, points: list, fixed: dict) -> list[dict]:
    """Evaluate ``target(**point, **fixed)`` for each ``(id, point)``; runs on a worker.

    Returns rows ``{id, status, error, elapsed, outputs, version}``; exceptions
    of single points become ``status="failed"`` rows.
    """
    func = resolve(target)
    version = worker_version()
    rows = []
    for pid, params in points:
        t0 = time.perf_counter()
        try:
            out = func(**params, **fixed)
            if not isinstance(out, dict):
                raise TypeError(f"sweep task returned {type(out).__name__}, expected a dict of scalars")
            status, error = "ok", ""
        except Exception as exc:  # noqa: BLE001 - recorded, the sweep goes on
            out, status, error = {}, "failed", error_text(exc)
        rows.append(
            {
                "id": pid,
                "status": status,
                "error": error,
                "elapsed": time.perf_counter() - t0,
                "outputs": out,
                "version": version,
            }
        )
    return rows


def _batched_call(func, columns: dict, fixed: dict, n: int) -> dict:
    """One call of a batched task: arrays in, arrays of the batch's length out (or it raises)."""
    out = func(**columns, **fixed)
    if not isinstance(out, dict):
        raise TypeError(f"batched sweep task returned {type(out).__name__}, expected a dict of arrays")
    arrays = {}
    for k, v in out.items():
        v = np.asarray(v)
        if v.shape != (n,):
            raise ValueError(f"batched sweep task output `{k}` has shape {v.shape}, expected ({n},)")
        arrays[k] = v.astype(object) if v.dtype.kind in "USO" else v.astype(float)
    return arrays


def run_chunk(target, batch, fixed: dict, batched: bool = False) -> dict:
    """Evaluate a batch on a worker and return it as columns (:func:`~elastocap.sweep.records.columns_of_rows`).

    For a task called point by point, ``batch`` is a list of ``(id, params)`` pairs
    (:func:`run_batch`).  For a ``batched`` task it is ``(ids, columns)``: the uint64 task ids
    and each point parameter as an array over the batch; the target is called once with those
    arrays (and the fixed arguments) and returns a dict of arrays of the batch's length, where
    an optional ``"error"`` array of strings marks failed points (``""``: ok).  If that call
    raises, every point is tried alone (arrays of length 1), so that a bad point fails alone.
    """
    if not batched:
        return columns_of_rows(run_batch(target, batch, fixed))
    func = resolve(target)
    ids, columns = batch
    n = len(ids)
    t0 = time.perf_counter()
    try:
        out = _batched_call(func, columns, fixed, n)
    except Exception as exc:  # noqa: BLE001 - isolate the failing points
        if n > 1:
            return concat_columns(
                [
                    run_chunk(func, (ids[i : i + 1], {k: v[i : i + 1] for k, v in columns.items()}), fixed, True)
                    for i in range(n)
                ]
            )
        out, errors = {}, [error_text(exc)]
    else:
        errors = out.pop("error", None)
        errors = [""] * n if errors is None else ["" if e in ("", None) else str(e)[-MAX_ERROR_CHARS:] for e in errors]
    failed = np.array([bool(e) for e in errors])
    for v in out.values():  # a failed point has no outputs
        v[failed] = "" if v.dtype == object else math.nan
    return {
        "id": np.asarray(ids, dtype=np.uint64),
        "status": ["failed" if f else "ok" for f in failed],
        "error": errors,
        "elapsed": np.full(n, (time.perf_counter() - t0) / n),
        "version": [worker_version()] * n,
        "outputs": out,
    }
