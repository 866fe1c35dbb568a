"""``simulate``: evolve the membrane and drop from an initial state (section 'Dynamics').

Builds the closure (:mod:`.discretization`; gap control here, force control in
:mod:`.force_control`) and hands the run's start and record to :mod:`.start` (mesh, initial
state, output times, :class:`~.result.Result`), the stepping to :mod:`.solver`.
"""

from __future__ import annotations

import time as _time

from ..params import check_positive
from ..physics import Physics, physics_from
from .bending import closure_class
from .controls import as_control, breakpoints_of, rate_of
from .discretization import Discretization
from .force_control import load_from_controls, simulate_load
from .result import Result, validate
from .solver import Problem, SolverOptions, integrate
from .start import (  # noqa: F401 (re-exported)
    CONTACT_FLOOR,
    DYNAMICS_GAMMA_MIN,
    DYNAMICS_HINF_MAX,
    FIRST_OUTPUT,
    MAX_TIME,
    MIN_DURATION_RATIO,
    NECK_REFINEMENT,
    NECK_WIDTH,
    OUTPUTS_PER_DECADE,
    check_dynamics_controls,
    check_t_end,
    controls_at,
    default_mesh,
    default_times,
    initial_state,
    make_result,
    output_times,
)

__all__ = [
    "simulate",
    "run_physics",
    "solver_options",
    "default_times",
    "default_mesh",
    "initial_state",
    "output_times",
    "make_result",
    "OUTPUTS_PER_DECADE",
    "FIRST_OUTPUT",
    "NECK_WIDTH",
    "NECK_REFINEMENT",
    "CONTACT_FLOOR",
    "MAX_TIME",
    "MIN_DURATION_RATIO",
    "DYNAMICS_GAMMA_MIN",
    "DYNAMICS_HINF_MAX",
    "check_t_end",
    "check_dynamics_controls",
]


def run_physics(initial=None, physics: Physics | None = None, **shorthands) -> Physics:
    """The :class:`Physics` of a run, validated for the dynamics (:meth:`Physics.check_dynamics`).

    A continued :class:`Result` keeps its physics and an :class:`Equilibrium` lends its sheet
    physics (adhesion, bending, edge; the film, which the statics do not have, is the default),
    unless ``physics`` or the plain-number ``shorthands`` (``film=``, ``adhesion=``, ``bending=``;
    ``None``: not given) say otherwise.  ``film=0`` is the paper's sharp model.
    """
    if isinstance(initial, Result):
        base = initial.physics
        if shorthands.get("film") == 0.0 and base.adhesion and shorthands.get("adhesion") is None and physics is None:
            raise ValueError(
                f"`film` = 0 (sharp contact) cannot continue a Result with adhesion "
                f"{base.adhesion:g}: give `adhesion=0` too, or a film > 0."
            )
    elif hasattr(initial, "physics") and isinstance(initial.physics, Physics):
        base = initial.physics.replace(film=Physics().film)
    else:
        base = None
    return physics_from(physics, base=base, **shorthands).check_dynamics()


def solver_options(options: SolverOptions | None = None, *, rtol=None, atol=None) -> SolverOptions:
    """``options`` (default :class:`SolverOptions`) with the ``rtol``/``atol`` shorthands applied."""
    if options is None:
        options = SolverOptions()
    elif not isinstance(options, SolverOptions):
        raise ValueError(f"`options` must be an elastocap.dynamics.SolverOptions, got {options!r}.")
    changes = {k: v for k, v in (("rtol", rtol), ("atol", atol)) if v is not None}
    return options.replace(**changes) if changes else options


