"""Physical units for the virtual laboratory: one pint registry, one strict quantity parser.

Every dimensional input of :mod:`elastocap.lab` goes through :func:`to_si`, which
accepts

* a :class:`pint.Quantity` (from this registry, or any other pint registry),
* a string with units, ``"4.9 N/m"``, ``"7.8 uL"``, ``"23.5 deg"`` (this is how
  TOML protocol files give quantities),
* a plain real number (or array), taken to be in SI units already (radians for
  angles); a string holding only a number (``"0.1"``) is such a number too,

and returns the value as a float (or float array) in SI units, after checking
that the dimension is the expected one.  Errors are ``ValueError`` s naming the
parameter and the expected dimension, e.g.
"`tension` must be a tension [force/length], got 3 mm."

Quantity strings
----------------
Strings are untrusted input (protocol files, the command line): they are parsed, never
evaluated, by :func:`parse_quantity` with this grammar (at most :data:`MAX_QUANTITY_LENGTH`
characters in all)::

    quantity := number [unit]
    measured := number (+- | ±) number [unit]                   a value and its standard uncertainty
    number   := [+-] digits [. digits] [(e|E) [+-] digits]      a finite double
    unit     := term ((* | / | . | · | space) term)*            left to right: N/m/s = N/(m s)
    term     := name [(^ | **) [+-] digits]                     integer powers up to MAX_UNIT_POWER

A ``name`` is a unit of the registry with an optional SI prefix or plural (``mm``, ``um``,
``µm``, ``uL``, ``minutes``, ``mN``, ``deg``, ``°``), looked up by name alone: no
arithmetic, brackets or function calls are read, so nothing in a string costs more than its
length.  A number beyond the floating-point range (``1e400``), a non-zero number that
underflows to 0 (``1e-400``) or a value whose conversion to SI overflows is refused.

A ``measured`` string (``"32.1 +- 0.2 mN/m"``, the value and its standard uncertainty in the same
unit) is read by :func:`parse_measurement`, for the parameters of a system only
(:class:`~elastocap.lab.system.PhysicalSystem`); everywhere else (steps, run options) a ``+-`` is
refused with a message saying so.

The registry is exposed as :data:`ureg` (quantity class :data:`Q_`); use it to
build quantities that mix freely with the package's own, e.g.
``ureg.Quantity(4.9, "N/m")``.
"""

from __future__ import annotations

import math
import re
from numbers import Real

import numpy as np
import pint
from pint.util import UnitsContainer

__all__ = [
    "ureg",
    "Q_",
    "KINDS",
    "to_si",
    "as_quantity",
    "si_unit",
    "format_si",
    "is_bare_number",
    "parse_quantity",
    "parse_measurement",
    "parse_unit",
    "check_range",
    "MAX_QUANTITY_LENGTH",
    "MAX_UNIT_POWER",
    "EXAMPLE_OF",
]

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
    "energy": ("[energy]", "J", "an energy (a work)"),
}


#: longest quantity string accepted, in characters ("0.62 mm", "5 um/s", "7100 mN/m" need
#: a dozen; a bound keeps every string's cost proportional to a few dozen characters)
MAX_QUANTITY_LENGTH = 64
#: largest integer power of one unit in a quantity string (m^3 for volumes, J/m^2; 9 is plenty)
MAX_UNIT_POWER = 9

_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")
_NAME = re.compile(r"[^\W\d]+|°|%")
_POWER = re.compile(r"\s*(?:\^|\*\*)\s*([+-]?\d+)")
_OPERATOR = re.compile(r"\s*([*/.·⋅])\s*|\s+")
#: the sign between a value and its uncertainty: ``+-``, ``+/-`` or ``±``
_PLUS_MINUS = re.compile(r"\s*(?:\+-|\+/-|±)\s*")
#: unit names written with a symbol the registry does not know by itself
_ALIASES = {"°": "degree"}
#: units an angle may be given in (with SI prefixes, e.g. mrad)
_ANGLE_UNITS = {"radian", "degree", "arcminute", "arcsecond", "turn", "grade"}


class _UnitSyntax(ValueError):
    """Why a unit string is not read (completed with the parameter and the whole text)."""


#: an example quantity of each kind, for error messages
EXAMPLE_OF = {
    "length": "0.62 mm",
    "volume": "7.8 uL",
    "tension": "4.9 N/m",
    "surface_tension": "32.1 mN/m",
    "force": "26 mN",
    "mass": "2.7 g",
    "pressure": "100 Pa",
    "modulus": "200 kPa",
    "viscosity": "0.15 Pa*s",
    "time": "10 minutes",
    "speed": "5 um/s",
    "tension_rate": "0.5 N/m/s",
    "angle": "23.5 deg",
    "energy_per_area": "0.3 mJ/m^2",
    "energy": "30 uJ",
}


