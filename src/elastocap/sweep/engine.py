"""Running a sweep on dask.distributed: local worker processes or a remote cluster.

The driver (this process) streams the sweep: it computes the task ids of all points once
(8 bytes per point), marks those already in the store, and then submits the remaining points
batch by batch, keeping only a few batches per worker in flight (:data:`INFLIGHT_PER_WORKER`),
so that memory stays bounded and the first points are saved within a second whatever the
size of the sweep.  Finished batches are collected as they complete and committed to the store
together, one shard and one fsync'ed manifest line per commit, at least every
:data:`COMMIT_SECONDS` (or :data:`COMMIT_POINTS` points).  The code path is the same for a
:class:`~dask.distributed.LocalCluster` started here (``processes=True,
threads_per_worker=1``, never more workers than batches) and for an existing scheduler given as
``scheduler="tcp://HOST:PORT"``; only the client differs (:mod:`~elastocap.sweep.cluster`).

A point whose function raises is recorded with status ``"failed"`` and the error text; the
other points of its batch and the sweep go on.  A batch lost as a whole (a worker died, say)
is run once more on its own, with nothing else in flight: dask assigns a few tasks to a
worker ahead of time, and a dying worker takes those with it, as well as finished results it
still held when the driver came to gather them.  Only a batch lost again alone records all
its points as failed (:meth:`_Run.collect`); one cancelled (dask cancels every future when it
loses the scheduler) is run again.  These errors live in the store: dask's own log
lines about them are silenced.  Ctrl-C commits what has finished, abandons the cluster and ends the sweep
at once (``KeyboardInterrupt``); resuming continues from there.

A task may take a whole batch at once (:attr:`~elastocap.sweep.tasks.TaskSpec.batched`): its
point parameters arrive as arrays, its outputs leave as arrays (:func:`run_chunk`).

A new store is created only once the sweep can start (the task is known and takes every
parameter given, the store path can be created, the cluster is up), so that a sweep that
fails to start leaves nothing behind that would block the corrected command.  Resuming runs
only a function the caller named or the package registered
(:func:`~elastocap.sweep.tasks.check_trusted`).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import queue
import sys
import time
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .cluster import SCHEDULER_TIMEOUT, connect, quiet_dask  # noqa: F401 - SCHEDULER_TIMEOUT re-exported
from .ctrl_c import InterruptFlag, deferred_sigint
from .limits import MAX_LOCAL_WORKERS
from .records import columns_of_rows, concat_columns, pack_shard, status_codes
from .spec import SweepSpec, id_integers, id_strings, id_text
from .store import STATUS_CODES, SweepStore, holds_sweep
from .tasks import TASKS, check_arguments, check_trusted, get_task, task_defaults, task_parameters
from .worker import MAX_ERROR_CHARS, error_text, run_batch, run_chunk, worker_version  # noqa: F401 - re-exported

__all__ = ["run_sweep", "SweepReport", "run_batch", "run_chunk"]

#: schemes accepted in ``scheduler`` addresses
SCHEDULER_SCHEMES = ("tcp://", "tls://", "ucx://", "inproc://")
#: longest wait for one finished batch's result [s]: a transfer takes milliseconds; longer means
#: the result was lost with its worker and dask is recomputing it (see :func:`_gathered`)
GATHER_TIMEOUT = 20.0
#: dask tasks in flight per worker (the rest of the sweep is not even planned into batches yet):
#: enough to keep the workers busy while the driver writes a shard
INFLIGHT_PER_WORKER = 64
#: most points in flight (bounds the driver's memory when batches are large)
INFLIGHT_POINTS = 200_000
#: longest time a finished point waits before it is committed to the store [s] -- or, when
#: writing a shard takes long, :data:`COMMIT_COST_FACTOR` times the last write (the first one,
#: which pays for imports, excepted), but never more than :data:`COMMIT_SECONDS_MAX`
COMMIT_SECONDS = 0.25
COMMIT_COST_FACTOR = 4.0
COMMIT_SECONDS_MAX = 2.0
#: most points committed as one shard
COMMIT_POINTS = 100_000
#: seconds between checks for Ctrl-C while waiting for the workers
POLL = 0.2
#: points whose task ids are hashed and looked up in the store per planning step
PLAN_CHUNK = 65536
#: status code of a point the store does not record
NOT_RECORDED = 255
#: seconds between checks whether the cluster has lost every worker for good
DEAD_CHECK_SECONDS = 1.0
#: a remote cluster without any worker for this long, with points waiting: the sweep says, once, that
#: it waits for workers (it goes on when they join; Ctrl-C stops it, to be resumed)
NO_WORKERS_WARN_SECONDS = 60.0
#: a batch cancelled while run alone (dask cancels every future when it loses the scheduler) is run
#: again up to this many times before its points are recorded as failed ("batch lost")
CANCELLED_RERUNS = 3


@dataclass(frozen=True)
class SweepReport:
    """Summary of one :func:`run_sweep` call.

    ``n_run`` points were computed in this call (``n_failed`` of them raised),
    ``n_skipped`` were already in the store, ``n_pending`` remain (non-zero
    only after an interruption).  ``n_failed_total`` counts every point the
    store now records as failed, including failures kept from earlier runs;
    ``n_damaged`` points were found in damaged shards and recomputed (``damage``
    says where).  ``rate`` is ``n_run / elapsed`` in tasks/s (0 if nothing ran),
    ``elapsed`` excludes cluster start-up (``startup``).  :attr:`complete` is
    True when every point of the sweep is recorded ok.
    """

    store: str
    function: str
    n_total: int
    n_run: int
    n_failed: int
    n_skipped: int
    n_pending: int
    n_batches: int
    workers: int
    scheduler: str
    elapsed: float
    startup: float
    rate: float
    n_failed_total: int = 0
    n_damaged: int = 0
    damage: tuple = ()

    @property
    def complete(self) -> bool:
        """Every point of the sweep is recorded with status ok."""
        return self.n_failed_total == 0 and self.n_pending == 0

    def to_dict(self) -> dict:
        d = asdict(self)
        d["damage"] = list(self.damage)
        return d


def _batch_id(ids: list[str]) -> str:
    return hashlib.sha1(",".join(ids).encode()).hexdigest()[:16]


def _check_scheduler(scheduler) -> str:
    if not isinstance(scheduler, str) or not scheduler.startswith(SCHEDULER_SCHEMES):
        raise ValueError(f"`scheduler` must be an address like tcp://HOST:PORT, got {scheduler!r}.")
    return scheduler


def _check_task(spec: SweepSpec, local: bool) -> None:
    """Fail before anything starts if the task cannot be found or does not take the parameters given.

    Registered tasks are checked against their signature (:func:`~elastocap.sweep.tasks.check_arguments`);
    a ``"module:function"`` is imported and checked when the workers are local (they share this
    environment), not for a remote cluster whose workers may have modules the driver lacks.
    """
    task = get_task(spec.function)
    if not local and spec.function not in TASKS:
        return
    check_arguments(spec.function, spec.parameter_names(), task)
    if spec.points is not None and task.batched:
        spec.columns_at(range(len(spec.points)), task_defaults(task))  # each parameter at every point
    if spec.points is not None:
        required, _ = task_parameters(task)
        for p in spec.points:
            missing = [n for n in required if n not in p and n not in spec.fixed]
            if missing:
                raise ValueError(f"sweep {spec.function}: parameter `{missing[0]}` is missing at point {p!r:.80}.")


def _check_options(workers, scheduler, batch_size, store) -> None:
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= MAX_LOCAL_WORKERS
    ):
        raise ValueError(f"`workers` must be an integer from 1 to {MAX_LOCAL_WORKERS}, got {workers!r}.")
    if scheduler is not None:
        _check_scheduler(scheduler)
        if workers is not None:
            raise ValueError("give either `workers` (local cluster) or `scheduler`, not both.")
    if batch_size is not None and (isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1):
        raise ValueError(f"`batch_size` must be a positive integer, got {batch_size!r}.")
    if not isinstance(store, (str, os.PathLike)) or not str(store).strip():
        raise ValueError(f"`store` must be a directory name, got {store!r}.")


def _local_workers(workers, n_batches: int) -> int:
    """Local worker processes: as asked (default: the CPU count), never more than batches to run."""
    return max(1, min(workers or os.cpu_count() or 1, n_batches))


def _progress_bar(total: int, initial: int, enabled):
    if enabled is None:
        enabled = sys.stderr.isatty()
    from tqdm.auto import tqdm

    return tqdm(total=total, initial=initial, disable=not enabled, file=sys.stderr, unit="task", desc="sweep")


def run_sweep(
    function: str | None = None,
    *,
    grid: dict | None = None,
    points: list | None = None,
    store,
    fixed: dict | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    retry_failed: bool = False,
    batch_size: int | None = None,
    progress: bool | None = None,
) -> SweepReport:
    """Run ``function`` over a grid or list of points, recording results in ``store``.

    Parameters
    ----------
    function : str
        Registered task name (``"equilibria"``, ``"simulate"``, ``"selftest"``,
        ... see :data:`elastocap.sweep.tasks.TASKS`) or ``"module:function"``.
        May be omitted with ``resume=True`` (the stored sweep is continued), except to
        resume a ``"module:function"``: that runs only if named here, identical.
    grid : dict of str to list, optional
        Axes of a cartesian-product sweep, e.g. ``{"gamma": np.logspace(0, 4, 50),
        "hinf": np.linspace(1, 20, 40)}`` (the Gamma-H_inf plane of ``eq:DimlessVars``).
    points : list of dict, optional
        Explicit parameter points instead of a grid.
    store : path
        Store directory (see :mod:`elastocap.sweep.store`).
    fixed : dict, optional
        Extra keyword arguments for every call (e.g. ``{"t_end": 1e3}``).
    workers : int, optional
        Local worker processes, 1 to ``MAX_LOCAL_WORKERS`` (default: the number
        of CPUs).  Not allowed with ``scheduler``.
    scheduler : str, optional
        Address of a running dask scheduler, ``"tcp://HOST:PORT"``; workers need
        elastocap installed, but no access to ``store``.
    resume : bool
        Continue the sweep already in ``store``; nothing that finished is recomputed
        (points of damaged shards are, see :mod:`elastocap.sweep.store`).
    retry_failed : bool
        With ``resume``, also rerun the points recorded as failed.
    batch_size : int, optional
        Points per dask task (default: the task's, e.g. 200 for ``equilibria``).
    progress : bool, optional
        tqdm bar on stderr with done / failed / remaining and ETA (default: if stderr is a TTY).

    Returns
    -------
    SweepReport

    Raises
    ------
    ValueError
        Bad arguments, an unknown task or a parameter its function does not take, a
        store path that cannot be created or written, an unreachable scheduler -- all
        before a new store is created.  On ``resume``: a store naming a function that is
        not registered and not given as ``function`` (a store never runs code on its own
        word), a store holding a link or a special file
        (:class:`~elastocap.sweep.fs.UnsafeStoreError`), a damaged ``sweep.json`` that the
        sweep given cannot verifiably rebuild -- all before anything in the store is touched.

    Notes
    -----
    ``resume=True`` on a path without a sweep simply starts it.  Local workers
    are spawned processes: a script calling :func:`run_sweep` needs the usual
    ``if __name__ == "__main__":`` guard (as for :mod:`multiprocessing`), and
    a task given as a function defined in such a script reaches the workers by
    pickling.  A worker that dies (segfault, out of memory) loses its running
    batch and any batch queued on it; each lost batch is run once more alone, and
    one lost again (after dask's ``distributed.scheduler.allowed-failures``
    retries each time) has its points recorded as failed with
    ``"batch lost: ..."``; rerun them with
    ``resume=True, retry_failed=True, batch_size=1`` to isolate the culprit.  Should every
    worker of the local cluster be gone for good (a nanny that cannot restart its worker),
    the sweep stops with a ``RuntimeWarning``, the points not finished left pending for a
    resume; a remote cluster's workers may come back, so a sweep on one waits for them, and says so
    with one ``RuntimeWarning`` once it has had no worker for :data:`NO_WORKERS_WARN_SECONDS`.
    """
    if not resume and function is None:
        raise ValueError("`function` is required unless resume=True.")
    if function is not None and not isinstance(function, str):
        raise ValueError(f"`function` must be a task name or 'module:function', got {function!r}.")
    spec = None
    if grid is not None or points is not None or fixed is not None or not resume:
        if function is None:
            raise ValueError("`grid`/`points`/`fixed` need a `function`.")
        spec = SweepSpec(function, axes=grid, points=points, fixed=fixed or {})
    _check_options(workers, scheduler, batch_size, store)
    path = Path(store)
    if resume and holds_sweep(path):
        return _resume(path, spec, function, workers, scheduler, retry_failed, batch_size, progress)
    if spec is None:
        raise ValueError(f"`store` {str(path)!r} holds no sweep to resume.")
    # a new sweep: everything that can fail to start is checked before the store exists
    _check_task(spec, scheduler is None)
    SweepStore.check_new(path)
    size = batch_size or get_task(spec.function).batch_size
    n_workers = _local_workers(workers, -(-spec.size // size)) if scheduler is None else None
    with connect(n_workers, scheduler, meanwhile=_prepare) as conn, SweepStore.create(path, spec) as st:
        return _execute(st, _Plan(st, retry_failed, batch_size), conn, scheduler, progress)


def _prepare() -> None:
    """What a sweep does while its cluster starts (in a helper thread): import the shard writer
    and let xarray find its backends -- seconds on a loaded machine -- so that the first points
    are committed as soon as they finish.  (No HDF5 call here: a helper thread still inside
    HDF5 when an interrupted command exits would crash the interpreter's exit.)"""
    import h5netcdf  # noqa: F401
    import xarray

    xarray.backends.list_engines()


def _warm_up_writer() -> None:
    """Write a shard in memory once, in this thread, while the first batches run."""
    pack_shard(
        "warm-up",
        columns_of_rows(
            [{"id": "0" * 16, "status": "ok", "error": "", "elapsed": 0.0, "outputs": {"x": 0.0, "s": ""}}]
        ),
    )


def _resume(path, spec, function, workers, scheduler, retry_failed, batch_size, progress) -> SweepReport:
    def check(stored: SweepSpec) -> None:  # before the store is touched
        check_trusted(stored.function, function)
        if function is not None and function != stored.function:
            raise ValueError(f"`store` {str(path)!r} holds a sweep of {stored.function!r:.80}, not of {function!r}.")
        _check_task(stored, scheduler is None)

    with SweepStore.open(path, spec, check=check) as st:
        plan = _Plan(st, retry_failed, batch_size)
        if plan.peek() is None:  # nothing left to do: no cluster needed
            return _report(st, plan, scheduler, n_run=0, n_failed=0, workers=0, elapsed=0.0, startup=0.0)
        _warn_versions(st)
        n_workers = _local_workers(workers, plan.batches_bound()) if scheduler is None else None
        with connect(n_workers, scheduler, meanwhile=_prepare) as conn:
            return _execute(st, plan, conn, scheduler, progress)


def _warn_versions(st: SweepStore) -> None:
    """Say so when the store holds points computed by another elastocap version than this run's."""
    now = worker_version()
    other = sorted(v or "an unrecorded version" for v in st.versions if v != now)
    if other:
        warnings.warn(
            f"sweep store {str(st.path)!r} keeps points computed by elastocap {', '.join(other)}; this "
            f"resume computes the others with {now}. Each point keeps the version that computed it "
            "(load_sweep's `elastocap_version`); start a new store to compute all with one version.",
            stacklevel=3,
        )


class _Plan:
    """The points still to run, found chunk by chunk as they are needed, and the counts so far.

    Task ids are hashed :data:`PLAN_CHUNK` points at a time and looked up in the store's
    finished ids (a sorted array), so that planning holds a chunk, not the sweep, and the first
    batch is ready after one chunk.  Iterating yields ``(batch_id, [(id, params), ...])``.
    """

    def __init__(self, st: SweepStore, retry_failed: bool, batch_size):
        self.spec, self.retry = st.spec, retry_failed
        self.task = get_task(self.spec.function)
        try:  # a list's point lacking a parameter of a batched task gets its default
            self.defaults = task_defaults(self.task) if self.task.batched else None
        except ValueError:  # the target is importable on the workers only: every point gives them all
            self.defaults = None
        self.size = batch_size or self.task.batch_size
        self.done_ids, self.done_status = st.finished_arrays()
        damaged = sorted({p for d in st.damage for p in d.points})
        self.damaged_ids = id_integers(damaged) if damaged else np.empty(0, dtype=np.uint64)
        self.n_total = self.spec.size
        self.skipped = self.failed_kept = self.n_damaged = self.n_batches = self.pending_seen = 0
        self.hashed_all = False
        self._gen = self._generate()
        self._next = None

    def _status(self, ids: np.ndarray) -> np.ndarray:
        status = np.full(len(ids), NOT_RECORDED, dtype=np.uint8)
        if len(self.done_ids):
            pos = np.minimum(np.searchsorted(self.done_ids, ids), len(self.done_ids) - 1)
            found = self.done_ids[pos] == ids
            status[found] = self.done_status[pos[found]]
        return status

    def _generate(self):
        idx_parts, id_parts, n = [], [], 0
        for start, ids in self.spec.iter_id_chunks(PLAN_CHUNK):
            status = self._status(ids)
            failed = status == STATUS_CODES["failed"]
            pending = (status == NOT_RECORDED) | (failed & self.retry)
            self.skipped += int((~pending).sum())
            self.failed_kept += int((failed & ~pending).sum())
            self.n_damaged += int(np.isin(ids[status == NOT_RECORDED], self.damaged_ids).sum())
            self.pending_seen += int(pending.sum())
            self.hashed_all = start + len(ids) >= self.n_total
            idx_parts.append(np.flatnonzero(pending) + start)
            id_parts.append(ids[pending])
            n += len(idx_parts[-1])
            while n >= self.size or (self.hashed_all and n):
                idx, pids = np.concatenate(idx_parts), np.concatenate(id_parts)
                take = min(self.size, n)
                yield self._batch(idx[:take], pids[:take])
                idx_parts, id_parts, n = [idx[take:]], [pids[take:]], n - take

    def _batch(self, idx: np.ndarray, ids: np.ndarray):
        """``(batch_id, batch)``: the batch as :func:`~elastocap.sweep.worker.run_chunk` takes it."""
        self.n_batches += 1
        if self.task.batched:  # no id strings: the name is the SHA-1 of the same text
            return hashlib.sha1(id_text(ids).encode()).hexdigest()[:16], (ids, self.spec.columns_at(idx, self.defaults))
        hexes = id_strings(ids)
        return _batch_id(hexes), list(zip(hexes, self.spec.points_at(idx)))

    def peek(self):
        """The first batch to run, or None if every point is done (planned as far as needed)."""
        if self._next is None:
            self._next = next(self._gen, None)
        return self._next

    def __iter__(self):
        first = self.peek()
        if first is not None:
            self._next = None
            yield first
            yield from self._gen

    def batches_bound(self) -> int:
        """An upper bound of the number of batches (exact once every id is hashed)."""
        if self.hashed_all:
            return -(-self.pending_seen // self.size)
        return -(-self.n_total // self.size)

    def finish(self) -> None:
        """Hash the rest (counts only): after a run every point was seen."""
        for _ in self._gen:
            pass


def _report(st: SweepStore, plan: _Plan, scheduler, *, n_run, n_failed, workers, elapsed, startup) -> SweepReport:
    n_total, skipped = plan.n_total, plan.skipped
    return SweepReport(
        store=str(st.path),
        function=st.spec.function,
        n_total=n_total,
        n_run=n_run,
        n_failed=n_failed,
        n_skipped=skipped,
        n_pending=n_total - skipped - n_run,
        n_batches=plan.n_batches,
        workers=workers,
        scheduler=scheduler or "local",
        elapsed=elapsed,
        startup=startup,
        rate=n_run / elapsed if elapsed > 0 else 0.0,
        n_failed_total=plan.failed_kept + n_failed,
        n_damaged=plan.n_damaged,
        damage=tuple(str(d) for d in st.damage),
    )


def _gathered(futures) -> dict:
    """``{key: result}`` of the finished ``futures`` whose result arrives within
    :data:`GATHER_TIMEOUT` seconds each.  A result lost with its worker after it finished is
    recomputed by dask before a gather returns -- for ever, on a cluster that has lost its
    workers -- so each is fetched with a timeout; one not fetched is left out (the caller runs
    its batch again alone), never confused with another's (results are keyed)."""
    out = {}
    for fut in futures:
        try:
            out[fut.key] = fut.result(timeout=GATHER_TIMEOUT)
        except Exception:  # noqa: BLE001 - timed out, lost or cancelled: not gathered
            continue
    return out


def _lost(chunk, fut) -> dict:
    """The columns of a batch lost as a whole (its worker died, say): every point failed."""
    try:
        exc = fut.exception(timeout=SCHEDULER_TIMEOUT) if fut.status == "error" else None
        err = f"batch lost: {error_text(exc) if exc is not None else f'result {fut.status}'}"
    except Exception as exc:  # noqa: BLE001 - cancelled or unreachable: still lost
        err = f"batch lost: {type(exc).__name__}"
    ids = id_strings(chunk[0]) if isinstance(chunk, tuple) else [pid for pid, _ in chunk]
    return columns_of_rows(
        [
            {"id": pid, "status": "failed", "error": err, "elapsed": float("nan"), "outputs": {}, "version": ""}
            for pid in ids
        ]
    )


def _chunk_size(chunk) -> int:
    return len(chunk[0]) if isinstance(chunk, tuple) else len(chunk)


class _Run:
    """The streaming loop of one sweep: a window of batches in flight, commits as they finish."""

    def __init__(self, st: SweepStore, plan: _Plan, conn):
        self.st, self.plan, self.client, self.dead, self.idle = st, plan, conn.client, conn.dead, conn.idle
        self.gone = conn.gone
        self.checked = time.monotonic()
        self.idle_since, self.idle_warned = None, False
        self.batches = iter(plan)
        workers = max(1, conn.workers)
        self.window = max(2 * workers, min(INFLIGHT_PER_WORKER * workers, INFLIGHT_POINTS // plan.size))
        self.interval = COMMIT_SECONDS
        self.inflight: dict = {}
        self.done: queue.Queue = queue.Queue()
        self.parts, self.part_ids, self.since = [], [], None
        self.n_run = self.n_failed = 0
        self.shown_skipped = 0
        self.suspects: list = []  # batches lost with others in flight, to be run again alone
        self.alone: set = set()  # batch ids run (or running) alone
        self.alone_runs = 0
        self.cancelled_alone: dict = {}  # batch id: times it was cancelled while run alone

    def submit(self) -> None:
        """Fill the window with new batches; once none is left, run the suspects one at a time
        (nothing once the cluster is dead: the loop then abandons it)."""
        if self.dead():
            return
        while len(self.inflight) < self.window:
            nxt = next(self.batches, None)
            if nxt is None:
                break
            self._submit(*nxt, key=f"elastocap-sweep-{nxt[0]}")
        if not self.inflight and self.suspects:
            bid, chunk = self.suspects.pop(0)
            self.alone.add(bid)
            self.alone_runs += 1  # a fresh key each time: a cancelled run alone is run again
            self._submit(bid, chunk, key=f"elastocap-sweep-{bid}-alone-{self.alone_runs}")

    def _submit(self, bid, chunk, key: str) -> None:
        task, fixed = self.plan.task, self.st.spec.fixed
        fut = self.client.submit(run_chunk, task.target, chunk, fixed, task.batched, key=key, pure=False)
        self.inflight[fut.key] = (bid, chunk, fut)
        fut.add_done_callback(self.done.put)

    def collect(self, timeout: float) -> None:
        """Wait up to ``timeout`` for finished batches and buffer their results."""
        try:
            got = [self.done.get(timeout=timeout)]
        except queue.Empty:
            return
        while True:
            try:
                got.append(self.done.get_nowait())
            except queue.Empty:
                break
        got = [f for f in got if f.key in self.inflight]
        if any(f.status != "finished" for f in got) and self.dead():
            return  # cancelled with the cluster, not lost by a point: left in flight, hence pending
        by_key = _gathered([f for f in got if f.status == "finished"])
        for fut in got:
            bid, chunk, _ = self.inflight.pop(fut.key)
            cancelled = fut.status == "cancelled" and self.cancelled_alone.get(bid, 0) < CANCELLED_RERUNS
            if cancelled and bid in self.alone:
                self.cancelled_alone[bid] = self.cancelled_alone.get(bid, 0) + 1
            if fut.key not in by_key and (bid not in self.alone or cancelled):
                # erred (maybe only queued on the worker that died) or finished and then lost
                # with that worker's memory before it was gathered: run it again alone; and cancelled
                # (dask cancels every future when it loses the scheduler, also a batch's run alone:
                # recorded as failed, "batch lost: result cancelled", before a restarted scheduler)
                self.suspects.append((bid, chunk))
            else:
                self.parts.append(by_key[fut.key] if fut.key in by_key else _lost(chunk, fut))
                self.part_ids.append(bid)
            fut.release()
        if self.since is None and self.parts:
            self.since = time.monotonic()

    def commit(self, bar=None) -> None:
        """Write the buffered results as one shard (one fsync'ed manifest line)."""
        if self.parts:
            t0 = time.monotonic()
            cols = concat_columns(self.parts)
            bids = self.part_ids
            self.st.write_columns(bids[0] if len(bids) == 1 else _batch_id(bids), cols, bids)
            if self.n_run:
                cost = COMMIT_COST_FACTOR * (time.monotonic() - t0)
                self.interval = min(COMMIT_SECONDS_MAX, max(COMMIT_SECONDS, cost))
            n, failed = len(cols["id"]), int(status_codes(cols["status"]).sum())
            self.parts, self.part_ids, self.since = [], [], None
            self.n_run += n
            self.n_failed += failed
        else:
            n = 0
        if bar is not None:
            plan = self.plan
            new_skipped, self.shown_skipped = plan.skipped - self.shown_skipped, plan.skipped
            bar.set_postfix(
                done=plan.skipped - plan.failed_kept + self.n_run - self.n_failed,
                failed=plan.failed_kept + self.n_failed,
                remaining=plan.n_total - plan.skipped - self.n_run,
                refresh=False,
            )
            bar.update(n + new_skipped)

    def due(self) -> bool:
        if not self.parts:
            return False
        return (
            not self.inflight
            or sum(len(p["id"]) for p in self.parts) >= COMMIT_POINTS
            or time.monotonic() - self.since >= self.interval
        )

    def loop(self, bar, ctrl_c: InterruptFlag) -> None:
        self.submit()
        _warm_up_writer()
        while self.inflight or self.parts or self.suspects:
            ctrl_c.check()
            wait = POLL if not self.parts else max(0.0, self.interval - (time.monotonic() - self.since))
            if self.inflight:
                self.collect(min(wait, POLL))
                if self._cluster_dead():
                    self._abandon_dead_cluster()
                    break
            elif self.suspects and self.dead():  # nothing to wait on, nothing can be submitted: it spun
                self._abandon_dead_cluster()
                break
            self.submit()
            if self.due():
                self.commit(bar)
        self.plan.finish()
        self.commit(bar)

    def _cluster_dead(self) -> bool:
        """Has the cluster lost every worker for good (asked every :data:`DEAD_CHECK_SECONDS`)?"""
        now = time.monotonic()
        if now - self.checked < DEAD_CHECK_SECONDS:
            return False
        self.checked = now
        if self.dead():
            return True
        self._watch_idle(now)
        return False

    def _watch_idle(self, now: float) -> None:
        """A remote cluster with no worker for :data:`NO_WORKERS_WARN_SECONDS`: say once that the sweep
        waits (again after workers came and went)."""
        if self.idle is None:
            return
        try:
            idle = self.idle()
        except Exception:  # noqa: BLE001 - the scheduler did not answer: ask again at the next check
            return
        if not idle:
            self.idle_since, self.idle_warned = None, False
            return
        self.idle_since = self.idle_since or now
        if not self.idle_warned and now - self.idle_since >= NO_WORKERS_WARN_SECONDS:
            self.idle_warned = True
            warnings.warn(
                f"sweep waiting: the cluster has had no worker for {now - self.idle_since:.0f} s; it goes on when "
                "workers join (Ctrl-C stops it, and a resume runs the rest).",
                RuntimeWarning,
                stacklevel=2,
            )

    def _abandon_dead_cluster(self) -> None:
        """No task will ever run again: stop waiting, leave the unfinished points pending (say so)."""
        n = sum(_chunk_size(chunk) for bid, chunk, _ in self.inflight.values()) + sum(
            _chunk_size(chunk) for _, chunk in self.suspects
        )
        with contextlib.suppress(Exception):  # the cluster is gone: nothing to cancel there
            self.client.cancel([f for _, _, f in self.inflight.values()])
        self.inflight.clear()
        self.suspects.clear()
        warnings.warn(
            f"sweep stopped: {self.gone}; the {n} points in flight and the rest of the sweep are left "
            "pending: resume it to run them.",
            RuntimeWarning,
            stacklevel=2,
        )

    def interrupted(self) -> None:
        """Ctrl-C: commit what finished, cancel the rest."""
        try:
            self.commit()
        finally:
            futures = [f for _, _, f in self.inflight.values()]
            if futures:
                try:
                    self.client.cancel(futures)
                except Exception:  # noqa: BLE001 - the cluster may be gone already
                    pass


def _execute(st: SweepStore, plan: _Plan, conn, scheduler, progress) -> SweepReport:
    run = _Run(st, plan, conn)
    bar = None
    t0 = time.perf_counter()
    try:
        with quiet_dask():
            bar = _progress_bar(plan.n_total, 0, progress)
            try:
                with deferred_sigint() as ctrl_c:
                    run.loop(bar, ctrl_c)
                ctrl_c.check()  # pressed during the last commit
            except KeyboardInterrupt:
                run.interrupted()
                raise
            elapsed = time.perf_counter() - t0
    finally:
        if bar is not None:
            bar.close()
    return _report(
        st,
        plan,
        scheduler,
        n_run=run.n_run,
        n_failed=run.n_failed,
        workers=conn.workers,
        elapsed=elapsed,
        startup=conn.startup,
    )
