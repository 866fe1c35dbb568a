"""Large sweeps stream (bounded memory, points saved as they finish) and Ctrl-C ends a sweep at once.

Before: a 1e6-point sweep planned every point and submitted every dask task up front (1.5 GB,
no point saved after 60 s, Ctrl-C took 48 s), and Ctrl-C while the local cluster started
printed 34-67 lines of the workers' tracebacks.  The bounds below have wide margins (the
machine may be loaded): they test the behaviour, benchmarks/sweep.py measures it.
"""

import json
import os
import signal
import subprocess
import sys
import time
import tracemalloc

import numpy as np
import psutil
import pytest

from elastocap.sweep import load_sweep
from elastocap.sweep.spec import SweepSpec, point_id

ELASTOCAP = [sys.executable, "-m", "elastocap"]
#: generous bounds (measured on 2 loaded cores: first point after 5-8 s, 185 MB, exit 0.3-1.8 s)
FIRST_POINT_S, DRIVER_MB, EXIT_S = 90.0, 600, 10.0


def _start(argv):
    return subprocess.Popen([*ELASTOCAP, *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)


def _shell_status(rc: int) -> int:
    """The status a shell reports: 128 + N for a process ended by signal N (Popen's ``-N``).  A
    Ctrl-C that lands while the interpreter shuts down (its handlers already restored) ends the
    process by SIGINT after it printed its line: the shell sees 130 either way."""
    return 128 - rc if rc < 0 else rc


def _ctrl_c(proc) -> tuple[int, str, float]:
    """What a terminal's Ctrl-C does (SIGINT to the whole foreground group): status, stderr, seconds to exit."""
    t0 = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)
    try:
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    took = time.monotonic() - t0
    return proc.returncode, proc.communicate()[1].decode(), took


def _left_in_session(sid: int, wait: float = 5.0) -> list:
    """Processes of the sweep's session still alive ``wait`` seconds after it ended."""
    deadline = time.monotonic() + wait
    while True:
        left = []
        for p in psutil.process_iter(["pid", "status"]):
            try:
                if os.getsid(p.pid) == sid and p.info["status"] != psutil.STATUS_ZOMBIE:
                    left.append(p.pid)
            except (ProcessLookupError, PermissionError):
                pass
        if not left or time.monotonic() > deadline:
            return left
        time.sleep(0.1)


def _workers_starting(proc, timeout=60.0) -> None:
    """Wait until the cluster's worker processes exist (they are importing now)."""
    driver, t0 = psutil.Process(proc.pid), time.monotonic()
    while time.monotonic() - t0 < timeout and proc.poll() is None:
        try:
            if any(
                "spawn_main" in " ".join(c.cmdline()) or c.ppid() != proc.pid  # spawned, or forked
                for c in driver.children(recursive=True)
            ):
                return
        except psutil.Error:
            pass
        time.sleep(0.01)
    raise AssertionError("the cluster never started")


@pytest.mark.parametrize("after", [0.0, 0.1, 0.2, 0.5, None])
def test_ctrl_c_while_the_cluster_starts_is_one_line_and_status_130(tmp_path, after):
    """SIGINT as the workers start (mid-import), a little later, and before any process started."""
    proc = _start(
        [
            "sweep",
            "selftest",
            "--param",
            "x=linspace:0:1:40",
            "--set",
            "sleep=0.05",
            "-o",
            str(tmp_path / "s"),
            "--workers",
            "2",
            "--no-progress",
        ]
    )
    if after is None:
        time.sleep(0.3)
    else:
        _workers_starting(proc)
        time.sleep(after)
    rc, err, took = _ctrl_c(proc)
    assert (_shell_status(rc), err) == (130, "elastocap: interrupted\n") and took < EXIT_S, (rc, err, took)
    assert _left_in_session(proc.pid) == []


def test_a_million_point_sweep_saves_points_at_once_in_bounded_memory_and_stops_on_ctrl_c(tmp_path):
    store = tmp_path / "s"
    proc = _start(
        [
            "sweep",
            "selftest",
            "--param",
            "x=linspace:0:1:1000",
            "--param",
            "y=linspace:0:1:1000",
            "-o",
            str(store),
            "--workers",
            "1",
            "--no-progress",
        ]
    )
    driver, t0, rss = psutil.Process(proc.pid), time.monotonic(), 0
    manifest = store / "manifest.jsonl"
    try:
        while not (manifest.exists() and manifest.stat().st_size):
            assert proc.poll() is None, proc.communicate()[1].decode()
            assert time.monotonic() - t0 < FIRST_POINT_S, "no point saved"
            rss = max(rss, driver.memory_info().rss)
            time.sleep(0.05)
        time.sleep(1.0)  # a few commits more
        rss = max(rss, driver.memory_info().rss)
    except BaseException:
        os.killpg(proc.pid, signal.SIGKILL)
        raise
    rc, err, took = _ctrl_c(proc)
    assert (_shell_status(rc), err) == (130, "elastocap: interrupted\n") and took < EXIT_S, (rc, err, took)
    assert rss < DRIVER_MB * 1e6, f"driver used {rss / 1e6:.0f} MB"
    assert _left_in_session(proc.pid) == []
    ds = load_sweep(store)
    ok = ds.status.values == "ok"
    assert ok.sum() == ds.attrs["n_ok"] > 0 and ds.attrs["n_pending"] == 10**6 - ds.attrs["n_ok"]
    x, y = np.meshgrid(ds.x.values, ds.y.values, indexing="ij")
    np.testing.assert_array_equal(ds["sum"].values[ok], (x + y)[ok])


