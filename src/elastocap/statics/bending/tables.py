"""Branch tables, fold curves and regime counts of the sheet with bending (the machinery of :mod:`.structure`).

* :func:`bending_branch_table` -- every piece of the curve at fixed ``Gamma`` as rows, folds
  included as rows at their exact parameters (``fold == True``);
* :func:`bending_fold_curves` -- the folds over a list of ``Gamma`` (the boundaries of the regime map);
* :func:`bending_regime_counts` -- number and type of equilibria on a ``(Gamma, H_inf)`` grid, from
  the same pieces that :func:`~.solve.bending_equilibria` solves on (so the two agree at generic points).
"""

from __future__ import annotations

import math

import numpy as np

from ...params import check_hinf
from . import solution as so
from .solve import bending_state
from .structure import BRANCH_CONTACT, model_of, solve_piece
from .thresholds import bending_structure

__all__ = ["bending_branch_table", "bending_fold_curves", "bending_regime_counts", "COLUMNS"]

COLUMNS = [
    "branch",
    "contact",
    "stable",
    "unstable_modes",
    "fold",
    "gamma",
    "bending",
    "hinf",
    "r_m",
    "h_m",
    "c",
    "force",
    "energy",
    "h_center",
    "parameter",
]


def bending_branch_table(
    gamma,
    *,
    bending,
    adhesion=0.0,
    edge=so.CLAMPED,
    poisson_ratio=0.5,
    hinf_max: float = 100.0,
    rows_per_piece: int = 40,
):
    """All equilibria at fixed ``gamma`` with ``H_inf <= hinf_max``, ordered along the curve (a DataFrame)."""
    import pandas as pd

    hinf_max = check_hinf(hinf_max)
    if int(rows_per_piece) < 3:
        raise ValueError("`rows_per_piece` must be at least 3.")
    st = bending_structure(gamma, bending=bending, adhesion=adhesion, edge=edge, poisson_ratio=poisson_ratio)
    model = model_of(st.gamma, st.beta, st.adhesion, st.edge, st.nu)
    fold_params = {(f.branch, f.parameter) for f in st.folds}
    rows = []
    for k, piece in enumerate(st.pieces):
        lo = piece.p_lo
        if math.isinf(piece.h_lo):
            if hinf_max <= piece.h_hi:
                continue
            lo = solve_piece(model, piece, hinf_max, strict=False)
        x = 0.5 - 0.5 * np.cos(np.pi * np.linspace(0.0, 1.0, int(rows_per_piece)))
        params = lo + (piece.p_hi - lo) * x
        params[0], params[-1] = lo, piece.p_hi
        params = params[1:] if (k > 0 or piece.p_lo_open) else params
        params = params[:-1] if piece.p_hi_open else params
        for p in params:
            e = bending_state(
                piece.branch,
                float(p),
                st.gamma,
                st.beta,
                adhesion=st.adhesion,
                edge=st.edge,
                poisson_ratio=st.nu,
                modes=piece.modes,
                model=model,
            )
            rows.append(
                {
                    "branch": piece.branch,
                    "contact": e.contact,
                    "stable": e.stable,
                    "unstable_modes": e.unstable_modes,
                    "fold": (piece.branch, float(p)) in fold_params,
                    "gamma": st.gamma,
                    "bending": st.beta,
                    "hinf": e.hinf,
                    "r_m": e.r_m,
                    "h_m": e.h_m,
                    "c": e.c,
                    "force": e.force,
                    "energy": e.energy,
                    "h_center": e.h_center,
                    "parameter": float(p),
                }
            )
    return pd.DataFrame(rows, columns=COLUMNS)


def bending_fold_curves(gammas, *, bending, adhesion=0.0, edge=so.CLAMPED, poisson_ratio=0.5):
    """Folds at each ``Gamma`` of ``gammas`` (a DataFrame: ``gamma, kind, rank, hinf, r_m, h_m, c, branch, corner``)."""
    import pandas as pd

    rows = []
    for g in np.asarray(gammas, dtype=float):
        ranks: dict = {}
        for f in bending_structure(
            float(g), bending=bending, adhesion=adhesion, edge=edge, poisson_ratio=poisson_ratio
        ).folds:
            ranks[f.kind] = ranks.get(f.kind, -1) + 1
            rows.append(
                {
                    "gamma": float(g),
                    "kind": f.kind,
                    "rank": ranks[f.kind],
                    "hinf": f.hinf,
                    "r_m": f.r_m,
                    "h_m": f.h_m,
                    "c": f.c,
                    "branch": f.branch,
                    "corner": f.corner,
                }
            )
    return pd.DataFrame(rows, columns=["gamma", "kind", "rank", "hinf", "r_m", "h_m", "c", "branch", "corner"])


def bending_regime_counts(gammas, hinfs, *, bending, adhesion=0.0, edge=so.CLAMPED, poisson_ratio=0.5) -> dict:
    """Counts of non-contacting, contacting and stable equilibria on the grid ``gammas x hinfs``.

    Returns a dict of ``int8`` arrays ``n_noncontact, n_contact, n_stable, n_total`` of shape
    ``(len(gammas), len(hinfs))`` plus the coordinates.
    """
    g = np.asarray(gammas, dtype=float)
    h = np.asarray(hinfs, dtype=float)
    if g.ndim != 1 or h.ndim != 1:
        raise ValueError("`gammas` and `hinfs` must be 1-D sequences of positive numbers.")
    for v in h:
        check_hinf(float(v))
    n_nc, n_c, n_st = (np.zeros((g.size, h.size), dtype=np.int8) for _ in range(3))
    for i, gi in enumerate(g):
        st = bending_structure(float(gi), bending=bending, adhesion=adhesion, edge=edge, poisson_ratio=poisson_ratio)
        prev = None
        for p in st.pieces:
            lo, hi = min(p.h_lo, p.h_hi), max(p.h_lo, p.h_hi)
            inside = (h >= lo) & (h <= hi)
            if prev is not None and not prev.p_hi_open and not p.p_lo_open:
                inside &= h != p.h_lo  # the start of a piece is the end of the previous one
            if p.p_hi_open:
                inside &= h != p.h_hi
            if p.p_lo_open:
                inside &= h != p.h_lo
            if p.branch == BRANCH_CONTACT:
                n_c[i] += inside
            else:
                n_nc[i] += inside
            n_st[i] += inside & p.stable
            prev = p
    return {"gamma": g, "hinf": h, "n_noncontact": n_nc, "n_contact": n_c, "n_stable": n_st, "n_total": n_nc + n_c}
