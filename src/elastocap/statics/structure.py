"""The equilibrium curve at fixed ``(Gamma, W)``: its monotone pieces, its folds and their stability.

The non-contacting branch (parameter ``R_M``) and the contacting branch (parameter
``s = C / R_M``) of :mod:`.branches` join at the contact-onset point ``H(0) = 0``
(``R_M = R_on``, ``R_on^6 = 8 / (pi^2 Gamma)``, ``s = 0``) and together form one curve,
from the vanishing drop (``R_M -> 0``, ``H_inf -> infinity``) to ``s -> 1``.  Along it
``H_inf`` is an explicit function of the curve parameter; the curve is cut at its
extrema in ``H_inf`` (the saddle-node folds) and where it leaves the physical
region ``R_M < 1`` (flooding).  Each resulting *piece* is monotone in ``H_inf`` and
holds at most one equilibrium at any ``H_inf``.

Vocabulary of folds
-------------------
A fold is a local extremum of ``H_inf`` along the curve at fixed ``Gamma``.  It is a
**lower** fold where ``H_inf`` has a local minimum (the states on either side exist only
above it: *lowering* the clamp through it ends them) and an **upper** fold at a local
maximum (*raising* the clamp through it ends them).  These names are used everywhere in
the package (``Fold.kind``, :func:`~elastocap.statics.fold_of`,
:func:`~elastocap.statics.fold_curves`, detachment snaps): they say both where the fold
sits (at ``W = 0`` the lower fold has the smaller ``H_inf`` of the two) and which motion
of the clamp reaches it.  "min"/"max", the spellings of version 0.1, are accepted by
:func:`~elastocap.statics.fold_of` with a ``DeprecationWarning``.

Stability (Maddocks' theorem)
-----------------------------
Equilibria are critical points of the energy ``U`` of ``eq:QSEnergy`` (with ``-pi W C^2``
when ``W > 0``) at fixed volume and clamp height, and ``dU/dH_inf = F`` along every branch
(virtual work).  In this distinguished diagram (Maddocks 1987) the number of unstable
modes changes by exactly one at each fold and nowhere else on a smooth stretch; the
small-drop end is the stable near-rigid bridge (no unstable mode).  Which way it changes
follows from the energy: near a fold the state of lower energy is the more stable one, and
since ``dU/dH_inf = F`` on both branches, ``U_after - U_before = -int (F_after - F_before)
dH_inf`` from the fold -- at an upper fold the branch of larger force is the more stable,
at a lower fold the branch of smaller force; at a smooth fold this is the sign of ``dF/dp``
there (:func:`_mode_change`).  Without adhesion ``dF/dp > 0`` at both folds and the count
alternates 0, 1, 0 along the curve (stable, unstable, stable; the sharp code uses this
parity directly).  With adhesion it need not: after an upper corner (below) it runs
0, 1, 2, 1, 0.  A state is stable when its count is zero.  The tests check the count
against the Morse index of an independently computed reduced energy.

The contact-onset junction (sharp contact, ``W = 0``)
----------------------------------------------------
Both branches have ``H_inf`` smooth through the junction to leading order (the contacting
branch departs like ``s^2 log s``), so the junction is not a fold unless ``dH_inf`` changes
sign there (handled, but it does not occur generically).

The contact-onset junction with adhesion (``W > 0``)
---------------------------------------------------
The contact line now pulls with the slope ``sigma = sqrt(2 Gamma W)``, and the contacting
branch leaves the onset point like ``s log s`` (:func:`.branches.adhesive_contact_dhinf`):

    H_inf(s) = H_on + sigma R_on (1 + 2 log R_on) (-s log s) + O(s),

(``H_M`` is unchanged at this order and ``R_M`` falls like ``-sigma R_on e / sqrt(2 Gamma)``),
while the non-contacting branch arrives with a finite slope.  The junction is therefore a
corner of the curve, and which kind depends only on the sign of ``1 + 2 log R_on``, i.e. on
``Gamma`` against ``Gamma_corner = 8 e^3 / pi^2 = 16.2807...``, for every ``W > 0``:

* ``Gamma < Gamma_corner``: ``H_inf`` rises on leaving the onset point, the junction is a
  **lower corner fold**: on lowering the clamp the non-contacting state touches down at
  ``H_on`` and has no continuation; it snaps to a contacting state of finite contact
  radius.  A contacting state of small ``C`` also exists *above* ``H_on``: it is the
  unstable one, between the touching non-contacting state and the large contact.  Below
  the sharp model's cusp (7.976) this bistability does not exist without adhesion.
* ``Gamma > Gamma_corner``: ``H_inf`` falls on leaving the onset point.  If the
  non-contacting branch arrives decreasing (no lower fold before onset) the junction is
  monotone and contact grows continuously from ``C = 0``; if it arrives increasing (after
  its lower fold, on the unstable stretch) the junction is an **upper corner fold**: a
  small-contact piece with *two* unstable modes follows it, then a lower fold (one mode)
  and an upper fold, after which the large contact is stable.  Up to five equilibria
  coexist, two of them stable, e.g. ``Gamma = 100, W = 0.01, H_inf = 8.25``.

Folds at corners are reported with ``Fold.corner = True``; there ``dH_inf/dp`` changes sign
through infinity instead of vanishing.  Further, ``R_M`` now first *decreases* along the
contacting branch, so for ``Gamma`` below ``8 / pi^2`` (where the onset radius exceeds 1 and
the sharp model has no contact at all) a physical island of contacting states with
``R_M < 1`` can exist, bounded by flooding at both ends; its pieces keep the stability
labels of the continued curve (a state's stability can change only at a fold, and these
labels are continuous in ``Gamma`` from the range where the whole curve is physical).

Method
------
For ``W = 0`` the fold structure is known (at most two folds on the non-contacting branch,
one on the contacting branch, found from the sign of the exact derivative at the ends and,
just above the cusp, one bounded maximisation).  For ``W > 0`` the contacting branch is
parametrised by the logit ``q = log(s / (1 - s))`` (full relative precision at both ends) and
sampled on a fixed grid in ``q`` (:data:`ADHESIVE_GRID`, vectorised), every sign
change of ``dH_inf/ds`` and of ``pi Q(s) - 1`` (flooding) is bracketed, and pairs of zeros
that might hide between two samples are caught by refining every sampled local extremum
whose parabola through the three samples comes near zero.  Brent's method then locates
each zero to round-off.  Two folds closer in ``H_inf`` than forces can be compared at (a pair
just after its birth, next to ``Gamma_corner``) change the mode count by opposite amounts
(:func:`_mode_changes`).  The piece structure depends on ``(Gamma, W)`` only and is cached.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from . import branches as br
from ._roots import brent as brentq
from ._roots import fminbound

#: contacting-branch end points are taken this fraction inside (s = 0 is singular), W = 0
CONTACT_END_OFFSET = 1e-9
#: smallest R_M / R_end sampled on the non-contacting branch (folds lie near 0.5)
NC_SAMPLE_MIN = 0.02
#: folds are located to this absolute tolerance in the curve parameter (R_M or s) at W = 0;
#: the fold H_inf is then exact to ~1e-24 (it is an extremum)
FOLD_XTOL = 1e-12
#: root tolerances
XTOL = 1e-15
RTOL = 4.0 * np.finfo(float).eps

#: a lower bound of the cusp deformability (7.97603...; see regime.cusp): below
#: it the sharp equilibrium curve is monotone and has no folds
CUSP_GAMMA_BELOW = 7.97
#: the corner of the adhesive junction changes kind here: 1 + 2 log R_on = 0 (module docstring)
GAMMA_CORNER = 8.0 * math.exp(3.0) / br.PI2

#: where the forces of two stretches meeting at a fold are compared, as a fraction of the
#: shorter stretch's H_inf span (:func:`_mode_change`)
MODE_PROBE = 1e-3
#: stretches shorter in H_inf than this (relative) are too short for that comparison: the forces
#: at the probe height differ by round-off (:func:`_mode_changes`)
RESOLVED_SPAN = 1e-9
#: adhesive contacting branch: grid of the curve parameter q = log(s / (1 - s)), from
#: s = 1e-12 to 1 - s = 1e-14.  Zeros of dH_inf/ds below s = 1e-12 are not resolved: the H_inf
#: they would separate differ by less than ~1e-11 sigma from the onset height
#: (H_inf - H_on ~ sigma s log s).
ADHESIVE_GRID = np.linspace(math.log(1e-12), -math.log(1e-14), 141)
_GRID_TERMS = br.adhesive_terms(ADHESIVE_GRID)  # the q-only part, computed once
#: the onset junction on the adhesive branch (s = 0)
Q_JUNCTION = br.ADHESIVE_Q_MIN

BRANCH_NONCONTACT = "non-contact"
BRANCH_CONTACT = "contact"
LOWER = "lower"
UPPER = "upper"


@dataclass(frozen=True)
class Piece:
    """A monotone piece of the equilibrium curve at fixed ``(gamma, adhesion)``.

    ``p_lo < p_hi`` are curve parameters (``R_M`` without contact; ``s = C/R_M`` on the sharp
    contacting branch, its logit ``log(s / (1 - s))`` on the adhesive one); ``h_lo, h_hi`` are ``H_inf`` there
    (``h_lo = inf`` for the small-drop end).  ``stable`` follows the fold parity.
    ``p_lo_open`` / ``p_hi_open`` mark ends where ``R_M = 1`` (flooding, excluded).
    """

    branch: str
    p_lo: float
    p_hi: float
    h_lo: float
    h_hi: float
    stable: bool
    p_hi_open: bool
    p_lo_open: bool = False


@dataclass(frozen=True)
class Fold:
    """A saddle-node fold: a local extremum of ``H_inf`` along the curve at fixed ``gamma``.

    ``kind`` is ``"lower"`` (a local minimum of ``H_inf``: lowering the clamp through it ends
    the states there) or ``"upper"`` (a maximum: raising the clamp ends them).  ``corner`` is
    True for the adhesive contact-onset corner (module docstring), where ``C = 0``.
    ``parameter`` is the curve parameter (see :class:`Piece`).
    """

    gamma: float
    hinf: float
    r_m: float
    h_m: float
    c: float
    branch: str
    parameter: float
    kind: str
    adhesion: float = 0.0
    corner: bool = False


@dataclass(frozen=True)
class Structure:
    """Pieces and folds at fixed ``(gamma, adhesion)``; ``flood_hinf`` is where the last piece floods."""

    gamma: float
    pieces: tuple[Piece, ...]
    folds: tuple[Fold, ...]
    flood_hinf: float
    adhesion: float = 0.0


# ---------------------------------------------------------------------------
# branch evaluation with the contact slope sigma
# ---------------------------------------------------------------------------
def hinf_at(branch: str, p: float, gamma: float, sigma: float = 0.0) -> float:
    """``H_inf`` at branch parameter ``p``."""
    if branch == BRANCH_NONCONTACT:
        return br.noncontact_state(p, gamma)[1]
    if sigma == 0.0:
        return br.contact_state(p, gamma)[3]
    return br.adhesive_contact_state(p, gamma, sigma)[3]


def dhinf_at(branch: str, p: float, gamma: float, sigma: float = 0.0) -> float:
    """Exact ``dH_inf/dp`` at branch parameter ``p``."""
    if branch == BRANCH_NONCONTACT:
        return br.noncontact_dhinf(p, gamma)
    if sigma == 0.0:
        return br.contact_dhinf(p, gamma)
    return br.adhesive_contact_dhinf(p, gamma, sigma)


def hinf_slope_at(branch: str, p: float, gamma: float, sigma: float = 0.0) -> tuple[float, float]:
    """``(H_inf, dH_inf/dp)`` at a float branch parameter ``p``, from one evaluation (the values of
    :func:`hinf_at` and :func:`dhinf_at`, bit for bit)."""
    if branch == BRANCH_NONCONTACT:
        return br.noncontact_hinf_slope(p, gamma)
    if sigma == 0.0:
        return br.contact_hinf_slope(p, gamma)
    return br.adhesive_hinf_slope(p, gamma, sigma)


def contact_flood_parameter(gamma: float) -> float:
    """``s = C / R_M`` at which the sharp contacting branch reaches ``R_M = 1``.

    Solves ``log(a / b^2) = log(2 pi^2 Gamma)``; the left side increases monotonically from
    ``log 16`` at ``s = 0`` (safeguarded Newton with the exact derivative).
    """
    from ._roots import newton_fdf

    target = math.log(2.0 * br.PI2 * gamma)
    hi = 1.0 - 1e-12
    f_hi = br.contact_log_g(hi) - target
    if f_hi < 0.0:  # pragma: no cover - gamma beyond the representable range (params.GAMMA_MAX)
        raise ValueError("`gamma` is too large for the contacting branch to reach R_M = 1.")

    def fdf(s):  # log(a / b^2) - target and its slope (da/du = log u, db/du = (1 - u + log u) / 2, u = s^2)
        u, a, b = br._ab_scalar(s)
        lu = math.log(u)
        return math.log(a) - 2.0 * math.log(b) - target, 2.0 * s * (lu / a - (1.0 - u + lu) / b)

    return newton_fdf(fdf, 0.0, hi, math.log(16.0) - target, f_hi, xtol=XTOL, rtol=RTOL)


# ---------------------------------------------------------------------------
# zeros of sampled functions, pairs between samples included
# ---------------------------------------------------------------------------
def _golden_extremum(f, a, b, sign, iters=40):
    """Extremum of ``sign * f`` (a minimum) on ``[a, b]`` by golden-section search."""
    r = 0.5 * (math.sqrt(5.0) - 1.0)
    c, d = b - r * (b - a), a + r * (b - a)
    fc, fd = sign * f(c), sign * f(d)
    for _ in range(iters):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - r * (b - a)
            fc = sign * f(c)
        else:
            a, c, fc = c, d, fd
            d = a + r * (b - a)
            fd = sign * f(d)
    return (c, fc * sign) if fc < fd else (d, fd * sign)


def sampled_zeros(f, x, v, *, xtol=XTOL, rtol=RTOL):
    """All zeros of the smooth scalar function ``f`` sampled as ``v = f(x)`` on the grid ``x``.

    Sign changes are bracketed; at every interior sampled local minimum of ``|f|`` the
    parabola through the three samples is checked, and if it comes within half the middle
    value of zero (or crosses it) the extremum is refined by golden section: a hidden
    pair of zeros is then bracketed on either side of it.  Zeros are located by Brent's
    method to ``xtol + rtol |x|`` (in the logit ``q`` an absolute ``xtol`` is a relative
    tolerance on both ``s`` and ``1 - s``).  Returns a sorted list.
    """
    x = np.asarray(x, dtype=float)
    v = np.asarray(v, dtype=float)
    brackets = [(float(x[i]), float(x[i + 1])) for i in np.flatnonzero(v[:-1] * v[1:] < 0.0)]
    brackets += [(float(x[i]), float(x[i])) for i in np.flatnonzero(v == 0.0)]
    a, b, c = v[:-2], v[1:-1], v[2:]
    cand = np.flatnonzero((a * b > 0.0) & (b * c > 0.0) & (np.abs(b) <= np.abs(a)) & (np.abs(b) <= np.abs(c)))
    for j in cand:
        i = j + 1
        x0, x1, x2 = x[i - 1], x[i], x[i + 1]
        va, vb, vc = v[i - 1], v[i], v[i + 1]
        # parabola through the three samples: its extremum value
        d01, d12 = (vb - va) / (x1 - x0), (vc - vb) / (x2 - x1)
        curv = (d12 - d01) / (x2 - x0)
        if curv == 0.0:
            continue
        slope1 = d01 + curv * (x1 - x0)  # derivative of the parabola at x1
        ve = vb - slope1 * slope1 / (4.0 * curv)
        if ve * vb > 0.0 and abs(ve) > 0.5 * abs(vb):
            continue
        xm, vm = _golden_extremum(f, float(x0), float(x2), 1.0 if vb > 0.0 else -1.0)
        if vm * vb < 0.0:
            brackets += [(float(x0), xm), (xm, float(x2))]
    out = []
    for lo, hi in brackets:
        if lo == hi:
            out.append(lo)
        else:
            out.append(float(brentq(f, lo, hi, xtol=xtol, rtol=rtol)))
    return sorted(set(out))


# ---------------------------------------------------------------------------
# the sharp structure (W = 0)
# ---------------------------------------------------------------------------
def _sharp_intervals(gamma):
    """Parameter intervals ``(branch, lo, hi, hi_is_flood)`` ordered by R_M."""
    r_on = br.onset_radius(gamma)
    if r_on >= 1.0:
        return [(BRANCH_NONCONTACT, 0.0, 1.0, True)]
    return [
        (BRANCH_NONCONTACT, 0.0, r_on, False),
        (BRANCH_CONTACT, 0.0, contact_flood_parameter(gamma), True),
    ]


def _noncontact_folds(hi, gamma):
    """Zeros of ``dH_inf/dR_M`` on ``(0, hi)`` and the derivative signs at both ends.

    The shape of ``dH_inf/dR_M`` is known (and checked against dense scans in the tests): it
    is negative at small ``R_M`` and has a single interior maximum, so there are no folds,
    one (if it is positive at the onset end) or two (if its maximum is positive while both
    ends are negative, which happens only just above the cusp).
    """
    a = hi * NC_SAMPLE_MIN
    d_lo, d_hi = br.noncontact_dhinf(a, gamma), br.noncontact_dhinf(hi, gamma)
    brackets = []
    if d_lo < 0.0 < d_hi:
        brackets = [(a, hi)]
    elif d_lo < 0.0 and d_hi < 0.0 and gamma > CUSP_GAMMA_BELOW:
        x_max, f_min = fminbound(lambda r: -br._noncontact_dhinf_scalar(r, gamma), a, hi, xatol=1e-14)
        if -f_min > 0.0:
            brackets = [(a, x_max), (x_max, hi)]
    out = [
        brentq(lambda q: br._noncontact_dhinf_scalar(q, gamma), x0, x1, xtol=FOLD_XTOL, rtol=RTOL)
        for x0, x1 in brackets
    ]
    return out, math.copysign(1.0, d_lo), math.copysign(1.0, d_hi)


def _sharp_contact_folds(lo, hi, gamma):
    """Zero of ``dH_inf/ds`` on the sharp contacting branch (at most one, present when the
    derivative changes sign between the ends), and the end signs."""
    a, b = lo + CONTACT_END_OFFSET * (hi - lo), hi - CONTACT_END_OFFSET * (hi - lo)
    d_lo, d_hi = br.contact_dhinf(a, gamma), br.contact_dhinf(b, gamma)
    brackets = [(a, b)] if d_lo * d_hi < 0.0 else []
    out = [
        brentq(lambda q: br._contact_dhinf_scalar(q, gamma), x0, x1, xtol=FOLD_XTOL, rtol=RTOL) for x0, x1 in brackets
    ]
    return out, math.copysign(1.0, d_lo), math.copysign(1.0, d_hi)


def _sharp_structure(gamma: float) -> Structure:
    pieces: list[Piece] = []
    folds: list[Fold] = []
    unstable = False
    prev_sign = -1.0  # H_inf decreases from +inf at the small-drop end
    for branch, lo, hi, hi_flood in _sharp_intervals(gamma):
        if branch == BRANCH_NONCONTACT:
            fps, s_first, s_last = _noncontact_folds(hi, gamma)
        else:
            fps, s_first, s_last = _sharp_contact_folds(lo, hi, gamma)
        if s_first != prev_sign and s_first != 0.0:
            # an extremum exactly at the junction of the two branches
            unstable = not unstable
            folds.append(make_fold(gamma, 0.0, branch, lo, LOWER if prev_sign < 0 else UPPER))
        edges = [lo, *fps, hi]
        heights = [
            math.inf if (branch == BRANCH_NONCONTACT and p == 0.0) else hinf_at(branch, p, gamma) for p in edges
        ]  # each edge once: a fold ends one piece and starts the next
        sign = s_first  # sign of dH_inf/dp on the current piece; it flips at every fold
        for k in range(len(edges) - 1):
            a, b = edges[k], edges[k + 1]
            h_a, h_b = heights[k], heights[k + 1]
            pieces.append(Piece(branch, a, b, h_a, h_b, not unstable, hi_flood and k == len(edges) - 2))
            if k < len(edges) - 2:
                # the kind follows from the derivative's sign, not from comparing H_inf values,
                # which can tie to round-off when a fold sits next to the contact-onset junction
                folds.append(make_fold(gamma, 0.0, branch, b, UPPER if sign > 0 else LOWER))
                unstable = not unstable
                sign = -sign
        prev_sign = s_last if s_last != 0.0 else prev_sign
    return Structure(gamma, tuple(pieces), tuple(folds), pieces[-1].h_hi, 0.0)


# ---------------------------------------------------------------------------
# the adhesive structure (W > 0)
# ---------------------------------------------------------------------------
_START, _FOLD, _CORNER, _JOIN, _FLOOD, _END = "start", "fold", "corner", "join", "flood", "end"


def _adhesive_structure(gamma: float, adhesion: float) -> Structure:
    sigma = br.contact_slope(gamma, adhesion)
    r_on = br.onset_radius(gamma)
    # ---- non-contacting branch: independent of W.  For r_on >= 1 (Gamma <= 8/pi^2) it is
    # monotone decreasing on (0, r_on) (below the cusp; checked by dense scans in the tests)
    if r_on < 1.0:
        nc_folds, _, nc_last = _noncontact_folds(r_on, gamma)
        nc_marks = [(0.0, _START), *[(p, _FOLD) for p in nc_folds], (r_on, _JOIN)]
    else:
        nc_marks, nc_last = [(0.0, _START), (1.0, _FLOOD), (r_on, _JOIN)], -1.0
    # ---- contacting branch: flooding crossings pi Q = 1 and folds, on the grid of q = logit(s)
    grid = ADHESIVE_GRID

    def log_q(q):
        return math.log(br.adhesive_volume_factor(q, gamma, sigma))

    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        # beyond the representable range the grid overflows (inf/nan): refused just below
        lq, dh = br.adhesive_grid(_GRID_TERMS, gamma, sigma)
    if not lq[-1] < 0.0:
        raise ValueError(
            f"gamma = {gamma:g} with adhesion = {adhesion:g} is outside the representable range: "
            f"the contacting branch would not flood before 1 - C/R_M = 1e-14."
        )
    floods = sampled_zeros(log_q, grid, lq)
    if r_on > 1.0 and lq[0] > 0.0:
        # just below Gamma = 8/pi^2 the branch leaves the onset point outside the clamp and
        # crosses R_M = 1 before the first sample (s = 1e-12): that crossing starts the island
        floods.insert(0, float(brentq(log_q, Q_JUNCTION, float(grid[0]), xtol=XTOL, rtol=RTOL)))
    c_marks = []
    c_first = nc_last
    if floods:  # otherwise R_M > 1 on the whole contacting branch
        q_end = floods[-1]  # beyond the last flooding crossing nothing is physical
        inside = grid < q_end
        fgrid = np.append(grid[inside], q_end)
        d = np.append(dh[inside], br.adhesive_contact_dhinf(q_end, gamma, sigma))
        c_first = math.copysign(1.0, d[0])
        c_folds = sampled_zeros(lambda q: br.adhesive_contact_dhinf(q, gamma, sigma), fgrid, d)
        c_marks = sorted([(p, _FOLD) for p in c_folds if p < q_end] + [(p, _FLOOD) for p in floods])
    corner = c_first != nc_last
    marks = [(BRANCH_NONCONTACT, p, k) for p, k in nc_marks]
    marks.append((BRANCH_CONTACT, Q_JUNCTION, _CORNER if corner else _JOIN))
    marks += [(BRANCH_CONTACT, p, k) for p, k in c_marks]

    # every stretch between two marks, physical or not (the unstable-mode count runs through all)
    stretches = []
    for (b0, p0, k0), (b1, p1, k1) in zip(marks, marks[1:]):
        if b0 != b1:
            continue  # the junction: no stretch between the two branch ends
        h0 = math.inf if k0 == _START else hinf_at(b0, p0, gamma, sigma)
        h1 = hinf_at(b1, p1, gamma, sigma)
        stretches.append(
            (
                Piece(b0, p0, p1, h0, h1, True, k1 == _FLOOD, k0 == _FLOOD),
                k0,
                _physical(b0, 0.5 * (p0 + p1), gamma, sigma, r_on),
            )
        )
    changes = _mode_changes(stretches, gamma, sigma)
    pieces: list[Piece] = []
    folds: list[Fold] = []
    modes = 0  # unstable modes: none at the small-drop end
    for i, (piece, k0, physical) in enumerate(stretches):
        if k0 in (_FOLD, _CORNER):
            upper = _is_upper(stretches[i - 1][0], piece)
            modes += changes[i]
            if _physical(piece.branch, piece.p_lo, gamma, sigma, r_on):
                folds.append(
                    make_fold(
                        gamma, adhesion, piece.branch, piece.p_lo, UPPER if upper else LOWER, corner=(k0 == _CORNER)
                    )
                )
        if physical:
            pieces.append(
                Piece(
                    piece.branch,
                    piece.p_lo,
                    piece.p_hi,
                    piece.h_lo,
                    piece.h_hi,
                    modes == 0,
                    piece.p_hi_open,
                    piece.p_lo_open,
                )
            )
    flood = pieces[-1].h_hi
    return Structure(gamma, tuple(pieces), tuple(folds), flood, adhesion)


def _is_upper(before: Piece, after: Piece) -> bool:
    """Whether the fold joining two consecutive stretches is a maximum of ``H_inf``.

    ``H_inf`` rises towards a maximum and falls after it; the longer of the two stretches says
    which (a stretch between two close folds can be flat to round-off)."""
    if abs(before.h_hi - before.h_lo) >= abs(after.h_hi - after.h_lo):
        return before.h_hi > before.h_lo
    return after.h_hi < after.h_lo


def _span_resolved(piece: Piece) -> bool:
    """Whether a stretch is long enough in ``H_inf`` to compare forces on it (:data:`RESOLVED_SPAN`)."""
    return abs(piece.h_hi - piece.h_lo) > RESOLVED_SPAN * min(abs(piece.h_lo), abs(piece.h_hi))


def _mode_changes(stretches, gamma, sigma) -> dict:
    """Change of the unstable-mode count at every fold, by stretch index (:func:`_mode_change`).

    Forces are compared on the monotone *runs* on either side of a fold: the stretches of one
    branch between two folds, joined across flooding crossings (which cut the curve into
    physical and unphysical stretches but are no extrema of ``H_inf``).  Two folds separated by
    a run too short in ``H_inf`` to compare forces on (:func:`_span_resolved`) are a
    saddle-node pair just after its birth: the states before the first and after the second
    continue each other through the birth, so the two changes cancel, and the change of the
    fold whose own comparison is resolved (a smooth fold, by the sign of ``dF/dp``) fixes the
    other -- the upper corner followed by a lower fold at ``s ~ 1e-11`` just above
    ``Gamma_corner``, the upper non-contacting fold just before a lower corner just below it.
    """
    folds = [i for i, (_, k0, _) in enumerate(stretches) if k0 in (_FOLD, _CORNER)]
    runs = {}
    for i in folds:
        lo = i - 1
        while lo > 0 and stretches[lo][1] == _FLOOD and stretches[lo - 1][0].branch == stretches[lo][0].branch:
            lo -= 1
        hi = i
        while (
            hi + 1 < len(stretches)
            and stretches[hi + 1][1] == _FLOOD
            and stretches[hi + 1][0].branch == stretches[hi][0].branch
        ):
            hi += 1
        runs[i] = (_joined(stretches[lo:i]), _joined(stretches[i : hi + 1]), lo, hi)
    changes = {}
    for i in folds:
        before, after, _, _ = runs[i]
        changes[i] = _mode_change(before, after, _is_upper(before, after), stretches[i][1] == _CORNER, gamma, sigma)
    for _ in range(len(folds)):
        for i in folds:
            if changes[i] is not None:
                continue
            before, after, lo, hi = runs[i]
            partners = []
            if not _span_resolved(after) and hi + 1 in changes:
                partners.append(hi + 1)
            if not _span_resolved(before) and lo in changes:
                partners.append(lo)
            known = [changes[j] for j in partners if changes[j] is not None]
            if known:
                changes[i] = -known[0]
    missing = [i for i in folds if changes[i] is None]
    if missing:  # pragma: no cover - three folds within RESOLVED_SPAN of each other
        raise ValueError(
            f"gamma = {gamma:g}: the stability at {len(missing)} fold(s) is not resolved "
            "(folds closer in H_inf than floating point can compare)."
        )
    return changes


def _joined(run) -> Piece:
    """Consecutive stretches of one branch (``(piece, mark, physical)``) as one monotone stretch."""
    first, last = run[0][0], run[-1][0]
    return Piece(first.branch, first.p_lo, last.p_hi, first.h_lo, last.h_hi, True, last.p_hi_open, first.p_lo_open)


def _mode_change(before: Piece, after: Piece, upper: bool, corner: bool, gamma, sigma) -> int | None:
    """Change of the number of unstable modes across the fold from ``before`` to ``after``.

    Both stretches exist on the same side of the fold height; near a saddle-node the state
    of lower energy is the more stable one, by exactly one mode.  Since ``dU/dH_inf = F`` on
    both, ``U_after - U_before = -int (F_after - F_before) dH_inf`` from the fold: at an upper
    fold the branch of larger force has the lower energy, at a lower fold the branch of
    smaller force.  At a smooth fold the sign of ``F_after - F_before`` is that of ``dF/dp``
    there (Maddocks' rule).  At the adhesive corner both branches have the same slope
    ``dF/dH_inf = -4 pi / (Gamma (1 + 2 log R_on))`` (a cusp of the force-height curve, not
    a vertical tangent), so the forces are compared at a common ``H_inf`` next to the fold.
    Verified against the Morse index of the reduced energy in the tests.  Returns None when a
    force comparison is needed but one of the stretches is too short in ``H_inf`` for it
    (:func:`_mode_changes` then infers the change from the neighbouring fold).
    """
    sign = 1.0 if upper else -1.0  # +1 mode when F_after < F_before (upper), > (lower)
    if not corner:
        p = after.p_lo
        df = (
            br.noncontact_dforce(p, gamma)
            if after.branch == BRANCH_NONCONTACT
            else br.adhesive_contact_dforce(p, gamma, sigma)
        )
        if df != 0.0:
            return 1 if sign * df < 0.0 else -1
    if not (_span_resolved(before) and _span_resolved(after)):
        return None
    h_f = before.h_hi
    span = min(abs(before.h_hi - before.h_lo), abs(after.h_hi - after.h_lo))
    h_test = h_f - sign * MODE_PROBE * span
    f_before, f_after = (
        _force_at(piece.branch, _solve_unbounded(piece, gamma, h_test, sigma), gamma, sigma)
        for piece in (before, after)
    )
    return 1 if sign * (f_after - f_before) < 0.0 else -1


def _solve_unbounded(piece: Piece, gamma, hinf, sigma):
    """Root of ``H_inf(p) = hinf`` on a monotone stretch (flooded or not)."""
    from ._roots import newton_fdf

    a, b = piece.p_lo, piece.p_hi
    if math.isinf(piece.h_lo):  # from the small-drop end, where H_inf ~ 1 / (pi R_M^2) -> infinity
        a = min(0.5 / math.sqrt(math.pi * hinf), 0.5 * b) if hinf > 0.0 else 0.5 * b
        while hinf_at(piece.branch, a, gamma, sigma) < hinf:
            a *= 0.5
    fa = hinf_at(piece.branch, a, gamma, sigma) - hinf
    fb = hinf_at(piece.branch, b, gamma, sigma) - hinf

    def fdf(q):
        h, d = hinf_slope_at(piece.branch, q, gamma, sigma)
        return h - hinf, d

    return newton_fdf(fdf, a, b, fa, fb, xtol=0.0, rtol=RTOL)


def _force_at(branch, p, gamma, sigma):
    if branch == BRANCH_NONCONTACT:
        h_m, _ = br.noncontact_state(p, gamma)
        return br.force(p, h_m)
    return 2.0 * br.PI * br.adhesive_contact_state(p, gamma, sigma)[4] / gamma


def _physical(branch, p, gamma, sigma, r_on):
    """True where ``R_M < 1`` (the branch parameter ``p`` is inside the clamp)."""
    if branch == BRANCH_NONCONTACT:
        return p < 1.0 and p <= r_on
    if p <= Q_JUNCTION:
        return r_on < 1.0
    return br.adhesive_volume_factor(p, gamma, sigma) > 1.0


# ---------------------------------------------------------------------------
# public entry points
# ---------------------------------------------------------------------------
#: how many structures this process has computed (cache misses of :func:`structure`): the
#: policy of :mod:`.compiled` counts the new ``Gamma`` values of the Python path by it
COMPUTED = [0]


@lru_cache(maxsize=4096)
def structure(gamma: float, adhesion: float = 0.0) -> Structure:
    """Monotone pieces and folds of the equilibrium curve at fixed ``(gamma, adhesion)`` (cached).

    ``adhesion`` is ``W = w / (gamma cos theta) >= 0``; no validation here (done at the edges).
    """
    COMPUTED[0] += 1
    if adhesion == 0.0:
        return _sharp_structure(gamma)
    return _adhesive_structure(gamma, adhesion)


def at_junction(p: float, adhesion: float) -> bool:
    """Whether the contacting-branch parameter ``p`` is the onset point ``C = 0``."""
    return p <= Q_JUNCTION if adhesion else p == 0.0


def piece_parameters(branch: str, lo: float, hi: float, m: int, adhesion: float) -> np.ndarray:
    """``m`` curve parameters from ``lo`` to ``hi`` (both included, exactly), clustered at the ends.

    On the adhesive contacting branch they are spaced in ``s = C/R_M`` rather than in its logit,
    so that a piece starting at the onset (``q = -690``) is not sampled at ``s ~ 1e-300``.
    """
    x = 0.5 - 0.5 * np.cos(np.pi * np.linspace(0.0, 1.0, m))
    if branch == BRANCH_CONTACT and adhesion:
        s_lo, s_hi = br.contact_fraction(lo), br.contact_fraction(hi)
        out = br.contact_logit(s_lo + (s_hi - s_lo) * x)
        out = np.clip(out, lo, hi)
    else:
        out = lo + (hi - lo) * x
    out[0], out[-1] = lo, hi
    return out


def make_fold(gamma, adhesion, branch, p, kind, corner=False) -> Fold:
    """A :class:`Fold` at branch parameter ``p``."""
    if branch == BRANCH_NONCONTACT:
        h_m, hinf = br.noncontact_state(p, gamma)
        return Fold(gamma, hinf, p, h_m, 0.0, branch, p, kind, adhesion, corner)
    if adhesion == 0.0:
        r_m, h_m, c, hinf = br.contact_state(p, gamma)
    else:
        r_m, h_m, c, hinf, _ = br.adhesive_contact_state(p, gamma, br.contact_slope(gamma, adhesion))
    return Fold(gamma, hinf, r_m, h_m, c, branch, p, kind, adhesion, corner)
