"""One row of the explorer's tables for a sheet with bending stiffness ``beta`` (at ``W = 0``).

The same :class:`~.rows.RowCurve` as :func:`.rows.sample_row`, from the sheet's curve
(:func:`elastocap.statics.solve.curve` with ``Physics(bending=beta)``, i.e.
:mod:`elastocap.statics.bending.structure`): its monotone pieces between the exactly located
folds, the contact onset and flooding, with the stability of each piece (fold parity), tabulated
at ``m`` Chebyshev-Lobatto nodes of the curve parameter -- ``log R_M`` without contact, ``theta``
(``log(C / sqrt(beta)) = theta - 1/theta``) in contact, in which ``H_inf`` leaves the onset
linearly -- by :func:`elastocap.statics.bending.solve.bending_state`, every node an explicit
point of a branch but for the contacting branch's annulus width (one bracketed root each).

A sheet's profile is no longer fixed by ``R_M, C, H_M`` (the membrane's
:func:`.lookup.profile`): the clamp and the meniscus carry layers of width ``sqrt(beta)``.  So
each node also holds the sheet height ``H`` at :data:`PROFILE_POINTS` radii on the wetted annulus
``R = C + (R_M - C) u`` and as many on the dry one ``R = R_M + (1 - R_M) u`` (``u`` at the
Chebyshev-Lobatto nodes, clustered at the meniscus, the contact edge and the clamp), interpolated
like the other quantities; the page draws the interpolated heights at the interpolated radii.
"""

from __future__ import annotations

import math

import numpy as np

from .rows import FLOOD, FOLD, HINF_RANGE, JUNCTION, TOP, PieceKind, RowCurve, chebyshev_nodes

__all__ = ["sample_bending_row", "PROFILE_POINTS", "profile_radii", "node_profiles"]

#: sheet heights stored per node on each of the wetted and the dry annulus
PROFILE_POINTS = 10
#: relative steps to a neighbouring Gamma where the sheet's structure fails (:func:`sheet_curve`)
SIGNATURE_NUDGES = (1e-11, 1e-10, 1e-9, 1e-8, 1e-7)
#: pieces that end at flooding: nodes at ``p = p_lo + (p_hi - p_lo) (1 - (1 - x)^g)`` (``p``:
#: ``theta``, or ``log R_M`` without contact), clustered towards the flooding end
FLOOD_GRADING = 3


def profile_radii(r_m, c, points: int = PROFILE_POINTS) -> np.ndarray:
    """The ``2 * points`` radii of a node's stored profile: ``C + (R_M - C) u`` then
    ``R_M + (1 - R_M) u`` (``u``: :func:`.rows.chebyshev_nodes`); broadcasts over ``r_m, c``."""
    u = chebyshev_nodes(points)
    r_m, c = np.asarray(r_m, dtype=float)[..., None], np.asarray(c, dtype=float)[..., None]
    return np.concatenate([c + (r_m - c) * u, r_m + (1.0 - r_m) * u], axis=-1)


def node_profiles(states, beta: float, points: int = PROFILE_POINTS) -> np.ndarray:
    """``(nodes, 2 * points)``: each state's sheet height at its :func:`profile_radii` (clipped to
    ``[0, 1]``), ``states[k].profile(radii_k)`` for all nodes at once.

    The non-contacting states' ``H = q P + A + c i`` (``B = d = 0``) is
    :func:`~elastocap.statics.bending.solution.profile_derivatives` with the nodes' constants as
    columns; for the contacting states that function (scalar in its contact terms) gives
    ``q P + c i`` and the ``d k + B log R`` terms and ``A`` are added here, in its order, with the
    contact disc set to 0: the same floating-point operations as the states' own ``profile``
    (``tests/test_explorer_bending.py`` checks it to the last bit on the page's rows), without a
    call per node.
    """
    from scipy.special import k0e

    from ..statics.bending import solution as so

    out = np.empty((len(states), 2 * points))
    ell = math.sqrt(beta)
    for contact in (False, True):
        idx = [k for k, e in enumerate(states) if bool(e.contact) == contact]
        if not idx:
            continue
        sel = [states[k] for k in idx]
        r_m, c, q = (np.array([getattr(e, name) for e in sel])[:, None] for name in ("r_m", "c", "pressure"))
        aa, bb, cc, dd = (np.array([e.coefficients[i] for e in sel], dtype=float)[:, None] for i in range(4))
        r = np.clip(profile_radii(r_m[:, 0], c[:, 0], points), 0.0, 1.0)
        if not contact:
            out[idx] = so.profile_derivatives(
                r, 0, ell=ell, r_m=r_m, c=c, log_xc=-math.inf, q=q, coef=(aa, 0.0, cc, 0.0)
            )
            continue
        h = so.profile_derivatives(r, 0, ell=ell, r_m=r_m, c=c, log_xc=-math.inf, q=q, coef=(0.0, 0.0, cc, 0.0))
        scales = np.array([so.contact_scales(e.log_contact_ratio)[:2] for e in sel])
        xc, k0c = scales[:, :1], scales[:, 1:]
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            x = r / ell
            xs = np.where(x > 0.0, x, 1.0)
            rs = np.where(r > 0.0, r, 1.0)
            h = h + dd * (np.exp(xc - x) / k0c) * k0e(xs) / ell**0
            h = h + bb * np.log(rs)
            h = h + aa
        out[idx] = np.where(r <= c, 0.0, h)
    return out


