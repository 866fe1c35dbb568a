"""Time-dependent control parameters for :func:`elastocap.dynamics.simulate`.

``gamma`` and ``hinf`` may be plain callables of ``t``; the helpers here are callables that
also declare their ``breakpoints`` (times where they are not smooth), at which the integrator
restarts instead of stepping blindly over a kink or a jump.  Protocols of the paper: a linear
pull-off ramp of ``H_inf`` (section 'Detachment', dynamic detachment at rate ``Hdot_inf``) and a
step in the tension, i.e. in ``Gamma`` (fig. ``fig:TensionChange``).

A force-controlled (hanging-load) protocol would make ``H_inf`` an unknown with the algebraic
constraint ``F = load``; the kernel in :mod:`.discretization` takes ``hinf`` as an argument for
exactly that reason, but no such control is implemented yet.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..params import check_finite, check_positive

__all__ = ["Ramp", "Step", "as_control", "breakpoints_of"]


@dataclass(frozen=True)
class Ramp:
    """``value(t) = start + rate * max(t - t_start, 0)`` (a linear pull-off when rate > 0)."""

    start: float
    rate: float
    t_start: float = 0.0

    def __post_init__(self):
        check_positive("start", self.start)
        check_finite("rate", self.rate)
        check_finite("t_start", self.t_start)

    def __call__(self, t):
        return self.start + self.rate * max(t - self.t_start, 0.0)

    @property
    def breakpoints(self):
        return (self.t_start,) if self.t_start > 0 else ()


@dataclass(frozen=True)
class Step:
    """``value(t) = before`` for ``t < t_step`` and ``after`` from then on."""

    before: float
    after: float
    t_step: float

    def __post_init__(self):
        check_positive("before", self.before)
        check_positive("after", self.after)
        check_positive("t_step", self.t_step)

    def __call__(self, t):
        return self.before if t < self.t_step else self.after

    @property
    def breakpoints(self):
        return (self.t_step,)


def as_control(name: str, value):
    """A callable of ``t`` for a number or callable control; numbers are validated."""
    if callable(value):
        return value
    x = check_positive(name, value)
    return lambda t: x


def breakpoints_of(*controls) -> list[float]:
    """Sorted union of the declared breakpoints of the controls."""
    out = set()
    for c in controls:
        out.update(float(b) for b in getattr(c, "breakpoints", ()))
    return sorted(out)
