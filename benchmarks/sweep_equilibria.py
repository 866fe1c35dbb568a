"""``sweep equilibria`` over 1e4, 1e5 and 1e6 points on a local cluster of 2 workers.

Case (fixed): ``run_sweep("equilibria", grid=...)`` over ``Gamma = logspace(-2, 5, m)`` x
``H_inf = geomspace(0.3, 300, m)`` (``m`` = 100, 316, 1000), ``workers=2`` (a
:class:`~dask.distributed.LocalCluster` started by the sweep), the task's default batch
(:data:`elastocap.sweep.tasks.EQUILIBRIA_BATCH` points per dask task, vectorised on the compiled grid
statics); and, as the "before", the point-by-point task
(:func:`elastocap.sweep.tasks.equilibria_task`, 200 points per dask task, what ``equilibria``
ran until v0.3) at 1e4 points.

Printed, medians over ``--repeats``: the sweep's wall time (``SweepReport.elapsed``: planning,
the workers, the shards and the manifest, cluster start-up excluded), the start-up, and CPU
seconds of the driver (this process: planning, writing the store, dask's scheduler) and of the
worker processes (``RUSAGE_CHILDREN``, reaped when the cluster closes; start-up included).  The
machine is shared: the CPU times are the comparable numbers, the wall times depend on the load
(printed).  Accuracy beside the time: at ``--check`` points drawn from the store, the number of
points whose count of equilibria differs from :func:`elastocap.statics.equilibria`'s and the
largest relative difference of ``R_M``, force and energy.

Measured 2026-12-18 on the shared 2-core machine under load from other engineers' jobs (1-minute
load 8-9: the wall times are 2-3 times what the CPU allows, compare the CPU), median of 3::

    task                     points  batch  wall [s]  start-up [s]  CPU driver [s]  CPU workers [s]  CPU us/point
    point by point (before)  1e+04   200    7.63      5.7           1.57            4.02             559.5
    batched, compiled        1e+04   20000  3.94      2.9           0.54            2.45             298.7
    batched, compiled        1e+05   20000  7.68      4.3           1.02            4.87             58.9
    batched, compiled        1e+06   20000  24.10     3.9           4.60            8.26             12.9

Accuracy: 0 of 300 sampled points with another count of equilibria, largest relative difference
of R_M, force and energy 0 (the grid statics repeats the single point's arithmetic).  The
workers' CPU includes their start-up (~2.3 s each: dask, numpy, numba and the kernels); at 1e4
points that is all of it (one batch: one worker).  At 1e6 the 12.9 CPU-s would be ~6.5 s on two
free cores; on this loaded machine the target (<= 10 s) was not reached in wall time.  With
5000 points per task the 1e6 sweep took 17-18 CPU-s.

Again at 16:40 the same day on the machine with nothing else running (load average 0.8 before,
1.5 at the end), median of 3, ``--sizes 1e6 --check 100``::

    task                     points  batch  wall [s]  start-up [s]  CPU driver [s]  CPU workers [s]  CPU us/point  count differs
    point by point (before)  1e+04   200    1.48      0.7           1.10            2.98             408.0         0/100
    batched, compiled        1e+06   20000  6.09      0.7           4.28            8.10             12.4          0/100

so a sweep of a million points takes 6.1 s of wall time on two free cores (target <= 10 s).

Run: ``python benchmarks/sweep_equilibria.py [--repeats 3] [--sizes 1e4 1e5 1e6] [--check 300] [--batch N ...]``.
"""

from __future__ import annotations

import argparse
import math
import os
import resource
import shutil
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

REPEATS, CHECK = 3, 300
SIZES = (1e4, 1e5, 1e6)
BEFORE_SIZE = 1e4
POINTWISE = "equilibria_pointwise"


def grid_of(n: float) -> dict:
    m = int(round(math.sqrt(n)))
    return {"gamma": np.logspace(-2, 5, m).tolist(), "hinf": np.geomspace(0.3, 300, m).tolist()}


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _once(function: str, grid: dict, store: Path, batch_size) -> dict:
    from elastocap.sweep import run_sweep

    c0, w0 = time.process_time(), _children_cpu()
    rep = run_sweep(function, grid=grid, store=store, workers=2, batch_size=batch_size, progress=False)
    return {
        "elapsed": rep.elapsed,
        "startup": rep.startup,
        "driver_cpu": time.process_time() - c0,
        "worker_cpu": _children_cpu() - w0,
        "failed": rep.n_failed,
        "n": rep.n_run,
        "batches": rep.n_batches,
    }


