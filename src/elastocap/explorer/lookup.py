"""Equilibria from the tabulated landscape: the reference implementation of the page's lookup.

The explorer page answers a click at ``(Gamma, H_inf)`` with the algorithm below, written in
JavaScript in ``explorer.js``; this module is the same algorithm in Python, step for step, so
that the tests can measure its accuracy against :func:`elastocap.statics.equilibria` and the
browser test can compare the page with it.

1. **Segment.**  The segment of :class:`~.landscape.Landscape` whose ``log Gamma`` span holds
   the point (a point in the ~1e-9 gap between two segments goes to the nearer one).
2. **Row at Gamma.**  Piece end heights and node values are interpolated in ``log Gamma`` by the
   4-point Lagrange polynomial on the neighbouring rows of that segment (fewer near its ends);
   rows of other segments -- another structure of the curve -- are never mixed in.
3. **Roots.**  Every piece whose two end heights bracket ``log H_inf`` holds exactly one
   equilibrium, so the number of equilibria changes exactly at the interpolated fold heights;
   its position ``x`` is found by bisection on the interpolated ``log H_inf(x)`` (or ``H_inf(x)``
   for a piece flagged ``linear_height``; :func:`position`).  A point shared by two pieces (a
   fold or the onset point hit exactly) is reported once, and a flooding end ``R_M = 1`` (the
   end of the curve, or either end of a piece of an island of contacting states) is not an
   equilibrium.
4. **Values.**  ``R_M, C, H_M, F`` at ``x`` by barycentric interpolation on the piece's
   Chebyshev-Lobatto nodes.

The membrane profile of an equilibrium follows from these numbers alone (:func:`profile`).
"""

from __future__ import annotations

import math

import numpy as np

from .interpolation import barycentric, barycentric_weights, lagrange_stencil
from .landscape import Landscape
from .rows import FLOOD, QUANTITIES, chebyshev_nodes

#: bisection steps for the position on a piece (2^-48 ~ 4e-15)
BISECTIONS = 48

__all__ = ["position", "row_at", "equilibria_at", "curve_at", "profile", "sheet_profile", "regime_columns"]


def _segment(land: Landscape, lg: float):
    best, dist = None, math.inf
    for seg in land.segments:
        a, b = seg.log_gamma[0], seg.log_gamma[-1]
        d = 0.0 if a <= lg <= b else min(abs(lg - a), abs(lg - b))
        if d < dist:
            best, dist = seg, d
    return best


def row_at(land: Landscape, gamma: float):
    """``(segment, heights, table)`` interpolated at ``gamma`` (steps 1-2 of the module
    docstring); ``table`` holds the logarithms of the quantities flagged in ``segment.log_scaled``."""
    g_lo, g_hi = land.gamma_range
    if not (g_lo * (1 - 1e-12) <= gamma <= g_hi * (1 + 1e-12)):
        raise ValueError(f"`gamma` must lie in [{g_lo:g}, {g_hi:g}], got {gamma!r}.")
    lg = math.log(gamma)
    seg = _segment(land, lg)
    idx, w = lagrange_stencil(seg.coordinate(seg.log_gamma), float(seg.coordinate(lg)))
    heights = np.tensordot(w, seg.heights[idx], axes=1)
    table = np.tensordot(w, seg.table[idx], axes=1)
    return seg, heights, table


def position(nodes, weights, heights, log_h: float, linear: bool = False) -> float:
    """The ``x`` in ``[0, 1]`` where the interpolated ``log H_inf`` of a piece equals ``log_h``
    (bisection on the sign change between the piece's ends, which must bracket it).

    ``linear``: the piece's ``H_inf`` is interpolated as it is, not in its logarithm
    (:attr:`~.landscape.PieceKind.linear_height`)."""
    lo, hi = 0.0, 1.0
    if heights[0] - log_h == 0.0:
        return 0.0
    if heights[-1] - log_h == 0.0:
        return 1.0
    values, target = (np.exp(heights), math.exp(log_h)) if linear else (heights, log_h)
    f_lo = values[0] - target
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        f = float(barycentric(nodes, weights, values, mid)) - target
        if (f > 0.0) == (f_lo > 0.0):
            lo, f_lo = mid, f
        else:
            hi = mid
    return 0.5 * (lo + hi)


def equilibria_at(land: Landscape, gamma: float, hinf: float) -> list[dict]:
    """The equilibria at ``(gamma, hinf)`` read off the landscape, sorted by ``R_M``.

    Each is a dict with ``r_m, c, h_m, force`` (:data:`~.landscape.QUANTITIES`), ``contact``,
    ``stable``, ``piece`` (index along the curve) and ``x`` (position on the piece).
    """
    if not (hinf > 0.0 and math.isfinite(hinf)):
        raise ValueError(f"`hinf` must be a positive number, got {hinf!r}.")
    seg, heights, table = row_at(land, gamma)
    nodes = chebyshev_nodes(land.nodes)
    weights = barycentric_weights(land.nodes)
    lh = math.log(hinf)
    out = []
    prev_end = None  # (piece index, matched at its x = 1)
    for j, kind in enumerate(seg.kinds):
        a, b = heights[j, 0], heights[j, -1]
        if not (min(a, b) <= lh <= max(a, b)):
            continue
        if (kind.end == FLOOD and lh == b) or (kind.start == FLOOD and lh == a):
            continue  # R_M = 1: flooded, not an equilibrium
        x = position(nodes, weights, heights[j], lh, kind.linear_height)
        if x == 0.0 and prev_end == (j - 1, True):
            continue  # the point shared with the previous piece, already reported
        q = barycentric(nodes, weights, table[j], x)
        q = np.where(seg.log_scaled[j], np.exp(q), q)
        eq = dict(zip(QUANTITIES, (float(v) for v in q)))
        eq["c"] = eq["c"] if kind.contact else 0.0
        eq.update(contact=kind.contact, stable=kind.stable, piece=j, x=x)
        out.append(eq)
        prev_end = (j, x == 1.0)
    out.sort(key=lambda e: e["r_m"])
    return out


