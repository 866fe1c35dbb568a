"""The on-disk sweep store: one NetCDF shard per committed chunk of points plus a manifest.

Layout of a store directory::

    sweep.json        the SweepSpec (task name, axes or points, fixed arguments), its SHA-256
    manifest.jsonl    append-only; one JSON line per shard: its points, their statuses, the
                      shard's size and SHA-256, the spec's SHA-256, the elastocap versions
    shards/<id>.nc    one NetCDF file per committed chunk (see :mod:`~elastocap.sweep.records`)
    damaged/          shards found damaged, set aside on resume
    .lock             held (flock) by the process running the sweep

Crash safety: a shard is written to a temporary name, fsync'ed and renamed into place; only
then is its manifest line, which records the shard's size and SHA-256, appended, flushed and
fsync'ed.  A process killed at any moment therefore leaves either a complete manifest line
naming a complete shard, or a shard that no line names (ignored, and removed on resume), or a
torn last line (ignored, and truncated on resume).  Only the driver process writes; workers
never touch the store, so a remote cluster needs no shared disk.

A store is untrusted input.  Every file operation goes through
:class:`~elastocap.sweep.fs.StoreDir`: no link inside the store is ever followed, and a store
holding one (or a special file, a mount point, a hard-linked manifest) is refused before
anything is touched.  Damage that no kill can cause -- a shard truncated, altered or missing, a
manifest line in the middle that is not a record (one naming ``shards/``, ``..`` or an absolute
path included), a ``sweep.json`` that is not JSON, has no ``spec`` or one that does not match
its recorded SHA-256 -- is detected, never taken for finished work: :func:`scan_store` lists it,
:func:`~elastocap.sweep.load.load_sweep` marks the affected points ``"damaged"`` and resuming
recomputes them (the damaged shards are moved to ``damaged/``, the manifest is rewritten
without the damaged lines).  A damaged ``sweep.json`` is never guessed: resuming rebuilds it
only from a sweep given again whose SHA-256 is the one recorded with every finished shard.

Task ids cover the function, the point's parameters and the fixed arguments
(:func:`~elastocap.sweep.spec.point_id`), and every point keeps the elastocap version that
computed it.
"""

from __future__ import annotations

import contextlib
import json
import os
import time
import warnings
from pathlib import Path

import numpy as np

from ..safe_write import OutputPathError, check_output_dir
from .fs import TEMP_NAME, StoreDir, is_shard_name
from .records import (
    DAMAGED_DIR,
    LEGACY_FORMAT,
    LOCK_FILE,
    MANIFEST_FILE,
    NETCDF_ENGINE,
    POINT_STATUSES,
    SHARD_DIR,
    SPEC_FILE,
    STORE_FORMAT,
    Damage,
    DamagedStoreError,
    columns_of_rows,
    load_meta,
    meta_of,
    open_dir,
    pack_shard,
    read_shard,
    spec_of,
    status_codes,
)
from .records import scan_manifest as _scan_manifest
from .spec import SweepSpec, id_integers, id_text

__all__ = [
    "SweepStore",
    "STORE_FORMAT",
    "LEGACY_FORMAT",
    "DamagedStoreError",
    "Damage",
    "scan_store",
    "scan_manifest",
    "read_manifest",
    "holds_sweep",
    "load_meta",
    "load_spec",
    "shard_problem",
    "NETCDF_ENGINE",
    "MANIFEST_FILE",
    "SPEC_FILE",
    "STATUS_CODES",
]

#: compact status codes of :meth:`SweepStore.finished_arrays`
STATUS_CODES = {s: i for i, s in enumerate(POINT_STATUSES)}


def _dir(path) -> tuple[StoreDir, bool]:
    """A StoreDir for ``path`` (audited) and whether the caller must close it."""
    if isinstance(path, StoreDir):
        return path, False
    return open_dir(path), True


def scan_manifest(path) -> tuple[list[tuple[dict, bytes]], int, list[Damage]]:
    """(record, raw line) pairs, byte length up to the last complete line, damaged lines.

    Nothing (no records) if ``path`` does not exist yet.
    """
    if not isinstance(path, StoreDir) and not os.path.lexists(path):
        return [], 0, []
    fs, own = _dir(path)
    try:
        return _scan_manifest(fs)
    finally:
        if own:
            fs.close()


def read_manifest(path) -> tuple[list[dict], int]:
    """Complete manifest records and the byte length up to the last complete line.

    A torn last line (no newline) is left out, and so are complete lines that are
    not batch records (damage, listed by :func:`scan_store`).
    """
    records, good, _ = scan_manifest(path)
    return [rec for rec, _ in records], good


