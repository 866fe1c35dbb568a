"""One row of the explorer's tables: the equilibrium curve at fixed ``(Gamma, W)``, tabulated piece by piece.

The equilibria at fixed deformability ``Gamma`` and solid-solid adhesion ``W`` form one curve,
from the vanishing drop (``R_M -> 0``, ``H_inf -> infinity``) to flooding (``R_M = 1``).
:mod:`elastocap.statics.structure` cuts it exactly into **pieces** on which ``H_inf`` is
monotone and the contact state constant -- at its folds (corner folds at contact onset
included), at the contact-onset junction and at flooding crossings -- and labels each piece
with its stability (the unstable-mode count of Maddocks' theorem, checked in the statics tests
against the Morse index of an independent reduced energy).  :func:`sample_row` tabulates those
pieces: every node is an explicit point of a branch (:mod:`elastocap.statics.branches`), so no
root is solved except the top end of the small-drop piece, and the end nodes are the
structure's exact folds, corners, junction and flooding points.  The number of equilibria at a
given ``H_inf`` is then the number of pieces whose end heights bracket it, and it changes exactly
at the tabulated fold heights (:mod:`.lookup`).

With ``W > 0`` the curve has corners, non-monotone ``R_M``, up to five pieces over one clamp
height and islands of contact (:mod:`elastocap.statics.structure`); without adhesion (the
paper's model) it has at most two folds on the non-contacting branch and one on the contacting
branch, and the junction is smooth to leading order (``H_inf - H_on ~ s^2 log s``).

Node placement (``m`` Chebyshev-Lobatto nodes ``x_k`` in ``[0, 1]`` per piece)
    * non-contacting piece: equally spaced in ``log R_M``;
    * contacting piece: in ``p = -log(1 - s)`` (``s = C / R_M``; ``p ~ s`` at small contact,
      stretching the approach to ``s = 1`` where ``R_M`` grows like a power of ``1 - s``), from
      ``p_a`` to ``p_b``:

      - from the onset point (``p_a = 0``): ``p = p_b x^g`` (:data:`CONTACT_GRADING`), in which the
        ``-s log s`` of ``H_inf`` with adhesion becomes ``~ -g x^g log x`` (and the ``s^2 log s``
        without it ``~ x^(2g) log x``), smooth enough for polynomial interpolation;
      - from a flooding crossing (an island, ``W > 0``): ``p = p_a + (p_b - p_a) x^g``, the same
        grading as a fixed polynomial map, so that the nodes stay smooth in ``Gamma`` where
        ``p_a`` runs to zero (the island joins the onset point at ``Gamma = 8 / pi^2``);
      - from a smooth fold: ``p = p_a (p_b / p_a)^x``, geometric, non-degenerate at the fold and
        resolving ``s log s`` when the fold sits at small ``s`` (with adhesion the lower fold
        after an upper corner starts at ``s ~ 1e-12`` just above ``Gamma = 17.26``).

    ``s = -expm1(-p)`` and ``1 - s = exp(-p)`` are both exact, and so is the logit
    ``q = log(s / (1 - s))`` the adhesive branch functions take (the sharp ones take ``s``).
    With adhesion, on a piece that floods (``R_M = 1`` at an end) ``H_inf`` falls steeply towards
    a zero just beyond that end: its ``log`` is nearly singular there but ``H_inf`` itself is
    smooth, so such pieces are flagged ``linear_height`` and interpolated in ``H_inf``.

End types (:class:`PieceKind`): ``top`` (the small-drop piece cut at ``hinf_max``), ``fold``
(smooth or corner fold; without adhesion also a fold exactly at the onset point), ``junction``
(the onset point when it is no fold) and ``flood`` (``R_M = 1``), which an island piece can
have at its start too.

A row's physics is ``(Gamma, W)``; the sheet's bending stiffness ``beta`` enters through
:func:`.bending_rows.sample_bending_row` (the same rows from the sheet's structure), one more
keyword of :func:`.landscape.build_landscape` and of the page's ``landscape_spec`` (one
landscape, and one entry of the bending menu, per value).

The rows do not depend on how the structure was found: ``tests/discovered_rows.py``
rediscovers the same curve from :func:`elastocap.statics.equilibria` alone (bisection on the
existence of roots) and the tests compare the two.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..params import check_adhesion, check_gamma

__all__ = [
    "PieceKind",
    "RowCurve",
    "sample_row",
    "chebyshev_nodes",
    "QUANTITIES",
    "GAMMA_RANGE",
    "HINF_RANGE",
    "TOP",
    "FOLD",
    "JUNCTION",
    "FLOOD",
    "CONTACT_GRADING",
]

#: tabulated quantities of every equilibrium, in this order (``eq:AdhesForce`` for the force)
QUANTITIES = ("r_m", "c", "h_m", "force")
#: the explorer's window, that of fig:Multiple Solns
GAMMA_RANGE = (1e-2, 1e5)
HINF_RANGE = (0.3, 300.0)
#: piece end types; "top" is the cut at the largest tabulated H_inf, "flood" is R_M -> 1
TOP, FOLD, JUNCTION, FLOOD = "top", "fold", "junction", "flood"
#: power of the node grading towards the start of a contacting piece (module docstring)
CONTACT_GRADING = 3


def chebyshev_nodes(m: int) -> np.ndarray:
    """Chebyshev-Lobatto nodes ``x_k = (1 - cos(pi k/(m-1)))/2`` on ``[0, 1]``."""
    return 0.5 * (1.0 - np.cos(np.pi * np.arange(m) / (m - 1)))


@dataclass(frozen=True)
class PieceKind:
    """What a piece is: contact state, stability and the types of its two ends.

    ``linear_height``: along the piece ``H_inf`` is interpolated as it is rather than in its
    logarithm (the heights are stored as ``log H_inf`` either way) -- for pieces that end at
    flooding with adhesion, where ``H_inf`` falls steeply towards a zero just beyond the end.
    """

    contact: bool
    stable: bool
    start: str
    end: str
    linear_height: bool = False


@dataclass
class RowCurve:
    """The equilibrium curve at one ``gamma``: pieces, their end heights and node values.

    ``heights[j, k]`` is ``log H_inf`` and ``values[j, q, k]`` quantity ``QUANTITIES[q]`` of
    piece ``j`` at node ``k``; for a sheet with bending ``profiles[j, i, k]`` is its height at
    radius ``i`` of node ``k`` (:func:`.bending_rows.profile_radii`), else None.
    """

    gamma: float
    kinds: tuple[PieceKind, ...]
    heights: np.ndarray
    values: np.ndarray
    profiles: np.ndarray | None = None

    @property
    def signature(self) -> tuple[PieceKind, ...]:
        """The kinds of the pieces in order: rows with equal signatures interpolate together."""
        return self.kinds


def sample_row(gamma: float, adhesion: float = 0.0, *, nodes: int = 24, hinf_max: float = HINF_RANGE[1]) -> RowCurve:
    """Tabulate the equilibrium curve at ``(gamma, adhesion)`` from its structure (module docstring).

    Parameters
    ----------
    gamma : float
        Deformability (``eq:DimlessVars``).
    adhesion : float
        Solid-solid work of adhesion ``W >= 0`` (0: the paper's model).
    nodes : int
        Chebyshev-Lobatto nodes per piece, at least 4.
    hinf_max : float
        Largest tabulated clamp height: the small-drop piece starts there.

    Returns
    -------
    RowCurve
        Pieces in the order of the curve, with ``log H_inf`` and ``R_M, C, H_M, F`` at the nodes.
    """
    from ..statics import branches as br
    from ..statics import equilibria
    from ..statics.structure import BRANCH_CONTACT, structure

    gamma, adhesion = check_gamma(gamma), check_adhesion(adhesion)
    if nodes < 4:
        raise ValueError("`nodes` must be at least 4.")
    st = structure(gamma, adhesion)
    folds = {(f.branch, f.parameter) for f in st.folds}
    x = chebyshev_nodes(nodes)
    kinds, heights, values = [], [], []
    for j, piece in enumerate(st.pieces):
        contact = piece.branch == BRANCH_CONTACT
        following = st.pieces[j + 1] if j + 1 < len(st.pieces) else None
        start, end = _end_types(j, piece, following, folds, adhesion)
        if contact:
            s = _contact_fractions(piece.p_lo, piece.p_hi, x, start, adhesion)
            r_m, h_m, c, hinf, force = _contact_nodes(s, piece, gamma, adhesion)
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
    return RowCurve(gamma, tuple(kinds), np.array(heights), np.array(values))


def _end_types(j: int, piece, following, folds: set, adhesion: float) -> tuple[str, str]:
    """``(start, end)`` types of piece ``j`` of a structure (``following``: the next piece or None)."""
    from ..statics.structure import BRANCH_CONTACT, at_junction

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
        raise RuntimeError(f"W = {adhesion:g}: piece {j} starts at no known point.")
    if piece.p_hi_open:
        end = FLOOD
    elif (piece.branch, piece.p_hi) in folds:
        end = FOLD
    elif not contact and following is not None and following.branch == BRANCH_CONTACT:
        # the onset point: a fold there (a corner with adhesion) belongs to the contacting branch
        end = FOLD if (BRANCH_CONTACT, following.p_lo) in folds else JUNCTION
    else:  # pragma: no cover
        raise RuntimeError(f"W = {adhesion:g}: piece {j} ends at no known point.")
    return start, end


def _contact_fractions(p_lo: float, p_hi: float, x: np.ndarray, start: str, adhesion: float) -> np.ndarray:
    """The nodes ``x`` of a contacting piece from ``p_lo`` to ``p_hi`` as curve parameters:
    logits ``q = log(s / (1 - s))`` with adhesion, ``s`` itself without; placed in
    ``p = -log(1 - s)`` by the rule of the module docstring.  The end nodes are ``p_lo`` and
    ``p_hi`` themselves."""
    from ..statics.structure import at_junction

    if adhesion:
        a, b = _softplus(p_lo), _softplus(p_hi)
    else:
        a, b = -math.log1p(-p_lo), -math.log1p(-p_hi)
    if at_junction(p_lo, adhesion):
        p = b * x**CONTACT_GRADING
    elif start == FLOOD:
        p = a + (b - a) * x**CONTACT_GRADING
    elif adhesion:  # a smooth fold: geometric in p, resolving s log s when the fold sits at small s
        p = a * (b / a) ** x
    else:
        p = a + (b - a) * x
    if adhesion:
        with np.errstate(divide="ignore"):
            out = np.log(-np.expm1(-p)) + p
    else:
        out = -np.expm1(-p)
    out[0], out[-1] = p_lo, p_hi
    return out


def _contact_nodes(p: np.ndarray, piece, gamma: float, adhesion: float):
    """``(r_m, h_m, c, hinf, force)`` at the curve parameters ``p`` of a contacting piece."""
    from ..statics import branches as br

    if adhesion:
        sigma = br.contact_slope(gamma, adhesion)
        r_m, h_m, c, hinf, dry = br.adhesive_contact_state(p, gamma, sigma)
        return r_m, h_m, c, hinf, 2.0 * br.PI * dry / gamma
    r_m, h_m, c, hinf = br.contact_state(p, gamma)
    return r_m, h_m, c, hinf, br.force(r_m, h_m, c)


def _softplus(q: float) -> float:
    """``log(1 + e^q) = -log(1 - s)`` for the logit ``q`` of ``s``, without overflow."""
    return q + math.log1p(math.exp(-q)) if q > 0.0 else math.log1p(math.exp(q))


def _top_radius(eqs, piece, hinf_max: float) -> float:
    """``R_M`` of the small-drop state at ``hinf_max`` (the root on the first piece)."""
    if not piece.h_hi < hinf_max:
        raise ValueError(
            f"`hinf_max` = {hinf_max:g} must exceed the end of the small-drop branch (H_inf = {piece.h_hi:g})."
        )
    radii = [e.r_m for e in eqs if not e.contact and e.r_m < piece.p_hi]
    return min(radii)
