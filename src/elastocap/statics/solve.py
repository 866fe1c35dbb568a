"""All equilibria at a point ``(Gamma, H_inf)`` (and adhesion ``W``), their folds and stability.

Method
------
The non-contacting and contacting branches (:mod:`.branches`) join at the
contact-onset point and together form one curve; on it ``H_inf`` is an explicit
function of the curve parameter, so the equilibria at a given ``H_inf`` are the
roots of a 1-D function.  The curve is split at its extrema in ``H_inf`` -- the
saddle-node folds, located to machine precision -- and where it floods
(``R_M = 1``) into monotone pieces (:mod:`.structure`); each piece contains at
most one root, found by Newton's method with the exact derivative inside its
bracket.  Nothing is missed near a fold because the folds themselves bound the
brackets.  The piece structure depends on ``(Gamma, W)`` only and is cached.

Stability follows Maddocks' fold-parity argument (see :mod:`.structure`): along
the curve, ordered from the small-drop end, the pieces are alternately stable and
unstable.  With three equilibria and ``W = 0`` the middle one is unstable.  The
linear-stability growth rate (appendix ``Ap:LinStab``) confirms the signs
independently; with adhesion a reduced-energy check does (tests).

Representable range
-------------------
Every equilibrium with ``R_M < 1`` is returned with its force, energy and shape
to near machine precision for ``Gamma`` in ``(0, GAMMA_MAX]`` and ``H_inf`` in
``[HINF_MIN, HINF_MAX]`` (:mod:`elastocap.params`); outside it the inputs are
refused with a ``ValueError`` naming the range (the rigid force ``2 / H_inf^2``
would leave the floating-point range, or the contact parameter ``C / R_M`` would
be closer to 1 than double precision resolves).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ..params import check_gamma, check_hinf
from ..physics import PAPER, Physics, physics_from
from . import branches as br
from ._roots import newton_fdf
from .compiled import compiled_active, membrane_rows, note_python_call
from .structure import (  # noqa: F401  (re-exported: the historical home of these names)
    BRANCH_CONTACT,
    BRANCH_NONCONTACT,
    COMPUTED,
    CONTACT_END_OFFSET,
    CUSP_GAMMA_BELOW,
    FOLD_XTOL,
    LOWER,
    RTOL,
    UPPER,
    XTOL,
    Fold,
    Piece,
    Structure,
    at_junction,
    contact_flood_parameter,
    dhinf_at,
    hinf_at,
    hinf_slope_at,
    make_fold,
    structure,
)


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
        Adhesive force: ``eq:AdhesForce`` plus, with adhesion, the contact-line pull
        ``2 pi C sqrt(2 W / Gamma)``.
    stable : bool
        Linear stability at fixed ``(gamma, hinf)`` (see module docstring).
    energy : float
        Dimensionless energy ``U`` of ``eq:QSEnergy``, with ``-pi W C^2`` when ``W > 0``.
    branch_parameter : float
        The curve parameter: ``R_M`` on the non-contacting branch, ``s = C / R_M`` on the
        sharp contacting one, ``log(s / (1 - s))`` on the adhesive contacting one (``W > 0``).
    physics : Physics
        The physics of the statics (:attr:`elastocap.physics.Physics.statics`: adhesion, bending,
        edge; the film does not enter the statics); :data:`~elastocap.physics.PAPER` for the paper.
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
    physics: Physics = PAPER

    @property
    def adhesion(self) -> float:
        """Dimensionless work of adhesion ``W = w / (gamma cos theta)`` (0: the paper's model)."""
        return self.physics.adhesion

    @property
    def branch(self) -> str:
        return BRANCH_CONTACT if self.contact else BRANCH_NONCONTACT

    @property
    def contact_slope(self) -> float:
        """``H'(C)``: ``sqrt(2 Gamma W)`` in contact (Young-Dupre), 0 otherwise."""
        return br.contact_slope(self.gamma, self.adhesion) if self.contact else 0.0

    @property
    def h_center(self) -> float:
        """Membrane height at ``R = 0``."""
        return float(self.profile(0.0))

    def profile(self, r):
        """Membrane height ``H`` at radii ``r`` (``0 <= r <= 1``); 0 on the contact disc."""
        arr = np.asarray(r, dtype=float)
        if np.any(~np.isfinite(arr)) or np.any(arr < 0.0) or np.any(arr > 1.0):
            raise ValueError("`r` must lie in [0, 1].")
        out = br.profile(
            arr, gamma=self.gamma, hinf=self.hinf, r_m=self.r_m, h_m=self.h_m, c=self.c, sigma=self.contact_slope
        )
        return float(out) if np.ndim(r) == 0 else out

    def slope(self, r):
        """``dH/dR`` at radii ``r`` (analytic)."""
        r = np.asarray(r, dtype=float)
        k = self.gamma / self.h_m
        c2 = self.c * self.c
        line = self.contact_slope * self.c
        with np.errstate(divide="ignore", invalid="ignore"):
            rr = np.where(r > 0, r, 1.0)
            wet = np.where(r <= self.c, 0.0, k * (r - c2 / rr) + line / rr)
            dry = (k * (self.r_m**2 - c2) + line) / rr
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
            "adhesion": self.adhesion,
        }


