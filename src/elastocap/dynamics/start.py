"""The start and the record of a run: mesh, initial state, output times and the :class:`Result`.

Shared by gap control (:func:`~elastocap.dynamics.simulate`) and force control
(:mod:`.force_control`), so that neither imports the other's driver.

Restarts are owned here: a run continues from a previous :class:`Result` on that Result's mesh
(every digit of its deflection kept), or on another mesh by the conservative,
positivity-preserving transfer the integrator uses when it remeshes (:func:`.remesh.remap`:
the drop volume and the meniscus radius are unchanged by the transfer).  Detachment and the
laboratory protocols continue runs this way instead of building states of their own.
"""

from __future__ import annotations

import math
import time as _time

import numpy as np

from ..physics import Physics
from .discretization import ControlValues
from .mesh import DEFAULT_CELLS, Mesh
from .remesh import remap
from .result import Result

__all__ = [
    "default_times",
    "default_mesh",
    "mesh_from",
    "check_t_end",
    "check_dynamics_controls",
    "MIN_DURATION_RATIO",
    "DYNAMICS_GAMMA_MIN",
    "DYNAMICS_HINF_MAX",
    "initial_state",
    "transfer",
    "output_times",
    "make_result",
    "physics_params",
    "OUTPUTS_PER_DECADE",
    "FIRST_OUTPUT",
    "NECK_WIDTH",
    "NECK_REFINEMENT",
    "CONTACT_FLOOR",
    "MAX_TIME",
]

#: output times per decade of the default log-spaced output
OUTPUTS_PER_DECADE = 20
#: earliest default output time
FIRST_OUTPUT = 1e-10
#: Gaussian neck refinement (width in xi, relative density) used by the default mesh when the
#: parameters have a contacting equilibrium: the dimple neck sits near xi = C_inf / R_M,inf
NECK_WIDTH = 0.03
NECK_REFINEMENT = 15.0
#: cell-average floor (relative to the meniscus height) for contacting initial profiles
CONTACT_FLOOR = 1e-6
#: latest time a run may reach (``t_start + t_end``).  The BDF's smallest step at time t is 10
#: float spacings, 2.2e-15 t.  Near a film-supported steady state a Newton failure at a huge step
#: halves the step until Newton converges again, there below ~1e7 (measured at Gamma = 100,
#: H_inf = 5: from 4.9e19 down to 5.6e7 in a few steps); once t exceeds ~1e21 that is below the
#: smallest step and the run fails (measured: t = 1.6e21 at Gamma = 100, H_inf = 5 and 1.6e47 at
#: Gamma = 10, H_inf = 2.5, default film and mesh; settled non-contacting runs reached 1e100).
#: Up to 1e14 the smallest step is at most 0.2: a process on the problem's own time scale t* = 1
#: can still be resolved.
MAX_TIME = 1e14
#: a continued run must last at least this fraction of its start time: shorter durations are
#: lost in the rounding of ``t_start + t_end`` (t = 1e300 plus 1 is 1e300: no step at all)
MIN_DURATION_RATIO = 1e-9
#: deformabilities and clamp heights the dynamics represent (the statics accept wider ranges).
#: The relaxation rates, and with them the Jacobian's entries, grow like H_inf^5 / Gamma (flux
#: H^3 over the wetted area squared, R_M^4 ~ 1/H_inf^2).  Measured on 320 cells from the flat
#: start: Gamma = 1e-285 runs, 1e-290 stalls, 5e-324 overflowed (ZeroDivisionError); H_inf = 1e40
#: runs at Gamma = 1, 1e45 fails at t = 0, and 1e30 fails at Gamma = 1e-100; the corners
#: (1e-100, 1e20), (1e-100, 1/pi) and (1e9, 1e10) run on 320 and 2000 cells.  The bounds keep
#: orders of magnitude of margin: below Gamma / H_inf^2 ~ 1e-16 the membrane is rigid to round-off.
DYNAMICS_GAMMA_MIN = 1e-100
DYNAMICS_HINF_MAX = 1e10


def default_times(t_end: float, t0: float = 0.0) -> np.ndarray:
    """``t0`` followed by log-spaced times up to ``t_end`` (``OUTPUTS_PER_DECADE`` per decade)."""
    lo = max(FIRST_OUTPUT, t0 + FIRST_OUTPUT) if t0 == 0 else t0
    if t_end <= lo * 1.0001:
        return np.array([t0, t_end])
    k = max(2, int(math.ceil(OUTPUTS_PER_DECADE * (math.log10(t_end) - math.log10(lo)))) + 1)
    ts = np.geomspace(lo, t_end, k)
    ts = ts[ts > t0]
    ts[-1] = t_end
    return np.concatenate([[t0], ts])


