"""Running a sweep on dask.distributed: local worker processes or a remote cluster.

The driver (this process) splits the points that are not yet in the store into
batches, submits one dask task per batch and records each batch in the store
as soon as it completes (:func:`dask.distributed.as_completed`); batches that
finish while the previous shard is being written are committed together as one
shard, so that the store's fsyncs never throttle the workers.  The code path
is the same for a :class:`~dask.distributed.LocalCluster` started here
(``processes=True, threads_per_worker=1``) and for an existing scheduler given
as ``scheduler="tcp://HOST:PORT"``; only the client differs.

A point whose function raises is recorded with status ``"failed"`` and the
error text; the other points of its batch and the sweep go on.  A batch lost
as a whole (a worker died, say) records all its points as failed.
"""

from __future__ import annotations

import hashlib
import logging
import os
import sys
import time
import traceback
from dataclasses import asdict, dataclass
from pathlib import Path

from .spec import SweepSpec
from .store import SweepStore
from .tasks import get_task, resolve

__all__ = ["run_sweep", "SweepReport", "run_batch"]

#: schemes accepted in ``scheduler`` addresses
SCHEDULER_SCHEMES = ("tcp://", "tls://", "ucx://", "inproc://")
#: seconds to wait for a connection to a ``scheduler`` address
SCHEDULER_TIMEOUT = 10
#: longest error text kept per point (the traceback's last lines)
MAX_ERROR_CHARS = 2000
#: dask log level while a local cluster runs (its INFO lines would drown the progress bar)
CLUSTER_LOG_LEVEL = logging.ERROR
#: scheduler settings of the local cluster: no tasks queued on a busy worker, so that a
#: worker that dies (segfault, out of memory) takes only its running batch with it
LOCAL_SCHEDULER_CONFIG = {"distributed.scheduler.worker-saturation": 1.0}


@dataclass(frozen=True)
class SweepReport:
    """Summary of one :func:`run_sweep` call.

    ``n_run`` points were computed in this call (``n_failed`` of them raised),
    ``n_skipped`` were already in the store, ``n_pending`` remain (non-zero
    only after an interruption).  ``rate`` is ``n_run / elapsed`` in tasks/s,
    ``elapsed`` excludes cluster start-up (``startup``).
    """

    store: str
    function: str
    n_total: int
    n_run: int
    n_failed: int
    n_skipped: int
    n_pending: int
    n_batches: int
    workers: int
    scheduler: str
    elapsed: float
    startup: float
    rate: float

    def to_dict(self) -> dict:
        return asdict(self)


def _error_text(exc: BaseException) -> str:
    text = "".join(traceback.format_exception_only(type(exc), exc)).strip()
    return text[-MAX_ERROR_CHARS:]


def run_batch(target, points: list, fixed: dict) -> list[dict]:
    """Evaluate ``target(**point, **fixed)`` for each ``(id, point)``; runs on a worker.

    Returns rows ``{id, status, error, elapsed, outputs}``; exceptions
    of single points become ``status="failed"`` rows.
    """
    func = resolve(target)
    rows = []
    for pid, params in points:
        t0 = time.perf_counter()
        try:
            out = func(**params, **fixed)
            if not isinstance(out, dict):
                raise TypeError(f"sweep task returned {type(out).__name__}, expected a dict of scalars")
            status, error = "ok", ""
        except Exception as exc:  # noqa: BLE001 - recorded, the sweep goes on
            out, status, error = {}, "failed", _error_text(exc)
        rows.append({"id": pid, "status": status, "error": error,
                     "elapsed": time.perf_counter() - t0, "outputs": out})
    return rows


def _batch_id(ids: list[str]) -> str:
    return hashlib.sha1(",".join(ids).encode()).hexdigest()[:16]


def _batches(pending: list, size: int) -> list[tuple[str, list]]:
    out = []
    for i in range(0, len(pending), size):
        chunk = pending[i:i + size]
        out.append((_batch_id([pid for pid, _ in chunk]), chunk))
    return out


