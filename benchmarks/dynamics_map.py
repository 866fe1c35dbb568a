"""Benchmark: a map of touchdown runs over (adhesion W, film eps) on a local process pool.

Each point is ``simulate(1000, 5, 1e4, times=[1e4], film=eps, adhesion=W)`` -- the touchdown row
``t1000`` of ``benchmarks/dynamics.py`` with the film and adhesion of the point -- run in a
``concurrent.futures.ProcessPoolExecutor`` of ``--workers`` processes (2: the machine's cores).
Printed: the wall time of the whole map (pool start and the workers' first call, which loads
the cached compiled kernels, included), the median and total CPU time per run (summed in the
workers), the statuses, and the range of the final force.  Target: 100 runs in at most 60 s
on 2 workers.

``--sweep``: the same map as ``elastocap sweep simulate`` does it -- ``run_sweep("simulate",
grid={"adhesion": W, "film": eps}, fixed={"gamma": 1000, "hinf": 5, "t_end": 1e4}, workers=2)``
on a local dask cluster, one run per task, into a store -- printing the sweep's wall time
(cluster start-up apart), the CPU seconds of the driver and of the workers (``RUSAGE_CHILDREN``),
the runs' own time (``wall_time`` of each point, summed) and the same statuses and forces.
(The sweep task samples the default output times, the pool case only ``t_end``.)

Measured 2026-12-18, ``--sweep`` (the default 10 x 10 map: W = 0..1, eps = 5e-4..2e-3), on the
shared 2-core machine at load 6-8: 100 runs, all completed, final force 0.370-0.899; wall
839 s (+ 5.3 s start-up); CPU of the workers 643 s (6.4 s a run, start-up included), of the
driver 36 s (dask's scheduler over the 14 minutes).  The target (100 runs in <= 60 s) is not met:
the runs' CPU alone is 643 s, >= 320 s of wall on two free cores.

Measured 2026-12-18, before / after the Newton matrix in the frame of the step's start
(``elastocap.dynamics.solver.FRAME_FROM_STEP_START``), the code before it imported from a copy of
its ``src`` and run first, the same map, the same shared 2-core machine (other jobs running)::

    map                         load     wall [s]       CPU [s]                         steps/run (median)  statuses
    pool (this script)          1.8-3.1  141.8 / 127.8  per run median 1.44 / 1.30,     15420 / 14780       100 / 100 completed
                                                        total 149.9 / 127.4
    --sweep (dask, 2 workers)   1.8-5.2  183.5 / 164.0  workers 191.9 / 159.5,          --                  100 / 100 completed
                                                        driver 16.0 / 14.8

The three points of the map measured one by one (CPU s, steps, Newton convergence failures;
final force against rtol = 1e-8, atol = 1e-9 and against 640 cells)::

    W,   eps     cpu          steps          newton fail   F(1e4) vs rtol 1e-8    vs 640 cells
    0,   1e-3    0.28 / 0.25  2802 / 2772    8 / 2         -1.1e-6 / +2.0e-8      --
    0.5, 1e-3    1.83 / 1.84  16146 / 15299  688 / 287     -1.8e-5 / -2.0e-5      -8.3 % / -8.3 %
    1,   2e-3    3.09 / 2.42  25750 / 21046  4347 / 776    -8.4e-5 / +1.4e-5      -- / -16.5 %

The target (100 runs in <= 60 s) is still not met: the runs' CPU alone is ~127 s, >= 64 s of
wall on two free cores.  With adhesion a run takes 5-8 times the steps of W = 0 because the edge
of the adhered region is ~eps / sqrt(2 Gamma W) ~ 3e-5 wide against cells of ~6e-4 and crosses
the mesh by snapping one cell at a time, ~100 steps a cell (``elastocap.dynamics.solver``, the
paragraph after ``MEASURED_COMPILED``); the forces of those runs move by 8-17 % from 320 to 640
cells, so the map's cost and its accuracy both wait for a resolved (or sub-cell) contact line.

Measured 2026-12-18, after the mesh follows the outer edge of the adhered region
(``elastocap.dynamics.edge_remesh``; ``docs/film.md``, section 6): the three points above
(CPU s median of 3, steps) 0.26 / 2772, 1.61 / 13951, 1.81 / 16749 against 0.26 / 2772,
1.39 / 15299, 1.93 / 21046 before in the same session; the forces of W = 0.5 and 1 now agree
on 320/640/1280 cells to 5e-4 and 4e-4 (0.41136 and 0.45405 on 320).  The map (this script,
load 1.4-2.6, other jobs running): wall 101.8 s, CPU per run median 1.57 s, total 146.1 s,
steps per run median 13880, 100 / 100 completed, final force 0.3696 .. 0.4541 (was up to 0.899:
the runs whose outer edge snapped over coarse cells); with the restart after a move at 1 % of
the last step (``solver.EDGE_RESTART``, now 1e-8) it had been 124.3 s wall at load 1-3, CPU
median 1.62 s, total 149.3 s.  The target is further away: the moves of the
refinement cost about the steps they save, and the sealed stage's inner front still snaps.

Run: ``python benchmarks/dynamics_map.py [--w 0:1:10] [--eps 5e-4:2e-3:10] [--workers 2] [--sweep]``.
"""