def sample_bending_row(
    gamma: float, beta: float, *, nodes: int = 16, hinf_max: float = HINF_RANGE[1], points: int = PROFILE_POINTS
) -> RowCurve:
    """Tabulate the sheet's equilibrium curve at ``(gamma, beta)``, ``W = 0`` (module docstring).

    Returns a :class:`~.rows.RowCurve` whose ``profiles[j, :, k]`` is the sheet height at the
    :func:`profile_radii` of node ``k`` of piece ``j``.
    """
    from ..params import check_gamma
    from ..physics import Physics
    from ..statics import equilibria
    from ..statics.bending.solve import bending_state, check_bending, model_of
    from ..statics.bending.structure import BRANCH_CONTACT

    gamma, beta = check_gamma(gamma), check_bending(beta)
    if nodes < 4:
        raise ValueError("`nodes` must be at least 4.")
    physics = Physics(bending=beta)
    gamma, st = sheet_curve(gamma, beta)  # gamma itself, or a neighbour where the structure fails
    model = model_of(gamma, beta, 0.0, physics.edge, physics.poisson_ratio)
    folds = {(f.branch, f.parameter) for f in st.folds}
    x = chebyshev_nodes(nodes)
    kinds, heights, values, profiles = [], [], [], []
    for j, piece in enumerate(st.pieces):
        contact = piece.branch == BRANCH_CONTACT
        following = st.pieces[j + 1] if j + 1 < len(st.pieces) else None
        start, end = _end_types(j, piece, following, folds)
        # graded towards a flooding end, where R_M -> 1 enters the clamp's layer and H_inf falls steeply
        t = 1.0 - (1.0 - x) ** FLOOD_GRADING if end == FLOOD else x
        if contact:
            ps = piece.p_lo + (piece.p_hi - piece.p_lo) * t
        else:
            lo = _top_radius(equilibria(gamma, hinf_max, physics=physics), piece, hinf_max) if j == 0 else piece.p_lo
            ps = np.exp(math.log(lo) + (math.log(piece.p_hi) - math.log(lo)) * t)
            ps[0] = lo
        ps[-1] = piece.p_hi
        if piece.p_hi_open:  # R_M = 1 exactly is no state: the last node just inside
            ps[-1] = piece.p_hi - 1e-9 * max(abs(piece.p_hi - piece.p_lo), 1e-300)
        states = [bending_state(piece.branch, float(p), gamma, beta, modes=piece.modes, model=model) for p in ps]
        if any(e is None for e in states):  # pragma: no cover - the pieces exclude flooded stretches
            raise RuntimeError(f"gamma = {gamma:g}, beta = {beta:g}: no state at a node of piece {j}.")
        vals = np.array([[e.r_m, e.c, e.h_m, e.force] for e in states], dtype=float).T
        hinf = np.array([e.hinf for e in states])
        if j == 0:
            hinf[0] = hinf_max
        prof = node_profiles(states, beta, points).T
        if not (np.all(np.isfinite(vals)) and np.all(hinf > 0.0) and np.all(np.isfinite(prof))):  # pragma: no cover
            raise RuntimeError(f"gamma = {gamma:g}, beta = {beta:g}: non-finite state on piece {j}.")
        kinds.append(PieceKind(contact, bool(piece.stable), start, end, FLOOD in (start, end)))
        heights.append(np.log(hinf))
        values.append(vals)
        profiles.append(prof)
    return RowCurve(gamma, tuple(kinds), np.array(heights), np.array(values), np.array(profiles))


