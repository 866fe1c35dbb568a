"""The on-disk sweep store: one NetCDF shard per finished batch plus a manifest.

Layout of a store directory::

    sweep.json        the SweepSpec (task name, axes or points, fixed arguments)
    manifest.jsonl    append-only; one JSON line per finished batch
    shards/<id>.nc    one small NetCDF file per finished batch: ``status, error, elapsed``
                      (point), numeric outputs packed in ``values`` (point, output) and
                      string outputs as ``str_<name>`` (point)
    .lock             held (flock) by the process running the sweep

Crash safety: a shard is written to a temporary name, fsync'ed and renamed into
place; only then is its manifest line appended, flushed and fsync'ed.  A process
killed at any moment therefore leaves either a complete manifest line naming a
complete shard, or a shard that no line names (ignored, and removed on resume),
or a torn last line (ignored, and truncated on resume).  Only the driver process
writes; workers never touch the store, so a remote cluster needs no shared disk.
"""

from __future__ import annotations

import fcntl
import json
import math
import os
import time
from pathlib import Path

import numpy as np

from .spec import SweepSpec

__all__ = ["SweepStore", "STORE_FORMAT"]

STORE_FORMAT = "elastocap-sweep/1"
SPEC_FILE = "sweep.json"
MANIFEST_FILE = "manifest.jsonl"
SHARD_DIR = "shards"
LOCK_FILE = ".lock"


def _netcdf_engine() -> str:
    """netCDF4 if installed, else h5netcdf (which needs h5py); found without importing either."""
    import importlib.util

    return "netcdf4" if importlib.util.find_spec("netCDF4") is not None else "h5netcdf"


#: xarray engine used to write and read shards
NETCDF_ENGINE = _netcdf_engine()


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _write_atomic(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".tmp-{path.name}-{os.getpid()}")
    with open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)


def read_manifest(path) -> tuple[list[dict], int]:
    """Complete manifest records and the byte length of the valid prefix.

    A torn last line (no newline, or not valid JSON) is left out.
    """
    file = Path(path) / MANIFEST_FILE
    if not file.exists():
        return [], 0
    raw = file.read_bytes()
    records, good = [], 0
    for line in raw.splitlines(keepends=True):
        if not line.endswith(b"\n"):
            break
        try:
            records.append(json.loads(line))
        except ValueError:
            break
        good += len(line)
    return records, good


