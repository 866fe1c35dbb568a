"""Print the measured tables of docs/bending.md (markdown) from the package itself.

Run: ``python docs/make_bending_tables.py``.  Every number in the tables of docs/bending.md comes
from this script (or from the tests and benchmarks it names).
"""

from __future__ import annotations

import math

import numpy as np

from elastocap.statics import (
    adhesive_capacity,
    contact_onset_height,
    equilibria,
    flooding_height,
    fold_points,
    regime_map,
)
from elastocap.statics.bending import (
    bending_adhesive_capacity,
    bending_equilibria,
    bending_fold_points,
    bending_regime_counts,
    bending_structure,
)

BETAS = (1e-6, 1e-4, 1e-3, 1e-2, 1e-1)


def convergence():
    print("| beta | F - F_membrane (NC stable) | (NC unstable) | (contact) | order |")
    print("|---|---|---|---|---|")
    mem = equilibria(100.0, 7.0)
    prev = None
    for b in (1e-9, 1e-8, 1e-7, 1e-6, 1e-5):
        errs = [abs(e.force / m.force - 1.0) for e, m in zip(bending_equilibria(100.0, 7.0, bending=b), mem)]
        order = "" if prev is None else f"{math.log(errs[-1] / prev) / math.log(10.0):.3f}"
        print(f"| {b:g} | {errs[0]:.3e} | {errs[1]:.3e} | {errs[2]:.3e} | {order} |")
        prev = errs[-1]


def folds_and_thresholds(gamma):
    print(
        f"| beta (Gamma = {gamma:g}) | lower fold H_inf | upper fold H_inf (corner?) | onset H_inf | flooding H_inf |"
        " capacity F (at H_inf) |"
    )
    print("|---|---|---|---|---|---|")
    lower = [f for f in fold_points(gamma) if f.kind == "lower"]
    upper = [f for f in fold_points(gamma) if f.kind == "upper"]
    cap = adhesive_capacity(gamma)
    print(
        f"| 0 (membrane) | {lower[0].hinf:.5f} | {upper[-1].hinf:.5f} | {contact_onset_height(gamma):.5f} | "
        f"{flooding_height(gamma):.5f} | {cap.force:.5f} ({cap.hinf:.4f}) |"
    )
    for b in BETAS:
        folds = bending_fold_points(gamma, bending=b)
        lo = [f for f in folds if f.kind == "lower"]
        up = [f for f in folds if f.kind == "upper"]
        st = bending_structure(gamma, bending=b)
        cap = bending_adhesive_capacity(gamma, bending=b)
        lo_s = f"{lo[0].hinf:.5f}" if lo else "none"
        up_s = f"{up[-1].hinf:.5f}{' (corner)' if up[-1].corner else ''}" if up else "none"
        on = f"{st.onset_hinf:.5f}" if st.onset_hinf is not None else "none"
        print(f"| {b:g} | {lo_s} | {up_s} | {on} | {st.flood_hinf:.5f} | {cap.force:.5f} ({cap.hinf:.4f}) |")


def regime():
    gammas = np.geomspace(1.0, 1e4, 25)
    hinfs = np.geomspace(0.3, 60.0, 60)
    mem = regime_map(gammas, hinfs)
    print("| beta | grid points with 3 equilibria | with 1 contacting only | flooded |")
    print("|---|---|---|---|")
    tot = mem.n_total.values
    only_c = ((mem.n_contact.values > 0) & (mem.n_noncontact.values == 0)).sum()
    print(f"| 0 (membrane) | {(tot == 3).sum()} | {only_c} | {(tot == 0).sum()} |")
    for b in BETAS:
        r = bending_regime_counts(gammas, hinfs, bending=b)
        only_c = ((r["n_contact"] > 0) & (r["n_noncontact"] == 0)).sum()
        print(f"| {b:g} | {(r['n_total'] == 3).sum()} | {only_c} | {(r['n_total'] == 0).sum()} |")


def main():
    print("### Convergence to the membrane (Gamma = 100, H_inf = 7)\n")
    convergence()
    for g in (100.0, 1000.0):
        print(f"\n### Folds, onset, flooding, capacity (Gamma = {g:g})\n")
        folds_and_thresholds(g)
    print("\n### Regime map, 25 x 60 grid, Gamma in [1, 1e4], H_inf in [0.3, 60]\n")
    regime()


if __name__ == "__main__":
    main()
