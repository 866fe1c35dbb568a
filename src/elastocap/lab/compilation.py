"""Step compilation: parsed steps -> SI programmes -> piecewise-linear controls.

:meth:`elastocap.lab.Protocol.compile` and the runner turn each :class:`~elastocap.lab.steps.Step`
into a programme of pieces ``(t_a, t_b, gap_a, gap_b, T_a, T_b)`` in SI units (:func:`program`),
and programmes into the controls ``hinf(t)`` (``H_inf = L^2 h_inf / V``) and ``gamma(t)``
(``eq:DimlessVars`` with ``T(t)``) of the dimensionless time ``t = time / t*`` (section
'Dynamics'), which declare their ``breakpoints`` for the integrator (:func:`controls`).

Open-ended steps without ``or TIME`` are capped at ``DEFAULT_MAX_DURATION``;
lowering also stops before the gap would reach zero.

Gap changes are never jumps: a stair ("lower 5 um every 100 s") and the move of
"hold at GAP" run at the stage speed ``STAGE_SPEED`` (at most half the step; 5 um/s, the retraction
speed of the paper's linear stage) and "set tension to T" takes ``SET_TIME``.
A jump would be inconsistent with the meniscus condition (like the flat start,
it creates an arbitrarily stiff layer at the meniscus).

The gap of a load step (force control, :mod:`elastocap.dynamics.force_control`) is an output of
the run; compiled, it is nominal (held at its start value).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .steps import MAX_DURATION, Step
from .system import PhysicalSystem

__all__ = [
    "PiecewiseLinear",
    "CompiledProtocol",
    "Program",
    "program",
    "split_move",
    "most_stairs",
    "controls",
    "simplify",
    "StepError",
    "DEFAULT_MAX_DURATION",
    "STAGE_SPEED",
    "SET_TIME",
    "MAX_STAIRS",
]

#: seconds; cap for open-ended steps without an explicit limit
DEFAULT_MAX_DURATION = 3600.0
#: m/s; speed of the linear stage for stepwise moves and "hold at GAP" (a jump in the gap is
#: inconsistent with the meniscus condition and stalls the integrator, like the flat start)
STAGE_SPEED = 5e-6
#: seconds over which "set tension to ..." changes the tension (not instantaneous, as above)
SET_TIME = 0.1
#: most stairs one stepwise step may take (each is a run of its own; a guard against typos
#: such as "lower 1 nm every 1 ms", which would mean millions)
MAX_STAIRS = 10_000


@dataclass(frozen=True)
class PiecewiseLinear:
    """A control ``v(t)``, linear on each piece ``[t0[k], t1[k])``, right-continuous.

    Before the first piece it takes the first value, after the last the last.
    ``breakpoints`` (the piece starts after ``t = 0``) tell the integrator where to
    restart (:mod:`elastocap.dynamics.controls`).
    """

    t0: tuple
    t1: tuple
    v0: tuple
    v1: tuple
    name: str = "control"

    def __call__(self, t):
        k = int(np.searchsorted(self.t0, t, side="right")) - 1
        if k < 0:
            return self.v0[0]
        a, b = self.t0[k], self.t1[k]
        if t >= b or b <= a:
            return self.v1[k]
        return self.v0[k] + (self.v1[k] - self.v0[k]) * (t - a) / (b - a)

    @property
    def breakpoints(self) -> tuple:
        return tuple(sorted({float(t) for t in (*self.t0, *self.t1) if t > 0.0}))

    def __repr__(self) -> str:
        return f"PiecewiseLinear({self.name}, {len(self.t0)} pieces)"


class StepError(ValueError):
    """A step that cannot be run from where the protocol is (bad input found while compiling).

    ``str()`` is ``"step 'TEXT': WHY."``; :meth:`at` names the step's index too.
    """

    def __init__(self, step: Step, why: str, index: int | None = None):
        self.step, self.why, self.index = step, why, index
        where = "step" if index is None else f"steps[{index}]"
        super().__init__(f"{where} {step.text!r}: {why}.")

    def at(self, index: int) -> "StepError":
        """The same error naming the step's index in the protocol."""
        return StepError(self.step, self.why, index)


