"""Run independent computations on local processes, largest first, with their results in a memo.

A :class:`Task` is a module-level function and its arguments, an estimated cost and the
:class:`~elastocap._cache.Spec` entries of the memo it reads (``needs``): it starts once
all of them are stored.  Tasks whose ``key`` is a Spec store their result in the memo
under that key (the expensive runs); the others only return a value (a figure file).

``jobs == 1`` runs everything in this process, in the same order; otherwise a
:class:`concurrent.futures.ProcessPoolExecutor` with ``min(jobs, number of tasks)`` workers
(forked on Linux, so they start without importing anything again; at most :data:`MAX_JOBS`)
runs them, and the memo entries a task needs travel to its worker with it.  The order never
changes a result: each task is a pure function of its arguments and of the entries it needs.
A task that raises (or whose worker dies) ends with its error; the others go on.

Workers never outlive this process: each one asks the kernel for SIGKILL when its parent dies
(``prctl(PR_SET_PDEATHSIG)`` on Linux) and, everywhere, watches its parent's pid from a thread,
exiting within :data:`PARENT_POLL` seconds of the parent's death (a SIGKILL or SIGTERM of
``elastocap paper`` included).
"""

from __future__ import annotations

import multiprocessing
import operator
import os
import signal
import sys
import threading
import time
import traceback
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass

from ._cache import Spec, active, using
from .sweep.limits import MAX_LOCAL_WORKERS

__all__ = ["Task", "Outcome", "run_tasks", "MAX_JOBS"]

#: traceback lines kept with an error
TRACEBACK_LIMIT = 4
#: most worker processes (the bound of ``sweep --workers``: a guard against typos such as --jobs 400)
MAX_JOBS = MAX_LOCAL_WORKERS
#: seconds between a worker's checks that its parent is alive (the portable watchdog)
PARENT_POLL = 0.5
#: ``prctl`` option: the signal a process gets when its parent dies (linux/prctl.h)
PR_SET_PDEATHSIG = 1


@dataclass(frozen=True)
class Task:
    """``func(*args)``; ``needs``: specs it reads from the memo; ``cost``: estimated seconds."""

    key: object
    func: object
    args: tuple = ()
    cost: float = 1.0
    needs: tuple = ()
    label: str = ""


@dataclass(frozen=True)
class Outcome:
    """What a task returned (``value``) or the text of what it raised (``error``), and its wall time."""

    value: object
    error: str | None
    seconds: float


def _error_text(exc: BaseException) -> str:
    tb = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__, limit=TRACEBACK_LIMIT))
    return f"{type(exc).__name__}: {exc}\n{tb}"


def execute(func, args, entries):
    """Run one task with ``entries`` (from :meth:`Memo.entries`) in the memo; never raises."""
    memo = active()
    memo.load(entries)
    t0 = time.perf_counter()
    try:
        value, error = func(*args), None
    except Exception as exc:  # noqa: BLE001 - reported with the task, the others go on
        value, error = None, _error_text(exc)
    return value, error, time.perf_counter() - t0


def compute_spec(s: Spec):
    """A task function: the value of ``s`` (computed, not looked up)."""
    return s.compute()


_PRCTL = None


def _load_prctl():
    """libc's ``prctl`` (Linux), loaded once -- in the parent, before it forks: loading a library
    in a child forked from a multi-threaded process can deadlock."""
    global _PRCTL
    if _PRCTL is None and sys.platform.startswith("linux"):
        try:
            import ctypes

            _PRCTL = ctypes.CDLL(None, use_errno=True).prctl
        except (OSError, AttributeError):
            _PRCTL = False
    return _PRCTL


def _prctl_deathsig(sig: int) -> bool:
    """Ask Linux to send ``sig`` to this process when its parent dies; False where unavailable."""
    prctl = _load_prctl()
    return bool(prctl) and prctl(PR_SET_PDEATHSIG, int(sig), 0, 0, 0) == 0


