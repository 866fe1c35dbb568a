"""A damaged store is reported as damaged; a sweep that cannot start leaves no store behind."""

import json
import warnings

import numpy as np
import pytest

from elastocap.cli import main
from elastocap.sweep import load_sweep, run_sweep
from elastocap.sweep.engine import run_batch
from elastocap.sweep.spec import MAX_POINTS, SweepSpec, parse_param
from elastocap.sweep.store import MANIFEST_FILE, DamagedStoreError, SweepStore, read_manifest, scan_store

SPEC = SweepSpec("selftest", axes={"x": [-1.0, 0.5, 2.0], "y": [1.0, 3.0]})


def _store(path, batches=((0, 2), (2, 4), (4, 6))):
    pts = list(zip(SPEC.ids(), SPEC.iter_points()))
    with SweepStore.create(path, SPEC) as st:
        for a, b in batches:
            st.write_batch(f"b{a}", run_batch("elastocap.sweep.tasks:selftest_task", pts[a:b], {}))
    return pts


def test_truncated_shard_is_damage_not_finished_work(tmp_path):
    path = tmp_path / "s"
    pts = _store(path)
    shard = path / read_manifest(path)[0][1]["shard"]
    shard.write_bytes(shard.read_bytes()[:100])  # truncated, e.g. by a full disk or a bad copy
    records, damage = scan_store(path)
    assert len(records) == 2 and [d.points for d in damage] == [(pts[2][0], pts[3][0])]
    with pytest.warns(UserWarning, match="damaged.*2 point"):
        ds = load_sweep(path)
    assert list(ds.status.values.ravel()) == ["failed", "failed", "damaged", "damaged", "ok", "ok"]
    assert ds.attrs["n_damaged"] == 2 and "shard has 100 bytes" in ds.attrs["damage"]
    assert np.isnan(ds["sum"].values.ravel()[2:4]).all() and "resume" in ds.error.values.ravel()[2]
    with pytest.warns(UserWarning, match="2 point.*recomputed"):
        st = SweepStore.open(path, SPEC)
    with st:  # the damaged shard is set aside and its points are no longer finished
        assert set(st.finished()) == {pts[i][0] for i in (0, 1, 4, 5)}
        assert (path / "damaged" / shard.name).exists() and not shard.exists()
        assert len(read_manifest(path)[0]) == 2 and scan_store(path)[1] == []


def test_resume_recomputes_the_points_of_a_damaged_shard(tmp_path, capsys):
    path = tmp_path / "s"
    _store(path, batches=((0, 3),))  # half of the sweep
    shard = path / read_manifest(path)[0][0]["shard"]
    shard.unlink()
    assert main(["sweep", "--resume", "-o", str(path), "--workers", "1", "--json"]) == 1  # x = -1 fails
    captured = capsys.readouterr()
    report = json.loads(captured.out)
    assert report["n_run"] == 6 and report["n_damaged"] == 3 and report["n_skipped"] == 0
    assert "elastocap: warning: sweep store" in captured.err and "shard file missing" in captured.err
    assert "Traceback" not in captured.err
    ds = load_sweep(path)
    assert ds.attrs["n_ok"] == 4 and ds.attrs["n_failed"] == 2 and ds.attrs["n_damaged"] == 0


def test_a_rerun_batch_does_not_overwrite_the_shard_of_its_first_run(tmp_path):
    """retry_failed reruns a batch with the same id: its first shard stays as recorded."""
    path = tmp_path / "s"
    pts = _store(path, batches=((0, 2),))  # x = -1: both points failed
    rows = run_batch("elastocap.sweep.tasks:selftest_task", pts[0:2], {"sleep": 0.001})  # other bytes
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with SweepStore.open(path, SPEC) as st:
            st.write_batch("b0", rows)
        records, damage = scan_store(path)
        assert damage == [] and len({r["shard"] for r in records}) == 2
        assert load_sweep(path).attrs["n_damaged"] == 0