def default_mesh(gamma=None, hinf=None, n: int = DEFAULT_CELLS, physics: Physics | None = None) -> Mesh:
    """Default mesh: graded to the meniscus, refined at the future dimple neck if contacting.

    For constant ``gamma``, ``hinf`` (numbers, already converted to floats by the caller) with
    a stable contacting equilibrium of the statics with the same physics, cells are added around
    ``xi = C/R_M`` where the late-time neck of width ~t^(-1/4) (``eq:DimpleScaling``) sits;
    without it the neck is under-resolved and closes spuriously.  For a sheet with bending the
    mesh is placed on the exact map (``Mesh.graded(smooth=True)``: the fourth-order pressure
    needs a smooth mesh) and the neck at the membrane's ``C/R_M`` (within O(sqrt(beta))).
    """
    neck = None
    physics = physics or Physics()
    if isinstance(gamma, float) and isinstance(hinf, float):
        from ..statics.solve import find_equilibria

        statics = physics.statics if physics.membrane else Physics(film=0.0, adhesion=physics.adhesion)
        try:
            eqs = [e for e in find_equilibria(gamma, hinf, statics) if e.stable and e.contact]
        except ValueError:  # outside the statics' representable range
            eqs = []
        if eqs:
            neck = (eqs[-1].c / eqs[-1].r_m, NECK_WIDTH, NECK_REFINEMENT)
    return Mesh.graded(n, neck=neck, smooth=not physics.membrane)


def mesh_from(mesh, gamma=None, hinf=None, physics: Physics | None = None) -> Mesh:
    """The :class:`Mesh` of ``simulate``'s ``mesh`` argument (a Mesh, a number of cells or None)."""
    if mesh is None:
        return default_mesh(gamma, hinf, physics=physics)
    if isinstance(mesh, Mesh):
        return mesh
    if isinstance(mesh, (int, np.integer)) and not isinstance(mesh, (bool, np.bool_)):
        return default_mesh(gamma, hinf, int(mesh), physics=physics)
    raise ValueError(f"`mesh` must be a Mesh, a number of cells or None, got {mesh!r}.")


def check_t_end(t_end, start: float = 0.0) -> float:
    """``t_end`` as a float: positive, ``start + t_end <= MAX_TIME`` and at least
    ``MIN_DURATION_RATIO * |start|`` (a continued run starts at ``start``); else ``ValueError``."""
    from ..params import check_positive

    t_end = check_positive("t_end", t_end)
    if start + t_end > MAX_TIME:
        reach = f" from the start time {start:g}" if start else ""
        raise ValueError(
            f"`t_end` must be at most {MAX_TIME - start:g}{reach} (a run ends by t = "
            f"{MAX_TIME:g}, dimensionless time), got {t_end!r}."
        )
    if t_end < MIN_DURATION_RATIO * abs(start):
        raise ValueError(
            f"`t_end` must be at least {MIN_DURATION_RATIO:g} of the start time |{start:g}| "
            f"(shorter durations are lost in the rounding of the time), got {t_end!r}."
        )
    return t_end


def check_dynamics_controls(gamma, hinf=None, t: float = 0.0) -> None:
    """Refuse controls at time ``t`` (numbers or callables) outside the range the dynamics represent:
    ``DYNAMICS_GAMMA_MIN <= Gamma`` and ``H_inf <= DYNAMICS_HINF_MAX`` (``ValueError``)."""
    g = gamma(t) if callable(gamma) else gamma
    if isinstance(g, (int, float, np.integer, np.floating)) and 0.0 < g < DYNAMICS_GAMMA_MIN:
        raise ValueError(
            f"`gamma` must be at least {DYNAMICS_GAMMA_MIN:g} in the dynamics (below it the "
            f"scaled deflection unknowns leave the floating-point range; the membrane is "
            f"rigid there: use the statics), got {g!r}."
        )
    h = hinf(t) if callable(hinf) else hinf
    if isinstance(h, (int, float, np.integer, np.floating)) and h > DYNAMICS_HINF_MAX:
        raise ValueError(
            f"`hinf` must be at most {DYNAMICS_HINF_MAX:g} in the dynamics (the relaxation "
            f"rates ~ H_inf^5 leave the floating-point range), got {h!r}."
        )


def _constant(value):
    return value if isinstance(value, float) else None


