"""The sweep store: shards + manifest, repair after a kill, locking (no cluster needed)."""

import json
import math

import numpy as np
import pytest

from elastocap.sweep import load_sweep
from elastocap.sweep.engine import run_batch
from elastocap.sweep.spec import SweepSpec
from elastocap.sweep.store import MANIFEST_FILE, SweepStore, read_manifest

SPEC = SweepSpec("selftest", axes={"x": [-1.0, 0.5, 2.0], "y": [1.0, 3.0]})


def _write(store, pts):
    rows = run_batch("elastocap.sweep.tasks:selftest_task", pts, {})
    return store.write_batch("b" + pts[0][0], rows)


def _points(spec):
    return list(zip(spec.ids(), spec.iter_points()))


def test_write_and_load_roundtrip(tmp_path):
    pts = _points(SPEC)
    with SweepStore.create(tmp_path / "s", SPEC) as st:
        _write(st, pts[:4])
        _write(st, pts[4:])
    ds = load_sweep(tmp_path / "s")
    assert ds.sizes == {"x": 3, "y": 2} and ds.attrs["function"] == "selftest"
    x, y = np.meshgrid(ds.x, ds.y, indexing="ij")
    ok = x >= 0
    np.testing.assert_array_equal(ds["sum"].values[ok], (x + y)[ok])
    np.testing.assert_array_equal(ds["product"].values[ok], (x * y)[ok])
    assert np.isnan(ds["sum"].values[~ok]).all()
    assert (ds.status.values[~ok] == "failed").all() and (ds.status.values[ok] == "ok").all()
    assert all("x < 0" in e for e in ds.error.values[~ok]) and all(e == "" for e in ds.error.values[ok])
    assert ds.attrs["n_failed"] == 2 and ds.attrs["n_ok"] == 4 and ds.attrs["n_pending"] == 0
    assert ds["sum"].attrs["description"] == "x + y"


def test_partial_store_loads_with_pending(tmp_path):
    pts = _points(SPEC)
    with SweepStore.create(tmp_path / "s", SPEC) as st:
        _write(st, pts[2:3])
    ds = load_sweep(tmp_path / "s")
    assert ds.attrs["n_pending"] == 5 and ds.status.values.ravel()[2] == "ok"
    assert ds["sum"].values.ravel()[2] == pts[2][1]["x"] + pts[2][1]["y"]


def test_repair_after_kill_torn_line_and_orphan_shard(tmp_path):
    path = tmp_path / "s"
    pts = _points(SPEC)
    with SweepStore.create(path, SPEC) as st:
        _write(st, pts[:2])
        good_size = (path / MANIFEST_FILE).stat().st_size
    # a kill in the middle of the next batch: its shard exists, its manifest line is torn
    (path / "shards" / "borphan.nc").write_bytes(b"half a netcdf file")
    (path / "shards" / ".tmp-x-1.nc").write_bytes(b"")
    with open(path / MANIFEST_FILE, "ab") as fh:
        fh.write(b'{"batch": "borphan", "shard": "shards/borph')
    records, size = read_manifest(path)
    assert len(records) == 1 and size == good_size  # the torn line is ignored when reading
    assert load_sweep(path).attrs["n_ok"] + load_sweep(path).attrs["n_failed"] == 2
    with SweepStore.open(path, SPEC) as st:  # resume repairs
        assert (path / MANIFEST_FILE).stat().st_size == good_size
        assert sorted(f.name for f in (path / "shards").iterdir()) == [f"b{pts[0][0]}.nc"]
        assert set(st.finished()) == {pts[0][0], pts[1][0]}
        _write(st, pts[2:])  # appending after repair gives valid JSON lines
    lines = (path / MANIFEST_FILE).read_text().splitlines()
    assert [len(json.loads(line)["points"]) for line in lines] == [2, 4]
    assert load_sweep(path).attrs["n_pending"] == 0


def test_lock_and_spec_checks(tmp_path):
    path = tmp_path / "s"
    st = SweepStore.create(path, SPEC)
    with pytest.raises(ValueError, match="in use"):
        SweepStore.open(path)
    st.close()
    with pytest.raises(ValueError, match="already holds a sweep"):
        SweepStore.create(path, SPEC)
    other = SweepSpec("selftest", axes={"x": [1.0, 2.0]})
    with pytest.raises(ValueError, match="differs"):
        SweepStore.open(path, other)
    SweepStore.open(path, SPEC).close()
    with pytest.raises(ValueError, match="not a sweep store"):
        load_sweep(tmp_path)


def test_run_batch_records_errors_and_non_dict_results():
    rows = run_batch(lambda x: {"v": 1 / x} if x != 2 else [x], [("a", {"x": 0}), ("b", {"x": 1}), ("c", {"x": 2})], {})
    assert [r["status"] for r in rows] == ["failed", "ok", "failed"]
    assert rows[0]["error"].startswith("ZeroDivisionError") and "expected a dict" in rows[2]["error"]
    assert rows[1]["outputs"] == {"v": 1.0} and all(math.isfinite(r["elapsed"]) for r in rows)


def test_kill_at_every_byte_of_the_manifest_leaves_a_consistent_store(tmp_path):
    """Truncate the manifest at every length a kill could leave: a prefix of the records survives."""
    path = tmp_path / "s"
    pts = _points(SPEC)
    with SweepStore.create(path, SPEC) as st:
        for i in range(0, len(pts), 2):
            _write(st, pts[i : i + 2])
    full = (path / MANIFEST_FILE).read_bytes()
    ends = [i + 1 for i, b in enumerate(full) if b == ord("\n")]
    for cut in range(len(full) + 1):
        (path / MANIFEST_FILE).write_bytes(full[:cut])
        records, size = read_manifest(path)
        n_complete = sum(e <= cut for e in ends)
        assert len(records) == n_complete and size == (ends[n_complete - 1] if n_complete else 0)
        if any(abs(cut - e) <= 1 for e in [0, *ends]):  # loading is slower: only around line ends
            assert load_sweep(path).attrs["n_pending"] == len(pts) - 2 * n_complete
    with SweepStore.open(path, SPEC) as st:  # the last cut is the full file: nothing to repair
        assert len(st.finished()) == len(pts)