class SweepStore:
    """A sweep directory opened for writing by one process (see module docstring).

    Use :meth:`create` or :meth:`open`; close with :meth:`close` (or ``with``).
    """

    def __init__(self, path, spec: SweepSpec, lock_fd: int):
        self.path = Path(path)
        self.spec = spec
        self._lock_fd = lock_fd
        self.records, _ = read_manifest(self.path)

    # ------------------------------------------------------------ opening
    @staticmethod
    def _lock(path: Path) -> int:
        fd = os.open(path / LOCK_FILE, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise ValueError(f"sweep store {str(path)!r} is in use by another running sweep.") from None
        return fd

    @classmethod
    def create(cls, path, spec: SweepSpec) -> SweepStore:
        """Create a new store at ``path`` (which must not hold a sweep yet)."""
        path = Path(path)
        if (path / SPEC_FILE).exists():
            raise ValueError(f"`store` {str(path)!r} already holds a sweep; pass resume=True (--resume) "
                             "to continue it or choose a new path.")
        if path.exists() and not path.is_dir():
            raise ValueError(f"`store` {str(path)!r} exists and is not a directory.")
        (path / SHARD_DIR).mkdir(parents=True, exist_ok=True)
        fd = cls._lock(path)
        from .._version import __version__

        meta = {"format": STORE_FORMAT, "elastocap_version": __version__,
                "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "spec": spec.to_json()}
        _write_atomic(path / SPEC_FILE, json.dumps(meta, indent=1).encode())
        return cls(path, spec, fd)

    @classmethod
    def open(cls, path, spec: SweepSpec | None = None) -> SweepStore:
        """Open an existing store to resume it, repairing what a kill left behind.

        If ``spec`` is given it must equal the stored one.
        """
        path = Path(path)
        stored = load_spec(path)
        if spec is not None and spec.to_json() != stored.to_json():
            raise ValueError(f"the sweep asked for differs from the one stored in {str(path)!r} "
                             f"(stored: function {stored.function!r}, {stored.kind} of shape {stored.shape}); "
                             "resume without function/parameters or use a new store.")
        fd = cls._lock(path)
        store = cls(path, stored, fd)
        store._repair()
        return store

    def _repair(self) -> None:
        """Truncate a torn manifest line; delete unlisted shards and temporary files."""
        file = self.path / MANIFEST_FILE
        if file.exists():
            _, good = read_manifest(self.path)
            if good != file.stat().st_size:
                with open(file, "r+b") as fh:
                    fh.truncate(good)
                    fh.flush()
                    os.fsync(fh.fileno())
        listed = {r["shard"] for r in self.records}
        shard_dir = self.path / SHARD_DIR
        shard_dir.mkdir(exist_ok=True)
        for f in shard_dir.iterdir():
            if f"{SHARD_DIR}/{f.name}" not in listed:
                f.unlink()

    def close(self) -> None:
        """Release the lock."""
        if self._lock_fd is not None:
            os.close(self._lock_fd)
            self._lock_fd = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ------------------------------------------------------------ state
    def finished(self) -> dict[str, str]:
        """Map of task id -> ``"ok"`` / ``"failed"`` for every recorded point (last record wins)."""
        done = {}
        for rec in self.records:
            for pid, st in zip(rec["points"], rec["status"]):
                done[pid] = st
        return done

    # ------------------------------------------------------------ writing
    def write_batch(self, batch_id: str, rows: list[dict], batches: list[str] | None = None) -> dict:
        """Write finished points as one shard, then its manifest line (both fsync'ed).

        ``rows`` are dicts with keys ``id, status, error, elapsed, outputs``.
        ``batch_id`` names the shard; when several dask tasks finished together
        (a group commit, one shard and one fsync'ed line for all), ``batches``
        lists their ids.  Returns the manifest record.
        """
        import xarray as xr

        n = len(rows)
        data = {
            "status": ("point", np.array([r["status"] for r in rows], dtype=object)),
            "error": ("point", np.array([r["error"] or "" for r in rows], dtype=object)),
            "elapsed": ("point", np.array([r["elapsed"] for r in rows], dtype=float)),
        }
        keys = []
        for r in rows:
            for k in r["outputs"]:
                if k not in keys:
                    keys.append(k)
        # numbers packed in one (point, output) array: one variable per shard, not one per output
        numeric, strings = [], []
        for k in keys:
            vals = [r["outputs"].get(k) for r in rows]
            (strings if any(isinstance(v, str) for v in vals) else numeric).append(k)
        values = np.full((n, len(numeric)), math.nan)
        for i, r in enumerate(rows):
            for j, k in enumerate(numeric):
                v = r["outputs"].get(k)
                if v is not None:
                    values[i, j] = float(v)
        data["values"] = (("point", "output"), values)
        for k in strings:
            data[f"str_{k}"] = ("point", np.array(["" if r["outputs"].get(k) is None
                                                   else str(r["outputs"][k]) for r in rows], dtype=object))
        coords = {"point": np.array([r["id"] for r in rows], dtype=object),
                  "output": np.array(numeric, dtype=object)}
        ds = xr.Dataset(data, coords=coords)
        ds.attrs["batch"] = batch_id
        rel = f"{SHARD_DIR}/{batch_id}.nc"
        final = self.path / rel
        tmp = final.with_name(f".tmp-{batch_id}-{os.getpid()}.nc")
        ds.to_netcdf(tmp, engine=NETCDF_ENGINE)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, final)
        _fsync_dir(final.parent)
        rec = {"batch": batch_id, "batches": batches or [batch_id], "shard": rel, "points": [r["id"] for r in rows],
               "status": [r["status"] for r in rows],
               "n_failed": sum(r["status"] != "ok" for r in rows), "n": n,
               "finished": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
        line = (json.dumps(rec, separators=(",", ":")) + "\n").encode()
        with open(self.path / MANIFEST_FILE, "ab") as fh:
            fh.write(line)
            fh.flush()
            os.fsync(fh.fileno())
        self.records.append(rec)
        return rec


def load_spec(path) -> SweepSpec:
    """The :class:`SweepSpec` stored at ``path``."""
    return SweepSpec.from_json(load_meta(path)["spec"])


def load_meta(path) -> dict:
    """The parsed ``sweep.json`` of the store at ``path``."""
    file = Path(path) / SPEC_FILE
    if not file.exists():
        raise ValueError(f"{str(path)!r} is not a sweep store (no {SPEC_FILE}).")
    meta = json.loads(file.read_text())
    if meta.get("format") != STORE_FORMAT:
        raise ValueError(f"{str(path)!r} has store format {meta.get('format')!r}, expected {STORE_FORMAT!r}.")
    return meta
