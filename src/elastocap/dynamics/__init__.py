"""Lubrication dynamics of the membrane and drop (section 'Dynamics', appendix ``Ap:Numerics``).

The thin-film equation ``eq:PDE`` with the meniscus conditions ``eq:BCsymm``-``eq:BCmeniscus``
is solved on the fixed domain ``xi = R/R_M`` in the conserved variable ``alpha = R_M^2 H`` by a
volume-conserving finite-volume scheme (:mod:`.discretization`) on a mesh graded towards the
meniscus (:mod:`.mesh`), integrated by an implicit adaptive BDF method with an exact sparse
Jacobian (:mod:`.solver`).  Results are :class:`Result` objects (:mod:`.result`).

Public API: :func:`simulate`, :class:`Result`, :func:`load`, :func:`discrete_growth_rate`,
:func:`discrete_equilibrium`, :func:`jacobian_at`, the controls :class:`Ramp` and :class:`Step`,
and ``growth_rate`` (re-exported lazily from ``.linstab`` when that module exists).
"""

from __future__ import annotations

import importlib
import math

import numpy as np

from ..params import check_positive
from .controls import Ramp, Step, as_control, breakpoints_of
from .discretization import Discretization
from .mesh import DEFAULT_CELLS, Mesh
from .result import Result, load
from .solver import DEFAULT_ATOL, DEFAULT_RTOL, FIRST_STEP, integrate

__all__ = ["simulate", "Result", "load", "Mesh", "Ramp", "Step", "discrete_growth_rate",
           "discrete_equilibrium", "jacobian_at", "default_times", "default_mesh", "growth_rate"]

#: output times per decade of the default log-spaced output
OUTPUTS_PER_DECADE = 20
#: earliest default output time
FIRST_OUTPUT = 1e-10
#: Newton tolerance / iteration cap for the discrete equilibrium
NEWTON_TOL = 1e-13
NEWTON_MAXITER = 50
#: Gaussian neck refinement (width in xi, relative density) used by the default mesh when the
#: parameters have a contacting equilibrium: the dimple neck sits near xi = C_inf / R_M,inf
NECK_WIDTH = 0.03
NECK_REFINEMENT = 15.0
#: cell-average floor (relative to the meniscus height) for contacting initial profiles
CONTACT_FLOOR = 1e-6


def default_times(t_end: float, t0: float = 0.0) -> np.ndarray:
    """``t0`` followed by log-spaced times up to ``t_end`` (``OUTPUTS_PER_DECADE`` per decade)."""
    lo = max(FIRST_OUTPUT, t0 + FIRST_OUTPUT) if t0 == 0 else t0
    if t_end <= lo * 1.0001:
        return np.array([t0, t_end])
    k = max(2, int(math.ceil(OUTPUTS_PER_DECADE * math.log10(t_end / lo))) + 1)
    ts = np.geomspace(lo, t_end, k)
    ts = ts[ts > t0]
    ts[-1] = t_end
    return np.concatenate([[t0], ts])


def default_mesh(gamma=None, hinf=None, n: int = DEFAULT_CELLS) -> Mesh:
    """Default mesh: graded to the meniscus, refined at the future dimple neck if contacting.

    For numeric ``gamma``, ``hinf`` with a stable contacting equilibrium (``elastocap.statics``),
    cells are added around ``xi = C/R_M`` where the late-time neck of width ~t^(-1/4)
    (``eq:DimpleScaling``) sits; without it the neck is under-resolved and closes spuriously.
    """
    neck = None
    if isinstance(gamma, (int, float)) and isinstance(hinf, (int, float)):
        try:
            from ..statics import equilibria

            eqs = [e for e in equilibria(float(gamma), float(hinf)) if e.stable and e.contact]
        except (ImportError, ValueError):
            eqs = []
        if eqs:
            neck = (eqs[-1].c / eqs[-1].r_m, NECK_WIDTH, NECK_REFINEMENT)
    return Mesh.graded(n, neck=neck)


