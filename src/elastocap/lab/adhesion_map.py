"""The map of the adhesion test (``sec:AdhesionTest``, ``fig:WaitExpt``) over what the paper leaves open.

The paper's test: the load-test system (``gamma_s cos(theta) = 29 mN/m``, ``T = 2 N/m``,
``V = 10 uL``, ``h_inf = 0.3 mm``, preset ``load-test``) holds the gap for ``t_wait``, then lifts a
2.7 g load (26.5 mN).  Observed: "dropped" for ``t_wait <= 4 s``, held for hours for
``t_wait >~ 10 s`` (overnight at 15 s).  Three inputs of the model are not measured: the solid-solid
adhesion ``w`` of sheet and plate across the oil (``W = w/(gamma_s cos theta)``), the thickness
``h_f`` of the liquid film the sheet keeps on the plate, and the oil's viscosity (the catalogue's
~0.03 Pa s or the 0.15 Pa s the presets infer from the paper's ``t* ~ 400 s``,
:mod:`elastocap.lab.presets`).  :func:`adhesion_map_point` runs one test at one choice of them, with
the sheet's own bending stiffness (``sheet_model="bending"``: ``beta = 4.9e-5``) or the membrane;
it is the sweep task ``adhesion_map`` (:mod:`elastocap.sweep.tasks`).

The viscosity enters only through ``t* = 12 mu L^4/(gamma_s V cos theta)``: at fixed ``W`` and film
the dimensionless test depends on ``t_wait/t*`` alone, and ``t_hold`` scales with ``t*``.

:func:`reproduces` is the paper's observation as a test of a row of waits: every wait
``<= 4 s`` drops the load and every wait ``>= 10 s`` holds it.
"""

from __future__ import annotations

import math
import time

__all__ = [
    "adhesion_map_point",
    "reproduces",
    "lift_meniscus",
    "map_system",
    "MAP_OUTPUTS",
    "DROP_WAIT",
    "HOLD_WAIT",
    "MAP_T_MAX",
    "HELD_OUTCOMES",
]

#: the experiment: dropped for every t_wait <= DROP_WAIT, held for every t_wait >= HOLD_WAIT [s]
DROP_WAIT, HOLD_WAIT = 4.0, 10.0
#: the load step's longest run [s] in the map: a load still attached then counts as held
MAP_T_MAX = 600.0
#: outcomes of :func:`elastocap.lab.adhesion.adhesion_test` that count as holding the load
HELD_OUTCOMES = ("held", "attached")
#: the outputs of :func:`adhesion_map_point` (the sweep's attrs)
MAP_OUTPUTS = {
    "outcome": "detached, held (attached until t_max), attached (pulled into contact) or failed",
    "held": "1 if the load stayed (held or attached), 0 if it dropped, NaN if the run failed",
    "t_hold": "seconds from the lift to detachment (inf: held until t_max)",
    "force_at_lift": "adhesive force at the end of the wait [N]",
    "h_m_at_lift": "meniscus height at the end of the wait [m]",
    "r_m_at_lift": "meniscus radius at the end of the wait [m]",
    "load": "the load [N]",
    "beta": "the bending stiffness B/(T L^2) the run used (0: membrane)",
    "eps": "the film thickness in units of V/L^2",
    "t_star": "the time scale t* [s] at this viscosity",
    "wall_time": "seconds of the run on the worker",
}


def map_system(
    adhesion: float = 0.0, film_nm: float | None = None, viscosity: float | None = None, sheet_model: str = "bending"
):
    """The load-test preset with the dimensionless adhesion ``W``, a film of ``film_nm`` nm (default:
    the dynamics' default film, 44 nm here), a viscosity [Pa s] (default the preset's 0.15) and
    ``sheet_model`` ("bending": the paper's PVS sheet, E = 200 kPa, tau = 100 um, nu = 0.5)."""
    from .presets import preset

    base = preset("load-test")
    changes = {"sheet_model": sheet_model}
    if adhesion:
        changes["adhesion_energy"] = float(adhesion) * base.wetting_tension
    if film_nm is not None:
        changes["film_thickness"] = float(film_nm) * 1e-9
    if viscosity is not None:
        changes["viscosity"] = float(viscosity)
    return base.with_(**changes)


def adhesion_map_point(
    adhesion,
    film_nm,
    t_wait,
    viscosity,
    sheet_model: str = "bending",
    load_mass: float = 2.7e-3,
    t_max: float = MAP_T_MAX,
    cells: int | None = None,
) -> dict:
    """One adhesion test of the map (module docstring): hold ``t_wait`` s, lift ``load_mass`` kg.

    Parameters
    ----------
    adhesion : float
        ``W = w/(gamma_s cos theta)``, 0 to 2 in the map.
    film_nm : float
        Film thickness [nm] (5 to 200 in the map).
    t_wait : float
        Wait at the gap before the lift [s] (>= 0).
    viscosity : float
        Oil viscosity [Pa s].
    sheet_model : "bending" or "membrane"
    load_mass : float
        The load [kg] (2.7 g).
    t_max : float
        The load step's longest run [s].
    cells : int, optional
        Mesh cells of the dynamics (default: their default mesh).

    Returns
    -------
    dict
        :data:`MAP_OUTPUTS`; a run that failed is the outcome "failed" (``held`` NaN), not an error.
    """
    from .adhesion import adhesion_test
    from .presets import STANDARD_GRAVITY

    system = map_system(adhesion, film_nm, viscosity, sheet_model)
    kw = {} if cells is None else {"mesh": int(cells)}
    wall = time.perf_counter()
    r = adhesion_test(system, float(load_mass) * STANDARD_GRAVITY, float(t_wait), float(t_max), **kw)
    h_m, r_m = lift_meniscus(r)
    held = 1.0 if r.outcome in HELD_OUTCOMES else 0.0 if r.outcome == "detached" else math.nan
    return {
        "outcome": r.outcome,
        "held": held,
        "t_hold": float(r.t_hold),
        "force_at_lift": float(r.force_at_lift),
        "h_m_at_lift": h_m,
        "r_m_at_lift": r_m,
        "load": float(r.load),
        "beta": float(system.physics.bending),
        "eps": float(system.film),
        "t_star": float(system.time_scale),
        "wall_time": time.perf_counter() - wall,
    }


def lift_meniscus(test) -> tuple[float, float]:
    """Meniscus height and radius [m] at the lift of an :class:`~elastocap.lab.adhesion.AdhesionTest`
    (the last state of the wait; NaN without one)."""
    segs = test.result.segments
    if len(segs) < 2:
        return float("nan"), float("nan")
    s, wait = test.result.protocol.system, segs[-2]
    return float(s.hinf_to_gap(wait.h_m[-1])), float(s.radius_to_si(wait.r_m[-1]))


def reproduces(waits, held) -> bool | None:
    """Whether a row of tests (``waits`` [s] and their ``held``: 1, 0 or NaN) shows the experiment:
    every wait ``<= DROP_WAIT`` dropped the load and every wait ``>= HOLD_WAIT`` held it.  None if a
    wait that decides it failed (NaN)."""
    decisive = [(w, h) for w, h in zip(waits, held) if w <= DROP_WAIT or w >= HOLD_WAIT]
    if any(not math.isfinite(h) for _, h in decisive):
        return None
    return all((h == 0.0) if w <= DROP_WAIT else (h == 1.0) for w, h in decisive)
