"""The stable runs of the equilibrium curve at fixed ``Gamma``, and the states on them.

:func:`elastocap.statics.solve.curve` cuts the equilibrium curve at fixed ``Gamma`` (the
membrane's, with adhesion ``W``, or the bending sheet's) into monotone pieces at its folds and
flooding points.  A quasi-static state followed while the clamp moves stays on one *run*: a
maximal chain of consecutive stable pieces joined without a fold (the contact-onset junction
of the sharp membrane is such a joint when ``H_inf`` is monotone through it).  A run is
monotone in ``H_inf``; each of its two ends is

* ``"inf"`` -- the small-drop end, ``R_M -> 0`` as ``H_inf -> infinity``;
* ``"fold"`` -- a saddle-node fold, smooth or the corner of the contact onset: the next piece
  along the curve is unstable, and moving the clamp past the fold ends the state;
* ``"flood"`` -- the meniscus reaches the clamp (``R_M -> 1``), the end excluded;
* ``"end"`` -- the curve ends without flooding (the contact disc reaches the clamp).

Along the curve the pieces keep the order of the curve parameter; :func:`curve_key` gives a
state's place in it (non-contacting states by ``R_M``, contacting ones by their branch
parameter after them), so the equilibria at one ``(Gamma, H_inf)`` come in curve order
(:func:`states_at`).  No checks here: the callers validated their arguments.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

from ..physics import PAPER, Physics
from ..statics.solve import curve, find_equilibria, make_equilibrium

__all__ = ["End", "Run", "curve_key", "states_at", "runs_at", "run_of", "state_on_run", "end_state"]

INF, FOLD, FLOOD, END = "inf", "fold", "flood", "end"
NONCONTACT = "non-contact"
#: states and runs kept per process (a peel scans a few hundred Gammas; the paths of one
#: optimal detachment share them)
CACHE_SIZE = 8192


def curve_key(eq) -> tuple[int, float]:
    """A state's place along the curve: ``(0, R_M)`` without contact, ``(1, p)`` in contact.

    ``p`` is the contacting branch parameter (``C/R_M``, its logit with adhesion, or the sheet's
    ``theta``), which increases along the curve from the contact onset; the onset state itself is
    reported without contact, at the end ``R_M = R_on`` of the non-contacting branch.
    """
    return (1, eq.branch_parameter) if eq.contact else (0, eq.r_m)


def _piece_key(piece, p) -> tuple[int, float]:
    return (0, p) if piece.branch == NONCONTACT else (1, p)


@lru_cache(maxsize=CACHE_SIZE)
def states_at(gamma: float, hinf: float, physics: Physics = PAPER) -> tuple:
    """All equilibria at ``(gamma, hinf)`` in curve order (cached; :func:`find_equilibria`)."""
    return tuple(sorted(find_equilibria(gamma, hinf, physics), key=curve_key))


@dataclass(frozen=True)
class End:
    """One end of a run: its ``kind`` (module docstring), height, and the piece end it is.

    ``piece`` indexes ``curve(gamma, physics).pieces``; ``parameter`` is that piece's curve
    parameter at the end; ``corner`` marks a fold at the contact-onset junction.
    """

    kind: str
    hinf: float
    piece: int
    parameter: float
    corner: bool = False


@dataclass(frozen=True)
class Run:
    """Consecutive stable pieces joined without a fold: ``first`` and ``last`` end along the curve."""

    index: int
    first: End
    last: End
    key_lo: tuple
    key_hi: tuple

    @property
    def rising(self) -> bool:
        """Whether ``H_inf`` increases along the curve on this run."""
        return self.last.hinf > self.first.hinf

    @property
    def top(self) -> End:
        return self.last if self.rising else self.first

    @property
    def bottom(self) -> End:
        return self.first if self.rising else self.last

    def reaches(self, hinf: float) -> bool:
        """Whether the run holds a stable state at ``hinf``: strictly between its ends (the state at a
        fold is marginal -- the statics label it unstable -- so reaching it is passing it)."""
        return self.bottom.hinf < hinf < self.top.hinf

    def holds_key(self, key) -> bool:
        return self.key_lo <= key <= self.key_hi


def _corner(pieces, later: int) -> bool:
    """Whether the joint before piece ``later`` is the contact-onset junction."""
    return later > 0 and pieces[later - 1].branch == NONCONTACT and pieces[later].branch != NONCONTACT


def _first_end(pieces, i) -> End:
    piece = pieces[i]
    if math.isinf(piece.h_lo):
        return End(INF, math.inf, i, piece.p_lo)
    if piece.p_lo_open:
        return End(FLOOD, piece.h_lo, i, piece.p_lo)
    if i > 0 and not pieces[i - 1].p_hi_open:
        return End(FOLD, piece.h_lo, i, piece.p_lo, _corner(pieces, i))
    return End(END, piece.h_lo, i, piece.p_lo)


def _last_end(pieces, i) -> End:
    piece = pieces[i]
    if piece.p_hi_open:
        return End(FLOOD, piece.h_hi, i, piece.p_hi)
    if i + 1 < len(pieces) and not pieces[i + 1].p_lo_open:
        return End(FOLD, piece.h_hi, i, piece.p_hi, _corner(pieces, i + 1))
    return End(END, piece.h_hi, i, piece.p_hi)


@lru_cache(maxsize=CACHE_SIZE)
def runs_at(gamma: float, physics: Physics = PAPER) -> tuple[Run, ...]:
    """The stable runs of ``curve(gamma, physics)`` in curve order (cached)."""
    pieces = curve(gamma, physics).pieces
    chains: list[list[int]] = []
    for i, piece in enumerate(pieces):
        if not piece.stable:
            continue
        joined = chains and chains[-1][-1] == i - 1 and not pieces[i - 1].p_hi_open and not piece.p_lo_open
        if joined:
            chains[-1].append(i)
        else:
            chains.append([i])
    runs = []
    for n, chain in enumerate(chains):
        a, b = chain[0], chain[-1]
        first, last = _first_end(pieces, a), _last_end(pieces, b)
        key_lo = (0, -math.inf) if first.kind == INF else _piece_key(pieces[a], pieces[a].p_lo)
        runs.append(Run(n, first, last, key_lo, _piece_key(pieces[b], pieces[b].p_hi)))
    return tuple(runs)


def run_of(gamma: float, physics: Physics, eq) -> Run | None:
    """The run at ``gamma`` that holds the state ``eq`` (by its :func:`curve_key`), or None."""
    key = curve_key(eq)
    for run in runs_at(gamma, physics):
        if run.holds_key(key):
            return run
    return None


def state_on_run(gamma: float, hinf: float, physics: Physics, run: Run):
    """The stable state on ``run`` at ``hinf`` (None if the run does not reach ``hinf``)."""
    if not run.reaches(hinf):
        return None
    on = [e for e in states_at(gamma, hinf, physics) if e.stable and run.holds_key(curve_key(e))]
    return on[0] if on else None


def end_state(gamma: float, physics: Physics, end: End):
    """The equilibrium at a fold end of a run (its own ``H_inf`` is the fold's)."""
    piece = curve(gamma, physics).pieces[end.piece]
    if physics.membrane:
        return make_equilibrium(piece.branch, end.parameter, gamma, end.hinf, False, physics)
    from ..statics.bending.solve import bending_state

    return bending_state(
        piece.branch,
        end.parameter,
        gamma,
        physics.bending,
        adhesion=physics.adhesion,
        edge=physics.edge,
        poisson_ratio=physics.poisson_ratio,
        modes=piece.modes,
    )