def _mesh_from(mesh, gamma=None, hinf=None) -> Mesh:
    if mesh is None:
        return default_mesh(gamma, hinf)
    if isinstance(mesh, Mesh):
        return mesh
    if isinstance(mesh, (int, np.integer)) and not isinstance(mesh, bool):
        return default_mesh(gamma, hinf, int(mesh))
    raise ValueError(f"`mesh` must be a Mesh, a number of cells or None, got {mesh!r}.")


def simulate(gamma, hinf, t_end, *, initial="flat", times=None, controls=None,
             rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL, mesh=None,
             stop_hinf: float | None = None, progress=None, adapt: bool = True) -> Result:
    """Evolve the membrane from ``initial`` until ``t_end`` (``eq:PDE``-``eq:BCmeniscus``).

    Parameters
    ----------
    gamma, hinf : float or callable
        Deformability Gamma and clamp height H_inf (``eq:DimlessVars``), numbers or functions
        of ``t`` (e.g. :class:`Ramp`, :class:`Step`, whose breakpoints the integrator honours).
    t_end : float
        Final time (> 0; counted from the initial time, 0 or the end of a continued Result).
    initial : "flat", Equilibrium or Result
        ``"flat"``: ``H = H_inf``, ``R_M = 1/sqrt(pi H_inf)`` (needs ``pi H_inf > 1``);
        an equilibrium (its profile averaged onto the mesh, volume renormalised to 1);
        or a previous :class:`Result` (continued from its last state and mesh).
    times : array_like, optional
        Output times in ``(t0, t_end]``; default: log-spaced from 1e-10.
    controls : dict, optional
        ``{"load": L}``: force control (a hanging load ``L > 0``, number or function of ``t``;
        :mod:`.force_control`).  ``H_inf`` is then an output (the Result's ``hinf``) and the
        ``hinf`` argument only sets the flat start (it is ignored when continuing a Result);
        ``stop_hinf`` defaults to ``force_control.DEFAULT_STOP_FACTOR`` times its start value.
    rtol, atol : float
        BDF tolerances.
    mesh : Mesh or int, optional
        Mesh or number of cells (default :data:`~.mesh.DEFAULT_CELLS` graded cells).
    stop_hinf : float, optional
        Stop with status ``"detached"`` when ``H_inf(t)`` reaches this value.
    progress : callable(t), optional
        Called after every step (the CLI passes a progress bar).
    adapt : bool
        Refine the mesh where a neck closes (:mod:`.remesh`, same number of cells, conservative
        remap); the mesh of every output is kept in the Result (``nodes``, ``faces``).

    Returns
    -------
    Result
        Status ``"completed"``, ``"flooded"`` (R_M reached 1), ``"detached"`` or ``"failed"``;
        everything computed until the stop is kept.
    """
    t_end = check_positive("t_end", t_end)
    rtol = check_positive("rtol", rtol)
    atol = check_positive("atol", atol)
    if controls is not None:
        from .force_control import load_from_controls, simulate_load

        return simulate_load(gamma, load_from_controls(controls), t_end, initial=initial,
                             hinf=None if isinstance(initial, Result) else hinf, times=times,
                             rtol=rtol, atol=atol, mesh=mesh, stop_hinf=stop_hinf,
                             progress=progress, adapt=adapt)
    if stop_hinf is not None:
        stop_hinf = check_positive("stop_hinf", stop_hinf)
    gamma_fn, hinf_fn = as_control("gamma", gamma), as_control("hinf", hinf)

    def flat_height():
        return check_positive("hinf(0)", hinf_fn(0.0))

    msh, y0, t0 = initial_state(initial, mesh, gamma, hinf, flat_height)
    disc = Discretization(msh)
    t_stop = t0 + t_end
    out = output_times(times, t0, t_stop)
    ts, Y, discs, status, message, stats = integrate(
        disc, y0, gamma_fn, hinf_fn, t_stop, out, rtol=rtol, atol=atol,
        breakpoints=breakpoints_of(gamma_fn, hinf_fn), stop_hinf=stop_hinf, progress=progress,
        adapt=adapt)
    params = {"gamma": gamma if not callable(gamma) else repr(gamma),
              "hinf": hinf if not callable(hinf) else repr(hinf),
              "t_end": t_end, "t_start": t0, "rtol": rtol, "atol": atol, "cells": msh.n,
              "initial": initial if isinstance(initial, str) else type(initial).__name__,
              "first_step": FIRST_STEP, "adapt": adapt}
    return make_result(discs, ts, Y, gamma_fn, hinf_fn, status, message, params, stats)


