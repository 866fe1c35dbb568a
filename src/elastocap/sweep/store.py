"""The on-disk sweep store: one NetCDF shard per finished batch plus a manifest.

Layout of a store directory::

    sweep.json        the SweepSpec (task name, axes or points, fixed arguments)
    manifest.jsonl    append-only; one JSON line per finished batch
    shards/<id>.nc    one small NetCDF file per finished batch: ``status, error, elapsed``
                      (point), numeric outputs packed in ``values`` (point, output) and
                      string outputs as ``str_<name>`` (point)
    .lock             held (flock) by the process running the sweep

Crash safety: a shard is written to a temporary name, fsync'ed and renamed into
place (:func:`elastocap.safe_write.atomic_path`, which every file of the store goes
through); only then is its manifest line, which records the shard's size and SHA-256, appended,
flushed and fsync'ed.  A process killed at any moment therefore leaves either a
complete manifest line naming a complete shard, or a shard that no line names
(ignored, and removed on resume), or a torn last line (ignored, and truncated on
resume).  Only the driver process writes; workers never touch the store, so a
remote cluster needs no shared disk.

Damage that no kill can cause -- a shard truncated, altered or missing, a manifest
line in the middle that is not a record, a ``sweep.json`` that is not JSON, has no
``spec`` or a ``spec`` that does not match its recorded SHA-256 -- is detected, never taken for finished work: :func:`scan_store` lists
it, :func:`~elastocap.sweep.load.load_sweep` marks the affected points
``"damaged"`` and resuming recomputes them (the damaged shards are moved to
``damaged/``, the manifest is rewritten without the damaged lines).
"""

from __future__ import annotations

import fcntl
import json
import math
import os
import shutil
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..safe_write import atomic_path, check_output_dir, write_bytes
from .spec import SweepSpec

__all__ = ["SweepStore", "STORE_FORMAT", "DamagedStoreError", "Damage", "scan_store", "scan_manifest", "read_manifest",
           "holds_sweep", "load_meta", "load_spec"]

STORE_FORMAT = "elastocap-sweep/1"
SPEC_FILE = "sweep.json"
MANIFEST_FILE = "manifest.jsonl"
SHARD_DIR = "shards"
DAMAGED_DIR = "damaged"
LOCK_FILE = ".lock"


def _netcdf_engine() -> str:
    """netCDF4 if installed, else h5netcdf (which needs h5py); found without importing either."""
    import importlib.util

    return "netcdf4" if importlib.util.find_spec("netCDF4") is not None else "h5netcdf"


#: xarray engine used to write and read shards
NETCDF_ENGINE = _netcdf_engine()


class DamagedStoreError(ValueError):
    """A sweep store whose ``sweep.json`` is missing its sweep or cannot be read."""


@dataclass(frozen=True)
class Damage:
    """One damaged part of a store: ``where`` (a shard or a manifest line), ``reason`` and the
    task ids of the points it held (empty for a manifest line that names no points)."""

    where: str
    reason: str
    points: tuple = ()

    def __str__(self) -> str:
        held = f", {len(self.points)} point(s)" if self.points else ""
        return f"{self.where}: {self.reason}{held}"


#: statuses a batch record may give its points
POINT_STATUSES = ("ok", "failed")


def _record_problem(rec) -> str | None:
    """Why a parsed manifest line is not a batch record, or None if it is one."""
    if not isinstance(rec, dict):
        return "not a JSON object"
    shard, points, status = rec.get("shard"), rec.get("points"), rec.get("status")
    if not isinstance(shard, str) or not shard.startswith(f"{SHARD_DIR}/") or "/" in shard[len(SHARD_DIR) + 1:]:
        return "no valid `shard`"
    if not isinstance(points, list) or not all(isinstance(p, str) for p in points):
        return "no valid `points`"
    if not isinstance(status, list) or len(status) != len(points) or not all(x in POINT_STATUSES for x in status):
        return "no valid `status`"
    if "n" in rec and rec["n"] != len(points) or "n_failed" in rec and rec["n_failed"] != status.count("failed"):
        return "counts do not match its points"
    if "bytes" in rec and (isinstance(rec["bytes"], bool) or not isinstance(rec["bytes"], int)):
        return "no valid `bytes`"
    if "sha256" in rec and not isinstance(rec["sha256"], str):
        return "no valid `sha256`"
    return None