#: below this bracket end the root tolerance becomes relative (:func:`_solve_piece`)
SMALL_ROOT = 1e-2


def make_equilibrium(
    branch: str, p: float, gamma: float, hinf: float, stable: bool, physics: Physics = PAPER
) -> Equilibrium:
    """Build an :class:`Equilibrium` of the membrane from a branch parameter (no solving)."""
    adhesion = physics.adhesion
    if branch == BRANCH_NONCONTACT:
        h_m, _ = br.noncontact_state(p, gamma)
        return Equilibrium(
            gamma, hinf, p, h_m, 0.0, False, br.force(p, h_m), stable, br.noncontact_energy(p, h_m, gamma), p, physics
        )
    if adhesion == 0.0:
        r_m, h_m, c, _ = br.contact_state(p, gamma)
        contact = c > 0.0
        energy = br.contact_energy(r_m, h_m, c, gamma) if contact else br.noncontact_energy(r_m, h_m, gamma)
        return Equilibrium(gamma, hinf, r_m, h_m, c, contact, br.force(r_m, h_m, c), stable, energy, p, physics)
    sigma = br.contact_slope(gamma, adhesion)
    r_m, h_m, c, _, dry = br.adhesive_contact_state(p, gamma, sigma)
    contact = c > 0.0
    if contact:
        energy = br.adhesive_contact_energy(r_m, h_m, c, gamma, sigma)
        force = 2.0 * br.PI * dry / gamma  # = eq:AdhesForce + contact-line pull, without cancellation
    else:
        energy, force = br.noncontact_energy(r_m, h_m, gamma), br.force(r_m, h_m)
    return Equilibrium(gamma, hinf, r_m, h_m, c, contact, force, stable, energy, p, physics)


def _solve_piece(piece: Piece, gamma: float, hinf: float, sigma: float = 0.0):
    lo_h, hi_h = piece.h_lo, piece.h_hi
    top, bottom = max(lo_h, hi_h), min(lo_h, hi_h)
    if not (bottom <= hinf <= top):
        return None
    if (piece.p_hi_open and hinf == piece.h_hi) or (piece.p_lo_open and hinf == piece.h_lo):
        return None  # exactly flooded: R_M = 1 is not a solution
    a, b = piece.p_lo, piece.p_hi
    if math.isinf(lo_h):
        # small-drop end: H_inf(R_M) > H_M > 1/(pi R_M^2), so the root exceeds 1/sqrt(pi H_inf)
        a = min(0.5 / math.sqrt(math.pi * hinf), 0.5 * b)
        if a < SMALL_ROOT and 8.0 * a < b and hinf_at(piece.branch, 8.0 * a, gamma, sigma) < hinf:
            b = 8.0 * a  # H_inf ~ 1/(pi R_M^2) there: a bracket of one decade, not thirty
    fa = hinf_at(piece.branch, a, gamma, sigma) - hinf
    fb = hinf_at(piece.branch, b, gamma, sigma) - hinf
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if fa * fb > 0.0:
        return None
    # the absolute tolerance shrinks with the bracket for small drops (R_M ~ 1/sqrt(pi H_inf)),
    # where an absolute 1e-15 would be larger than the root itself
    xtol = XTOL * min(1.0, a / SMALL_ROOT) if a > 0.0 else XTOL
    branch = piece.branch

    def fdf(q):
        h, d = hinf_slope_at(branch, q, gamma, sigma)
        return h - hinf, d

    return newton_fdf(fdf, a, b, fa, fb, xtol=xtol, rtol=RTOL)


def statics_physics(physics=None, *, adhesion=None, bending=None, edge=None, poisson_ratio=None) -> Physics:
    """The :attr:`Physics.statics` of a public statics function's arguments (validated once).

    ``physics`` is a :class:`~elastocap.physics.Physics`; the keywords are its plain-number
    shorthands (``None``: not given).  The film does not enter the statics.  The common calls
    (nothing given, a float ``adhesion``, a ``physics`` alone) take a short path to the same
    object.
    """
    if bending is None and edge is None and poisson_ratio is None:
        if physics is None:
            if adhesion is None:
                return PAPER
            if type(adhesion) is float:
                return _adhesive_statics(adhesion)
        elif type(physics) is Physics and adhesion is None:
            return physics.statics
    return physics_from(physics, adhesion=adhesion, bending=bending, edge=edge, poisson_ratio=poisson_ratio).statics


