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

import math
import time as _time

import numpy as np
from scipy.integrate import BDF
from scipy.optimize import brentq

from ..params import check_positive
from .controls import as_control, breakpoints_of
from .discretization import Discretization
from .mesh import Mesh
from .remesh import MAX_REMESHES, neck_mesh, remap
from .result import Result
from .solver import (DEFAULT_ATOL, DEFAULT_RTOL, FIRST_STEP, FLOOD_RADIUS, MAX_REJECTIONS,
                     _count, _project_volume, _Recorder)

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
    from . import _mesh_from, default_times, discrete_equilibrium, CONTACT_FLOOR

    t_end = check_positive("t_end", t_end)
    rtol, atol = check_positive("rtol", rtol), check_positive("atol", atol)
    gamma_fn, load_fn = as_control("gamma", gamma), as_control("load", load)
    t0 = 0.0
    if isinstance(initial, str):
        if initial != "flat":
            raise ValueError(f"`initial` must be 'flat', an Equilibrium or a Result, got {initial!r}.")
        if hinf is None:
            raise ValueError("`hinf` (the flat start's clamp height) is needed with initial='flat'.")
        h0 = check_positive("hinf", hinf)
        if math.pi * h0 <= 1.0:
            raise ValueError(f"`hinf` = {h0:g} floods from the flat start: pi*H_inf must exceed 1.")
        msh = _mesh_from(mesh, gamma, h0)
        y0 = Discretization(msh).flat_state(h0)
    elif isinstance(initial, Result):
        msh = initial.mesh if mesh is None else _mesh_from(mesh)
        if msh is not initial.mesh and not np.array_equal(msh.nodes, initial.mesh.nodes):
            raise ValueError("`mesh` must be omitted (or equal to the Result's) when continuing a Result.")
        y0 = initial.final_state()
        t0 = float(initial.t[-1])
    elif hasattr(initial, "profile") and hasattr(initial, "r_m"):
        msh = _mesh_from(mesh, initial.gamma, initial.hinf)
        base = Discretization(msh)
        floor = CONTACT_FLOOR * initial.h_m if getattr(initial, "contact", False) else 0.0
        y0 = base.state_from_profile(initial.r_m, initial.profile, floor=floor)
        if not initial.contact:
            try:
                y0 = discrete_equilibrium(base, initial.gamma, initial.hinf, y0)
            except RuntimeError:
                pass
    else:
        raise ValueError("`initial` must be 'flat', an Equilibrium or a Result.")
    disc = LoadDiscretization(msh)
    h_start = disc.hinf_of(y0, gamma_fn(t0), load_fn(t0))
    if stop_hinf is None:
        stop_hinf = DEFAULT_STOP_FACTOR * max(h_start, 1.0)
    stop_hinf = check_positive("stop_hinf", stop_hinf)

    t_stop = t0 + t_end
    if times is None:
        out = default_times(t_stop, t0)
    else:
        out = np.asarray(times, dtype=float).ravel()
        if out.size == 0 or not np.all(np.isfinite(out)) or np.any(np.diff(out) <= 0) \
                or out[0] <= t0 or out[-1] > t_stop:
            raise ValueError(f"`times` must increase strictly within ({t0:g}, {t_stop:g}].")
        out = np.concatenate([[t0], out] + ([[t_stop]] if out[-1] < t_stop else []))
    ts, Y, discs, status, message, stats = _integrate(
        disc, y0, gamma_fn, load_fn, t_stop, out, rtol=rtol, atol=atol,
        breakpoints=breakpoints_of(gamma_fn, load_fn), stop_hinf=stop_hinf,
        progress=progress, adapt=adapt)
    params = {"gamma": gamma if not callable(gamma) else repr(gamma),
              "load": load if not callable(load) else repr(load), "control": "load",
              "hinf": "output", "t_end": t_end, "t_start": t0, "rtol": rtol, "atol": atol,
              "cells": msh.n, "stop_hinf": stop_hinf,
              "initial": initial if isinstance(initial, str) else type(initial).__name__,
              "first_step": FIRST_STEP, "adapt": adapt}
    return _make_result(discs, ts, Y, gamma_fn, load_fn, status, message, params, stats)


def _make_result(discs, ts, Y, gamma_fn, load_fn, status, message, params, stats) -> Result:
    keys = ("force", "r_m", "h_m", "h_center", "h_min", "hinf")
    series = {k: np.empty(len(ts)) for k in (*keys, "volume_error", "gamma")}
    for k, (t, y, disc) in enumerate(zip(ts, Y, discs)):
        g = gamma_fn(t)
        d = disc.diagnostics(y, g, load_fn(t))
        for key in keys:
            series[key][k] = d[key]
        series["volume_error"][k] = d["volume"] - 1.0
        series["gamma"][k] = g
    n = discs[-1].n
    return Result(t=ts, alpha=Y[:, :n].copy(), mesh=discs[-1].mesh, status=status,
                  message=message, params=params, stats=stats,
                  nodes=np.array([d.mesh.nodes for d in discs]),
                  faces=np.array([d.mesh.faces for d in discs]), **series)


