"""Benchmark of the late-time dimple numerics : the run to t = 1e7 on n, 2n, 4n cells.

Gamma = 10, H_inf = 2.5 from the flat start, on the mesh of ``force_approach`` (ungraded at the
meniscus, the default neck band at C_inf/R_M^inf) or, with ``--mesh default``, the dynamics
default mesh (meniscus grading 3); neck-following refinement (``adapt="follow"``) or, for
comparison, the plain adaptive mesh (``--adapt true``: refine only when the neck spans < 6 cells).  For every mesh: wall time
(median over ``--repeat`` runs; single runs are the default because the 4n run takes a minute
or more on the shared 2-core machine), steps, remeshes, F_inf - F at t = 1e4 .. 1e7, cells in
the neck (H < 2 H_min) at t = 1e7, and the fitted exponents of H(0) and H_min on [1e5, 1e7]
(eq:DimpleScaling: -1/4, -1/2).  Then the convergence table at t = 1e7: differences between
levels, their ratio (4 for second order), and the Richardson extrapolations of (n, 2n) and
(2n, 4n) with their relative change.

Run: ``python benchmarks/asymptotics.py [--cells 160] [--levels 3] [--repeat 1]
[--adapt follow|true|false] [--mesh dimple|default]``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from _timing import print_table

from elastocap.asymptotics import compare, dimple_prediction, fit_power_law
from elastocap.dynamics import NECK_REFINEMENT, NECK_WIDTH, Mesh, SolverOptions, default_mesh, simulate

GAMMA, HINF, T_END = 10.0, 2.5, 1e7
REPORT_TIMES = (1e4, 1e5, 1e6, 1e7)


def make_mesh(kind, n):
    if kind == "default":
        return default_mesh(GAMMA, HINF, n)
    p = dimple_prediction(GAMMA, HINF)
    return Mesh.graded(n, refinement=compare.MENISCUS_REFINEMENT, neck=(p.c / p.r_m, NECK_WIDTH, NECK_REFINEMENT))


def run(n, adapt, repeat, kind="dimple"):
    times = np.geomspace(1.0, T_END, int(round(20 * np.log10(T_END))) + 1)
    walls = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = simulate(GAMMA, HINF, T_END, mesh=make_mesh(kind, n), times=times, options=SolverOptions(adapt=adapt))
        walls.append(time.perf_counter() - t0)
    return res, statistics.median(walls)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=160)
    ap.add_argument("--levels", type=int, default=3)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--adapt", default="follow", choices=["follow", "true", "false"])
    ap.add_argument("--mesh", default="dimple", choices=["dimple", "default"])
    args = ap.parse_args(argv)
    adapt = {"true": True, "false": False}.get(args.adapt, args.adapt)
    p = dimple_prediction(GAMMA, HINF)
    rows, finals = [], []
    for j in range(args.levels):
        n = args.cells * 2**j
        res, wall = run(n, adapt, args.repeat, args.mesh)
        t = np.asarray(res.t)
        idx = [int(np.argmin(abs(t - s))) for s in REPORT_TIMES]
        deficit = p.force_inf - np.asarray(res.force)
        a = res.alpha[-1]
        e0 = fit_power_law(t, res.h_center, (1e5, 1e7))
        e1 = fit_power_law(t, res.h_min, (1e5, 1e7))
        finals.append(deficit[idx[-1]])
        rows.append(
            [
                n,
                res.status,
                f"{wall:.1f}",
                res.stats["nsteps"],
                res.stats["nremesh"],
                *(f"{deficit[k]:.5e}" for k in idx),
                f"{res.h_min[-1]:.4e}",
                f"{res.h_center[-1]:.5e}",
                int(np.count_nonzero(a < 2 * a.min())),
                f"{e0.exponent:.4f}",
                f"{e1.exponent:.4f}",
            ]
        )
    print(
        f"Gamma = {GAMMA:g}, H_inf = {HINF:g}, adapt = {args.adapt}, mesh = {args.mesh}, "
        f"repeat = {args.repeat}"
        f" (F_inf = {p.force_inf:.10g}, F1 t^-1/4 at 1e7 = {p.f1 * T_END**-0.25:.4e})"
    )
    print_table(
        rows,
        [
            "cells",
            "status",
            "wall s",
            "steps",
            "remesh",
            *(f"dF@{s:.0e}" for s in REPORT_TIMES),
            "H_min@1e7",
            "H(0)@1e7",
            "neck cells",
            "p[H(0)]",
            "p[H_min]",
        ],
    )
    if len(finals) >= 2:
        print()
        conv = []
        for j in range(1, len(finals)):
            diff = finals[j] - finals[j - 1]
            ext = finals[j] + diff / 3.0
            ratio = (finals[j - 1] - finals[j - 2]) / diff if j >= 2 else float("nan")
            conv.append(
                [
                    f"{args.cells * 2 ** (j - 1)}->{args.cells * 2**j}",
                    f"{diff:.4e}",
                    f"{abs(diff) / finals[j]:.3e}",
                    f"{ratio:.3f}",
                    f"{ext:.6e}",
                ]
            )
        print_table(conv, ["refinement", "change of dF@1e7", "relative", "ratio", "Richardson"])
        if len(finals) >= 3:
            e_a = finals[1] + (finals[1] - finals[0]) / 3.0
            e_b = finals[2] + (finals[2] - finals[1]) / 3.0
            print(
                f"\nextrapolated dF@1e7: (n,2n) {e_a:.6e}, (2n,4n) {e_b:.6e}, "
                f"relative change {abs(e_b - e_a) / e_b:.2e}"
            )


if __name__ == "__main__":
    main()