def test_garbled_manifest_line_in_the_middle_keeps_the_later_records(tmp_path):
    path = tmp_path / "s"
    _store(path)
    lines = (path / MANIFEST_FILE).read_bytes().splitlines(keepends=True)
    (path / MANIFEST_FILE).write_bytes(lines[0] + b"\x00\x00 not json\n" + lines[2])
    records, damage = scan_store(path)
    assert len(records) == 2 and str(damage[0]) == f"{MANIFEST_FILE} line 2: not valid JSON"
    with pytest.warns(UserWarning, match="line 2"):
        ds = load_sweep(path)
    assert ds.attrs["n_pending"] == 2 and ds.attrs["n_ok"] + ds.attrs["n_failed"] == 4
    with pytest.warns(UserWarning, match="damaged"):
        SweepStore.open(path, SPEC).close()
    assert (path / MANIFEST_FILE).read_bytes() == lines[0] + lines[2]  # rewritten without the bad line
    assert len(list((path / "shards").iterdir())) == 2  # the unlisted shard goes: its points run again


@pytest.mark.parametrize(
    "content, why",
    [
        ('{"format": "elastocap-sweep/1"}', "has no `spec`"),
        ('{"format": "elastocap-sweep/1", "spec": {"function": 3}}', "no valid `spec`"),
        ("not json at all", "is not valid JSON"),
        ("[1, 2]", "is not a JSON object"),
        ("{}", "has no `format`"),
    ],
)
def test_damaged_sweep_json_is_named_and_can_be_rebuilt(tmp_path, capsys, content, why):
    path = tmp_path / "s"
    _store(path)
    (path / "sweep.json").write_text(content)
    with pytest.raises(DamagedStoreError, match=why):
        load_sweep(path)
    assert main(["sweep", "--resume", "-o", str(path)]) == 2
    err = capsys.readouterr().err
    assert why in err and "--param/--points and --set values exactly" in err and len(err.splitlines()) == 1
    with pytest.warns(UserWarning, match="Rebuilt"):  # resuming with the sweep's own spec repairs it
        st = SweepStore.open(path, SPEC)
    with st:
        assert len(st.finished()) == 6
    assert load_sweep(path).attrs["n_pending"] == 0