def _check_scheduler(scheduler) -> str:
    if not isinstance(scheduler, str) or not scheduler.startswith(SCHEDULER_SCHEMES):
        raise ValueError(f"`scheduler` must be an address like tcp://HOST:PORT, got {scheduler!r}.")
    return scheduler


def _progress_bar(total: int, initial: int, enabled):
    if enabled is None:
        enabled = sys.stderr.isatty()
    from tqdm.auto import tqdm

    return tqdm(total=total, initial=initial, disable=not enabled, file=sys.stderr,
                unit="task", desc="sweep")


def run_sweep(function: str | None = None, *, grid: dict | None = None, points: list | None = None,
              store, fixed: dict | None = None, workers: int | None = None,
              scheduler: str | None = None, resume: bool = False, retry_failed: bool = False,
              batch_size: int | None = None, progress: bool | None = None) -> SweepReport:
    """Run ``function`` over a grid or list of points, recording results in ``store``.

    Parameters
    ----------
    function : str
        Registered task name (``"equilibria"``, ``"simulate"``, ``"selftest"``,
        ... see :data:`elastocap.sweep.tasks.TASKS`) or ``"module:function"``.
        May be omitted with ``resume=True`` (the stored sweep is continued).
    grid : dict of str to list, optional
        Axes of a cartesian-product sweep, e.g. ``{"gamma": np.logspace(0, 4, 50),
        "hinf": np.linspace(1, 20, 40)}`` (the Gamma-H_inf plane of ``eq:DimlessVars``).
    points : list of dict, optional
        Explicit parameter points instead of a grid.
    store : path
        Store directory (see :mod:`elastocap.sweep.store`).
    fixed : dict, optional
        Extra keyword arguments for every call (e.g. ``{"t_end": 1e3}``).
    workers : int, optional
        Local worker processes (default: the number of CPUs).  Not allowed with ``scheduler``.
    scheduler : str, optional
        Address of a running dask scheduler, ``"tcp://HOST:PORT"``; workers need
        elastocap installed, but no access to ``store``.
    resume : bool
        Continue the sweep already in ``store``; nothing that finished is recomputed.
    retry_failed : bool
        With ``resume``, also rerun the points recorded as failed.
    batch_size : int, optional
        Points per dask task (default: the task's, e.g. 200 for ``equilibria``).
    progress : bool, optional
        tqdm bar on stderr with done / failed / remaining and ETA (default: if stderr is a TTY).

    Returns
    -------
    SweepReport

    Notes
    -----
    ``resume=True`` on a path without a sweep simply starts it.  Local workers
    are spawned processes: a script calling :func:`run_sweep` needs the usual
    ``if __name__ == "__main__":`` guard (as for :mod:`multiprocessing`), and
    a task given as a function defined in such a script reaches the workers by
    pickling.  A worker that dies (segfault, out of memory) loses its running
    batch: after dask's ``distributed.scheduler.allowed-failures`` retries its
    points are recorded as failed with ``"batch lost: ..."``; rerun them with
    ``resume=True, retry_failed=True, batch_size=1`` to isolate the culprit.
    """
    if not resume and function is None:
        raise ValueError("`function` is required unless resume=True.")
    spec = None
    if function is not None:
        spec = SweepSpec(function, axes=grid, points=points, fixed=fixed or {})
    elif grid is not None or points is not None:
        raise ValueError("`grid`/`points` need a `function`.")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ValueError(f"`workers` must be a positive integer, got {workers!r}.")
    if scheduler is not None:
        _check_scheduler(scheduler)
        if workers is not None:
            raise ValueError("give either `workers` (local cluster) or `scheduler`, not both.")
    if batch_size is not None and (isinstance(batch_size, bool) or not isinstance(batch_size, int)
                                   or batch_size < 1):
        raise ValueError(f"`batch_size` must be a positive integer, got {batch_size!r}.")

    path = Path(store)
    if resume and (path / "sweep.json").exists():
        st = SweepStore.open(path, spec)
    elif resume and spec is None:
        raise ValueError(f"`store` {str(path)!r} holds no sweep to resume.")
    else:
        st = SweepStore.create(path, spec)
    with st:
        return _execute(st, workers, scheduler, retry_failed, batch_size, progress)


