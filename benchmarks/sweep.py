"""Sweep throughput on 1 and 2 local dask workers.

Cases (fixed):

* ``equilibria``: 40,000 points, Gamma = logspace(0, 4, 200) x H_inf = linspace(1, 20, 200),
  in the task's own batches (:data:`elastocap.sweep.tasks.EQUILIBRIA_BATCH` points per dask task,
  vectorised: two tasks, so that two workers have one each);
* ``simulate``: 64 short dynamic runs, Gamma = logspace(0, 1, 8) x H_inf = linspace(2, 6, 8),
  ``t_end = 1``, 60 cells, one run per dask task (skipped if :mod:`elastocap.dynamics` is missing).

Each case runs on a pre-started ``LocalCluster`` passed by address (the
scheduler path), so cluster start-up is excluded and reported separately; a
small warm-up sweep first imports the solvers on every worker.  Printed: the
median over ``--repeats`` of wall time, tasks/s and the parallel efficiency
``rate(2 workers) / (2 * rate(1 worker))``; ``batch`` is the points per dask task used.

Measured 2026-12-18 on the shared 2-core machine (1-minute load 3-5 from other jobs), median of 3::

    case         points  batch workers  time [s]   tasks/s efficiency failed
    equilibria    40000  20000       1      0.31  128344.9       1.00      0
    equilibria    40000  20000       2      0.40   99415.2       0.39      0
    simulate         64      1       1      7.61       8.4       1.00      0
    simulate         64      1       2      5.45      11.8       0.70      0
    cluster start-up [s]: 1 worker(s) 1.08, 2 worker(s) 2.21

In its own batches the equilibria sweep takes a few tenths of a second, most of it dask's
round trips and the store's writes rather than the solver: a second worker does not pay for
itself at this size (``benchmarks/sweep_equilibria.py`` times 1e4 to 1e6 points).

Run: ``python benchmarks/sweep.py [--repeats 3] [--workers 1 2]``.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

REPEATS = 3
WORKER_COUNTS = (1, 2)
EQ_GRID = {"gamma": np.logspace(0, 4, 200), "hinf": np.linspace(1, 20, 200)}
EQ_BATCH = None  # the task's default (run_sweep's batch_size=None)
DYN_GRID = {"gamma": np.logspace(0, 1, 8), "hinf": np.linspace(2, 6, 8)}
DYN_FIXED = {"t_end": 1.0, "mesh": 60}


def _cases():
    cases = [("equilibria", EQ_GRID, {}, EQ_BATCH)]
    try:
        import elastocap.dynamics  # noqa: F401
    except ImportError as exc:
        print(f"simulate case skipped: elastocap.dynamics is not available ({exc})")
    else:
        cases.append(("simulate", DYN_GRID, DYN_FIXED, 1))
    return cases


def _time_case(address, tmp: Path, function, grid, fixed, batch, repeats):
    from elastocap.sweep import run_sweep

    times, failed = [], 0
    for i in range(repeats):
        store = tmp / f"{function}-{i}"
        rep = run_sweep(
            function, grid=grid, fixed=fixed, store=store, scheduler=address, batch_size=batch, progress=False
        )
        times.append(rep.elapsed)
        failed = max(failed, rep.n_failed)
        shutil.rmtree(store)
    from elastocap.sweep.tasks import get_task

    n = int(np.prod([len(v) for v in grid.values()]))
    med = statistics.median(times)
    size = batch or get_task(function).batch_size
    return {"n": n, "batch": size, "time": med, "rate": n / med, "failed": failed}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=REPEATS)
    ap.add_argument("--workers", type=int, nargs="+", default=list(WORKER_COUNTS))
    args = ap.parse_args(argv)

    from dask.distributed import LocalCluster

    from elastocap.sweep import run_sweep

    cases = _cases()
    results, startup = {}, {}
    with tempfile.TemporaryDirectory(prefix="elastocap-bench-") as tmpdir:
        tmp = Path(tmpdir)
        for nw in args.workers:
            t0 = time.perf_counter()
            with LocalCluster(
                n_workers=nw, processes=True, threads_per_worker=1, dashboard_address=":0", silence_logs=50
            ) as cluster:
                startup[nw] = time.perf_counter() - t0
                for function, grid, fixed, _ in cases:  # warm-up: import the solvers on every worker
                    warm = {k: list(v[:1]) for k, v in grid.items()} | {"hinf": [3.0, 4.0]}
                    run_sweep(
                        function,
                        grid=warm,
                        fixed=fixed,
                        store=tmp / f"warm-{function}-{nw}",
                        scheduler=cluster.scheduler_address,
                        batch_size=1,
                        progress=False,
                    )
                for function, grid, fixed, batch in cases:
                    results[function, nw] = _time_case(
                        cluster.scheduler_address, tmp, function, grid, fixed, batch, args.repeats
                    )

    print(f"\nsweep throughput, median of {args.repeats} (cluster start-up excluded)")
    print(
        f"{'case':<11} {'points':>7} {'batch':>6} {'workers':>7} {'time [s]':>9} {'tasks/s':>9} "
        f"{'efficiency':>10} {'failed':>6}"
    )
    for function, *_ in cases:
        base = results.get((function, args.workers[0]))
        for nw in args.workers:
            r = results[function, nw]
            eff = r["rate"] / (nw / args.workers[0] * base["rate"])
            print(
                f"{function:<11} {r['n']:>7} {r['batch']:>6} {nw:>7} {r['time']:>9.2f} {r['rate']:>9.1f} "
                f"{eff:>10.2f} {r['failed']:>6}"
            )
    print("cluster start-up [s]: " + ", ".join(f"{nw} worker(s) {t:.2f}" for nw, t in startup.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