def curve_at(land: Landscape, gamma: float, points: int = 48) -> list[dict]:
    """The equilibrium curve at ``gamma`` as one dict per piece: ``kind`` and arrays ``hinf``
    and the :data:`~.landscape.QUANTITIES` at ``points`` positions (clustered like the nodes)."""
    seg, heights, table = row_at(land, gamma)
    nodes = chebyshev_nodes(land.nodes)
    weights = barycentric_weights(land.nodes)
    xs = chebyshev_nodes(points)
    out = []
    for j, kind in enumerate(seg.kinds):
        q = np.array([barycentric(nodes, weights, table[j], float(x)) for x in xs]).T
        q = np.where(seg.log_scaled[j][:, None], np.exp(q), q)
        if kind.linear_height:
            hinf = np.array([barycentric(nodes, weights, np.exp(heights[j]), float(x)) for x in xs])
        else:
            hinf = np.exp([barycentric(nodes, weights, heights[j], float(x)) for x in xs])
        piece = {"kind": kind, "hinf": hinf}
        piece.update(zip(QUANTITIES, q))
        out.append(piece)
    return out


def profile(r, *, gamma: float, hinf: float, r_m: float, h_m: float, c: float):
    """Membrane height ``H(R)`` of an equilibrium from its ``R_M, H_M, C`` alone.

    Under the drop ``eq:EqlEqn`` gives ``H = Gamma R^2 / (2 H_M) + A log R + D``; without contact
    ``A = 0`` (regular centre), with contact ``H(C) = 0`` and ``H(R_M) = H_M`` fix ``A`` and
    ``D`` (whatever slope the membrane leaves the plate with), and ``H = 0`` on the contact disc.
    The dry annulus is the log profile through ``(R_M, H_M)`` and ``(1, H_inf)``.
    """
    r = np.asarray(r, dtype=float)
    k = gamma / (2.0 * h_m)
    if c > 0.0:
        a = (h_m - k * (r_m * r_m - c * c)) / math.log(r_m / c)
        with np.errstate(divide="ignore", invalid="ignore"):
            wet = k * (r * r - c * c) + a * np.log(np.where(r > 0.0, r, 1.0) / c)
        wet = np.where(r <= c, 0.0, wet)
    else:
        wet = h_m - k * (r_m * r_m - r * r)
    with np.errstate(divide="ignore"):
        dry = hinf + (h_m - hinf) * np.log(np.where(r > 0.0, r, 1.0)) / math.log(r_m)
    return np.where(r < r_m, wet, dry)


def sheet_profile(land: Landscape, gamma: float, eq: dict):
    """``(R, H)`` of an equilibrium ``eq`` of :func:`equilibria_at` on a landscape of a sheet with
    bending (its tables hold heights at the node radii, :mod:`.bending_rows`): the stored heights
    interpolated like the other quantities (4-point Lagrange in Gamma, barycentric along the
    piece), at the radii :func:`.bending_rows.profile_radii` of the interpolated ``R_M`` and ``C``;
    the page draws them joined by straight lines, with ``H = 0`` on the contact disc."""
    from .bending_rows import profile_radii

    lg = math.log(gamma)
    seg = _segment(land, lg)
    if seg.profiles is None:
        raise ValueError("`land` holds no sheet profiles (a membrane's landscape: use `profile`).")
    idx, w = lagrange_stencil(seg.coordinate(seg.log_gamma), float(seg.coordinate(lg)))
    table = np.tensordot(w, seg.profiles[idx, eq["piece"]], axes=1)  # (radii, nodes)
    h = barycentric(chebyshev_nodes(land.nodes), barycentric_weights(land.nodes), table, eq["x"])
    return profile_radii(eq["r_m"], eq["c"], table.shape[0] // 2), h


def regime_columns(land: Landscape, gammas, hinf_range) -> list[dict]:
    """The regime map (`fig:Multiple Solns`) from the landscape: runs of constant counts.

    For each ``gamma`` the clamp heights where the count changes are the piece end heights, so
    each column is cut there exactly; returns dicts ``gamma, bottom, top, n_noncontact,
    n_contact`` (``top``/``bottom`` in ``H_inf``, clipped to ``hinf_range``).
    """
    lo, hi = (math.log(h) for h in hinf_range)
    out = []
    for g in gammas:
        seg, heights, _ = row_at(land, float(g))
        ends = heights[:, [0, -1]]
        cuts = sorted({lo, hi, *(float(e) for e in ends.ravel() if lo < e < hi)})
        for a, b in zip(cuts[:-1], cuts[1:]):
            mid = 0.5 * (a + b)
            n_nc = n_c = 0
            for j, kind in enumerate(seg.kinds):
                if min(ends[j]) < mid < max(ends[j]):
                    n_c += kind.contact
                    n_nc += not kind.contact
            if out and out[-1]["gamma"] == g and (out[-1]["n_noncontact"], out[-1]["n_contact"]) == (n_nc, n_c):
                out[-1]["top"] = math.exp(b)
            else:
                out.append(
                    {
                        "gamma": float(g),
                        "bottom": math.exp(a),
                        "top": math.exp(b),
                        "n_noncontact": n_nc,
                        "n_contact": n_c,
                    }
                )
    return out