def sheet_curve(gamma: float, beta: float):
    """``(gamma', structure)``: the sheet's curve at ``(gamma, beta)``, ``W = 0``, clamped edge --
    the compiled structure (:func:`elastocap.statics.bending.compiled.structure_object`), else
    :func:`elastocap.statics.solve.curve` (the same pieces and folds) -- at ``gamma' = gamma``, or
    where the structure divides by zero (isolated Gamma where a fold meets contact onset, e.g.
    Gamma = 28.19481739790386 at beta = 1e-4) at the nearest of the neighbours
    ``gamma (1 +- d)``, ``d`` in :data:`SIGNATURE_NUDGES`."""
    from ..physics import Physics
    from ..statics.bending import compiled as bc
    from ..statics.compiled import compiled_active
    from ..statics.solve import curve

    physics = Physics(bending=beta)
    for g in (gamma, *(gamma * (1.0 + s * d) for d in SIGNATURE_NUDGES for s in (1.0, -1.0))):
        try:
            st = bc.structure_object(g, beta, 0.0, physics.edge, physics.poisson_ratio) if compiled_active() else None
            return g, (curve(g, physics.statics) if st is None else st)
        except ZeroDivisionError:
            continue
    raise RuntimeError(f"gamma = {gamma!r}, beta = {beta:g}: the sheet's structure fails here and at its neighbours.")


def bending_signature(gamma: float, beta: float) -> tuple:
    """The signature of the row at ``gamma`` (its pieces' contact state, stability and end types,
    :attr:`.rows.RowCurve.signature`) from the structure alone: what the landscape's bisection
    for a change of signature needs, without the states at the nodes."""
    from ..statics.bending.structure import BRANCH_CONTACT

    st = sheet_curve(gamma, beta)[1]
    folds = {(f.branch, f.parameter) for f in st.folds}
    out = []
    for j, piece in enumerate(st.pieces):
        following = st.pieces[j + 1] if j + 1 < len(st.pieces) else None
        start, end = _end_types(j, piece, following, folds)
        out.append(PieceKind(piece.branch == BRANCH_CONTACT, bool(piece.stable), start, end, FLOOD in (start, end)))
    return tuple(out)


def _end_types(j: int, piece, following, folds: set) -> tuple[str, str]:
    """``(start, end)`` types of piece ``j`` of the sheet's curve (as :func:`.rows._end_types`)."""
    from ..statics.bending.solve import ONSET_TIE
    from ..statics.bending.structure import BRANCH_CONTACT

    contact = piece.branch == BRANCH_CONTACT
    if j == 0:
        start = TOP
    elif piece.p_lo_open:
        start = FLOOD
    elif (piece.branch, piece.p_lo) in folds:
        start = FOLD
    elif contact and piece.p_lo <= ONSET_TIE:  # theta -> 0 (stored as 0 or a tiny positive number)
        start = JUNCTION
    else:  # pragma: no cover - the structure cuts pieces only at these points
        raise RuntimeError(f"beta: piece {j} starts at no known point.")
    if piece.p_hi_open:
        end = FLOOD
    elif (piece.branch, piece.p_hi) in folds:
        end = FOLD
    elif not contact and following is not None and following.branch == BRANCH_CONTACT:
        end = FOLD if (BRANCH_CONTACT, following.p_lo) in folds else JUNCTION
    else:  # pragma: no cover
        raise RuntimeError(f"beta: piece {j} ends at no known point.")
    return start, end


def _top_radius(eqs, piece, hinf_max: float) -> float:
    """``R_M`` of the small-drop state at ``hinf_max`` (the root on the first piece)."""
    if not piece.h_hi < hinf_max:
        raise ValueError(
            f"`hinf_max` = {hinf_max:g} must exceed the end of the small-drop branch (H_inf = {piece.h_hi:g})."
        )
    return min(e.r_m for e in eqs if not e.contact and e.r_m <= piece.p_hi)
