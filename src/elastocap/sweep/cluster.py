"""The dask client of a sweep: a local cluster started here, or a running scheduler, and Ctrl-C.

The terminal's Ctrl-C reaches the whole process group, local dask workers included; workers
then died with ``KeyboardInterrupt`` tracebacks from the middle of their imports (34-67
lines).  So while a local cluster lives, the processes multiprocessing spawns (dask's workers,
and its resource tracker) start with SIGINT *ignored*, set in the child between fork and exec
(:func:`_spawn_ignoring_sigint`): an ignored disposition survives the exec, where a blocked
signal mask does not (the spawn launcher resets it), and this process itself never stops
listening.  Only this process acts on Ctrl-C, also while the cluster starts (it starts in a
helper thread; this thread waits in steps of :data:`POLL` seconds): it abandons the cluster at
once -- its worker processes killed, dask's exit-time clean-up of it disabled, dask's logging
kept silent -- and lets the ``KeyboardInterrupt`` go on (the command line prints one line and
exits with 130).  Worker processes also end by themselves when this process dies (dask's
parent-alive pipe).  The workers are started as dask starts them otherwise (``spawn``: a fresh
interpreter with the current environment).
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import threading
import time
from dataclasses import dataclass

__all__ = [
    "connect",
    "Connection",
    "SCHEDULER_TIMEOUT",
    "CLUSTER_LOG_LEVEL",
    "LOCAL_SCHEDULER_CONFIG",
    "LOCAL_CLUSTER_CONFIG",
]

#: seconds to wait for a connection to a ``scheduler`` address
SCHEDULER_TIMEOUT = 10
#: dask log level while a sweep runs: failed points and lost batches are recorded in the
#: store, dask's tracebacks about them would only repeat them on stderr
CLUSTER_LOG_LEVEL = logging.CRITICAL
#: scheduler settings of the local cluster: no tasks queued on a busy worker, so that a
#: worker that dies (segfault, out of memory) takes only its running batch with it
LOCAL_SCHEDULER_CONFIG = {"distributed.scheduler.worker-saturation": 1.0}
#: settings held for the whole life of the local cluster: dask closes a worker's nanny for good
#: once its worker has not come back ``lost-worker-timeout`` (15 s) after it died; a task that
#: crashes its worker again and again (each lost batch is retried, then run once more alone)
#: on a loaded machine then left the sweep without workers, waiting for ever
LOCAL_CLUSTER_CONFIG = {"distributed.deploy.lost-worker-timeout": f"{10**9}s"}
#: seconds between checks for Ctrl-C while the cluster starts
POLL = 0.05


def _never() -> bool:
    return False


@dataclass
class Connection:
    """A connected dask ``client`` with ``workers`` workers, ``startup`` seconds to connect.

    ``dead()`` is True once the cluster can never run a task again: a local cluster whose every
    worker's nanny has closed (:meth:`_Local.dead`), or a remote scheduler this client lost for good
    (dask closes the client when it cannot reconnect within ``distributed.comm.timeouts.connect``;
    its futures then never finish, and the sweep waited for ever).  ``gone`` says which, for the
    sweep's warning.  A remote cluster may get workers back at any time, so losing its workers is
    not death; ``idle()`` is True while it has no worker at all (the sweep then says that it waits,
    see :data:`.engine.NO_WORKERS_WARN_SECONDS`), None for a local cluster.
    """

    client: object
    workers: int
    startup: float
    dead: object = _never
    idle: object = None
    gone: str = "every worker of the local cluster is gone for good (dask closed them after they kept dying)"


class _AbandonedFetchFilter(logging.Filter):
    """Drops asyncio's "Task exception was never retrieved" for a result fetch that dask abandoned
    (``distributed.client.AllExit``): asyncio logs it when the task is garbage-collected, which may be
    after :func:`quiet_dask` has restored the log levels (while the client closes), so the sweep's one
    warning line came with a 6-line traceback, 1 run in ~5 on a loaded machine.  Only that record."""

    def filter(self, record: logging.LogRecord) -> bool:
        exc = record.exc_info[1] if record.exc_info else None
        return not (
            exc is not None and type(exc).__name__ == "AllExit" and type(exc).__module__.startswith("distributed")
        )


_ABANDONED_FETCH = _AbandonedFetchFilter()


@contextlib.contextmanager
def quiet_dask():
    """Silence the driver's dask loggers (the scheduler of a local cluster runs here), and asyncio's,
    which reports the exception of a result fetch that dask abandoned when its worker was lost
    ("Task exception was never retrieved ... AllExit"): the sweep records that loss itself."""
    loggers = [logging.getLogger("distributed"), logging.getLogger("asyncio")]
    loggers += [  # dask's config gives some a level of their own (distributed.client: "Failed to reconnect")
        logger
        for name, logger in list(logging.root.manager.loggerDict.items())
        if name.startswith("distributed.") and isinstance(logger, logging.Logger) and logger.level != logging.NOTSET
    ]
    if _ABANDONED_FETCH not in logging.getLogger("asyncio").filters:
        logging.getLogger("asyncio").addFilter(_ABANDONED_FETCH)  # for the process: see the filter
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(CLUSTER_LOG_LEVEL)
    try:
        yield
    except KeyboardInterrupt:  # an abandoned cluster may still log as it falls apart: stay quiet
        levels = [CLUSTER_LOG_LEVEL] * len(loggers)
        raise
    finally:
        for logger, level in zip(loggers, levels):
            logger.setLevel(level)


# ----------------------------------------------------------------------------- workers ignore Ctrl-C
def _ignore_sigint() -> None:
    """In the child, between fork and exec: SIGINT ignored, then unblocked (see :func:`_sigint_blocked`;
    a Ctrl-C that arrived since the fork was held pending and is discarded)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


