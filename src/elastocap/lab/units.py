"""Physical units for the virtual laboratory: one pint registry for the package.

Every dimensional input of :mod:`elastocap.lab` goes through :func:`to_si`, which
accepts

* a :class:`pint.Quantity` (from this registry, or any other pint registry),
* a string with units, ``"4.9 N/m"``, ``"7.8 uL"``, ``"23.5 deg"`` (this is how
  TOML protocol files give quantities),
* a plain real number (or array), taken to be in SI units already (radians for
  angles).

and returns the value as a float (or float array) in SI units, after checking
that the dimension is the expected one.  Errors are ``ValueError`` s naming the
parameter and the expected dimension, e.g.
"`tension` must be a tension [force/length], got 3 mm."

The registry is exposed as :data:`ureg` (quantity class :data:`Q_`); use it to
build quantities that mix freely with the package's own, e.g.
``ureg.Quantity(4.9, "N/m")``.
"""

from __future__ import annotations

import math
from numbers import Real

import numpy as np
import pint

__all__ = ["ureg", "Q_", "KINDS", "to_si", "as_quantity", "si_unit", "format_si", "is_bare_number"]

#: The package's unit registry (shared by every module of elastocap).
ureg = pint.UnitRegistry()
Q_ = ureg.Quantity

#: kind -> (pint dimensionality, SI unit, human-readable dimension)
KINDS: dict[str, tuple[str, str, str]] = {
    "length": ("[length]", "m", "a length"),
    "volume": ("[length]**3", "m**3", "a volume [length^3]"),
    "tension": ("[force]/[length]", "N/m", "a tension [force/length]"),
    "surface_tension": ("[force]/[length]", "N/m", "a surface tension [force/length]"),
    "force": ("[force]", "N", "a force"),
    "mass": ("[mass]", "kg", "a mass"),
    "pressure": ("[pressure]", "Pa", "a pressure [force/length^2]"),
    "modulus": ("[pressure]", "Pa", "an elastic modulus [force/length^2]"),
    "viscosity": ("[pressure]*[time]", "Pa*s", "a dynamic viscosity [pressure*time]"),
    "time": ("[time]", "s", "a time"),
    "speed": ("[length]/[time]", "m/s", "a speed [length/time]"),
    "tension_rate": ("[force]/[length]/[time]", "N/m/s", "a tension rate [force/length/time]"),
    "angle": ("[]", "rad", "an angle"),
    "energy_per_area": ("[energy]/[length]**2", "J/m**2", "an energy per area [energy/length^2]"),
}


def _describe(value) -> str:
    if isinstance(value, pint.Quantity):
        return f"{value:~P}"
    if isinstance(value, str):
        return repr(value)
    return repr(value)


def as_quantity(name: str, value, kind: str) -> pint.Quantity:
    """Return ``value`` as a :data:`ureg` quantity of dimension ``kind``.

    Parameters
    ----------
    name : str
        Parameter name used in error messages.
    value : pint.Quantity, str or real or array_like
        Quantity, string with units, or number(s) in SI units.
    kind : str
        One of :data:`KINDS`.

    Raises
    ------
    ValueError
        If the dimension does not match ``kind`` or the value cannot be read.
    """
    if kind not in KINDS:
        raise ValueError(f"`kind` must be one of {', '.join(KINDS)}, got {kind!r}.")
    dim, si, what = KINDS[kind]
    q = None
    if isinstance(value, pint.Quantity):
        q = value
        if q._REGISTRY is not ureg:  # quantity from another registry: rebuild it here
            q = Q_(q.magnitude, str(q.units))
    elif isinstance(value, str):
        try:
            q = Q_(value.strip())
        except Exception as exc:  # pint raises several error types
            raise ValueError(
                f"`{name}` must be {what}, got {value!r} (not a quantity pint can read: {exc})."
            ) from None
        if not isinstance(q, pint.Quantity):  # a bare number in a string: SI
            q = Q_(float(q), si)
    elif isinstance(value, bool):
        raise ValueError(f"`{name}` must be {what}, got {value!r}.")
    elif isinstance(value, Real) or isinstance(value, (np.ndarray, list, tuple)):
        try:
            mag = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"`{name}` must be {what}, got {value!r}.") from None
        q = Q_(float(mag) if mag.ndim == 0 else mag, si)
    else:
        raise ValueError(f"`{name}` must be {what}, got {value!r}.")
    ok = q.dimensionless if kind == "angle" else q.check(dim)
    if not ok:
        raise ValueError(f"`{name}` must be {what}, got {_describe(q)}.")
    return q


def to_si(name: str, value, kind: str, *, positive: bool = False):
    """Return ``value`` in SI units as a float (or float array).

    Parameters
    ----------
    name : str
        Parameter name used in error messages.
    value : pint.Quantity, str or real or array_like
        See :func:`as_quantity`.
    kind : str
        One of :data:`KINDS` (``"tension"``, ``"length"``, ...).
    positive : bool
        Also require every value to be finite and strictly positive.

    Examples
    --------
    >>> to_si("tension", "4.9 N/m", "tension")
    4.9
    >>> round(to_si("volume", "7.8 uL", "volume"), 15)
    7.8e-09
    """
    q = as_quantity(name, value, kind)
    mag = q.to(KINDS[kind][1]).magnitude
    arr = np.asarray(mag, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"`{name}` must be finite, got {_describe(q)}.")
    if positive and not np.all(arr > 0):
        raise ValueError(f"`{name}` must be positive, got {_describe(q)}.")
    if arr.ndim == 0:
        return float(arr)
    return arr


def is_bare_number(value) -> bool:
    """True for a value that carries no unit, a real number or an array of them (read in SI
    units by :func:`to_si`).  Strings are read by pint, for which ``"2"`` is dimensionless."""
    if isinstance(value, (pint.Quantity, bool, str)):
        return False
    return isinstance(value, (Real, np.ndarray, list, tuple))


def si_unit(kind: str) -> str:
    """The SI unit string used for ``kind`` (e.g. ``"N/m"`` for ``"tension"``)."""
    return KINDS[kind][1]


def format_si(value: float, kind: str, unit: str | None = None, digits: int = 4) -> str:
    """Format an SI value of ``kind`` in ``unit`` (default: SI), e.g. ``"4.9 N/m"``."""
    unit = unit or si_unit(kind)
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    mag = Q_(value, si_unit(kind)).to(unit).magnitude
    return f"{mag:.{digits}g} {unit}"