def shard_problem(path, rec: dict) -> str | None:
    """Why the shard of manifest record ``rec`` cannot be trusted, or None."""
    fs, own = _dir(path)
    try:
        return read_shard(fs, rec)[1]
    finally:
        if own:
            fs.close()


def scan_store(path) -> tuple[list[dict], list[Damage]]:
    """The trustworthy batch records of the store at ``path`` and the damage found.

    A record whose shard is missing, has the wrong size or content is damage (with the
    points it held); so is a complete manifest line that is not a record.
    """
    fs, own = _dir(path)
    try:
        pairs, _, damage = _scan_manifest(fs)
        records = []
        for rec, _ in pairs:
            problem = read_shard(fs, rec)[1]
            if problem is None:
                records.append(rec)
            else:
                damage.append(Damage(rec["shard"], problem, tuple(rec["points"])))
        return records, damage
    finally:
        if own:
            fs.close()


def holds_sweep(path) -> bool:
    """True if ``path`` holds a sweep store, complete or damaged (a spec or a manifest; links count)."""
    path = Path(path)
    return os.path.lexists(path / SPEC_FILE) or os.path.lexists(path / MANIFEST_FILE)


def load_spec(path, meta: dict | None = None) -> SweepSpec:
    """The :class:`SweepSpec` stored at ``path`` (:class:`DamagedStoreError` if it cannot be read)."""
    fs, own = _dir(path)
    try:
        return spec_of(fs, load_meta(fs) if meta is None else meta)
    finally:
        if own:
            fs.close()


def _store_error(path, exc: OSError, doing: str) -> OutputPathError:
    return OutputPathError(
        f"`store` {str(path)!r}: cannot {doing} ({exc.strerror or type(exc).__name__}); "
        "a store is resumed where it can be written."
    )