@contextlib.contextmanager
def _sigint_blocked():
    """SIGINT blocked in this thread while it forks a worker: the child inherits the mask, so a
    Ctrl-C landing between the fork and :func:`_ignore_sigint` waits instead of raising
    KeyboardInterrupt inside the interpreter's after-fork hooks ("Exception ignored in
    _after_fork", an extra stderr line).  The parent sees a Ctrl-C of that moment once unblocked."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


#: Popen objects of the spawned processes, kept so that they are never collected (multiprocessing
#: waits for these processes itself; a collected Popen would reap them behind its back)
_SPAWNED: list = []
_SPAWN_LOCK = threading.Lock()
_spawn_users = 0
_spawn_original = None


#: how multiprocessing's spawn command starts (``python -c PROG --multiprocessing-fork``)
_SPAWN_PROG = "from multiprocessing.spawn import spawn_main; spawn_main("


def _quiet_if_orphaned(prog: str) -> str:
    """``prog`` (a worker's bootstrap) ending silently if it fails once its parent is gone.

    A worker spawned just before an interrupted driver exits cannot read its start-up data any
    more (its semaphores are gone, or the pipe is closed: ``EOFError``) and would print that
    traceback; a start-up data pipe that ends early only ever means that the driver abandoned the
    spawn.  Any other failure with its parent alive fails as before.
    """
    return (
        f"import os\ntry:\n    {prog}\nexcept SystemExit:\n    raise\nexcept EOFError:\n    os._exit(1)\n"
        f"except BaseException:\n"
        f"    if os.getppid() != {os.getpid()}:\n        os._exit(1)\n    raise\n"
    )


def _spawn_ignoring_sigint(path, args, passfds) -> int:
    """``multiprocessing.util.spawnv_passfds``, but the child ignores SIGINT from before its exec.

    A spawned worker also stays quiet if it fails to start because its parent died
    (:func:`_quiet_if_orphaned`); the resource tracker spawned this way is told not to warn about
    the semaphores of an abandoned cluster (it still removes them).
    """
    import subprocess

    args = list(args)
    if len(args) >= 2 and args[-2].startswith(_SPAWN_PROG):
        args[-2] = _quiet_if_orphaned(args[-2])
    if "resource_tracker" in args[-1]:
        args.insert(1, "-Wignore::UserWarning:multiprocessing.resource_tracker")
    with _sigint_blocked():
        proc = subprocess.Popen(
            args, executable=path, pass_fds=tuple(sorted(map(int, passfds))), close_fds=True, preexec_fn=_ignore_sigint
        )
    _SPAWNED.append(proc)  # never polled either: that would reap the process too
    return proc.pid


@contextlib.contextmanager
def _workers_ignore_sigint():
    """While this lasts, multiprocessing spawns its processes with SIGINT ignored (POSIX only).

    After a Ctrl-C the launcher stays in place for the rest of the process: the threads of an
    abandoned cluster may still start a worker, which then starts the quiet way too.
    """
    global _spawn_users, _spawn_original
    from multiprocessing import util

    if os.name != "posix":
        yield
        return
    with _SPAWN_LOCK:
        if _spawn_users == 0:
            _spawn_original, util.spawnv_passfds = util.spawnv_passfds, _spawn_ignoring_sigint
        _spawn_users += 1
    interrupted = False
    try:
        yield
    except KeyboardInterrupt:
        interrupted = True
        raise
    finally:
        if not interrupted:
            with _SPAWN_LOCK:
                _spawn_users -= 1
                if _spawn_users == 0:
                    util.spawnv_passfds = _spawn_original


def _children() -> set[int]:
    import psutil

    with contextlib.suppress(psutil.Error):
        return {p.pid for p in psutil.Process().children(recursive=True)}
    return set()


class _Local:
    """A LocalCluster started in a helper thread, abandoned at once on Ctrl-C.

    Everything slow -- importing dask, starting the cluster, the caller's ``meanwhile`` --
    runs in helper threads, so that a Ctrl-C finds this thread in its wait loop, never in the
    middle of an import (where Python may turn it into another error or swallow it).
    """

    def __init__(self, workers: int):
        self.workers = workers
        self.cluster = self.client = None
        self.errors: list[BaseException] = []
        self.abandoned = False
        self._instances, self._before = None, set()
        self._children = _children()
        self._config = None  # LOCAL_CLUSTER_CONFIG, set while the cluster lives

    def _start(self) -> None:
        try:
            import dask
            from dask.distributed import Client, LocalCluster
            from distributed.deploy.spec import SpecCluster

            self._instances = SpecCluster._instances
            self._before = set(map(id, self._instances))
            self._config = dask.config.set(LOCAL_CLUSTER_CONFIG)  # read by the cluster as workers die
            with dask.config.set(LOCAL_SCHEDULER_CONFIG):
                self.cluster = LocalCluster(
                    n_workers=self.workers,
                    processes=True,
                    threads_per_worker=1,
                    dashboard_address=":0",
                    silence_logs=CLUSTER_LOG_LEVEL,
                )
            if self.abandoned:  # Ctrl-C came while it started: it is not to be used, nor closed at exit
                self.abandon()
                return
            self.client = Client(self.cluster, set_as_default=False)
        except BaseException as exc:  # noqa: BLE001 - re-raised in the calling thread
            self.errors.append(exc)

    def _run(self, func) -> None:
        try:
            func()
        except BaseException as exc:  # noqa: BLE001 - re-raised in the calling thread
            self.errors.append(exc)

    def start(self, meanwhile=None):
        threads = [threading.Thread(target=self._start, name="elastocap-sweep-cluster", daemon=True)]
        if meanwhile is not None:
            threads.append(
                threading.Thread(target=self._run, args=(meanwhile,), name="elastocap-sweep-prepare", daemon=True)
            )
        for thread in threads:
            thread.start()
        for thread in threads:
            while thread.is_alive():  # Ctrl-C is seen here, within POLL seconds
                thread.join(POLL)
        if self.errors:
            raise self.errors[0]
        return self.client

    def abandon(self) -> None:
        """Kill the cluster's worker processes now; dask's exit-time close skips it."""
        import psutil

        self.abandoned = True
        for inst in list(self._instances or ()):
            if id(inst) not in self._before:
                inst.shutdown_on_close = False
                for nanny in list(getattr(inst, "workers", {}).values()):
                    with contextlib.suppress(Exception):
                        nanny.close_gracefully()  # a nanny so marked does not restart its killed worker
        for pid in _children() - self._children:
            with contextlib.suppress(psutil.Error):
                proc = psutil.Process(pid)
                if "spawn_main" in " ".join(proc.cmdline()):
                    proc.kill()  # a worker (the resource tracker cleans up after them and exits itself)
        self._restore_config()

    def dead(self) -> bool:
        """Every worker's nanny has closed (or failed) for good: no task will run here again."""
        from distributed.core import Status

        try:
            nannies = list(self.cluster.workers.values())
        except Exception:  # noqa: BLE001 - changed while read (the cluster's own thread): ask again later
            return False
        return not any(
            getattr(n, "status", None) not in (Status.closing, Status.closed, Status.failed) for n in nannies
        )

    def close(self) -> None:
        with contextlib.suppress(Exception):
            if self.client is not None:
                self.client.close()
        with contextlib.suppress(Exception):
            if self.cluster is not None:
                self.cluster.close()
        self._restore_config()

    def _restore_config(self) -> None:
        config, self._config = self._config, None
        if config is not None:
            config.__exit__(None, None, None)


@contextlib.contextmanager
def connect(workers, scheduler, meanwhile=None):
    """A dask client: a new local cluster of ``workers`` processes, or the scheduler at ``scheduler``.

    ``meanwhile()`` runs in this thread while a local cluster starts (before connecting to a
    scheduler): work that need not wait for the workers.
    """
    t0 = time.perf_counter()
    with quiet_dask():
        if scheduler is None:
            import psutil  # noqa: F401 - imported here, not while Ctrl-C may come (see _Local)

            with _workers_ignore_sigint():
                local = _Local(workers or os.cpu_count() or 1)
                try:
                    client = local.start(meanwhile)
                    yield Connection(client, len(client.nthreads()), time.perf_counter() - t0, local.dead)
                except KeyboardInterrupt:
                    local.abandon()
                    raise
                except BaseException:
                    local.close()
                    raise
                else:
                    local.close()
            return
        from dask.distributed import Client

        if meanwhile is not None:
            meanwhile()
        try:
            client = Client(scheduler, set_as_default=False, timeout=SCHEDULER_TIMEOUT)
        except (OSError, TimeoutError) as exc:
            raise ValueError(f"`scheduler` {scheduler} is not reachable: {exc}") from exc
        except Exception as exc:  # noqa: BLE001 - something else answered (an HTTP server, a proxy)
            # its reply read as a dask frame length asks for exabytes (MemoryError) or fails to parse
            _discard_half_built_client(exc.__traceback__)
            raise ValueError(
                f"`scheduler` {scheduler} is not a dask scheduler: its answer could not be read "
                f"({type(exc).__name__}); give the address the scheduler printed (tcp://HOST:PORT)"
            ) from None
        try:
            yield Connection(
                client,
                len(client.nthreads()),
                time.perf_counter() - t0,
                dead=lambda: client.status in ("closing", "closed"),
                idle=lambda: not client.nthreads(),
                gone=f"the connection to the scheduler {scheduler} is lost for good (dask closed the client "
                "after failing to reconnect)",
            )
        finally:
            with contextlib.suppress(Exception):
                client.close(timeout=2)


def _discard_half_built_client(tb) -> None:
    """Close the ``Client`` whose constructor raised (found in the traceback ``tb``) now, quietly:
    left to its ``__del__`` it waits 20 s to close and prints an ignored-exception traceback."""
    from dask.distributed import Client

    while tb is not None:
        client = tb.tb_frame.f_locals.get("self")
        tb = tb.tb_next
        if isinstance(client, Client):
            with contextlib.suppress(Exception):
                client._loop_runner.stop()  # noqa: SLF001 - no public way to drop a client never connected
            client.status = "closed"  # its __del__ then has nothing to close
            return
