"""Rate sweep of constant-rate dynamic yanking (`fig:DynamicEnergy` b, appendix ``Ap:Dynamic Work Calc``).

Gamma = 100, H_inf^0 = 5, nine rates from 1e-1 to 1e3; for each: the work of separation
W (dynamic to H* plus the quasi-static tail), its gap to the quasi-static yank, H*, the
peak force and where it occurs, the status, the mesh used and the wall time.  Also the
quasi-static yank and optimal works.  Run: ``python benchmarks/detachment.py [FIGDIR]``
(target: < 5 min; with FIGDIR, figures 14a and 14b are drawn from the same runs).

Measured 2026-12-13 on the shared 2-core machine (320 cells, rtol 1e-6; ``gap`` is
``(W - W_yank) / W_yank``; err(i), err(ii) are the two 1 % criteria at H*)::

    Gamma = 100, H_inf0 = 5: quasi-static yank W = 2.843530, optimal W = 2.701970
         rate          W       gap       H*    F_peak   H_peak    err(i)   err(ii) cells  wall s  status
    ----------------------------------------------------------------------------------------------------
          0.1   2.834577   -0.315%   25.000   0.94757   5.0000  1.98e-07  3.24e-03   320    22.0  detached
       0.3162   2.858142    0.514%   25.000   0.94778   5.0100  4.64e-07  5.29e-03   320    15.9  detached
            1   2.940228    3.401%   42.850   0.94835   5.0200  1.86e-04  5.72e-03   320    22.8  detached
        3.162   3.138506   10.374%   44.150   0.95003   5.0600  4.69e-06  6.61e-03   320    28.3  detached
           10   3.584632   26.063%   46.690   0.95536   5.1900  3.14e-05  8.91e-03   320    36.4  detached
        31.62   4.520653   58.980%   51.510   0.97230   5.6700  1.61e-05  2.21e-03   320    15.2  detached
          100   6.318217  122.196%   59.610   1.03545   7.7100  4.09e-04  8.53e-03   320    15.9  detached
        316.2   9.611367  238.008%   72.320   1.17237   9.3900  1.86e-05  8.66e-04   320    36.3  detached
         1000  15.570147  447.564%   90.820   1.39683  11.7500  1.43e-03  5.18e-03   320    33.6  detached
    total wall time 227.4 s (target < 300 s)

The paper: W rises markedly for rates >~ 10 and more than doubles between rates 1 and 100
(here x2.15).  At rate 0.1 the dynamic W is 0.3 % *below* the quasi-static yank because the
settled start (t = 1e3) still holds a draining dimple: its force 0.9476 is below the
equilibrium 0.9517.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from elastocap._cache import active
from elastocap.detachment import optimal_detachment, yank
from elastocap.figures import detachment_figs
from elastocap.paperdata.detachment import dynamic_spec

GAMMA, HINF0 = 100.0, 5.0
RATES = np.geomspace(0.1, 1e3, 9)


def main() -> int:
    t_all = time.perf_counter()
    w_y = yank(GAMMA, HINF0).work
    w_o = optimal_detachment(GAMMA, HINF0).work
    print(f"Gamma = {GAMMA:g}, H_inf0 = {HINF0:g}: quasi-static yank W = {w_y:.6f}, optimal W = {w_o:.6f}")
    head = (f"{'rate':>9} {'W':>10} {'gap':>9} {'H*':>8} {'F_peak':>9} {'H_peak':>8} {'err(i)':>9} "
            f"{'err(ii)':>9} {'cells':>5} {'wall s':>7}  status")
    print(head)
    print("-" * len(head))
    for rate in RATES:
        t0 = time.perf_counter()
        d = active().get(dynamic_spec(GAMMA, HINF0, float(rate)))  # in the memo: figures 14 reuse it
        wall = time.perf_counter() - t0
        print(f"{rate:>9.4g} {d.work:>10.6f} {100 * d.gap_vs_quasi_static:>8.3f}% {d.h_star:>8.3f} "
              f"{d.peak_force:>9.5f} {d.peak_hinf:>8.4f} {d.force_error:>9.2e} {d.work_error:>9.2e} "
              f"{d.stats.get('cells', 0):>5d} {wall:>7.1f}  {d.status}", flush=True)
        if d.status == "failed":
            print(f"{'':>9} ({d.message})", flush=True)
    total = time.perf_counter() - t_all
    print(f"total wall time {total:.1f} s (target < 300 s)")
    if len(sys.argv) > 1:  # also draw figures 14a and 14b from these runs into the given directory
        for name, fn in (("14a", detachment_figs.figure_14a), ("14b", detachment_figs.figure_14b)):
            fn().savefig(f"{sys.argv[1]}/figure_{name}.png", dpi=150, bbox_inches="tight")
    return 0 if total < 300 else 1


if __name__ == "__main__":
    sys.exit(main())