def _bad(name: str, text: str, why: str, kind: str | None = None) -> ValueError:
    what = (
        f"{KINDS[kind][2]} written as a number and a unit such as {EXAMPLE_OF[kind]!r}"
        if kind
        else "a number with a unit such as '0.62 mm' or '5 um/s'"
    )
    return ValueError(f"`{name}` must be {what}, got {text!r}: {why}.")


def _unit_name(word: str) -> str:
    try:
        return ureg.get_name(_ALIASES.get(word, word))
    except (pint.UndefinedUnitError, AttributeError, KeyError, ValueError):
        raise _UnitSyntax(f"{word!r} is not a unit") from None


def _parse_unit(text: str) -> pint.Unit:
    powers: dict[str, int] = {}
    text = text.rstrip()
    pos, sign, end = 0, 1, len(text)
    while True:
        m = _NAME.match(text, pos)
        if m is None:
            raise _UnitSyntax(
                f"expected a unit name at {text[pos:]!r} (arithmetic is not read)"
                if pos < end
                else "a unit is missing after the operator"
            )
        unit = _unit_name(m.group())
        pos = m.end()
        power = 1
        p = _POWER.match(text, pos)
        if p is not None:
            power = int(p.group(1))
            if not 0 < abs(power) <= MAX_UNIT_POWER:
                raise _UnitSyntax(
                    f"powers of units must be integers from -{MAX_UNIT_POWER} to "
                    f"{MAX_UNIT_POWER} other than 0, got {p.group(1)}"
                )
            pos = p.end()
        powers[unit] = powers.get(unit, 0) + sign * power
        if pos >= end:
            break
        op = _OPERATOR.match(text, pos)
        if op is None:
            raise _UnitSyntax(f"unexpected {text[pos:]!r} (arithmetic is not read)")
        sign = -1 if op.group(1) == "/" else 1
        pos = op.end()
    try:
        return ureg.Unit(UnitsContainer({k: v for k, v in powers.items() if v}))
    except Exception as exc:  # noqa: BLE001 - pint raises several error types
        raise _UnitSyntax(f"not a unit ({exc})") from None


def parse_unit(text: str, name: str = "unit") -> pint.Unit:
    """The unit written in ``text`` (the module's unit grammar), looked up name by name.

    Raises
    ------
    ValueError
        Unknown names, operators or powers, or more than :data:`MAX_QUANTITY_LENGTH`
        characters, naming ``name``.
    """
    if not isinstance(text, str) or len(text) > MAX_QUANTITY_LENGTH:
        raise ValueError(
            f"`{name}` must be a unit of at most {MAX_QUANTITY_LENGTH} characters such as "
            f"'mm' or 'um/s', got {text if not isinstance(text, str) else text[:20] + '...'!r}."
        )
    try:
        return _parse_unit(text.strip())
    except _UnitSyntax as exc:
        raise ValueError(f"`{name}` must be a unit such as 'mm' or 'um/s', got {text!r}: {exc}.") from None


def parse_quantity(name: str, text: str, kind: str | None = None):
    """Parse a quantity string: ``(value, unit)`` with ``unit`` None for a bare number.

    The module's grammar, at most :data:`MAX_QUANTITY_LENGTH` characters; ``value`` is a
    finite float.

    Examples
    --------
    >>> parse_quantity("gap", "0.62 mm")
    (0.62, <Unit('millimeter')>)
    >>> parse_quantity("tension", "0.1")
    (0.1, None)

    Raises
    ------
    ValueError
        Naming ``name`` (and what a quantity of ``kind`` looks like, if given): too long, not a
        number followed by a unit, a number beyond the floating-point range, an unknown unit.
    """
    if not isinstance(text, str):
        raise ValueError(f"`{name}` must be a string such as '0.62 mm', got {text!r}.")
    if len(text) > MAX_QUANTITY_LENGTH:
        raise ValueError(
            f"`{name}` must be a quantity of at most {MAX_QUANTITY_LENGTH} characters "
            f"such as '0.62 mm', got a string of {len(text)} characters."
        )
    body = text.strip()
    m = _NUMBER.match(body)
    if m is None:
        raise _bad(name, text, "it does not start with a number", kind)
    value = float(m.group())
    if not math.isfinite(value):
        raise _bad(
            name, text, f"{m.group()} is not a finite number (beyond the floating-point range, about 1.8e308)", kind
        )
    if value == 0.0 and re.search(r"[1-9]", re.split("[eE]", m.group())[0]):
        raise _bad(name, text, f"{m.group()} is too small to represent (it would be 0)", kind)
    rest = body[m.end() :].strip()
    if not rest:
        return value, None
    if _PLUS_MINUS.match(rest):
        raise _bad(
            name,
            text,
            "an uncertainty ('+-') is read only for the parameters of a system "
            "(PhysicalSystem fields, [system] keys, the options of `elastocap lab`)",
            kind,
        )
    try:
        return value, _parse_unit(rest)
    except _UnitSyntax as exc:
        raise _bad(name, text, str(exc), kind) from None


