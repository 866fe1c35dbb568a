"""Rows of the landscape with solid-solid adhesion (``W > 0``), from the statics' piece structure.

With adhesion the equilibrium curve at fixed ``Gamma`` is not the one :func:`.landscape.sample_row`
discovers (``R_M`` increasing along it, stability alternating at its folds):

* the contacting branch leaves the contact-onset point with ``R_M`` *decreasing* and ``H_inf``
  moving like ``-s log s`` (``s = C / R_M``): the onset point is a corner of ``H_inf``, and a fold
  (a **corner fold**) when ``H_inf`` turns back there;
* after an upper corner (``Gamma > 8 e^3 / pi^2``) the curve has up to five pieces over one
  clamp height, with 0, 1, 2, 1, 0 unstable modes: stability does not alternate;
* for ``Gamma < 8 / pi^2`` the contacting states with ``R_M < 1`` form an **island**, flooded
  at both ends and not connected to the non-contacting branch inside the clamp.

:mod:`elastocap.statics.structure` knows all of this: it cuts the curve into monotone pieces at
its folds, corners, junction and flooding crossings and labels each piece with its stability
(the unstable-mode count, checked in its tests against the Morse index of an independent
reduced energy).  :func:`sample_structured_row` tabulates those pieces directly: every node is an
explicit point of a branch (:mod:`elastocap.statics.branches`), so no root is solved except the
top end of the small-drop piece, and the end nodes are the structure's exact folds, corners and
flooding points.

Node placement (``m`` Chebyshev-Lobatto nodes ``x_k`` in ``[0, 1]`` per piece)
    * non-contacting piece: equally spaced in ``log R_M`` (as at ``W = 0``);
    * contacting piece: in ``p = -log(1 - s)`` (``~ s`` at small contact, stretching the approach
      to ``s = 1`` where ``R_M`` grows like a power of ``1 - s``), from ``p_a`` to ``p_b``:

      - from the onset point (``p_a = 0``): ``p = p_b x^3`` (:data:`CONTACT_GRADING`), in which
        the ``-s log s`` of ``H_inf`` becomes ``~ -3 x^3 log x``, smooth enough for polynomial
        interpolation to converge like ``m^-7``;
      - from a flooding crossing (an island): ``p = p_a + (p_b - p_a) x^3``, the same grading
        as a fixed polynomial map, so that the nodes stay smooth in ``Gamma`` where ``p_a`` runs
        to zero (the island joins the onset point at ``Gamma = 8 / pi^2``);
      - from a smooth fold: ``p = p_a (p_b / p_a)^x``, geometric, non-degenerate at the fold and
        resolving ``s log s`` when the fold sits at small ``s`` (the lower fold after an upper
        corner starts at ``s ~ 1e-12`` just above ``Gamma = 17.26``).

    ``s = -expm1(-p)`` and ``1 - s = exp(-p)`` are both exact, and so is the logit the branch
    functions take.  On a piece that floods (``R_M = 1`` at an end) ``H_inf`` falls steeply
    towards a zero just beyond that end: its ``log`` is nearly singular there but ``H_inf`` itself
    is smooth, so such pieces are flagged ``linear_height`` and interpolated in ``H_inf``.

The end types are those of :class:`.landscape.PieceKind`: ``top`` (the small-drop piece cut at
``hinf_max``), ``fold`` (smooth or corner fold), ``junction`` (the onset point when it is no
fold) and ``flood`` (``R_M = 1``), which an island piece can have at its start too.
"""

from __future__ import annotations

import math

import numpy as np

from ..params import check_adhesion, check_gamma
from .landscape import FLOOD, FOLD, HINF_RANGE, JUNCTION, TOP, PieceKind, RowCurve, chebyshev_nodes

__all__ = ["sample_structured_row", "CONTACT_GRADING"]

#: power of the node grading towards the start of a contacting piece (module docstring)
CONTACT_GRADING = 3


