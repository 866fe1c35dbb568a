"""The adhesion-test map of `fig:WaitExpt`: which (W, film, viscosity), if any, shows the experiment.

Each point is one test of :func:`elastocap.lab.adhesion_map.adhesion_map_point` (the load-test
system with the sheet's own bending stiffness, beta = 4.9e-5) at a solid-solid adhesion ``W``, a
film thickness [nm], a wait [s] and a viscosity [Pa s]; a *region* is one (W, film, viscosity) with
its row of waits, and it reproduces the experiment when every wait <= 4 s drops the load and every
wait >= 10 s holds it (:func:`elastocap.lab.adhesion_map.reproduces`).  The same function is the
sweep task ``adhesion_map`` (``elastocap sweep adhesion_map ...``, :mod:`elastocap.sweep.tasks`);
here its points are runs of the paper's memo (:mod:`elastocap._cache`).

:func:`seal_estimates` sizes the two effects the axisymmetric model on a rigid plate lacks, at the
seal of the sheet's test after the longest wait: the compliance of the ~100 um PVS coating of the
plate (section 'Experiments', 'Set-up') under the meniscus suction, against the film (at a seal the
meniscus height is of the order of the film, and the suction, ~1 MPa, exceeds the coating's modulus),
and the room
for non-axisymmetric (azimuthal) peeling of the sealed meniscus, whose perimeter holds hundreds of
bending lengths (the paper's conclusion, ``sec:concl``: "in practice, the adhesion fails via peeling
from one edge").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .._cache import spec

__all__ = [
    "MAP_ADHESIONS",
    "MAP_FILMS_NM",
    "MAP_WAITS",
    "MAP_VISCOSITIES",
    "MAP_CELLS",
    "FULL_MAP_ADHESIONS",
    "FULL_MAP_FILMS_NM",
    "FULL_MAP_WAITS",
    "FULL_MAP_VISCOSITIES",
    "units_map",
    "AdhesionMap",
    "seal_estimates",
    "COATING_THICKNESS",
    "COATING_MODULUS",
]

#: the axes of the map that ``elastocap paper`` runs: W, film [nm], t_wait [s] (one wait on each side
#: of the experiment's threshold), viscosity [Pa s] (the catalogue's 0.03, the end that drains
#: fastest and so favours holding), on :data:`MAP_CELLS` cells: 12 tests, ~20 s of CPU.
MAP_ADHESIONS = (0.0, 1.0, 2.0)
MAP_FILMS_NM = (5.0, 200.0)
MAP_WAITS = (4.0, 15.0)
MAP_VISCOSITIES = (0.03,)
#: cells of the paper's map runs: the force at lift moves by 0.2-6 % from the default mesh (measured),
#: against a load 5-7 times the force at lift, so no outcome changes
MAP_CELLS = 80
#: the axes of the issue's full map, run as a sweep (``elastocap sweep adhesion_map``, docs/bending.md:
#: 96 tests on the default mesh, all detached, 317 s on two local workers)
FULL_MAP_ADHESIONS = (0.0, 1.0, 2.0)
FULL_MAP_FILMS_NM = (5.0, 20.0, 44.0, 200.0)
FULL_MAP_WAITS = (1.0, 4.0, 10.0, 15.0)
FULL_MAP_VISCOSITIES = (0.03, 0.15)
#: the PVS coating of the plate: thickness [m] (section 'Experiments', "~100 um") and, taken to be the
#: sheet's PVS, Young's modulus [Pa]; incompressible (shear modulus E/3)
COATING_THICKNESS = 100e-6
COATING_MODULUS = 200e3


def _grid(map_adhesions, map_films, map_waits, map_viscosities):
    return [
        (float(w), float(f), float(t), float(m))
        for w in map_adhesions
        for f in map_films
        for m in map_viscosities
        for t in map_waits
    ]


def units_map(
    map_adhesions=MAP_ADHESIONS,
    map_films=MAP_FILMS_NM,
    map_waits=MAP_WAITS,
    map_viscosities=MAP_VISCOSITIES,
    map_cells: int | None = MAP_CELLS,
    map_t_max: float | None = None,
) -> dict:
    """``{(W, film_nm, t_wait, viscosity): Spec}`` of the map's tests (module docstring)."""
    from ..lab.adhesion_map import adhesion_map_point

    kw = {} if map_cells is None else {"cells": int(map_cells)}
    if map_t_max is not None:
        kw["t_max"] = float(map_t_max)
    return {p: spec(adhesion_map_point, *p, **kw) for p in _grid(map_adhesions, map_films, map_waits, map_viscosities)}


