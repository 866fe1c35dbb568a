"""All equilibria at a point ``(Gamma, H_inf)``, their folds and their stability.

Method
------
The non-contacting and contacting branches (:mod:`.branches`) join at the
contact-onset point and together form one curve along which ``R_M`` increases
monotonically from 0 (a vanishing drop, ``H_inf -> infinity``) to 1 (flooding).
On it ``H_inf`` is an explicit function of the curve parameter, so the
equilibria at a given ``H_inf`` are the roots of a 1-D function.  The curve is
split at its extrema in ``H_inf`` -- the saddle-node folds, located to machine
precision by bracketing the exact derivative -- into monotone pieces; each piece
contains at most one root, found by Brent's method inside its bracket.  Nothing
is missed near a fold because the folds themselves bound the brackets.  The
piece structure depends on ``Gamma`` only and is cached.

Stability (Maddocks' theorem)
-----------------------------
Equilibria are critical points of the energy ``U`` of ``eq:QSEnergy`` at fixed
volume and fixed clamp height ``H_inf``, and ``dU/dH_inf = F`` along every
branch (virtual work).  Take ``H_inf`` as the load parameter and ``F`` as its
conjugate: in this *distinguished* bifurcation diagram (Maddocks 1987), the
number of unstable modes can change only at a fold in ``H_inf`` and changes by
exactly one there, and it does not change where the curve is smooth and
``dH_inf / d(parameter) != 0`` (including the contact-onset junction, which is
not a fold).  At the small-drop end (``R_M -> 0``) the equilibrium is the
unique state and is the stable near-rigid bridge (the dynamics of
:mod:`elastocap.dynamics` converge to it).  Hence along the curve, ordered by
``R_M``, the pieces are alternately stable and unstable: stable before the
first fold, unstable between the folds, stable after the second.  With three
equilibria the middle one is unstable.  The linear-stability growth rate
(appendix ``Ap:LinStab``) confirms the signs independently.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from scipy.optimize import minimize_scalar

from ..params import check_positive
from . import branches as br
from ._roots import brent as brentq
from ._roots import newton_bracketed

#: contacting-branch end points are taken this fraction inside (s = 0 is singular)
CONTACT_END_OFFSET = 1e-9
#: smallest R_M / R_end sampled on the non-contacting branch (folds lie near 0.5)
NC_SAMPLE_MIN = 0.02
#: folds are located to this absolute tolerance in the curve parameter (R_M or s); the
#: issue asks for 1e-10, and the fold H_inf is then exact to ~1e-24 (it is an extremum)
FOLD_XTOL = 1e-12
#: root tolerances
XTOL = 1e-15
RTOL = 4.0 * np.finfo(float).eps

#: a lower bound of the cusp deformability (7.97603...; see regime.cusp): below
#: it the equilibrium curve is monotone and has no folds
CUSP_GAMMA_BELOW = 7.97

BRANCH_NONCONTACT = "non-contact"
BRANCH_CONTACT = "contact"


@dataclass(frozen=True)
class Equilibrium:
    """One static equilibrium of ``eq:EqlEqn``-``eq:VolND`` (or ``eq:ContactCondition``-``eq:ContactVol``).

    Attributes
    ----------
    gamma, hinf : float
        Deformability and clamp height (``eq:DimlessVars``).
    r_m, h_m : float
        Meniscus radius and height.
    c : float
        Radius of the solid-solid contact disc (0.0 when not in contact).
    contact : bool
        Whether the membrane touches the plate.
    force : float
        Adhesive force ``eq:AdhesForce``.
    stable : bool
        Linear stability at fixed ``(gamma, hinf)`` (see module docstring).
    energy : float
        Dimensionless energy ``U`` of ``eq:QSEnergy``.
    branch_parameter : float
        ``R_M`` on the non-contacting branch, ``C / R_M`` on the contacting one.
    """

    from .._html import repr_html as _repr_html_  # Jupyter: table and profile plot
    gamma: float
    hinf: float
    r_m: float
    h_m: float
    c: float
    contact: bool
    force: float
    stable: bool
    energy: float
    branch_parameter: float = field(default=math.nan, compare=False)

    @property
    def branch(self) -> str:
        return BRANCH_CONTACT if self.contact else BRANCH_NONCONTACT

    @property
    def h_center(self) -> float:
        """Membrane height at ``R = 0``."""
        return float(self.profile(0.0))

    def profile(self, r):
        """Membrane height ``H`` at radii ``r`` (``0 <= r <= 1``); 0 on the contact disc."""
        arr = np.asarray(r, dtype=float)
        if np.any(~np.isfinite(arr)) or np.any(arr < 0.0) or np.any(arr > 1.0):
            raise ValueError("`r` must lie in [0, 1].")
        out = br.profile(arr, gamma=self.gamma, hinf=self.hinf, r_m=self.r_m, h_m=self.h_m, c=self.c)
        return float(out) if np.ndim(r) == 0 else out

    def slope(self, r):
        """``dH/dR`` at radii ``r`` (analytic)."""
        r = np.asarray(r, dtype=float)
        k = self.gamma / self.h_m
        c2 = self.c * self.c
        with np.errstate(divide="ignore", invalid="ignore"):
            wet = np.where(r <= self.c, 0.0, k * (r - c2 / np.where(r > 0, r, 1.0)))
            dry = k * (self.r_m**2 - c2) / np.where(r > 0, r, 1.0)
        return np.where(r < self.r_m, wet, dry)

    def as_dict(self) -> dict:
        return {
            "r_m": self.r_m,
            "h_m": self.h_m,
            "c": self.c,
            "force": self.force,
            "contact": self.contact,
            "stable": self.stable,
            "energy": self.energy,
        }


@dataclass(frozen=True)
class Piece:
    """A monotone piece of the equilibrium curve at fixed ``gamma``.

    ``p_lo < p_hi`` are branch parameters; ``h_lo, h_hi`` are ``H_inf`` there
    (``h_lo = inf`` for the small-drop end).  ``stable`` follows the fold parity.
    """

    branch: str
    p_lo: float
    p_hi: float
    h_lo: float
    h_hi: float
    stable: bool
    p_hi_open: bool  # the flooding end R_M = 1 is excluded


@dataclass(frozen=True)
class Fold:
    """A saddle-node fold: an extremum of ``H_inf`` along the curve at fixed ``gamma``."""

    gamma: float
    hinf: float
    r_m: float
    h_m: float
    c: float
    branch: str
    parameter: float
    kind: str  # "min" (lower fold) or "max" (upper fold)


@dataclass(frozen=True)
class Structure:
    gamma: float
    pieces: tuple[Piece, ...]
    folds: tuple[Fold, ...]
    flood_hinf: float  # H_inf where R_M reaches 1


def hinf_at(branch: str, p: float, gamma: float) -> float:
    if branch == BRANCH_NONCONTACT:
        return br.noncontact_state(p, gamma)[1]
    return br.contact_state(p, gamma)[3]


def _dhinf(branch, p, gamma):
    if branch == BRANCH_NONCONTACT:
        return br.noncontact_dhinf(p, gamma)
    return br.contact_dhinf(p, gamma)


def contact_flood_parameter(gamma: float) -> float:
    """``s = C / R_M`` at which the contacting branch reaches ``R_M = 1``.

    Solves ``log(a / b^2) = log(2 pi^2 Gamma)``; the left side increases monotonically from
    ``log 16`` at ``s = 0`` (safeguarded Newton with the exact derivative).
    """
    target = math.log(2.0 * br.PI2 * gamma)
    hi = 1.0 - 1e-12
    f_hi = br.contact_log_g(hi) - target
    if f_hi < 0.0:  # pragma: no cover - gamma beyond ~1e30
        raise ValueError("`gamma` is too large for the contacting branch to reach R_M = 1.")

    def dlog_g(s):  # with da/du = log u and db/du = (1 - u + log u) / 2, u = s^2
        u, a, b = br.contact_ab(s)
        lu = math.log(u)
        return 2.0 * s * (lu / a - (1.0 - u + lu) / b)

    return newton_bracketed(lambda s: br.contact_log_g(s) - target, dlog_g, 0.0, hi,
                            math.log(16.0) - target, f_hi, xtol=XTOL, rtol=RTOL)


def _branch_intervals(gamma):
    """Parameter intervals ``(branch, lo, hi, hi_is_flood)`` ordered by R_M."""
    r_on = br.onset_radius(gamma)
    if r_on >= 1.0:
        return [(BRANCH_NONCONTACT, 0.0, 1.0, True)]
    return [
        (BRANCH_NONCONTACT, 0.0, r_on, False),
        (BRANCH_CONTACT, 0.0, contact_flood_parameter(gamma), True),
    ]


def _fold_parameters(branch, lo, hi, gamma):
    """Exact zeros of ``dH_inf/dp`` on ``(lo, hi)``, and the derivative signs at both ends.

    The shape of ``dH_inf/dp`` is known (and checked against dense scans in the
    tests): on the non-contacting branch it is negative at small ``R_M`` and has
    a single interior maximum, so there are no folds, one (if it is positive at
    the onset end) or two (if its maximum is positive while both ends are
    negative, which happens only just above the cusp); on the contacting branch
    it has at most one zero, present when it is positive at ``s -> 0``.  Each
    fold is then bracketed and solved with Brent's method to machine precision.
    """
    if branch == BRANCH_NONCONTACT:
        a = hi * NC_SAMPLE_MIN
        d_lo, d_hi = br.noncontact_dhinf(a, gamma), br.noncontact_dhinf(hi, gamma)
        brackets = []
        if d_lo < 0.0 < d_hi:
            brackets = [(a, hi)]
        elif d_lo < 0.0 and d_hi < 0.0 and gamma > CUSP_GAMMA_BELOW:
            res = minimize_scalar(lambda r: -br.noncontact_dhinf(r, gamma), bounds=(a, hi), method="bounded",
                                  options={"xatol": 1e-14})
            if -res.fun > 0.0:
                brackets = [(a, float(res.x)), (float(res.x), hi)]
    else:
        a, b = lo + CONTACT_END_OFFSET * (hi - lo), hi - CONTACT_END_OFFSET * (hi - lo)
        d_lo, d_hi = br.contact_dhinf(a, gamma), br.contact_dhinf(b, gamma)
        brackets = [(a, b)] if d_lo * d_hi < 0.0 else []
    out = [brentq(lambda q: _dhinf(branch, q, gamma), x0, x1, xtol=FOLD_XTOL, rtol=RTOL) for x0, x1 in brackets]
    return out, math.copysign(1.0, d_lo), math.copysign(1.0, d_hi)


@lru_cache(maxsize=4096)
def structure(gamma: float) -> Structure:
    """Monotone pieces and folds of the equilibrium curve at fixed ``gamma`` (cached)."""
    pieces: list[Piece] = []
    folds: list[Fold] = []
    unstable = False
    prev_sign = -1.0  # H_inf decreases from +inf at the small-drop end
    for branch, lo, hi, hi_flood in _branch_intervals(gamma):
        fps, s_first, s_last = _fold_parameters(branch, lo, hi, gamma)
        if s_first != prev_sign and s_first != 0.0:
            # an extremum exactly at the junction of the two branches
            unstable = not unstable
            folds.append(_make_fold(gamma, branch, lo, "min" if prev_sign < 0 else "max"))
        edges = [lo, *fps, hi]
        sign = s_first  # sign of dH_inf/dp on the current piece; it flips at every fold
        for k in range(len(edges) - 1):
            a, b = edges[k], edges[k + 1]
            h_a = math.inf if (branch == BRANCH_NONCONTACT and a == 0.0) else hinf_at(branch, a, gamma)
            h_b = hinf_at(branch, b, gamma)
            pieces.append(Piece(branch, a, b, h_a, h_b, not unstable, hi_flood and k == len(edges) - 2))
            if k < len(edges) - 2:
                # the kind follows from the derivative's sign, not from comparing H_inf values,
                # which can tie to round-off when a fold sits next to the contact-onset junction
                folds.append(_make_fold(gamma, branch, b, "max" if sign > 0 else "min"))
                unstable = not unstable
                sign = -sign
        prev_sign = s_last if s_last != 0.0 else prev_sign
    flood = pieces[-1].h_hi
    return Structure(gamma, tuple(pieces), tuple(folds), flood)


def _make_fold(gamma, branch, p, kind):
    if branch == BRANCH_NONCONTACT:
        h_m, hinf = br.noncontact_state(p, gamma)
        return Fold(gamma, hinf, p, h_m, 0.0, branch, p, kind)
    r_m, h_m, c, hinf = br.contact_state(p, gamma)
    return Fold(gamma, hinf, r_m, h_m, c, branch, p, kind)


def make_equilibrium(branch: str, p: float, gamma: float, hinf: float, stable: bool) -> Equilibrium:
    """Build an :class:`Equilibrium` from a branch parameter (no solving)."""
    if branch == BRANCH_NONCONTACT:
        h_m, _ = br.noncontact_state(p, gamma)
        return Equilibrium(
            gamma, hinf, p, h_m, 0.0, False, br.force(p, h_m), stable, br.noncontact_energy(p, h_m, gamma), p
        )
    r_m, h_m, c, _ = br.contact_state(p, gamma)
    contact = c > 0.0
    energy = br.contact_energy(r_m, h_m, c, gamma) if contact else br.noncontact_energy(r_m, h_m, gamma)
    return Equilibrium(gamma, hinf, r_m, h_m, c, contact, br.force(r_m, h_m, c), stable, energy, p)


def _solve_piece(piece: Piece, gamma: float, hinf: float):
    lo_h, hi_h = piece.h_lo, piece.h_hi
    top, bottom = max(lo_h, hi_h), min(lo_h, hi_h)
    if not (bottom <= hinf <= top):
        return None
    if piece.p_hi_open and hinf == piece.h_hi:
        return None  # exactly flooded: R_M = 1 is not a solution
    a, b = piece.p_lo, piece.p_hi
    if math.isinf(lo_h):
        # small-drop end: H_inf(R_M) > H_M > 1/(pi R_M^2), so the root exceeds 1/sqrt(pi H_inf)
        a = min(0.5 / math.sqrt(math.pi * hinf), 0.5 * b)
    fa = hinf_at(piece.branch, a, gamma) - hinf
    fb = hinf_at(piece.branch, b, gamma) - hinf
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if fa * fb > 0.0:
        return None
    return newton_bracketed(lambda q: hinf_at(piece.branch, q, gamma) - hinf,
                            lambda q: _dhinf(piece.branch, q, gamma), a, b, fa, fb, xtol=XTOL, rtol=RTOL)


def equilibria(gamma, hinf) -> list[Equilibrium]:
    """All equilibria with ``R_M < 1`` at ``(gamma, hinf)``, sorted by ``R_M``.

    Parameters
    ----------
    gamma : float
        Deformability ``Gamma > 0`` (``eq:DimlessVars``).
    hinf : float
        Clamp height ``H_inf > 0``.

    Returns
    -------
    list of Equilibrium
        Empty when the drop floods the gap (see :func:`flooded`).  Non-contacting
        solutions satisfy ``eq:RmTrans``; contacting ones ``eq:ContactCondition``-
        ``eq:ContactVol``.  A solution exactly at the contact-onset point
        (``C = 0``, ``H(0) = 0``) is reported once, as non-contacting.
    """
    gamma = check_positive("gamma", gamma)
    hinf = check_positive("hinf", hinf)
    st = structure(gamma)
    out: list[Equilibrium] = []
    for piece in st.pieces:
        p = _solve_piece(piece, gamma, hinf)
        if p is None:
            continue
        if piece.branch == BRANCH_CONTACT and p == 0.0 and out and not out[-1].contact:
            continue  # the onset point was already found on the non-contacting side
        eq = make_equilibrium(piece.branch, p, gamma, hinf, piece.stable)
        if out and abs(eq.r_m - out[-1].r_m) <= 1e-13 and eq.contact == out[-1].contact:
            continue  # the same root found at the shared end of two adjacent pieces (a fold)
        out.append(eq)
    out.sort(key=lambda e: e.r_m)
    return out


def flooding_height(gamma) -> float:
    """Clamp height at which the equilibrium meniscus reaches ``R_M = 1`` (``eq:VolND``).

    Below it (and below every fold) no equilibrium with ``R_M < 1`` exists.
    """
    return structure(check_positive("gamma", gamma)).flood_hinf


def flooded(gamma, hinf) -> bool:
    """True when no equilibrium with ``R_M < 1`` exists: the drop floods the gap.

    This happens for ``H_inf <= flooding_height(gamma)`` (the drop would need to
    spread past the clamp at ``R = 1``); :func:`flood_reason` says it in words.
    """
    return not equilibria(gamma, hinf)


def flood_reason(gamma, hinf) -> str | None:
    """A sentence explaining why ``(gamma, hinf)`` floods, or None if it does not."""
    if not flooded(gamma, hinf):
        return None
    h = flooding_height(gamma)
    return (
        f"no equilibrium with R_M < 1: at Gamma = {gamma:g} the meniscus reaches the clamp "
        f"(R_M = 1) at H_inf = {h:.6g}, and H_inf = {hinf:g} is at or below it"
    )


def fold_points(gamma) -> list[Fold]:
    """The saddle-node folds at fixed ``gamma``, ordered by ``R_M`` (exact extrema of ``H_inf``)."""
    return list(structure(check_positive("gamma", gamma)).folds)


def fold_of(gamma, kind: str) -> Fold | None:
    """The lower (``kind="min"``) or upper (``"max"``) fold at ``gamma``; None below the cusp."""
    if kind not in ("min", "max"):
        raise ValueError(f"`kind` must be 'min' or 'max', got {kind!r}.")
    return next((f for f in fold_points(gamma) if f.kind == kind), None)


def rigid_force(hinf) -> float:
    """Rigid-plate adhesion force ``F = 2 / H_inf^2`` (``eq:RigidForce``)."""
    hinf = check_positive("hinf", hinf)
    return 2.0 / (hinf * hinf)
