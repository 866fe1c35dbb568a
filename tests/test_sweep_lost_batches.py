"""Batches lost with a dying worker: each is recorded once, the sweep ends, the counts add up.

Hostile cases of the engine's "lost batch is run once more alone" rule (:meth:`_Run.collect`),
each on real dask: a result that looked finished but could not be gathered, and a local
cluster whose workers crash again and again.
"""

import os
import signal
import subprocess
import sys
import textwrap
from collections import Counter

import numpy as np
import pytest

from elastocap.sweep import engine, load_sweep, run_sweep
from elastocap.sweep.cluster import Connection
from elastocap.sweep.ctrl_c import InterruptFlag
from elastocap.sweep.spec import SweepSpec
from elastocap.sweep.store import SweepStore, read_manifest


def _recorded(path) -> Counter:
    return Counter(pid for rec in read_manifest(path)[0] for pid in rec["points"])


@pytest.fixture()
def inprocess_client():
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=1, processes=False, threads_per_worker=1, dashboard_address=":0") as cluster:
        with Client(cluster, set_as_default=False) as client:
            yield client


def test_a_result_that_cannot_be_gathered_is_run_again_not_swapped_with_another(tmp_path, inprocess_client):
    """A finished result that cannot be fetched (its worker died with it, the recomputation was killed
    too) is run again alone.  dask's ``gather(list, errors="skip")`` left it out of the list it
    returned: the results that followed it were filed under the wrong batch, one batch was recorded
    twice and one never.  Results are now fetched one by one, keyed, with a timeout."""
    client = inprocess_client
    spec = SweepSpec("selftest", axes={"x": [1.0, 2.0, 3.0, 4.0]})
    with SweepStore.create(tmp_path / "s", spec) as st:
        run = engine._Run(st, engine._Plan(st, False, 1), Connection(client, 1, 0.0))
        run.submit()
        futures = [f for _, _, f in run.inflight.values()]
        client.gather(futures)  # every batch finished; now all are collected in one step
        while run.done.qsize() < len(futures):
            pass  # the done callbacks run in a helper thread
        real_result, first, fired = type(futures[0]).result, futures[0], []

        def result_losing_the_first(self, timeout=None):
            if self.key == first.key:
                fired.append(self.key)
                first.cancel()  # what a result lost with its worker turns into while being gathered
            return real_result(self, timeout=timeout)

        type(first).result = result_losing_the_first
        try:
            run.collect(timeout=30)
        finally:
            type(first).result = real_result
        assert fired == [first.key] and len(run.suspects) == 1 and len(run.parts) == 3
        run.loop(None, InterruptFlag())  # the suspect runs again alone
    counts = _recorded(tmp_path / "s")
    assert sorted(counts.values()) == [1, 1, 1, 1] and len(counts) == 4  # each point exactly once
    ds = load_sweep(tmp_path / "s")
    assert ds.attrs["n_ok"] == 4 and ds.attrs["n_pending"] == 0
    np.testing.assert_array_equal(ds["sum"].values, [1.0, 2.0, 3.0, 4.0])
    assert run.n_run == 4 and run.n_failed == 0


def test_a_batch_cancelled_while_run_alone_is_run_again_not_failed(tmp_path, inprocess_client):
    """dask cancels every future when it loses the scheduler, also on a reconnect to a restarted one:
    the batches in flight then became suspects, and the one being run alone when it happened again was
    recorded as failed ("batch lost: result cancelled"), though none of its points had failed and a
    resume skips it.  A cancelled batch is run again."""
    client = inprocess_client
    spec = SweepSpec("selftest", axes={"x": [1.0, 2.0, 3.0]}, fixed={"sleep": 0.5})
    with SweepStore.create(tmp_path / "s", spec) as st:
        run = engine._Run(st, engine._Plan(st, False, 1), Connection(client, 1, 0.0))
        run.suspects.extend(run.batches)  # as if lost with others in flight: each to be run alone
        run.submit()
        ((bid, _, fut),) = run.inflight.values()
        assert bid in run.alone
        fut.cancel()  # what losing the scheduler does to it
        run.collect(timeout=30)
        assert not run.parts and len(run.suspects) == 3 and not run.inflight
        run.loop(None, InterruptFlag())
    ds = load_sweep(tmp_path / "s")
    assert ds.attrs["n_ok"] == 3 and ds.attrs["n_failed"] == 0 and ds.attrs["n_pending"] == 0
    assert sorted(_recorded(tmp_path / "s").values()) == [1, 1, 1]


