"""Validation of the dimensionless control parameters.

The static problem is controlled by the deformability ``gamma`` (Gamma of
``eq:DimlessVars``) and the clamp height ``hinf`` (H_inf).  Validation happens at
the edges of the package (public functions, constructors, the command line),
never inside numerical kernels.
"""

from __future__ import annotations

import math
from numbers import Real

__all__ = ["check_positive", "check_finite", "RTOL_RANGE", "ATOL_RANGE"]

#: relative integrator tolerances that make sense: scipy's BDF raises anything below 100 machine
#: epsilons to that value (with a warning), and above 0.1 no digit of the result is controlled
RTOL_RANGE = (1e-13, 0.1)
#: absolute integrator tolerances (on alpha = R_M^2 H, of order H_inf) that make sense
ATOL_RANGE = (1e-300, 0.1)


def check_positive(name: str, value) -> float:
    """Return ``value`` as a float, or raise ``ValueError`` naming ``name``.

    Allowed values are finite real numbers strictly greater than zero.
    """
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ValueError(f"`{name}` must be a finite positive number, got {value!r}.")
    x = float(value)
    if not math.isfinite(x) or x <= 0.0:
        raise ValueError(f"`{name}` must be a finite positive number, got {value!r}.")
    return x


def check_finite(name: str, value) -> float:
    """Return ``value`` as a float, or raise ``ValueError`` if it is not finite."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ValueError(f"`{name}` must be a finite number, got {value!r}.")
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"`{name}` must be a finite number, got {value!r}.")
    return x
