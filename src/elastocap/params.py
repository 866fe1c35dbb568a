"""Validation of the dimensionless control parameters.

The static problem is controlled by the deformability ``gamma`` (Gamma of
``eq:DimlessVars``) and the clamp height ``hinf`` (H_inf).  Validation happens at
the edges of the package (public functions, constructors, the command line),
never inside numerical kernels.
"""

from __future__ import annotations

import math
from numbers import Real

__all__ = ["check_positive", "check_finite"]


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
