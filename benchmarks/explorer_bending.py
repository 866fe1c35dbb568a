"""Explorer benchmark: the tables of the bending menu (a sheet with bending stiffness beta, W = 0).

For every beta the page offers (``elastocap.explorer.page.BENDINGS``): the median CPU time to build
its tables and regime map over the page's Gamma window (``landscape_tables`` on the page's coarser
``BENDING_ROWS_PER_DECADE`` x ``BENDING_NODES`` grid, no adaptive rows), its rows and the size of
its JSON payload; then the accuracy of the page's lookup (its float32 tables) against
``elastocap.equilibria(..., bending=beta)``: the largest relative error of F, R_M and H_M (and of C
in units of R_M) on random points of the window and at 1e-2 and 1e-3 relative distance in H_inf
from every fold.  A count, contact state or stability that differs is printed as "label".

Run: ``python benchmarks/explorer_bending.py [--repeat 3] [--points 300]``.

Measured 2026-12-18 (CPU, one process, load 3-5), ``landscape_tables`` per beta = 1e-5 / 1e-4 /
1e-3: 1.33 / 1.33 / 1.25 s before, 0.61 / 0.61 / 0.59 s once the node profiles of a row are
computed at once (``bending_rows.node_profiles``); the tables, hence every error, are unchanged
(their JSON identical).  With the statics in Python (numba's cache without their kernels): 1.6 s.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _timing import print_table  # noqa: E402

from elastocap import Physics  # noqa: E402
from elastocap.explorer import data as payload  # noqa: E402
from elastocap.explorer.lookup import equilibria_at  # noqa: E402
from elastocap.explorer.page import BENDING_NODES, BENDING_ROWS_PER_DECADE, BENDINGS, landscape_tables  # noqa: E402
from elastocap.explorer.rows import HINF_RANGE  # noqa: E402
from elastocap.statics import equilibria, fold_points  # noqa: E402


def errors(land, points, beta):
    worst = dict.fromkeys(("force", "r_m", "h_m", "c"), 0.0)
    for g, h in points:
        ref, got = equilibria(g, h, bending=beta), equilibria_at(land, g, h)
        if len(ref) != len(got) or any((e.contact, e.stable) != (q["contact"], q["stable"]) for e, q in zip(ref, got)):
            return None
        for e, q in zip(ref, got):
            for k in ("force", "r_m", "h_m"):
                worst[k] = max(worst[k], abs(q[k] / getattr(e, k) - 1.0))
            worst["c"] = max(worst["c"], abs(q["c"] - e.c) / e.r_m)
    return worst


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="builds per beta")
    ap.add_argument("--points", type=int, default=300, help="random points per beta")
    args = ap.parse_args()
    landscape_tables(adhesion=0.0, gamma_range=(90.0, 110.0), rows_per_decade=2, nodes=4, bending=1e-4)  # imports
    builds, accuracy, total = [], [], 0.0
    for beta in BENDINGS:
        times = []
        for _ in range(args.repeat):
            t0 = time.process_time()
            tables = landscape_tables(
                adhesion=0.0, rows_per_decade=BENDING_ROWS_PER_DECADE, nodes=BENDING_NODES, bending=beta
            )
            times.append(time.process_time() - t0)
        cpu = statistics.median(times)
        total += cpu
        size = len(json.dumps(tables["landscape"])) + len(json.dumps(tables["regime"]))
        builds.append((f"{beta:g}", f"{cpu:.2f} s", tables["rows"], f"{size / 1e6:.2f} MB"))
        land = payload.landscape_from_payload(tables["landscape"])
        rng = np.random.default_rng(18)
        lo, hi = (math.log(g) for g in land.gamma_range)
        points = list(
            zip(np.exp(rng.uniform(lo, hi, args.points)), np.exp(rng.uniform(*np.log(HINF_RANGE), args.points)))
        )
        sets = [("random", points)]
        for eps in (1e-2, 1e-3):
            near = []
            for g in np.exp(rng.uniform(lo, hi, args.points // 10)):
                for f in fold_points(float(g), physics=Physics(bending=beta)):
                    near += [(float(g), f.hinf * (1 + eps)), (float(g), f.hinf * (1 - eps))]
            sets.append((f"{eps:g} from folds", near))
        for name, pts in sets:
            w = errors(land, pts, beta)
            accuracy.append(
                (
                    f"{beta:g}",
                    name,
                    len(pts),
                    *(("label",) * 4 if w is None else (f"{w[k]:.1e}" for k in ("force", "r_m", "h_m", "c"))),
                )
            )
    builds.append(("all", f"{total:.2f} s", "", ""))
    print_table(builds, ["beta", "build CPU (median)", "rows", "payload"])
    print()
    print_table(accuracy, ["beta", "points", "n", "F", "R_M", "H_M", "C / R_M"])
    print(f"\nload average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
