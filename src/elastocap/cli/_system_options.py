"""Command-line options of a physical system: every ``PhysicalSystem`` field, presets and materials.

``elastocap lab`` and ``elastocap design`` describe a system the way a protocol file's ``[system]``
table does: ``--preset NAME`` as a base, ``--liquid NAME`` and ``--sheet NAME`` (named material
sets, :mod:`elastocap.lab.materials`), and one option per field (``--surface-tension 72mN/m``,
``--contact-angle 30deg``, ``--gap 0.5mm``; a value may carry its uncertainty, ``"32.1 +- 0.2 mN/m"``),
each read by the one quantity parser (:func:`elastocap.lab.units.parse_quantity`) and checked at
parse time with an error naming the option.  Only light modules are imported while the parser is
built.
"""

from __future__ import annotations

from ..lab.parameters import EDGES, FIELDS, SHEET_MODELS, SYSTEM_KEYS
from ._common import _usage

__all__ = [
    "add_system_options",
    "system_changes",
    "build_from_args",
    "check_support",
    "option_of",
    "in_option_names",
]

#: an example of each field, for the help
EXAMPLES = {
    "surface_tension": "72mN/m",
    "contact_angle": "30deg",
    "tension": "0.1N/m",
    "volume": "20uL",
    "radius": "10mm",
    "gap": "0.5mm",
    "viscosity": "1mPa.s",
    "youngs_modulus": "200kPa",
    "thickness": "100um",
    "adhesion_energy": "2.9mJ/m^2",
    "film_thickness": "35nm",
}
WHAT = {
    "surface_tension": "surface tension of the liquid",
    "contact_angle": "contact angle",
    "tension": "tension of the sheet",
    "volume": "drop volume",
    "radius": "clamp radius L",
    "gap": "clamp height h_inf above the plate",
    "viscosity": "viscosity of the liquid",
    "youngs_modulus": "Young's modulus of the sheet",
    "thickness": "thickness of the sheet",
    "adhesion_energy": "work of adhesion of sheet and plate in the liquid",
    "film_thickness": "liquid film the sheet keeps on the plate in the dynamics",
}


def option_of(name: str) -> str:
    """The command-line option of a system key: ``surface_tension`` -> ``--surface-tension``."""
    return "--" + name.replace("_", "-")


def in_option_names(message: str) -> str:
    """A library message with its `` `field` `` names written as the options that set them."""
    for key in (*SYSTEM_KEYS, "liquid", "sheet", "preset"):
        message = message.replace(f"`{key}`", option_of(key))
    return message


def _field(name: str):
    """argparse type: a value of field ``name`` as in a protocol file, checked, kept as text."""

    def parse(text: str) -> str:
        import warnings

        from ..lab.parameters import UnitsWarning, check_parameter, split_uncertainty

        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UnitsWarning)
                value, _ = split_uncertainty(name, text)
                check_parameter(name, value)
        except ValueError as exc:
            raise _usage(f"{option_of(name)}: {in_option_names(str(exc)).rstrip('.')}") from None
        return text

    parse.__name__ = name
    return parse


def _poisson(text: str):
    from ..lab.parameters import check_option

    try:
        return check_option("poisson_ratio", text)
    except ValueError as exc:
        raise _usage(f"--poisson-ratio: {str(exc).rstrip('.')}") from None


def add_system_options(parser, *, fields=tuple(FIELDS), with_preset: bool = True) -> None:
    """Add ``--preset``, ``--liquid``, ``--sheet`` and one option per field of ``fields`` (and the
    options ``--poisson-ratio``, ``--edge``, ``--sheet-model``)."""
    from ..lab.materials import LIQUIDS, SHEETS

    if with_preset:
        parser.add_argument("--preset", help="a preset of the paper as the base (see 'elastocap lab --list')")
    parser.add_argument(
        "--liquid",
        choices=list(LIQUIDS),
        help="a named liquid: its surface tension and viscosity (and, for the paper's oil, contact "
        "angle), with their sources ('elastocap lab --materials')",
    )
    parser.add_argument(
        "--sheet", choices=list(SHEETS), help="a named sheet: its Young's modulus, Poisson ratio (and thickness)"
    )
    group = parser.add_argument_group(
        "system",
        "PhysicalSystem fields, written as in a protocol file's [system] "
        "table (a number and a unit; a bare number is SI; a value may carry "
        "its uncertainty, e.g. '32.1 +- 0.2 mN/m')",
    )
    for name in fields:
        group.add_argument(option_of(name), type=_field(name), metavar="Q", help=f"{WHAT[name]}, e.g. {EXAMPLES[name]}")
    group.add_argument(
        "--poisson-ratio",
        type=_poisson,
        metavar="NU",
        help="Poisson ratio of the sheet, in (-1, 0.5] (default: the sheet's, or the elastomer's)",
    )
    group.add_argument("--edge", choices=EDGES, help="support of the sheet at the clamp (default: clamped)")
    group.add_argument(
        "--sheet-model",
        choices=SHEET_MODELS,
        help="membrane (the paper's, beta = 0; default) or bending (the sheet's own bending "
        "stiffness, from its Young's modulus, thickness and Poisson ratio)",
    )


def system_changes(args) -> dict:
    """The system keys given on the command line, ``{name: value}``."""
    return {name: getattr(args, name) for name in SYSTEM_KEYS if getattr(args, name, None) is not None}


def build_from_args(args, *, what: str):
    """The :class:`~elastocap.lab.PhysicalSystem` of the options (``UsageError`` naming the option)."""
    from ..lab.materials import build_system
    from . import UsageError

    preset = getattr(args, "preset", None)
    try:
        system = build_system(preset=preset, liquid=args.liquid, sheet=args.sheet, **system_changes(args))
    except ValueError as exc:
        raise UsageError(f"{what}: {in_option_names(str(exc)).rstrip('.')}") from None
    return check_support(system, args, what=what)


def check_support(system, args, *, what: str):
    """``system``, unless ``--edge pinned`` was given for a membrane (``UsageError``, exit 2): the
    membrane carries no bending moment, so its pinned edge is the clamped one (as ``elastocap
    equilibria --edge pinned`` without ``--bending`` is refused).  The Poisson ratio stays allowed:
    it sets the sheet's bending stiffness ``B`` in the validity table even for the membrane."""
    from . import UsageError

    if args.edge == "pinned" and system.sheet_model == "membrane":
        raise UsageError(
            f"{what}: --edge pinned needs --sheet-model bending: a membrane (the default) has no bending moment to free"
        )
    return system
