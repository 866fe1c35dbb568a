"""Running a sweep on dask.distributed: local worker processes or a remote cluster.

The driver (this process) splits the points that are not yet in the store into
batches, submits one dask task per batch and records each batch in the store
as soon as it completes (:func:`dask.distributed.as_completed`); batches that
finish while the previous shard is being written are committed together as one
shard, so that the store's fsyncs never throttle the workers.  The code path
is the same for a :class:`~dask.distributed.LocalCluster` started here
(``processes=True, threads_per_worker=1``) and for an existing scheduler given
as ``scheduler="tcp://HOST:PORT"``; only the client differs.

A point whose function raises is recorded with status ``"failed"`` and the
error text; the other points of its batch and the sweep go on.  A batch lost
as a whole (a worker died, say) records all its points as failed.  These errors
live in the store: dask's own log lines about them are silenced.

A new store is created only once the sweep can start (the task is known, the
store path can be created, the cluster is up), so that a sweep that fails to
start leaves nothing behind that would block the corrected command.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
import sys
import time
import traceback
from dataclasses import asdict, dataclass
from pathlib import Path

from .limits import MAX_LOCAL_WORKERS
from .spec import SweepSpec
from .store import SweepStore, holds_sweep
from .tasks import TASKS, get_task, resolve

__all__ = ["run_sweep", "SweepReport", "run_batch"]

#: schemes accepted in ``scheduler`` addresses
SCHEDULER_SCHEMES = ("tcp://", "tls://", "ucx://", "inproc://")
#: seconds to wait for a connection to a ``scheduler`` address
SCHEDULER_TIMEOUT = 10
#: longest error text kept per point (the traceback's last lines)
MAX_ERROR_CHARS = 2000
#: dask log level while a sweep runs: failed points and lost batches are recorded in the
#: store, dask's tracebacks about them would only repeat them on stderr
CLUSTER_LOG_LEVEL = logging.CRITICAL

#: scheduler settings of the local cluster: no tasks queued on a busy worker, so that a
#: worker that dies (segfault, out of memory) takes only its running batch with it
LOCAL_SCHEDULER_CONFIG = {"distributed.scheduler.worker-saturation": 1.0}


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


def _error_text(exc: BaseException) -> str:
    text = "".join(traceback.format_exception_only(type(exc), exc)).strip()
    return text[-MAX_ERROR_CHARS:]


def run_batch(target, points: list, fixed: dict) -> list[dict]:
    """Evaluate ``target(**point, **fixed)`` for each ``(id, point)``; runs on a worker.

    Returns rows ``{id, status, error, elapsed, outputs}``; exceptions
    of single points become ``status="failed"`` rows.
    """
    func = resolve(target)
    rows = []
    for pid, params in points:
        t0 = time.perf_counter()
        try:
            out = func(**params, **fixed)
            if not isinstance(out, dict):
                raise TypeError(f"sweep task returned {type(out).__name__}, expected a dict of scalars")
            status, error = "ok", ""
        except Exception as exc:  # noqa: BLE001 - recorded, the sweep goes on
            out, status, error = {}, "failed", _error_text(exc)
        rows.append({"id": pid, "status": status, "error": error,
                     "elapsed": time.perf_counter() - t0, "outputs": out})
    return rows


def _batch_id(ids: list[str]) -> str:
    return hashlib.sha1(",".join(ids).encode()).hexdigest()[:16]


def _batches(pending: list, size: int) -> list[tuple[str, list]]:
    out = []
    for i in range(0, len(pending), size):
        chunk = pending[i:i + size]
        out.append((_batch_id([pid for pid, _ in chunk]), chunk))
    return out


def _check_scheduler(scheduler) -> str:
    if not isinstance(scheduler, str) or not scheduler.startswith(SCHEDULER_SCHEMES):
        raise ValueError(f"`scheduler` must be an address like tcp://HOST:PORT, got {scheduler!r}.")
    return scheduler


def _check_target(function: str, local: bool) -> None:
    """Fail before anything starts if the task cannot be found.

    Registered names are checked by :func:`get_task`; a ``"module:function"`` is
    imported here when the workers are local (they share this environment), not
    for a remote cluster whose workers may have modules the driver lacks.
    """
    task = get_task(function)
    if local and function not in TASKS and isinstance(task.target, str):
        resolve(task.target)


def _progress_bar(total: int, initial: int, enabled):
    if enabled is None:
        enabled = sys.stderr.isatty()
    from tqdm.auto import tqdm

    return tqdm(total=total, initial=initial, disable=not enabled, file=sys.stderr,
                unit="task", desc="sweep")


@contextlib.contextmanager
def _quiet_dask():
    """Silence the driver's dask loggers (the scheduler of a local cluster runs here)."""
    logger = logging.getLogger("distributed")
    level = logger.level
    logger.setLevel(CLUSTER_LOG_LEVEL)
    try:
        yield
    finally:
        logger.setLevel(level)


