"""Implicit adaptive time integration of the semi-discrete lubrication model.

The method-of-lines system of :mod:`.discretization` is integrated with scipy's variable-order
BDF (``scipy.integrate.BDF``, stepped by hand) using the exact sparse Jacobian (band + dense
``R_M`` column + rank-one border; ``splu`` fill-in stays in the last rows/columns because the
bordered unknowns come last).  Stepping by hand gives: log-spaced output through the dense
output, restarts at the declared breakpoints of time-dependent controls, the flooding stop at
``R_M = 1`` located by root finding on the interpolant, and a positivity guard: a step that
makes any ``H <= 0`` is rejected and retried from the previous state with a quarter of the step.

Choice of integrator, by measurement (this 2-core machine, shared; default 320-cell mesh,
rtol = 1e-6, exact Jacobian in every variant; ``benchmarks/dynamics.py``):

==========================================  ===========  ===========
integrator                                  case (b)     case (c)
==========================================  ===========  ===========
scipy BDF, stepped here, sparse ``splu``     0.50 s       0.51 s
SUNDIALS CVODE (scikit-sundae 1.2.0, dense)  1.64 s       0.68 s
scipy Radau (``solve_ivp``), sparse [*]      > 200 s      --
==========================================  ===========  ===========

([*] on the earlier 240-cell mesh with x12 meniscus grading.  Case (b): Gamma = 100,
H_inf = 5 to t = 1e4, 477 steps; (c): Gamma = 10, H_inf = 2.5 to
t = 1e6, 570 steps).  scipy's BDF with the sparse LU is the fastest measured, needs no compiled
dependency, and its counters (nfev, njev, nlu) are reported as-is; CVODE's sparse SuperLU_MT
solver was not tried.  Most Jacobian evaluations come from Newton failures at the dimple neck
(njev/steps ~ 0.8); the step count is insensitive to n once the meniscus grading is mild.

Meniscus touchdown: from the flat start at large Gamma the meniscus height itself goes to zero
in finite time (Gamma = 1000, H_inf = 5: t* = 9.76e-4, 9.57e-4, 9.48e-4, 9.43e-4 on 160, 320,
640, 1280 cells, H_M at the stop ~ the last cell width: a converged singularity of the model
with P = -2/H_M, not a resolution artefact; Gamma = 200: t* ~ 0.011; Gamma = 150 survives).
Such runs end with status "failed" ("gap closed") and keep their data.

Late-time cost (the dimple of ``eq:DimpleScaling``, Gamma = 10, H_inf = 2.5 to t = 1e7): beyond
~600 cells on the default meniscus grading the round-off of the meniscus closure (pressure of
the last cell, ~h^-2, entering every cell through R_M-dot) keeps the Newton increments of the
weakly coupled dimple cells above tolerance, so BDF halves its steps (640 cells: 7489 steps,
24564 with neck following; exact full Newton on the same state converges quadratically, the
Jacobian matches the dense one to 2e-16).  An ungraded meniscus (``Mesh.graded(refinement=1)``)
moves the threshold to ~1000 cells (640 cells: 3482 steps, 7 s).

Volume: the scheme conserves it exactly, and after every accepted step the state is rescaled
onto ``V = 1`` to remove the round-off drift of the ill-conditioned Newton solves.
The flat start is inconsistent with the meniscus curvature condition, so the first step is tiny
(``FIRST_STEP``) and the mesh is fine at ``xi = 1``.
"""

from __future__ import annotations

import time as _time

import numpy as np
from scipy.integrate import BDF
from scipy.optimize import brentq

from .remesh import MAX_REMESHES, follow_mesh, neck_mesh, remap

__all__ = ["integrate", "FIRST_STEP", "FLOOD_RADIUS", "DEFAULT_RTOL", "DEFAULT_ATOL"]

#: first trial step after a (re)start; the meniscus layer of the flat start is very stiff
FIRST_STEP = 1e-12
#: the drop floods the clamp when R_M reaches this radius
FLOOD_RADIUS = 1.0 - 1e-9
#: default relative / absolute tolerances of the BDF error control
DEFAULT_RTOL = 1e-6
DEFAULT_ATOL = 1e-10
#: neck-following remeshing (``adapt="follow"``): scheduled at FOLLOW_START * 10^(j / FOLLOW_PER_DECADE)
FOLLOW_START = 10.0
FOLLOW_PER_DECADE = 4
#: consecutive positivity rejections (each cuts the step by 4) before the run is declared failed
MAX_REJECTIONS = 12


