"""The paper's experimental systems (section 'Experiments') as ready-made presets.

Materials (section 'Experiments', 'Set-up'): a PVS sheet (E = 200 kPa,
tau ~ 100 um) clamped on a circle of radius L = 15 mm over a PVS-coated glass
plate, with a droplet of light mineral oil (gamma_s = 32.1 mN/m, theta = 23.5 deg).

Viscosity
---------
The paper does not give the oil's viscosity; it quotes only the resulting time
scale t* = 12 mu L^4/(gamma_s V cos theta) ~ 400 s (section 'Dynamics').  For the
main experiment (V = 7.8 uL) t* = 400 s implies mu = 400 s * gamma_s V cos(theta)
/ (12 L^4) = 0.151 Pa s, so the presets use :data:`VISCOSITY` = 0.15 Pa s
(t* = 397 s at V = 7.8 uL, 378 s at 8.2 uL, 313 s at 9.9 uL, 310 s for the load
test).  Catalogue values for "light" mineral oil are nearer 0.03 Pa s, which
would give t* ~ 80 s: the 400 s of the paper is the number we honour here.

Use
---
:func:`preset` is the way to get a preset's system: ``preset("experiment-1")`` is the
:class:`~elastocap.lab.system.PhysicalSystem` to compute with.  :data:`PRESETS` holds the
provenance records (:class:`Preset`: the paper's label and quoted Gamma, the experiment's
steps) and ``PRESETS[name].system is preset(name)``; use it for those fields only.

Presets
-------
``experiment-1``, ``-2``, ``-3``
    ``fig:Experiment``: T = 4.9, 5.1, 5.2 N/m and V = 7.8, 8.2, 9.9 uL, for which
    the paper quotes Gamma = 1100, 970, 650 (``paper_gamma``).  The gap is set to
    0.75 mm, inside the bistable window of all three (0.57-0.92 mm) and in the
    measured range 0.4-2 mm.
``tension-change``
    ``fig:TensionChange``: h_inf = 1.1 mm, V = 7.8 uL, T raised from 2.5 N/m to
    7.1 N/m over ~10 s (the system holds the initial tension).
``load-test``
    ``sec:AdhesionTest``: gamma_s cos(theta) = 29 mN/m (the paper gives only the
    product; we keep theta = 23.5 deg and set gamma_s = 29 mN/m / cos 23.5 deg
    = 31.6 mN/m), T = 2 N/m, V = 10 uL, h_inf = 0.3 mm, a 2.7 g load.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .system import PhysicalSystem
from .units import Q_

__all__ = ["Preset", "PRESETS", "preset", "preset_names", "MATERIALS", "VISCOSITY", "STANDARD_GRAVITY"]

#: Pa s; chosen so that t* ~ 400 s for the main experiment (module docstring)
VISCOSITY = 0.15
#: m/s^2, converts the load test's mass to a force
STANDARD_GRAVITY = 9.80665
#: the sheet and liquid of section 'Experiments'
MATERIALS = {
    "surface_tension": Q_(32.1, "mN/m"),
    "contact_angle": Q_(23.5, "deg"),
    "radius": Q_(15.0, "mm"),
    "youngs_modulus": Q_(200.0, "kPa"),
    "thickness": Q_(100.0, "um"),
    "viscosity": Q_(VISCOSITY, "Pa*s"),
}
EXPERIMENT_GAP = Q_(0.75, "mm")


@dataclass(frozen=True)
class Preset:
    """A named system from the paper with its provenance.

    Attributes
    ----------
    name, description : str
    system : PhysicalSystem
    source : str
        Figure/section label of the paper.
    paper_gamma : float or None
        The Gamma the paper quotes for it (to compare with ``system.gamma``).
    protocol : tuple of str
        The experiment's steps, in :mod:`elastocap.lab.protocol` syntax.
    extras : dict
        Other numbers of the experiment (SI): ``final_tension`` [N/m],
        ``ramp_time`` [s], ``load_mass`` [kg].
    """

    name: str
    description: str
    system: PhysicalSystem
    source: str
    paper_gamma: float | None = None
    protocol: tuple[str, ...] = ()
    extras: dict = field(default_factory=dict, compare=False, hash=False)

    @property
    def load_force(self) -> float | None:
        """Weight of the load [N] (``load_mass * STANDARD_GRAVITY``), if any."""
        m = self.extras.get("load_mass")
        return None if m is None else m * STANDARD_GRAVITY


def _system(**kw) -> PhysicalSystem:
    return PhysicalSystem(**{**MATERIALS, **kw})


_FIXED_GAP_PROTOCOL = (
    "lower 5 um every 100 s until the force rises sharply",
    "hold for 10 minutes",
    "retract at 5 um/s until detached",
)


def _build() -> dict[str, Preset]:
    presets = {}
    for i, (t, v, g) in enumerate([(4.9, 7.8, 1100.0), (5.1, 8.2, 970.0), (5.2, 9.9, 650.0)], 1):
        presets[f"experiment-{i}"] = Preset(
            f"experiment-{i}",
            f"fixed-tension experiment, T = {t} N/m, V = {v} uL (paper: Gamma = {g:g})",
            _system(tension=Q_(t, "N/m"), volume=Q_(v, "uL"), gap=EXPERIMENT_GAP),
            "fig:Experiment",
            g,
            _FIXED_GAP_PROTOCOL,
        )
    presets["tension-change"] = Preset(
        "tension-change",
        "tension raised 2.5 -> 7.1 N/m over ~10 s at h_inf = 1.1 mm, V = 7.8 uL",
        _system(tension=Q_(2.5, "N/m"), volume=Q_(7.8, "uL"), gap=Q_(1.1, "mm")),
        "fig:TensionChange",
        None,
        ("hold for 60 s", "ramp tension to 7.1 N/m over 10 s", "hold for 60 s"),
        {"final_tension": 7.1, "ramp_time": 10.0},
    )
    wetting = Q_(29.0, "mN/m")
    theta = MATERIALS["contact_angle"]
    presets["load-test"] = Preset(
        "load-test",
        "adhesion test: gamma cos(theta) = 29 mN/m, T = 2 N/m, V = 10 uL, h_inf = 0.3 mm, 2.7 g",
        _system(
            surface_tension=wetting / math.cos(theta.to("rad").magnitude),
            tension=Q_(2.0, "N/m"),
            volume=Q_(10.0, "uL"),
            gap=Q_(0.3, "mm"),
        ),
        "sec:AdhesionTest",
        None,
        ("hold at 0.3 mm for 15 s", "lift a 2.7 g load until detached or 1 hour"),
        {"load_mass": 2.7e-3},
    )
    return presets


#: name -> :class:`Preset`, the provenance records; ``PRESETS[name].system is preset(name)``
PRESETS: dict[str, Preset] = _build()


def preset_names() -> list[str]:
    """Names accepted by :func:`preset`."""
    return list(PRESETS)


def preset(name: str) -> PhysicalSystem:
    """The :class:`PhysicalSystem` of preset ``name``: the one way to get a preset's system.

    ``preset(name)`` is ``PRESETS[name].system`` (the same object) with a clear error for an
    unknown name; :data:`PRESETS` keeps the provenance (``source``, ``paper_gamma``,
    ``protocol``, ``extras``).

    Examples
    --------
    >>> from elastocap.lab import preset
    >>> round(preset("experiment-1").gamma)
    1125

    Raises
    ------
    ValueError
        If ``name`` is unknown; the message lists the allowed names.
    """
    try:
        return PRESETS[name].system
    except (KeyError, TypeError):
        raise ValueError(f"unknown preset {name!r}; allowed: {', '.join(PRESETS)}.") from None
