"""Following a state at fixed ``H_inf`` while ``Gamma`` changes (peeling by the tension).

At fixed ``H_inf`` the equilibria are the roots of ``H_inf(p; Gamma) = H_inf`` along the curve
of :func:`elastocap.statics.solve.curve`.  As ``Gamma`` varies they move continuously and never
pass each other; they appear or vanish only where a fold (smooth or the contact-onset corner)
crosses ``H_inf`` -- a pair, one stable and one unstable -- or where a root leaves the curve
through a flooding end (one root).  So the place of the followed state among all the
equilibria at ``H_inf``, counted in curve order, changes only at those events, and the
followed state ends only at one of them.

Method.  The equilibria at ``H_inf`` (:func:`.runs.states_at`) are evaluated on a fixed
geometric grid of ``Gamma`` (:data:`GRID_PER_DECADE` points per decade, the same for every
path, so that the paths of one optimal detachment share their evaluations) and at the
segment's ends.  Between two grid points whose stability patterns (the stable flags in curve
order) differ, the change is bracketed by bisection in ``log Gamma`` to :data:`BISECT_RTOL`.
Across each such bracket the states on its two sides are matched in curve order by their
distance in ``(R_M, C)`` (:func:`align`: an edit alignment, so that a vanished or a new pair
is recognised wherever it is): a matched state continues, one left unmatched has ended.
A change that leaves the pattern as it was within one grid step (a pair appearing and
vanishing again) is not seen; the grid is fine enough for the fold curves of the tested
physics (ratio 1.049).

When the followed state ends with its unstable partner, it snaps to the stable state beyond
the partner along the curve (:mod:`.quasistatic` explains why); when it ends alone it floods.
"""

from __future__ import annotations

import math

from .runs import curve_key, states_at

__all__ = ["GRID_PER_DECADE", "BISECT_RTOL", "grid_point", "brackets", "align", "nearest", "Crossing", "cross"]

#: points per decade of the Gamma grid on which the equilibria at fixed H_inf are compared
GRID_PER_DECADE = 48
#: a change of the equilibria at fixed H_inf is bracketed to this relative width in Gamma
BISECT_RTOL = 1e-13
#: alignment cost of leaving a state unmatched (a distance in (R_M, C))
UNMATCHED_COST = 1e-6
#: alignment cost added when two matched states differ in stability
STABILITY_COST = 1.0


def grid_point(num: int, level: int = 0) -> float:
    """``Gamma = 10^x`` at ``x = num / (GRID_PER_DECADE 2^level)``: the grid (level 0) and its dyadic
    refinements, the same floats for every path."""
    return 10.0 ** (num / (GRID_PER_DECADE * 2**level))


def _signature(states) -> tuple:
    return tuple(e.stable for e in states)


def brackets(g0: float, s0: tuple, g1: float, s1: tuple, hinf: float, physics) -> list:
    """Brackets ``(g_before, states_before, g_after, states_after)``, in the order of travel from
    ``g0`` to ``g1``, across which the stability pattern of the equilibria at ``hinf`` changes;
    ``physics(gamma)`` is the statics physics at ``gamma``.

    Each grid cell met is searched by bisection at its dyadic points (clipped to the segment),
    so that paths ending at different ``Gamma`` evaluate the same points.
    """
    up = g1 > g0
    lo, hi = (g0, g1) if up else (g1, g0)
    s_lo, s_hi = (s0, s1) if up else (s1, s0)
    out: list = []
    first = math.floor(math.log10(lo) * GRID_PER_DECADE)
    last = math.ceil(math.log10(hi) * GRID_PER_DECADE)
    g_a, s_a = lo, s_lo
    for num in range(first, last):
        g_b = min(grid_point(num + 1), hi)
        if g_b <= g_a:
            continue
        s_b = s_hi if g_b == hi else states_at(g_b, hinf, physics(g_b))
        _search(num, 0, g_a, s_a, g_b, s_b, hinf, physics, out)
        g_a, s_a = g_b, s_b
    if up:
        return out
    return [(b, sb, a, sa) for a, sa, b, sb in reversed(out)]


#: deepest dyadic refinement of a grid cell (2^-60 of a cell is far below BISECT_RTOL)
MAX_LEVEL = 60