def test_a_batch_cancelled_alone_again_and_again_is_recorded_failed_in_the_end(tmp_path, inprocess_client):
    """A cluster that cancels a batch every time it runs alone does not keep the sweep for ever: after
    :data:`engine.CANCELLED_RERUNS` reruns its points are recorded as lost."""
    spec = SweepSpec("selftest", axes={"x": [1.0]}, fixed={"sleep": 0.5})
    with SweepStore.create(tmp_path / "s", spec) as st:
        run = engine._Run(st, engine._Plan(st, False, 1), Connection(inprocess_client, 1, 0.0))
        run.suspects.extend(run.batches)
        for _ in range(engine.CANCELLED_RERUNS + 1):
            run.submit()
            ((_, _, fut),) = run.inflight.values()
            fut.cancel()
            run.collect(timeout=30)
        assert not run.inflight and not run.suspects and len(run.parts) == 1
        run.commit()
    ds = load_sweep(tmp_path / "s")
    assert list(ds.status.values) == ["failed"] and ds.error.values[0] == "batch lost: result cancelled"


def test_suspects_left_when_the_cluster_is_gone_end_the_sweep_pending(tmp_path, inprocess_client):
    """Batches waiting to be run alone, none in flight, and the client closed (dask gave up on the
    scheduler between collecting the cancelled batches and submitting the next): nothing could be
    submitted and nothing was waited on, so the loop spun at full CPU for ever.  It stops, one warning,
    the suspects pending."""
    import threading
    import warnings

    spec = SweepSpec("selftest", axes={"x": [1.0, 2.0]})
    with SweepStore.create(tmp_path / "s", spec) as st:
        conn = Connection(inprocess_client, 1, 0.0, dead=lambda: True, gone="the scheduler is lost")
        run = engine._Run(st, engine._Plan(st, False, 1), conn)
        run.suspects.extend(run.batches)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            loop = threading.Thread(target=run.loop, args=(None, InterruptFlag()), daemon=True)
            loop.start()
            loop.join(20)
        assert not loop.is_alive(), "the loop spun with suspects and a dead cluster"
    said = [str(w.message) for w in caught if "sweep stopped" in str(w.message)]
    assert len(said) == 1 and "the scheduler is lost; the 2 points" in said[0]
    assert load_sweep(tmp_path / "s").attrs["n_pending"] == 2


CRASHING_SWEEP = """
import sys
import dask
import distributed  # noqa: F401 - its defaults loaded before the config below is set
from elastocap.sweep import run_sweep

if __name__ == "__main__":
    pts = [{"x": 1.0, "crash": True}] + [{"x": float(i)} for i in range(2, 8)]
    with dask.config.set({"distributed.deploy.lost-worker-timeout": "10ms", "distributed.scheduler.allowed-failures": 1}):
        rep = run_sweep("selftest", points=pts, store=sys.argv[1], workers=2, batch_size=1, progress=False)
        assert dask.config.get("distributed.deploy.lost-worker-timeout") == "10ms"  # the caller's, restored
    print(rep.n_run, rep.n_failed, rep.n_pending)
"""


def test_workers_that_keep_dying_are_restarted_until_the_sweep_ends(tmp_path):
    """dask closes for good a worker that has not come back ``lost-worker-timeout`` after it died
    (15 s; here 10 ms, shorter than any restart, as a loaded machine's repeated crashes make it):
    the local cluster then ran out of workers and the sweep waited for ever."""
    proc = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(CRASHING_SWEEP), str(tmp_path / "s")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    try:
        out, err = proc.communicate(timeout=180)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail("the sweep never ended: its local cluster lost its workers for good")
    assert proc.returncode == 0, err.decode()[-2000:]
    assert out.decode().split() == ["7", "1", "0"]
    ds = load_sweep(tmp_path / "s")
    assert list(ds.status.values) == ["failed"] + ["ok"] * 6 and ds.error.values[0].startswith("batch lost:")
    assert sorted(_recorded(tmp_path / "s").values()) == [1] * 7