def initial_state(initial, mesh, gamma, hinf, flat_height):
    """``(mesh, y0, t0)`` for ``simulate``'s ``initial`` argument (shared with force control).

    ``flat_height()`` returns the (validated) clamp height of the flat start; ``gamma`` and
    ``hinf`` choose the default mesh's neck refinement (:func:`default_mesh`).
    """
    if isinstance(initial, str):
        if initial != "flat":
            raise ValueError(f"`initial` must be 'flat', an Equilibrium or a Result, got {initial!r}.")
        h0 = flat_height()
        if math.pi * h0 <= 1.0:
            raise ValueError(f"`hinf` = {h0:g} floods from the flat start: pi*H_inf must exceed 1 "
                             "(R_M(0) = 1/sqrt(pi H_inf) < 1).")
        msh = _mesh_from(mesh, gamma, hinf)
        return msh, Discretization(msh).flat_state(h0), 0.0
    if isinstance(initial, Result):
        msh = initial.mesh if mesh is None else _mesh_from(mesh)
        if msh is not initial.mesh and not np.array_equal(msh.nodes, initial.mesh.nodes):
            raise ValueError("`mesh` must be omitted (or equal to the Result's) when continuing a Result.")
        return msh, initial.final_state(), float(initial.t[-1])
    if hasattr(initial, "profile") and hasattr(initial, "r_m"):
        msh = _mesh_from(mesh, gamma, hinf)
        disc = Discretization(msh)
        floor = CONTACT_FLOOR * initial.h_m if getattr(initial, "contact", False) else 0.0
        y0 = disc.state_from_profile(initial.r_m, initial.profile, floor=floor)
        if not initial.contact:
            try:
                y0 = discrete_equilibrium(disc, initial.gamma, initial.hinf, y0)
            except RuntimeError:
                pass
        return msh, y0, 0.0
    raise ValueError("`initial` must be 'flat', an Equilibrium or a Result.")


def output_times(times, t0: float, t_stop: float) -> np.ndarray:
    """Output times from ``t0`` to ``t_stop``: the default log-spaced ones, or validated ``times``."""
    if times is None:
        return default_times(t_stop, t0)
    out = np.asarray(times, dtype=float).ravel()
    if out.size == 0 or not np.all(np.isfinite(out)) or np.any(np.diff(out) <= 0) \
            or out[0] <= t0 or out[-1] > t_stop:
        raise ValueError(f"`times` must increase strictly within ({t0:g}, {t_stop:g}].")
    return np.concatenate([[t0], out] + ([[t_stop]] if out[-1] < t_stop else []))


def make_result(discs, ts, Y, gamma_fn, control_fn, status, message, params, stats) -> Result:
    """A :class:`Result` from the integrator's output (any closure: gap or force control)."""
    keys = ("force", "r_m", "h_m", "h_center", "h_min")
    series = {k: np.empty(len(ts)) for k in (*keys, "volume_error", "gamma", "hinf")}
    for k, (t, y, disc) in enumerate(zip(ts, Y, discs)):
        g, c = gamma_fn(t), control_fn(t)
        d = disc.diagnostics(y, g, c)
        for key in keys:
            series[key][k] = d[key]
        series["volume_error"][k] = d["volume"] - 1.0
        series["gamma"][k], series["hinf"][k] = g, disc.hinf_of(y, g, c)
    n = discs[-1].n
    nodes = np.array([d.mesh.nodes for d in discs])
    faces = np.array([d.mesh.faces for d in discs])
    return Result(t=ts, alpha=Y[:, :n].copy(), mesh=discs[-1].mesh, status=status,
                  message=message, params=params, stats=stats, nodes=nodes, faces=faces,
                  **series)


