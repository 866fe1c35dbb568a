"""Force control: a hanging load instead of an imposed gap (issue 6, beyond the paper).

Under a load ``L`` the plate is free; quasi-statically (no plate inertia) it sits where the
adhesive force balances the load.  The force is an explicit function of the state,
``F = (2 pi / Gamma)(H_M - H_inf) / log R_M`` (``eq:AdhesForce``, exact in the dynamics too,
since the dry membrane ``R_M < R < 1`` is the quasi-static log profile), so ``F = L`` gives

    H_inf = H_M - Gamma L log(R_M) / (2 pi)                                   (1)

and no differential-algebraic system is needed.  Substituting (1) into the slope condition
``H'(R_M) = (H_M - H_inf) / (R_M log R_M)`` gives ``H'(R_M) = Gamma L / (2 pi R_M)``,
independent of ``H_inf``: force control is just another boundary condition at the meniscus.
In the variables of :mod:`.discretization` (``alpha = R_M^2 H``, ``xi = R / R_M``) it reads

    alpha_xi(1) = R_M^3 H'(R_M) = Gamma L R_M^2 / (2 pi),
    alpha_M = alpha_{n-1} + (1 - xi_{n-1}) alpha_xi(1)          (ghost node, as for the gap),

so ``alpha_M`` depends on ``alpha_{n-1}`` and ``R_M`` only -- the same sparsity as under gap
control, and the bordered complex-step Jacobian of :class:`~.discretization.Discretization`
stays exact (the tests compare it with the dense complex-step Jacobian).  ``H_inf(t)`` is an
output (1), recorded as the Result's ``hinf`` series; ``force`` equals the load.

Detachment: when the load exceeds what the state can hold, ``H_inf`` runs away; the run stops
with status ``"detached"`` when ``H_inf`` reaches ``stop_hinf`` (located on the BDF
interpolant), keeping everything computed.  The switch from gap to force control makes ``H_inf``
jump to (1) while the film is continuous; the slope condition jumps, which leaves a stiff layer
at the meniscus like the flat start, hence the tiny first step.

Stability: :func:`load_growth_rate` gives the leading eigenvalue of the force-controlled
linearisation at a (non-contacting) static equilibrium with ``L = F_eq``.
"""

from __future__ import annotations

import numpy as np

from ..params import check_positive
from .controls import as_control, breakpoints_of
from .discretization import Discretization
from .mesh import Mesh
from .result import Result
from .solver import DEFAULT_ATOL, DEFAULT_RTOL, FIRST_STEP, integrate

__all__ = ["LoadDiscretization", "simulate_load", "load_from_controls", "load_growth_rate",
           "hinf_under_load", "DEFAULT_STOP_FACTOR"]

#: default detachment threshold: stop when H_inf exceeds this multiple of its value at the start
DEFAULT_STOP_FACTOR = 10.0


def hinf_under_load(h_m, r_m, gamma, load):
    """Clamp height balancing the load, ``H_inf = H_M - Gamma L log(R_M)/(2 pi)`` (from
    ``eq:AdhesForce`` with ``F = L``)."""
    return h_m - gamma * load * np.log(r_m) / (2.0 * np.pi)


class LoadDiscretization(Discretization):
    """:class:`Discretization` with the force-controlled meniscus condition.

    The third argument of every map (``rhs``, ``jacobian``, ``pressure``, ``diagnostics``) is
    the load ``L`` instead of ``H_inf``.
    """

    def meniscus_condition(self, alpha, R, gamma, load):
        """``alpha_xi(1) = Gamma L R_M^2 / (2 pi)`` and the ghost-node ``alpha_M`` (module doc)."""
        slope = gamma * load * R**2 / (2.0 * np.pi)
        return alpha[-1] + self._h * slope, slope

    def hinf_of(self, y, gamma, load) -> float:
        """``H_inf`` of the state ``y`` under the load (eq. (1) of the module docstring)."""
        alpha, R = self.split(np.asarray(y, dtype=float))
        a_m, _ = self.meniscus_condition(alpha, R, gamma, load)
        r = float(R[0])
        return float(hinf_under_load(float(a_m[0]) / r**2, r, gamma, load))

    def diagnostics(self, y, gamma, load) -> dict:
        """As :meth:`Discretization.diagnostics` at the balancing ``H_inf``, plus ``hinf``."""
        hinf = self.hinf_of(y, gamma, load)
        d = Discretization(self.mesh).diagnostics(y, gamma, hinf)  # same state, gap closure
        d["hinf"] = hinf
        return d