def parse_measurement(name: str, text: str, kind: str | None = None):
    """Parse a quantity string that may carry an uncertainty: ``(value, sigma, unit)``.

    ``"32.1 +- 0.2 mN/m"`` (or ``±``, ``+/-``) gives ``(32.1, 0.2, mN/m)``: the value and its
    standard uncertainty in the same unit; ``sigma`` is None without one (then as
    :func:`parse_quantity`) and ``unit`` None for bare numbers (SI).

    Examples
    --------
    >>> parse_measurement("surface_tension", "32.1 +- 0.2 mN/m")
    (32.1, 0.2, <Unit('millinewton / meter')>)

    Raises
    ------
    ValueError
        As :func:`parse_quantity`, and for a negative uncertainty, naming ``name``.
    """
    if not isinstance(text, str):
        raise ValueError(f"`{name}` must be a string such as '32.1 +- 0.2 mN/m', got {text!r}.")
    if len(text) > MAX_QUANTITY_LENGTH:
        return parse_quantity(name, text, kind) + (None,)  # refused there, naming the length
    body = text.strip()
    m = _NUMBER.match(body)
    pm = _PLUS_MINUS.match(body, m.end()) if m else None
    if pm is None:
        value, unit = parse_quantity(name, text, kind)
        return value, None, unit
    s = _NUMBER.match(body, pm.end())
    if s is None:
        raise _bad(name, text, "expected the uncertainty, a number, after '+-'", kind)
    unit_text = body[s.end() :]
    value, unit = parse_quantity(name, m.group() + unit_text, kind)
    sigma, _ = parse_quantity(f"{name} (uncertainty)", s.group() + unit_text, kind)
    if not sigma >= 0.0:
        raise _bad(name, text, f"the uncertainty must be >= 0, got {s.group()}", kind)
    return value, sigma, unit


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
            q = Q_(q.magnitude, parse_unit(str(q.units), name))
    elif isinstance(value, str):
        mag, unit = parse_quantity(name, value, kind)
        q = Q_(mag, si if unit is None else unit)  # a bare number in a string: SI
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
    ok = _is_angle(q) if kind == "angle" else q.check(dim)
    if not ok:
        raise ValueError(f"`{name}` must be {what}, got {value.strip() if isinstance(value, str) else _describe(q)}.")
    return q


def _is_angle(q: pint.Quantity) -> bool:
    """True for a dimensionless quantity in units of angle (or none): not percent, not ppm."""
    if not q.dimensionless:
        return False
    for unit in q.unit_items() if hasattr(q, "unit_items") else q._units.items():
        base = ureg.parse_unit_name(unit[0])
        if not base or base[0][1] not in _ANGLE_UNITS:
            return False
    return True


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
    with np.errstate(over="ignore", invalid="ignore"):
        mag = q.to(KINDS[kind][1]).magnitude
        arr = np.asarray(mag, dtype=float)
    given = repr(value) if isinstance(value, (str, Real)) else _describe(q)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"`{name}` must be finite in SI units ({KINDS[kind][1]}), got {given}.")
    if positive and not np.all(arr > 0):
        raise ValueError(f"`{name}` must be positive, got {given}.")
    if arr.ndim == 0:
        return float(arr)
    return arr


def is_bare_number(value) -> bool:
    """True for a value that carries no unit: a real number, an array of them, or a string
    holding only a number (``"0.1"``), all read in SI units by :func:`to_si`."""
    if isinstance(value, str):
        try:
            return parse_quantity("value", value)[1] is None
        except ValueError:
            return False
    if isinstance(value, (pint.Quantity, bool)):
        return False
    return isinstance(value, (Real, np.ndarray, list, tuple))


def check_range(name: str, si: float, lo: float, hi: float, kind: str, given, why: str = "") -> float:
    """Return ``si`` if ``lo <= si <= hi``, else raise ``ValueError`` naming ``name``, the range
    (in SI units of ``kind``) and the value as given (``why``: the range's reason)."""
    if not lo <= si <= hi:
        unit = si_unit(kind)
        reason = f" ({why})" if why else ""
        raise ValueError(
            f"`{name}` must be from {lo:g} to {hi:g} {unit}{reason}, got "
            f"{_describe(given) if not isinstance(given, float) else f'{given:g} {unit}'}."
        )
    return si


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