@dataclass(frozen=True)
class AdhesionMap:
    """The map's tests by point ``(W, film_nm, t_wait, viscosity)`` (dicts of
    :data:`elastocap.lab.adhesion_map.MAP_OUTPUTS`) and their regions."""

    points: dict
    waits: tuple
    regions: dict = field(default_factory=dict)

    @classmethod
    def from_points(cls, points: dict, map_waits=MAP_WAITS) -> "AdhesionMap":
        """Group ``points`` by region (W, film, viscosity) and judge each row of waits."""
        from ..lab.adhesion_map import reproduces

        waits = tuple(sorted({float(t) for t in map_waits}))
        rows: dict = {}
        for (w, f, t, m), out in points.items():
            rows.setdefault((w, f, m), {})[t] = out
        regions = {
            key: reproduces(waits, [row[t]["held"] if t in row else math.nan for t in waits])
            for key, row in rows.items()
        }
        return cls(dict(points), waits, regions)

    @property
    def reproducing(self) -> list:
        """The regions (W, film_nm, viscosity) that show the experiment."""
        return sorted(k for k, v in self.regions.items() if v)

    @property
    def undecided(self) -> list:
        """The regions where a deciding test failed."""
        return sorted(k for k, v in self.regions.items() if v is None)

    def values(self, key: str) -> list:
        """``key`` of every test that ran (finite values only)."""
        out = [float(p[key]) for p in self.points.values() if isinstance(p[key], (int, float))]
        return [v for v in out if math.isfinite(v)]

    def outcomes(self) -> dict:
        """How many tests ended in each outcome."""
        counts: dict = {}
        for p in self.points.values():
            counts[p["outcome"]] = counts.get(p["outcome"], 0) + 1
        return counts


def seal_estimates(system, h_m: float, r_m: float) -> dict:
    """The sizes of the two missing effects at a sealed meniscus of height ``h_m`` and radius ``r_m``
    [m] of ``system`` (module docstring).

    Returns

    * ``suction``: the meniscus pressure ``p = 2 gamma_s cos(theta) / h_M`` [Pa] (section 'Model');
      at a seal ``h_M`` is of the order of the film, and ``p`` is compared with the coating's
      modulus in ``suction_over_modulus``;
    * ``seal_width``: the width ``l = (beta H_M^2 / (2 Gamma))^(1/4) L`` [m] of the sheet's seal
      layer (:func:`elastocap.dynamics.bending_remesh.seal_layer` at this ``H_M``), over which the
      suction acts;
    * ``coating_deflection``: ``p l / E*`` [m] (``E* = E / (1 - nu^2)``, nu = 0.5), the order of the
      deflection of an elastic coating much thicker than ``l`` under a strip of suction ``p`` and
      width ``l`` (linear elasticity; with ``p > E`` only an order of magnitude), and its ratio to
      the film, ``coating_over_film``;
    * ``perimeter_bending_lengths``: ``2 pi r_M / sqrt(B/T)``, how many bending lengths the sealed
      meniscus's perimeter holds: the room for azimuthal modes of its peeling; ``bending_length``.
    """
    suction = 2.0 * system.wetting_tension / h_m
    H_m = h_m / system.vertical_scale
    width = (system.bending * H_m**2 / (2.0 * system.gamma)) ** 0.25 * system.radius if system.bending else math.nan
    e_star = COATING_MODULUS / (1.0 - 0.5**2)
    deflection = suction * width / e_star
    lb = system.bending_length
    return {
        "suction": suction,
        "suction_over_modulus": suction / COATING_MODULUS,
        "seal_width": width,
        "coating_deflection": deflection,
        "coating_over_film": deflection / system.film_thickness_used,
        "perimeter_bending_lengths": 2.0 * math.pi * r_m / lb if lb else math.nan,
        "bending_length": lb if lb else math.nan,
    }