@lru_cache(maxsize=256)
def _adhesive_statics(adhesion: float) -> Physics:
    """``Physics(adhesion=adhesion).statics`` (validated by the constructor; failures are not cached)."""
    return physics_from(None, adhesion=adhesion).statics


def curve(gamma: float, physics: Physics = PAPER):
    """The monotone pieces, folds and flooding of the equilibrium curve at fixed ``gamma`` (cached;
    no checks): the membrane's :func:`.structure.structure`, or with bending stiffness the sheet's
    :func:`.bending.structure.structure`.  Both have ``pieces`` (``branch, p_lo, p_hi, h_lo, h_hi,
    stable, p_lo_open, p_hi_open``), ``folds`` (``kind, hinf, corner, ...``) and ``flood_hinf``."""
    if physics.membrane:
        return structure(gamma, physics.adhesion)
    from .bending.structure import structure as sheet_structure

    return sheet_structure(gamma, physics.bending, physics.adhesion, physics.edge, physics.poisson_ratio)


def _equilibrium_of_row(row, gamma: float, hinf: float, physics: Physics) -> Equilibrium:
    """The :class:`Equilibrium` of a row of :func:`.compiled.membrane_rows` (the fields of
    :func:`make_equilibrium`, bit for bit)."""
    p, r_m, h_m, c, contact, force, stable, energy = row
    return Equilibrium(gamma, hinf, r_m, h_m, c, contact != 0.0, force, stable != 0.0, energy, p, physics)


def _sheet_equilibria():
    """:func:`.bending.solve.find_bending_equilibria` (imported at its first use)."""
    global _SHEET
    if _SHEET is None:
        from .bending.solve import find_bending_equilibria as _SHEET
    return _SHEET


_SHEET = None


def find_equilibria(gamma: float, hinf: float, physics: Physics = PAPER) -> list[Equilibrium]:
    """:func:`equilibria` for validated floats and a :class:`Physics` (no checks: the package's
    own callers, on hot paths)."""
    if physics.bending != 0.0:
        return _sheet_equilibria()(gamma, hinf, physics)
    adhesion = physics.adhesion
    sigma = br.contact_slope(gamma, adhesion)
    if compiled_active():
        rows = membrane_rows(gamma, hinf, adhesion, sigma)
        if rows is not None:
            return [_equilibrium_of_row(row, gamma, hinf, physics) for row in rows]
    computed = COMPUTED[0]
    st = structure(gamma, adhesion)
    # W > 0: the structure stays Python on both paths, only the roots are compiled
    note_python_call("fresh" if COMPUTED[0] != computed and adhesion == 0.0 else "cached")
    out: list[Equilibrium] = []
    for piece in st.pieces:
        p = _solve_piece(piece, gamma, hinf, sigma)
        if p is None:
            continue
        if piece.branch == BRANCH_CONTACT and at_junction(p, adhesion) and out and not out[-1].contact:
            continue  # the onset point was already found on the non-contacting side
        eq = make_equilibrium(piece.branch, p, gamma, hinf, piece.stable, physics)
        if out and abs(eq.r_m - out[-1].r_m) <= 1e-13 * eq.r_m and eq.contact == out[-1].contact:
            continue  # the same root found at the shared end of two adjacent pieces (a fold)
        out.append(eq)
    out.sort(key=lambda e: e.r_m)
    return out


def equilibria(gamma, hinf, adhesion=None, *, bending=None, edge=None, physics=None) -> list[Equilibrium]:
    """All equilibria with ``R_M < 1`` at ``(gamma, hinf)``, sorted by ``R_M``.

    Parameters
    ----------
    gamma : float
        Deformability ``Gamma > 0`` (``eq:DimlessVars``), at most ``GAMMA_MAX``.
    hinf : float
        Clamp height ``H_inf > 0``, within ``[HINF_MIN, HINF_MAX]``.
    adhesion, bending, edge : optional
        Shorthands for the fields of ``physics`` (``adhesion=0.1`` is
        ``physics=Physics(adhesion=0.1)``).  With solid-solid adhesion ``W > 0`` the membrane
        leaves the plate at the slope ``sqrt(2 Gamma W)`` and the contacting branch is that of
        :mod:`.branches`.  With bending stiffness ``beta > 0`` the equilibria are those of the
        sheet (:mod:`.bending`, ``docs/bending.md``: :class:`~.bending.BendingEquilibrium`).
    physics : Physics, optional
        The physics beyond ``(Gamma, H_inf)`` (:class:`elastocap.physics.Physics`); the film does
        not enter the statics.  Default: the paper's membrane.

    Returns
    -------
    list of Equilibrium
        Empty when the drop floods the gap (see :func:`flooded`).  Non-contacting
        solutions satisfy ``eq:RmTrans``; contacting ones ``eq:ContactCondition``-
        ``eq:ContactVol`` (generalised for ``W > 0``).  A solution exactly at the
        contact-onset point (``C = 0``, ``H(0) = 0``) is reported once, as non-contacting.

    Raises
    ------
    ValueError
        If an input is not a finite positive number, or lies outside the representable
        range (the message names it).
    """
    ph = statics_physics(physics, adhesion=adhesion, bending=bending, edge=edge)
    return find_equilibria(check_gamma(gamma), check_hinf(hinf), ph)