def _execute(st: SweepStore, workers, scheduler, retry_failed, batch_size, progress) -> SweepReport:
    spec = st.spec
    task = get_task(spec.function)
    target = task.target
    finished = st.finished()
    pending, skipped = [], 0
    for pid, params in zip(spec.ids(), spec.iter_points()):
        status = finished.get(pid)
        if status == "ok" or (status is not None and not retry_failed):
            skipped += 1
        else:
            pending.append((pid, params))
    batches = _batches(pending, batch_size or task.batch_size)
    n_total = skipped + len(pending)

    if not batches:  # nothing left to do: no cluster needed
        return SweepReport(store=str(st.path), function=spec.function, n_total=n_total, n_run=0, n_failed=0,
                           n_skipped=skipped, n_pending=0, n_batches=0, workers=0,
                           scheduler=scheduler or "local", elapsed=0.0, startup=0.0, rate=float("nan"))

    from dask.distributed import Client, LocalCluster, as_completed

    t_start = time.perf_counter()
    cluster = None
    n_run = n_failed = 0
    bar = None
    try:
        if scheduler is None:
            n_workers = workers or os.cpu_count() or 1
            import dask

            with dask.config.set(LOCAL_SCHEDULER_CONFIG):
                cluster = LocalCluster(n_workers=n_workers, processes=True, threads_per_worker=1,
                                       dashboard_address=":0", silence_logs=CLUSTER_LOG_LEVEL)
            client = Client(cluster, set_as_default=False)
        else:
            try:
                client = Client(scheduler, set_as_default=False, timeout=SCHEDULER_TIMEOUT)
            except (OSError, TimeoutError) as exc:
                raise ValueError(f"`scheduler` {scheduler} is not reachable: {exc}") from exc
        with client:
            n_workers_seen = len(client.nthreads())
            startup = time.perf_counter() - t_start
            t0 = time.perf_counter()
            bar = _progress_bar(n_total, skipped, progress)
            failed_before = sum(1 for s in st.finished().values() if s != "ok") if not retry_failed else 0
            bar.set_postfix(done=skipped - failed_before, failed=failed_before, remaining=len(pending))
            futures, batch_of = [], {}
            for bid, chunk in batches:
                fut = client.submit(run_batch, target, chunk, spec.fixed, key=f"elastocap-sweep-{bid}",
                                    pure=False)
                futures.append(fut)
                batch_of[fut.key] = (bid, chunk)
            # group commit: whatever finished while the last shard was written goes into one shard
            done = as_completed(futures, loop=client.loop, with_results=True, raise_errors=False)
            for group in done.batches():
                bids, rows = [], []
                for fut, res in group:
                    bid, chunk = batch_of[fut.key]
                    bids.append(bid)
                    if fut.status == "error":  # the batch is lost, its points are recorded as failed
                        exc = res[1] if isinstance(res, tuple) else res
                        err = f"batch lost: {_error_text(exc)}"
                        rows += [{"id": pid, "status": "failed", "error": err, "elapsed": float("nan"),
                                  "outputs": {}} for pid, _ in chunk]
                    else:
                        rows += res
                    fut.release()
                st.write_batch(bids[0] if len(bids) == 1 else _batch_id(bids), rows, bids)
                n_run += len(rows)
                n_failed += sum(r["status"] != "ok" for r in rows)
                # the counts first, then the update that redraws the bar with them
                bar.set_postfix(done=skipped + n_run - n_failed - failed_before,
                                failed=failed_before + n_failed, remaining=n_total - skipped - n_run,
                                refresh=False)
                bar.update(len(rows))
            elapsed = time.perf_counter() - t0
    finally:
        if bar is not None:
            bar.close()
        if cluster is not None:
            cluster.close()
    return SweepReport(store=str(st.path), function=spec.function, n_total=n_total, n_run=n_run,
                       n_failed=n_failed, n_skipped=skipped, n_pending=n_total - skipped - n_run,
                       n_batches=len(batches), workers=n_workers_seen,
                       scheduler=scheduler or "local", elapsed=elapsed, startup=startup,
                       rate=n_run / elapsed if elapsed > 0 else float("nan"))