@pytest.mark.parametrize(
    "argv",
    [
        ["sweep", "nosuchtask", "--param", "x=1,2"],
        ["sweep", "no_such_module:f", "--param", "x=1,2"],
        ["sweep", "elastocap.sweep.tasks:no_such_function", "--param", "x=1,2"],
        ["sweep", "selftest", "--param", "x=1,2", "--scheduler", "tcp://127.0.0.1:9"],
    ],
)
def test_a_sweep_that_cannot_start_leaves_no_store(tmp_path, monkeypatch, capsys, argv):
    from elastocap.sweep import engine

    monkeypatch.setattr(engine, "SCHEDULER_TIMEOUT", 0.5)
    store = tmp_path / "s"
    assert main([*argv, "-o", str(store), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("elastocap: error:") and len(err.splitlines()) == 1
    assert not store.exists()


@pytest.mark.parametrize(
    "text, why",
    [
        ("x=linspace:0:1:1000000000000", f"at most {MAX_POINTS}"),
        ("x=logspace:0:1:1e12", f"at most {MAX_POINTS}"),
        ("x=arange:0:1:1e-13", f"at most {MAX_POINTS}"),
        ("x=arange:0:10:0", "STEP != 0"),
        ("x=arange:0:inf", "finite"),
        ("x=linspace:0:nan:3", "finite"),
        ("x=logspace:0:400:3", "overflow"),
        ("x=geomspace:0:1:3", "same sign"),
    ],
)
def test_grid_axes_are_sized_before_numpy_allocates_them(text, why):
    with pytest.raises(ValueError, match=why):
        parse_param(text)


def test_a_point_parameter_that_is_also_fixed_is_refused_not_failed_at_every_point():
    with pytest.raises(ValueError, match="`sleep` is both a parameter of a point and a fixed argument"):
        SweepSpec("selftest", points=[{"x": 1.0, "sleep": 0.0}], fixed={"sleep": 0.0})


def test_recorded_failures_do_not_print_dask_tracebacks(tmp_path, capfd):
    """A failing point and a lost batch are in the store; stderr (workers included) stays clean."""
    import dask

    pts = [{"x": -1.0}, {"x": 1.0}, {"x": 2.0, "crash": True}]
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # resource warnings of the killed worker are not the point
        rep = run_sweep("selftest", points=pts, store=tmp_path / "s", workers=1, progress=False)
    assert rep.n_failed == 2 and rep.n_failed_total == 2 and not rep.complete
    err = capfd.readouterr().err
    assert "Traceback" not in err and "Compute Failed" not in err and "marked as failed" not in err, err


# ----------------------------------------------------------------------------- damage of any kind
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@pytest.fixture(scope="module")
def pristine(tmp_path_factory):
    path = tmp_path_factory.mktemp("pristine") / "s"
    _store(path)
    return path


@pytest.fixture(scope="module")
def scheduler():
    from dask.distributed import LocalCluster

    with LocalCluster(
        n_workers=1, processes=False, threads_per_worker=1, dashboard_address=":0", silence_logs=50
    ) as cluster:
        yield cluster.scheduler_address


damage = st.tuples(
    st.sampled_from(["sweep.json", MANIFEST_FILE, "shard 0", "shard 1", "shard 2"]),
    st.sampled_from(["truncate", "flip", "delete", "append", "replace", "insert"]),
    st.integers(0, 10**6),
    st.integers(1, 255),
    st.binary(min_size=1, max_size=40),
)


def _damage(path, target, op, at, xor, junk):
    if target.startswith("shard"):
        file = path / read_manifest(path)[0][int(target[-1])]["shard"]
    else:
        file = path / target
    data = file.read_bytes()
    k = at % max(len(data), 1)
    if op == "delete":
        file.unlink()
        return
    new = {
        "truncate": data[:k],
        "flip": data[:k] + bytes([data[k] ^ xor]) + data[k + 1 :] if data else junk,
        "append": data + junk,
        "replace": junk,
        "insert": data[:k] + junk + data[k:],
    }[op]
    file.write_bytes(new)


def _truth_holds(ds):
    """Every point the store calls ok carries exactly the values its parameters give."""
    x, y = np.meshgrid(ds.x.values, ds.y.values, indexing="ij")
    ok = ds.status.values == "ok"
    assert (x[ok] >= 0).all() and set(np.unique(ds.status.values)) <= {"ok", "failed", "pending", "damaged"}
    if not ok.any():  # nothing loaded, maybe not even an output variable
        return
    np.testing.assert_array_equal(ds["sum"].values[ok], (x + y)[ok])
    np.testing.assert_array_equal(ds["product"].values[ok], (x * y)[ok])
    assert (ds.status.values[x < 0] != "ok").all()


@settings(
    max_examples=15,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(damage)
def test_any_damage_is_reported_never_taken_for_results(pristine, scheduler, tmp_path_factory, change):
    import shutil

    path = tmp_path_factory.mktemp("damaged") / "s"
    shutil.copytree(pristine, path)
    _damage(path, *change)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            ds = load_sweep(path)
        except ValueError as exc:  # a damaged or foreign sweep.json: named, one line
            assert "sweep.json" in str(exc) and "\n" not in str(exc)
        else:
            _truth_holds(ds)
    import contextlib
    import io

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(["sweep", "--resume", "-o", str(path), "--scheduler", scheduler, "--json"])
    assert rc in (1, 2) and "Traceback" not in err.getvalue(), err.getvalue()  # x < 0 always fails
    if rc == 1:  # resumed: every point recomputed or kept, and all true
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # nothing damaged is left
            ds = load_sweep(path)
        assert ds.attrs["n_pending"] == 0 and ds.attrs["n_damaged"] == 0 and ds.attrs["n_failed"] == 2
        _truth_holds(ds)
    else:
        assert "sweep.json" in err.getvalue() and len(err.getvalue().splitlines()) == 1
