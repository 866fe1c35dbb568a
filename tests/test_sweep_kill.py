"""SIGKILL a running ``elastocap sweep`` process, resume it, count executions."""

import os
import signal
import subprocess
import sys
import time

from elastocap.sweep import load_sweep, run_sweep
from elastocap.sweep.spec import parse_param, point_id
from elastocap.sweep.store import read_manifest
from elastocap.sweep.tasks import SELFTEST_LOG_ENV

N = 60
PARAM = f"x=linspace:0:1:{N}"
KILL_AFTER = 6  # finished points seen in the manifest before the kill
TIMEOUT = 25.0
FIXED = {"sleep": 0.1}  # the --set of the sweep: part of every task id


def _logged_ids(log):
    if not log.exists():
        return []
    return [point_id("selftest", {"x": float(line.split()[0])}, FIXED) for line in log.read_text().splitlines()]


def test_sigkill_then_resume_runs_every_task_exactly_once(tmp_path, monkeypatch):
    store, log1, log2 = tmp_path / "store", tmp_path / "run1.log", tmp_path / "run2.log"
    env = dict(os.environ, **{SELFTEST_LOG_ENV: str(log1)})
    cmd = [
        sys.executable,
        "-m",
        "elastocap",
        "sweep",
        "selftest",
        "--param",
        PARAM,
        "--set",
        "sleep=0.1",
        "-o",
        str(store),
        "--workers",
        "2",
        "--batch-size",
        "1",
        "--no-progress",
    ]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    try:
        t0 = time.monotonic()
        while sum(len(r["points"]) for r in read_manifest(store)[0]) < KILL_AFTER:
            assert proc.poll() is None, f"sweep ended before the kill: {proc.stderr.read().decode()}"
            assert time.monotonic() - t0 < TIMEOUT, "sweep made no progress"
            time.sleep(0.02)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait()
        time.sleep(0.5)  # the killed driver's workers notice that their parent is gone
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # whatever of our process group is left
        except ProcessLookupError:
            pass
    assert proc.returncode == -signal.SIGKILL
    before = {pid for rec in read_manifest(store)[0] for pid in rec["points"]}
    assert KILL_AFTER <= len(before) < N, "the kill came too late to test anything"
    partial = load_sweep(store)
    assert partial.attrs["n_ok"] == len(before) and partial.attrs["n_pending"] == N - len(before)

    monkeypatch.setenv(SELFTEST_LOG_ENV, str(log2))
    report = run_sweep(store=store, resume=True, workers=2)
    assert report.n_skipped == len(before) and report.n_run == N - len(before) and report.n_failed == 0

    all_ids = [point_id("selftest", {"x": x}, FIXED) for x in parse_param(PARAM)[1]]
    recorded = [pid for rec in read_manifest(store)[0] for pid in rec["points"]]
    assert sorted(recorded) == sorted(all_ids)  # every task present exactly once
    rerun = _logged_ids(log2)
    assert not set(rerun) & before  # no finished task ran again
    assert sorted(rerun) == sorted(set(all_ids) - before)  # the rest ran exactly once on resume
    assert set(_logged_ids(log1)) >= before  # sanity: the log does count executions
    ds = load_sweep(store)
    assert ds.attrs["n_ok"] == N and (ds["sum"].values == ds.x.values).all()
