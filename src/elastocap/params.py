"""Validation of the dimensionless control parameters.

The static problem is controlled by the deformability ``gamma`` (Gamma of
``eq:DimlessVars``) and the clamp height ``hinf`` (H_inf).  Validation happens at
the edges of the package (public functions, constructors, the command line),
never inside numerical kernels.
"""

from __future__ import annotations

import math
from numbers import Real

__all__ = ["check_positive", "check_finite", "check_gamma", "check_hinf", "check_adhesion",
           "GAMMA_MAX", "HINF_MIN", "HINF_MAX", "RTOL_RANGE", "ATOL_RANGE", "PAPER_ADHESION"]

#: largest deformability the statics answer to 1e-10: the sharp contacting branch is
#: parametrised by ``s = C/R_M``, which near flooding (``1 - s ~ Gamma^(-1/4)``) resolves the
#: clamp height only to about ``3e-15 sqrt(Gamma)`` relative (1e-10 at 1e9, 3e-7 at 1e16)
GAMMA_MAX = 1e9
#: clamp heights outside [HINF_MIN, HINF_MAX] are refused: the rigid force 2 / H_inf^2 and
#: the drop area pi R_M^2 ~ 1 / H_inf would leave the normal floating-point range
HINF_MIN = 1e-150
HINF_MAX = 1e150
#: relative integrator tolerances that make sense: scipy's BDF raises anything below 100 machine
#: epsilons to that value (with a warning), and above 0.1 no digit of the result is controlled
RTOL_RANGE = (1e-13, 0.1)
#: absolute integrator tolerances (on alpha = R_M^2 H, of order H_inf) that make sense
ATOL_RANGE = (1e-300, 0.1)
#: the solid-solid work of adhesion W of the paper's model (none); the default of every
#: ``adhesion`` argument of the statics and of ``elastocap equilibria --adhesion``
PAPER_ADHESION = 0.0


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


def check_gamma(value) -> float:
    """``check_positive`` for the deformability, and at most :data:`GAMMA_MAX`."""
    x = check_positive("gamma", value)
    if x > GAMMA_MAX:
        raise ValueError(f"`gamma` must be at most {GAMMA_MAX:g} (the representable range of the statics), "
                         f"got {value!r}.")
    return x


def check_hinf(value) -> float:
    """``check_positive`` for the clamp height, and within ``[HINF_MIN, HINF_MAX]``."""
    x = check_positive("hinf", value)
    if not HINF_MIN <= x <= HINF_MAX:
        raise ValueError(f"`hinf` must lie in [{HINF_MIN:g}, {HINF_MAX:g}] (the representable range of the "
                         f"statics), got {value!r}.")
    return x


def check_adhesion(value) -> float:
    """The dimensionless work of adhesion ``W >= 0`` as a float.

    Accepts a number or an object with an ``adhesion`` attribute (a
    :class:`~elastocap.contact.ContactModel`).
    """
    if hasattr(value, "adhesion") and not isinstance(value, Real):
        value = value.adhesion
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ValueError(f"`adhesion` must be a finite number >= 0 (W = w / (gamma cos theta)), got {value!r}.")
    x = float(value)
    if not math.isfinite(x) or x < 0.0:
        raise ValueError(f"`adhesion` must be a finite number >= 0 (W = w / (gamma cos theta)), got {value!r}.")
    return x + 0.0  # -0.0 is 0 (results echo their adhesion)