from __future__ import annotations

import argparse
import collections
import resource
import statistics
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

GAMMA, HINF, T_END = 1000.0, 5.0, 1e4


def _grid(spec, log):
    lo, hi, n = spec.split(":")
    return (np.geomspace if log else np.linspace)(float(lo), float(hi), int(n))


def _warm(_=None):
    from elastocap.dynamics import simulate

    simulate(1.0, 5.0, 1e-3)
    return True


def one_run(point):
    """(W, eps) -> (W, eps, status, force at the end, steps, cpu seconds)."""
    from elastocap.dynamics import simulate

    w, eps = point
    c0 = time.process_time()
    r = simulate(GAMMA, HINF, T_END, times=[T_END], film=eps, adhesion=w)
    return w, eps, r.status, float(r.force[-1]), r.stats["nsteps"], time.process_time() - c0


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def sweep_map(ws, epss, workers: int) -> None:
    """The map through ``run_sweep("simulate", ...)`` on a local dask cluster (``--sweep``)."""
    from elastocap.sweep import load_sweep, run_sweep

    grid = {"adhesion": [float(w) for w in ws], "film": [float(e) for e in epss]}
    with tempfile.TemporaryDirectory(prefix="elastocap-bench-") as tmp:
        t0, c0, k0 = time.perf_counter(), time.process_time(), _children_cpu()
        rep = run_sweep(
            "simulate",
            grid=grid,
            fixed={"gamma": GAMMA, "hinf": HINF, "t_end": T_END},
            store=f"{tmp}/s",
            workers=workers,
            batch_size=1,
            progress=False,
        )
        total, driver, worker = time.perf_counter() - t0, time.process_time() - c0, _children_cpu() - k0
        ds = load_sweep(f"{tmp}/s")
        statuses = collections.Counter(str(s) for s in np.ravel(ds.run_status.values))
        runs = np.ravel(ds.wall_time.values)
        forces = np.ravel(ds.force.values)
    print(
        f"{rep.n_run} touchdown runs (Gamma={GAMMA:g}, H_inf={HINF:g}, t_end={T_END:g}) as `sweep simulate` "
        f"on {rep.workers} local dask workers: wall {rep.elapsed:.1f} s (+ start-up {rep.startup:.1f} s; "
        f"{total:.1f} s in all); CPU driver {driver:.1f} s, workers {worker:.1f} s; run time per run median "
        f"{np.nanmedian(runs):.2f} s, sum {np.nansum(runs):.1f} s; failed {rep.n_failed}; statuses "
        f"{dict(statuses)}; final force {np.nanmin(forces):.4g} .. {np.nanmax(forces):.4g}"
    )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--w", default="0:1:10", help="adhesion grid lo:hi:n (linear)")
    ap.add_argument("--eps", default="5e-4:2e-3:10", help="film grid lo:hi:n (logarithmic)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--sweep", action="store_true", help="run the map as `sweep simulate` on a local dask cluster")
    args = ap.parse_args(argv)
    if args.sweep:
        sweep_map(_grid(args.w, False), _grid(args.eps, True), args.workers)
        return
    points = [(float(w), float(e)) for w in _grid(args.w, False) for e in _grid(args.eps, True)]
    w0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        list(pool.map(_warm, range(args.workers)))
        w1 = time.perf_counter()
        # the larger W, the longer the run: longest first keeps both workers busy to the end
        order = sorted(points, key=lambda p: -p[0])
        results = list(pool.map(one_run, order, chunksize=1))
    wall, wall_runs = time.perf_counter() - w0, time.perf_counter() - w1
    cpus = [r[5] for r in results]
    statuses = collections.Counter(r[2] for r in results)
    forces = np.array([r[3] for r in results])
    print(
        f"{len(points)} touchdown runs (Gamma={GAMMA:g}, H_inf={HINF:g}, t_end={T_END:g}) on "
        f"{args.workers} workers: wall {wall:.1f} s (runs {wall_runs:.1f} s after warm-up); "
        f"cpu per run median {statistics.median(cpus):.2f} s, total {sum(cpus):.1f} s; "
        f"steps per run median {statistics.median(r[4] for r in results):.0f}; "
        f"statuses {dict(statuses)}; final force {np.nanmin(forces):.4g} .. {np.nanmax(forces):.4g}"
    )


if __name__ == "__main__":
    main()