def _watch_parent(parent: int, poll: float) -> None:
    """Exit this process as soon as its parent is no longer ``parent`` (it died: re-parented)."""
    while True:
        if os.getppid() != parent:
            os._exit(1)
        time.sleep(poll)


def _worker_init(parent: int) -> None:
    """Initializer of every worker: it dies with its parent (see the module docstring)."""
    _prctl_deathsig(signal.SIGKILL)
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)
    threading.Thread(
        target=_watch_parent, args=(parent, PARENT_POLL), name="elastocap-parent-watch", daemon=True
    ).start()


def check_jobs(jobs) -> int:
    """``jobs`` as an int from 1 to :data:`MAX_JOBS` (``ValueError`` naming it otherwise)."""
    try:
        n = operator.index(jobs)
    except TypeError:
        n = None
    if n is None or isinstance(jobs, bool) or not 1 <= n <= MAX_JOBS:
        raise ValueError(f"`jobs` must be an integer from 1 to {MAX_JOBS}, got {jobs!r}.")
    return n


def _context():
    # forked workers inherit the imported package: no start-up imports, and (Python >= 3.11)
    # the pool forks them all before its manager thread exists
    if sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("fork")
    return None


def run_tasks(tasks, *, jobs: int = 1, on_done=None, memo=None) -> dict:
    """Run ``tasks`` on ``min(jobs, len(tasks))`` processes; return ``{task.key: Outcome}``.

    Among the tasks whose ``needs`` are in the memo, the one with the largest ``cost`` starts
    first.  ``on_done(task, outcome)`` is called in this process as each task ends.
    """
    jobs = check_jobs(jobs)
    memo = active() if memo is None else memo
    pending = sorted(tasks, key=lambda t: -t.cost)
    jobs = min(jobs, max(1, len(pending)))  # never more workers than tasks
    keys = [t.key for t in pending]
    if len(set(keys)) != len(keys):
        raise ValueError("task keys must be unique")
    outcomes: dict = {}

    def finish(task, outcome):
        if isinstance(task.key, Spec):
            memo.computed[task.key] += 1
            if outcome.error is None:
                memo.put(task.key, outcome.value, seconds=outcome.seconds)
            else:
                memo.put(task.key, error=outcome.error.splitlines()[0], seconds=outcome.seconds)
        outcomes[task.key] = outcome
        if on_done is not None:
            on_done(task, outcome)

    def next_ready():
        for i, t in enumerate(pending):
            if all(s in memo for s in t.needs):
                return pending.pop(i)
        return None

    if jobs == 1 or len(pending) <= 1:
        with using(memo):
            while pending:
                task = next_ready()
                if task is None:  # needs nothing in the task list can provide: report, do not hang
                    task = pending.pop(0)
                finish(task, Outcome(*execute(task.func, task.args, {})))
        return outcomes
    _load_prctl()
    with ProcessPoolExecutor(
        max_workers=jobs, mp_context=_context(), initializer=_worker_init, initargs=(os.getpid(),)
    ) as pool:
        running = {}
        while pending or running:
            while len(running) < jobs:
                task = next_ready()
                if task is None:
                    break
                try:
                    fut = pool.submit(execute, task.func, task.args, memo.entries(task.needs))
                except Exception as exc:  # noqa: BLE001 - a broken pool: report the task
                    finish(task, Outcome(None, _error_text(exc), 0.0))
                    continue
                running[fut] = (task, time.perf_counter())
            if not running:
                if pending:  # unsatisfiable needs
                    task = pending.pop(0)
                    finish(task, Outcome(None, "needs a result no task computes", 0.0))
                continue
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in done:
                task, t0 = running.pop(fut)
                try:
                    outcome = Outcome(*fut.result())
                except Exception as exc:  # noqa: BLE001 - worker died or result not picklable
                    outcome = Outcome(None, _error_text(exc), time.perf_counter() - t0)
                finish(task, outcome)
    return outcomes
