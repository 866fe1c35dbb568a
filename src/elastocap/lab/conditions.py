"""Stop conditions of protocol steps and the statuses of a run: what the answers mean.

Statuses of a :class:`~elastocap.lab.result.ProtocolResult` (``lab run`` prints them):

``completed``
    Every step ran to its end.
``detached``
    The liquid bridge let go.  The thin-gap model has no rupture, so under gap control the
    bridge counts as detached when its adhesive force falls below ``DETACHED_FRACTION`` (1 %)
    of its peak, the largest force of the record so far (:func:`detachment`; the time and gap
    are interpolated between the two samples around the crossing, and the record ends at the
    first sample below).  Under a hanging load (force control) the force is the load: the
    bridge has let go when the plate falls away, its gap running to the gap limit.  In an
    ``until detached`` step this is the step's end (and the protocol's: there is nothing left
    to pull); elsewhere only a load can detach, and the run stops early.
``gap_limit``
    The clamp reached the gap limit ``detach_gap`` (default ``DETACH_ASPECT * L``: at
    ``h_inf = 0.15 L`` the paper's experiments leave the small-slope regime and the drop
    necks, section 'Experiments') under gap control while the bridge still held more than
    ``DETACHED_FRACTION`` of its peak force: the model ends there, the bridge had not let go.
``flooded``
    The meniscus reached the clamp (``R_M = 1``, an event of the dynamics), or the run ended
    at a gap and tension where the statics have no equilibrium at all
    (:func:`elastocap.statics.flooded`): nothing holds the drop inside the clamp, and the
    meniscus, still short of it, is spreading towards it (:func:`static_flooding`).
``failed``
    The integrator stopped (its message says why).

A force above the static capacity (:func:`above_capacity`: the largest force of any stable
equilibrium at that tension, :func:`elastocap.statics.adhesive_capacity`) is a transient --
a drop with no equilibrium spreading towards the clamp, viscous (Stefan) adhesion while the
clamp moves, or a membrane still relaxing -- and the run's ``notes`` say which.

Stop conditions
---------------
``until detached``
    Ends the step with status ``detached`` (above); reaching the gap limit first ends it with
    ``gap_limit``.
``until the force rises sharply``
    (stepwise lowering, section 'Experiments', 'Loading protocol': lower "until
    the force began to evolve dynamically (when an inflection point was seen in the
    real-time measured force as a function of time)").  After each stair the gap is
    fixed for the rest of the period; away from a fold the membrane relaxes to the new
    equilibrium in a time much shorter than a period (about a second in the paper's
    experiments), with a force that rises ever more slowly.  Past the lower fold of the
    equilibrium curve the non-contacting state is gone and the drop snaps towards contact:
    at fixed gap the force first accelerates, then levels off -- the inflection point the
    experimenters saw.  :func:`sharp_rise` tests exactly that: after the gap stopped, the
    force rises by more than ``SHARP_RISE`` (10 %) and its rate of rise increases at some
    time (a relaxation only slows down).  Each stair is sampled at the moment the gap stops
    and log-spaced after it (``SAMPLES_PER_STAIR``, :func:`stair_times`), so that a snap of a
    few seconds is seen.  Lowering stops after that stair.
"""

from __future__ import annotations

import numpy as np

from .statuses import CAPACITY_TOLERANCE, DETACH_ASPECT, DETACHED_FRACTION, STATUSES

__all__ = [
    "sharp_rise",
    "stair_times",
    "detachment",
    "static_flooding",
    "above_capacity",
    "STATUSES",
    "DETACH_ASPECT",
    "DETACHED_FRACTION",
    "CAPACITY_TOLERANCE",
    "SHARP_RISE",
    "SAMPLES_PER_STAIR",
    "STAIR_FIRST_SAMPLE",
]

#: relative force increase over the second half of a stair period that counts as sharp
SHARP_RISE = 0.10
#: output samples per stair of a stepwise step lowered "until the force rises sharply"
SAMPLES_PER_STAIR = 10


def sharp_rise(t, force, t_start: float, t_end: float, tol: float = SHARP_RISE) -> bool:
    """True if the force "begins to evolve dynamically" between ``t_start`` and ``t_end``.

    ``t_start`` is the moment the gap stopped changing.  The force must rise by more than
    ``tol`` (relative) from the first sample at or after ``t_start`` to the last one before
    ``t_end``, and its rate of rise must increase at some time (an inflection point in
    ``F(t)``, the experimenters' criterion, section 'Experiments'): a relaxation towards a
    nearby equilibrium only slows down, the snap towards contact first speeds up (module
    docstring).  Fewer than three samples in the period: False.
    """
    t, force = np.asarray(t, float), np.asarray(force, float)
    inside = (t >= t_start) & (t <= t_end)
    if inside.sum() < 3:
        return False
    ti, fi = t[inside], force[inside]
    if not fi[-1] > (1.0 + tol) * fi[0]:
        return False
    rate = np.diff(fi) / np.diff(ti)
    return bool(np.any(rate[1:] > rate[0]) and rate.max() > 0.0)


#: first sample of a stair after the gap stopped, as a fraction of the rest of the period
STAIR_FIRST_SAMPLE = 1e-3


def stair_times(duration: float, stop: float, n: int) -> np.ndarray:
    """Local output times of one stair: the moment ``stop`` the gap stops, then log-spaced
    to ``duration`` (``n`` in all)."""
    if n < 3 or not 0.0 < stop < duration:
        return duration * np.linspace(0.0, 1.0, n + 1)[1:]
    rest = stop + (duration - stop) * np.geomspace(STAIR_FIRST_SAMPLE, 1.0, n - 1)
    rest[-1] = duration
    return np.concatenate([[stop], rest])


def detachment(force, peak: float = -np.inf, fraction: float = DETACHED_FRACTION):
    """Index of the first sample whose force is below ``fraction`` of the peak so far, or None.

    ``peak`` is the largest force before these samples; the peak at a sample includes every
    sample up to it.  A record that never had a positive force has not detached.
    """
    force = np.asarray(force, dtype=float)
    running = np.maximum.accumulate(np.concatenate([[peak], force]))[1:]
    below = (running > 0.0) & (force < fraction * running)
    hits = np.flatnonzero(below)
    return int(hits[0]) if hits.size else None


def _statics_physics(physics):
    """A :class:`~elastocap.physics.Physics` from ``physics`` (one, or a number: the adhesion W)."""
    from elastocap.physics import Physics

    return physics if isinstance(physics, Physics) else Physics(film=0.0, adhesion=float(physics))


def static_flooding(gamma: float, hinf: float, physics=0.0) -> float | None:
    """The statics' flooding height at ``gamma`` if no equilibrium exists at ``hinf``, else None
    (:func:`elastocap.statics.flooded`, :func:`elastocap.statics.flooding_height`; ``physics`` a
    :class:`~elastocap.physics.Physics` or the adhesion W)."""
    from elastocap.statics import flooded, flooding_height

    ph = _statics_physics(physics)
    if not flooded(gamma, hinf, physics=ph):
        return None
    return float(flooding_height(gamma, physics=ph))


def above_capacity(force: float, gamma: float, physics=0.0):
    """The static capacity at ``gamma`` (:func:`elastocap.statics.adhesive_capacity`) if ``force``
    exceeds it by more than ``CAPACITY_TOLERANCE``, else None (``physics`` as for
    :func:`static_flooding`)."""
    from elastocap.statics import adhesive_capacity

    cap = adhesive_capacity(gamma, physics=_statics_physics(physics))
    return cap if force > cap.force * (1.0 + CAPACITY_TOLERANCE) else None
