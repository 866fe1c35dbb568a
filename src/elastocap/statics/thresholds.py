"""The quantities a user asks for first: where contact starts, floods and is lost, and the capacity.

* :func:`contact_onset_height` -- the clamp height at which the non-contacting membrane
  first touches the plate (``H(0) = 0``, ``R_M^6 = 8 / (pi^2 Gamma)``);
* :func:`~elastocap.statics.flooding_height` -- where the last branch floods (``R_M = 1``);
* :func:`contact_loss_gamma` -- the deformability below which the stable contacting state
  at fixed ``H_inf`` is lost as the tension is raised (the peeling threshold);
* :func:`adhesive_capacity` -- the largest force over all stable equilibria at fixed
  ``Gamma``, over ``H_inf``.

All take the adhesion ``W`` (default 0, the paper's model).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..params import GAMMA_MAX, check_gamma, check_hinf
from . import branches as br
from .solve import Equilibrium, curve, make_equilibrium, statics_physics
from .structure import BRANCH_CONTACT, at_junction, hinf_at, piece_parameters, structure

__all__ = [
    "contact_onset_height",
    "contact_loss_gamma",
    "ContactLoss",
    "adhesive_capacity",
    "AdhesiveCapacity",
    "flooding_gamma",
]

#: geometric Gamma grid per decade used to bracket changes of the piece structure
GAMMA_SCAN_PER_DECADE = 24
#: relative precision of thresholds in Gamma (bisection)
GAMMA_RTOL = 1e-13
#: samples per stable piece when locating the largest force
CAPACITY_SAMPLES = 257


def contact_onset_height(gamma, adhesion=None, *, physics=None) -> float | None:
    """Clamp height ``H_inf`` at which the non-contacting equilibrium touches the plate, ``H(0) = 0``.

    It is ``H_inf(R_on)`` on the non-contacting branch with ``R_on^6 = 8 / (pi^2 Gamma)``
    (:func:`~elastocap.statics.onset_curve`), independent of the adhesion (the
    non-contacting branch does not feel it); what happens below it does depend on ``W``
    (:mod:`.structure`: continuous growth of contact, or a corner fold).  None for
    ``Gamma <= 8 / pi^2``, where the drop floods (``R_M = 1``) before the membrane touches.
    """
    gamma = check_gamma(gamma)
    ph = statics_physics(physics, adhesion=adhesion)  # the onset does not depend on the adhesion
    if not ph.membrane:
        return curve(gamma, ph).onset_hinf
    r_on = br.onset_radius(gamma)
    if r_on >= 1.0:
        return None
    return float(br.noncontact_state(r_on, gamma)[1])


@dataclass(frozen=True)
class ContactLoss:
    """Where contact is lost when ``Gamma`` is lowered at fixed ``H_inf``.

    ``kind`` is "fold" (the contacting state ends at an upper fold -- possibly the adhesive
    onset corner -- and snaps off) or "onset" (the contact disc shrinks continuously to
    ``C = 0``).
    """

    gamma: float
    hinf: float
    kind: str
    adhesion: float = 0.0

    def as_dict(self) -> dict:
        return {"gamma": self.gamma, "hinf": self.hinf, "kind": self.kind, "adhesion": self.adhesion}


def _largest_contact_piece(gamma, hinf, physics):
    """The last piece at ``gamma`` if it is a stable contacting one holding ``hinf``, else None."""
    last = curve(gamma, physics).pieces[-1]
    if last.branch != BRANCH_CONTACT or not last.stable:
        return None
    lo, hi = min(last.h_lo, last.h_hi), max(last.h_lo, last.h_hi)
    return last if lo < hinf < hi else None


def flooding_gamma(hinf, adhesion=None, *, physics=None) -> float:
    """The ``Gamma`` at which ``flooding_height(Gamma) = hinf`` (above it the last branch floods).

    ``flooding_height`` rises with ``Gamma`` (like ``Gamma^(1/4)`` at large ``Gamma``); bisection
    on ``log Gamma``.  Raises ``ValueError`` if ``hinf`` is below the rigid flooding height
    ``1 / pi`` (no ``Gamma`` keeps the drop inside) or above the height reached at ``GAMMA_MAX``.
    """
    hinf, ph = check_hinf(hinf), statics_physics(physics, adhesion=adhesion)

    def excess(lg):
        return curve(math.exp(lg), ph).flood_hinf - hinf

    lo, hi = math.log(1e-12), math.log(GAMMA_MAX)
    if excess(lo) > 0.0:
        raise ValueError(f"`hinf` = {hinf:g} floods at every Gamma (the drop spreads to the clamp, R_M = 1).")
    if excess(hi) < 0.0:
        raise ValueError(f"`hinf` = {hinf:g} does not flood up to Gamma = {GAMMA_MAX:g} (the representable range).")
    while hi - lo > GAMMA_RTOL:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if excess(mid) < 0.0 else (lo, mid)
    return math.exp(lo)


def contact_loss_gamma(hinf, adhesion=None, *, gamma_start=None, physics=None) -> ContactLoss:
    """The deformability below which the stable contacting state at fixed ``hinf`` is lost (peeling).

    Starting from the stable state of largest contact at ``gamma_start`` (default: just below
    :func:`flooding_gamma`, the most deformable state that does not flood), ``Gamma`` is lowered
    (the tension raised) at fixed ``H_inf`` until that state ceases to exist: at an upper fold
    (``kind="fold"``, a snap off contact) or where its contact disc shrinks to ``C = 0``
    (``kind="onset"``).  The followed state is the one on the last piece of the curve
    (:mod:`.structure`); changes of the piece structure are bracketed on a geometric grid of
    ``GAMMA_SCAN_PER_DECADE`` values per decade and located by bisection to ``GAMMA_RTOL``.

    Raises
    ------
    ValueError
        If there is no stable contacting state at the start.
    """
    hinf, ph = check_hinf(hinf), statics_physics(physics, adhesion=adhesion)
    adhesion = ph.adhesion
    if gamma_start is None:
        g0 = flooding_gamma(hinf, physics=ph) * (1.0 - 1e-9)
    else:
        g0 = check_gamma(gamma_start)
    if _largest_contact_piece(g0, hinf, ph) is None:
        raise ValueError(
            f"no stable contacting equilibrium at gamma = {g0:g}, hinf = {hinf:g}"
            + (f", adhesion = {adhesion:g}" if adhesion else "")
            + ": nothing to lose."
        )
    n = max(2, int(math.ceil(GAMMA_SCAN_PER_DECADE * (math.log10(g0) + 12.0))))
    grid = np.geomspace(g0, 1e-12, n)
    ok, bad = g0, None
    for g in grid[1:]:
        if _largest_contact_piece(float(g), hinf, ph) is None:
            bad = float(g)
            break
        ok = float(g)
    if bad is None:  # pragma: no cover - contact down to Gamma = 1e-12 is not physical
        raise ValueError(f"contact at hinf = {hinf:g} persists down to Gamma = 1e-12.")
    lo, hi = math.log(bad), math.log(ok)
    while hi - lo > GAMMA_RTOL:
        mid = 0.5 * (lo + hi)
        if _largest_contact_piece(math.exp(mid), hinf, ph) is None:
            lo = mid
        else:
            hi = mid
    g_loss = math.exp(hi)
    st = curve(g_loss, ph)
    last = st.pieces[-1]
    # the onset junction: C = 0 at the piece's start (theta = 0 on the sheet's contacting branch)
    starts_at_onset = at_junction(last.p_lo, adhesion) if ph.membrane else last.p_lo <= 0.0
    kind = "onset" if starts_at_onset and not any(f.corner for f in st.folds) else "fold"
    return ContactLoss(g_loss, hinf, kind, adhesion)


@dataclass(frozen=True)
class AdhesiveCapacity:
    """The largest static adhesive force at fixed ``Gamma`` (over ``H_inf``, stable states only).

    Attributes
    ----------
    gamma, adhesion, force, hinf : float
        ``force`` is the supremum and ``hinf`` where it is reached.
    attained : bool
        False when the supremum is the flooding limit ``R_M -> 1`` (not itself an
        equilibrium): every stable state has a smaller force, and states come arbitrarily
        close to it.
    where : str
        "flood" (the limit ``R_M -> 1``), "fold" (the end of a stable piece at a fold) or
        "interior" (a maximum of ``F`` inside a stable piece).
    r_m, h_m, c : float
        The state there (at ``R_M = 1`` for the flooding limit).
    """

    gamma: float
    adhesion: float
    force: float
    hinf: float
    attained: bool
    where: str
    r_m: float
    h_m: float
    c: float

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def adhesive_capacity(gamma, adhesion=None, *, physics=None) -> AdhesiveCapacity:
    """The maximal static adhesive capacity at ``gamma``: ``sup F`` over stable equilibria and ``H_inf``.

    Each stable piece of the curve (:mod:`.structure`) is sampled at
    ``CAPACITY_SAMPLES`` parameter values (its ends included); an interior maximum is
    refined by golden section on the exact closed-form force.  The rigid plate gives
    ``2 / H_inf^2`` up to the flooding limit ``H_inf = 1/pi``, i.e. ``2 pi^2``.
    """
    ph = statics_physics(physics, adhesion=adhesion)
    gamma, adhesion = check_gamma(gamma), ph.adhesion
    if not ph.membrane:
        from .bending import bending_adhesive_capacity

        return bending_adhesive_capacity(
            gamma, bending=ph.bending, adhesion=adhesion, edge=ph.edge, poisson_ratio=ph.poisson_ratio
        )
    st = structure(gamma, adhesion)
    best = None
    for piece in st.pieces:
        if not piece.stable:
            continue
        lo = piece.p_lo
        if math.isinf(piece.h_lo):  # small drops: F -> 0, nothing to find near R_M = 0
            lo = 0.01 * piece.p_hi
        ps = piece_parameters(piece.branch, lo, piece.p_hi, CAPACITY_SAMPLES, adhesion)
        fs = np.array([_state(piece.branch, float(p), gamma, ph).force for p in ps])
        k = int(np.argmax(fs))
        if 0 < k < len(ps) - 1:
            p_best = _golden_max(lambda p, b=piece.branch: _state(b, p, gamma, ph).force, ps[k - 1], ps[k + 1])
            where = "interior"
        elif k == len(ps) - 1:
            p_best, where = float(ps[-1]), ("flood" if piece.p_hi_open else "fold")
        else:
            p_best, where = float(ps[0]), ("flood" if piece.p_lo_open else "fold")
        e = _state(piece.branch, p_best, gamma, ph)
        if best is None or e.force > best[0].force:
            best = (e, where)
    e, where = best
    return AdhesiveCapacity(
        gamma, adhesion, float(e.force), float(e.hinf), where != "flood", where, float(e.r_m), float(e.h_m), float(e.c)
    )


def _state(branch, p, gamma, physics) -> Equilibrium:
    """The (possibly flooded, ``R_M = 1``) state at branch parameter ``p``, with its ``H_inf``."""
    sigma = br.contact_slope(gamma, physics.adhesion)
    return make_equilibrium(branch, p, gamma, hinf_at(branch, p, gamma, sigma), True, physics)


def _golden_max(f, a, b, iters=80):
    r = 0.5 * (math.sqrt(5.0) - 1.0)
    c, d = b - r * (b - a), a + r * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(iters):
        if fc > fd:
            b, d, fd = d, c, fc
            c = b - r * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + r * (b - a)
            fd = f(d)
    return c if fc > fd else d