def flooding_height(gamma, adhesion=None, *, physics=None) -> float:
    """Clamp height at which the last branch of the curve floods (its meniscus reaches ``R_M = 1``).

    Lowering the clamp along the stable branch of largest contact ends here
    (``eq:VolND``); for ``W = 0`` no equilibrium with ``R_M < 1`` exists below it.  With
    adhesion a contacting island may flood at other heights too (:mod:`.structure`):
    :func:`flooded` answers for one point.
    """
    ph = statics_physics(physics, adhesion=adhesion)
    return curve(check_gamma(gamma), ph).flood_hinf


def flooded(gamma, hinf, adhesion=None, *, physics=None) -> bool:
    """True when no equilibrium with ``R_M < 1`` exists: the drop floods the gap.

    For ``W = 0`` this happens for ``H_inf <= flooding_height(gamma)`` (the drop would
    need to spread past the clamp at ``R = 1``); :func:`flood_reason` says it in words.
    """
    return not equilibria(gamma, hinf, adhesion, physics=physics)


def flood_reason(gamma, hinf, adhesion=None, *, physics=None) -> str | None:
    """A sentence explaining why ``(gamma, hinf)`` floods, or None if it does not."""
    ph = statics_physics(physics, adhesion=adhesion)
    gamma, hinf = check_gamma(gamma), check_hinf(hinf)
    if find_equilibria(gamma, hinf, ph):
        return None
    h = curve(gamma, ph).flood_hinf
    where = (
        f"Gamma = {gamma:g}"
        + (f", W = {ph.adhesion:g}" if ph.adhesion else "")
        + (f", beta = {ph.bending:g}" if ph.bending else "")
    )
    if hinf <= h:
        return (
            f"no equilibrium with R_M < 1: at {where} the meniscus reaches the clamp "
            f"(R_M = 1) at H_inf = {h:.6g}, and H_inf = {hinf:g} is at or below it"
        )
    return (
        f"no equilibrium with R_M < 1: at {where} every equilibrium branch that reaches "
        f"H_inf = {hinf:g} has already flooded (R_M = 1)"
    )


def fold_points(gamma, adhesion=None, *, physics=None) -> list[Fold]:
    """The saddle-node folds at fixed ``gamma``, in order along the curve (exact extrema of ``H_inf``)."""
    ph = statics_physics(physics, adhesion=adhesion)
    return list(curve(check_gamma(gamma), ph).folds)


#: spellings of fold kinds of version 0.1, still accepted by :func:`fold_of`
_OLD_KIND = {"min": LOWER, "max": UPPER}


def fold_of(gamma, kind: str, adhesion=None, *, physics=None) -> Fold | None:
    """The fold of ``kind`` that bounds the stable states reached by moving the clamp, or None.

    ``kind="lower"``: the first lower fold along the curve, where lowering the clamp ends the
    non-contacting (small-drop) state.  ``kind="upper"``: the last upper fold, where raising
    the clamp ends the stable state of largest contact.  For ``W = 0`` these are the two
    folds of the bistable band (None below the cusp).  The version-0.1 spellings ``"min"``
    and ``"max"`` still work, with a ``DeprecationWarning``.
    """
    if kind in _OLD_KIND:
        warnings.warn(f"fold kind {kind!r} is deprecated; use {_OLD_KIND[kind]!r}", DeprecationWarning, stacklevel=2)
        kind = _OLD_KIND[kind]
    if kind not in (LOWER, UPPER):
        raise ValueError(f"`kind` must be 'lower' or 'upper', got {kind!r}.")
    return find_fold(check_gamma(gamma), kind, statics_physics(physics, adhesion=adhesion))


def find_fold(gamma: float, kind: str, physics: Physics = PAPER) -> Fold | None:
    """:func:`fold_of` for a validated float ``gamma`` and kind, and a :class:`Physics` (no checks)."""
    folds = [f for f in curve(gamma, physics).folds if f.kind == kind]
    if not folds:
        return None
    return folds[0] if kind == LOWER else folds[-1]


def rigid_force(hinf) -> float:
    """Rigid-plate adhesion force ``F = 2 / H_inf^2`` (``eq:RigidForce``)."""
    hinf = check_hinf(hinf)
    return 2.0 / (hinf * hinf)