def _sha256(file: Path) -> str:
    import hashlib

    h = hashlib.sha256()
    with open(file, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def scan_manifest(path) -> tuple[list[tuple[dict, bytes]], int, list[Damage]]:
    """(record, raw line) pairs, byte length up to the last complete line, damaged lines."""
    file = Path(path) / MANIFEST_FILE
    if not file.exists():
        return [], 0, []
    raw = file.read_bytes()
    records, good, damage = [], 0, []
    for number, line in enumerate(raw.splitlines(keepends=True), 1):
        if not line.endswith(b"\n"):  # torn by a kill: only ever the last line
            break
        good += len(line)
        try:
            rec = json.loads(line)
        except ValueError:
            problem = "not valid JSON"
        else:
            problem = _record_problem(rec)
        if problem is None:
            records.append((rec, line))
        else:
            damage.append(Damage(f"{MANIFEST_FILE} line {number}", problem))
    return records, good, damage


def read_manifest(path) -> tuple[list[dict], int]:
    """Complete manifest records and the byte length up to the last complete line.

    A torn last line (no newline) is left out, and so are complete lines that are
    not batch records (damage, listed by :func:`scan_store`).
    """
    records, good, _ = scan_manifest(path)
    return [rec for rec, _ in records], good


def shard_problem(path, rec: dict) -> str | None:
    """Why the shard of manifest record ``rec`` cannot be trusted, or None.

    The size and SHA-256 recorded in the manifest are compared with the file's
    (stores written before they were recorded have their shard opened instead).
    """
    file = Path(path) / rec["shard"]
    if not file.is_file():
        return "shard file missing"
    size = file.stat().st_size
    if "bytes" in rec:
        if size != rec["bytes"]:
            return f"shard has {size} bytes, the manifest recorded {rec['bytes']}"
        if "sha256" in rec and _sha256(file) != rec["sha256"]:
            return "shard content differs from its SHA-256 in the manifest"
        return None
    import xarray as xr

    try:
        with xr.open_dataset(file, engine=NETCDF_ENGINE) as ds:
            ids = [str(p) for p in ds["point"].values]
    except Exception as exc:  # noqa: BLE001 - any failure to read is damage
        return f"shard unreadable ({type(exc).__name__})"
    return None if ids == rec["points"] else "shard holds other points than its manifest line"


def scan_store(path) -> tuple[list[dict], list[Damage]]:
    """The trustworthy batch records of the store at ``path`` and the damage found.

    A record whose shard is missing or has the wrong size is damage (with the
    points it held); so is a complete manifest line that is not a record.
    """
    pairs, _, damage = scan_manifest(path)
    records = []
    for rec, _ in pairs:
        problem = shard_problem(path, rec)
        if problem is None:
            records.append(rec)
        else:
            damage.append(Damage(rec["shard"], problem, tuple(rec["points"])))
    return records, damage


class SweepStore:
    """A sweep directory opened for writing by one process (see module docstring).

    Use :meth:`create` or :meth:`open`; close with :meth:`close` (or ``with``).
    ``damage`` lists what :meth:`open` found damaged (and set aside for recomputation).
    """

    def __init__(self, path, spec: SweepSpec, lock_fd: int):
        self.path = Path(path)
        self.spec = spec
        self._lock_fd = lock_fd
        self.records, self.damage = scan_store(self.path)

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

    @staticmethod
    def check_new(path) -> Path:
        """Check, creating nothing, that a new store can be made at ``path``.

        Raises ``ValueError`` if ``path`` holds a sweep already, is not a directory
        or cannot be created (:func:`elastocap.safe_write.check_output_dir`).
        """
        path = Path(path)
        if holds_sweep(path):
            raise ValueError(f"`store` {str(path)!r} already holds a sweep; pass resume=True (--resume) "
                             "to continue it or choose a new path.")
        return check_output_dir(path, what="`store`")

    @classmethod
    def create(cls, path, spec: SweepSpec) -> SweepStore:
        """Create a new store at ``path`` (which must not hold a sweep yet)."""
        path = cls.check_new(path)
        (path / SHARD_DIR).mkdir(parents=True, exist_ok=True)
        fd = cls._lock(path)
        try:
            _write_spec(path, spec)
        except BaseException:
            os.close(fd)
            raise
        return cls(path, spec, fd)

    @classmethod
    def open(cls, path, spec: SweepSpec | None = None) -> SweepStore:
        """Open an existing store to resume it, repairing what a kill left behind.

        If ``spec`` is given it must equal the stored one; a damaged ``sweep.json``
        is rebuilt from it (with a warning).  Damaged shards and manifest lines
        are set aside so that their points run again (``damage``, with a warning).
        """
        path = Path(path)
        try:
            stored = load_spec(path)
        except DamagedStoreError as exc:
            if spec is None:
                raise DamagedStoreError(f"{exc} Resume with the sweep's function and parameters (as when it "
                                        "was started) to rebuild it.") from None
            stored = None
            reason = str(exc)
        if stored is not None and spec is not None and spec.to_json() != stored.to_json():
            raise ValueError(f"the sweep asked for differs from the one stored in {str(path)!r} "
                             f"(stored: function {stored.function!r}, {stored.kind} of shape {stored.shape}); "
                             "resume without function/parameters or use a new store.")
        fd = cls._lock(path)
        try:
            if stored is None:
                _write_spec(path, spec)
                warnings.warn(f"{reason} Rebuilt it from the sweep given; finished points with the same "
                              "parameters are kept.", stacklevel=2)
                stored = spec
            store = cls(path, stored, fd)
            store._repair()
        except BaseException:
            os.close(fd)
            raise
        if store.damage:
            n = len({p for d in store.damage for p in d.points})
            warnings.warn(f"sweep store {str(path)!r} was damaged ({'; '.join(map(str, store.damage))}); "
                          f"{n} point(s) held there will be recomputed.", stacklevel=2)
        return store

    def _repair(self) -> None:
        """Drop a torn manifest line and damaged lines or shards; delete unlisted shards and temporaries."""
        file = self.path / MANIFEST_FILE
        if file.exists():
            pairs, good, bad_lines = scan_manifest(self.path)
            bad_shards = {d.where for d in self.damage if d.points}
            if bad_lines or bad_shards:  # rewrite with the trustworthy lines only (atomically)
                write_bytes(file, b"".join(line for rec, line in pairs if rec["shard"] not in bad_shards))
            elif good != file.stat().st_size:  # only a torn last line: cut it off
                with open(file, "r+b") as fh:
                    fh.truncate(good)
                    fh.flush()
                    os.fsync(fh.fileno())
            if bad_shards:
                (self.path / DAMAGED_DIR).mkdir(exist_ok=True)
                for rel in bad_shards:
                    if (self.path / rel).exists():
                        shutil.move(self.path / rel, self.path / DAMAGED_DIR / Path(rel).name)
        listed = {r["shard"] for r in self.records}
        shard_dir = self.path / SHARD_DIR
        shard_dir.mkdir(exist_ok=True)
        for f in shard_dir.iterdir():
            if f"{SHARD_DIR}/{f.name}" not in listed:
                if f.is_dir():
                    shutil.rmtree(f)
                else:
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
        lists their ids.  Returns the manifest record (with the shard's size in ``bytes``).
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
        k = len(self.records)
        while (self.path / rel).exists():  # a rerun batch (retry_failed) never overwrites a listed shard
            rel, k = f"{SHARD_DIR}/{batch_id}-{k}.nc", k + 1
        final = self.path / rel
        with atomic_path(final) as tmp:
            ds.to_netcdf(tmp, engine=NETCDF_ENGINE)
        rec = {"batch": batch_id, "batches": batches or [batch_id], "shard": rel, "points": [r["id"] for r in rows],
               "status": [r["status"] for r in rows], "bytes": final.stat().st_size, "sha256": _sha256(final),
               "n_failed": sum(r["status"] != "ok" for r in rows), "n": n,
               "finished": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
        line = (json.dumps(rec, separators=(",", ":")) + "\n").encode()
        with open(self.path / MANIFEST_FILE, "ab") as fh:
            fh.write(line)
            fh.flush()
            os.fsync(fh.fileno())
        self.records.append(rec)
        return rec


def _write_spec(path: Path, spec: SweepSpec) -> None:
    from .._version import __version__

    meta = {"format": STORE_FORMAT, "elastocap_version": __version__,
            "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "spec": spec.to_json(),
            "spec_sha256": _spec_digest(spec.to_json())}
    write_bytes(path / SPEC_FILE, json.dumps(meta, indent=1).encode())


def _spec_digest(spec_json: dict) -> str:
    import hashlib

    return hashlib.sha256(json.dumps(spec_json, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def holds_sweep(path) -> bool:
    """True if ``path`` holds a sweep store, complete or damaged (a spec or a manifest)."""
    path = Path(path)
    return (path / SPEC_FILE).exists() or (path / MANIFEST_FILE).exists()


def load_spec(path, meta: dict | None = None) -> SweepSpec:
    """The :class:`SweepSpec` stored at ``path`` (:class:`DamagedStoreError` if it cannot be read).

    ``meta`` is the already parsed ``sweep.json`` (:func:`load_meta`), if at hand.
    """
    meta = load_meta(path) if meta is None else meta
    try:
        return SweepSpec.from_json(meta["spec"])
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise DamagedStoreError(f"sweep store {str(path)!r} is damaged: {SPEC_FILE} holds no valid `spec` "
                                f"({type(exc).__name__}: {exc}).") from None


def load_meta(path) -> dict:
    """The parsed ``sweep.json`` of the store at ``path``.

    Raises ``ValueError`` if ``path`` is not a store, :class:`DamagedStoreError`
    if its ``sweep.json`` is unreadable, not JSON or has no ``spec``.
    """
    file = Path(path) / SPEC_FILE
    damaged = f"sweep store {str(path)!r} is damaged: {SPEC_FILE}"
    if not file.exists():
        if (Path(path) / MANIFEST_FILE).exists():
            raise DamagedStoreError(f"{damaged} is missing (its manifest is there).")
        raise ValueError(f"{str(path)!r} is not a sweep store (no {SPEC_FILE}).")
    try:
        meta = json.loads(file.read_bytes())
    except OSError as exc:
        raise DamagedStoreError(f"{damaged} cannot be read ({exc.strerror or exc}).") from None
    except ValueError as exc:
        raise DamagedStoreError(f"{damaged} is not valid JSON ({exc}).") from None
    if not isinstance(meta, dict):
        raise DamagedStoreError(f"{damaged} is not a JSON object.")
    if "format" not in meta:
        raise DamagedStoreError(f"{damaged} has no `format`.")
    if meta.get("format") != STORE_FORMAT:
        raise ValueError(f"{str(path)!r} has store format {meta.get('format')!r}, expected {STORE_FORMAT!r}.")
    if not isinstance(meta.get("spec"), dict):
        raise DamagedStoreError(f"{damaged} has no `spec`.")
    if "spec_sha256" in meta and meta["spec_sha256"] != _spec_digest(meta["spec"]):
        raise DamagedStoreError(f"{damaged} holds a `spec` that differs from its recorded SHA-256.")
    return meta