class SweepStore:
    """A sweep directory opened for writing by one process (see module docstring).

    Use :meth:`create` or :meth:`open`; close with :meth:`close` (or ``with``).
    ``damage`` lists what :meth:`open` found damaged (and set aside for recomputation);
    ``versions`` is the set of elastocap versions that computed the recorded points
    (``""``: a shard written before versions were recorded).
    """

    def __init__(self, fs: StoreDir, spec: SweepSpec, lock_fd: int):
        self.fs, self.path, self.spec = fs, fs.path, spec
        self._lock_fd = lock_fd
        self.records, self.damage = [], []
        self._ids: list[np.ndarray] = []
        self._status: list[np.ndarray] = []
        self.versions: set[str] = set()
        self._scan()

    def _scan(self) -> None:
        """Read the trustworthy records, keeping their points compactly (8 bytes per point)."""
        pairs, _, self.damage = _scan_manifest(self.fs)
        self._trusted_lines = []
        for rec, line in pairs:
            problem = read_shard(self.fs, rec)[1]
            if problem is not None:
                self.damage.append(Damage(rec["shard"], problem, tuple(rec["points"])))
                continue
            self._remember(rec)
            self._trusted_lines.append(line)

    def _remember(self, rec: dict, ids: np.ndarray | None = None, codes: np.ndarray | None = None) -> None:
        self._ids.append(id_integers(rec["points"]) if ids is None else np.asarray(ids, dtype=np.uint64))
        self._status.append(status_codes(rec["status"]) if codes is None else codes)
        self.versions.update(rec.get("versions") or [""])
        self.records.append({k: v for k, v in rec.items() if k not in ("points", "status")})

    # ------------------------------------------------------------ opening
    @staticmethod
    def check_new(path) -> Path:
        """Check, creating nothing, that a new store can be made at ``path``.

        Raises ``ValueError`` if ``path`` holds a sweep already, is not a directory
        or cannot be created (:func:`elastocap.safe_write.check_output_dir`).
        """
        path = Path(path)
        if holds_sweep(path):
            raise ValueError(
                f"`store` {str(path)!r} already holds a sweep; pass resume=True (--resume) "
                "to continue it or choose a new path."
            )
        return check_output_dir(path, what="`store`")

    @classmethod
    def create(cls, path, spec: SweepSpec) -> SweepStore:
        """Create a new store at ``path`` (which must not hold a sweep yet)."""
        path = cls.check_new(path)
        path.mkdir(parents=True, exist_ok=True)
        fs = open_dir(path)
        try:
            fs.dir_fd(SHARD_DIR, create=True)
            fd = fs.lock(LOCK_FILE)
        except BaseException:
            fs.close()
            raise
        try:
            fs.write_atomic(SPEC_FILE, meta_of(spec))
        except BaseException:
            os.close(fd)
            fs.close()
            raise
        return cls(fs, spec, fd)

    @classmethod
    def open(cls, path, spec: SweepSpec | None = None, *, check=None) -> SweepStore:
        """Open an existing store to resume it, repairing what a kill left behind.

        If ``spec`` is given it must equal the stored one.  A damaged ``sweep.json`` is
        rebuilt from ``spec`` only if ``spec``'s SHA-256 is the one recorded with every finished
        shard (else :class:`DamagedStoreError`, nothing touched).  ``check(stored_spec)`` runs
        before anything is written (the caller's refusals: an untrusted function, say).
        Damaged shards and manifest lines are set aside so that their points run again
        (``damage``, with a warning).
        """
        fs = open_dir(path)
        try:
            stored, rebuild = _stored_spec(fs, spec)
            if check is not None:
                check(stored)
            try:
                fs.probe_writable()
                fd = fs.lock(LOCK_FILE)
            except OSError as exc:
                raise _store_error(fs.path, exc, "write in it") from None
        except BaseException:
            fs.close()
            raise
        try:
            if rebuild:
                fs.write_atomic(
                    SPEC_FILE,
                    meta_of(
                        stored,
                        elastocap_version="",
                        created="",
                        rebuilt=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                    ),
                )
                warnings.warn(
                    f"{rebuild} Rebuilt it from the sweep given, whose SHA-256 is the one recorded "
                    "with every finished shard.",
                    stacklevel=2,
                )
            store = cls(fs, stored, fd)
            store._repair()
        except BaseException:
            os.close(fd)
            fs.close()
            raise
        if store.damage:
            n = len({p for d in store.damage for p in d.points})
            warnings.warn(
                f"sweep store {str(fs.path)!r} was damaged ({'; '.join(map(str, store.damage))}); "
                f"{n} point(s) held there will be recomputed.",
                stacklevel=2,
            )
        return store

    def _repair(self) -> None:
        """Drop a torn manifest line and damaged lines or shards; delete unlisted shards and temporaries.

        A shard is set aside (``damaged/``) only if no trustworthy record names it: a second,
        false line naming a good shard never costs that shard.
        """
        fs = self.fs
        listed = {r["shard"][len(SHARD_DIR) + 1 :] for r in self.records}
        if fs.exists(MANIFEST_FILE):
            _, good, bad_lines = _scan_manifest(fs)
            bad_records = [d for d in self.damage if d.points]
            if bad_lines or bad_records:  # rewrite with the trustworthy lines only (atomically)
                fs.write_atomic(MANIFEST_FILE, b"".join(self._trusted_lines))
            elif good != fs.size(MANIFEST_FILE):  # only a torn last line: cut it off
                fs.truncate(MANIFEST_FILE, good)
            for name in sorted({d.where[len(SHARD_DIR) + 1 :] for d in bad_records} - listed):
                if is_shard_name(name) and fs.exists(name, SHARD_DIR):  # a plain name inside shards/
                    fs.move(name, SHARD_DIR, DAMAGED_DIR)
        fs.dir_fd(SHARD_DIR, create=True)
        for name in fs.listdir(SHARD_DIR):  # the audit left only regular files in there
            if name not in listed:
                fs.unlink(name, SHARD_DIR)
        for name in fs.listdir():  # temporaries of sweep.json / manifest rewrites killed half-way
            if TEMP_NAME.fullmatch(name) and (
                name.startswith(f".{SPEC_FILE}.") or name.startswith(f".{MANIFEST_FILE}.")
            ):
                fs.unlink(name)

    def close(self) -> None:
        """Release the lock."""
        if self._lock_fd is not None:
            os.close(self._lock_fd)
            self._lock_fd = None
            self.fs.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ------------------------------------------------------------ state
    def finished_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """Sorted unique task ids (uint64) of every recorded point and their :data:`STATUS_CODES`.

        The last record of an id wins.
        """
        if not self._ids:
            return np.empty(0, dtype=np.uint64), np.empty(0, dtype=np.uint8)
        ids, status = np.concatenate(self._ids), np.concatenate(self._status)
        uniq, first = np.unique(ids[::-1], return_index=True)
        return uniq, status[::-1][first]

    def finished(self) -> dict[str, str]:
        """Map of task id -> ``"ok"`` / ``"failed"`` for every recorded point (last record wins)."""
        ids, status = self.finished_arrays()
        return {f"{int(u):016x}": POINT_STATUSES[s] for u, s in zip(ids.tolist(), status.tolist())}

    # ------------------------------------------------------------ writing
    def write_batch(self, batch_id: str, rows: list[dict], batches: list[str] | None = None) -> dict:
        """Write finished points (rows ``{id, status, error, elapsed, outputs}``) as one shard."""
        return self.write_columns(batch_id, columns_of_rows(rows), batches)

    def write_columns(self, batch_id: str, cols: dict, batches: list[str] | None = None) -> dict:
        """Write finished points as one shard, then its manifest line (both fsync'ed).

        ``cols`` holds ``id`` (uint64), ``status, error, elapsed, version`` per point and ``outputs``
        (name -> array); see :func:`~elastocap.sweep.records.columns_of_rows`.  ``batch_id``
        names the shard (a plain name, :data:`~elastocap.sweep.fs.SHARD_NAME`); ``batches``
        lists the dask tasks committed together.  Returns the manifest record, less its per-point
        lists (``points``, ``status``).
        """
        import hashlib

        if not is_shard_name(f"{batch_id}.nc"):
            raise ValueError(f"`batch_id` must be a plain name of letters, digits, _ and -, got {batch_id!r}.")
        data = pack_shard(batch_id, cols)
        name, k = f"{batch_id}.nc", len(self.records)
        while self.fs.exists(name, SHARD_DIR):  # a rerun batch (retry_failed) never overwrites a listed shard
            name, k = f"{batch_id}-{k}.nc", k + 1
        self.fs.write_atomic(name, data, SHARD_DIR, replace=False)
        versions = sorted(set(np.asarray(cols["version"], dtype=object).tolist()))
        codes = status_codes(cols["status"])
        rec = {
            "batch": batch_id,
            "batches": batches or [batch_id],
            "shard": f"{SHARD_DIR}/{name}",
            "bytes": len(data),
            "sha256": hashlib.sha256(data).hexdigest(),
            "n_failed": int(codes.sum()),
            "n": len(cols["id"]),
            "spec_sha256": self.spec.digest(),
            "versions": versions,
            "finished": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        }
        # the per-point lists as text, written without a Python string per point (large sweeps)
        quoted = np.asarray([json.dumps(x) for x in POINT_STATUSES], dtype=object)
        lists = f',"points":[{id_text(cols["id"], quote=chr(34))}],"status":[{",".join(quoted[codes].tolist())}]}}'
        try:
            self.fs.append(MANIFEST_FILE, (json.dumps(rec, separators=(",", ":"))[:-1] + lists + "\n").encode())
        except OSError:  # the shard is listed nowhere: remove it now (a resume would)
            with contextlib.suppress(OSError):
                self.fs.unlink(name, SHARD_DIR)
            raise
        self._remember(rec, cols["id"], codes)
        return rec


