"""Branch tracing: the equilibrium curves as tables.

Because both branches are explicit in a curve parameter (:mod:`.branches`),
tracing them is exact: every row is a solution of the governing equations to
round-off, and the saddle-node folds are inserted as rows located to machine
precision (not read off the sampling grid).

* :func:`branch_table` -- versus ``H_inf`` at fixed ``Gamma`` (`fig:EqlForce` a,
  `fig:Bifurcation`);
* :func:`branch_table_gamma` -- versus ``Gamma`` at fixed ``H_inf``
  (`fig:EqlForce` b).  At fixed ``H_inf`` the non-contacting branch is explicit in
  ``R_M``: eliminating ``Gamma`` between the slope and volume conditions gives
  ``H_M = (H_inf - 4 log R_M / (pi R_M^2)) / (1 - 4 log R_M)`` and
  ``Gamma = 4 (pi H_M^2 R_M^2 - H_M) / (pi R_M^4)``; on the contacting branch,
  ``H_inf = (a - 2 (1 - u) log R_M) / (2 pi b R_M^2)`` is monotone in ``R_M`` for
  fixed ``s``, so ``R_M(s)`` is a bracketed 1-D root and
  ``Gamma = a / (2 pi^2 b^2 R_M^6)``.

Both return a :class:`pandas.DataFrame` ordered along the curve with columns
``branch, contact, stable, fold, gamma, hinf, r_m, h_m, c, force, energy,
h_center, parameter``.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from ..params import check_gamma, check_positive
from . import branches as br
from .solve import (
    BRANCH_CONTACT,
    BRANCH_NONCONTACT,
    RTOL,
    XTOL,
    _solve_piece,
    fold_of,
    make_equilibrium,
    statics_physics,
    structure,
)
from .structure import at_junction, piece_parameters

COLUMNS = [
    "branch",
    "contact",
    "stable",
    "fold",
    "gamma",
    "hinf",
    "r_m",
    "h_m",
    "c",
    "force",
    "energy",
    "h_center",
    "parameter",
]


def _row(eq, fold=False):
    return {
        "branch": eq.branch,
        "contact": eq.contact,
        "stable": eq.stable,
        "fold": fold,
        "gamma": eq.gamma,
        "hinf": eq.hinf,
        "r_m": eq.r_m,
        "h_m": eq.h_m,
        "c": eq.c,
        "force": eq.force,
        "energy": eq.energy,
        "h_center": eq.h_center,
        "parameter": eq.branch_parameter,
    }


def branch_table(gamma, *, hinf_max: float = 100.0, n: int = 400, adhesion=None, physics=None) -> pd.DataFrame:
    """All equilibria at fixed ``gamma`` for ``H_inf <= hinf_max``, ordered along the curve.

    Parameters
    ----------
    gamma : float
        Deformability.
    hinf_max : float
        Where to start the small-drop end of the non-contacting branch.
    n : int
        Approximate number of rows (shared among the monotone pieces by length).
    adhesion : float
        Work of adhesion ``W >= 0`` (the shorthand of ``physics``, see
        :func:`elastocap.statics.equilibria`).
    physics : Physics, optional
        With bending stiffness, the table of the sheet (:func:`.bending.bending_branch_table`,
        with the extra columns ``unstable_modes`` and ``bending``).

    Folds are rows with ``fold == True``; the curve ends just before flooding
    (``R_M -> 1``).  With adhesion the curve may leave the physical region and
    re-enter it (a contacting island, see :mod:`.structure`): each physical piece is
    tabulated, flooded ends excluded.
    """
    gamma = check_gamma(gamma)
    hinf_max = check_positive("hinf_max", hinf_max)
    ph = statics_physics(physics, adhesion=adhesion)
    adhesion = ph.adhesion
    if int(n) < 10:
        raise ValueError("`n` must be at least 10.")
    if not ph.membrane:
        from .bending import bending_branch_table

        return bending_branch_table(
            gamma,
            bending=ph.bending,
            adhesion=adhesion,
            edge=ph.edge,
            poisson_ratio=ph.poisson_ratio,
            hinf_max=hinf_max,
            rows_per_piece=max(3, int(n) // 8),
        )
    st = structure(gamma, adhesion)
    sigma = br.contact_slope(gamma, adhesion)
    # trim the small-drop end at hinf_max
    spans = []
    for p in st.pieces:
        lo, hi = p.p_lo, p.p_hi
        if math.isinf(p.h_lo):
            if hinf_max <= p.h_hi:
                continue
            lo = _solve_piece(p, gamma, hinf_max, sigma)
        spans.append((p, lo, hi))

    def length(p, lo, hi):  # rows are shared by parameter length (in s on the adhesive branch)
        if adhesion and p.branch == BRANCH_CONTACT:
            return br.contact_fraction(hi) - br.contact_fraction(lo)
        return hi - lo

    total = sum(length(*span) for span in spans) or 1.0
    frames = []
    for k, (p, lo, hi) in enumerate(spans):
        m = max(8, int(round(n * length(p, lo, hi) / total)))
        if adhesion:
            params = piece_parameters(p.branch, lo, hi, m, adhesion)  # cluster at folds and ends
        else:
            x = 0.5 - 0.5 * np.cos(np.pi * np.linspace(0.0, 1.0, m))  # cluster at folds and ends
            params = lo + (hi - lo) * x
        if p.p_hi_open:
            params = params[:-1]  # R_M = 1 (flooding) is not an equilibrium
        if k > 0 or p.p_lo_open:
            params = params[1:]  # shared with the previous piece, or flooded
        df = branch_arrays(p.branch, params, gamma, adhesion)
        df["stable"] = p.stable
        fold_params = [f.parameter for f in st.folds if f.branch == p.branch]
        if p.branch == BRANCH_NONCONTACT and any(
            f.branch == BRANCH_CONTACT and at_junction(f.parameter, adhesion) for f in st.folds
        ):
            fold_params.append(br.onset_radius(gamma))  # a fold at the junction: the row is on this side
        df["fold"] = np.isin(params, fold_params)
        frames.append(df)
    return pd.concat(frames, ignore_index=True)[COLUMNS]


def branch_arrays(branch: str, params, gamma: float, adhesion: float = 0.0) -> pd.DataFrame:
    """Equilibrium quantities along ``branch`` at the parameters ``params`` (vectorised).

    ``params`` are curve parameters: ``R_M`` values on the non-contacting branch, ``s = C/R_M``
    on the sharp contacting branch and its logit on the adhesive one; ``stable`` and ``fold``
    are left to the caller.
    """
    q = np.asarray(params, dtype=float)
    if branch == BRANCH_NONCONTACT:
        h_m, hinf = br.noncontact_state(q, gamma)
        r_m, c = q, np.zeros_like(q)
        energy = br.noncontact_energy(r_m, h_m, gamma)
        h_center = h_m - gamma * r_m * r_m / (2.0 * h_m)
        force = br.force(r_m, h_m, c)
    elif adhesion == 0.0:
        r_m, h_m, c, hinf = br.contact_state(q, gamma)
        energy = br.contact_energy(r_m, h_m, c, gamma)
        h_center = np.zeros_like(q)
        force = br.force(r_m, h_m, c)
    else:
        sigma = br.contact_slope(gamma, adhesion)
        r_m, h_m, c, hinf, dry = br.adhesive_contact_state(q, gamma, sigma)
        energy = br.adhesive_contact_energy(r_m, h_m, c, gamma, sigma)
        h_center = np.zeros_like(q)
        force = 2.0 * br.PI * dry / gamma
    return pd.DataFrame(
        {
            "branch": branch,
            "contact": c > 0.0,
            "stable": True,
            "fold": False,
            "gamma": np.full_like(q, gamma),
            "hinf": hinf,
            "r_m": r_m,
            "h_m": h_m,
            "c": c,
            "force": force,
            "energy": energy,
            "h_center": h_center,
            "parameter": q,
        }
    )


# ---------------------------------------------------------------------------
# versus Gamma at fixed H_inf
# ---------------------------------------------------------------------------
def _nc_gamma(r_m, hinf):
    """``(gamma, h_m)`` on the non-contacting branch at fixed ``hinf`` (explicit)."""
    lr = np.log(r_m)
    h_m = (hinf - 4.0 * lr / (br.PI * r_m * r_m)) / (1.0 - 4.0 * lr)
    gamma = 4.0 * (br.PI * h_m * h_m * r_m * r_m - h_m) / (br.PI * r_m**4)
    return gamma, h_m


def _contact_radius(s, hinf):
    """``R_M`` on the contacting branch at fixed ``s`` and ``hinf`` (monotone root)."""
    u, a, b = br.contact_ab(s)

    def f(r):
        return (a - 2.0 * (1.0 - u) * math.log(r)) / (2.0 * br.PI * b * r * r) - hinf

    if f(1.0) >= 0.0:
        return None  # would need R_M >= 1
    lo = 1e-3
    while f(lo) <= 0.0:
        lo *= 0.1
    return brentq(f, lo, 1.0, xtol=XTOL, rtol=RTOL)


def branch_table_gamma(hinf, *, gamma_min: float = 1e-2, gamma_max: float = 1e5, n: int = 400) -> pd.DataFrame:
    """All equilibria at fixed ``hinf`` for ``gamma_min <= Gamma <= gamma_max``, ordered along the curve.

    Stability labels come from the fixed-``Gamma`` structure of each point (the
    stability of an equilibrium does not depend on which parameter is varied).
    Fold rows are exact intersections with the fold curves.  Sharp contact only
    (``W = 0``): the explicit elimination of ``Gamma`` below needs a contact slope
    that does not depend on ``Gamma``; with adhesion, tabulate
    :func:`elastocap.statics.equilibria` on a ``Gamma`` grid.
    """
    hinf = check_positive("hinf", hinf)
    gamma_min = check_positive("gamma_min", gamma_min)
    gamma_max = check_positive("gamma_max", gamma_max)
    if gamma_max <= gamma_min:
        raise ValueError("`gamma_max` must exceed `gamma_min`.")
    rows = []
    # non-contacting: R_M from the rigid value 1/sqrt(pi H_inf) (Gamma -> 0) up to onset or R_M = 1
    r0 = 1.0 / math.sqrt(math.pi * hinf)
    # Gamma grows like (R_M - r0) near the rigid end: geometric there, clustered at the ends elsewhere
    x = np.union1d(np.geomspace(1e-12, 1.0, n // 2), 0.5 - 0.5 * np.cos(np.pi * np.linspace(0.0, 1.0, n)))
    r_grid = (r0 + (1.0 - r0) * x)[1:-1]
    g_nc, hm_nc = _nc_gamma(r_grid, hinf)
    valid = (g_nc > 0) & (r_grid**6 <= 8.0 / (br.PI2 * np.where(g_nc > 0, g_nc, 1.0)))
    for r, g in zip(r_grid[valid], g_nc[valid]):
        if gamma_min <= g <= gamma_max:
            rows.append((BRANCH_NONCONTACT, float(r), float(g)))
    # contacting: s from 0 upwards while R_M < 1
    for s in np.linspace(0.0, 1.0, n)[1:-1]:
        r = _contact_radius(float(s), hinf)
        if r is None:
            break
        _, a, b = br.contact_ab(float(s))
        g = a / (2.0 * br.PI2 * b * b * r**6)
        if gamma_min <= g <= gamma_max:
            rows.append((BRANCH_CONTACT, float(s), float(g)))
    out = []
    for branch, q, g in rows:
        st = structure(g)
        stable = _stability_at(st, branch, q)
        eq = make_equilibrium(branch, q, g, hinf, stable)
        out.append(_row(eq))
    out.extend(_row(eq, True) for eq in _folds_at_hinf(hinf, gamma_min, gamma_max))
    df = pd.DataFrame(out, columns=COLUMNS)
    # order along the curve: non-contacting by R_M, then contacting by s
    df["_order"] = np.where(df.contact, 1.0 + df.parameter, df.r_m)
    return df.sort_values("_order", kind="stable").drop(columns="_order").reset_index(drop=True)


def _stability_at(st, branch, q):
    for p in st.pieces:
        if p.branch == branch and p.p_lo <= q <= p.p_hi:
            return p.stable
    return True


def _folds_at_hinf(hinf, gamma_min, gamma_max):
    """Equilibria where a fold curve crosses the line ``H_inf = hinf`` (exact)."""
    from .regime import cusp

    cp = cusp()
    lo = max(gamma_min, cp["gamma"] * (1 + 1e-9))
    if lo >= gamma_max:
        return []
    out = []
    grid = np.geomspace(lo, gamma_max, 60)
    for kind in ("lower", "upper"):

        def fold_h(g, kind=kind):
            return fold_of(float(g), kind).hinf - hinf

        vals = [fold_h(g) for g in grid]
        for i in range(len(grid) - 1):
            if vals[i] * vals[i + 1] < 0:
                g = brentq(fold_h, grid[i], grid[i + 1], xtol=1e-13, rtol=RTOL)
                f = fold_of(g, kind)
                eq = make_equilibrium(f.branch, f.parameter, g, f.hinf, kind == "lower")
                out.append(eq)
    return out
