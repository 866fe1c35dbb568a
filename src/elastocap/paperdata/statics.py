"""Data of the equilibrium figures: `fig:EqlForce` (2a, 2b), `fig:Bifurcation` (3a, 3b), `fig:Multiple Solns` (4).

Every table comes from :mod:`elastocap.statics` through the run's memo
(:mod:`elastocap._cache`), so figures that draw the same branches share them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._cache import resolve, spec

GAMMAS_2A = (1.0, 10.0, 1e2, 1e3, 1e4)
HINFS_2B = (2.0, 5.0, 10.0, 20.0)
GAMMA_3 = 100.0
HINF_INSET = 8.0
#: H_inf range of `fig:Bifurcation`
HINF_MAX_3 = 20.0
#: the regions of `fig:Multiple Solns`, in the order of their codes
REGION_LABELS = ("flooded", "1 NC", "1 C", "3 (1 C + 2 NC)", "3 (2 C + 1 NC)")


def _branch_table(gamma, hinf_max, n):
    from ..statics.continuation import branch_table

    return spec(branch_table, float(gamma), hinf_max=float(hinf_max), n=int(n))


def _branch_table_gamma(hinf, gamma_min, gamma_max, n):
    from ..statics.continuation import branch_table_gamma

    return spec(branch_table_gamma, float(hinf), gamma_min=float(gamma_min), gamma_max=float(gamma_max), n=int(n))


def rigid_force(hinf_min: float, hinf_max: float, n: int = 200):
    """``(H_inf, F)`` of the rigid plate ``F = 2 / H_inf^2`` (Gamma = 0, `fig:EqlForce` dotted)."""
    h = np.geomspace(hinf_min, hinf_max, n)
    return h, 2.0 / h**2


# ------------------------------------------------------------------------- fig:EqlForce
@dataclass(frozen=True)
class ForceCurves:
    """Branch tables keyed by the fixed parameter, and the rigid reference (2a only)."""

    tables: dict
    rigid: tuple = ()


def units_2a(hinf_max: float = 300.0, n: int = 600) -> dict:
    return {g: _branch_table(g, hinf_max, n) for g in GAMMAS_2A}


def data_2a(hinf_max: float = 300.0, n: int = 600) -> ForceCurves:
    """F against H_inf at the Gammas of `fig:EqlForce` (a), with the rigid result 2/H_inf^2."""
    return ForceCurves(resolve(units_2a(hinf_max, n)), rigid_force(0.3, hinf_max))


def units_2b(gamma_min: float = 1e-2, gamma_max: float = 1e5, n: int = 500) -> dict:
    return {h: _branch_table_gamma(h, gamma_min, gamma_max, n) for h in HINFS_2B}


def data_2b(gamma_min: float = 1e-2, gamma_max: float = 1e5, n: int = 500) -> ForceCurves:
    """F against Gamma at the H_infs of `fig:EqlForce` (b), fold rows dropped."""
    tables = resolve(units_2b(gamma_min, gamma_max, n))
    return ForceCurves({h: df[~df.fold].reset_index(drop=True) for h, df in tables.items()})


# ---------------------------------------------------------------------- fig:Bifurcation
@dataclass(frozen=True)
class Bifurcation:
    """Branch table at ``gamma``; for the inset, the stable states at ``hinf_inset`` and their profiles."""

    gamma: float
    table: object
    hinf_inset: float = float("nan")
    inset_states: tuple = ()
    inset_r: np.ndarray = None
    inset_profiles: tuple = ()


def units_3a(gamma: float = GAMMA_3, hinf_inset: float = HINF_INSET) -> dict:
    return {"table": _branch_table(gamma, HINF_MAX_3, 600)}


def data_3a(gamma: float = GAMMA_3, hinf_inset: float = HINF_INSET) -> Bifurcation:
    """R_M and C against H_inf at ``gamma``, and the two stable profiles at ``hinf_inset``."""
    from ..statics import equilibria

    table = resolve(units_3a(gamma, hinf_inset))["table"]
    stable = tuple(e for e in equilibria(gamma, hinf_inset) if e.stable)
    r = np.linspace(0.0, 1.0, 400)
    return Bifurcation(gamma, table, hinf_inset, stable, r, tuple(e.profile(r) for e in stable))


def units_3b(gamma: float = GAMMA_3) -> dict:
    return units_3a(gamma)


def data_3b(gamma: float = GAMMA_3) -> Bifurcation:
    """H_M against H_inf at ``gamma``."""
    return Bifurcation(gamma, resolve(units_3b(gamma))["table"])


# ------------------------------------------------------------------ fig:Multiple Solns
@dataclass(frozen=True)
class RegimeBoundaries:
    """Fold curves (DataFrame with a ``fold`` column), contact onset and flooding curves."""

    folds: object
    onset: object
    flood: object


def units_boundaries(gamma_min, gamma_max, n_folds) -> dict:
    from ..statics.regime import flood_curve, fold_curves, onset_curve

    return {
        "folds": spec(fold_curves, gamma_max=float(gamma_max), n=int(n_folds)),
        "onset": spec(onset_curve, np.geomspace(gamma_min, gamma_max, 300)),
        "flood": spec(flood_curve, float(gamma_min), float(gamma_max)),
    }


def regime_boundaries(gamma_min, gamma_max, n_folds=300) -> RegimeBoundaries:
    """The computed boundaries of `fig:Multiple Solns` (folds, contact onset ``H(0) = 0``, flooding)."""
    return RegimeBoundaries(**resolve(units_boundaries(gamma_min, gamma_max, n_folds)))


def regime_spec(gammas, hinfs):
    from ..statics.regime import regime_map

    return spec(regime_map, gammas, hinfs)


@dataclass(frozen=True)
class RegimeMap:
    """Region code of every ``(gamma, hinf)`` node (index into :data:`REGION_LABELS`, -1 other)."""

    gamma: np.ndarray
    hinf: np.ndarray
    code: np.ndarray
    boundaries: RegimeBoundaries


def _grid(gamma_min, gamma_max, hinf_min, hinf_max, n):
    return np.geomspace(gamma_min, gamma_max, n), np.geomspace(hinf_min, hinf_max, n)


def units_4(
    gamma_min: float = 1e-2, gamma_max: float = 1e5, hinf_min: float = 0.3, hinf_max: float = 300.0, n: int = 300
) -> dict:
    g, h = _grid(gamma_min, gamma_max, hinf_min, hinf_max, n)
    return {"map": regime_spec(g, h), **units_boundaries(gamma_min, gamma_max, 300)}


def data_4(
    gamma_min: float = 1e-2, gamma_max: float = 1e5, hinf_min: float = 0.3, hinf_max: float = 300.0, n: int = 300
) -> RegimeMap:
    """Number and type of equilibria over (Gamma, H_inf), with the computed boundaries."""
    from ..statics.regime import label

    g, h = _grid(gamma_min, gamma_max, hinf_min, hinf_max, n)
    ds = resolve(units_4(gamma_min, gamma_max, hinf_min, hinf_max, n))["map"]
    codes = {lab: i for i, lab in enumerate(REGION_LABELS)}
    lab = np.vectorize(label)(ds.n_noncontact.values, ds.n_contact.values)
    code = np.vectorize(lambda s: codes.get(s, -1))(lab).astype(float)
    return RegimeMap(g, h, code, regime_boundaries(gamma_min, gamma_max, 300))
