"""Sweeps on dask.distributed: scheduler path == local run, failures, resume, equilibria."""

import math
import threading

import numpy as np
import pytest

from elastocap.sweep import load_sweep, run_sweep
from elastocap.sweep.store import read_manifest

GRID = {"x": [-2.0, -0.5, 0.0, 0.3, 1.0, 2.5, 4.0], "y": [1.0, 2.0, 3.0]}
EQ_GRID = {"gamma": [1.0, 10.0, 100.0], "hinf": [0.5, 2.5, 5.0, 7.0, 8.0, 9.0]}


@pytest.fixture(scope="module")
def cluster():
    from dask.distributed import LocalCluster

    with LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=":0", host="127.0.0.1", silence_logs=50
    ) as c:
        yield c


def _outputs(ds):
    return {k: ds[k].values for k in ds.data_vars if k != "elapsed"}


def _assert_same(a, b):
    assert set(a.data_vars) == set(b.data_vars)
    for k, v in _outputs(a).items():
        np.testing.assert_array_equal(v, b[k].values, err_msg=k)


def test_scheduler_address_matches_local_run_selftest(tmp_path, cluster):
    assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
    local = run_sweep("selftest", grid=GRID, store=tmp_path / "local", workers=2, batch_size=2)
    remote = run_sweep(
        "selftest", grid=GRID, store=tmp_path / "remote", scheduler=cluster.scheduler_address, batch_size=5
    )
    assert local.scheduler == "local" and remote.scheduler == cluster.scheduler_address
    assert remote.workers == 2 and local.workers == 2
    a, b = load_sweep(tmp_path / "local"), load_sweep(tmp_path / "remote")
    _assert_same(a, b)
    # a failing point does not stop the others, and its error is recorded
    bad = np.broadcast_to(a.x.values[:, None] < 0, a.status.shape)
    assert local.n_failed == 2 * 3 == a.attrs["n_failed"] and local.n_run == 21
    assert (a.status.values[bad] == "failed").all() and (a.status.values[~bad] == "ok").all()
    assert all("fails on purpose" in e for e in a.error.values[bad])
    xx, yy = np.meshgrid(a.x, a.y, indexing="ij")
    np.testing.assert_array_equal(a["sum"].values[~bad], (xx + yy)[~bad])
    np.testing.assert_array_equal(a["sin_x"].values[~bad], np.sin(xx)[~bad])


def test_equilibria_scheduler_matches_local_and_statics(tmp_path, cluster):
    from elastocap import statics

    local = run_sweep("equilibria", grid=EQ_GRID, store=tmp_path / "l", workers=2, batch_size=5)
    run_sweep("equilibria", grid=EQ_GRID, store=tmp_path / "r", scheduler=cluster.scheduler_address)
    a, b = load_sweep(tmp_path / "l"), load_sweep(tmp_path / "r")
    assert local.n_failed == 0 and local.n_batches == 4
    _assert_same(a, b)
    for g in EQ_GRID["gamma"]:
        for h in EQ_GRID["hinf"]:
            p = a.sel(gamma=g, hinf=h)
            eqs = statics.equilibria(g, h)
            assert int(p.n_equilibria) == len(eqs) and bool(p.flooded) == statics.flooded(g, h)
            for k in range(3):
                if k < len(eqs):
                    assert float(p[f"r_m_{k}"]) == eqs[k].r_m and float(p[f"force_{k}"]) == eqs[k].force
                    assert float(p[f"stable_{k}"]) == float(eqs[k].stable)
                    assert float(p[f"contact_{k}"]) == float(eqs[k].contact) == float(eqs[k].c > 0)
                    # eq:AdhesForce, second form, from the stored r_m and h_m: an independent identity
                    rm, hm = float(p[f"r_m_{k}"]), float(p[f"h_m_{k}"])
                    assert math.isclose(float(p[f"force_{k}"]), 2 * math.pi / g * (hm - h) / math.log(rm), rel_tol=1e-8)
                else:
                    assert all(
                        np.isnan(float(p[f"{v}_{k}"])) for v in ("r_m", "h_m", "c", "force", "stable", "contact")
                    )
    # the paper's numbers: three equilibria at Gamma = 100 for 6.7086 < H_inf < 8.3427, one at Gamma = 1
    np.testing.assert_array_equal(a.n_equilibria.sel(gamma=100.0).values, [0, 1, 1, 3, 3, 1])
    # ... none at Gamma = 100 below 2.1838 nor at Gamma = 1 below 0.6757, one at Gamma = 1 above
    np.testing.assert_array_equal(a.n_equilibria.sel(gamma=1.0).values, [0, 1, 1, 1, 1, 1])
    assert "absent" in a["r_m_2"].attrs["description"]


