"""The memo of expensive computations and the local parallel runner of ``elastocap paper``."""

import math
import os

import numpy as np
import pytest

from elastocap._cache import ComputationError, Memo, compute, resolve, spec, using
from elastocap._parallel import Task, compute_spec, run_tasks

CALLS = []


def square(x, offset=0.0):
    CALLS.append(x)
    return x * x + offset


def fails(x):
    raise ArithmeticError(f"no result for {x}")


def pid_and_value(s):
    """Reads a spec from the memo of the process it runs in."""
    return os.getpid(), compute(s.func, *s.args, **dict(s.kwargs))


def test_equal_arguments_give_equal_specs():
    a = spec(square, np.float64(2.0), offset=np.array([1.0, 2.0]))
    b = spec(square, 2.0, offset=[1.0, 2.0])
    assert a == b and hash(a) == hash(b)
    assert spec(square, 2.0) != spec(square, 3.0)
    assert a.label == "square(2, offset=(1, 2))"
    long = spec(square, tuple(range(10)))
    assert long.label == "square((10 values 0..9))"


def test_specs_reject_unhashable_arguments_and_local_functions():
    with pytest.raises(ValueError, match="hashable"):
        spec(square, {1, 2})
    with pytest.raises(ValueError, match="module-level"):
        spec(lambda x: x, 1.0)


def test_memo_computes_once_and_counts():
    CALLS.clear()
    memo = Memo()
    with using(memo):
        assert compute(square, 3.0) == 9.0
        assert compute(square, 3.0) == 9.0
        assert resolve({"a": spec(square, 3.0), "b": spec(square, 4.0)}) == {"a": 9.0, "b": 16.0}
    assert CALLS == [3.0, 4.0]
    assert memo.computed[spec(square, 3.0)] == 1 and memo.hits[spec(square, 3.0)] == 2
    assert len(memo) == 2


def test_memo_keeps_an_error_and_does_not_recompute():
    memo = Memo()
    s = spec(fails, 1.0)
    with using(memo):
        with pytest.raises(ArithmeticError):
            compute(fails, 1.0)
        with pytest.raises(ComputationError, match=r"fails\(1\) failed: ArithmeticError: no result for 1"):
            compute(fails, 1.0)
    assert memo.computed[s] == 1 and memo.error(s).startswith("ArithmeticError")


@pytest.mark.parametrize("jobs", [1, 2])
def test_runner_largest_first_results_in_memo_and_errors_reported(jobs):
    memo = Memo()
    units = [spec(square, float(x)) for x in (1, 2, 3)] + [spec(fails, 0.0)]
    tasks = [Task(s, compute_spec, (s,), cost=float(k)) for k, s in enumerate(units)]
    # a dependent task that reads a stored result in its worker, and one that reads the failed one
    tasks.append(Task("reader", pid_and_value, (units[2],), cost=10.0, needs=(units[2],)))
    tasks.append(Task("broken reader", pid_and_value, (units[3],), cost=10.0, needs=(units[3],)))
    order = []
    out = run_tasks(tasks, jobs=jobs, memo=memo, on_done=lambda t, o: order.append(t.key))
    assert memo.get(units[1]) == 4.0 and memo.get(units[2]) == 9.0
    assert out[units[3]].error.startswith("ArithmeticError: no result for 0")
    assert out["reader"].value[1] == 9.0
    assert "ComputationError" in out["broken reader"].error
    assert all(memo.computed[s] == 1 for s in units)
    if jobs == 1:  # in one process the order is exactly: largest cost first among the ready tasks
        assert order == [units[3], "broken reader", units[2], "reader", units[1], units[0]]
        assert out["reader"].value[0] == os.getpid()
    else:
        assert out["reader"].value[0] != os.getpid()


def test_runner_checks_jobs_and_keys():
    with pytest.raises(ValueError, match="jobs"):
        run_tasks([], jobs=0)
    t = Task("same", compute_spec, (spec(square, 1.0),))
    with pytest.raises(ValueError, match="unique"):
        run_tasks([t, t], jobs=1)
    assert math.isclose(run_tasks([t], jobs=1)["same"].value, 1.0)


# ----------------------------------------------------------------------------- process lifetime
def siblings(_):
    """The number of worker processes of this worker's parent (the runner)."""
    import psutil

    return len(psutil.Process(os.getppid()).children())


def test_never_more_workers_than_tasks_and_at_most_max_jobs(tmp_path, capsys):
    from elastocap._parallel import MAX_JOBS
    from elastocap.cli import main

    tasks = [Task(i, siblings, (i,)) for i in range(3)]
    out = run_tasks(tasks, jobs=MAX_JOBS)  # at most 3 processes for 3 tasks, not 256
    assert max(o.value for o in out.values()) <= 3 and all(o.error is None for o in out.values())
    for bad in (MAX_JOBS + 1, 2.5, True):
        with pytest.raises(ValueError, match=f"`jobs` must be an integer from 1 to {MAX_JOBS}"):
            run_tasks(tasks, jobs=bad)
    assert main(["paper", "-o", str(tmp_path / "p"), "--jobs", "400"]) == 2
    err = capsys.readouterr().err
    assert f"--jobs must be an integer from 1 to {MAX_JOBS}" in err and not (tmp_path / "p").exists()


_ORPHANS = """
import os, sys, time
import elastocap._parallel as par
from elastocap._parallel import Task, run_tasks

def sleeper(i):
    with open(os.path.join(sys.argv[1], f"worker-{i}"), "w") as fh:
        fh.write(str(os.getpid()))
    time.sleep(120)

if sys.argv[2] == "poll-only":  # the portable watchdog alone, as where prctl does not exist
    par._prctl_deathsig = lambda sig: False
run_tasks([Task(i, sleeper, (i,)) for i in range(2)], jobs=2)
"""


def _alive(pid: int) -> bool:
    import psutil

    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


@pytest.mark.parametrize("sig, how", [("SIGKILL", "prctl"), ("SIGTERM", "prctl"), ("SIGKILL", "poll-only")])
def test_workers_exit_within_seconds_of_their_parents_death(tmp_path, sig, how):
    """A killed ``elastocap paper`` left its forked workers alive: now they follow their parent."""
    import signal
    import subprocess
    import sys
    import time

    proc = subprocess.Popen([sys.executable, "-c", _ORPHANS, str(tmp_path), how])
    try:
        deadline = time.monotonic() + 60
        while len(list(tmp_path.glob("worker-*"))) < 2:
            assert proc.poll() is None and time.monotonic() < deadline, "the workers never started"
            time.sleep(0.05)
        time.sleep(0.1)
        workers = [int(p.read_text()) for p in tmp_path.glob("worker-*")]
        os.kill(proc.pid, getattr(signal, sig))
        proc.wait(timeout=10)
        deadline = time.monotonic() + 5  # the poll-only watchdog checks every PARENT_POLL = 0.5 s
        alive = workers
        while alive and time.monotonic() < deadline:
            alive = [w for w in alive if _alive(w)]
            time.sleep(0.05)
        assert not alive, f"workers {alive} outlived their parent ({sig}, {how})"
    finally:
        for p in tmp_path.glob("worker-*"):
            try:
                os.kill(int(p.read_text()), signal.SIGKILL)
            except (ProcessLookupError, ValueError):
                pass
        if proc.poll() is None:
            proc.kill()