def _integrate(disc, y0, gamma_fn, load_fn, t_end, times, *, rtol, atol, breakpoints,
               stop_hinf, progress, adapt):
    """BDF stepping as in :func:`.solver.integrate`, with the detachment stop on ``H_inf``."""
    n = disc.n
    rec = _Recorder()
    t0 = float(times[0])
    rec.add(t0, y0, disc)
    out_times = [float(s) for s in times[1:]]
    k_out = 0
    stats = {"nfev": 0, "njev": 0, "nlu": 0, "nsteps": 0, "nrejected_positivity": 0,
             "nremesh": 0}
    cur = {"disc": disc}
    status, message = "completed", f"reached t_end = {t_end:g}"
    wall0 = _time.perf_counter()

    def fun(t, y):
        return cur["disc"].rhs(y, gamma_fn(t), load_fn(t))

    def jac(t, y):
        return cur["disc"].jacobian(y, gamma_fn(t), load_fn(t))

    def hinf_at(t, y):
        return cur["disc"].hinf_of(y, gamma_fn(t), load_fn(t))

    t, y = t0, np.asarray(y0, dtype=float)
    h0 = hinf_at(t0, y)
    if h0 >= stop_hinf:  # the load exceeds what the state holds by far: the plate jumps off
        status = "detached"
        message = (f"H_inf = {h0:.6g} >= {stop_hinf:g} already at t = {t0:.6g} (the load "
                   "exceeds the state's force so much that the plate jumps past the threshold)")
        stats["wall_time"] = _time.perf_counter() - wall0
        return np.array(rec.t), np.array(rec.y), rec.disc, status, message, stats
    rejections = 0
    for seg_end in [b for b in breakpoints if t0 < b < t_end] + [t_end]:
        if status != "completed":
            break
        step0, solver = FIRST_STEP, None
        while t < seg_end:
            if solver is None:
                solver = BDF(fun, t, y, seg_end, rtol=rtol, atol=atol, jac=jac,
                             first_step=min(step0, seg_end - t))
            t_old, y_old = t, y
            try:
                msg = solver.step()
            except (RuntimeError, ValueError, np.linalg.LinAlgError) as exc:
                _count(stats, solver)
                solver = None
                status, message = "failed", f"integrator error at t = {t_old:.6g}: {exc}"
                break
            if solver.status == "failed":
                status, message = "failed", f"BDF failed at t = {t_old:.6g}: {msg}"
                break
            t_new, y_new = solver.t, solver.y
            if np.min(y_new[:n]) <= 0.0 or not np.all(np.isfinite(y_new)) \
                    or not 0.0 < y_new[n] < 2.0:
                _count(stats, solver)
                rejections += 1
                stats["nrejected_positivity"] += 1
                if rejections > MAX_REJECTIONS:
                    status = "failed"
                    message = (f"gap closed (H <= 0) near t = {t_new:.6g}; {MAX_REJECTIONS} "
                               "consecutive rejected steps")
                    break
                step0, solver = 0.25 * (t_new - t_old), None
                continue
            stats["nsteps"] += 1
            rejections = 0
            d = cur["disc"]
            _project_volume(solver, d)
            t_new, y_new = solver.t, solver.y
            dense = solver.dense_output()
            while k_out < len(out_times) and out_times[k_out] <= t_new:
                rec.add(out_times[k_out], dense(out_times[k_out]), d)
                k_out += 1
            t, y = t_new, y_new
            h_new = hinf_at(t, y)
            if y[n] >= FLOOD_RADIUS:
                tf = brentq(lambda s: dense(s)[n] - FLOOD_RADIUS, t_old, t_new) \
                    if y_old[n] < FLOOD_RADIUS else t_old
                rec.truncate(tf)
                rec.add(tf, dense(tf), d)
                status, message = "flooded", f"meniscus reached the clamp (R_M = 1) at t = {tf:.6g}"
            elif h_new >= stop_hinf:
                def g(s, d=d, dense=dense):  # on the volume-projected state, as recorded
                    ys = np.array(dense(s))
                    ys[:n] /= d.weights @ ys
                    return hinf_at(s, ys) - stop_hinf

                td = brentq(g, t_old, t_new, xtol=1e-18) if g(t_old) < 0 else t_old
                rec.truncate(td)
                rec.add(td, dense(td), d)
                status, message = "detached", f"H_inf reached {stop_hinf:g} at t = {td:.6g}"
            elif h_new <= 0.0:
                status, message = "failed", f"the plate reached the substrate (H_inf <= 0) at t = {t:.6g}"
            elif adapt and stats["nremesh"] < MAX_REMESHES:
                a_m = float(d.meniscus_condition(y[:n, None], y[n:], gamma_fn(t), load_fn(t))[0][0])
                new = neck_mesh(d.mesh, y[:n], a_m)
                if new is not None:
                    _count(stats, solver)
                    y = np.concatenate([_remap(d.mesh, y[:n], new, a_m), y[n:]])
                    cur["disc"] = LoadDiscretization(new)
                    stats["nremesh"] += 1
                    step0, solver = FIRST_STEP, None
            if progress is not None:
                progress(t)
            if status != "completed":
                break
        if solver is not None:
            _count(stats, solver)
    if status in ("completed", "failed"):
        rec.add(t, y, cur["disc"])
    stats["wall_time"] = _time.perf_counter() - wall0
    return np.array(rec.t), np.array(rec.y), rec.disc, status, message, stats


def _remap(old, alpha, new, a_m):
    """:func:`.remesh.remap` with the meniscus value when its signature takes one."""
    try:
        return remap(old, alpha, new, a_m)
    except TypeError:
        return remap(old, alpha, new)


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