def sample_structured_row(gamma: float, adhesion: float, *, nodes: int = 24,
                          hinf_max: float = HINF_RANGE[1]) -> RowCurve:
    """Tabulate the equilibrium curve at ``(gamma, adhesion)`` from its structure (module docstring).

    Parameters
    ----------
    gamma : float
        Deformability (``eq:DimlessVars``).
    adhesion : float
        Solid-solid work of adhesion ``W > 0``.
    nodes : int
        Chebyshev-Lobatto nodes per piece.
    hinf_max : float
        Largest tabulated clamp height: the small-drop piece starts there.

    Returns
    -------
    RowCurve
        Pieces in the order of the curve, with ``log H_inf`` and ``R_M, C, H_M, F`` at the nodes.
    """
    from ..statics import branches as br
    from ..statics import equilibria
    from ..statics.structure import BRANCH_CONTACT, at_junction, structure

    gamma, adhesion = check_gamma(gamma), check_adhesion(adhesion)
    if adhesion <= 0.0:
        raise ValueError("`adhesion` must be positive here; W = 0 is tabulated by landscape.sample_row.")
    if nodes < 4:
        raise ValueError("`nodes` must be at least 4.")
    st = structure(gamma, adhesion)
    sigma = br.contact_slope(gamma, adhesion)
    folds = {(f.branch, f.parameter) for f in st.folds}
    corner = any(f.corner for f in st.folds)
    x = chebyshev_nodes(nodes)
    kinds, heights, values = [], [], []
    for j, piece in enumerate(st.pieces):
        contact = piece.branch == BRANCH_CONTACT
        if j == 0:
            start = TOP
        elif piece.p_lo_open:
            start = FLOOD
        elif (piece.branch, piece.p_lo) in folds:
            start = FOLD
        elif contact and at_junction(piece.p_lo, adhesion):
            start = JUNCTION
        else:  # pragma: no cover - the structure cuts pieces only at these points
            raise RuntimeError(f"gamma = {gamma:g}, W = {adhesion:g}: piece {j} starts at no known point.")
        if piece.p_hi_open:
            end = FLOOD
        elif (piece.branch, piece.p_hi) in folds:
            end = FOLD
        elif not contact and j + 1 < len(st.pieces) and st.pieces[j + 1].branch == BRANCH_CONTACT:
            end = FOLD if corner and (BRANCH_CONTACT, st.pieces[j + 1].p_lo) in folds else JUNCTION
        else:  # pragma: no cover
            raise RuntimeError(f"gamma = {gamma:g}, W = {adhesion:g}: piece {j} ends at no known point.")
        if contact:
            q = _contact_nodes(piece.p_lo, piece.p_hi, x, start, at_junction(piece.p_lo, adhesion))
            r_m, h_m, c, hinf, dry = br.adhesive_contact_state(q, gamma, sigma)
            force = 2.0 * br.PI * dry / gamma
        else:
            r_lo = _top_radius(equilibria(gamma, hinf_max, adhesion), piece, hinf_max) if j == 0 else piece.p_lo
            r_m = np.exp(math.log(r_lo) + (math.log(piece.p_hi) - math.log(r_lo)) * x)
            r_m[0], r_m[-1] = r_lo, piece.p_hi
            h_m, hinf = br.noncontact_state(r_m, gamma)
            c, force = np.zeros(nodes), br.force(r_m, h_m)
            if j == 0:
                hinf[0] = hinf_max
        vals = np.array([r_m, c, h_m, force], dtype=float)
        if not (np.all(np.isfinite(vals)) and np.all(hinf > 0.0)):  # pragma: no cover
            raise RuntimeError(f"gamma = {gamma:g}, W = {adhesion:g}: non-finite state on piece {j}.")
        kinds.append(PieceKind(contact, bool(piece.stable), start, end, FLOOD in (start, end)))
        heights.append(np.log(hinf))
        values.append(vals)
    return RowCurve(gamma, tuple(kinds), np.array(heights), np.array(values), 1)


def _contact_nodes(q_lo: float, q_hi: float, x: np.ndarray, start: str, from_onset: bool) -> np.ndarray:
    """Logits ``q = log(s / (1 - s))`` of the nodes ``x`` of a contacting piece from ``q_lo`` to
    ``q_hi``, placed in ``p = -log(1 - s)`` by the rule of the module docstring.  ``s = -expm1(-p)``
    and ``1 - s = exp(-p)`` are both exact, and so is the logit; the end nodes are ``q_lo`` and
    ``q_hi`` themselves."""
    p_lo, p_hi = _softplus(q_lo), _softplus(q_hi)
    if from_onset:
        p = p_hi * x**CONTACT_GRADING
    elif start == FLOOD:
        p = p_lo + (p_hi - p_lo) * x**CONTACT_GRADING
    else:  # a smooth fold: geometric in p, resolving s log s when the fold sits at small s
        p = p_lo * (p_hi / p_lo) ** x
    with np.errstate(divide="ignore"):
        q = np.log(-np.expm1(-p)) + p
    q[0], q[-1] = q_lo, q_hi
    return q


def _softplus(q: float) -> float:
    """``log(1 + e^q) = -log(1 - s)`` for the logit ``q`` of ``s``, without overflow."""
    return q + math.log1p(math.exp(-q)) if q > 0.0 else math.log1p(math.exp(q))


def _top_radius(eqs, piece, hinf_max: float) -> float:
    """``R_M`` of the small-drop state at ``hinf_max`` (the root on the first piece)."""
    if not piece.h_hi < hinf_max:
        raise ValueError(f"`hinf_max` = {hinf_max:g} must exceed the end of the small-drop branch "
                         f"(H_inf = {piece.h_hi:g}).")
    radii = [e.r_m for e in eqs if not e.contact and e.r_m < piece.p_hi]
    return min(radii)
