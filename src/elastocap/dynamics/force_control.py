"""Force control: a hanging load instead of an imposed gap (beyond the paper).

Under a load ``L`` the plate is free; quasi-statically (no plate inertia) it sits where the
adhesive force balances the load.  The force is an explicit function of the state,
``F = (2 pi / Gamma)(H_M - H_inf) / log R_M`` (``eq:AdhesForce``, exact in the dynamics too,
since the dry membrane ``R_M < R < 1`` is the quasi-static log profile), so ``F = L`` gives

    H_inf = H_M - Gamma L log(R_M) / (2 pi)                                   (1)

and no differential-algebraic system is needed.  Substituting (1) into the slope condition
``H'(R_M) = (H_M - H_inf) / (R_M log R_M)`` gives ``H'(R_M) = Gamma L / (2 pi R_M)``,
independent of ``H_inf``: force control is just another boundary condition at the meniscus.
In the deflection variable of :mod:`.discretization` (``d = (H_ref - H)/Gamma_ref`` with a
*fixed* reference height ``H_ref``, the clamp height at the start) it reads

    d_xi(1) = -R_M H'(R_M) / Gamma_ref = -Gamma L / (2 pi Gamma_ref),
    d_M = d_{n-1} + (1 - xi_{n-1}) d_xi(1)                 (ghost node, as for the gap),

so ``d_M`` depends on ``d_{n-1}`` only -- the same sparsity as under gap control, and the
bordered complex-step Jacobian stays exact (the tests compare it with the dense one).
``H_inf(t)`` is an output (1), recorded as the Result's ``hinf``; ``force`` equals the load.

Detachment: when the load exceeds what the state can hold, ``H_inf`` runs away; the run stops
with status ``"detached"`` when ``H_inf`` reaches ``stop_hinf`` (located on the BDF
interpolant), keeping everything computed.  The switch from gap to force control makes ``H_inf``
jump to (1) while the film is continuous; the slope condition jumps, which leaves a stiff layer
at the meniscus like the flat start, hence the tiny first step.

Stability: :func:`load_growth_rate` gives the leading eigenvalue of the force-controlled
linearisation at a (non-contacting) static equilibrium with ``L = F_eq``.
"""

from __future__ import annotations

import time as _time

import numpy as np

from ..params import check_positive
from ..physics import PAPER, Physics
from .controls import as_control, breakpoints_of
from .discretization import ControlValues, Discretization
from .mesh import Mesh
from .result import Result
from .solver import Problem, SolverOptions, integrate
from .start import check_t_end, initial_state, make_result, output_times

__all__ = [
    "LoadDiscretization",
    "simulate_load",
    "load_from_controls",
    "load_growth_rate",
    "hinf_under_load",
    "DEFAULT_STOP_FACTOR",
]

#: default detachment threshold: stop when H_inf exceeds this multiple of its value at the start
DEFAULT_STOP_FACTOR = 10.0


def hinf_under_load(h_m, r_m, gamma, load):
    """Clamp height balancing the load, ``H_inf = H_M - Gamma L log(R_M)/(2 pi)`` (from
    ``eq:AdhesForce`` with ``F = L``)."""
    return h_m - gamma * load * np.log(r_m) / (2.0 * np.pi)


class LoadDiscretization(Discretization):
    """:class:`Discretization` with the force-controlled meniscus condition.

    The control of every map (``ControlValues.control``) is the load ``L`` instead of
    ``H_inf``; ``href`` is the fixed reference height of the deflection variable.
    """

    def __init__(self, mesh: Mesh, gamma_ref: float = 1.0, physics: Physics = PAPER, *, href: float):
        super().__init__(mesh, gamma_ref, physics)
        self.href = float(href)

    def reference(self, at: ControlValues):
        return self.href, 0.0

    def meniscus_condition(self, d_last, R, at: ControlValues, href):
        """``d_xi(1) = -Gamma L / (2 pi Gamma_ref)`` and the ghost-node ``d_M`` (module doc)."""
        slope = -at.gamma * at.control / (2.0 * np.pi * self.gamma_ref) + 0.0 * R
        return d_last + self._h * slope, slope

    def hinf_of(self, y, at: ControlValues) -> float:
        """``H_inf`` of the state ``y`` under the load (eq. (1) of the module docstring)."""
        d = np.asarray(y, dtype=float)
        R = np.sqrt(self.meniscus_area(d, at))
        d_m, _ = self.meniscus_condition(d[-1], R, at, self.href)
        return float(hinf_under_load(self.href - self.gamma_ref * d_m, R, at.gamma, at.control))

    def diagnostics(self, y, at: ControlValues) -> dict:
        d = super().diagnostics(y, at)
        d["force"] = float(at.control)  # F = L exactly (eq. (1))
        return d

    def rebuilt(self, mesh: Mesh) -> "LoadDiscretization":
        return type(self)(mesh, self.gamma_ref, self.physics, href=self.href)