def simulate(
    gamma,
    hinf,
    t_end,
    *,
    initial="flat",
    times=None,
    controls=None,
    options: SolverOptions | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    mesh=None,
    stop_hinf: float | None = None,
    progress=None,
    physics: Physics | None = None,
    film=None,
    adhesion=None,
    bending=None,
) -> Result:
    """Evolve the membrane (or sheet) from ``initial`` until ``t_end`` (``eq:PDE``-``eq:BCmeniscus``).

    With ``bending > 0`` the liquid pressure carries the sheet's bending term and the dry annulus
    is the quasi-static bending sheet (:mod:`.bending`, the sixth-order scheme); the force is then
    the clamp's, ``F = (2 pi/Gamma)[H'(1) - beta (lap H)'(1)]``.

    Parameters
    ----------
    gamma, hinf : float or callable
        Deformability Gamma and clamp height H_inf (``eq:DimlessVars``), numbers or functions
        of ``t`` (e.g. :class:`~.controls.Ramp`, :class:`~.controls.Jump`, whose breakpoints
        the integrator honours).
    t_end : float
        Duration (> 0, counted from the initial time, 0 or the end of a continued Result); the
        run must end by :data:`MAX_TIME` and a continuation last at least :data:`MIN_DURATION_RATIO`
        of its start time.
    initial : "flat", Equilibrium or Result
        ``"flat"``: ``H = H_inf``, ``R_M = 1/sqrt(pi H_inf)`` (needs ``pi H_inf > 1``);
        an equilibrium (its profile averaged onto the mesh, volume exactly 1);
        or a previous :class:`Result` (continued from its last state and mesh).
    times : array_like, optional
        Output times in ``(t0, t_end]``; default: log-spaced from 1e-10.
    controls : dict, optional
        ``{"load": L}``: force control (a hanging load ``L > 0``, number or function of ``t``;
        :mod:`.force_control`).  ``H_inf`` is then an output (the Result's ``hinf``) and the
        ``hinf`` argument only sets the flat start (it is ignored when continuing a Result).
    options : SolverOptions, optional
        Integrator settings (tolerances, first step, adaptive remeshing).
    rtol, atol : float, optional
        Shorthands for ``options.rtol``, ``options.atol``.
    mesh : Mesh or int, optional
        Mesh or number of cells (default :data:`~.mesh.DEFAULT_CELLS` graded cells).  When
        continuing a Result, a mesh other than its own receives its last state by the
        conservative transfer of :func:`.start.transfer`.
    stop_hinf : float, optional
        Stop with status ``"detached"`` when ``H_inf(t)`` reaches this value.
    progress : callable(t), optional
        Called after every step (the CLI passes a progress bar).
    physics : Physics, optional
        Film, adhesion and sheet (:class:`elastocap.physics.Physics`); default: the default film
        :data:`~elastocap.contact.DEFAULT_FILM` without adhesion, or the physics of a continued
        Result (:func:`run_physics`).  ``Physics(film=0)`` is the paper's sharp model; the film
        must be 0 or within :data:`~elastocap.contact.FILM_RANGE` (1e-12 to 0.1), and an adhesion
        ``W <=`` :data:`~elastocap.contact.ADHESION_MAX` (1e3) with ``W eps^2 <=``
        :data:`~elastocap.contact.ATTRACTION_MAX` (1e-3).
    film, adhesion, bending : float, optional
        Shorthands for the fields of ``physics`` (``bending``: ``beta = B/(T L^2)``, 0 or within
        :data:`~elastocap.physics.BENDING_RANGE`; the edge support is ``physics.edge``).

    Returns
    -------
    Result
        Status ``"completed"``, ``"flooded"`` (R_M reached 1), ``"detached"`` or ``"failed"``;
        everything computed until the stop is kept.
    """
    wall0 = _time.perf_counter()
    start = float(validate(initial, source="`initial`").t[-1]) if isinstance(initial, Result) else 0.0
    t_end = check_t_end(t_end, start)
    options = solver_options(options, rtol=rtol, atol=atol)
    physics = run_physics(initial, physics, film=film, adhesion=adhesion, bending=bending)
    gamma = gamma if callable(gamma) else check_positive("gamma", gamma)
    check_dynamics_controls(gamma, hinf if controls is None else None, start)
    if controls is not None:
        return simulate_load(
            gamma,
            load_from_controls(controls),
            t_end,
            initial=initial,
            hinf=None if isinstance(initial, Result) else hinf,
            times=times,
            options=options,
            mesh=mesh,
            stop_hinf=stop_hinf,
            progress=progress,
            physics=physics,
            wall0=wall0,
        )
    hinf = hinf if callable(hinf) or hinf is None else check_positive("hinf", hinf)
    if stop_hinf is not None:
        stop_hinf = check_positive("stop_hinf", stop_hinf)
    gamma_fn, hinf_fn = as_control("gamma", gamma), as_control("hinf", hinf)

    closure_type = closure_class(Discretization, physics)  # the bending scheme if bending > 0

    def closure(msh, g0):
        return closure_type(msh, gamma_ref=g0, physics=physics)

    disc, y0, t0 = initial_state(
        initial,
        mesh,
        gamma,
        hinf,
        closure,
        controls_at(gamma_fn, hinf_fn),
        flat_height=lambda: check_positive("hinf(0)", hinf_fn(0.0)),
        physics=physics,
    )
    problem = Problem(disc, gamma_fn, hinf_fn, rate_of(hinf_fn), tuple(breakpoints_of(gamma_fn, hinf_fn)), stop_hinf)
    t_stop = t0 + t_end
    traj = integrate(problem, y0, t_stop, output_times(times, t0, t_stop), options, progress)
    params = {
        "gamma": gamma if not callable(gamma) else repr(gamma),
        "hinf": hinf if not callable(hinf) else repr(hinf),
        "t_end": t_end,
        "t_start": t0,
        "cells": disc.n,
        "initial": initial if isinstance(initial, str) else type(initial).__name__,
        **options.as_params(),
        **physics.as_dict(),
    }
    return make_result(traj, problem, params, wall0)
