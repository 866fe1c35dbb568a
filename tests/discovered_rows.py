"""The W = 0 equilibrium curve rediscovered from ``equilibria`` alone: an oracle for the explorer's rows.

The explorer tabulates the equilibrium curve at fixed ``Gamma`` from the statics' exact piece
structure (:func:`elastocap.explorer.rows.sample_row`, :mod:`elastocap.statics.structure`).
:func:`discover_row` finds the same curve without it, from the roots that
:func:`elastocap.statics.equilibria` returns at single clamp heights, assuming only what holds
for the paper's model (``W = 0``): the equilibria at fixed ``Gamma`` lie on one curve along which
``R_M`` increases (the non-contacting branch up to contact onset, then the contacting branch up
to flooding ``R_M = 1``), with ``H_inf`` continuous along it.  It assumes none of the closed
forms, fold counts or stability rules of the structure code, so where the two agree -- the
pieces, their kinds and stability, the fold, onset and flooding heights, the states along each
piece -- the structure is checked independently (``tests/test_explorer.py``).

Discovery
    The roots at a scan of ``H_inf`` values, sorted by ``R_M``, sample the curve.  Between two
    neighbours the curve passes through every ``H_inf`` between theirs (continuity), so probing
    there always adds a point in between; neighbours further apart in ``R_M`` than
    :data:`DISCOVERY_STEP` are bisected until they are not, which also finds fold pairs hidden
    between two scan heights (the three-solution band just above the cusp is narrow).  Each
    extremum of ``H_inf`` along the sorted points is then refined by bisection on the existence
    of roots between its neighbours -- the fold height to ~1e-15, the fold point as the mean of
    the two roots that merge there (error of order the bisection width) -- and each change of
    contact state by bisection on the state of the root between the two points.  Stability
    alternates at every fold (Maddocks), starting stable at the small drop.

Tabulation
    Each piece is sampled at ``m`` Chebyshev-Lobatto nodes, equally spaced in the curve
    parameter :func:`curve_parameter` (``log R_M``, plus ``C/R_M`` on contact), each node an
    equilibrium found by Brent's method in ``log H_inf``.  A three-solution band narrower than
    the discovery resolution (:data:`FLAT_STEP`, just above the cusp) is missed.

This was the explorer's own W = 0 tabulation up to version 0.2 (about 40 s for the page's
Gamma window against about 1 s from the structure).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from elastocap.explorer.rows import (
    FLOOD,
    FOLD,
    HINF_RANGE,
    JUNCTION,
    QUANTITIES,
    TOP,
    PieceKind,
    RowCurve,
    chebyshev_nodes,
)
from elastocap.statics import equilibria

__all__ = ["discover_row", "curve_parameter"]

#: no equilibrium is expected below this clamp height (the drop floods far above it)
HINF_FLOOR = 1e-3
#: clamp heights of the initial scan of one row
SCAN_POINTS = 64
#: neighbouring sorted roots further apart than this in R_M are bisected during discovery ...
DISCOVERY_STEP = 0.02
#: ... and so are those further apart than FLAT_STEP where the curve is flat (|d log H / d R_M|
#: below FLAT_SLOPE), where a narrow three-solution band can hide (just above the cusp)
FLAT_STEP = 0.002
FLAT_SLOPE = 0.5
#: bisection stops when the log H_inf bracket is this narrow (a few ulps)
LOG_H_TOL = 1e-15
#: at most this many discovery rounds (each halves every offending gap)
DISCOVERY_ROUNDS = 64
#: relative offsets probed on both sides of two roots of one height that straddle a fold
FOLD_PROBES = (1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12)


@dataclass(frozen=True)
class _Point:
    log_h: float
    r_m: float
    c: float
    h_m: float
    force: float
    contact: bool
    stable: bool

    def values(self):
        return (self.r_m, self.c, self.h_m, self.force)


class _Row:
    """Root bookkeeping for one ``gamma`` (each clamp height is solved once)."""

    def __init__(self, solve, gamma):
        self.solve, self.gamma, self.cache = solve, gamma, {}
        self.discovered: set[float] = set()  # heights probed by the scan and discovery

    def roots(self, log_h: float) -> list[_Point]:
        pts = self.cache.get(log_h)
        if pts is None:
            pts = [
                _Point(log_h, e.r_m, e.c, e.h_m, e.force, bool(e.contact), bool(e.stable))
                for e in self.solve(self.gamma, math.exp(log_h))
            ]
            self.cache[log_h] = pts
        return pts

    def between(self, log_h: float, r_lo: float, r_hi: float) -> list[_Point]:
        return [p for p in self.roots(log_h) if r_lo < p.r_m < r_hi]

    def points(self) -> list[_Point]:
        """Roots at the discovery heights, sorted by R_M (bisection points are left out: their
        R_M differ by round-off, which would scramble the order)."""
        return sorted((p for h in self.discovered for p in self.cache[h]), key=lambda p: p.r_m)

    def discover(self, log_h: float) -> None:
        self.roots(log_h)
        self.discovered.add(log_h)


def _lowest_height(row: _Row, log_top: float) -> float:
    """Smallest log H_inf with an equilibrium (flooding below it), by bisection."""
    lo, hi = math.log(HINF_FLOOR), log_top
    if row.roots(lo):
        raise ValueError(f"equilibria exist at H_inf = {HINF_FLOOR:g} for gamma = {row.gamma:g}.")
    if not row.roots(hi):
        raise ValueError(f"no equilibrium at H_inf = {math.exp(hi):g} for gamma = {row.gamma:g}.")
    while hi - lo > LOG_H_TOL * max(1.0, abs(hi)):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        lo, hi = (lo, mid) if row.roots(mid) else (mid, hi)
    return hi


def _discover(row: _Row, log_lo: float, log_top: float) -> None:
    """Probe clamp heights until neighbouring roots are close in R_M (module docstring).

    A pair of neighbours whose outer neighbours rise (or fall) towards both of them straddles an
    extremum of ``H_inf``; probing between their heights would only creep towards theirs, not
    towards the fold, so such pairs are left to :func:`_refine_fold`.
    """
    for lh in np.linspace(log_lo, log_top, SCAN_POINTS):
        row.discover(float(lh))
    probed_pairs = set()
    for _ in range(DISCOVERY_ROUNDS):
        pts = row.points()
        probes = set()
        for k in range(len(pts) - 1):
            a, b = pts[k], pts[k + 1]
            dr = b.r_m - a.r_m
            if dr <= FLAT_STEP or (dr <= DISCOVERY_STEP and abs(b.log_h - a.log_h) > FLAT_SLOPE * dr):
                continue
            before = a.log_h - pts[k - 1].log_h if k > 0 else 0.0
            after = pts[k + 2].log_h - b.log_h if k + 2 < len(pts) else 0.0
            if before * after < 0.0:
                continue  # straddles an extremum
            if abs(a.log_h - b.log_h) > LOG_H_TOL * max(1.0, abs(a.log_h)):
                probes.add(0.5 * (a.log_h + b.log_h))
            elif (a.r_m, b.r_m) not in probed_pairs:  # two roots of one height: a fold between
                probed_pairs.add((a.r_m, b.r_m))
                for d in FOLD_PROBES:
                    probes.update((a.log_h + d, a.log_h - d))
        probes = {p for p in probes if p not in row.discovered and log_lo <= p <= log_top}
        if not probes:
            return
        for p in probes:
            row.discover(p)


def _refine_fold(row: _Row, before: _Point, at: _Point, after: _Point, is_max: bool):
    """``(fold, corner)``: the fold between ``before`` and ``after`` near the extremal point ``at``
    (bisection), and whether it is the contact-onset corner."""
    r_lo, r_hi = before.r_m, after.r_m
    inside = at.log_h
    step = max(abs(at.log_h - before.log_h), abs(at.log_h - after.log_h), 1e-12)
    sign = 1.0 if is_max else -1.0
    outside = inside + sign * step
    for _ in range(80):
        if not row.between(outside, r_lo, r_hi):
            break
        inside, outside = outside, outside + sign * step
        step *= 2.0
    else:  # pragma: no cover - the curve between two roots is bounded in H_inf
        raise RuntimeError("fold refinement: no clamp height without roots found")
    while abs(outside - inside) > LOG_H_TOL * max(1.0, abs(inside)):
        mid = 0.5 * (inside + outside)
        if mid in (inside, outside):
            break
        if row.between(mid, r_lo, r_hi):
            inside = mid
        else:
            outside = mid
    pair = row.between(inside, r_lo, r_hi) or [at]
    vals = np.mean([p.values() for p in pair], axis=0)
    merging = pair if len(pair) > 1 else _merging_pair(row, inside, -sign, r_lo, r_hi) or pair
    if merging[0].contact != merging[-1].contact:
        # the two roots that merge lie on either side of contact onset: the extremum is the onset
        # point itself, where H_inf has a corner (its derivative is log-singular on the contacting
        # side) -- a fold at C = 0
        return _Point(inside, vals[0], 0.0, vals[2], vals[3], False, pair[0].stable), True
    return _Point(inside, *vals, pair[0].contact, pair[0].stable), False


def _merging_pair(row: _Row, log_h: float, towards: float, r_lo: float, r_hi: float) -> list[_Point]:
    """The two roots that merge at a fold found at ``log_h`` where only one root is left (the onset
    point, which equilibria() reports once): the roots a little way back from the fold height, on
    the side ``towards`` (+1: above), or [] if none are two."""
    for d in (1e-12, 1e-10, 1e-8, 1e-6):
        found = row.between(log_h + towards * d, r_lo, r_hi)
        if len(found) == 2:
            return found
    return []


def _refine_junction(row: _Row, a: _Point, b: _Point) -> _Point:
    """The contact-onset point between ``a`` (one contact state) and ``b`` (the other)."""
    while abs(a.log_h - b.log_h) > LOG_H_TOL * max(1.0, abs(a.log_h)):
        mid = 0.5 * (a.log_h + b.log_h)
        found = row.between(mid, a.r_m, b.r_m)
        if len(found) != 1 or mid in (a.log_h, b.log_h):
            break
        if found[0].contact == a.contact:
            a = found[0]
        else:
            b = found[0]
    nc = a if not a.contact else b
    return _Point(nc.log_h, nc.r_m, 0.0, nc.h_m, nc.force, False, nc.stable)


def _extrema(pts: list[_Point]):
    """Indices ``(i_before, i_at, i_after, is_max)`` of the local extrema of log H along ``pts``."""
    out = []
    n = len(pts)
    i = 1
    while i < n - 1:
        d1 = pts[i].log_h - pts[i - 1].log_h
        j = i
        while j < n - 1 and pts[j + 1].log_h == pts[j].log_h:  # a run of equal heights
            j += 1
        if j >= n - 1:
            break
        d2 = pts[j + 1].log_h - pts[j].log_h
        if d1 * d2 < 0.0:
            out.append((i - 1, i, j + 1, d1 > 0.0))
        i = j + 1
    return out


def discover_row(gamma: float, *, nodes: int = 24, hinf_max: float = HINF_RANGE[1]) -> RowCurve:
    """The W = 0 equilibrium curve at ``gamma`` for ``H_inf <= hinf_max``, discovered from
    :func:`elastocap.statics.equilibria` (module docstring), as the explorer's
    :class:`~elastocap.explorer.rows.RowCurve` (with nodes of its own, see :func:`curve_parameter`)."""
    if nodes < 4:
        raise ValueError("`nodes` must be at least 4.")
    row = _Row(equilibria, float(gamma))
    log_top = math.log(hinf_max)
    log_lo = _lowest_height(row, log_top)
    _discover(row, log_lo, log_top)
    pts = row.points()
    cuts = []  # (point, type)
    corners = []
    for i0, i, i1, is_max in _extrema(pts):
        fold, corner = _refine_fold(row, pts[i0], pts[i], pts[i1], is_max)
        cuts.append((fold, FOLD, corner))
        corners.append(corner)
    for a, b in zip(pts[:-1], pts[1:]):
        if a.contact == b.contact:
            continue
        inside = [(p, corner) for p, _, corner in cuts if a.r_m <= p.r_m <= b.r_m]
        if any(corner for _, corner in inside):
            continue  # the onset point is that fold
        if inside:  # a fold between them on one side of onset: bisect on the monotone side
            f = inside[0][0]
            a, b = (a, f) if f.contact == b.contact else (f, b)
        cuts.append((_refine_junction(row, a, b), JUNCTION, False))
    cuts.sort(key=lambda cut: cut[0].r_m)
    first = min(row.roots(log_top), key=lambda p: p.r_m)
    last = pts[-1]
    ends = [(first, TOP, False), *cuts, (last, FLOOD, False)]
    x = chebyshev_nodes(nodes)
    kinds, heights, values = [], [], []
    contact, stable = first.contact, first.stable
    for (pa, ta, corner), (pb, tb, _) in zip(ends[:-1], ends[1:]):
        # contact state and stability follow from the previous piece: stability changes at
        # every fold (Maddocks, as in elastocap.statics), the contact state at onset (which may
        # be a fold, a corner of H_inf); the first piece is the small drop's
        if ta != TOP:
            contact = contact != (ta == JUNCTION or corner)
            stable = stable != (ta == FOLD)
        if contact and ta in (JUNCTION, FOLD) and (ta == JUNCTION or corner):
            pa = _Point(pa.log_h, pa.r_m, 0.0, pa.h_m, pa.force, True, pa.stable)
        known = [pa, *(p for p in pts if pa.r_m < p.r_m < pb.r_m), pb]
        h = np.empty(nodes)
        vals = np.empty((len(QUANTITIES), nodes))
        p_a, p_b = curve_parameter(pa, contact), curve_parameter(pb, contact)
        for k in range(nodes):
            node = (
                pa
                if k == 0
                else pb
                if k == nodes - 1
                else _node_point(row, pa, pb, contact, p_a + (p_b - p_a) * float(x[k]), known)
            )
            if node is None:  # a piece that has (almost) vanished: a straight line
                h[k] = (1 - x[k]) * pa.log_h + x[k] * pb.log_h
                vals[:, k] = (1 - x[k]) * np.array(pa.values()) + x[k] * np.array(pb.values())
            else:
                h[k], vals[:, k] = node.log_h, node.values()
        if not contact:
            vals[1, :] = 0.0
        kinds.append(PieceKind(contact, stable, ta, tb))
        heights.append(h)
        values.append(vals)
    return RowCurve(float(gamma), tuple(kinds), np.array(heights), np.array(values))


def curve_parameter(point: _Point, contact: bool) -> float:
    """The tabulation parameter of a piece: ``log R_M`` without contact, ``s + log R_M`` with
    it (``s = C / R_M``).

    Both increase along the curve and the equilibrium is smooth in them: ``H_inf`` is quadratic
    in them at a fold; at contact onset, where ``R_M`` and ``H_inf`` move like ``s^2 log s``
    while ``C ~ s``, the ``s`` term dominates; towards flooding, where ``R_M ~ (1 - s)^(-2/3)``
    steepens, the ``log R_M`` term does.
    """
    return point.c / point.r_m + math.log(point.r_m) if contact else math.log(point.r_m)


def _node_point(row: _Row, pa: _Point, pb: _Point, contact: bool, target: float, known) -> _Point | None:
    """The root on the piece ``(pa, pb)`` whose curve parameter is ``target`` (Brent in log H)."""
    from scipy.optimize import brentq

    lo_r, hi_r = pa.r_m, pb.r_m
    if hi_r - lo_r < 1e-9:
        return None
    pk = sorted(known, key=lambda q: curve_parameter(q, contact))
    params = [curve_parameter(q, contact) for q in pk]
    i = int(np.clip(np.searchsorted(params, target), 1, len(pk) - 1))
    a, b = pk[i - 1], pk[i]
    fixed = {a.log_h: params[i - 1] - target, b.log_h: params[i] - target}
    found = {}

    def f(lh):
        if lh in fixed:
            return fixed[lh]
        roots = row.between(lh, lo_r, hi_r)
        if len(roots) != 1:
            raise _NoRoot
        found[lh] = roots[0]
        return curve_parameter(roots[0], contact) - target

    if fixed[a.log_h] == 0.0:
        return a
    if fixed[b.log_h] == 0.0:
        return b
    try:
        lh = brentq(f, a.log_h, b.log_h, xtol=1e-14, rtol=8.9e-16, maxiter=200)
        if lh not in found:
            f(lh)
    except (_NoRoot, ValueError):
        return None
    return found.get(lh, a if lh == a.log_h else b)


class _NoRoot(Exception):
    """No unique root inside a piece at a probed height (round-off on a vanishing piece)."""