def load_from_controls(controls):
    """The load control (number or callable of t) from ``simulate``'s ``controls`` argument."""
    if not isinstance(controls, dict) or set(controls) != {"load"}:
        raise ValueError(f"`controls` must be None or {{'load': L}} with L > 0 (a number or a "
                         f"function of t), got {controls!r}.")
    return as_control("load", controls["load"])


def simulate_load(gamma, load, t_end, *, initial="flat", hinf=None, times=None,
                  rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL, mesh=None,
                  stop_hinf: float | None = None, progress=None, adapt: bool = True) -> Result:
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
    times, rtol, atol, mesh, progress, adapt
        As in :func:`elastocap.dynamics.simulate`.
    stop_hinf : float, optional
        Detachment threshold on ``H_inf`` (default ``DEFAULT_STOP_FACTOR`` times the balancing
        ``H_inf`` at the start).

    Returns
    -------
    Result
        ``hinf`` is the plate position ``H_inf(t)``, ``force`` the load; status
        ``"completed"``, ``"detached"``, ``"flooded"`` or ``"failed"`` (partial results kept).
    """
    from . import initial_state, make_result, output_times

    t_end = check_positive("t_end", t_end)
    rtol, atol = check_positive("rtol", rtol), check_positive("atol", atol)
    gamma_fn, load_fn = as_control("gamma", gamma), as_control("load", load)

    def flat_height():
        if hinf is None:
            raise ValueError("`hinf` (the flat start's clamp height) is needed with initial='flat'.")
        return check_positive("hinf", hinf)

    msh, y0, t0 = initial_state(initial, mesh, gamma, hinf, flat_height)
    disc = LoadDiscretization(msh)
    if stop_hinf is None:
        stop_hinf = DEFAULT_STOP_FACTOR * max(disc.hinf_of(y0, gamma_fn(t0), load_fn(t0)), 1.0)
    stop_hinf = check_positive("stop_hinf", stop_hinf)
    t_stop = t0 + t_end
    out = output_times(times, t0, t_stop)
    ts, Y, discs, status, message, stats = integrate(
        disc, y0, gamma_fn, load_fn, t_stop, out, rtol=rtol, atol=atol,
        breakpoints=breakpoints_of(gamma_fn, load_fn), stop_hinf=stop_hinf,
        progress=progress, adapt=adapt)
    params = {"gamma": gamma if not callable(gamma) else repr(gamma),
              "load": load if not callable(load) else repr(load), "control": "load",
              "hinf": "output", "t_end": t_end, "t_start": t0, "rtol": rtol, "atol": atol,
              "cells": msh.n, "stop_hinf": stop_hinf,
              "initial": initial if isinstance(initial, str) else type(initial).__name__,
              "first_step": FIRST_STEP, "adapt": adapt}
    return make_result(discs, ts, Y, gamma_fn, load_fn, status, message, params, stats)


def load_growth_rate(equilibrium, n: int = 160, *, mesh=None, return_all: bool = False):
    """Leading eigenvalue of the force-controlled linearisation at a static equilibrium.

    The discrete equilibrium (uniform pressure, volume 1) is the same under gap and force
    control with ``L = F_eq``; only the meniscus closure differs.  The volume's zero mode is
    removed as in :func:`elastocap.dynamics.discrete_growth_rate`.  Positive: the load drives
    the state away (towards attachment or detachment, see :func:`simulate_load`).
    """
    from scipy.linalg import null_space

    from . import discrete_equilibrium

    if equilibrium.contact:
        raise ValueError("`equilibrium` must be non-contacting (the contacting state has H = 0).")
    msh = mesh if isinstance(mesh, Mesh) else Mesh.graded(n)
    base = Discretization(msh)
    y0 = base.state_from_profile(equilibrium.r_m, equilibrium.profile)
    y = discrete_equilibrium(base, equilibrium.gamma, equilibrium.hinf, y0)
    load = base.diagnostics(y, equilibrium.gamma, equilibrium.hinf)["force"]
    J = LoadDiscretization(msh).jacobian(y, equilibrium.gamma, load).toarray()
    Q = null_space((base.weights / np.linalg.norm(base.weights))[None, :])
    lam = np.linalg.eigvals(Q.T @ J @ Q)
    lam = lam[np.argsort(-lam.real)]
    if return_all:
        return lam
    return float(lam[0].real) if abs(lam[0].imag) < 1e-12 * abs(lam[0]) else complex(lam[0])
