"""Loading a sweep store as one :class:`xarray.Dataset`.

A grid sweep has one dimension per axis (coordinates = the axis values), a list
sweep has a ``task`` dimension with the parameters as coordinates along it.
Every dataset carries

* one variable per task output (float; bools as 0/1; NaN where absent, failed
  or not run yet -- the ``status`` variable tells which);
* ``status`` (``"ok"``, ``"failed"``, ``"pending"`` or ``"damaged"``), ``error``
  (the error text of failed points, where the damage is for damaged ones, else
  ``""``), ``elapsed`` (seconds per point), ``task_id`` and ``elastocap_version`` (the
  version that computed the point: points are never relabelled when a resume runs under
  another version);
* attrs: ``function``, ``kind``, the axes/points and fixed arguments (JSON),
  counts ``n_ok / n_failed / n_pending / n_damaged``, ``damage`` (what was found
  damaged, see :mod:`elastocap.sweep.store`), the store format, ``elastocap_version``
  (the version that created the store) and ``point_versions`` (those that computed its points).

Loading only reads: it never imports or runs anything the store names, and refuses a store
holding a link (:mod:`elastocap.sweep.fs`).

A damaged shard or manifest line never makes points look finished: their points
are ``"damaged"`` (NaN outputs), a warning names the damage, and resuming the
sweep recomputes them.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

from .records import Damage, load_meta, open_dir, read_shard, scan_manifest, spec_of, unpack_shard
from .spec import id_integers
from .tasks import ABSENT_NOTE, TASKS

__all__ = ["load_sweep"]

_BOOKKEEPING = ("status", "error", "elapsed", "elastocap_version")


class _Points:
    """Per-point arrays of a store being loaded, filled shard by shard (a later record of a point wins).

    Shards are placed with array operations (task ids sorted once, looked up by binary search),
    so loading holds arrays of the sweep's size, not a Python object per point.
    """

    def __init__(self, ids: np.ndarray):
        self.n = n = len(ids)
        self._order = np.argsort(ids, kind="stable")
        self._sorted = ids[self._order]
        self.status = np.full(n, "pending", dtype=object)
        self.error = np.full(n, "", dtype=object)
        self.elapsed = np.full(n, np.nan)
        self.version = np.full(n, "", dtype=object)
        self.outs: dict[str, np.ndarray] = {}

    def index(self, ids) -> tuple[np.ndarray, np.ndarray]:
        """Flat indices of the ids (uint64, or hex strings) that belong to the sweep, and which of ``ids`` they are."""
        u = ids if isinstance(ids, np.ndarray) and ids.dtype == np.uint64 else id_integers(list(ids))
        if not self.n or not len(u):
            return np.empty(0, dtype=np.int64), np.zeros(len(u), dtype=bool)
        pos = np.minimum(np.searchsorted(self._sorted, u), self.n - 1)
        valid = self._sorted[pos] == u
        return self._order[pos[valid]], valid

    def _column(self, name: str, strings: bool) -> np.ndarray:
        col = self.outs.get(name)
        if col is None:
            col = np.full(self.n, "", dtype=object) if strings else np.full(self.n, np.nan)
        elif strings and col.dtype != object:  # an output numeric in one shard, a string in another
            nan = np.isnan(col)
            col = col.astype(object)
            col[nan] = ""
        self.outs[name] = col
        return col

    def put(self, shard: dict) -> None:
        idx, valid = self.index(shard["point"])
        self.status[idx] = shard["status"][valid]
        self.error[idx] = shard["error"][valid]
        self.elapsed[idx] = shard["elapsed"][valid]
        self.version[idx] = shard["version"][valid]
        for j, name in enumerate(shard["names"]):
            self._column(name, False)[idx] = shard["values"][valid, j]
        for name, col in shard["strings"].items():
            self._column(name, True)[idx] = np.asarray(col, dtype=object)[valid]

    def damaged(self, rec: dict, d: Damage) -> None:
        idx, _ = self.index(rec["points"])
        self.status[idx] = "damaged"
        self.error[idx] = f"damaged: {d.where}: {d.reason}; resume the sweep to recompute"
        self.elapsed[idx] = np.nan
        self.version[idx] = ""
        for col in self.outs.values():
            col[idx] = "" if col.dtype == object else np.nan


def _read_shards(fs, records: list[dict], points: _Points) -> list[Damage]:
    """Place every record's shard in ``points``; the damage found.

    A record whose shard is missing, has the wrong size or content or cannot be read gives its
    points ``status = "damaged"``.
    """
    damage: list[Damage] = []
    for rec in records:
        data, problem = read_shard(fs, rec)
        if problem is None:
            try:
                shard = unpack_shard(data)
            except Exception as exc:  # noqa: BLE001 - an unreadable shard is damage, not a crash
                problem = f"shard unreadable ({type(exc).__name__})"
            else:
                if not np.array_equal(shard["point"], id_integers(rec["points"])):
                    problem = "shard holds other points than its manifest line"
        if problem is not None:
            d = Damage(rec["shard"], problem, tuple(rec["points"]))
            damage.append(d)
            points.damaged(rec, d)
            continue
        points.put(shard)
    return damage


def _coords(spec) -> tuple[tuple, dict]:
    """Dimensions and coordinates: the grid's axes, or a ``task`` index with the points' parameters."""
    if spec.kind == "grid":
        return tuple(spec.axes), {name: np.asarray(vals) for name, vals in spec.axes.items()}
    coords = {"task": np.arange(len(spec.points))}
    names = []
    for p in spec.points:
        names += [k for k in p if k not in names]
    for name in names:  # a parameter missing from a point is NaN (numbers) or "" (strings)
        vals = [p.get(name) for p in spec.points]
        if all(v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)) for v in vals):
            coords[name] = ("task", np.asarray([np.nan if v is None else v for v in vals], dtype=float))
        else:
            coords[name] = ("task", np.asarray(["" if v is None else str(v) for v in vals], dtype=object))
    return ("task",), coords


def load_sweep(path):
    """Load the sweep store at ``path`` as an :class:`xarray.Dataset` (see module docstring).

    Points not finished yet have ``status="pending"``; a partially run sweep
    therefore loads too.  Points whose records are damaged have ``status="damaged"``
    and a ``UserWarning`` names the damage.

    Raises
    ------
    ValueError
        ``path`` is not a sweep store; :class:`~elastocap.sweep.store.DamagedStoreError`
        if its ``sweep.json`` is damaged.
    """
    import xarray as xr

    path = Path(path)
    with open_dir(path) as fs:
        meta = load_meta(fs)
        spec = spec_of(fs, meta)
        pairs, _, damage = scan_manifest(fs)
        points = _Points(spec.id_array())
        damage += _read_shards(fs, [rec for rec, _ in pairs], points)
    status, error, elapsed, version, outs = points.status, points.error, points.elapsed, points.version, points.outs
    out_names = [k for k, v in outs.items() if v.dtype != object] + [k for k, v in outs.items() if v.dtype == object]

    shape = spec.shape
    dims, coords = _coords(spec)

    def var(arr, attrs=None):
        return (dims, arr.reshape(shape), attrs or {})

    task = TASKS.get(spec.function)  # looked up only: loading never imports what a store names
    described = task.outputs if task is not None else {}
    data = {}
    for k in out_names:
        name = k if k not in coords and k not in _BOOKKEEPING and k != "task_id" else f"out_{k}"
        data[name] = var(outs[k], {"description": described.get(k, "")})
    data["status"] = var(
        status,
        {
            "description": "ok, failed (see error), pending (not run yet) or "
            "damaged (its record is damaged; resume to recompute)"
        },
    )
    data["error"] = var(error, {"description": "error text of a failed point"})
    data["elapsed"] = var(elapsed, {"description": "wall time of the point on its worker", "units": "s"})
    data["task_id"] = var(np.asarray(spec.ids(), dtype=object), {"description": "deterministic id of the point"})
    data["elastocap_version"] = var(
        version, {"description": "elastocap version that computed the point ('' if pending, damaged or not recorded)"}
    )

    counts = {s: int(np.sum(status == s)) for s in ("ok", "failed", "pending", "damaged")}
    if damage:
        warnings.warn(
            f"sweep store {str(path)!r} is damaged ({'; '.join(map(str, damage))}): "
            f"{counts['damaged']} point(s) marked 'damaged'; resume the sweep to recompute them.",
            stacklevel=2,
        )
    attrs = {
        "function": spec.function,
        "kind": spec.kind,
        "fixed": json.dumps(spec.fixed),
        "parameters": json.dumps(meta["spec"].get("axes") or meta["spec"].get("points")),
        "n_ok": counts["ok"],
        "n_failed": counts["failed"],
        "n_pending": counts["pending"],
        "n_damaged": counts["damaged"],
        "damage": "; ".join(map(str, damage)),
        "store_format": meta["format"],
        "elastocap_version": meta.get("elastocap_version", ""),
        "point_versions": ", ".join(sorted({v for v in version if v})),
        "created": meta.get("created", ""),
        "nan_means": "absent (e.g. fewer equilibria than the branch index), failed or pending; "
        f"see status. {ABSENT_NOTE}",
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)
