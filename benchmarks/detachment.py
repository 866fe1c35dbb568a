"""Rate sweep of constant-rate dynamic yanking (`fig:DynamicEnergy` b, appendix ``Ap:Dynamic Work Calc``).

Gamma = 100, H_inf^0 = 5, nine rates from 1e-1 to 1e3; for each: the work of separation
W (dynamic to H* plus the quasi-static tail), its gap to the quasi-static yank, H*, the
peak force and where it occurs, the status, the mesh used and the wall time.  Also the
quasi-static yank and optimal works.  Run: ``python benchmarks/detachment.py [FIGDIR]``
(target: < 5 min; with FIGDIR, figures 14a and 14b are drawn from the same runs).

Measured 2026-12-15 on the shared 2-core machine (load ~2.8; one process; 320 cells and
rtol 1e-6 until the membrane has lifted, then 40 cells; ``gap`` is ``(W - W_yank) / W_yank``;
err(i), err(ii) are the two 1 % criteria at H*)::

    Gamma = 100, H_inf0 = 5: quasi-static yank W = 2.843530, optimal W = 2.701970
         rate          W       gap       H*    F_peak   H_peak    err(i)   err(ii) cells  wall s  status
    ----------------------------------------------------------------------------------------------------
          0.1   2.834051   -0.333%   25.000   0.94757   5.0000  2.51e-07  3.43e-03   320     2.1  detached
       0.3162   2.857475    0.490%   25.000   0.94778   5.0100  5.36e-07  5.05e-03   320     1.0  detached
            1   2.939614    3.379%   42.830   0.94835   5.0200  5.65e-04  7.11e-03   320     1.1  detached
        3.162   3.139103   10.395%   44.150   0.95003   5.0600  6.36e-04  9.54e-03   320     0.9  detached
           10   3.584849   26.070%   46.690   0.95536   5.1900  9.51e-04  9.67e-03   320     1.0  detached
        31.62   4.520671   58.981%   51.460   0.97230   5.6700  7.21e-05  9.14e-03   320     1.2  detached
          100   6.318437  122.204%   59.610   1.03545   7.7100  2.34e-04  8.29e-03   320     1.2  detached
        316.2   9.611467  238.012%   72.320   1.17237   9.3947  7.36e-04  9.38e-04   320     2.2  detached
         1000  15.569608  447.545%   90.820   1.39677  11.7530  1.65e-03  1.67e-03   320     2.6  detached
    total wall time 13.7 s (the first rate includes the settling run; 227 s before the lift-off)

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
    head = (
        f"{'rate':>9} {'W':>10} {'gap':>9} {'H*':>8} {'F_peak':>9} {'H_peak':>8} {'err(i)':>9} "
        f"{'err(ii)':>9} {'cells':>5} {'wall s':>7}  status"
    )
    print(head)
    print("-" * len(head))
    for rate in RATES:
        t0 = time.perf_counter()
        d = active().get(dynamic_spec(GAMMA, HINF0, float(rate)))  # in the memo: figures 14 reuse it
        wall = time.perf_counter() - t0
        print(
            f"{rate:>9.4g} {d.work:>10.6f} {100 * d.gap_vs_quasi_static:>8.3f}% {d.h_star:>8.3f} "
            f"{d.peak_force:>9.5f} {d.peak_hinf:>8.4f} {d.force_error:>9.2e} {d.work_error:>9.2e} "
            f"{d.stats.get('cells', 0):>5d} {wall:>7.1f}  {d.status}",
            flush=True,
        )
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
