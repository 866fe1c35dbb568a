"""The numerical hand-off between the runs of a protocol: a fresh mesh after contact.

A run keeps its mesh when it is continued, and the dynamics refine it where the membrane
touches the film (cells of ~6e-5 in ``R/R_M`` at the sealed meniscus).  When the bridge
later comes off contact (the retraction of the loading protocol), the non-contacting drop
on that mesh costs the integrator a hundred times more steps, most of them Newton failures
(measured: 5962 steps for 20 s of a 5 um/s retraction against 47 on the default mesh, with
or without the film).  Moves at constant speed therefore run in ``MOVE_CHUNKS`` pieces, and
before each piece a non-contacting state (``H_min`` above ``NONCONTACT_RATIO * H_M`` and
``NONCONTACT_FILMS`` film thicknesses) on a mesh much finer than the default one
(:data:`REFINED_MESH`) is carried over to the default mesh of its cell count
(:func:`fresh_mesh_start`: cell averages of its profile, volume 1).

A sheet with bending stiffness (``physics.bending > 0``) is carried over differently: its
fourth-order pressure needs the smooth mesh (``Mesh.graded(smooth=True)``) and data without the
kinks of a piecewise-linear profile, so its Result is continued onto the default bending mesh of
its cell count by the dynamics' own conservative transfer (:func:`elastocap.dynamics.start.transfer`,
volume and ``R_M`` unchanged, the stiff transient relaxed by the bending closure's
``transferred_state``), keeping its time.
"""

from __future__ import annotations

import numpy as np

__all__ = ["fresh_mesh_start", "MOVE_CHUNKS", "NONCONTACT_RATIO", "NONCONTACT_FILMS", "REFINED_MESH"]

#: moves at constant speed run in this many pieces (module docstring)
MOVE_CHUNKS = 32
#: a state with H_min above this fraction of H_M has no contact and no dimple
NONCONTACT_RATIO = 0.5
#: ... and above this many film thicknesses (a sealed meniscus rests on the film)
NONCONTACT_FILMS = 100.0
#: a mesh whose smallest cell is below this fraction of the default mesh's is "refined"
REFINED_MESH = 0.25


class _RemappedStart:
    """The last state of a Result as a profile, to restart on another mesh (contact=True keeps
    ``simulate`` from re-equilibrating it)."""

    contact = True

    def __init__(self, result):
        r, h = result.profile(-1)
        self._r, self._h = np.asarray(r, float), np.asarray(h, float)
        self.r_m, self.h_m = float(result.r_m[-1]), float(result.h_m[-1])

    def profile(self, r):
        return np.interp(r, self._r, self._h)


def fresh_mesh_start(result):
    """A starting state for ``simulate`` equal to ``result``'s last one, to run on a fresh mesh,
    or None if ``result`` is in contact or already on a mesh no finer than the default one.

    (Module docstring: the cell averages of the last profile on the default
    graded mesh of the same number of cells, scaled to volume 1.)
    """
    if not hasattr(result, "mesh") or not len(result.t):
        return None
    eps = float(result.params.get("film", 0.0) or 0.0)
    if not result.h_min[-1] > max(NONCONTACT_RATIO * result.h_m[-1], NONCONTACT_FILMS * eps):
        return None  # in contact, sealed on the film, or dimpled
    n = len(result.mesh.nodes)
    if np.diff(result.mesh.nodes).min() >= REFINED_MESH * np.diff(_default_mesh_of(result, n).nodes).min():
        return None
    return _RemappedStart(result)


def _bending(result) -> bool:
    """True if ``result`` is a run of a sheet with bending stiffness."""
    return float(result.params.get("bending", 0.0) or 0.0) > 0.0


def _default_mesh_of(result, n: int):
    """The default mesh of ``n`` cells of ``result``'s physics (smooth for a bending sheet)."""
    from elastocap.dynamics.mesh import Mesh

    return Mesh.graded(n, smooth=_bending(result))


def next_segment(
    state,
    controls_from,
    duration: float,
    times,
    *,
    fresh: bool,
    stop_hinf: float,
    load: float | None = None,
    **simulate_kwargs,
):
    """Run the next segment of a protocol from ``state``; return ``(result, note)``.

    Parameters
    ----------
    state : Result, Equilibrium, "flat", ...
        The previous segment (continued from its last time and mesh) or the starting state.
    controls_from : callable(origin) -> (hinf, gamma)
        The segment's controls with their time 0 at the dimensionless time ``origin``
        (``t0``, the last time of ``state``, or 0 on a fresh mesh).
    duration : float
        Dimensionless length of the segment.
    times : ndarray
        Dimensionless output times, counted like ``state``'s (from its last time ``t0``).
    fresh : bool
        May start on a fresh mesh (a piece of a move, :func:`fresh_mesh_start`).
    stop_hinf : float
        ``simulate``'s ``stop_hinf`` (the detach gap).
    load : float, optional
        Dimensionless hanging load: force control, the gap is an output.
    **simulate_kwargs
        Passed on (``mesh`` only for a start that is not a Result).

    ``note`` says when the state was carried over to a fresh mesh (None otherwise).  The
    result's times continue ``state``'s in every case.
    """
    from elastocap.dynamics import simulate

    continued = hasattr(state, "t")
    t0 = float(state.t[-1]) if continued else 0.0
    remapped = fresh_mesh_start(state) if fresh else None
    kwargs = dict(simulate_kwargs)
    if continued:  # a continued Result keeps its own mesh
        kwargs.pop("mesh", None)
    if load is not None:  # force control: the gap is an output
        hinf, gamma = controls_from(t0)
        res = simulate(
            gamma,
            None if continued else hinf,
            duration,
            initial=state,
            times=times,
            controls={"load": load},
            stop_hinf=stop_hinf,
            **kwargs,
        )
        return res, None
    if remapped is None:
        hinf, gamma = controls_from(t0)
        return simulate(gamma, hinf, duration, initial=state, times=times, stop_hinf=stop_hinf, **kwargs), None
    if _bending(state):  # the sheet: the conservative transfer of the Result (module docstring)
        hinf, gamma = controls_from(t0)
        kwargs["mesh"] = _default_mesh_of(state, len(state.mesh.nodes))
        res = simulate(gamma, hinf, duration, initial=state, times=times, stop_hinf=stop_hinf, **kwargs)
        return res, f"carried over to a fresh {len(state.mesh.nodes)}-cell mesh"
    # a fresh mesh, local time from 0 (module docstring)
    hinf, gamma = controls_from(0.0)
    kwargs["mesh"] = len(state.mesh.nodes)
    local = np.minimum(times - t0, duration)
    local[-1] = duration
    res = simulate(gamma, hinf, duration, initial=remapped, times=local, stop_hinf=stop_hinf, **kwargs)
    res.t = res.t + t0
    res.params["t_start"] = t0
    return res, f"carried over to a fresh {kwargs['mesh']}-cell mesh"
