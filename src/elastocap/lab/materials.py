"""Named materials: liquids and sheets with their sources, and systems built from them.

A material set fixes some fields of a :class:`~elastocap.lab.PhysicalSystem` (quantities written
as in protocol files, with their uncertainties where the source gives them) and names the fields
it does not fix but that depend on it (``requires``): a liquid's contact angle depends on the
surfaces it wets, so ``water`` and ``glycerol`` leave it to the user; a sheet's thickness is not a
property of its material.  :func:`build_system` joins a preset, a liquid, a sheet and explicit
fields, in that order of precedence (later wins), and refuses a set whose ``requires`` are not
given explicitly, so that no value of one material silently stays with another.

Liquids (:data:`LIQUIDS`)
-------------------------
``water``
    Surface tension 72.75 mN/m and viscosity 1.0016 mPa s at 20 C (CRC Handbook of Chemistry and
    Physics, tables "Surface tension of water" and "Viscosity of water"; the IAPWS release on the
    surface tension of ordinary water gives 72.74 mN/m).  Contact angle: give it.
``glycerol``
    Surface tension 63.4 mN/m at 20 C (Jasper, J. Phys. Chem. Ref. Data 1, 841 (1972), as quoted
    by the CRC Handbook, "Surface tension of common liquids"; other compilations give 63.1-64.0)
    and viscosity 1.412 Pa s at 20 C (Segur & Oberstar, Ind. Eng. Chem. 43, 2117 (1951); CRC
    Handbook, "Viscosity of liquids").  Contact angle: give it.
``mineral-oil``
    The paper's "Mineral Oil light" on PVS (section 'Experiments'): surface tension
    32.1 +- 0.2 mN/m (Wilhelmy plate) and contact angle 23.5 +- 2.5 deg, as measured there.  The
    paper gives no viscosity; 0.15 Pa s is the presets' value, which reproduces its time scale
    t* ~ 400 s (:mod:`elastocap.lab.presets`; catalogues give about 0.03 Pa s).

Sheets (:data:`SHEETS`)
-----------------------
``pvs``
    The paper's poly-vinyl siloxane sheet (section 'Experiments'): E = 200 kPa, tau = 100 um; the
    paper gives no Poisson ratio, we take 0.5 (an incompressible elastomer).
``pdms``
    Sylgard 184 at the 10:1 ratio, cured at 25 C: E = 1.32 MPa (Johnston, McCluskey, Tan & Tracey,
    J. Micromech. Microeng. 24, 035017 (2014), who measure 1.32-2.97 MPa for curing at 25-200 C),
    nu = 0.5.  Thickness: give it.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Material", "LIQUIDS", "SHEETS", "material", "build_system", "MATERIAL_KINDS"]


@dataclass(frozen=True)
class Material:
    """A named set of :class:`~elastocap.lab.PhysicalSystem` fields (module docstring).

    ``values`` are written as in protocol files (``"32.1 +- 0.2 mN/m"``); ``requires`` are the
    fields that depend on the set but that it does not fix; ``source`` says where the numbers
    come from.
    """

    name: str
    kind: str
    description: str
    values: tuple
    requires: tuple
    source: str

    def as_dict(self) -> dict:
        return {
            "name": self.name,
            "kind": self.kind,
            "description": self.description,
            "values": dict(self.values),
            "requires": list(self.requires),
            "source": self.source,
        }


LIQUIDS = {
    m.name: m
    for m in (
        Material(
            "water",
            "liquid",
            "water at 20 C",
            (("surface_tension", "72.75 mN/m"), ("viscosity", "1.0016 mPa*s")),
            ("contact_angle",),
            "CRC Handbook of Chemistry and Physics: surface tension and viscosity of water at 20 C",
        ),
        Material(
            "glycerol",
            "liquid",
            "glycerol at 20 C",
            (("surface_tension", "63.4 mN/m"), ("viscosity", "1.412 Pa*s")),
            ("contact_angle",),
            "surface tension: Jasper, J. Phys. Chem. Ref. Data 1, 841 (1972) (CRC Handbook); viscosity: "
            "Segur & Oberstar, Ind. Eng. Chem. 43, 2117 (1951) (CRC Handbook), both at 20 C",
        ),
        Material(
            "mineral-oil",
            "liquid",
            "the paper's light mineral oil on PVS",
            (("surface_tension", "32.1 +- 0.2 mN/m"), ("contact_angle", "23.5 +- 2.5 deg"), ("viscosity", "0.15 Pa*s")),
            (),
            "surface tension and contact angle as measured in section 'Experiments' of the paper; the "
            "viscosity is the presets' 0.15 Pa s, inferred from the paper's t* ~ 400 s",
        ),
    )
}

SHEETS = {
    m.name: m
    for m in (
        Material(
            "pvs",
            "sheet",
            "the paper's poly-vinyl siloxane sheet",
            (("youngs_modulus", "200 kPa"), ("thickness", "100 um"), ("poisson_ratio", 0.5)),
            (),
            "E and tau from section 'Experiments' of the paper; nu = 0.5 (incompressible elastomer, "
            "not given in the paper)",
        ),
        Material(
            "pdms",
            "sheet",
            "Sylgard 184 PDMS, 10:1, cured at 25 C",
            (("youngs_modulus", "1.32 MPa"), ("poisson_ratio", 0.5)),
            ("thickness",),
            "Johnston et al., J. Micromech. Microeng. 24, 035017 (2014); nu = 0.5 (incompressible)",
        ),
    )
}

#: the kinds of material sets and their tables
MATERIAL_KINDS = {"liquid": LIQUIDS, "sheet": SHEETS}


def material(kind: str, name: str) -> Material:
    """The material set ``name`` of ``kind`` ("liquid" or "sheet").

    Raises
    ------
    ValueError
        Naming ``kind`` and the allowed names.
    """
    table = MATERIAL_KINDS.get(kind)
    if table is None:
        raise ValueError(f"`kind` must be one of {', '.join(MATERIAL_KINDS)}, got {kind!r}.")
    if not isinstance(name, str) or name not in table:
        raise ValueError(f"`{kind}` must be one of {', '.join(table)}, got {name!r}.")
    return table[name]


def build_system(*, preset: str | None = None, liquid: str | None = None, sheet: str | None = None, **fields):
    """A :class:`~elastocap.lab.PhysicalSystem` from a preset, material sets and fields.

    Parameters
    ----------
    preset : str, optional
        A preset of :mod:`elastocap.lab.presets`, the base.
    liquid, sheet : str, optional
        Material sets of :data:`LIQUIDS`, :data:`SHEETS`; their values replace the preset's.
    **fields
        Any :class:`~elastocap.lab.PhysicalSystem` field, as in protocol files; they replace
        everything else.  Without a preset the required fields must all come from the sets or here.

    Raises
    ------
    ValueError
        An unknown name, a field a set requires but that is not given, a missing required field,
        or a bad value (naming the field).
    """
    from .parameters import FIELDS, SYSTEM_KEYS
    from .presets import preset as preset_system
    from .system import PhysicalSystem

    unknown = set(fields) - set(SYSTEM_KEYS) - {"uncertainties"}
    if unknown:
        raise ValueError(f"unknown parameter(s) {sorted(unknown)}; allowed: {', '.join(SYSTEM_KEYS)}.")
    sets = [material(kind, name) for kind, name in (("liquid", liquid), ("sheet", sheet)) if name is not None]
    values = {}
    for m in sets:
        missing = [key for key in m.requires if key not in fields]
        if missing:
            raise ValueError(
                f"`{m.kind}` = {m.name!r} does not fix {', '.join(f'`{k}`' for k in missing)} "
                f"(it depends on more than the {m.kind}): give {'it' if len(missing) == 1 else 'them'}."
            )
        values.update(dict(m.values))
    values.update(fields)
    if preset is not None:
        return preset_system(preset).with_(**values)
    missing = [name for name, (_, required) in FIELDS.items() if required and name not in values]
    if missing:
        raise ValueError(
            f"missing {', '.join(f'`{k}`' for k in missing)}: give {'it' if len(missing) == 1 else 'them'} "
            "or a preset to start from (a system needs surface_tension, contact_angle, tension, "
            "volume and radius)."
        )
    return PhysicalSystem(**values)
