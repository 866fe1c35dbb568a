"""The parameters of a :class:`~elastocap.lab.system.PhysicalSystem`: their kinds and ranges.

Every dimensional parameter takes a pint quantity (``Q_(7.8, "uL")``) or a string with units
(``"7.8 uL"``).  A bare number is read in SI units (m^3, N/m, radians, ...), because the
package's own conversions return SI floats and pass them back (``with_(tension=...)``); but
because a bare 7.8 meant as microlitres would silently become 7.8 m^3, every bare number
outside the plausible range of :data:`PLAUSIBLE_SI` for a bench-top capillary adhesive
raises a :class:`UnitsWarning` that shows how to give units.  Values given with units are
not second-guessed (the validity report still judges them), except that every value, however
given, must lie in the wide ranges of :data:`ACCEPTED_SI`: beyond them no material or drop
realises the model (a gap below the size of an atom, a tension of 1e300 N/m), and a
``ValueError`` names the parameter and its range.  Strings are read by
:func:`elastocap.lab.units.parse_quantity` (a number and a unit, never evaluated); a string
holding only a number (``"0.1"``) is a bare number, in SI units.

Besides the quantities of :data:`FIELDS` a system has the options of :data:`OPTIONS`: the Poisson
ratio ``nu`` of the sheet (a bare number), the support of its edge and the sheet model, the choice
between the paper's membrane and the sheet with its bending stiffness (:func:`check_option`).

Uncertainties
-------------
A quantity may carry its standard uncertainty: a string ``"32.1 +- 0.2 mN/m"``
(:func:`elastocap.lab.units.parse_measurement`) or a pair ``(value, sigma)`` of quantities, strings
or, both bare, SI numbers (:func:`split_uncertainty`).  A bare sigma beside a value with units is
refused: ``("32.1 mN/m", 0.2)`` would read 0.2 N/m.
"""

from __future__ import annotations

import math
import warnings

__all__ = [
    "check_parameter",
    "check_option",
    "check_sigma",
    "split_uncertainty",
    "PLAUSIBLE_SI",
    "ACCEPTED_SI",
    "UnitsWarning",
    "FIELDS",
    "OPTIONS",
    "SYSTEM_KEYS",
    "SHEET_MODELS",
    "EDGES",
]

#: parameter -> (kind of :data:`elastocap.lab.units.KINDS`, required)
FIELDS = {
    "surface_tension": ("surface_tension", True),
    "contact_angle": ("angle", True),
    "tension": ("tension", True),
    "volume": ("volume", True),
    "radius": ("length", True),
    "gap": ("length", False),
    "viscosity": ("viscosity", False),
    "youngs_modulus": ("modulus", False),
    "thickness": ("length", False),
    "adhesion_energy": ("energy_per_area", False),
    "film_thickness": ("length", False),
}

#: the sheet models a system may use: the paper's membrane (beta = 0) or the sheet with its
#: bending stiffness beta = B / (T L^2) (docs/bending.md)
SHEET_MODELS = ("membrane", "bending")
#: supports of the sheet at the clamp radius (:data:`elastocap.physics.EDGES`)
EDGES = ("clamped", "pinned")
#: the options of a system that are not quantities: name -> default
OPTIONS = {"poisson_ratio": 0.5, "edge": "clamped", "sheet_model": "membrane"}
#: every key a system takes ([system] tables, ``PhysicalSystem.with_``, the options of ``lab``)
SYSTEM_KEYS = (*FIELDS, *OPTIONS)

#: plausible SI ranges of bare numbers (module docstring); outside them a UnitsWarning
PLAUSIBLE_SI = {
    "surface_tension": (1e-3, 1.0),  # N/m: surfactant solutions .. mercury
    "contact_angle": (0.0, math.pi / 2),  # rad
    "tension": (1e-4, 1e4),  # N/m
    "volume": (1e-15, 1e-3),  # m^3: a picolitre .. a litre
    "radius": (1e-6, 10.0),  # m
    "gap": (1e-9, 1.0),  # m
    "viscosity": (1e-5, 1e5),  # Pa s
    "youngs_modulus": (1.0, 1e12),  # Pa
    "thickness": (1e-9, 0.1),  # m
    "adhesion_energy": (0.0, 10.0),  # J/m^2
    "film_thickness": (0.0, 1e-5),  # m: none (the sharp model) .. 10 um
}
#: SI ranges every value must lie in, however given (module docstring): (low, high, why); the
#: contact angle has its own rule ([0, 90) degrees) and the film thickness the dynamics' range
ACCEPTED_SI = {
    "surface_tension": (
        1e-8,
        10.0,
        "below the ultralow interfacial tensions of microemulsions, 1e-6 N/m, to above molten metals' 2 N/m",
    ),
    "tension": (1e-7, 1e8, "from a lipid bilayer's 1e-6 N/m to a steel plate at its yield stress"),
    "volume": (1e-30, 1e9, "from an atom's volume to a cubic kilometre"),
    "radius": (1e-10, 1e3, "from the size of an atom to a kilometre"),
    "gap": (1e-10, 1e3, "from the size of an atom to a kilometre"),
    "viscosity": (1e-7, 1e15, "below any gas's 1e-5 Pa s to above glass and ice"),
    "youngs_modulus": (1e-3, 1e13, "from the softest gels to above diamond's 1.2e12 Pa"),
    "thickness": (1e-10, 1e3, "from a single atomic layer to a kilometre"),
    "adhesion_energy": (0.0, 1e4, "none to a thousand times the strongest solid-solid bonds"),
}
#: the unit each parameter is suggested in (messages) and shown in (reports)
DISPLAY_UNITS = {
    "surface_tension": "mN/m",
    "contact_angle": "deg",
    "tension": "N/m",
    "volume": "uL",
    "radius": "mm",
    "gap": "mm",
    "viscosity": "Pa*s",
    "youngs_modulus": "kPa",
    "thickness": "um",
    "adhesion_energy": "mJ/m^2",
    "film_thickness": "nm",
}