@dataclass
class _Connection:
    client: object
    workers: int
    startup: float


@contextlib.contextmanager
def _connect(workers, scheduler):
    """A dask client: a new local cluster, or the running scheduler at ``scheduler``."""
    from dask.distributed import Client, LocalCluster

    t0 = time.perf_counter()
    cluster = None
    with _quiet_dask():
        try:
            if scheduler is None:
                import dask

                with dask.config.set(LOCAL_SCHEDULER_CONFIG):
                    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, processes=True,
                                           threads_per_worker=1, dashboard_address=":0",
                                           silence_logs=CLUSTER_LOG_LEVEL)
                client = Client(cluster, set_as_default=False)
            else:
                try:
                    client = Client(scheduler, set_as_default=False, timeout=SCHEDULER_TIMEOUT)
                except (OSError, TimeoutError) as exc:
                    raise ValueError(f"`scheduler` {scheduler} is not reachable: {exc}") from exc
            with client:
                yield _Connection(client, len(client.nthreads()), time.perf_counter() - t0)
        finally:
            if cluster is not None:
                cluster.close()


def run_sweep(function: str | None = None, *, grid: dict | None = None, points: list | None = None,
              store, fixed: dict | None = None, workers: int | None = None,
              scheduler: str | None = None, resume: bool = False, retry_failed: bool = False,
              batch_size: int | None = None, progress: bool | None = None) -> SweepReport:
    """Run ``function`` over a grid or list of points, recording results in ``store``.

    Parameters
    ----------
    function : str
        Registered task name (``"equilibria"``, ``"simulate"``, ``"selftest"``,
        ... see :data:`elastocap.sweep.tasks.TASKS`) or ``"module:function"``.
        May be omitted with ``resume=True`` (the stored sweep is continued).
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
        Bad arguments, an unknown task, a store path that cannot be created, an
        unreachable scheduler -- all before a new store is created.

    Notes
    -----
    ``resume=True`` on a path without a sweep simply starts it.  Local workers
    are spawned processes: a script calling :func:`run_sweep` needs the usual
    ``if __name__ == "__main__":`` guard (as for :mod:`multiprocessing`), and
    a task given as a function defined in such a script reaches the workers by
    pickling.  A worker that dies (segfault, out of memory) loses its running
    batch: after dask's ``distributed.scheduler.allowed-failures`` retries its
    points are recorded as failed with ``"batch lost: ..."``; rerun them with
    ``resume=True, retry_failed=True, batch_size=1`` to isolate the culprit.
    """
    if not resume and function is None:
        raise ValueError("`function` is required unless resume=True.")
    spec = None
    if function is not None:
        spec = SweepSpec(function, axes=grid, points=points, fixed=fixed or {})
    elif grid is not None or points is not None:
        raise ValueError("`grid`/`points` need a `function`.")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or not 1 <= workers <= MAX_LOCAL_WORKERS):
        raise ValueError(f"`workers` must be an integer from 1 to {MAX_LOCAL_WORKERS}, got {workers!r}.")
    if scheduler is not None:
        _check_scheduler(scheduler)
        if workers is not None:
            raise ValueError("give either `workers` (local cluster) or `scheduler`, not both.")
    if batch_size is not None and (isinstance(batch_size, bool) or not isinstance(batch_size, int)
                                   or batch_size < 1):
        raise ValueError(f"`batch_size` must be a positive integer, got {batch_size!r}.")

    if not isinstance(store, (str, os.PathLike)) or not str(store).strip():
        raise ValueError(f"`store` must be a directory name, got {store!r}.")
    path = Path(store)
    if resume and holds_sweep(path):
        with SweepStore.open(path, spec) as st:
            plan = _plan(st, retry_failed, batch_size)
            if not plan["batches"]:  # nothing left to do: no cluster needed
                return _report(st, plan, scheduler, n_run=0, n_failed=0, n_batches=0, workers=0,
                               elapsed=0.0, startup=0.0)
            _check_target(st.spec.function, scheduler is None)
            with _connect(workers, scheduler) as conn:
                return _execute(st, plan, conn, scheduler, retry_failed, progress)
    if resume and spec is None:
        raise ValueError(f"`store` {str(path)!r} holds no sweep to resume.")
    # a new sweep: everything that can fail to start is checked before the store exists
    SweepStore.check_new(path)
    _check_target(spec.function, scheduler is None)
    with _connect(workers, scheduler) as conn, SweepStore.create(path, spec) as st:
        return _execute(st, _plan(st, retry_failed, batch_size), conn, scheduler, retry_failed, progress)


