"""Loading a sweep store as one :class:`xarray.Dataset`.

A grid sweep has one dimension per axis (coordinates = the axis values), a list
sweep has a ``task`` dimension with the parameters as coordinates along it.
Every dataset carries

* one variable per task output (float; bools as 0/1; NaN where absent, failed
  or not run yet -- the ``status`` variable tells which);
* ``status`` (``"ok"``, ``"failed"``, ``"pending"`` or ``"damaged"``), ``error``
  (the error text of failed points, where the damage is for damaged ones, else
  ``""``), ``elapsed`` (seconds per point) and ``task_id``;
* attrs: ``function``, ``kind``, the axes/points and fixed arguments (JSON),
  counts ``n_ok / n_failed / n_pending / n_damaged``, ``damage`` (what was found
  damaged, see :mod:`elastocap.sweep.store`), store format and versions.

A damaged shard or manifest line never makes points look finished: their points
are ``"damaged"`` (NaN outputs), a warning names the damage, and resuming the
sweep recomputes them.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

from .store import NETCDF_ENGINE, Damage, scan_manifest, load_meta, load_spec, shard_problem
from .tasks import ABSENT_NOTE, get_task

__all__ = ["load_sweep"]

_BOOKKEEPING = ("status", "error", "elapsed")


def _read_shards(path: Path, records: list[dict]) -> tuple[dict[str, dict], list[str], list[str], list[Damage]]:
    """Row per task id (the last record of an id wins), numeric and string output names, damage.

    A record whose shard is missing, has the wrong size or cannot be read gives its
    points ``status = "damaged"`` rows.
    """
    import xarray as xr

    rows: dict[str, dict] = {}
    numeric: list[str] = []
    strings: list[str] = []
    damage: list[Damage] = []
    for rec in records:
        problem = shard_problem(path, rec)
        if problem is None:
            try:
                with xr.open_dataset(path / rec["shard"], engine=NETCDF_ENGINE) as ds:
                    ds = ds.load()
                ids = [str(p) for p in ds["point"].values]
                names = [str(o) for o in ds["output"].values] if "output" in ds.coords else []
                status, error, elapsed = ds["status"].values, ds["error"].values, ds["elapsed"].values
                values = ds["values"].values if "values" in ds else np.empty((len(ids), 0))
                str_cols = {name[4:]: ds[name].values for name in ds.data_vars if name.startswith("str_")}
            except Exception as exc:  # noqa: BLE001 - an unreadable shard is damage, not a crash
                problem = f"shard unreadable ({type(exc).__name__})"
        if problem is not None:
            d = Damage(rec["shard"], problem, tuple(rec["points"]))
            damage.append(d)
            for pid in rec["points"]:
                rows[pid] = {"status": "damaged", "error": f"damaged: {d.where}: {d.reason}; resume the sweep "
                             "to recompute", "elapsed": float("nan"), "outputs": {}}
            continue
        numeric += [k for k in names if k not in numeric]
        strings += [k for k in str_cols if k not in strings]
        for i, pid in enumerate(ids):
            out = dict(zip(names, values[i]))
            out |= {k: str(col[i]) for k, col in str_cols.items()}
            rows[pid] = {"status": str(status[i]), "error": str(error[i]), "elapsed": float(elapsed[i]),
                         "outputs": out}
    return rows, numeric, strings, damage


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
    meta = load_meta(path)
    spec = load_spec(path, meta)
    pairs, _, damage = scan_manifest(path)
    rows, numeric, strings, shard_damage = _read_shards(path, [rec for rec, _ in pairs])
    damage += shard_damage
    ids = spec.ids()
    n = len(ids)
    out_names = numeric + [k for k in strings if k not in numeric]

    status = np.full(n, "pending", dtype=object)
    error = np.full(n, "", dtype=object)
    elapsed = np.full(n, np.nan)
    outs = {k: (np.full(n, "", dtype=object) if k in strings else np.full(n, np.nan)) for k in out_names}
    for i, pid in enumerate(ids):
        row = rows.get(pid)
        if row is None:
            continue
        status[i], error[i], elapsed[i] = row["status"], row["error"], row["elapsed"]
        for k, v in row["outputs"].items():
            outs[k][i] = v

    shape = spec.shape
    if spec.kind == "grid":
        dims = tuple(spec.axes)
        coords = {name: np.asarray(vals) for name, vals in spec.axes.items()}
    else:
        dims = ("task",)
        coords = {"task": np.arange(n)}
        names = []
        for p in spec.points:
            names += [k for k in p if k not in names]
        for name in names:  # a parameter missing from a point is NaN (numbers) or "" (strings)
            vals = [p.get(name) for p in spec.points]
            if all(v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)) for v in vals):
                coords[name] = ("task", np.asarray([np.nan if v is None else v for v in vals], dtype=float))
            else:
                coords[name] = ("task", np.asarray(["" if v is None else str(v) for v in vals], dtype=object))

    def var(arr, attrs=None):
        return (dims, arr.reshape(shape), attrs or {})

    try:
        described = get_task(spec.function).outputs
    except ValueError:  # a task registered at run time in another process
        described = {}
    data = {}
    for k in out_names:
        name = k if k not in coords and k not in _BOOKKEEPING and k != "task_id" else f"out_{k}"
        data[name] = var(outs[k], {"description": described.get(k, "")})
    data["status"] = var(status, {"description": "ok, failed (see error), pending (not run yet) or "
                                            "damaged (its record is damaged; resume to recompute)"})
    data["error"] = var(error, {"description": "error text of a failed point"})
    data["elapsed"] = var(elapsed, {"description": "wall time of the point on its worker", "units": "s"})
    data["task_id"] = var(np.asarray(ids, dtype=object), {"description": "deterministic id of the point"})

    counts = {s: int(np.sum(status == s)) for s in ("ok", "failed", "pending", "damaged")}
    if damage:
        warnings.warn(f"sweep store {str(path)!r} is damaged ({'; '.join(map(str, damage))}): "
                      f"{counts['damaged']} point(s) marked 'damaged'; resume the sweep to recompute them.",
                      stacklevel=2)
    attrs = {
        "function": spec.function,
        "kind": spec.kind,
        "fixed": json.dumps(spec.fixed),
        "parameters": json.dumps(meta["spec"].get("axes") or meta["spec"].get("points")),
        "n_ok": counts["ok"], "n_failed": counts["failed"], "n_pending": counts["pending"],
        "n_damaged": counts["damaged"], "damage": "; ".join(map(str, damage)),
        "store_format": meta["format"], "elastocap_version": meta.get("elastocap_version", ""),
        "created": meta.get("created", ""),
        "nan_means": "absent (e.g. fewer equilibria than the branch index), failed or pending; "
                     f"see status. {ABSENT_NOTE}",
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)
