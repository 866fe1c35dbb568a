"""A sweep on a dask cluster in separate processes (``dask scheduler`` + ``dask worker``, loopback).

Marked slow (~15 s: three interpreters start); run with ``pytest -m slow tests/test_sweep_remote.py``.
"""

import contextlib
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from elastocap.sweep import load_sweep, run_sweep

START_TIMEOUT = 20.0


def _dask(*args):
    return subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_" + args[0], *args[1:]],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )


@contextlib.contextmanager
def _remote_cluster(tmp_path):
    """``(address, processes)`` of a scheduler and a two-process worker, killed at the end."""
    sched_file = tmp_path / "scheduler.json"
    procs = [
        _dask(
            "scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            "--dashboard-address",
            ":0",
            "--scheduler-file",
            str(sched_file),
        )
    ]
    try:
        t0 = time.monotonic()
        while not sched_file.exists():
            assert procs[0].poll() is None and time.monotonic() - t0 < START_TIMEOUT, "no scheduler"
            time.sleep(0.05)
        time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        procs.append(
            _dask("worker", address, "--nworkers", "2", "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1")
        )
        from dask.distributed import Client

        with Client(address, timeout=START_TIMEOUT) as c:
            c.wait_for_workers(2, timeout=START_TIMEOUT)
        yield address, procs
    finally:
        for p in reversed(procs):
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


@pytest.fixture
def remote_scheduler(tmp_path):
    with _remote_cluster(tmp_path) as (address, _):
        yield address


@pytest.mark.slow
def test_separate_process_cluster_matches_local_run(tmp_path, remote_scheduler):
    grid = {"gamma": [1.0, 30.0, 100.0], "hinf": [0.5, 3.0, 7.5]}
    rep = run_sweep("equilibria", grid=grid, store=tmp_path / "r", scheduler=remote_scheduler, batch_size=2)
    assert rep.workers == 2 and rep.n_run == 9 and rep.n_failed == 0
    run_sweep("equilibria", grid=grid, store=tmp_path / "l", workers=1)
    a, b = load_sweep(tmp_path / "r"), load_sweep(tmp_path / "l")
    for k in a.data_vars:
        if k != "elapsed":
            np.testing.assert_array_equal(a[k].values, b[k].values, err_msg=k)
    np.testing.assert_array_equal(a.n_equilibria.sel(gamma=100.0).values, [0, 1, 3])


@pytest.mark.slow
def test_a_scheduler_that_dies_mid_sweep_leaves_the_rest_pending(tmp_path):
    """The remote scheduler killed while batches run: dask closes the client once it cannot reconnect
    and its futures never finish -- the sweep waited for ever.  It now stops with one warning, the
    finished points saved, those in flight pending (not failed), no dask log line; a resume (here on a
    local cluster) runs exactly the rest."""
    import threading
    import warnings

    grid = {"x": list(range(40)), "sleep": [0.5]}
    with _remote_cluster(tmp_path) as (address, procs):
        killer = threading.Timer(3.0, lambda: os.killpg(procs[0].pid, signal.SIGKILL))
        killer.start()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            t0 = time.monotonic()
            rep = run_sweep("selftest", grid=grid, store=tmp_path / "s", scheduler=address, batch_size=2)
        killer.cancel()
    assert time.monotonic() - t0 < 120
    said = [str(w.message) for w in caught if "sweep stopped" in str(w.message)]
    assert len(said) == 1 and "connection to the scheduler" in said[0], [str(w.message) for w in caught]
    ds = load_sweep(tmp_path / "s")
    status = ds.status.values.ravel()
    assert 0 < int((status == "ok").sum()) < 40 and set(status) <= {"ok", "pending"}
    assert rep.n_pending == int((status == "pending").sum()) and not rep.complete
    done = run_sweep(store=tmp_path / "s", resume=True, workers=2)
    assert done.n_run == rep.n_pending and done.n_failed == 0
    assert set(load_sweep(tmp_path / "s").status.values.ravel()) == {"ok"}
