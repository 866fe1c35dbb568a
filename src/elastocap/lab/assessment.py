"""One system, every answer in SI: will it hold, with what force, how soon, at what cost to release.

:func:`assess` is what ``elastocap lab`` prints for a system with a gap:

* the static equilibria at the gap (``eq:RmTrans``, ``eq:ContactCondition``-``eq:ContactVol``,
  force ``eq:AdhesForce``) and the thresholds at the tension: the gaps of flooding, of contact
  onset and of the folds, and the static capacity (the largest force of any stable state);
* the approach to the static force from the dynamics (:func:`approach`): a run of
  :func:`elastocap.dynamics.simulate` from the flat start at the gap (``H = H_inf`` everywhere,
  the drop spread evenly under the flat sheet: the start of the paper's section 'Dynamics'), with
  the system's :attr:`~elastocap.lab.PhysicalSystem.physics`, and the times at which its force
  first reaches 50, 90 and 99 % of the static force of the stable state it approaches (and a
  load, if given);
* the quasi-static work of separation ``eq:Wadh`` of each detachment strategy (section
  'Detachment', :mod:`elastocap.detachment`) in joules: the dimensionless work times the energy
  scale ``gamma_s cos(theta) L^2`` (:func:`detachment_work`);
* the validity report (:meth:`~elastocap.lab.PhysicalSystem.validity`) and, when the system's
  fields carry uncertainties, their propagation (:mod:`elastocap.lab.uncertainty`).

"Holds" means that a stable equilibrium exists at the gap, i.e. the drop neither floods the clamp
nor has nothing to hold (its force is that state's); with a load, that the strongest stable
state's force is at least the load.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "Assessment",
    "Approach",
    "assess",
    "approach",
    "detachment_work",
    "strategy_warnings",
    "FRACTIONS",
    "DEFAULT_T_END",
]

#: fractions of the static force whose first arrival :func:`approach` reports
FRACTIONS = (0.5, 0.9, 0.99)
#: default length of the run of :func:`approach`, in units of t* (section 'Dynamics')
DEFAULT_T_END = 1e4


@dataclass(frozen=True)
class Approach:
    """The approach of the force to its static value, from a dynamics run (:func:`approach`).

    ``times[f]`` is the time [s] at which the force first reaches ``f`` times ``target_force``
    (None: not within the run); ``load_time`` the same for the load; ``final_force`` [N] and
    ``final_radius`` [m] (the meniscus) are those of the last output, at ``t_end`` [s].  ``target_force`` [N] and
    ``target_state`` ("contact" or "non-contact") describe the stable equilibrium the run ends
    nearest to (None if it ended without one: flooded, failed).  ``reason`` is set instead of a run
    when none was possible (then every other field is empty).
    """

    start: str = "flat"
    status: str = ""
    message: str = ""
    target_force: float | None = None
    target_state: str | None = None
    times: dict = field(default_factory=dict)
    load_time: float | None = None
    t_end: float = 0.0
    final_force: float = math.nan
    final_radius: float = math.nan
    cells: int = 0
    physics: str = ""
    reason: str = ""

    def as_dict(self) -> dict:
        d = dict(self.__dict__)
        d["times_s"] = {f"{int(round(100 * k))}%": v for k, v in self.times.items()}
        del d["times"]
        return d


def _first_crossing(t, f, level: float) -> float | None:
    """The first time ``f`` reaches ``level`` (linear between samples; ``t[0]`` if it starts there)."""
    above = np.flatnonzero(f >= level)
    if not above.size:
        return None
    k = int(above[0])
    if k == 0:
        return float(t[0])
    w = (level - f[k - 1]) / (f[k] - f[k - 1])
    return float(t[k - 1] + w * (t[k] - t[k - 1]))


def _no_run(reason: str) -> Approach:
    return Approach(reason=reason)


def approach(system, *, t_end=None, cells=None, load: float | None = None, fractions=FRACTIONS) -> Approach:
    """The dynamics from the flat start at the gap: when the force reaches the static force.

    Parameters
    ----------
    system : PhysicalSystem
        With ``gap`` and ``viscosity``.
    t_end : quantity or float, optional
        Length of the run (seconds if a float; default :data:`DEFAULT_T_END` t*).
    cells : int, optional
        Mesh cells (default: the dynamics' default mesh).
    load : float, optional
        A load [N] whose first arrival is reported too.

    Returns
    -------
    Approach
        With ``reason`` set (and no run) when the dynamics cannot start: no viscosity, a gap at
        which the flat drop floods (``pi H_inf <= 1``), or a sheet the dynamics refuse.
    """
    from elastocap.dynamics import simulate

    from .protocol import dynamics_refusal
    from .units import to_si

    if system.viscosity is None:
        return _no_run("the dynamics need the viscosity (its time scale t*): give `viscosity`")
    if not math.pi * system.hinf > 1.0:
        return _no_run("the flat start would flood the clamp (pi H_inf <= 1)")
    physics = system.physics
    try:
        dynamics_refusal(physics, "the sheet's bending (sheet_model='bending')")
        physics.check_dynamics()
    except ValueError as exc:
        return _no_run(str(exc).rstrip("."))
    ts = system.time_scale
    dur = DEFAULT_T_END if t_end is None else to_si("t_end", t_end, "time", positive=True) / ts
    res = simulate(system.gamma, system.hinf, dur, initial="flat", mesh=cells, physics=physics)
    t, f = system.time_to_si(res.t), system.force_to_si(res.force)
    stable = [e for e in system.equilibria() if e.stable]
    target = min(stable, key=lambda e: abs(e.force - f[-1])) if stable and res.status == "completed" else None
    times = {} if target is None else {fr: _first_crossing(t, f, fr * target.force) for fr in fractions}
    return Approach(
        status=res.status,
        message=res.message,
        target_force=None if target is None else target.force,
        target_state=None if target is None else ("contact" if target.contact else "non-contact"),
        times=times,
        load_time=None if load is None else _first_crossing(t, f, load),
        t_end=float(t[-1]) if t.size else 0.0,
        final_force=float(f[-1]) if f.size else math.nan,
        final_radius=float(system.radius_to_si(res.r_m[-1])) if t.size else math.nan,
        cells=int(res.mesh.n) if hasattr(res, "mesh") else 0,
        physics=str(physics),
    )


def _accepts_physics(fn) -> bool:
    try:
        return "physics" in inspect.signature(fn).parameters
    except (TypeError, ValueError):
        return False


def detachment_work(system) -> dict:
    """The quasi-static work of separation ``eq:Wadh`` of each strategy from the strongest stable
    state at the gap, in joules (module docstring).

    From a contacting state: ``yank`` (pull off at fixed tension) and ``optimal`` (raise the
    tension to the contact-loss point, then pull; :func:`elastocap.detachment.optimal_detachment`),
    with the tension the optimal peel ends at.  From a non-contacting state: the pull at fixed
    tension (no snap: ``-U``).  The strategies get the system's physics when their signature takes
    ``physics=``; otherwise a system with adhesion or bending is reported as not available.

    Returns
    -------
    dict
        ``energy_scale_J`` (``gamma_s cos(theta) L^2``), ``start`` ("contact", "non-contact" or
        None), ``strategies`` (list of ``{"strategy", "work_J", "work", ...}``) and ``note``.
    """
    from elastocap import detachment as dt

    scale = system.wetting_tension * system.radius**2
    out = {"energy_scale_J": scale, "start": None, "strategies": [], "note": ""}
    stable = [e for e in system.equilibria() if e.stable]
    if not stable:
        out["note"] = "no stable state at the gap: nothing to detach"
        return out
    strongest = stable[-1]
    out["start"] = "contact" if strongest.contact else "non-contact"
    physics = system.physics.statics
    g, h = system.gamma, system.hinf
    if strongest.contact:
        calls = [("yank", dt.yank, ()), ("optimal", dt.optimal_detachment, ())]
    else:
        calls = [("yank", dt.follow_path, ([dt.hinf_to(math.inf)],))]
    for name, fn, extra in calls:
        kwargs = {"start": "large"} if fn is dt.follow_path else {}
        if _accepts_physics(fn):
            kwargs["physics"] = physics
        elif not physics.is_paper:
            out["note"] = (
                f"the detachment strategies of this version solve the paper's model only; this "
                f"system has {physics} (elastocap.detachment.{fn.__name__} takes no physics)"
            )
            out["strategies"] = []
            return out
        res = fn(g, h, *extra, **kwargs)
        row = {
            "strategy": name,
            "work": float(res.work),
            "work_J": float(res.work) * scale,
            "status": getattr(res, "status", None) or res.path.status,
        }
        if name == "optimal":
            row["saving_vs_yank"] = float(res.saving_vs_yank)
            row["peel_to_tension_N_per_m"] = float(system.tension_from_gamma(g - res.delta_gamma))
        out["strategies"].append(row)
    return out


@dataclass(frozen=True)
class Assessment:
    """Everything :func:`assess` found for one system (module docstring); :meth:`as_dict` is the
    ``--json`` of ``elastocap lab``."""

    system: object
    equilibria: list
    capacity: object
    thresholds: dict
    approach: Approach | None
    detachment: dict | None
    warnings: list
    uncertainty: object = None
    load: float | None = None

    @property
    def holds(self) -> bool:
        """A stable state exists at the gap (and holds the load, if one is given)."""
        stable = [e for e in self.equilibria if e.stable]
        if not stable:
            return False
        return self.load is None or stable[-1].force >= self.load

    def as_dict(self) -> dict:
        eqs = [
            {"force_N": e.force, "r_m_m": e.r_m, "h_m_m": e.h_m, "c_m": e.c, "contact": e.contact, "stable": e.stable}
            for e in self.equilibria
        ]
        cap = self.capacity
        return {
            "holds": self.holds,
            "load_N": self.load,
            "equilibria": eqs,
            "capacity": {"force_N": cap.force, "gap_m": cap.gap, "attained": cap.attained, "where": cap.where},
            "thresholds_m": self.thresholds,
            "approach": None if self.approach is None else self.approach.as_dict(),
            "detachment": self.detachment,
            "warnings": list(self.warnings),
            "uncertainty": None if self.uncertainty is None else self.uncertainty.as_dict(),
        }


def thresholds(system) -> dict:
    """Gaps [m] of flooding, contact onset (None if the drop floods first) and the folds."""
    from elastocap.statics import fold_points

    out = {"flooding": system.flooding_gap(), "contact_onset": system.contact_onset_gap()}
    for f in fold_points(system.gamma, physics=system.physics):
        key = f"{f.kind}_fold"
        while key in out:
            key += "'"
        out[key] = float(system.hinf_to_gap(f.hinf))
    return out


def assess(system, *, load=None, dynamics: bool = True, detachment: bool = True, t_end=None, cells=None) -> Assessment:
    """Assess ``system`` at its gap (module docstring).

    Parameters
    ----------
    system : PhysicalSystem
        With ``gap`` set (``viscosity`` too for the dynamics).
    load : quantity or float, optional
        A load to hold (a force, or a mass weighed with standard gravity; newtons if a float).
    dynamics, detachment : bool
        Run the approach (:func:`approach`) and the detachment strategies (:func:`detachment_work`).
    t_end, cells
        Of the dynamics run (:func:`approach`).
    """
    from .adhesion import _load_newtons
    from .uncertainty import propagate

    if system.gap is None:
        raise ValueError("`system.gap` must be set to assess the system at a gap.")
    load_n = None if load is None else _load_newtons(load)
    report = system.validity(warn=False)
    eqs = system.equilibria()
    run = approach(system, t_end=t_end, cells=cells, load=load_n) if dynamics else None
    work = detachment_work(system) if detachment else None
    prop = propagate(system) if system.sigmas else None
    warned = [*report.violations(), *strategy_warnings(system, work)]
    return Assessment(system, eqs, system.adhesive_capacity(), thresholds(system), run, work, warned, prop, load_n)


def strategy_warnings(system, work: dict | None) -> list[str]:
    """What a detachment strategy asks beyond the model's range: the tension the optimal peel ends
    at, ``T_peel``, judged like the system's own tension by the Hookean assumption ``T/(E tau) << 1``
    (:mod:`.validity`; a warning when its verdict is "violated").  Nothing without the sheet's
    ``E`` and ``tau``."""
    from .validity import _verdict

    if not work or system.youngs_modulus is None or system.thickness is None:
        return []
    out = []
    for row in work["strategies"]:
        tension = row.get("peel_to_tension_N_per_m")
        if tension is None:
            continue
        ratio = tension / (system.youngs_modulus * system.thickness)
        if _verdict(ratio) == "violated":
            out.append(
                f"the optimal strategy raises the tension to {tension:.3g} N/m: T/(E tau) = {ratio:.2g}, "
                "beyond the Hookean range the model assumes (T/(E tau) << 1)"
            )
    return out