# ---------------------------------------------------------------- linearisation
def discrete_equilibrium(disc: Discretization, gamma, hinf, y0) -> np.ndarray:
    """Discrete steady state near ``y0``: uniform pressure ``P_i = -2/H_M`` and volume 1.

    Newton's method on the ``n + 1`` equations ``P_i - P_M = 0``, ``V - 1 = 0`` with a dense
    complex-step Jacobian (exact).  Raises ``RuntimeError`` if it does not converge.
    """
    n = disc.n
    m = n + 1

    def res(Y):
        alpha, R = disc.split(Y)
        P, a_m, _ = disc.pressure(alpha, R, gamma, hinf)
        p_m = -2.0 * R**2 / a_m
        return np.concatenate([(P - p_m) * R**2, (disc.weights @ Y - 1.0)[None]], axis=0)

    y = np.array(y0, dtype=float)
    for _ in range(NEWTON_MAXITER):
        Y = np.repeat(y[:, None], m, axis=1).astype(complex)
        Y[np.arange(m), np.arange(m)] += 1e-30j
        R = res(Y)
        F, J = R.real[:, 0], R.imag / 1e-30
        dy = np.linalg.solve(J, -F)
        lam = 1.0
        while np.min(y[:n] + lam * dy[:n]) <= 0 or not (0 < y[n] + lam * dy[n] < 1):
            lam *= 0.5
            if lam < 1e-6:
                raise RuntimeError("discrete equilibrium: Newton step leaves the admissible set")
        y = y + lam * dy
        if np.max(np.abs(dy)) < NEWTON_TOL * (1 + np.max(np.abs(y))):
            return y
    raise RuntimeError("discrete equilibrium: Newton did not converge")


def jacobian_at(equilibrium, n: int = DEFAULT_CELLS, *, mesh=None):
    """``(J, y, disc)``: exact sparse Jacobian at the discrete equilibrium nearest ``equilibrium``."""
    disc = Discretization(mesh if isinstance(mesh, Mesh) else Mesh.graded(n))
    if equilibrium.contact:
        raise ValueError("`equilibrium` must be non-contacting (the contacting state has H = 0).")
    y0 = disc.state_from_profile(equilibrium.r_m, equilibrium.profile)
    y = discrete_equilibrium(disc, equilibrium.gamma, equilibrium.hinf, y0)
    return disc.jacobian(y, equilibrium.gamma, equilibrium.hinf), y, disc


def discrete_growth_rate(equilibrium, n: int = DEFAULT_CELLS, *, mesh=None,
                         return_all: bool = False):
    """Leading eigenvalue (largest real part) of the linearised discrete system at ``equilibrium``.

    The zero eigenvalue of the conserved volume is removed exactly by restricting the Jacobian
    (``w^T J = 0`` for the volume weights ``w``) to the invariant subspace ``w^T dy = 0``;
    this includes the moving-frame coupling through ``R_M`` (``Ap:LinStab``).
    """
    J, y, disc = jacobian_at(equilibrium, n, mesh=mesh)
    from scipy.linalg import null_space

    w = disc.weights / np.linalg.norm(disc.weights)
    Q = null_space(w[None, :])
    lam = np.linalg.eigvals(Q.T @ (J.toarray() @ Q))
    lam = lam[np.argsort(-lam.real)]
    return lam if return_all else float(lam[0].real) if abs(lam[0].imag) < 1e-12 * abs(lam[0]) \
        else complex(lam[0])


def __getattr__(name):
    if name == "growth_rate":
        try:
            mod = importlib.import_module(f"{__name__}.linstab")
        except ModuleNotFoundError as exc:
            raise AttributeError("growth_rate needs elastocap.dynamics.linstab (not available)") \
                from exc
        return mod.growth_rate
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