def _plan(st: SweepStore, retry_failed: bool, batch_size) -> dict:
    """Points still to run (as batches) and the count of those kept from the store."""
    spec = st.spec
    task = get_task(spec.function)
    finished = st.finished()
    pending, skipped = [], 0
    for pid, params in zip(spec.ids(), spec.iter_points()):
        status = finished.get(pid)
        if status == "ok" or (status is not None and not retry_failed):
            skipped += 1
        else:
            pending.append((pid, params))
    damaged = {p for d in st.damage for p in d.points} - set(finished)
    return {"batches": _batches(pending, batch_size or task.batch_size), "pending": pending, "skipped": skipped,
            "n_total": skipped + len(pending), "target": task.target,
            "n_damaged": len(damaged & set(spec.ids()))}


def _report(st: SweepStore, plan: dict, scheduler, *, n_run, n_failed, n_batches, workers, elapsed,
            startup) -> SweepReport:
    ids = set(st.spec.ids())
    finished = st.finished()
    n_failed_total = sum(1 for pid, s in finished.items() if s != "ok" and pid in ids)
    n_total, skipped = plan["n_total"], plan["skipped"]
    return SweepReport(store=str(st.path), function=st.spec.function, n_total=n_total, n_run=n_run,
                       n_failed=n_failed, n_skipped=skipped, n_pending=n_total - skipped - n_run,
                       n_batches=n_batches, workers=workers, scheduler=scheduler or "local",
                       elapsed=elapsed, startup=startup, rate=n_run / elapsed if elapsed > 0 else 0.0,
                       n_failed_total=n_failed_total, n_damaged=plan["n_damaged"],
                       damage=tuple(str(d) for d in st.damage))


def _execute(st: SweepStore, plan: dict, conn: _Connection, scheduler, retry_failed, progress) -> SweepReport:
    from dask.distributed import as_completed

    spec, client = st.spec, conn.client
    batches, pending, skipped, n_total = plan["batches"], plan["pending"], plan["skipped"], plan["n_total"]
    n_run = n_failed = 0
    bar = None
    t0 = time.perf_counter()
    try:
        with _quiet_dask():
            bar = _progress_bar(n_total, skipped, progress)
            failed_before = sum(1 for s in st.finished().values() if s != "ok") if not retry_failed else 0
            bar.set_postfix(done=skipped - failed_before, failed=failed_before, remaining=len(pending))
            futures, batch_of = [], {}
            for bid, chunk in batches:
                fut = client.submit(run_batch, plan["target"], chunk, spec.fixed, key=f"elastocap-sweep-{bid}",
                                    pure=False)
                futures.append(fut)
                batch_of[fut.key] = (bid, chunk)
            # group commit: whatever finished while the last shard was written goes into one shard
            done = as_completed(futures, loop=client.loop, with_results=True, raise_errors=False)
            for group in done.batches():
                bids, rows = [], []
                for fut, res in group:
                    bid, chunk = batch_of[fut.key]
                    bids.append(bid)
                    if fut.status == "error":  # the batch is lost, its points are recorded as failed
                        exc = res[1] if isinstance(res, tuple) else res
                        err = f"batch lost: {_error_text(exc)}"
                        rows += [{"id": pid, "status": "failed", "error": err, "elapsed": float("nan"),
                                  "outputs": {}} for pid, _ in chunk]
                    else:
                        rows += res
                    fut.release()
                st.write_batch(bids[0] if len(bids) == 1 else _batch_id(bids), rows, bids)
                n_run += len(rows)
                n_failed += sum(r["status"] != "ok" for r in rows)
                # the counts first, then the update that redraws the bar with them
                bar.set_postfix(done=skipped + n_run - n_failed - failed_before,
                                failed=failed_before + n_failed, remaining=n_total - skipped - n_run,
                                refresh=False)
                bar.update(len(rows))
            elapsed = time.perf_counter() - t0
    finally:
        if bar is not None:
            bar.close()
    return _report(st, plan, scheduler, n_run=n_run, n_failed=n_failed, n_batches=len(batches),
                   workers=conn.workers, elapsed=elapsed, startup=conn.startup)
