"""The regime map of `fig:Multiple Solns`: number and type of equilibria over (Gamma, H_inf).

The region boundaries are computed as curves, not read off a grid:

* the **fold curves** (lower fold = local minimum of ``H_inf`` along the
  equilibrium curve, upper fold = maximum; see :mod:`.structure`), each point
  located to machine precision by :func:`elastocap.statics.fold_points`; without
  adhesion they are continued in ``Gamma`` from the **cusp** where they are born (a
  double zero of ``dH_inf/dR_M``, located by :func:`cusp`);
* the **contact-onset curve** ``H(0) -> 0`` meets ``C -> 0``:
  ``R_M^6 = 8 / (pi^2 Gamma)``, explicit (:func:`onset_curve`).  It does not depend
  on the adhesion ``W`` (the non-contacting branch does not), but what happens there
  does: with ``W > 0`` the onset is a corner fold for ``Gamma < 8 e^3 / pi^2`` (the
  column ``kind`` says which);
* the **flooding curve** ``R_M = 1``: on the non-contacting branch
  ``H_inf = H_M = (1 + sqrt(1 + pi^2 Gamma)) / (2 pi)`` for ``Gamma <= 8/pi^2``,
  and on the sharp contacting branch the explicit parametrisation
  ``Gamma = a / (2 pi^2 b^2)``, ``H_inf = a / (2 pi b)`` in ``s = C / R_M``
  (:func:`flood_curve`); with adhesion, the flooding heights of the structure.

:func:`regime_map` fills a grid with the counts of :func:`~elastocap.statics.equilibria_grid`
(the same pieces and roots that :func:`elastocap.statics.equilibria` solves for, so the two
always agree).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import xarray as xr
from scipy.optimize import brentq, minimize_scalar

from ..params import check_gamma, check_hinf
from . import branches as br
from .solve import BRANCH_CONTACT, BRANCH_NONCONTACT, curve, find_equilibria, statics_physics, structure
from .structure import LOWER, UPPER

#: contact exists only above this deformability (onset radius = 1)
GAMMA_CONTACT_MIN = 8.0 / br.PI2


def _max_nc_slope(gamma):
    """Maximum of ``dH_inf/dR_M`` over the non-contacting branch and where it occurs."""
    r_end = min(1.0, br.onset_radius(gamma))
    res = minimize_scalar(
        lambda r: -br.noncontact_dhinf(r, gamma),
        bounds=(0.3 * r_end, r_end),
        method="bounded",
        options={"xatol": 1e-13},
    )
    return -res.fun, res.x


def cusp() -> dict:
    """The cusp where the two folds are born: ``dH_inf/dR_M = d^2 H_inf/dR_M^2 = 0``.

    Returns a dict with ``gamma``, ``hinf`` and ``r_m`` of the cusp.
    """
    g = brentq(lambda g: _max_nc_slope(g)[0], 5.0, 10.0, xtol=1e-14, rtol=1e-15)
    r = _max_nc_slope(g)[1]
    return {"gamma": g, "hinf": br.noncontact_state(r, g)[1], "r_m": r}


def fold_curves(gamma_max: float = 1e5, n: int = 200, *, adhesion=None, gamma_min=None, physics=None) -> pd.DataFrame:
    """Fold curves in the (Gamma, H_inf) plane, for ``gamma_min < Gamma <= gamma_max``.

    Returns a DataFrame with columns ``fold`` ("lower"/"upper"), ``rank`` (0 for the first
    fold of that kind along the curve at that ``Gamma``, 1 for the next...), ``gamma``,
    ``hinf``, ``r_m``, ``h_m``, ``c``, ``branch`` and ``corner`` (the adhesive onset corner),
    sorted by ``(fold, rank, gamma)``.  Without adhesion there is one fold of each kind and
    the curves start together at the cusp (the first row of both; ``gamma_min`` is the cusp).
    With adhesion or bending the ``Gamma`` samples are geometric from ``gamma_min`` (default ``1e-2``).
    """
    gamma_max = check_gamma(gamma_max)
    ph = statics_physics(physics, adhesion=adhesion)
    adhesion = ph.adhesion
    rows = []
    if adhesion == 0.0 and ph.membrane:
        cp = cusp()
        if gamma_max <= cp["gamma"]:
            raise ValueError(f"`gamma_max` must exceed the cusp deformability {cp['gamma']:.6g}.")
        # cluster near the cusp, where the folds move fastest
        x = np.linspace(0.0, 1.0, n)[1:]
        gammas = cp["gamma"] * (gamma_max / cp["gamma"]) ** (x**1.5)
        h_c, _ = br.noncontact_state(cp["r_m"], cp["gamma"])
        rows = [
            {
                "fold": f,
                "rank": 0,
                "gamma": cp["gamma"],
                "hinf": cp["hinf"],
                "r_m": cp["r_m"],
                "h_m": h_c,
                "c": 0.0,
                "branch": "non-contact",
                "corner": False,
            }
            for f in (LOWER, UPPER)
        ]
    else:
        g_lo = 1e-2 if gamma_min is None else check_gamma(gamma_min)
        if gamma_max <= g_lo:
            raise ValueError(f"`gamma_max` must exceed `gamma_min` = {g_lo:g}.")
        gammas = np.geomspace(g_lo, gamma_max, n)
    for g in gammas:
        ranks = {LOWER: 0, UPPER: 0}
        for fold in curve(float(g), ph).folds:
            rows.append(
                {
                    "fold": fold.kind,
                    "rank": ranks[fold.kind],
                    "gamma": fold.gamma,
                    "hinf": fold.hinf,
                    "r_m": fold.r_m,
                    "h_m": fold.h_m,
                    "c": fold.c,
                    "branch": fold.branch,
                    "corner": fold.corner,
                }
            )
            ranks[fold.kind] += 1
    columns = ["fold", "rank", "gamma", "hinf", "r_m", "h_m", "c", "branch", "corner"]
    return (
        pd.DataFrame(rows, columns=columns).sort_values(["fold", "rank", "gamma"], kind="stable").reset_index(drop=True)
    )


#: kinds of contact onset (column ``kind`` of :func:`onset_curve`)
ONSET_CONTINUOUS, ONSET_LOWER_CORNER, ONSET_UPPER_CORNER = "continuous", "lower corner", "upper corner"


def onset_curve(gammas, adhesion=None, *, physics=None) -> pd.DataFrame:
    """Contact-onset curve: ``H_inf`` at which ``H(0) = 0`` and ``C = 0`` (``R_M^6 = 8/(pi^2 Gamma)``).

    Columns ``gamma, hinf, r_m, h_m`` (independent of ``adhesion``) and ``kind``:
    "continuous" where contact grows from ``C = 0`` as the clamp is lowered, "lower corner"
    where the onset is a lower fold (with ``W > 0`` and ``Gamma < 8 e^3/pi^2``: the touching
    non-contacting state snaps to a contact of finite radius) and "upper corner" where it
    is an upper fold (``W > 0``, the non-contacting branch arriving after its lower fold).
    Only ``Gamma > 8/pi^2`` (onset inside the clamp) are returned.
    """
    ph = statics_physics(physics, adhesion=adhesion)
    adhesion = ph.adhesion
    g = np.asarray(gammas, dtype=float)
    if not ph.membrane:
        return _sheet_onset_curve(g, ph)
    g = g[g > GAMMA_CONTACT_MIN]
    r = br.onset_radius(g)
    h_m, hinf = br.noncontact_state(r, g)
    kinds = []
    for gi in g:
        corner = [f for f in structure(float(gi), adhesion).folds if f.corner] if adhesion else []
        kinds.append(
            ONSET_CONTINUOUS if not corner else ONSET_LOWER_CORNER if corner[0].kind == LOWER else ONSET_UPPER_CORNER
        )
    return pd.DataFrame({"gamma": g, "hinf": hinf, "r_m": r, "h_m": h_m, "kind": kinds})


def _sheet_onset_curve(gammas: np.ndarray, physics) -> pd.DataFrame:
    """:func:`onset_curve` of a sheet with bending: the onset of each curve (:func:`.solve.curve`),
    where it lies inside the clamp."""
    from .bending import bending_state

    rows = []
    for gi in gammas:
        st = curve(float(gi), physics)
        if st.onset_hinf is None:
            continue
        corner = [f for f in st.folds if f.corner]
        e = bending_state(
            BRANCH_NONCONTACT,
            st.onset_radius,
            float(gi),
            physics.bending,
            adhesion=physics.adhesion,
            edge=physics.edge,
            poisson_ratio=physics.poisson_ratio,
        )
        rows.append(
            {
                "gamma": float(gi),
                "hinf": st.onset_hinf,
                "r_m": st.onset_radius,
                "h_m": e.h_m,
                "kind": ONSET_CONTINUOUS
                if not corner
                else ONSET_LOWER_CORNER
                if corner[0].kind == LOWER
                else ONSET_UPPER_CORNER,
            }
        )
    return pd.DataFrame(rows, columns=["gamma", "hinf", "r_m", "h_m", "kind"])


def flood_curve(
    gamma_min: float = 1e-2, gamma_max: float = 1e5, n: int = 300, *, adhesion=None, physics=None
) -> pd.DataFrame:
    """Flooding curve ``R_M = 1`` in the (Gamma, H_inf) plane (explicit for ``W = 0``, see module docstring).

    With adhesion: the height where the last branch floods (:func:`~elastocap.statics.flooding_height`)
    on a geometric grid of ``n`` values of ``Gamma``; ``c`` is then ``C`` there (0 on the
    non-contacting branch).
    """
    gamma_min = check_gamma(gamma_min)
    gamma_max = check_gamma(gamma_max)
    ph = statics_physics(physics, adhesion=adhesion)
    adhesion = ph.adhesion
    if not ph.membrane:
        return _sheet_flood_curve(np.geomspace(gamma_min, gamma_max, n), ph)
    if adhesion > 0.0:
        rows = []
        for g in np.geomspace(gamma_min, gamma_max, n):
            last = structure(float(g), adhesion).pieces[-1]
            c = 0.0 if last.branch != BRANCH_CONTACT else br.contact_fraction(last.p_hi)  # C = s at R_M = 1
            rows.append({"gamma": float(g), "hinf": last.h_hi, "c": c, "branch": last.branch})
        return pd.DataFrame(rows)
    rows = []
    g_nc = np.geomspace(gamma_min, min(gamma_max, GAMMA_CONTACT_MIN), n // 3)
    g_nc = g_nc[g_nc <= GAMMA_CONTACT_MIN]
    h_nc = (1.0 + np.sqrt(1.0 + br.PI2 * g_nc)) / (2.0 * br.PI)
    rows.append(pd.DataFrame({"gamma": g_nc, "hinf": h_nc, "c": 0.0, "branch": "non-contact"}))
    if gamma_max > GAMMA_CONTACT_MIN:
        from .solve import contact_flood_parameter

        s_hi = contact_flood_parameter(gamma_max)
        s_lo = contact_flood_parameter(max(gamma_min, GAMMA_CONTACT_MIN * (1 + 1e-12)))
        s = np.linspace(s_lo, s_hi, n - n // 3)
        _, a, b = br.contact_ab(s)
        rows.append(
            pd.DataFrame({"gamma": a / (2 * br.PI2 * b * b), "hinf": a / (2 * br.PI * b), "c": s, "branch": "contact"})
        )
    return pd.concat(rows, ignore_index=True)


def _sheet_flood_curve(gammas: np.ndarray, physics) -> pd.DataFrame:
    """:func:`flood_curve` of a sheet with bending: where the last piece of each curve floods."""
    from .bending import bending_state

    rows = []
    for g in gammas:
        last = curve(float(g), physics).pieces[-1]
        if not last.p_hi_open:
            continue  # the curve ends at a fold inside the clamp: no flooding height at this Gamma
        e = bending_state(
            last.branch,
            last.p_hi,
            float(g),
            physics.bending,
            adhesion=physics.adhesion,
            edge=physics.edge,
            poisson_ratio=physics.poisson_ratio,
        )
        rows.append({"gamma": float(g), "hinf": last.h_hi, "c": 0.0 if e is None else e.c, "branch": last.branch})
    return pd.DataFrame(rows, columns=["gamma", "hinf", "c", "branch"])


def regime_map(gammas, hinfs, adhesion=None, *, physics=None) -> xr.Dataset:
    """Number and type of equilibria on a (Gamma, H_inf) grid (`fig:Multiple Solns`).

    Returns an :class:`xarray.Dataset` with variables ``n_noncontact``,
    ``n_contact``, ``n_stable`` and ``n_total`` on dims ``(gamma, hinf)``: the counts of
    :func:`~elastocap.statics.equilibria_grid`, so that every grid point agrees exactly with
    ``equilibria(gamma, hinf, adhesion)``; ``adhesion`` is ``W >= 0``.
    """
    from .grid import equilibria_grid

    g = np.asarray(gammas, dtype=float)
    h = np.asarray(hinfs, dtype=float)
    if g.ndim != 1 or h.ndim != 1 or not (np.all(g > 0) and np.all(h > 0)):
        raise ValueError("`gammas` and `hinfs` must be 1-D sequences of positive numbers.")
    ph = statics_physics(physics, adhesion=adhesion)
    grid = equilibria_grid(g[:, None], h[None, :], physics=ph)
    ds = xr.Dataset(
        {
            "n_noncontact": (("gamma", "hinf"), grid.n_noncontact.values, {"long_name": "non-contacting equilibria"}),
            "n_contact": (("gamma", "hinf"), grid.n_contact.values, {"long_name": "contacting equilibria"}),
            "n_stable": (("gamma", "hinf"), grid.n_stable.values, {"long_name": "stable equilibria"}),
        },
        coords={
            "gamma": ("gamma", g, {"long_name": "deformability Gamma"}),
            "hinf": ("hinf", h, {"long_name": "clamp height H_inf"}),
        },
        attrs={
            "description": "number and type of equilibria (Butler et al. 2019, fig:Multiple Solns)",
            "adhesion": ph.adhesion,
        },
    )
    ds["n_total"] = ds.n_noncontact + ds.n_contact
    return ds


def classify(gamma, hinf, adhesion=None, *, physics=None) -> str:
    """Regime label at one point, e.g. ``"1 C"``, ``"3 (2 C + 1 NC)"``, ``"flooded"``."""
    eqs = find_equilibria(check_gamma(gamma), check_hinf(hinf), statics_physics(physics, adhesion=adhesion))
    n_contact = sum(e.contact for e in eqs)
    return label(len(eqs) - n_contact, n_contact)


def label(n_noncontact: int, n_contact: int) -> str:
    """Readable label for a pair of counts."""
    total = n_noncontact + n_contact
    if total == 0:
        return "flooded"
    if n_contact == 0:
        return f"{total} NC"
    if n_noncontact == 0:
        return f"{total} C"
    return f"{total} ({n_contact} C + {n_noncontact} NC)"