def _stored_spec(fs: StoreDir, given: SweepSpec | None) -> tuple[SweepSpec, str]:
    """The store's spec and, if ``sweep.json`` is damaged but ``given`` verifiably is its sweep,
    the damage to report when rebuilding it ("" if nothing is to be rebuilt)."""
    try:
        stored = spec_of(fs, load_meta(fs))
    except DamagedStoreError as exc:
        return given, _verify_rebuild(fs, given, str(exc))
    if given is not None and given.to_json() != stored.to_json():
        raise ValueError(
            f"the sweep asked for differs from the one stored in {str(fs.path)!r} "
            f"(stored: function {stored.function!r:.80}, {stored.kind} of shape {stored.shape}); "
            "resume without function/parameters or use a new store."
        )
    return stored, ""


def _verify_rebuild(fs: StoreDir, given: SweepSpec | None, reason: str) -> str:
    """``reason`` if ``given`` may rebuild a damaged ``sweep.json``; else raise :class:`DamagedStoreError`."""
    hint = (
        "Resume with the sweep's function, --param/--points and --set values exactly as it was started to "
        "rebuild it (accepted only if its SHA-256 is the one recorded with every finished shard), restore "
        f"{SPEC_FILE} from a copy, or start a new store."
    )
    if given is None:
        raise DamagedStoreError(f"{reason} {hint}")
    pairs, _, _ = _scan_manifest(fs)
    digests = {rec.get("spec_sha256") for rec, _ in pairs}
    if None in digests:
        raise DamagedStoreError(
            f"{reason} Its shards do not record which sweep they belong to (written before "
            f"elastocap recorded it), so it is not rebuilt from a guess: restore {SPEC_FILE} "
            "from a copy or start a new store."
        )
    if digests - {given.digest()}:
        raise DamagedStoreError(
            f"{reason} The sweep given is not the one its finished shards were computed for "
            f"(their SHA-256 differs), so it is not rebuilt. {hint}"
        )
    return reason