def initial_state(initial, mesh, gamma, hinf, closure, controls_at, *, flat_height, physics: Physics):
    """``(disc, y0, t0)`` for ``simulate``'s ``initial`` argument (shared with force control).

    ``closure(mesh, gamma_ref)`` builds the discretisation; ``controls_at(t)`` gives the controls
    (their rate is not needed for a state); ``flat_height()`` returns the validated clamp height of
    the flat start.  ``gamma`` and ``hinf`` (floats when constant) choose the default mesh's neck
    refinement.  A :class:`Result` is continued on its own mesh, or transferred to ``mesh``
    (:func:`transfer`, then the closure's ``transferred_state``, as after a remesh).
    """
    g, h = _constant(gamma), _constant(hinf)
    if isinstance(initial, str):
        if initial != "flat":
            raise ValueError(f"`initial` must be 'flat', an Equilibrium or a Result, got {initial!r}.")
        h0 = flat_height()
        if math.pi * h0 <= 1.0:
            raise ValueError(
                f"`hinf` = {h0:g} floods from the flat start: pi*H_inf must exceed 1 (R_M(0) = 1/sqrt(pi H_inf) < 1)."
            )
        at = controls_at(0.0)
        disc = closure(mesh_from(mesh, g, h, physics), at.gamma)
        return disc, disc.flat_state(at), 0.0
    if isinstance(initial, Result):
        t0 = float(initial.t[-1])
        at = controls_at(t0)
        if mesh is None or (isinstance(mesh, Mesh) and np.array_equal(mesh.nodes, initial.mesh.nodes)):
            disc = closure(initial.mesh, at.gamma)
            y0 = disc.state(
                at, heights=initial.h[-1], deflection=initial.deflection_at(-1), hinf=float(initial.hinf[-1])
            )
            return disc, y0, t0
        new = mesh_from(mesh, float(initial.gamma[-1]), float(initial.hinf[-1]), physics)
        disc = closure(new, at.gamma)  # the closure's restart state (a sheet's relaxes its transient)
        return disc, disc.transferred_state(at, transfer(initial, new)), t0
    if hasattr(initial, "profile") and hasattr(initial, "r_m"):
        at = controls_at(0.0)
        disc = closure(mesh_from(mesh, g, h, physics), at.gamma)
        floor = CONTACT_FLOOR * initial.h_m if getattr(initial, "contact", False) else 0.0
        y0 = disc.state_from_profile(initial.r_m, initial.profile, at, floor=floor)
        if not initial.contact:
            from .equilibrium import discrete_equilibrium

            try:
                y0 = discrete_equilibrium(disc, at, y0)
            except RuntimeError:
                pass
        return disc, y0, 0.0
    raise ValueError("`initial` must be 'flat', an Equilibrium or a Result.")


def transfer(result: Result, mesh: Mesh, k: int = -1) -> np.ndarray:
    """Cell gaps of ``result``'s output ``k`` on another ``mesh``: conservative and
    positivity-preserving (:func:`.remesh.remap`), so that the volume and ``R_M`` are unchanged."""
    S = float(result.r_m[k]) ** 2
    return (
        remap(
            result.mesh if k == -1 else Mesh(result.nodes[k], result.faces[k]),
            S * result.h[k],
            mesh,
            S * float(result.h_m[k]),
        )
        / S
    )


def output_times(times, t0: float, t_stop: float) -> np.ndarray:
    """Output times from ``t0`` to ``t_stop``: the default log-spaced ones, or validated ``times``."""
    if times is None:
        return default_times(t_stop, t0)
    out = np.asarray(times, dtype=float).ravel()
    if out.size == 0 or not np.all(np.isfinite(out)) or np.any(np.diff(out) <= 0) or out[0] <= t0 or out[-1] > t_stop:
        raise ValueError(f"`times` must increase strictly within ({t0:g}, {t_stop:g}].")
    return np.concatenate([[t0], out] + ([[t_stop]] if out[-1] < t_stop else []))


def physics_params(physics: Physics) -> dict:
    """The physics of a run as entries of :attr:`Result.params` (every field, by name)."""
    return physics.as_dict()


def make_result(traj, problem, params, wall0=None) -> Result:
    """A :class:`Result` from the integrator's :class:`~.solver.Trajectory` (any closure)."""
    keys = ("force", "r_m", "h_m", "h_center", "h_min", "hinf")
    nt = len(traj.t)
    series = {k: np.empty(nt) for k in (*keys, "volume_error", "gamma")}
    n = traj.discs[-1].n
    alpha = np.empty((nt, n))
    deflection = np.empty((nt, n))
    for k, (t, y, disc) in enumerate(zip(traj.t, traj.y, traj.discs)):
        at = problem.at(t)
        d = disc.diagnostics(y, at)
        for key in keys:
            series[key][k] = d[key]
        series["volume_error"][k] = d["volume"] - 1.0
        series["gamma"][k] = at.gamma
        alpha[k] = d["r_m"] ** 2 * disc.gaps(y, at)
        href, _ = disc.reference(at)
        deflection[k] = disc.gamma_ref * y - (href - d["hinf"])
    stats = dict(traj.stats)
    if wall0 is not None:
        stats["wall_time_total"] = _time.perf_counter() - wall0
    nodes = np.array([d.mesh.nodes for d in traj.discs])
    faces = np.array([d.mesh.faces for d in traj.discs])
    return Result(
        t=np.array(traj.t),
        alpha=alpha,
        deflection=deflection,
        mesh=traj.discs[-1].mesh,
        status=traj.status,
        message=traj.message,
        params=params,
        stats=stats,
        nodes=nodes,
        faces=faces,
        **series,
    )


def controls_at(gamma_fn, control_fn):
    """``t -> ControlValues`` of a state (rates are not needed for one)."""
    return lambda t: ControlValues(gamma_fn(t), control_fn(t), 0.0)