def test_planning_a_million_points_holds_one_chunk_not_the_sweep(tmp_path):
    """The first batch is ready after hashing one chunk of task ids, in a few MB."""
    from elastocap.sweep import engine
    from elastocap.sweep.store import SweepStore

    spec = SweepSpec("selftest", axes={"x": list(np.linspace(0, 1, 1000)), "y": list(np.linspace(0, 1, 1000))})
    with SweepStore.create(tmp_path / "s", spec) as st:
        tracemalloc.start()
        try:
            plan = engine._Plan(st, retry_failed=False, batch_size=None)
            bid, chunk = plan.peek()
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
    assert peak < 8e6, f"{peak / 1e6:.1f} MB to plan the first batch"
    assert engine.PLAN_CHUNK <= plan.pending_seen < engine.PLAN_CHUNK + 1000 and not plan.hashed_all  # whole rows
    ((pid, params),) = chunk
    assert params == {"x": 0.0, "y": 0.0} and pid == point_id("selftest", params)
    assert json.dumps(params)  # plain Python numbers reach the task, not numpy scalars
    assert type(params["x"]) is float


@pytest.mark.parametrize("sig", ["SIGKILL", "SIGTERM"])
def test_the_workers_of_a_killed_sweep_exit_within_seconds(tmp_path, sig):
    store = tmp_path / "s"
    proc = _start(
        [
            "sweep",
            "selftest",
            "--param",
            "x=linspace:0:1:400",
            "--set",
            "sleep=0.2",
            "-o",
            str(store),
            "--workers",
            "2",
            "--no-progress",
        ]
    )
    t0 = time.monotonic()
    try:
        while not ((store / "manifest.jsonl").exists() and (store / "manifest.jsonl").stat().st_size):
            assert proc.poll() is None and time.monotonic() - t0 < FIRST_POINT_S, "no point saved"
            time.sleep(0.05)
        os.kill(proc.pid, getattr(signal, sig))  # the driver only, not its group
        proc.wait(timeout=30)
        assert _left_in_session(proc.pid, wait=5.0) == []
    finally:
        if proc.poll() is None:
            proc.kill()
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def test_the_first_ctrl_c_is_remembered_and_a_second_one_raises_at_once():
    from elastocap.sweep.ctrl_c import deferred_sigint

    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    with deferred_sigint() as flag:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.01)  # the handler runs in this thread at the next bytecode
        assert flag.pressed
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1.0)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    with pytest.raises(KeyboardInterrupt):
        flag.check()


def test_a_ctrl_c_landing_in_a_weakref_callback_still_stops_the_sweep(tmp_path, monkeypatch):
    """Python prints and drops an exception raised in a weakref callback (h5py runs some while a
    shard is packed): a Ctrl-C arriving there was lost and the sweep ran on to its end."""
    import weakref

    from elastocap.sweep import engine, run_sweep

    commit, state = engine._Run.commit, {"sent": False}

    class Anything:
        pass

    def commit_with_a_ctrl_c_inside_a_callback(self, bar=None):
        if self.parts and not state["sent"]:
            state["sent"] = True
            obj = Anything()
            ref = weakref.ref(obj, lambda _: (os.kill(os.getpid(), signal.SIGINT), time.sleep(0.01)))
            del obj  # the callback runs now; the signal handler runs inside it
            assert ref() is None
        commit(self, bar)

    monkeypatch.setattr(engine._Run, "commit", commit_with_a_ctrl_c_inside_a_callback)
    pts = [{"x": float(i), "sleep": 0.1} for i in range(60)]
    with pytest.raises(KeyboardInterrupt):
        run_sweep("selftest", points=pts, store=tmp_path / "s", workers=1, batch_size=1)
    assert state["sent"]
    ds = load_sweep(tmp_path / "s")
    assert 0 < ds.attrs["n_ok"] < 60 and ds.attrs["n_pending"] == 60 - ds.attrs["n_ok"]