class _Recorder:
    """Collects states at output times and the final stop point."""

    def __init__(self):
        self.t, self.y, self.disc = [], [], []

    def add(self, t, y, disc):
        """Store a state; interpolated states are projected onto volume 1 like the steps."""
        if self.t and t <= self.t[-1]:
            return
        y = np.array(y, dtype=float)
        n = y.size - 1
        y[:n] *= 1.0 / (disc.weights @ y)
        self.t.append(float(t))
        self.y.append(y)
        self.disc.append(disc)

    def truncate(self, t):
        keep = sum(1 for s in self.t if s <= t)
        del self.t[keep:], self.y[keep:], self.disc[keep:]


def integrate(disc, y0, gamma_fn, control_fn, t_end, times, *, rtol=DEFAULT_RTOL,
              atol=DEFAULT_ATOL, first_step=FIRST_STEP, breakpoints=(), stop_hinf=None,
              progress=None, adapt=True):
    """Integrate ``dy/dt = disc.rhs(y; gamma(t), c(t))`` from ``times[0]`` to ``t_end``.

    Parameters
    ----------
    disc : Discretization
        The closure: gap control (:class:`~.discretization.Discretization`, ``c = H_inf``) or
        force control (:class:`~.force_control.LoadDiscretization`, ``c`` = the load); remeshing
        keeps it (:meth:`~.discretization.Discretization.rebuilt`).
    y0 : ndarray
        Initial state ``(alpha_0..alpha_{n-1}, R_M)``.
    gamma_fn, control_fn : callable
        ``Gamma(t)`` and the closure's control ``c(t)``.
    t_end : float
    times : ndarray
        Increasing output times, ``times[0]`` is the start time and ``times[-1] == t_end``.
    breakpoints : sequence of float
        Times where the controls are not smooth; the integrator restarts there.
    stop_hinf : float, optional
        Stop with status ``"detached"`` once the clamp height ``disc.hinf_of(y, Gamma, c)``
        reaches this value (the crossing is located on the BDF interpolant).
    progress : callable(t), optional
        Called after every accepted step.
    adapt : bool or "follow"
        Refine the mesh at an under-resolved closing neck (:mod:`.remesh`), restarting BDF.
        ``"follow"`` in addition re-centres and re-sizes the neck refinement
        (:func:`.remesh.follow_mesh`) at the fixed times ``FOLLOW_START 10^(j/FOLLOW_PER_DECADE)``,
        so the neck keeps ~``FOLLOW_CELLS`` cells across it as it narrows like ``t^(-1/4)``
        (``eq:DimpleScaling``); the remesh times do not depend on the mesh, so runs on ``n`` and
        ``2 n`` cells stay comparable (Richardson extrapolation).

    Returns
    -------
    t, Y, discs, status, message, stats
        Output times, states (nt, n+1), the discretisation (mesh) of each state, status
        string, message and counters.
    """
    if adapt not in (True, False, "follow"):
        raise ValueError(f"`adapt` must be True, False or 'follow', got {adapt!r}.")
    n = disc.n
    rec = _Recorder()
    t0 = float(times[0])
    rec.add(t0, y0, disc)
    out_times = [float(s) for s in times[1:]]
    k_out = 0
    follow = set()
    if adapt == "follow" and t_end > FOLLOW_START:
        j = np.arange(int(np.floor(FOLLOW_PER_DECADE * np.log10(t_end / FOLLOW_START))) + 1)
        follow = {float(v) for v in FOLLOW_START * 10.0 ** (j / FOLLOW_PER_DECADE)
                  if t0 < v < t_end}
    seg_ends = sorted({b for b in breakpoints if t0 < b < t_end} | follow) + [t_end]
    stats = {"nfev": 0, "njev": 0, "nlu": 0, "nsteps": 0, "nrejected_positivity": 0,
             "nremesh": 0}
    cur = {"disc": disc}
    status, message = "completed", f"reached t_end = {t_end:g}"
    wall0 = _time.perf_counter()

    # trial Newton iterates may be unphysical (R_M <= 0, alpha <= 0): BDF sees the non-finite
    # values and shrinks the step, so floating-point warnings are silenced here only
    def fun(t, y):
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            return cur["disc"].rhs(y, gamma_fn(t), control_fn(t))

    def jac(t, y):
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            return cur["disc"].jacobian(y, gamma_fn(t), control_fn(t))

    def hinf_at(t, y):
        return cur["disc"].hinf_of(y, gamma_fn(t), control_fn(t))

    t, y = t0, np.asarray(y0, dtype=float)
    if stop_hinf is not None and hinf_at(t, y) >= stop_hinf:
        # e.g. a load so far above the state's force that the plate jumps past the threshold
        status = "detached"
        message = f"H_inf = {hinf_at(t, y):.6g} >= {stop_hinf:g} already at t = {t:.6g}"
        seg_ends = []
    rejections = 0
    for seg_end in seg_ends:
        if status != "completed":
            break
        # restart from a tiny step: after a remap the stiff meniscus cells need ~1e-12 steps
        # (measured: starting at 1e-6 t fails with "step size less than spacing")
        step0 = first_step
        solver = None
        while t < seg_end:
            if solver is None:
                solver = BDF(fun, t, y, seg_end, rtol=rtol, atol=atol, jac=jac,
                             first_step=min(step0, seg_end - t), vectorized=False)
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
            if np.min(y_new[:n]) <= 0.0 or not np.all(np.isfinite(y_new)) or not 0.0 < y_new[n] < 2.0:
                _count(stats, solver)
                rejections += 1
                stats["nrejected_positivity"] += 1
                if rejections > MAX_REJECTIONS:
                    status = "failed"
                    message = (f"gap closed (H <= 0) near t = {t_new:.6g}; "
                               f"{MAX_REJECTIONS} consecutive rejected steps")
                    break
                step0 = 0.25 * (t_new - t_old)
                solver = None
                continue
            stats["nsteps"] += 1
            rejections = 0
            disc = cur["disc"]
            _project_volume(solver, disc)
            t_new, y_new = solver.t, solver.y
            dense = solver.dense_output()
            while k_out < len(out_times) and out_times[k_out] <= t_new:
                rec.add(out_times[k_out], dense(out_times[k_out]), disc)
                k_out += 1
            t, y = t_new, y_new
            if y[n] >= FLOOD_RADIUS:
                tf = brentq(lambda s: dense(s)[n] - FLOOD_RADIUS, t_old, t_new) \
                    if y_old[n] < FLOOD_RADIUS else t_old
                rec.truncate(tf)
                rec.add(tf, dense(tf), disc)
                status, message = "flooded", f"meniscus reached the clamp (R_M = 1) at t = {tf:.6g}"
            elif stop_hinf is not None and hinf_at(t, y) >= stop_hinf:
                def excess(s, d=disc, dense=dense):  # on the volume-projected state, as recorded
                    ys = np.array(dense(s))
                    ys[:n] /= d.weights @ ys
                    return hinf_at(s, ys) - stop_hinf

                td = brentq(excess, t_old, t_new, xtol=1e-18) if excess(t_old) < 0 else t_old
                rec.truncate(td)
                rec.add(td, dense(td), disc)
                status, message = "detached", f"H_inf reached {stop_hinf:g} at t = {td:.6g}"
            elif hinf_at(t, y) <= 0.0:
                status, message = "failed", f"the plate reached the substrate (H_inf <= 0) at t = {t:.6g}"
            elif adapt and stats["nremesh"] < MAX_REMESHES:
                a_m = disc.meniscus_condition(y[:n, None], y[n:], gamma_fn(t), control_fn(t))[0][0]
                new = neck_mesh(disc.mesh, y[:n], a_m)
                if new is not None:
                    _count(stats, solver)
                    y = np.concatenate([remap(disc.mesh, y[:n], new, a_m), y[n:]])
                    cur["disc"] = disc.rebuilt(new)
                    stats["nremesh"] += 1
                    step0 = first_step  # the remapped state has a stiff layer, like the flat start
                    solver = None
            if progress is not None:
                progress(t)
            if status != "completed":
                break
        if solver is not None:
            _count(stats, solver)
        if status == "completed" and seg_end in follow and t >= seg_end \
                and stats["nremesh"] < MAX_REMESHES:
            disc = cur["disc"]
            a_m = disc.meniscus_condition(y[:n, None], y[n:], gamma_fn(t), control_fn(t))[0][0]
            new = follow_mesh(disc.mesh, y[:n], a_m)
            if new is not None:
                y = np.concatenate([remap(disc.mesh, y[:n], new, a_m), y[n:]])
                cur["disc"] = disc.rebuilt(new)
                stats["nremesh"] += 1
    if status in ("completed", "failed"):
        rec.add(t, y, cur["disc"])
    stats["wall_time"] = _time.perf_counter() - wall0
    return np.array(rec.t), np.array(rec.y), rec.disc, status, message, stats


def _project_volume(solver, disc):
    """Rescale alpha so the volume is exactly 1 again (BDF keeps ``D[0] == y``).

    The scheme conserves volume exactly, but the Newton corrections are solved with matrices of
    condition ~1e13 (stiff meniscus cells), whose round-off drifts the volume by ~1e-12 per
    step; this projection (a change far below the error tolerance) removes the drift.
    """
    n = disc.n
    vol = disc.weights @ solver.y
    if vol > 0:
        solver.D[0][:n] *= 1.0 / vol
        solver.y = solver.D[0].copy()


def _count(stats, solver):
    stats["nfev"] += solver.nfev
    stats["njev"] += solver.njev
    stats["nlu"] += solver.nlu
    solver.nfev = solver.njev = solver.nlu = 0