def test_resume_recomputes_nothing_and_retry_failed(tmp_path, cluster):
    path = tmp_path / "s"
    first = run_sweep("selftest", grid=GRID, store=path, scheduler=cluster.scheduler_address)
    again = run_sweep("selftest", grid=GRID, store=path, scheduler=cluster.scheduler_address, resume=True)
    assert first.n_run == 21 and again.n_run == 0 and again.n_skipped == 21 and again.n_batches == 0
    assert again.workers == 0  # nothing to do: no cluster contacted
    retry = run_sweep(store=path, scheduler=cluster.scheduler_address, resume=True, retry_failed=True)
    assert retry.n_run == 6 and retry.n_failed == 6  # still failing, recorded again, last record wins
    records, _ = read_manifest(path)
    assert sum(len(r["points"]) for r in records) == 27
    ds = load_sweep(path)
    assert ds.attrs["n_failed"] == 6 and ds.attrs["n_ok"] == 15
    with pytest.raises(ValueError, match="already holds"):
        run_sweep("selftest", grid=GRID, store=path, scheduler=cluster.scheduler_address)
    with pytest.raises(ValueError, match="differs"):
        run_sweep("selftest", grid={"x": [1.0]}, store=path, scheduler=cluster.scheduler_address, resume=True)


def test_list_sweep_with_fixed_arguments(tmp_path, cluster):
    pts = [{"x": 1.0, "y": 2.0}, {"x": -1.0}, {"x": 3.0, "y": 0.5}]
    run_sweep("selftest", points=pts, fixed={"sleep": 0.0}, store=tmp_path / "s", scheduler=cluster.scheduler_address)
    ds = load_sweep(tmp_path / "s")
    assert ds.sizes["task"] == 3 and ds.attrs["kind"] == "list"
    np.testing.assert_array_equal(ds["product"].values, [2.0, np.nan, 1.5])
    assert list(ds.status.values) == ["ok", "failed", "ok"]
    np.testing.assert_array_equal(ds.x.values, [1.0, -1.0, 3.0])
    assert np.isnan(ds.y.values[1])


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(grid=GRID), "function"),
        (dict(function="selftest", grid=GRID, workers=0), "workers"),
        (dict(function="selftest", grid=GRID, scheduler="localhost:8786"), "scheduler"),
        (dict(function="selftest", grid=GRID, scheduler="tcp://127.0.0.1:1", workers=2), "either"),
        (dict(function="selftest", grid=GRID, batch_size=0), "batch_size"),
        (dict(function="nosuchtask", grid=GRID), "unknown sweep function"),
        (dict(resume=True), "no sweep to resume"),
    ],
)
def test_bad_arguments(tmp_path, kwargs, match):
    with pytest.raises(ValueError, match=match):
        run_sweep(store=tmp_path / "s", **kwargs)


def test_simulate_sweep_relaxes_to_the_static_force(tmp_path, cluster):
    pytest.importorskip("elastocap.dynamics")
    from elastocap import dynamics, statics

    pts = [{"gamma": 1.0, "hinf": 2.0}, {"gamma": 10.0, "hinf": 5.0}, {"gamma": 1.0, "hinf": 0.2}]
    rep = run_sweep(
        "simulate",
        points=pts,
        fixed={"t_end": 10.0, "mesh": 60},
        store=tmp_path / "s",
        scheduler=cluster.scheduler_address,
    )
    ds = load_sweep(tmp_path / "s")
    assert rep.n_failed == 1 and list(ds.status.values) == ["ok", "ok", "failed"]
    assert "floods" in ds.error.values[2]  # pi*H_inf < 1: simulate refuses, the sweep goes on
    direct = dynamics.simulate(1.0, 2.0, 10.0, mesh=60)
    assert float(ds.force[0]) == float(direct.force[-1]) and ds.run_status.values[0] == direct.status
    for i in (0, 1):
        (eq,) = statics.equilibria(pts[i]["gamma"], pts[i]["hinf"])
        assert math.isclose(float(ds.force[i]), eq.force, rel_tol=1e-4)  # t = 10 >> 1/|sigma|
        assert math.isclose(float(ds.r_m[i]), eq.r_m, rel_tol=1e-4)
    assert (ds.t_final.values[:2] == 10.0).all() and (ds.success.values[:2] == 1).all()
    assert ds.nsteps.values[0] > 0 and ds.wall_time.values[0] > 0


def test_worker_crash_loses_only_its_batch(tmp_path):
    import dask

    pts = [{"x": 1.0, "sleep": 0.5}, {"x": 2.0, "crash": True}, {"x": 3.0}, {"x": 4.0, "sleep": 0.5}]
    # the crashing task is retried on a fresh worker `allowed-failures` times, then given up; a
    # few tasks are assigned to a worker ahead of time (too few to be queued at the scheduler:
    # dask's root-task queuing needs more than 2 per thread) and die with it, so every lost batch
    # is run once more alone: only the culprit is lost again
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        rep = run_sweep("selftest", points=pts, store=tmp_path / "s", workers=2, batch_size=1)
    ds = load_sweep(tmp_path / "s")
    assert rep.n_failed == 1 and list(ds.status.values) == ["ok", "failed", "ok", "ok"]
    assert ds.error.values[1].startswith("batch lost:")
    np.testing.assert_array_equal(ds["sum"].values, [1.0, np.nan, 3.0, 4.0])