@dataclass(frozen=True)
class Program:
    """A step's SI programme: pieces (t_a, t_b, gap_a, gap_b, T_a, T_b) in local seconds."""

    pieces: tuple
    duration: float
    gap_end: float
    tension_end: float
    stairs: int = 0
    load: float | None = None  # N, for force-controlled (load) steps
    chunked: bool = False  # a piece of a move (may start on a fresh mesh)


def split_move(prog: Program, k: int) -> list:
    """A one-piece move split into ``k`` consecutive moves of equal duration."""
    ((a, b, ga, gb, ta, tb),) = prog.pieces
    out = []
    for j in range(k):
        g0, g1 = ga + (gb - ga) * j / k, ga + (gb - ga) * (j + 1) / k
        d = (b - a) / k
        out.append(Program(((0.0, d, g0, g1, ta, tb),), d, g1, tb, chunked=True))
    return out


def program(
    step: Step, gap0: float, t0: float, system: PhysicalSystem, *, detach_gap: float, stairs: int | None = None
) -> Program:
    """The gap/tension programme of ``step`` starting from gap ``gap0`` and tension ``t0``.

    Raises
    ------
    StepError
        The step cannot run from ``gap0`` (a target on the wrong side, a gap that would reach
        zero) or would last longer than :data:`~elastocap.lab.steps.MAX_DURATION`.
    """
    prog = _program(step, gap0, t0, system, detach_gap=detach_gap, stairs=stairs)
    if not prog.duration <= MAX_DURATION:
        raise StepError(
            step,
            f"it would last {prog.duration:.4g} s from a gap of {gap0:.4g} m, more than "
            f"{MAX_DURATION:g} s (about three years): give a faster speed, a nearer target "
            "or 'or TIME'",
        )
    return prog


def _program(
    step: Step, gap0: float, t0: float, system: PhysicalSystem, *, detach_gap: float, stairs: int | None = None
) -> Program:
    limit = step.si("duration")
    if step.kind == "hold":
        g = step.si("gap") if step.gap is not None else gap0
        d = limit if limit is not None else DEFAULT_MAX_DURATION
        tm = min(abs(g - gap0) / STAGE_SPEED, 0.5 * d)
        pieces = ((0.0, tm, gap0, g, t0, t0),) if tm > 0 else ()
        return Program(pieces + ((tm, d, g, g, t0, t0),), d, g, t0)
    if step.kind == "tension":
        t1 = step.si("tension")
        d = limit if limit is not None else SET_TIME
        return Program(((0.0, d, gap0, gap0, t0, t1),), d, gap0, t1)
    if step.kind == "stairs":
        dz, period = step.si("distance"), step.si("period")
        if stairs is None:
            if step.count is not None:
                stairs = step.count
            else:
                cap = limit if limit is not None else DEFAULT_MAX_DURATION
                stairs = max(1, int(math.floor(cap / period + 1e-9)))
            if step.direction < 0:
                stairs = min(stairs, max(0, int(math.ceil(gap0 / dz)) - 1))
            if stairs == 0:
                raise StepError(step, f"cannot lower {dz:g} m from a gap of {gap0:g} m")
        tm = min(dz / STAGE_SPEED, 0.5 * period)
        pieces = []
        for k in range(stairs):
            ga, gb = gap0 + step.direction * dz * k, gap0 + step.direction * dz * (k + 1)
            pieces += [
                (k * period, k * period + tm, ga, gb, t0, t0),
                (k * period + tm, (k + 1) * period, gb, gb, t0, t0),
            ]
        return Program(tuple(pieces), stairs * period, pieces[-1][3], t0, stairs)
    if step.kind == "move":
        speed = step.si("speed")
        if step.gap is not None:
            target = step.si("gap")
            if (target - gap0) * step.direction < 0:
                raise StepError(step, f"the target gap {target:g} m is on the wrong side of the current gap {gap0:g} m")
            d = abs(target - gap0) / speed if speed is not None else limit
        else:
            if limit is not None:
                d = limit
            elif step.direction > 0:
                d = max(detach_gap - gap0, 0.0) / speed * (1 + 1e-9) if step.until else DEFAULT_MAX_DURATION
            else:
                d = min(DEFAULT_MAX_DURATION, 0.999 * gap0 / speed)
            target = gap0 + step.direction * speed * d
        if target <= 0:
            raise StepError(step, f"the gap would reach {target:g} m <= 0")
        return Program(((0.0, d, gap0, target, t0, t0),), d, target, t0)
    if step.kind == "load":
        d = limit if limit is not None else DEFAULT_MAX_DURATION
        return Program(((0.0, d, gap0, gap0, t0, t0),), d, gap0, t0, load=_load_newtons(step))
    raise StepError(step, f"unknown step kind {step.kind!r}")


