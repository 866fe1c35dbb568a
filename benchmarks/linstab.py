"""Cost of one linear-stability call (``elastocap.growth_rate``, appendix ``Ap:LinStab``).

Medians per call of ``growth_rate(eq, method=...)`` for the two methods at non-contacting
equilibria across the plane (the stable small state and the unstable middle one), and
the largest difference between the methods there.

Run: ``python benchmarks/linstab.py``.
"""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from _timing import median_time, print_table  # noqa: E402

from elastocap import equilibria, growth_rate  # noqa: E402

POINTS = [(1.0, 5.0), (100.0, 8.0), (1e3, 30.0), (1e-2, 1.0)]


def main():
    rows = []
    for g, h in POINTS:
        for e in (e for e in equilibria(g, h) if not e.contact):
            sig = {m: growth_rate(e, method=m) for m in ("bvp", "spectral")}
            times = {m: median_time(lambda m=m: growth_rate(e, method=m), repeats=5) for m in sig}
            diff = abs(sig["bvp"] - sig["spectral"]) / max(abs(sig["bvp"]), 1e-300)
            rows.append(
                [
                    f"Gamma={g:g}, H_inf={h:g}, {'stable' if e.stable else 'unstable'}",
                    f"{sig['bvp']:.6g}",
                    f"{times['bvp'] * 1e3:.1f} ms",
                    f"{times['spectral'] * 1e3:.1f} ms",
                    f"{diff:.1e}",
                ]
            )
    print_table(rows, ["equilibrium", "sigma", "bvp / call", "spectral / call", "rel. diff"])


if __name__ == "__main__":
    main()