def test_a_server_that_is_not_a_scheduler_is_a_value_error(tmp_path):
    """An HTTP reply read as a dask frame length asked numpy for 3 EiB: the CLI said "out of memory",
    exit 1, and the half-built client printed an ignored TimeoutError traceback 20 s later."""
    import gc
    import socket
    import sys

    server = socket.create_server(("127.0.0.1", 0))
    port = server.getsockname()[1]
    conns = []

    def answer():
        conn, _ = server.accept()
        conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
        conns.append(conn)  # kept open, as a server would

    thread = threading.Thread(target=answer, daemon=True)
    thread.start()
    unraisable = []
    hook, sys.unraisablehook = sys.unraisablehook, unraisable.append
    try:
        with pytest.raises(ValueError, match="is not a dask scheduler"):
            run_sweep("selftest", grid=GRID, store=tmp_path / "s", scheduler=f"tcp://127.0.0.1:{port}")
        gc.collect()
    finally:
        sys.unraisablehook = hook
        for c in [*conns, server]:
            c.close()
    assert unraisable == []
    assert not (tmp_path / "s").exists()


def test_unreachable_scheduler_is_a_value_error(tmp_path, monkeypatch):
    from elastocap.sweep import engine

    monkeypatch.setattr(engine, "SCHEDULER_TIMEOUT", 1)
    with pytest.raises(ValueError, match="not reachable"):
        run_sweep("selftest", grid=GRID, store=tmp_path / "s", scheduler="tcp://127.0.0.1:9")
    # the sweep never started: nothing is left behind that would block the corrected command
    assert not (tmp_path / "s").exists()
    report = run_sweep("selftest", grid=GRID, store=tmp_path / "s", workers=1)
    assert report.n_run == 21 and report.n_failed == report.n_failed_total == 6


def test_register_task_one_liner(tmp_path, cluster):
    from elastocap.sweep import TASKS, register_task

    def cube(a, shift=0.0):
        return {"cube": a**3 + shift}

    try:
        register_task("cube", cube, batch_size=3, outputs={"cube": "a^3 + shift"})
        rep = run_sweep(
            "cube",
            grid={"a": [1.0, 2.0, 3.0, 4.0]},
            fixed={"shift": 0.5},
            store=tmp_path / "s",
            scheduler=cluster.scheduler_address,
        )
    finally:
        TASKS.pop("cube", None)
    ds = load_sweep(tmp_path / "s")
    assert rep.n_batches == 2 and rep.n_failed == 0
    np.testing.assert_array_equal(ds["cube"].values, np.array([1.0, 2.0, 3.0, 4.0]) ** 3 + 0.5)
    with pytest.raises(ValueError, match="batch_size"):
        register_task("cube", cube, batch_size=0)
    with pytest.raises(ValueError, match="target"):
        register_task("cube", "no_colon")
    assert "cube" not in TASKS


def test_detachment_sweep_matches_direct_call(tmp_path, cluster):
    from elastocap.detachment import optimal_detachment

    pts = [{"gamma": 100.0, "hinf": 7.0}, {"gamma": 1.0, "hinf": 2.0}]
    rep = run_sweep("detachment", points=pts, store=tmp_path / "s", scheduler=cluster.scheduler_address)
    ds = load_sweep(tmp_path / "s")
    assert rep.n_failed == 1 and list(ds.status.values) == ["ok", "failed"]
    assert "no stable contacting equilibrium" in ds.error.values[1]  # Gamma = 1 never touches
    opt = optimal_detachment(100.0, 7.0)
    assert float(ds.work[0]) == opt.work and float(ds.yank_work[0]) == opt.yank_work
    w, wy = float(ds.work[0]), float(ds.yank_work[0])
    assert 0 < w < wy and math.isclose(float(ds.saving_vs_yank[0]), (wy - w) / wy, rel_tol=1e-12)
    # the optimum is the contact-loss point (the paper's statement), up to the plateau step
    assert math.isclose(float(ds.contact_loss_gamma[0]), 100.0 - float(ds.delta_gamma[0]), rel_tol=1e-6)
    assert ds.contact_loss_kind.values[0] in ("fold", "onset")


def test_a_remote_cluster_without_workers_is_waited_for_and_said_once(tmp_path, monkeypatch):
    """A scheduler with no worker: the sweep says once that it waits, then finishes when one joins."""
    import threading
    import warnings

    from dask.distributed import LocalCluster

    from elastocap.sweep import engine

    monkeypatch.setattr(engine, "NO_WORKERS_WARN_SECONDS", 1.0)
    with LocalCluster(
        n_workers=0, processes=True, threads_per_worker=1, dashboard_address=":0", host="127.0.0.1", silence_logs=50
    ) as c:
        joined = threading.Timer(4.0, lambda: c.scale(1))
        joined.start()
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                rep = run_sweep("selftest", grid=GRID, store=tmp_path / "s", scheduler=c.scheduler_address)
        finally:
            joined.cancel()
    said = [str(w.message) for w in caught if "no worker" in str(w.message)]
    assert len(said) == 1 and said[0].startswith("sweep waiting: the cluster has had no worker for"), said
    ds = load_sweep(tmp_path / "s")
    assert rep.n_run == ds.status.size == 21 and int((ds.status.values == "ok").sum()) == 15  # x < 0 fails on purpose