def accuracy(store: Path, n_check: int, seed: int = 0) -> dict:
    """Disagreements with :func:`elastocap.statics.equilibria` at ``n_check`` points of the store."""
    from elastocap import statics
    from elastocap.sweep import load_sweep
    from elastocap.sweep.tasks import MAX_BRANCHES

    ds = load_sweep(store)
    rng = np.random.default_rng(seed)
    gi = rng.integers(0, ds.sizes["gamma"], n_check)
    hi = rng.integers(0, ds.sizes["hinf"], n_check)
    count_diff, rel = 0, 0.0
    for i, j in zip(gi, hi):
        p = ds.isel(gamma=int(i), hinf=int(j))
        eqs = statics.equilibria(float(p.gamma), float(p.hinf))
        if len(eqs) != int(p.n_equilibria):
            count_diff += 1
            continue
        for k, e in enumerate(eqs[:MAX_BRANCHES]):
            for key in ("r_m", "force", "energy"):
                got, want = float(p[f"{key}_{k}"]), getattr(e, key)
                rel = max(rel, abs(got - want) / max(abs(want), 1e-300))
    return {"count_diff": count_diff, "rel": rel}


def _row(label: str, n: int, batch, runs: list, acc: dict) -> list:
    med = {k: statistics.median(r[k] for r in runs) for k in ("elapsed", "startup", "driver_cpu", "worker_cpu")}
    cpu = med["driver_cpu"] + med["worker_cpu"]
    return [
        label,
        f"{n:.0e}" if n >= 1e4 else n,
        batch,
        f"{med['elapsed']:.2f}",
        f"{med['startup']:.1f}",
        f"{med['driver_cpu']:.2f}",
        f"{med['worker_cpu']:.2f}",
        f"{cpu / n * 1e6:.1f}",
        max(r["failed"] for r in runs),
        f"{acc['count_diff']}/{acc['n']}",
        f"{acc['rel']:.1e}",
    ]


def main(argv=None) -> int:
    from _timing import print_table

    from elastocap.sweep.tasks import EQUILIBRIA_BATCH, register_task

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=REPEATS)
    ap.add_argument("--sizes", type=float, nargs="+", default=list(SIZES))
    ap.add_argument("--check", type=int, default=CHECK)
    ap.add_argument("--no-before", action="store_true", help="skip the point-by-point task")
    ap.add_argument(
        "--batch",
        type=int,
        nargs="+",
        default=None,
        help="points per dask task of the batched rows (default: the task's)",
    )
    args = ap.parse_args(argv)
    register_task(POINTWISE, "elastocap.sweep.tasks:equilibria_task", batch_size=200)
    cases = [] if args.no_before else [("point by point (before)", POINTWISE, BEFORE_SIZE, 200)]
    cases += [("batched, compiled", "equilibria", n, b) for n in args.sizes for b in (args.batch or [EQUILIBRIA_BATCH])]
    rows = []
    with tempfile.TemporaryDirectory(prefix="elastocap-bench-") as tmp:
        for label, function, n, batch in cases:
            grid = grid_of(n)
            runs = []
            for i in range(args.repeats):
                store = Path(tmp) / f"{function}-{n:g}-{i}"
                runs.append(_once(function, grid, store, batch))
                if i < args.repeats - 1:
                    shutil.rmtree(store)
            acc = accuracy(store, args.check) | {"n": args.check}
            shutil.rmtree(store)
            rows.append(_row(label, runs[0]["n"], batch, runs, acc))
    print(
        f"sweep equilibria on 2 local workers, median of {args.repeats} (load average at the end: "
        f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)"
    )
    print_table(
        rows,
        [
            "task",
            "points",
            "batch",
            "wall [s]",
            "start-up [s]",
            "CPU driver [s]",
            "CPU workers [s]",
            "CPU us/point",
            "failed",
            "count differs",
            "max rel. diff",
        ],
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
