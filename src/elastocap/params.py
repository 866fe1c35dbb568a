"""Numbers at the public boundary: conversion once, and one table of accepted ranges.

Every public function (and the command line, and protocol files) converts each number it is
given exactly once, with :func:`as_float`, and checks it against its entry of :data:`RANGES`;
internal calls pass plain floats and are not checked again (numerical kernels never validate).
``int``, ``float``, numpy scalars (integer or floating, of any width), 0-d arrays and
``fractions.Fraction`` are all accepted and become the same Python float, so that the type of a
number never changes a result; ``bool`` is refused (``True`` is not a deformability).

The static problem is controlled by the deformability ``gamma`` (Gamma of ``eq:DimlessVars``)
and the clamp height ``hinf`` (H_inf); the physics beyond those two numbers (film, adhesion,
bending stiffness, edge) is one frozen object, :class:`elastocap.physics.Physics`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Real

__all__ = [
    "as_float",
    "Range",
    "RANGES",
    "check",
    "check_positive",
    "check_finite",
    "check_gamma",
    "check_hinf",
    "check_adhesion",
    "GAMMA_MAX",
    "HINF_MIN",
    "HINF_MAX",
    "RTOL_RANGE",
    "ATOL_RANGE",
    "PAPER_ADHESION",
    "CELLS_RANGE",
]

#: largest deformability the statics answer to 1e-10: the sharp contacting branch is
#: parametrised by ``s = C/R_M``, which near flooding (``1 - s ~ Gamma^(-1/4)``) resolves the
#: clamp height only to about ``3e-15 sqrt(Gamma)`` relative (1e-10 at 1e9, 3e-7 at 1e16)
GAMMA_MAX = 1e9
#: clamp heights outside [HINF_MIN, HINF_MAX] are refused: the rigid force 2 / H_inf^2 and
#: the drop area pi R_M^2 ~ 1 / H_inf would leave the normal floating-point range
HINF_MIN = 1e-150
HINF_MAX = 1e150
#: relative integrator tolerances that make sense: below 100 machine epsilons the local error
#: test compares round-off, and above 0.1 no digit of the result is controlled
RTOL_RANGE = (1e-13, 0.1)
#: absolute integrator tolerances (on the deflection, in units of its natural size) that make sense
ATOL_RANGE = (1e-300, 0.1)
#: numbers of mesh cells of the dynamics: below 10 the meniscus layer and the neck are not
#: represented at all; above 20 000 a run's arrays (outputs x cells) reach gigabytes
CELLS_RANGE = (10, 20_000)
#: the solid-solid work of adhesion W of the paper's model (none)
PAPER_ADHESION = 0.0


def as_float(name: str, value) -> float:
    """``value`` as a Python float, or ``ValueError`` naming ``name``.

    Accepts real numbers of every numeric type (``int``, ``float``, numpy integer and floating
    scalars, 0-d real arrays, ``Fraction``); refuses ``bool``, strings, complex numbers and
    arrays of more than one element.  NaN and infinities pass (the range check refuses them).
    """
    if type(value) is float:  # the common case, first
        return value
    if getattr(value, "ndim", None) == 0 and getattr(getattr(value, "dtype", None), "kind", "?") in "iuf":
        value = value[()]  # a 0-d numpy array (duck-typed: this module must not import numpy)
    if isinstance(value, bool) or not isinstance(value, Real):  # numpy's bool_ is not a Real
        raise ValueError(f"`{name}` must be a real number, got {value!r}.")
    try:
        return float(value)
    except OverflowError:  # a huge int or Fraction
        return math.inf if value > 0 else -math.inf


@dataclass(frozen=True)
class Range:
    """The accepted values of one parameter: ``lo <= x <= hi`` (``lo < x`` when ``open_lo``),
    or exactly 0 when ``zero`` (0 switching the effect off); ``what`` describes the parameter."""

    lo: float
    hi: float
    what: str
    open_lo: bool = False
    zero: bool = False

    def contains(self, x: float) -> bool:
        if self.zero and x == 0.0:
            return True
        above = x > self.lo if self.open_lo else x >= self.lo
        return above and x <= self.hi * (1.0 + 1e-15)  # an end point given by its own printout

    def describe(self) -> str:
        lo = f"> {self.lo:g}" if self.open_lo else f">= {self.lo:g}"
        body = f"{lo} and <= {self.hi:g}" if math.isfinite(self.hi) else lo
        return f"0, or {body}" if self.zero else body


#: one rule per parameter (the statics' representable range, the dynamics' measured range, ...);
#: the film, adhesion and bending ranges are those of :class:`elastocap.physics.Physics`
RANGES: dict[str, Range] = {
    "gamma": Range(0.0, GAMMA_MAX, "the deformability Gamma (eq:DimlessVars)", open_lo=True),
    "hinf": Range(HINF_MIN, HINF_MAX, "the clamp height H_inf (eq:DimlessVars)"),
    "rtol": Range(*RTOL_RANGE, "the relative tolerance of the integrator"),
    "atol": Range(*ATOL_RANGE, "the absolute tolerance of the integrator"),
}


def check(name: str, value, rule: Range | None = None) -> float:
    """``value`` converted by :func:`as_float` and checked against ``rule`` (default
    ``RANGES[name]``); the ``ValueError`` names the parameter and the allowed values."""
    rule = RANGES[name] if rule is None else rule
    x = as_float(name, value)
    if not (math.isfinite(x) and rule.contains(x)):
        raise ValueError(f"`{name}` ({rule.what}) must be {rule.describe()}, got {value!r}.")
    return x + 0.0  # -0.0 is 0 (results echo their inputs)


def check_positive(name: str, value) -> float:
    """Return ``value`` as a float, or raise ``ValueError`` naming ``name``.

    Allowed values are finite real numbers strictly greater than zero.
    """
    x = value if type(value) is float else as_float(name, value) if _is_real(value) else None
    if x is None or not math.isfinite(x) or x <= 0.0:
        raise ValueError(f"`{name}` must be a finite positive number, got {value!r}.")
    return x


def check_finite(name: str, value) -> float:
    """Return ``value`` as a float, or raise ``ValueError`` if it is not finite."""
    x = as_float(name, value) if _is_real(value) else None
    if x is None or not math.isfinite(x):
        raise ValueError(f"`{name}` must be a finite number, got {value!r}.")
    return x


def _is_real(value) -> bool:
    try:
        as_float("", value)
    except ValueError:
        return False
    return True


def check_gamma(value) -> float:
    """The deformability, in ``(0, GAMMA_MAX]`` (:data:`RANGES`)."""
    x = check_positive("gamma", value)
    if x > GAMMA_MAX:
        raise ValueError(
            f"`gamma` must be at most {GAMMA_MAX:g} (the representable range of the statics), got {value!r}."
        )
    return x


def check_hinf(value) -> float:
    """The clamp height, within ``[HINF_MIN, HINF_MAX]`` (:data:`RANGES`)."""
    x = check_positive("hinf", value)
    if not HINF_MIN <= x <= HINF_MAX:
        raise ValueError(
            f"`hinf` must lie in [{HINF_MIN:g}, {HINF_MAX:g}] (the representable range of the statics), got {value!r}."
        )
    return x


def check_adhesion(value) -> float:
    """The dimensionless work of adhesion ``W >= 0`` as a float (the rule of
    :class:`elastocap.physics.Physics`)."""
    x = as_float("adhesion", value) if _is_real(value) else None
    if x is None or not math.isfinite(x) or x < 0.0:
        raise ValueError(f"`adhesion` must be a finite number >= 0 (W = w / (gamma cos theta)), got {value!r}.")
    return x + 0.0  # -0.0 is 0 (results echo their adhesion)