def load_from_controls(controls):
    """The load control (number or callable of t) from ``simulate``'s ``controls`` argument."""
    if not isinstance(controls, dict) or set(controls) != {"load"}:
        raise ValueError(
            f"`controls` must be None or {{'load': L}} with L > 0 (a number or a function of t), got {controls!r}."
        )
    return as_control("load", controls["load"])


def simulate_load(
    gamma,
    load,
    t_end,
    *,
    initial="flat",
    hinf=None,
    times=None,
    options: SolverOptions | None = None,
    mesh=None,
    stop_hinf: float | None = None,
    progress=None,
    physics: Physics | None = None,
    wall0=None,
) -> Result:
    """Evolve the membrane under a hanging load ``L`` (force control, module docstring).

    Parameters
    ----------
    gamma : float or callable
        Deformability Gamma (``eq:DimlessVars``), number or function of ``t``.
    load : float or callable
        Dimensionless load ``L > 0`` (force scale of ``eq:AdhesForce``), number or function of t.
    t_end : float
        Duration (> 0), counted from the initial time.
    initial : "flat", Equilibrium or Result
        As in :func:`elastocap.dynamics.simulate`; ``"flat"`` needs ``hinf`` (the gap of the
        flat start; the plate then jumps to the balancing height).  A Result is continued from
        its last state and mesh (the main use: hold the gap, then hang the load).
    hinf : float, optional
        Clamp height of the flat start, and of the default mesh's neck refinement.
    times, mesh, progress
        As in :func:`elastocap.dynamics.simulate`.
    options : SolverOptions, optional
    stop_hinf : float, optional
        Detachment threshold on ``H_inf`` (default ``DEFAULT_STOP_FACTOR`` times the balancing
        ``H_inf`` at the start).
    physics : Physics, optional
        Film, adhesion and sheet, checked as :func:`elastocap.dynamics.simulate` checks them.
        Default: a continued Result's own physics (a sheet's run goes on as that sheet, not as the
        paper's membrane), an Equilibrium's sheet physics, else the paper's model.

    Returns
    -------
    Result
        ``hinf`` is the plate position ``H_inf(t)``, ``force`` the load; status
        ``"completed"``, ``"detached"``, ``"flooded"`` or ``"failed"`` (partial results kept).
    """
    wall0 = _time.perf_counter() if wall0 is None else wall0
    from .simulate import run_physics

    physics = run_physics(initial, physics)  # a given physics is checked too, as simulate() checks it
    t_end = check_t_end(t_end)
    options = SolverOptions() if options is None else options
    gamma_fn, load_fn = as_control("gamma", gamma), as_control("load", load)

    def flat_height():
        if hinf is None:
            raise ValueError("`hinf` (the flat start's clamp height) is needed with initial='flat'.")
        return check_positive("hinf", hinf)

    if isinstance(initial, Result):
        href = float(initial.hinf[-1])
    elif isinstance(initial, str):
        href = flat_height() if initial == "flat" else 1.0
    else:
        href = float(getattr(initial, "hinf", 1.0))

    from .bending import closure_class

    closure_type = closure_class(LoadDiscretization, physics)  # the bending scheme if bending > 0

    def closure(msh, g0):
        return closure_type(msh, g0, physics, href=href)

    disc, y0, t0 = initial_state(
        initial,
        mesh,
        gamma,
        hinf,
        closure,
        lambda t: ControlValues(gamma_fn(t), load_fn(t)),
        flat_height=flat_height,
        physics=physics,
    )
    at0 = ControlValues(gamma_fn(t0), load_fn(t0))
    if stop_hinf is None:
        stop_hinf = DEFAULT_STOP_FACTOR * max(disc.hinf_of(y0, at0), 1.0)
    stop_hinf = check_positive("stop_hinf", stop_hinf)
    problem = Problem(disc, gamma_fn, load_fn, lambda t: 0.0, tuple(breakpoints_of(gamma_fn, load_fn)), stop_hinf)
    t_stop = t0 + t_end
    traj = integrate(problem, y0, t_stop, output_times(times, t0, t_stop), options, progress)
    params = {
        "gamma": gamma if not callable(gamma) else repr(gamma),
        "load": load if not callable(load) else repr(load),
        "control": "load",
        "hinf": "output",
        "t_end": t_end,
        "t_start": t0,
        "cells": disc.n,
        "stop_hinf": stop_hinf,
        "initial": initial if isinstance(initial, str) else type(initial).__name__,
        **options.as_params(),
        **physics.as_dict(),
    }
    return make_result(traj, problem, params, wall0)


def load_growth_rate(equilibrium, n: int = 160, *, mesh=None, return_all: bool = False):
    """Leading eigenvalue of the force-controlled linearisation at a static equilibrium.

    The discrete equilibrium (uniform pressure, volume 1) is the same under gap and force
    control with ``L = F_eq``; only the meniscus closure differs.  The volume's zero mode is
    removed as in :func:`elastocap.dynamics.discrete_growth_rate`.  Positive: the load drives
    the state away (towards attachment or detachment, see :func:`simulate_load`).
    """
    from .equilibrium import discrete_growth_rate

    return discrete_growth_rate(equilibrium, n, mesh=mesh, return_all=return_all, closure=LoadDiscretization)
