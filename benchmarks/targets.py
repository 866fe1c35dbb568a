"""The speed targets of the project in one table: before (version 0.2), now (measured here), target.

Each row is measured by this script with the code it imports, on this machine, with the accuracy
beside it; the "before" column is the measurement of version 0.2 on the same 2-core machine (the
numbers the targets were set against).  The detailed tables, with more cases and their
accuracy, are the other scripts': ``statics.py`` (grids, one point), ``dynamics.py`` (dimple,
touchdown), ``dynamics_map.py`` (100 touchdown runs), ``sweep_equilibria.py`` (a sweep of 1e6
points), ``paper.py`` (the main job, cold and warm) and ``explorer.py`` (``elastocap explore``),
whose functions this script calls.

Rows (``--rows``, all by default):

``grid``   every equilibrium (counts, forces, stability) on a 1000 x 1000 (Gamma, H_inf) grid,
           ``equilibria_grid``, W = 0, cold structures; accuracy: points of 1500 sampled whose
           count or stability differs from ``equilibria`` and the largest relative difference
           of R_M, force and energy.
``point``  ``equilibria`` at one point with a new Gamma each call (400 random points), in a
           process that has loaded its compiled kernels.
``dimple`` row ``b`` of ``dynamics.py``: Gamma = 100, H_inf = 5 to 1e4 (film 0), CPU seconds;
           force error against the Richardson extrapolation on 2x and 4x the cells.
``touch``  row ``t1000``: the touchdown Gamma = 1000, H_inf = 5 to 1e4 (default film), CPU as a
           multiple of row ``dimple`` measured in the same run.
``map``    ``dynamics_map.py``: 100 touchdown runs over (W, eps) on 2 worker processes, wall.
``sweep``  ``sweep_equilibria.py``: ``run_sweep("equilibria")`` over 1e6 points on a local
           cluster of 2 workers, wall (cluster start-up apart); accuracy: 100 points of the store
           against ``equilibria``.
``paper``  ``elastocap paper -o DIR`` in a fresh copy of the source (numba compiles: cold), then
           again in that copy (warm), wall.
``explore`` ``elastocap explore -o FILE``, default jobs, wall (median of 3).

Wall times depend on what else runs on the machine: the 1-minute load average is printed beside
each row, and a target is called met only on the number measured here.

Run: ``python benchmarks/targets.py [--rows grid,point,dimple,touch,map,sweep,paper,explore]``.

Measured 2026-12-18 at 18:00 on the project's 2-core machine with nothing else running (the table
this script printed; 4.5 minutes)::

    work                                                          before (v0.2)                     now                                              target                      met  accuracy                                                        load
    ------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------
    all equilibria, 1000 x 1000 grid (counts, forces, stability)  ~8 s (counts only, 8.4 us/point)  0.94 s CPU (0.94 s wall)                         <= 2 s                      yes  0/1500 points differ, max rel 0.0e+00                           1.1
    one point, cold, fresh Gamma                                  176 us                            9.1 us CPU                                       <= 20 us                    yes  against equilibria_batch: 0/400 points differ, max rel 0.0e+00  1.1
    dimple Gamma = 100, H_inf = 5 to 1e4                          0.21 s                            0.057 s CPU, 561 steps                           <= 0.08 s, F error <= 1e-5  yes  |dF/F| vs Richardson: 7.9e-07                                   1.1
    touchdown Gamma = 1000, H_inf = 5 to 1e4                      5.4x the dimple                   4.7x (0.269 s CPU, 2772 steps)                   <= 3x the dimple            no   F/F_stat-1 = -9.60e-03                                          1.1
    100 touchdown runs, 2 workers                                 ~2 s a run                        81.1 s wall (1.61 s CPU a run)                   <= 60 s for all             no   statuses {'completed': 100}                                     1.8
    sweep equilibria over 1e6 points                              one task per point (632 tasks/s)  5.0 s wall (+ 2.5 s start-up; 12.4 s CPU)        <= 10 s                     yes  0/100 counts differ, max rel 0.0e+00; 0 failed                  1.8
    elastocap paper -o DIR, fresh copy                            61 s cold, 59 s warm              83.8 s cold (152 s CPU), 35.3 s warm (64 s CPU)  <= 35 s cold, <= 30 s warm  no   13/15 claims agree, 18/18 figures                               1.9
    elastocap explore                                             38 s                              6.9 s wall (12.7 s CPU)                          <= 8 s                      yes  (accuracy: benchmarks/explorer.py)                              1.6

The paper row's fresh copy is noisier than the machine's load says: a fresh ``git clone`` measured
right after gave 72.2 s cold and 27.7 s, 27.0 s warm (README).  Not met: the touchdown ratio (its
steps: the contact front crossing cells, ``elastocap.dynamics.solver``; no lever of the integrator
meets it at equal accuracy, ``touchdown_levers.py``), the 100 adhesive
touchdowns (their adhered front, narrower than a cell, snaps cell by cell: ~15000 steps a run; README,
"Known limitations") and the cold main job (numba compiles ~56 s of CPU of dynamics kernels).

Since then the solver follows the outer adhered edge (``elastocap.dynamics.edge_remesh``): the
adhesive touchdown's F(1e4) agrees on 320/640/1280 cells to 5e-4 (it moved by 10-13 %), at the same
cost (1.57 s CPU a run; the inner edge of the adhered ring still crosses cells one by one, ~50 moves of
the refinement cost 45-130 steps each): the map row stays unmet (101.8 s wall, load 1.4-3,
``dynamics_map.py``).  The cold row's floor is the compile, ~75 s of CPU (``compile_cost.py``): on two
cores no schedule brings a fresh clone's job below ~(75 + 45)/2 = 60 s (45 s: the warm job's CPU below).  A fresh ``git clone`` at
21:05 (load 1.0, the README's command): 62.1 s cold (114 s CPU), 24.2 s and 24.4 s warm (45 s CPU).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from _timing import print_table  # noqa: E402

#: version 0.2 on this machine: the numbers the targets were set against
BEFORE = {
    "grid": "~8 s (counts only, 8.4 us/point)",
    "point": "176 us",
    "dimple": "0.21 s",
    "touch": "5.4x the dimple",
    "map": "~2 s a run",
    "sweep": "one task per point (632 tasks/s)",
    "paper": "61 s cold, 59 s warm",
    "explore": "38 s",
}
TARGET = {
    "grid": (2.0, "<= 2 s"),
    "point": (20.0, "<= 20 us"),
    "dimple": ((0.08, 1e-5), "<= 0.08 s, F error <= 1e-5"),
    "touch": (3.0, "<= 3x the dimple"),
    "map": (60.0, "<= 60 s for all"),
    "sweep": (10.0, "<= 10 s"),
    "paper": ((35.0, 30.0), "<= 35 s cold, <= 30 s warm"),
    "explore": (8.0, "<= 8 s"),
}
ROWS = ("grid", "point", "dimple", "touch", "map", "sweep", "paper", "explore")
WORK = {
    "grid": "all equilibria, 1000 x 1000 grid (counts, forces, stability)",
    "point": "one point, cold, fresh Gamma",
    "dimple": "dimple Gamma = 100, H_inf = 5 to 1e4",
    "touch": "touchdown Gamma = 1000, H_inf = 5 to 1e4",
    "map": "100 touchdown runs, 2 workers",
    "sweep": "sweep equilibria over 1e6 points",
    "paper": "elastocap paper -o DIR, fresh copy",
    "explore": "elastocap explore",
}


def _load() -> str:
    return f"{os.getloadavg()[0]:.1f}"


def grid_row():
    import statics as sb

    from elastocap.statics import equilibria_grid

    g, h = np.geomspace(1e-2, 1e5, 1000), np.geomspace(0.3, 300.0, 1000)
    wall, cpu, ds = sb.timed(lambda: (sb.clear_caches(), equilibria_grid(g[:, None], h))[1], 3)
    gg, hh = np.meshgrid(g, h, indexing="ij")
    worst, wrong, k = sb.grid_accuracy(sb.grid_rows(ds), gg.ravel(), hh.ravel(), 0.0)
    return cpu, f"{cpu:.2f} s CPU ({wall:.2f} s wall)", f"{wrong}/{k} points differ, max rel {worst:.1e}"


def point_row():
    import statics as sb

    from elastocap.statics import equilibria, equilibria_batch

    pts = sb.lab_points()
    equilibria(3.0, 5.0)  # the process loads its kernels once

    def cold():
        sb.clear_caches()
        for g, h in pts:
            equilibria(g, h)

    wall, cpu, _ = sb.timed(cold, 5)
    us = cpu / len(pts) * 1e6
    gs, hs = np.array([p[0] for p in pts]), np.array([p[1] for p in pts])
    worst, wrong, k = sb.grid_accuracy(sb.batch_rows(equilibria_batch(gs, hs)), gs, hs, 0.0, n=len(pts))
    return us, f"{us:.1f} us CPU", f"against equilibria_batch: {wrong}/{k} points differ, max rel {worst:.1e}"


_DIMPLE = {}


def dimple_row():
    import dynamics as db

    row, (wall, cpu) = db.case_b(5)
    _DIMPLE["cpu"] = cpu
    error = float(row[-1].split(":")[-1])
    return (cpu, error), f"{cpu:.3f} s CPU, {row[4]} steps", row[-1]


def touch_row():
    import dynamics as db

    if "cpu" not in _DIMPLE:
        dimple_row()
    row = db.case_t(5, 1000.0, 5.0, (_DIMPLE["cpu"], _DIMPLE["cpu"]))
    cpu = float(row[3])
    ratio = cpu / _DIMPLE["cpu"]
    return ratio, f"{ratio:.1f}x ({cpu:.3f} s CPU, {row[4]} steps)", row[-1].split(";")[0]


def map_row():
    proc = subprocess.run([sys.executable, str(HERE / "dynamics_map.py")], capture_output=True, text=True, check=True)
    line = proc.stdout.strip().splitlines()[-1]
    wall = float(re.search(r"wall ([\d.]+) s", line).group(1))
    cpu = re.search(r"cpu per run median ([\d.]+) s", line).group(1)
    statuses = re.search(r"statuses (\{.*?\})", line).group(1)
    return wall, f"{wall:.1f} s wall ({cpu} s CPU a run)", f"statuses {statuses}"


def sweep_row():
    import sweep_equilibria as se

    with tempfile.TemporaryDirectory(prefix="elastocap-bench-") as tmp:
        store = Path(tmp) / "s"
        run = se._once("equilibria", se.grid_of(1e6), store, None)
        acc = se.accuracy(store, 100)
    wall = run["elapsed"]
    cpu = run["driver_cpu"] + run["worker_cpu"]
    return (
        wall,
        f"{wall:.1f} s wall (+ {run['startup']:.1f} s start-up; {cpu:.1f} s CPU)",
        f"{acc['count_diff']}/100 counts differ, max rel {acc['rel']:.1e}; {run['failed']} failed",
    )


def paper_row():
    import paper as pb

    with tempfile.TemporaryDirectory() as tmp:
        src = pb._fresh_copy(tmp)
        cold = pb._paper([], None, src=src)
        warm = pb._paper([], None, src=src)
    text = f"{cold[0]:.1f} s cold ({cold[1]:.0f} s CPU), {warm[0]:.1f} s warm ({warm[1]:.0f} s CPU)"
    return (cold[0], warm[0]), text, warm[2] + ("" if warm[3] == 0 else f" (exit {warm[3]})")


def explore_row():
    import explorer as eb

    row = eb.explore_runs(3)[-1]  # the default job count
    wall = float(row[1].split()[0])
    return wall, f"{wall:.1f} s wall ({row[2]} CPU)", "(accuracy: benchmarks/explorer.py)"


MEASURE = {
    "grid": grid_row,
    "point": point_row,
    "dimple": dimple_row,
    "touch": touch_row,
    "map": map_row,
    "sweep": sweep_row,
    "paper": paper_row,
    "explore": explore_row,
}


def _met(key, value) -> str:
    target = TARGET[key][0]
    if isinstance(target, tuple):
        return "yes" if all(v <= t for v, t in zip(value, target)) else "no"
    return "yes" if value <= target else "no"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", default=",".join(ROWS), help="comma-separated, of: " + ", ".join(ROWS))
    args = ap.parse_args(argv)
    keys = [k.strip() for k in args.rows.split(",") if k.strip()]
    unknown = [k for k in keys if k not in MEASURE]
    if unknown:
        ap.error(f"--rows: unknown {', '.join(unknown)}; allowed: {', '.join(ROWS)}")
    table = []
    for key in keys:
        t0 = time.perf_counter()
        value, now, accuracy = MEASURE[key]()
        print(f"  {key}: {now} ({time.perf_counter() - t0:.0f} s)", file=sys.stderr, flush=True)
        table.append((WORK[key], BEFORE[key], now, TARGET[key][1], _met(key, value), accuracy, _load()))
    print(f"speed targets on {os.cpu_count()} cores (load: 1-minute load average after the row)")
    print_table(table, ["work", "before (v0.2)", "now", "target", "met", "accuracy", "load"])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
