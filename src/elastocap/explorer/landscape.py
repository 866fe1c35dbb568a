"""The equilibrium landscape tabulated for the explorer: rows of branch curves at many deformabilities.

A row (:func:`.rows.sample_row`) is the equilibrium curve at one ``Gamma`` cut into the pieces of
the statics' exact structure (:mod:`elastocap.statics.structure`), each piece at ``m``
Chebyshev-Lobatto nodes.  :func:`build_landscape` places the rows in ``Gamma``:

* a uniform grid of ``rows_per_decade`` rows per decade;
* where the **signature** of a row (the kinds of its pieces, in order) changes -- contact first
  exists (``Gamma = 8/pi^2``), the folds are born at the cusp, a fold crosses the contact-onset
  junction, with adhesion the island, the corners and five equilibria -- the change is located by
  bisection in ``Gamma`` (each of several changes between two grid rows in turn, to
  :data:`TRANSITION_TOL`) and rows are added on both sides of it, clustered towards it;
* then, within each run of rows of one signature (a :class:`Segment`), rows are added between
  neighbours wherever the interpolant of the others misses a row sampled in between
  (:func:`_refine`): next to the cusp and where a fold meets contact onset the states move like
  the square root of the distance in ``Gamma``, and with adhesion the lower contacting fold runs
  out of ``s ~ 1e-12`` like ``exp(-c / (Gamma - Gamma_corner))``, faster than any fixed grid follows.

A lookup (:mod:`.lookup`) interpolates only within a segment.  Every row is explicit in the
branch parameters (no root solving but one per row), so the whole page's window costs about a
second per adhesion ``W`` (``benchmarks/explorer.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .bending_rows import bending_signature, sample_bending_row
from .interpolation import lagrange_stencil
from .rows import GAMMA_RANGE, HINF_RANGE, QUANTITIES, PieceKind, RowCurve, sample_row

__all__ = ["Landscape", "Segment", "build_landscape"]

#: Gamma-bisection width for a change of signature (relative)
TRANSITION_TOL = 1e-9
#: adaptive rows (:func:`_refine`): a row is added where the interpolant misses a sampled row's
#: quantities by more than this (in their logarithms; C relative to R_M), over at most
#: REFINE_ROUNDS halvings of a row interval, down to REFINE_MIN_STEP in log Gamma
REFINE_TOL = 1e-5
#: ... and the heights (log H_inf) by more than this: next to a fold the states move like the
#: square root of the distance to the fold height, which must be as exact as its float32 copy
REFINE_HEIGHT_TOL = 3e-7
REFINE_ROUNDS = 12
#: ... for a sheet with bending (coarser tables); its heights as strictly, or next to a fold the
#: states move like the square root of their error
BENDING_REFINE_TOL, BENDING_REFINE_HEIGHT_TOL = 5e-4, 1e-6
REFINE_MIN_STEP = 1e-7
#: relative offsets of the rows added on both sides of a change of signature
TRANSITION_ROWS = (3e-1, 1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 1e-4, 1e-5, 1e-6)
#: ... when rows are placed adaptively (:func:`_refine` adds what the interpolation needs)
REFINED_TRANSITION_ROWS = (1e-2, 1e-4, 1e-6)
#: ... for a sheet with bending (no adaptive rows): spaced by at most ~3 up to 1e-3, so that the
#: 4-point stencil of a point away from the change never spans rows 1e-4 apart beside rows 0.1
#: apart (whose weights amplify the float32 rounding of the tables ~1e4 times)
BENDING_TRANSITION_ROWS = (1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 1e-4, 1e-6)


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
    #: a sheet with bending: heights (rows, pieces, radii, nodes) of :func:`.bending_rows.profile_radii`
    profiles: np.ndarray | None = None

    def __post_init__(self):
        # a piece born at the first row (the middle piece at the cusp) grows like the square
        # root of the distance in Gamma: interpolate in that square root there (:meth:`coordinate`)
        self.origin = self.log_gamma[0]
        self.sqrt_start = False
        if len(self.log_gamma) > 2:
            r_m = self.values[:, :, QUANTITIES.index("r_m")]
            span = np.abs(r_m[..., -1] - r_m[..., 0])  # (rows, pieces)
            born = np.flatnonzero(span[0] < 0.1 * span[-1])
            self.sqrt_start = bool(born.size)
        positive = np.all(self.values > 0.0, axis=(0, 3))
        positive[:, QUANTITIES.index("c")] = False
        self.log_scaled = positive
        self.table = np.where(
            positive[None, :, :, None], np.log(np.where(self.values > 0.0, self.values, 1.0)), self.values
        )

    def coordinate(self, log_gamma):
        """The interpolation coordinate in Gamma: ``log Gamma``, or ``sqrt(log Gamma - origin)``
        when a piece is born at the segment's start (``sqrt_start``; ``origin``, the first row, lies
        within :data:`TRANSITION_TOL` of the birth): the fold radii move like
        ``sqrt(Gamma - Gamma_cusp)`` and the tabulated values are smooth in that square root (as in
        any smooth function of Gamma)."""
        lg = np.asarray(log_gamma, dtype=float)
        if not self.sqrt_start:
            return lg
        return np.sqrt(np.maximum(lg - self.origin, 0.0))


@dataclass
class Landscape:
    """The tabulated equilibrium landscape for one adhesion W (or one bending stiffness beta at
    W = 0): segments ordered in Gamma."""

    adhesion: float
    nodes: int
    hinf_max: float
    segments: list[Segment]
    bending: float = 0.0

    @property
    def rows(self) -> int:
        return sum(len(s.log_gamma) for s in self.segments)

    @property
    def gamma_range(self) -> tuple[float, float]:
        return float(np.exp(self.segments[0].log_gamma[0])), float(np.exp(self.segments[-1].log_gamma[-1]))


def _transition(sample, row_a: RowCurve, row_b: RowCurve, signature=None):
    """Rows at both sides of the first signature change after ``row_a`` towards ``row_b``
    (bisection; ``row_b`` may have a signature of its own beyond a second change).

    ``signature(gamma)``, when given, is the signature of the row at ``gamma`` without its nodes:
    the bisection uses it and samples only the two rows it ends on."""
    if signature is not None:
        g_a, g_b = row_a.gamma, row_b.gamma
        while math.log(g_b / g_a) > TRANSITION_TOL:
            mid = math.sqrt(g_a * g_b)
            if signature(mid) == row_a.signature:
                g_a = mid
            else:
                g_b = mid
        return (row_a if g_a == row_a.gamma else sample(g_a)), (row_b if g_b == row_b.gamma else sample(g_b))
    while math.log(row_b.gamma / row_a.gamma) > TRANSITION_TOL:
        mid = sample(math.sqrt(row_a.gamma * row_b.gamma))
        if mid.signature == row_a.signature:
            row_a = mid
        else:
            row_b = mid
    return row_a, row_b


def build_landscape(
    *,
    adhesion: float = 0.0,
    gamma_range=GAMMA_RANGE,
    rows_per_decade: int = 24,
    nodes: int = 24,
    hinf_max: float = HINF_RANGE[1],
    refine: bool = True,
    bending: float = 0.0,
    progress=None,
) -> Landscape:
    """Tabulate the landscape on a log-Gamma grid with exact segment breaks (module docstring).

    Parameters
    ----------
    adhesion : float
        Solid-solid work of adhesion ``W >= 0`` (0: the paper's model).
    gamma_range : (float, float)
        Deformabilities covered.
    rows_per_decade : int
        Uniform rows per decade of Gamma (rows are added around each change of signature).
    nodes : int
        Chebyshev-Lobatto nodes per piece.
    hinf_max : float
        Largest tabulated clamp height.
    refine : bool
        Add rows where the interpolation in Gamma misses a row sampled between two neighbours
        (:func:`_refine`; default True).  Without it, the folds just above the cusp and where the
        upper fold meets contact onset are off by up to 5e-3 at W = 0 (``benchmarks/explorer.py``).
    bending : float
        The sheet's bending stiffness ``beta`` (0: the membrane); ``beta > 0`` only at ``W = 0``,
        rows from :func:`.bending_rows.sample_bending_row` (with the node profiles) and
        :data:`BENDING_TRANSITION_ROWS` at each change; with ``refine``, to the looser
        :data:`BENDING_REFINE_TOL` (the page does not: it costs ~5 times more).
    progress : callable(done, total), optional
        Called after each grid row.
    """
    g_lo, g_hi = (float(g) for g in gamma_range)
    if not (0.0 < g_lo < g_hi and math.isfinite(g_hi)):
        raise ValueError("`gamma_range` must be two increasing positive numbers.")
    if rows_per_decade < 2:
        raise ValueError("`rows_per_decade` must be at least 2.")
    adhesion, bending = float(adhesion), float(bending)
    if bending and adhesion:
        raise ValueError("`bending` > 0 is tabulated at `adhesion` = 0 only.")

    def sample(g):
        if bending:
            return sample_bending_row(g, bending, nodes=nodes, hinf_max=hinf_max)
        return sample_row(g, adhesion, nodes=nodes, hinf_max=hinf_max)

    n = max(2, int(math.ceil(rows_per_decade * math.log10(g_hi / g_lo))) + 1)
    rows = []
    for k, g in enumerate(np.geomspace(g_lo, g_hi, n)):
        rows.append(sample(float(g)))
        if progress is not None:
            progress(k + 1, n)
    signature = (lambda g: bending_signature(g, bending)) if bending else None
    offsets = BENDING_TRANSITION_ROWS if bending else REFINED_TRANSITION_ROWS if refine else TRANSITION_ROWS
    rows = _with_transitions(sample, rows, offsets, signature)
    segments = []
    for r in rows:
        if segments and segments[-1][0].signature == r.signature:
            segments[-1].append(r)
        else:
            segments.append([r])
    if refine:
        tols = (BENDING_REFINE_TOL, BENDING_REFINE_HEIGHT_TOL) if bending else (REFINE_TOL, REFINE_HEIGHT_TOL)
        segments = [_refine(sample, rs, tols) for rs in segments]
    return Landscape(adhesion, nodes, float(hinf_max), [_segment_of(rs) for rs in segments], bending)


def _with_transitions(sample, rows: list[RowCurve], offsets, signature=None) -> list[RowCurve]:
    """The grid ``rows`` with, at every change of signature between two of them, the rows on both
    sides of it (:func:`_transition`) and rows at the relative ``offsets`` from it."""
    out: list[RowCurve] = [rows[0]]
    for prev, cur in zip(rows[:-1], rows[1:]):
        row = prev
        while cur.signature != row.signature:  # one or more changes between two grid rows
            left, right = _transition(sample, row, cur, signature)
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
    return out


def _segment_of(rows: list[RowCurve]) -> Segment:
    profiles = None if rows[0].profiles is None else np.array([r.profiles for r in rows])
    return Segment(
        rows[0].kinds,
        np.log([r.gamma for r in rows]),
        np.array([r.heights for r in rows]),
        np.array([r.values for r in rows]),
        profiles,
    )


def _refine(sample, rows: list[RowCurve], tols=(REFINE_TOL, REFINE_HEIGHT_TOL)) -> list[RowCurve]:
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
            if mid.signature == a.signature and _misses(seg, mid, *tols):
                added.append(mid)
            else:
                passed.add((a.gamma, b.gamma))
        if not added:
            break
        rows = sorted(rows + added, key=lambda r: r.gamma)
    return rows


def _misses(seg: Segment, row: RowCurve, tol: float = REFINE_TOL, height_tol: float = REFINE_HEIGHT_TOL) -> bool:
    """Whether the segment's interpolant at the Gamma of ``row`` (the lookup's 4-point Lagrange
    rule) misses it: by more than :data:`REFINE_HEIGHT_TOL` in ``log H_inf``, or more than
    :data:`REFINE_TOL` in the logarithms of the log-scaled quantities or in ``C / R_M``."""
    lg = math.log(row.gamma)
    idx, w = lagrange_stencil(seg.coordinate(seg.log_gamma), float(seg.coordinate(lg)))
    heights = np.tensordot(w, seg.heights[idx], axes=1)
    table = np.tensordot(w, seg.table[idx], axes=1)
    positive = row.values > 0.0
    exact = np.where(seg.log_scaled[:, :, None] & positive, np.log(np.where(positive, row.values, 1.0)), row.values)
    diff = np.abs(table - exact)
    c = QUANTITIES.index("c")
    diff[:, c, :] /= row.values[:, QUANTITIES.index("r_m"), :]
    return bool(np.max(np.abs(heights - row.heights)) > height_tol or np.max(diff) > tol)
