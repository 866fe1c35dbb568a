"""The adhesion test of ``sec:AdhesionTest`` (``fig:WaitExpt``): hold the gap, hang a load.

:func:`adhesion_test` runs the two-step protocol ``["hold for t_wait", "hang a LOAD load until
detached or t_max"]`` (gap control, then force control, :mod:`elastocap.dynamics.force_control`)
and reports how long the load stays; :func:`contact_start` gives a contacting starting state with
a residual liquid film, which the solver can peel (the exact contact state has H = 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .protocol import DEFAULT_MAX_DURATION, Protocol, ProtocolResult
from .system import PhysicalSystem

__all__ = [
    "AdhesionTest",
    "adhesion_test",
    "ContactStart",
    "contact_start",
    "RESIDUAL_FILM",
    "PULLED_DOWN",
    "load_step_outcome",
]

#: a load step that fails after pulling the plate down by at least this fraction of its height at
#: the lift ended where the model ends -- the sheet on the substrate (the sharp model's singular
#: step: 6.72 -> 2.14) -- and counts as "attached"; a failure with the plate near where it was (the
#: film's integrator failing two steps into the load: 47.66 -> 47.74, or a hair below by round-off)
#: says nothing about the outcome and stays "failed"
PULLED_DOWN = 0.1


@dataclass
class AdhesionTest:
    """Outcome of :func:`adhesion_test` (``sec:AdhesionTest``, ``fig:WaitExpt``).

    Attributes
    ----------
    t_wait : float
        Seconds the gap was held before the load was lifted.
    t_hold : float
        Seconds from lifting the load to detachment; ``inf`` if it stayed attached until
        ``t_max``; ``nan`` if the simulation failed before the outcome was known.
    outcome : str
        ``"detached"``; ``"held"`` (attached until ``t_max``); ``"attached"`` (the load
        pulled the plate down until the sheet touched the substrate or the drop reached the
        clamp, where the model ends: stuck, ``t_hold = inf``; a failed load step counts only
        once it has pulled the plate down by :data:`PULLED_DOWN`); ``"failed"`` (the simulation
        stopped before the outcome was known, e.g. during the wait).  ``message`` says why.
    force_at_lift : float
        Adhesive force [N] at the end of the wait (to compare with the load).
    load : float
        The load [N].
    hinf_at_lift, hinf_end : float
        Dimensionless clamp height just after lifting (the plate's jump) and at the end.
    """

    t_wait: float
    t_hold: float
    outcome: str
    force_at_lift: float
    load: float
    hinf_at_lift: float
    hinf_end: float
    message: str
    result: ProtocolResult = field(repr=False)


def adhesion_test(
    system: PhysicalSystem,
    load,
    t_wait,
    t_max=DEFAULT_MAX_DURATION,
    *,
    initial="flat",
    approach_from=None,
    detach_gap=None,
    **run_kwargs,
) -> AdhesionTest:
    """Hold the gap for ``t_wait``, lift ``load``, return how long it stays (``fig:WaitExpt``).

    The protocol ``["hold for t_wait", "hang a LOAD load until detached or t_max"]`` on
    ``system`` (its ``gap`` is the hold gap), with the load step under force control; with
    ``approach_from`` it starts at that gap and first lowers the clamp to the hold gap at the
    stage speed (``"lower to GAP at 5 um/s"``, fig:WaitExpt a), and ``t_wait`` counts from the
    arrival.  The runs carry the system's thin film and adhesion (:meth:`Protocol.run`).

    Parameters
    ----------
    system : PhysicalSystem
        With ``gap`` and ``viscosity`` set (e.g. ``preset("load-test")``).
    load : quantity or float
        Mass or force (pint quantity or string such as ``"2.7 g"``), or a force in N.
    t_wait, t_max : quantity or float
        Hold time (>= 0) and the longest load step (> 0), seconds if floats.
    initial : "flat", "contact", ...
        Starting state, as in :meth:`Protocol.run` (at ``approach_from`` if given, where
        ``"noncontact"`` is the bridged drop before the approach).
    approach_from : quantity or float, optional
        Starting clamp height [m] of the approach (above the hold gap).
    detach_gap : quantity, optional
        Clamp height at which the plate counts as fallen away under the load (the gap limit,
        default ``DETACH_ASPECT * L``).
    """
    load_n = _load_newtons(load)
    wait = _seconds("t_wait", t_wait, zero=True)
    t_max = _seconds("t_max", t_max)
    steps = ([f"hold for {wait!r} s"] if wait > 0 else []) + [f"hang a {load_n!r} N load until detached or {t_max!r} s"]
    start = system
    if approach_from is not None:
        from .protocol import STAGE_SPEED
        from .units import to_si

        g0 = to_si("approach_from", approach_from, "length", positive=True)
        if not g0 > system.gap:
            raise ValueError(f"`approach_from` must be above the hold gap {system.gap:g} m, got {approach_from!r}.")
        start = system.with_(gap=g0)
        steps = [f"lower to {system.gap!r} m at {STAGE_SPEED!r} m/s"] + steps
    res = Protocol(steps, start).run(initial=initial, detach_gap=detach_gap, **run_kwargs)
    seg = res.segments[-1] if res.segments else None
    if seg is None or seg.params.get("control") != "load":  # the wait did not finish
        f = float(res.force_N[-1]) if res.force.size else float("nan")
        return AdhesionTest(
            wait, float("nan"), "failed", f, load_n, float("nan"), float("nan"), f"during the wait: {res.message}", res
        )
    s = system
    t_lift = float(s.time_to_si(seg.t[0]))
    # the load step's first state is the wait's last one: its force is the force at lift
    prev = res.segments[-2] if len(res.segments) > 1 else None
    if prev is not None:
        f_lift = float(s.force_to_si(prev.force[-1]))
    else:
        start = res.protocol._initial(initial)
        f_lift = float(s.force_to_si(getattr(start, "force", 0.0)))
    h_lift, h_end = float(seg.hinf[0]), float(seg.hinf[-1])
    outcome = load_step_outcome(seg.status, h_lift, h_end)
    if outcome == "detached":
        t_hold = float(s.time_to_si(seg.t[-1])) - t_lift
    else:
        t_hold = math.inf if outcome in ("held", "attached") else float("nan")
    return AdhesionTest(
        t_wait=wait,
        t_hold=t_hold,
        outcome=outcome,
        force_at_lift=f_lift,
        load=load_n,
        hinf_at_lift=h_lift,
        hinf_end=h_end,
        message=seg.message,
        result=res,
    )


def load_step_outcome(status: str, h_lift: float, h_end: float) -> str:
    """The adhesion test's outcome from its load step's ``status`` and its clamp heights at the lift
    and at the end (:class:`AdhesionTest`): a failed step is "attached" only once the plate has been
    pulled down by :data:`PULLED_DOWN` of its lift height."""
    if status == "detached":
        return "detached"
    if status == "completed":
        return "held"
    if status == "flooded" or (status == "failed" and h_end < (1.0 - PULLED_DOWN) * h_lift):
        return "attached"
    return "failed"


def _load_newtons(load) -> float:
    """``load`` (a mass or a force: quantity, string, or a force in N) in newtons, in the range of
    :data:`~elastocap.lab.steps.STEP_RANGES`."""
    from .presets import STANDARD_GRAVITY
    from .steps import STEP_RANGES
    from .units import Q_, check_range, parse_quantity, to_si

    if isinstance(load, str):
        mag, unit = parse_quantity("load", load, "force")
        load = mag if unit is None else Q_(mag, unit)
    if hasattr(load, "check") and load.check("[mass]"):
        kg = to_si("load", load, "mass", positive=True)
        lo, hi, why = STEP_RANGES["load_mass"]
        return check_range("load", kg, lo, hi, "mass", load, why) * STANDARD_GRAVITY
    if hasattr(load, "check") and not load.check("[force]"):
        raise ValueError(f"`load` must be a mass or a force, got {load!r}.")
    newtons = to_si("load", load, "force", positive=True)
    if not isinstance(newtons, float):
        raise ValueError(f"`load` must be a single mass or force, got {load!r}.")
    lo, hi, why = STEP_RANGES["load_force"]
    return check_range("load", newtons, lo, hi, "force", load, why)


def _seconds(name: str, value, *, zero: bool = False) -> float:
    """A time in seconds within the steps' range (:data:`~elastocap.lab.steps.MIN_DURATION` to
    :data:`~elastocap.lab.steps.MAX_DURATION`), or 0 if ``zero`` allows it."""
    from .steps import MAX_DURATION, MIN_DURATION
    from .units import to_si

    t = to_si(name, value, "time")
    if not isinstance(t, float) or not (t == 0.0 and zero or MIN_DURATION <= t <= MAX_DURATION):
        low = "0 or " if zero else ""
        raise ValueError(f"`{name}` must be a time of {low}{MIN_DURATION:g} s to {MAX_DURATION:g} s, got {value!r}.")
    return t


#: default residual film under the contact disc of :func:`contact_start`, relative to H_M
RESIDUAL_FILM = 1e-2


@dataclass(frozen=True)
class ContactStart:
    """A contacting equilibrium with a residual film, usable as ``initial`` of a run.

    ``profile(R) = max(H_eq(R), film * H_M)``; the run renormalises the volume to 1.
    """

    equilibrium: object
    film: float

    def profile(self, r):
        return np.maximum(self.equilibrium.profile(r), self.film * self.equilibrium.h_m)

    def __getattr__(self, name):  # r_m, h_m, gamma, hinf, force, c, stable ...
        if name in ("r_m", "h_m", "gamma", "hinf", "force", "c", "stable", "energy"):
            return getattr(self.equilibrium, name)
        raise AttributeError(name)

    @property
    def contact(self) -> bool:
        return True


def contact_start(system: PhysicalSystem, film: float = RESIDUAL_FILM) -> ContactStart:
    """Strong adhesion as a hold leaves it: the stable contacting equilibrium of ``system``
    with a residual liquid film of ``film * H_M`` under the contact disc.

    A real hold never drains the film completely (``F_inf - F ~ t^(-1/4)``,
    ``eq:DimpleScaling``); starting from the exact contact state (a film of ``1e-6 H_M``)
    the lubrication solver cannot follow a subsequent peeling, a film of a percent of the
    meniscus height (2 um at the 0.21 mm meniscus of ``fig:TensionChange``) it can.
    """
    from elastocap.params import check_positive
    from elastocap.statics import equilibria

    film = check_positive("film", film)
    eqs = [e for e in equilibria(system.gamma, system.hinf, physics=system.physics) if e.stable and e.contact]
    if not eqs:
        raise ValueError(
            f"`system` has no stable contacting equilibrium at Gamma = {system.gamma:.4g}, H_inf = {system.hinf:.4g}."
        )
    return ContactStart(eqs[-1], film)