DYING_CLUSTER = """
import sys
import distributed  # noqa: F401
from elastocap.cli import main
from elastocap.sweep import cluster

if __name__ == "__main__":
    # as if dask closed the workers for good: each nanny is closed 10 ms after its worker died
    cluster.LOCAL_CLUSTER_CONFIG = {"distributed.deploy.lost-worker-timeout": "10ms",
                                    "distributed.scheduler.allowed-failures": 1}
    sys.exit(main(sys.argv[1:]))
"""


def test_a_local_cluster_that_lost_every_worker_for_good_ends_the_sweep_with_the_rest_pending(tmp_path):
    """Once every nanny of the local cluster has closed, no task will ever run: the sweep stops
    waiting, keeps what finished, leaves the rest pending, says so in one line, exit status 1;
    resuming (with a cluster that works) completes it."""
    points = tmp_path / "points.json"
    points.write_text('[{"x": 1.0, "crash": true}' + "".join(f', {{"x": {i}.0}}' for i in range(2, 8)) + "]")
    store = tmp_path / "s"
    argv = ["sweep", "selftest", "--points", str(points), "-o", str(store), "--workers", "2", "--no-progress"]
    proc = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(DYING_CLUSTER), *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    try:
        out, err = proc.communicate(timeout=180)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail("the sweep never ended: it waited for ever on a cluster without workers")
    lines = err.decode().splitlines()
    assert proc.returncode == 1 and len(lines) == 1 and lines[0].startswith("elastocap: warning: sweep stopped:"), err
    counts = _recorded(store)
    assert set(counts.values()) <= {1}  # nothing recorded twice
    ds = load_sweep(store)
    assert ds.attrs["n_pending"] == 7 - len(counts) > 0  # the crashing point at least
    (pending,) = [line.split()[1] for line in out.decode().splitlines() if line.startswith("pending ")]
    assert int(pending) == ds.attrs["n_pending"]

    import dask

    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        report = run_sweep(store=store, resume=True, workers=2, progress=False)
    assert report.n_run == 7 - len(counts) and report.n_pending == 0 and report.n_failed_total == 1
    assert sorted(_recorded(store).values()) == [1] * 7
    ds = load_sweep(store)
    assert list(ds.status.values) == ["failed"] + ["ok"] * 6 and ds.attrs["n_pending"] == 0


def test_an_abandoned_fetch_is_not_logged_after_the_sweep():
    """asyncio logs "Task exception was never retrieved" for the result fetch dask abandoned when it
    garbage-collects the task -- possibly after the sweep restored the log levels; only that record
    is dropped (CI saw the dead-cluster sweep print it after its one warning line)."""
    import asyncio
    import gc
    import logging

    from distributed.client import AllExit

    from elastocap.sweep.cluster import quiet_dask

    with quiet_dask():
        pass  # installs the filter for the process
    records = []

    class Keep(logging.Handler):
        def emit(self, record):
            records.append(record)

    handler = Keep()
    log = logging.getLogger("asyncio")
    level = log.level
    log.setLevel(logging.DEBUG)  # an earlier test's interrupted sweep leaves it silenced on purpose
    log.addHandler(handler)
    try:
        for exc in (AllExit(), ValueError("kept")):
            loop = asyncio.new_event_loop()

            async def fail(exc=exc):
                raise exc

            task = loop.create_task(fail())
            loop.run_until_complete(asyncio.sleep(0))
            loop.close()
            del task
            gc.collect()
    finally:
        log.removeHandler(handler)
        log.setLevel(level)
    assert [type(r.exc_info[1]).__name__ for r in records if r.exc_info] == ["ValueError"]