class UnitsWarning(UserWarning):
    """A bare number for a dimensional parameter is implausible when read in SI units."""


def check_parameter(name: str, value, *, stacklevel: int = 2) -> float:
    """One :class:`PhysicalSystem` parameter in SI units, checked as the constructor does.

    A quantity, a string (:func:`elastocap.lab.units.parse_quantity`) or a bare number (SI,
    with a :class:`UnitsWarning` outside :data:`PLAUSIBLE_SI`); the value must lie in
    :data:`ACCEPTED_SI`.  The command line checks its ``--gap``, ``--tension`` with it.

    Raises
    ------
    ValueError
        Naming ``name``: an unknown parameter, the wrong dimension, a value out of range.
    """
    from .units import check_range, is_bare_number, si_unit, to_si

    if name not in FIELDS:
        raise ValueError(f"unknown parameter {name!r}; allowed: {', '.join(FIELDS)}.")
    kind = FIELDS[name][0]
    bare = is_bare_number(value)
    si = to_si(name, value, kind, positive=kind not in ("angle", "energy_per_area") and name != "film_thickness")
    if not isinstance(si, float):
        raise ValueError(f"`{name}` must be a single value, got an array.")
    if name == "contact_angle" and not 0.0 <= si < math.pi / 2:
        hint = f" (a bare number is read in radians: did you mean '{value} deg'?)" if bare else ""
        raise ValueError(
            f"`contact_angle` must be in [0, 90) degrees (a wetting liquid, cos > 0), "
            f"got {math.degrees(si):.4g} deg{hint}."
        )
    if name in ("adhesion_energy", "film_thickness") and not (math.isfinite(si) and si >= 0.0):
        raise ValueError(f"`{name}` must be >= 0 (and finite), got {value!r}.")
    if name in ACCEPTED_SI:
        lo, hi, why = ACCEPTED_SI[name]
        check_range(name, si, lo, hi, kind, value, why)
    if bare:
        lo, hi = PLAUSIBLE_SI[name]
        if not lo <= si <= hi:
            number = value.strip() if isinstance(value, str) else repr(value)
            warnings.warn(
                f"`{name}` = {value!r} has no units and is read as {si:g} {si_unit(kind)} (SI), "
                f"outside the plausible range [{lo:g}, {hi:g}] {si_unit(kind)} for this model; "
                f"give units, e.g. Q_({number}, {DISPLAY_UNITS[name]!r}) or '{number} {DISPLAY_UNITS[name]}'.",
                UnitsWarning,
                stacklevel=stacklevel,
            )
    return si


def check_option(name: str, value):
    """One option of :data:`OPTIONS` checked: the Poisson ratio (a number in (-1, 0.5], also as a
    string holding only a number) or one of the allowed words.

    Raises
    ------
    ValueError
        Naming ``name`` and what is allowed.
    """
    if name == "poisson_ratio":
        from .units import parse_quantity

        number = value
        if isinstance(value, str):
            number, unit = parse_quantity(name, value)
            if unit is not None:
                raise ValueError(f"`poisson_ratio` is a number without units, got {value!r}.")
        if isinstance(number, bool) or not isinstance(number, (int, float)) or not -1.0 < number <= 0.5:
            raise ValueError(
                f"`poisson_ratio` must be a number in (-1, 0.5] (0.5: an incompressible elastomer), got {value!r}."
            )
        return float(number)
    allowed = {"edge": EDGES, "sheet_model": SHEET_MODELS}.get(name)
    if allowed is None:
        raise ValueError(f"unknown option {name!r}; allowed: {', '.join(OPTIONS)}.")
    if value not in allowed:
        raise ValueError(f"`{name}` must be one of {', '.join(map(repr, allowed))}, got {value!r}.")
    return value


def check_sigma(name: str, sigma, *, bare_value: bool) -> float:
    """The standard uncertainty of quantity ``name`` in SI units (>= 0, finite).

    A bare number is read in SI units only when the value is a bare number too (module docstring).
    """
    from .units import is_bare_number, to_si

    kind = FIELDS[name][0]
    if is_bare_number(sigma) and not bare_value:
        raise ValueError(
            f"the uncertainty of `{name}` must carry units like its value (e.g. "
            f"'{DISPLAY_UNITS[name]}'), got the bare number {sigma!r}."
        )
    si = to_si(f"{name} (uncertainty)", sigma, kind)
    if not isinstance(si, float) or not (math.isfinite(si) and si >= 0.0):
        raise ValueError(f"the uncertainty of `{name}` must be a single value >= 0, got {sigma!r}.")
    return si


def split_uncertainty(name: str, value):
    """``(value, sigma_si)`` of a quantity that may carry its uncertainty (module docstring):
    ``value`` as given without the uncertainty, ``sigma_si`` None without one."""
    from .units import Q_, is_bare_number, parse_measurement

    if isinstance(value, str) and any(t in value for t in ("+-", "±")):
        mag, sigma, unit = parse_measurement(name, value, FIELDS[name][0])
        if sigma is None:
            return value, None
        if unit is None:
            return mag, check_sigma(name, sigma, bare_value=True)
        return Q_(mag, unit), check_sigma(name, Q_(sigma, unit), bare_value=False)
    if isinstance(value, (tuple, list)) and len(value) == 2:
        v, sigma = value
        return v, check_sigma(name, sigma, bare_value=is_bare_number(v))
    return value, None
