"""What a sweep store holds, read without trusting it: ``sweep.json``, manifest records, shards.

Everything here parses, never evaluates: a ``sweep.json`` is JSON checked against its recorded
SHA-256, a manifest line is a record only if every field has the expected type and its
``shard`` is a plain file name inside ``shards/`` (:func:`~elastocap.sweep.fs.is_shard_name`:
never ``shards/``, ``..`` or an absolute path), and a shard is read only through
:class:`~elastocap.sweep.fs.StoreDir` and trusted only if its size and SHA-256 are the
recorded ones.  Reading JSON nested deeper than Python's recursion limit is damage too.

Shards are NetCDF (HDF5) files written in memory with h5netcdf (a dependency) and renamed
into place whole (:func:`pack_shard` describes their variables: task ids as integers,
statuses as codes, error texts of the failed points only, the elastocap versions that computed
the points); the shards elastocap 0.1-0.2 wrote (ids, statuses and errors as strings) read too.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
from dataclasses import dataclass

import numpy as np

from .fs import StoreDir, is_shard_name
from .spec import SweepSpec, id_integers, id_strings

__all__ = [
    "STORE_FORMAT",
    "LEGACY_FORMAT",
    "SPEC_FILE",
    "MANIFEST_FILE",
    "SHARD_DIR",
    "DAMAGED_DIR",
    "LOCK_FILE",
    "NETCDF_ENGINE",
    "POINT_STATUSES",
    "DamagedStoreError",
    "Damage",
    "open_dir",
    "record_problem",
    "scan_manifest",
    "shard_problem",
    "read_shard",
    "pack_shard",
    "columns_of_rows",
    "load_meta",
    "spec_of",
    "meta_of",
]

#: format of the stores this version writes (task ids cover the fixed arguments)
STORE_FORMAT = "elastocap-sweep/2"
#: format written by elastocap 0.1-0.2 (task ids without the fixed arguments); read and resumed
LEGACY_FORMAT = "elastocap-sweep/1"
SPEC_FILE = "sweep.json"
MANIFEST_FILE = "manifest.jsonl"
SHARD_DIR = "shards"
DAMAGED_DIR = "damaged"
LOCK_FILE = ".lock"
#: xarray engine of the shards (written to memory, so always h5netcdf; netCDF4-written shards read too)
NETCDF_ENGINE = "h5netcdf"
#: statuses a batch record may give its points
POINT_STATUSES = ("ok", "failed")
#: longest message text quoted from a store (a hostile store may hold anything)
QUOTE_CHARS = 80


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


def open_dir(path) -> StoreDir:
    """The store at ``path`` opened for confined access and audited (no link anywhere in it)."""
    fs = StoreDir(path, files=(SPEC_FILE, MANIFEST_FILE, LOCK_FILE), in_place=(MANIFEST_FILE,))
    try:
        fs.audit()
    except BaseException:
        fs.close()
        raise
    return fs


def _loads(data: bytes):
    """``json.loads`` that refuses NaN/Infinity and turns any failure, deep nesting included, into ValueError."""

    def constant(name):
        raise ValueError(f"{name} is not a JSON number")

    try:
        return json.loads(data, parse_constant=constant)
    except RecursionError:
        raise ValueError("nested too deeply") from None


def record_problem(rec) -> str | None:
    """Why a parsed manifest line is not a batch record, or None if it is one."""
    if not isinstance(rec, dict):
        return "not a JSON object"
    shard, points, status = rec.get("shard"), rec.get("points"), rec.get("status")
    if (
        not isinstance(shard, str)
        or not shard.startswith(f"{SHARD_DIR}/")
        or not is_shard_name(shard[len(SHARD_DIR) + 1 :])
    ):
        return "no valid `shard` (a shard file name inside shards/)"
    if not isinstance(points, list) or not _are_ids(points):
        return "no valid `points`"
    if not isinstance(status, list) or len(status) != len(points) or not all(x in POINT_STATUSES for x in status):
        return "no valid `status`"
    if "n" in rec and rec["n"] != len(points) or "n_failed" in rec and rec["n_failed"] != status.count("failed"):
        return "counts do not match its points"
    if "bytes" in rec and (isinstance(rec["bytes"], bool) or not isinstance(rec["bytes"], int)):
        return "no valid `bytes`"
    for key in ("sha256", "spec_sha256"):
        if key in rec and not isinstance(rec[key], str):
            return f"no valid `{key}`"
    if "versions" in rec and not (
        isinstance(rec["versions"], list) and all(isinstance(v, str) for v in rec["versions"])
    ):
        return "no valid `versions`"
    return None


def _are_ids(points: list) -> bool:
    try:
        id_integers(points)
    except ValueError:
        return False
    return True


def scan_manifest(fs: StoreDir) -> tuple[list[tuple[dict, bytes]], int, list[Damage]]:
    """(record, raw line) pairs, byte length up to the last complete line, damaged lines."""
    if not fs.exists(MANIFEST_FILE):
        return [], 0, []
    raw = fs.read(MANIFEST_FILE)
    records, good, damage = [], 0, []
    for number, line in enumerate(raw.splitlines(keepends=True), 1):
        if not line.endswith(b"\n"):  # torn by a kill: only ever the last line
            break
        good += len(line)
        try:
            rec = _loads(line)
        except ValueError:
            problem = "not valid JSON"
        else:
            problem = record_problem(rec)
        if problem is None:
            records.append((rec, line))
        else:
            damage.append(Damage(f"{MANIFEST_FILE} line {number}", problem))
    return records, good, damage


def read_shard(fs: StoreDir, rec: dict) -> tuple[bytes | None, str | None]:
    """The bytes of the shard of record ``rec`` and None, or None and why it cannot be trusted.

    The size and SHA-256 recorded in the manifest are compared with the file's (stores
    written before they were recorded have their shard opened instead).
    """
    name = rec["shard"][len(SHARD_DIR) + 1 :]
    st = fs.lstat(name, SHARD_DIR)
    if st is None:
        return None, "shard file missing"
    if "bytes" in rec and st.st_size != rec["bytes"]:
        return None, f"shard has {st.st_size} bytes, the manifest recorded {rec['bytes']}"
    data = fs.read(name, SHARD_DIR)
    if "bytes" in rec:
        if "sha256" in rec and hashlib.sha256(data).hexdigest() != rec["sha256"]:
            return None, "shard content differs from its SHA-256 in the manifest"
        return data, None
    try:
        ids = id_strings(unpack_shard(data)["point"])
    except Exception as exc:  # noqa: BLE001 - any failure to read is damage
        return None, f"shard unreadable ({type(exc).__name__})"
    return (data, None) if ids == rec["points"] else (None, "shard holds other points than its manifest line")


def shard_problem(fs: StoreDir, rec: dict) -> str | None:
    """Why the shard of manifest record ``rec`` cannot be trusted, or None."""
    return read_shard(fs, rec)[1]


# ----------------------------------------------------------------------------- shard content
#: layout of the shards written now (1: ids and statuses as strings, per-point error texts)
SHARD_FORMAT = 2


def columns_of_rows(rows: list[dict]) -> dict:
    """Rows ``{id, status, error, elapsed, outputs[, version]}`` as the columns :func:`pack_shard` takes.

    Columns: ``id`` (uint64 task ids), ``status``, ``error`` and ``version`` (lists of str),
    ``elapsed`` (float array) and ``outputs`` (name -> float array, or object array of str).
    """
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r["outputs"] if k not in keys]
    outputs = {}
    for k in keys:
        vals = [r["outputs"].get(k) for r in rows]
        if any(isinstance(v, str) for v in vals):
            outputs[k] = np.array(["" if v is None else str(v) for v in vals], dtype=object)
        else:
            outputs[k] = np.array([math.nan if v is None else float(v) for v in vals], dtype=float)
    return {
        "id": id_integers([r["id"] for r in rows]),
        "status": [r["status"] for r in rows],
        "error": [r["error"] or "" for r in rows],
        "elapsed": np.array([r["elapsed"] for r in rows], dtype=float),
        "version": [r.get("version", "") for r in rows],
        "outputs": outputs,
    }


def concat_columns(parts: list[dict]) -> dict:
    """One columns dict from several (outputs missing from a part are NaN or ``""`` there)."""
    if len(parts) == 1:
        return parts[0]
    out = {k: np.concatenate([np.asarray(p[k], dtype=object) for p in parts]) for k in ("status", "error", "version")}
    out["id"] = np.concatenate([np.asarray(p["id"], dtype=np.uint64) for p in parts])
    out["elapsed"] = np.concatenate([np.asarray(p["elapsed"], dtype=float) for p in parts])
    keys: list[str] = []
    for p in parts:
        keys += [k for k in p["outputs"] if k not in keys]
    outputs = {}
    for k in keys:
        strings = any(np.asarray(p["outputs"][k]).dtype == object for p in parts if k in p["outputs"])
        pieces = []
        for p in parts:
            n = len(p["id"])
            if k in p["outputs"]:
                v = np.asarray(p["outputs"][k])
                pieces.append(v.astype(object) if strings else v.astype(float))
            else:
                pieces.append(np.full(n, "", dtype=object) if strings else np.full(n, math.nan))
        outputs[k] = np.concatenate(pieces)
    out["outputs"] = outputs
    return out


def status_codes(status) -> np.ndarray:
    """Point statuses (``"ok"``/``"failed"``, see :data:`POINT_STATUSES`) as uint8 codes 0/1."""
    return (np.asarray(status, dtype=object) != POINT_STATUSES[0]).astype(np.uint8)


def pack_shard(batch_id: str, cols: dict) -> bytes:
    """The NetCDF bytes of one shard holding ``cols`` (see :func:`columns_of_rows`).

    Per point: the task id (``point``, uint64), ``status`` (uint8 codes, see its attributes),
    ``elapsed`` and the numeric outputs in ``values`` (point, output); the string outputs as
    ``str_<name>``; the error texts of the failed points only (``error`` over ``failed``, the
    index of each failed point in ``failed_point``); the elastocap versions as the attribute
    ``elastocap_versions`` (JSON) and, if there are several, ``version`` (point) indexing it.
    """
    import xarray as xr

    n = len(cols["id"])
    numeric = [k for k, v in cols["outputs"].items() if np.asarray(v).dtype != object]
    strings = [k for k in cols["outputs"] if k not in numeric]
    values = np.empty((n, len(numeric)))
    for j, k in enumerate(numeric):
        values[:, j] = np.asarray(cols["outputs"][k], dtype=float)
    codes = status_codes(cols["status"])
    data = {
        "status": (
            "point",
            codes,
            {"flag_values": np.arange(len(POINT_STATUSES), dtype=np.uint8), "flag_meanings": " ".join(POINT_STATUSES)},
        ),
        "elapsed": ("point", np.asarray(cols["elapsed"], dtype=float), {"units": "s"}),
        "values": (("point", "output"), values),
    }
    failed = np.flatnonzero(codes != 0)
    if len(failed):
        data["failed_point"] = ("failed", failed.astype(np.int64))
        data["error"] = ("failed", np.asarray(cols["error"], dtype=object)[failed].astype(str).astype(object))
    version = np.asarray(cols["version"], dtype=object)
    if n and (version == version[0]).all():  # the usual case, without sorting a string per point
        versions, version_index = [str(version[0])], None
    else:
        versions, version_index = np.unique(version.astype(str), return_inverse=True)
        versions = versions.tolist()
    if len(versions) > 1:
        data["version"] = ("point", version_index.astype(np.uint8))
    for k in strings:
        data[f"str_{k}"] = ("point", np.array([str(v) for v in cols["outputs"][k]], dtype=object))
    coords = {"point": np.asarray(cols["id"], dtype=np.uint64), "output": np.array(numeric, dtype=object)}
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update(batch=batch_id, shard_format=SHARD_FORMAT, elastocap_versions=json.dumps(versions))
    return bytes(ds.to_netcdf(engine=NETCDF_ENGINE))


def unpack_shard(data: bytes) -> dict:
    """The content of a shard (either layout) as plain arrays: ``point`` (uint64 ids), output
    ``names``, ``status``, ``error`` and ``version`` (str per point), ``elapsed``, ``values``
    (point, output) and the string outputs."""
    import xarray as xr

    with xr.open_dataset(io.BytesIO(data), engine=NETCDF_ENGINE) as ds:
        ds = ds.load()
    n = ds.sizes.get("point", 0)
    point = ds["point"].values
    point = point.astype(np.uint64) if point.dtype.kind in "iu" else id_integers([str(p) for p in point])
    status = ds["status"].values
    if status.dtype.kind in "iu":  # codes (format 2)
        status = np.asarray(POINT_STATUSES, dtype=object)[status]
    error = np.full(n, "", dtype=object)
    if "failed_point" in ds:
        error[ds["failed_point"].values] = ds["error"].values
    elif "error" in ds:
        error = ds["error"].values.astype(object)
    if "elastocap_version" in ds:
        version = ds["elastocap_version"].values.astype(object)
    else:
        versions = np.asarray(json.loads(ds.attrs.get("elastocap_versions", '[""]')) or [""], dtype=object)
        version = versions[ds["version"].values] if "version" in ds else np.full(n, versions[0], dtype=object)
    names = [str(o) for o in ds["output"].values] if "output" in ds.coords else []
    return {
        "point": point,
        "names": names,
        "status": status,
        "error": error,
        "elapsed": ds["elapsed"].values,
        "version": version,
        "values": ds["values"].values if "values" in ds else np.empty((n, 0)),
        "strings": {name[4:]: ds[name].values for name in ds.data_vars if name.startswith("str_")},
    }


# ----------------------------------------------------------------------------- sweep.json
def spec_digest(spec_json: dict) -> str:
    """SHA-256 of a spec's JSON (keys sorted), as :meth:`SweepSpec.digest`."""
    return hashlib.sha256(json.dumps(spec_json, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def meta_of(spec: SweepSpec, **extra) -> bytes:
    """The content of ``sweep.json`` for ``spec``."""
    import time

    from .._version import __version__

    meta = {
        "format": STORE_FORMAT,
        "elastocap_version": __version__,
        "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "spec": spec.to_json(),
        "spec_sha256": spec.digest(),
        **extra,
    }
    return json.dumps(meta, indent=1).encode()


def load_meta(fs: StoreDir) -> dict:
    """The parsed ``sweep.json`` of the store ``fs``.

    Raises ``ValueError`` if it is not a store, :class:`DamagedStoreError` if its
    ``sweep.json`` is unreadable, not JSON, has no ``spec`` or one that differs from its SHA-256.
    """
    path = fs.path
    damaged = f"sweep store {str(path)!r} is damaged: {SPEC_FILE}"
    if not fs.exists(SPEC_FILE):
        if fs.exists(MANIFEST_FILE):
            raise DamagedStoreError(f"{damaged} is missing (its manifest is there).")
        raise ValueError(f"{str(path)!r} is not a sweep store (no {SPEC_FILE}).")
    try:
        meta = _loads(fs.read(SPEC_FILE))
    except OSError as exc:
        raise DamagedStoreError(f"{damaged} cannot be read ({exc.strerror or exc}).") from None
    except ValueError as exc:
        raise DamagedStoreError(f"{damaged} is not valid JSON ({str(exc)[:QUOTE_CHARS]}).") from None
    if not isinstance(meta, dict):
        raise DamagedStoreError(f"{damaged} is not a JSON object.")
    if "format" not in meta:
        raise DamagedStoreError(f"{damaged} has no `format`.")
    if meta.get("format") not in (STORE_FORMAT, LEGACY_FORMAT):
        raise ValueError(
            f"{str(path)!r} has store format {repr(meta.get('format'))[:QUOTE_CHARS]}, expected {STORE_FORMAT!r}."
        )
    if not isinstance(meta.get("spec"), dict):
        raise DamagedStoreError(f"{damaged} has no `spec`.")
    if "spec_sha256" in meta and meta["spec_sha256"] != spec_digest(meta["spec"]):
        raise DamagedStoreError(f"{damaged} holds a `spec` that differs from its recorded SHA-256.")
    return meta


def spec_of(fs: StoreDir, meta: dict) -> SweepSpec:
    """The :class:`SweepSpec` of a parsed ``sweep.json`` (:class:`DamagedStoreError` if it is not one)."""
    try:
        return SweepSpec.from_json(meta["spec"], legacy_ids=meta.get("format") == LEGACY_FORMAT)
    except (KeyError, TypeError, ValueError, AttributeError, RecursionError) as exc:
        raise DamagedStoreError(
            f"sweep store {str(fs.path)!r} is damaged: {SPEC_FILE} holds no valid `spec` "
            f"({type(exc).__name__}: {str(exc)[:QUOTE_CHARS]})."
        ) from None
