"""The equilibrium landscape tabulated for the explorer: branch curves at many deformabilities.

Without solid-solid adhesion (``W = 0``, the paper's model) the equilibria at fixed ``Gamma``
form one curve along which the meniscus radius ``R_M`` increases monotonically (the
non-contacting branch from a vanishing drop up to contact onset, then the contacting branch up
to flooding ``R_M = 1``); ``H_inf`` is a function along it whose extrema are the saddle-node
folds.  :func:`sample_row` discovers that curve from :func:`elastocap.statics.equilibria` alone
and cuts it into **pieces** on which ``H_inf`` is monotone and the contact state constant: the
cuts are the folds and the contact-onset junction.  With adhesion (``W > 0``) the curve has
corners, non-monotone ``R_M``, up to five pieces over one clamp height and islands of contact;
its rows come from the statics' own piece structure instead (:mod:`.adhesive`), and are
explicit and cheap enough for the rows in ``Gamma`` to be placed adaptively (:func:`_refine`).

Discovery
    The roots at a scan of ``H_inf`` values, sorted by ``R_M``, sample the curve.  Between two
    neighbours the curve passes through every ``H_inf`` between theirs (continuity), so probing
    there always adds a point in between; neighbours further apart in ``R_M`` than
    :data:`DISCOVERY_STEP` are bisected until they are not, which also finds fold pairs hidden
    between two scan heights (the three-solution band just above the cusp is narrow).  Each
    extremum of ``H_inf`` along the sorted points is then refined by bisection on the existence
    of roots between its neighbours -- the fold height to ~1e-15, the fold point as the mean of
    the two roots that merge there (error of order the bisection width) -- and each change of
    contact state by bisection on the state of the root between the two points.

Tabulation
    Each piece is sampled at ``m`` Chebyshev-Lobatto nodes, equally spaced in the curve
    parameter :func:`curve_parameter` (``log R_M``, plus ``C/R_M`` on contact), each node an
    equilibrium found by Brent's method in ``log H_inf``.  Stored per node: ``log H_inf`` and
    ``R_M, C, H_M, F``.  The end nodes are the exact fold, onset and flooding points, so the
    number of equilibria at a given ``H_inf`` is the number of pieces whose end heights bracket
    it, and it changes exactly at the tabulated fold heights (:mod:`.lookup`).

Across ``Gamma`` (:func:`build_landscape`)
    Rows whose pieces have the same kinds in the same order (their **signature**) form a
    segment; a lookup interpolates only within a segment.  Where the signature changes --
    contact first exists (``Gamma = 8/pi^2``), the folds are born at the cusp, a fold crosses the
    contact-onset junction -- the change is located by bisection in ``Gamma`` (each of several
    changes between two grid rows in turn) and rows are added on both sides of it, clustered
    towards it.  With adhesion, rows are then added between neighbours wherever the
    interpolant misses a row sampled in between (:func:`_refine`).

The discovery of :func:`sample_row` assumes none of the paper's closed forms (it checks the
statics' structure code independently at ``W = 0``); :func:`build_landscape` takes ``W > 0``
when :func:`~elastocap.statics.equilibria` supports it (:func:`supports_adhesion`).
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Landscape", "Segment", "PieceKind", "RowCurve", "sample_row", "build_landscape",
           "supports_adhesion", "equilibria_solver", "chebyshev_nodes", "curve_parameter",
           "QUANTITIES", "GAMMA_RANGE", "HINF_RANGE"]

#: tabulated quantities of every equilibrium, in this order (``eq:AdhesForce`` for the force)
QUANTITIES = ("r_m", "c", "h_m", "force")
#: the explorer's window, that of fig:Multiple Solns
GAMMA_RANGE = (1e-2, 1e5)
HINF_RANGE = (0.3, 300.0)
#: no equilibrium is expected below this clamp height (the drop floods far above it)
HINF_FLOOR = 1e-3
#: piece end types; "top" is the cut at the largest tabulated H_inf, "flood" is R_M -> 1
TOP, FOLD, JUNCTION, FLOOD = "top", "fold", "junction", "flood"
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
#: Gamma-bisection width for a change of signature (relative)
TRANSITION_TOL = 1e-9
#: rows within this distance in log Gamma of a segment's start locate the birth of a piece
BIRTH_FIT_WIDTH = 0.03
#: adaptive rows (W > 0, :func:`_refine`): a row is added where the interpolant misses a sampled
#: row's quantities by more than this (in their logarithms; C relative to R_M), over at most
#: REFINE_ROUNDS halvings of a row interval, down to REFINE_MIN_STEP in log Gamma
REFINE_TOL = 1e-5
#: ... and the heights (log H_inf) by more than this: next to a fold the states move like the
#: square root of the distance to the fold height, which must be as exact as its float32 copy
REFINE_HEIGHT_TOL = 3e-7
REFINE_ROUNDS = 12
REFINE_MIN_STEP = 1e-7
#: relative offsets of the rows added on both sides of a change of signature
TRANSITION_ROWS = (3e-1, 1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 1e-4, 1e-5, 1e-6)
#: ... when rows are placed adaptively (:func:`_refine` adds what the interpolation needs)
REFINED_TRANSITION_ROWS = (1e-2, 1e-4, 1e-6)


# --------------------------------------------------------------------------- solver access
def supports_adhesion(solve=None) -> bool:
    """True if :func:`elastocap.statics.equilibria` (or ``solve``) takes an ``adhesion`` argument."""
    if solve is None:
        from ..statics import equilibria as solve
    try:
        params = inspect.signature(solve).parameters
    except (TypeError, ValueError):
        return False
    return "adhesion" in params or any(p.kind is p.VAR_KEYWORD for p in params.values())


def equilibria_solver(adhesion: float = 0.0):
    """``solve(gamma, hinf) -> list[Equilibrium]`` for the solid-solid adhesion ``adhesion`` = W.

    ``W = 0`` is the paper's model and calls :func:`~elastocap.statics.equilibria` as it is; a
    positive ``W`` needs an ``equilibria`` that accepts ``adhesion`` (:func:`supports_adhesion`).
    """
    from ..statics import equilibria

    adhesion = float(adhesion)
    if not math.isfinite(adhesion) or adhesion < 0.0:
        raise ValueError(f"`adhesion` must be a finite number >= 0, got {adhesion!r}.")
    if adhesion == 0.0:
        return equilibria
    if not supports_adhesion(equilibria):
        raise ValueError("`adhesion` > 0 needs elastocap.statics.equilibria(gamma, hinf, adhesion=W), "
                         "which this version does not provide; use adhesion = 0.")

    def solve(gamma, hinf):
        return equilibria(gamma, hinf, adhesion=adhesion)

    return solve


# --------------------------------------------------------------------------- piece geometry
def chebyshev_nodes(m: int) -> np.ndarray:
    """Chebyshev-Lobatto nodes ``x_k = (1 - cos(pi k/(m-1)))/2`` on ``[0, 1]``."""
    return 0.5 * (1.0 - np.cos(np.pi * np.arange(m) / (m - 1)))


# --------------------------------------------------------------------------- one row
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


@dataclass
class RowCurve:
    """The equilibrium curve at one ``gamma``: pieces, their end heights and node values.

    ``heights[j, k]`` is ``log H_inf`` and ``values[j, q, k]`` quantity ``QUANTITIES[q]`` of
    piece ``j`` at node ``k``.
    """

    gamma: float
    kinds: tuple[PieceKind, ...]
    heights: np.ndarray
    values: np.ndarray
    calls: int = 0

    @property
    def signature(self) -> tuple[PieceKind, ...]:
        return self.kinds


class _Row:
    """Root bookkeeping for one ``gamma`` (each clamp height is solved once)."""

    def __init__(self, solve, gamma):
        self.solve, self.gamma, self.cache = solve, gamma, {}
        self.discovered: set[float] = set()  # heights probed by the scan and discovery

    def roots(self, log_h: float) -> list[_Point]:
        pts = self.cache.get(log_h)
        if pts is None:
            pts = [_Point(log_h, e.r_m, e.c, e.h_m, e.force, bool(e.contact), bool(e.stable))
                   for e in self.solve(self.gamma, math.exp(log_h))]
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
    if pair[0].contact != pair[-1].contact:
        # the two roots that merge lie on either side of contact onset: the extremum is the
        # onset point itself, where H_inf has a corner (its derivative is log-singular on the
        # contacting side) -- a fold at C = 0
        return _Point(inside, vals[0], 0.0, vals[2], vals[3], False, pair[0].stable), True
    return _Point(inside, *vals, pair[0].contact, pair[0].stable), False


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


def sample_row(gamma: float, *, adhesion: float = 0.0, nodes: int = 24,
               hinf_max: float = HINF_RANGE[1], solve=None) -> RowCurve:
    """Tabulate the equilibrium curve at ``gamma`` for ``H_inf <= hinf_max`` (module docstring).

    Parameters
    ----------
    gamma : float
        Deformability (``eq:DimlessVars``).
    adhesion : float
        Solid-solid adhesion W: only 0, the paper's model, whose curve this discovery assumes
        (``R_M`` increasing along it); ``W > 0`` is tabulated by
        :func:`.adhesive.sample_structured_row`, which :func:`build_landscape` picks.
    nodes : int
        Chebyshev-Lobatto nodes per piece.
    hinf_max : float
        Largest tabulated clamp height (the "top" end of the first piece).
    solve : callable, optional
        ``solve(gamma, hinf)`` returning equilibria of a curve of that kind; default
        :func:`equilibria_solver`.
    """
    if nodes < 4:
        raise ValueError("`nodes` must be at least 4.")
    if adhesion != 0.0:
        raise ValueError("`adhesion` must be 0 here: with W > 0 use adhesive.sample_structured_row "
                         "(build_landscape picks it).")
    row = _Row(solve or equilibria_solver(adhesion), float(gamma))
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
            node = pa if k == 0 else pb if k == nodes - 1 else \
                _node_point(row, pa, pb, contact, p_a + (p_b - p_a) * float(x[k]), known)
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
    return RowCurve(float(gamma), tuple(kinds), np.array(heights), np.array(values), len(row.cache))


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


# --------------------------------------------------------------------------- all rows
@dataclass
class Segment:
    """Consecutive rows with one signature: ``kinds``, ``log_gamma`` (rows,), ``heights``
    (rows, pieces, nodes) -- ``log H_inf`` at the nodes -- and ``values`` (rows, pieces,
    quantities, nodes).

    ``log_scaled[j, q]`` says whether quantity ``q`` of piece ``j`` is interpolated in its
    logarithm (``table``): ``R_M``, ``H_M`` and the force, which are positive and vary over
    decades (the force ``~ 2/H_inf^2`` of a small drop); ``C`` is interpolated as it is (it
    vanishes at onset, where its relative error is ill-conditioned whatever the scaling).
    """

    kinds: tuple[PieceKind, ...]
    log_gamma: np.ndarray
    heights: np.ndarray
    values: np.ndarray

    def __post_init__(self):
        # a piece born at the first row (the middle piece at the cusp) grows like the square
        # root of the distance in Gamma: interpolate in that square root there (:meth:`coordinate`)
        self.origin = self.log_gamma[0]
        self.sqrt_start = False
        if len(self.log_gamma) > 2:
            r_m = self.values[:, :, QUANTITIES.index("r_m")]
            span = np.abs(r_m[..., -1] - r_m[..., 0])  # (rows, pieces)
            born = np.flatnonzero(span[0] < 0.1 * span[-1])
            if born.size:
                self.sqrt_start = True
                self.origin = self._birth(span[:, born[0]])
        positive = np.all(self.values > 0.0, axis=(0, 3))
        positive[:, QUANTITIES.index("c")] = False
        self.log_scaled = positive
        self.table = np.where(positive[None, :, :, None],
                              np.log(np.where(self.values > 0.0, self.values, 1.0)), self.values)

    def _birth(self, span) -> float:
        """``log Gamma`` where a piece born near the first row has zero length: ``span^2`` is
        linear in Gamma there (square-root birth at the cusp); the discovery resolves the
        new piece only once it is a little longer, so the first row can lie just after it."""
        lg0 = self.log_gamma[0]
        if span[0] < 1e-6:
            return lg0
        near = np.flatnonzero(self.log_gamma - lg0 <= BIRTH_FIT_WIDTH)
        if near.size < 2:
            return lg0
        slope, intercept = np.polyfit(self.log_gamma[near] - lg0, span[near] ** 2, 1)
        return lg0 - intercept / slope if slope > 0 and intercept > 0 else lg0

    def coordinate(self, log_gamma):
        """The interpolation coordinate in Gamma: ``log Gamma``, or ``sqrt(log Gamma - origin)``
        when a piece is born at the segment's start (``sqrt_start``, ``origin`` from
        :meth:`_birth`): the fold radii move like ``sqrt(Gamma - Gamma_cusp)`` and the tabulated
        values are smooth in that square root (as in any smooth function of Gamma)."""
        lg = np.asarray(log_gamma, dtype=float)
        if not self.sqrt_start:
            return lg
        return np.sqrt(np.maximum(lg - self.origin, 0.0))


@dataclass
class Landscape:
    """The tabulated equilibrium landscape for one adhesion W: segments ordered in Gamma."""

    adhesion: float
    nodes: int
    hinf_max: float
    segments: list[Segment]
    calls: int = 0

    @property
    def rows(self) -> int:
        return sum(len(s.log_gamma) for s in self.segments)

    @property
    def gamma_range(self) -> tuple[float, float]:
        return float(np.exp(self.segments[0].log_gamma[0])), float(np.exp(self.segments[-1].log_gamma[-1]))


def _transition(sample, row_a: RowCurve, row_b: RowCurve):
    """Rows at both sides of the first signature change after ``row_a`` towards ``row_b``
    (bisection; ``row_b`` may have a signature of its own beyond a second change)."""
    while math.log(row_b.gamma / row_a.gamma) > TRANSITION_TOL:
        mid = sample(math.sqrt(row_a.gamma * row_b.gamma))
        if mid.signature == row_a.signature:
            row_a = mid
        else:
            row_b = mid
    return row_a, row_b


def build_landscape(*, adhesion: float = 0.0, gamma_range=GAMMA_RANGE, rows_per_decade: int = 24,
                    nodes: int = 24, hinf_max: float = HINF_RANGE[1], refine: bool | None = None,
                    progress=None) -> Landscape:
    """Tabulate the landscape on a log-Gamma grid with exact segment breaks (module docstring).

    Parameters
    ----------
    adhesion : float
        Solid-solid adhesion W (:func:`equilibria_solver`).
    gamma_range : (float, float)
        Deformabilities covered.
    rows_per_decade : int
        Uniform rows per decade of Gamma (rows are added around each change of signature).
    nodes : int
        Chebyshev-Lobatto nodes per piece.
    refine : bool, optional
        Add rows where the interpolation in Gamma misses a row sampled between two neighbours
        (:func:`_refine`); default True: with adhesion the lower contacting fold runs out of
        ``s ~ 1e-12`` like ``exp(-c / (Gamma - Gamma_corner))``, faster than any fixed grid
        follows, and at W = 0 the folds just above the cusp and where the upper fold meets
        contact onset were off by up to 5e-3 without it (7e-4 with it, ``benchmarks/explorer.py``;
        the W = 0 tables took 37.5 s instead of 15.6 s, measured side by side on a loaded machine).
    progress : callable(done, total), optional
        Called after each grid row.
    """
    g_lo, g_hi = (float(g) for g in gamma_range)
    if not (0.0 < g_lo < g_hi and math.isfinite(g_hi)):
        raise ValueError("`gamma_range` must be two increasing positive numbers.")
    if rows_per_decade < 2:
        raise ValueError("`rows_per_decade` must be at least 2.")
    solve = equilibria_solver(adhesion)
    calls = 0

    def sample(g):
        nonlocal calls
        if adhesion > 0.0:
            from .adhesive import sample_structured_row

            r = sample_structured_row(g, adhesion, nodes=nodes, hinf_max=hinf_max)
        else:
            r = sample_row(g, nodes=nodes, hinf_max=hinf_max, solve=solve)
        calls += r.calls
        return r

    if refine is None:
        refine = True
    offsets = REFINED_TRANSITION_ROWS if refine else TRANSITION_ROWS
    n = max(2, int(math.ceil(rows_per_decade * math.log10(g_hi / g_lo))) + 1)
    grid = np.geomspace(g_lo, g_hi, n)
    rows = []
    for k, g in enumerate(grid):
        rows.append(sample(float(g)))
        if progress is not None:
            progress(k + 1, n)
    out: list[RowCurve] = [rows[0]]
    for prev, cur in zip(rows[:-1], rows[1:]):
        row = prev
        while cur.signature != row.signature:  # one or more changes between two grid rows
            left, right = _transition(sample, row, cur)
            gt = math.sqrt(left.gamma * right.gamma)
            extra = [sample(gt * math.exp(-d)) for d in reversed(offsets) if gt * math.exp(-d) > row.gamma]
            out.extend(sorted((r for r in extra if r.signature == row.signature), key=lambda r: r.gamma))
            out.append(left)
            out.append(right)
            row = right
            more = [sample(gt * math.exp(d)) for d in offsets if gt * math.exp(d) < cur.gamma]
            for r in sorted(more, key=lambda r: r.gamma):  # up to the next change, if any
                if r.signature != right.signature:
                    break
                out.append(r)
                row = r
        out.append(cur)
    segments = []
    for r in out:
        if segments and segments[-1][0].signature == r.signature:
            segments[-1].append(r)
        else:
            segments.append([r])
    if refine:
        segments = [_refine(sample, rs) for rs in segments]
    segs = [_segment_of(rs) for rs in segments]
    return Landscape(float(adhesion), nodes, float(hinf_max), segs, calls)


def _segment_of(rows: list[RowCurve]) -> Segment:
    return Segment(rows[0].kinds, np.log([r.gamma for r in rows]), np.array([r.heights for r in rows]),
                   np.array([r.values for r in rows]))


def _refine(sample, rows: list[RowCurve]) -> list[RowCurve]:
    """Rows of one segment, with a row added between two neighbours wherever the interpolant of the
    others misses the row sampled there by more than :data:`REFINE_TOL` (:func:`_misses`), until
    none does (at most :data:`REFINE_ROUNDS` halvings)."""
    passed = set()
    for _ in range(REFINE_ROUNDS):
        seg = _segment_of(rows)
        added = []
        for a, b in zip(rows[:-1], rows[1:]):
            if (a.gamma, b.gamma) in passed or math.log(b.gamma / a.gamma) < REFINE_MIN_STEP:
                continue
            mid = sample(math.sqrt(a.gamma * b.gamma))
            if mid.signature == a.signature and _misses(seg, mid):
                added.append(mid)
            else:
                passed.add((a.gamma, b.gamma))
        if not added:
            break
        rows = sorted(rows + added, key=lambda r: r.gamma)
    return rows


def _misses(seg: Segment, row: RowCurve) -> bool:
    """Whether the segment's interpolant at the Gamma of ``row`` (the lookup's 4-point Lagrange
    rule) misses it: by more than :data:`REFINE_HEIGHT_TOL` in ``log H_inf``, or more than
    :data:`REFINE_TOL` in the logarithms of the log-scaled quantities or in ``C / R_M``."""
    from .lookup import lagrange_stencil

    lg = math.log(row.gamma)
    idx, w = lagrange_stencil(seg.coordinate(seg.log_gamma), float(seg.coordinate(lg)))
    heights = np.tensordot(w, seg.heights[idx], axes=1)
    table = np.tensordot(w, seg.table[idx], axes=1)
    positive = row.values > 0.0
    exact = np.where(seg.log_scaled[:, :, None] & positive, np.log(np.where(positive, row.values, 1.0)),
                     row.values)
    diff = np.abs(table - exact)
    c = QUANTITIES.index("c")
    diff[:, c, :] /= row.values[:, QUANTITIES.index("r_m"), :]
    return bool(np.max(np.abs(heights - row.heights)) > REFINE_HEIGHT_TOL or np.max(diff) > REFINE_TOL)