def _search(num, level, g_a, s_a, g_b, s_b, hinf, physics, out) -> None:
    """Changes within ``[g_a, g_b]``, the part of the dyadic interval ``num`` at ``level`` on the path."""
    if _signature(s_a) == _signature(s_b):
        return
    if math.log(g_b / g_a) <= BISECT_RTOL or level >= MAX_LEVEL:
        out.append((g_a, s_a, g_b, s_b))
        return
    g_m = grid_point(2 * num + 1, level + 1)
    if g_a < g_m < g_b:
        s_m = states_at(g_m, hinf, physics(g_m))
        _search(2 * num, level + 1, g_a, s_a, g_m, s_m, hinf, physics, out)
        _search(2 * num + 1, level + 1, g_m, s_m, g_b, s_b, hinf, physics, out)
    elif g_m <= g_a:
        _search(2 * num + 1, level + 1, g_a, s_a, g_b, s_b, hinf, physics, out)
    else:
        _search(2 * num, level + 1, g_a, s_a, g_b, s_b, hinf, physics, out)


def _distance(a, b) -> float:
    d = abs(a.r_m - b.r_m) + abs(a.c - b.c)
    return d + (STABILITY_COST if a.stable != b.stable else 0.0)


def align(before, after) -> list:
    """For each state of ``before``, the index of its continuation in ``after``, or None.

    An alignment preserving the curve order (the equilibria at fixed ``H_inf`` do not pass each
    other) of least cost: the ``(R_M, C)`` distance of matched states plus
    :data:`UNMATCHED_COST` for each state without a partner (dynamic programming).
    """
    n, m = len(before), len(after)
    cost = [[0.0] * (m + 1) for _ in range(n + 1)]
    for i in range(1, n + 1):
        cost[i][0] = i * UNMATCHED_COST
    for j in range(1, m + 1):
        cost[0][j] = j * UNMATCHED_COST
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            cost[i][j] = min(
                cost[i - 1][j - 1] + _distance(before[i - 1], after[j - 1]),
                cost[i - 1][j] + UNMATCHED_COST,
                cost[i][j - 1] + UNMATCHED_COST,
            )
    out: list = [None] * n
    i, j = n, m
    while i > 0 and j > 0:
        if cost[i][j] == cost[i - 1][j - 1] + _distance(before[i - 1], after[j - 1]):
            out[i - 1] = j - 1
            i, j = i - 1, j - 1
        elif cost[i][j] == cost[i - 1][j] + UNMATCHED_COST:
            i -= 1
        else:
            j -= 1
    return out


def nearest(states, eq) -> int:
    """Index of the state of ``states`` closest to ``eq`` in ``(R_M, C)`` (same stability first)."""
    return min(
        range(len(states)), key=lambda i: (_distance(states[i], eq), abs(curve_key(states[i])[0] - curve_key(eq)[0]))
    )


class Crossing:
    """What happened to the followed state (index ``index`` of ``before``) across one bracket.

    ``kind`` is "continues" (``index`` is now its place in ``after``), "snap" (it vanished with
    its unstable partner, on the side ``forward`` along the curve; ``index`` is the stable state
    of ``after`` it snaps to: the first one beyond the partner, or None if there is none, and the
    drop floods) or "flood" (it vanished alone, through a flooding end).
    """

    __slots__ = ("kind", "index", "forward")

    def __init__(self, kind, index, forward=None):
        self.kind, self.index, self.forward = kind, index, forward


def cross(before, after, index: int) -> Crossing:
    """The fate of ``before[index]`` across a bracket (:class:`Crossing`)."""
    match = align(before, after)
    if match[index] is not None:
        return Crossing("continues", match[index])
    ahead = index + 1 < len(before) and match[index + 1] is None and not before[index + 1].stable
    behind = index > 0 and match[index - 1] is None and not before[index - 1].stable
    if not (ahead or behind):
        return Crossing("flood", None)
    if ahead and behind:  # both neighbours vanished too: the partner is the closer one
        ahead = _distance(before[index], before[index + 1]) <= _distance(before[index], before[index - 1])
    forward = ahead
    boundary = 1 + max((match[i] for i in range(index) if match[i] is not None), default=-1)
    beyond = range(boundary, len(after)) if forward else range(boundary - 1, -1, -1)
    for j in beyond:
        if after[j].stable:
            return Crossing("snap", j, forward)
    return Crossing("snap", None, forward)
