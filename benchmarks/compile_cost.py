"""What a fresh clone's numba compile costs, kernel group by kernel group, and what LLVM's level buys.

The cold main job (``elastocap paper -o DIR`` in a fresh clone, ``benchmarks/paper.py --cases cold``)
is the warm job plus this compile: every group below runs in a fresh interpreter on an empty
``NUMBA_CACHE_DIR`` (cold), then once more on the cache it filled (warm: the load), and the table
prints the median CPU seconds of each.  ``--opt 3,1`` repeats the cold compile at other
``NUMBA_OPT`` levels (numba's default is 3) beside the warm dimple run's CPU at that level, the price
of a cheaper compile.  Groups:

``membrane``  a membrane run (gap control; ``simulate(100, 5, 1, mesh=20)``): its compiled BDF step
``sheet``     then a sheet's (``bending=1e-4``): the sheet's compiled step
``load``      then both under force control (the Python step's compiled Jacobians)
``statics``   ``elastocap.statics.compiled.compile_kernels`` (the membrane's point, the sheet's curve
              and point) and a 2 x 2 ``equilibria_grid``

Run: ``python benchmarks/compile_cost.py [--repeat 1] [--opt 3]``.

Measured 2026-12-18 19:40 on the shared 2-core machine (two other engineers' jobs running, load ~2;
one repeat, so +-10 %)::

    group      cold CPU (OPT=3)  warm CPU
    membrane   25.8 s            0.31 s
    sheet      19.5 s            0.12 s
    load        1.6 s            0.15 s
    statics    26.8 s            0.72 s

    OPT  dynamics cold CPU  dimple x5 warm CPU   (the OPT rows from separate runs, same hour)
    3    47.7 s             0.320 s
    2    43.7 s             0.320 s
    1    40.1 s             0.331 s
    0    28.6 s             4.47 s (and the kernels cannot be cached)

So a fresh clone compiles ~75 s of CPU (dynamics 47, statics 27, plus the grid's ~7 s inside the
regime map's run) before its warm ~45 s of work (a fresh clone at 21:05, README): on two cores the cold
main job cannot finish below ~(75 + 45)/2 = 60 s, whatever the scheduling -- the measured cold jobs
take 62-72 s.  The time is
spread over ~110 jitted functions (the largest, ``bdf_step``, 3 s of its own; the LLVM lock holds
31 of the dynamics' 45 s), so no single kernel is the lever; OPT = 1 would save ~16 % of the
dynamics' compile for ~3 % of run time, and numba reads the level once per process for all of its
users, so the package does not set it.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _timing import print_table  # noqa: E402

GROUPS = ("membrane", "sheet", "load", "statics")


def _child(groups: list[str]) -> None:
    """In a fresh interpreter: the CPU seconds of each group, JSON on the last line."""
    out = {}

    def run(name, fn):
        c = time.process_time()
        fn()
        out[name] = time.process_time() - c

    from elastocap.dynamics import simulate
    from elastocap.dynamics.force_control import simulate_load
    from elastocap.physics import Physics

    for g in groups:
        if g == "membrane":
            run(g, lambda: simulate(100.0, 5.0, 1.0, mesh=20))
        elif g == "sheet":
            run(g, lambda: simulate(100.0, 5.0, 1.0, mesh=20, bending=1e-4))
        elif g == "load":
            run(
                g,
                lambda: (
                    simulate_load(100.0, 1.0, 1.0, hinf=5.0, mesh=20),
                    simulate_load(100.0, 1.0, 1.0, hinf=5.0, mesh=20, physics=Physics(bending=1e-4)),
                ),
            )
        elif g == "statics":
            import numpy as np

            from elastocap.statics.compiled import compile_kernels
            from elastocap.statics.grid import equilibria_grid

            run(g, lambda: (compile_kernels(), equilibria_grid(np.array([10.0, 100.0]), np.array([2.0, 5.0]))))
        elif g == "dimple":
            run(g, lambda: [simulate(100.0, 5.0, 1e4) for _ in range(5)])
    print(json.dumps(out))


def _run(groups, cache, opt) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, NUMBA_OPT=str(opt))
    cmd = [sys.executable, os.path.abspath(__file__), "--child", ",".join(groups)]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--opt", default="3", help="comma-separated NUMBA_OPT levels (default 3)")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        _child(args.child.split(","))
        return
    levels = [int(x) for x in args.opt.split(",")]
    cold, warm, dimple = {}, {}, {}
    for opt in levels:
        for _ in range(args.repeat):
            with tempfile.TemporaryDirectory() as cache:
                for k, v in _run(list(GROUPS), cache, opt).items():
                    cold.setdefault((opt, k), []).append(v)
                for k, v in _run([*GROUPS, "dimple"], cache, opt).items():
                    (dimple if k == "dimple" else warm).setdefault((opt, k), []).append(v)
    rows = []
    for opt in levels:
        for g in GROUPS:
            rows.append(
                [opt, g, f"{statistics.median(cold[opt, g]):.1f} s", f"{statistics.median(warm[opt, g]):.2f} s"]
            )
        dyn = sum(statistics.median(cold[opt, g]) for g in ("membrane", "sheet", "load"))
        rows.append(
            [opt, "dynamics (sum)", f"{dyn:.1f} s", f"dimple x5 {statistics.median(dimple[opt, 'dimple']):.3f} s"]
        )
    print_table(rows, ["NUMBA_OPT", "group", "cold CPU (compile)", "warm CPU (load)"])


if __name__ == "__main__":
    main()