def most_stairs(step: Step) -> float:
    """Upper bound of the stairs of a stepwise step, whatever the gap (0 for other steps)."""
    if step.kind != "stairs":
        return 0
    if step.count is not None:
        return step.count
    limit = step.si("duration")
    return math.floor((limit if limit is not None else DEFAULT_MAX_DURATION) / step.si("period") + 1e-9)


def _load_newtons(step: Step) -> float:
    """The step's load as a force [N] (a mass weighs ``mass * STANDARD_GRAVITY``)."""
    from .presets import STANDARD_GRAVITY

    value = step.si("load")
    return value * STANDARD_GRAVITY if step.load_is_mass else value


def controls(programs, starts, system, name_suffix=""):
    """Dimensionless piecewise controls from SI programmes starting at ``starts`` (s)."""
    t0s, t1s, h0s, h1s, T0s, T1s = [], [], [], [], [], []
    ts = system.time_scale
    for prog, start in zip(programs, starts):
        for a, b, ga, gb, ta, tb in prog.pieces:
            t0s.append((start + a) / ts)
            t1s.append((start + b) / ts)
            h0s.append(float(system.gap_to_hinf(ga)))
            h1s.append(float(system.gap_to_hinf(gb)))
            T0s.append(ta)
            T1s.append(tb)
    hinf = PiecewiseLinear(tuple(t0s), tuple(t1s), tuple(h0s), tuple(h1s), "hinf" + name_suffix)
    # the tension is linear in time within a piece; Gamma = c / T(t) exactly (eq:DimlessVars)
    tension = PiecewiseLinear(tuple(t0s), tuple(t1s), tuple(T0s), tuple(T1s), "T" + name_suffix)
    return hinf, _GammaOfTension(tension, float(system.gamma_from_tension(1.0)))


def simplify(hinf, gamma, system):
    """Constant controls as plain numbers, so that a hold is exactly a plain simulation."""
    if len({*hinf.v0, *hinf.v1}) == 1:
        hinf = hinf.v0[0]
    tensions = {*gamma.tension.v0, *gamma.tension.v1}
    if len(tensions) == 1:
        (t,) = tensions
        gamma = system.gamma if t == system.tension else gamma.c / t
    return hinf, gamma


@dataclass(frozen=True)
class _GammaOfTension:
    """``Gamma(t) = c / T(t)`` with ``T`` piecewise linear (``eq:DimlessVars``)."""

    tension: PiecewiseLinear
    c: float

    def __call__(self, t):
        return self.c / self.tension(t)

    @property
    def breakpoints(self):
        return self.tension.breakpoints

    def __repr__(self):
        return f"Gamma(t) = {self.c:.6g}/T(t) [{len(self.tension.t0)} pieces]"


@dataclass(frozen=True)
class CompiledProtocol:
    """Controls of a whole protocol in dimensionless time.

    Attributes
    ----------
    hinf, gamma : callable
        ``H_inf(t)`` and ``Gamma(t)`` with ``breakpoints``.
    boundaries : ndarray
        Dimensionless start times of the steps followed by the end time.
    steps : tuple of Step
    """

    hinf: PiecewiseLinear
    gamma: _GammaOfTension
    boundaries: np.ndarray
    steps: tuple

    @property
    def t_end(self) -> float:
        return float(self.boundaries[-1])

    def step_index(self, t):
        """Index of the step active at dimensionless time(s) ``t`` (right-continuous)."""
        b = self.boundaries
        k = np.searchsorted(b[:-1], np.asarray(t, dtype=float), side="right") - 1
        return np.clip(k, 0, len(self.steps) - 1)
