"""One whole step of :class:`.bdf.BDF` under constant controls, compiled: the membrane and the sheet.

With the Newton iteration, the Jacobian and the factorisation compiled (:mod:`.newton_kernel`,
:mod:`.linsolve`), what remained of a dimple step (Gamma = 100, H_inf = 5, 320 cells) was the
Python of :meth:`.bdf.BDF.step` around them -- ~100 Python calls per step (prediction, error
weights, the Jacobian's age, the factor, the error test, the rescaling of the differences, the
order change), ~30-40 us.  :func:`bdf_step` is the same algorithm, decision for decision,
as one compiled call: :class:`.bdf.BDF` uses it when the closure has compiled step arguments
and the controls are constant (the right-hand side of every attempt is then known without
calling Python): the membrane under gap control, and the sheet with bending under gap or force
control (:mod:`.bending_step`); the membrane's force control and time-dependent controls keep
the Python step.  The tests check that both steppers take the same steps to round-off.

One step logic, two closures.  The closure enters through four operations -- the error weights,
the Jacobian, the factor of ``I - c J`` and the simplified Newton iteration -- chosen at compile
time by the type of ``problem``: the membrane's ``(par, geom)`` (:mod:`.newton_kernel`,
:mod:`.linsolve`), the sheet's ``(par, geom, dry)`` (:mod:`.bending_step`), as numba overloads.
Passing the kernels as arguments (numba's first-class functions or dispatcher arguments) would be
shorter, but a kernel taking a dispatcher is typed by that object's identity, so numba's disk
cache never hits and it compiles again in every process (measured with numba 0.68: a new cache
entry per process, no hit).

Compile cost (numba, ``cache=True``: once per installation): the first dimple run with an empty
cache took 11.5 s CPU before the compiled kernels, 18 s with the compiled Newton loop and
Jacobian and 23-29 s with this step (shared machine, load 5-17; warm: 0.21, 0.10, 0.07 s).  Of
that, numba's shape-error path of a slice assignment, BLAS ``matmul`` and LAPACK ``inv`` cost
~8 s and are written as loops here and in :mod:`.bdf`, :mod:`.linsolve`; calls between kernels
pass ``int64``/``float64`` (not literals) so that each kernel compiles once for both steppers.

State: ``ints = [order, n_equal_steps, current_jac, want_jac, have_lu, nfev, njev, nlu,
nniter, nrejected, nnewton_fail]``, ``flts = [t, h_abs, growth_cap, t_bound, max_step, rtol,
atol, newton_tol, t_old]``; the differences ``D``, the Jacobian ``jac`` and the factor ``lu``
(the membrane's ``(band, U, V)`` and ``(ab, piv, dinv, Z, K)``, the sheet's as in
:mod:`.bending_step`) are updated in place.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types
from numba.extending import overload

from .bdf import (
    _ALPHA,
    _ERROR_CONST,
    CRATE_DOWN,
    FAIL_FACTOR,
    MAX_FACTOR,
    MAX_ORDER,
    MIN_FACTOR,
    NEWTON_DIVERGENCE,
    NEWTON_MAXITER,
    NEWTON_MAXITER_STALE,
    NEWTON_TOL_FRACTION,
    SLOW_NEWTON,
    _accept,
    _change_D,
    _predict,
    _wrms,
)
from .bending_step import sheet_factor, sheet_jacobian, sheet_newton, sheet_weights
from .discretization import COMPLEX_STEP
from .linsolve import _factor
from .newton_kernel import error_magnitude_kernel, membrane_jacobian_at_frame, membrane_rates, newton_iterate

__all__ = ["bdf_step", "STEP_OK", "STEP_TOO_SMALL"]

#: returns of :func:`bdf_step`
STEP_OK, STEP_TOO_SMALL = 0, 1
_ORDER, _NEQUAL, _CURRENT, _WANT, _HAVE_LU, _NFEV, _NJEV, _NLU, _NNITER, _NREJ, _NFAIL = range(11)
_T, _H, _CAP, _TBOUND, _MAXSTEP, _RTOL, _ATOL, _NTOL, _TOLD = range(9)
_NCOLOURS = 5
#: the overloads' options: compiled into :func:`bdf_step`'s cached entry, no entry of their own
#: (:data:`.newton_kernel._OVERLOAD`)
_OVERLOAD = {"error_model": "numpy"}


# ------------------------------------------------------------------ the closure's four operations
def _is_sheet(problem) -> bool:
    """At compile time: the sheet's ``problem`` is ``(par, geom, dry)``, the membrane's ``(par, geom)``."""
    return isinstance(problem, types.BaseTuple) and len(problem) == 3


def _weights(y, problem, out):
    """``out``: the magnitude the relative tolerance applies to (``error_magnitude``)."""


def _evaluate_jacobian(y, y_start, problem, jac):
    """The closure's Jacobian at ``y`` into ``jac`` (the membrane's in the frame of the step's start
    ``y_start``: :func:`.newton_kernel.membrane_jacobian_at_frame`, :data:`.solver.FRAME_FROM_STEP_START`)."""


def _factorise(jac, c, lu):
    """The factor of ``I - c J`` into ``lu``; False if singular."""


def _iterate(y_predict, psi, c, scale, tol, maxiter, problem, jac, lu, y, d):
    """The simplified Newton iteration: ``(converged, iterations)``."""


@overload(_weights, jit_options=_OVERLOAD)
def _weights_impl(y, problem, out):
    if _is_sheet(problem):
        return lambda y, problem, out: sheet_weights(y, problem, out)
    return lambda y, problem, out: error_magnitude_kernel(y, problem[0][2], problem[0][4], out)


@overload(_evaluate_jacobian, jit_options=_OVERLOAD)
def _evaluate_jacobian_impl(y, y_start, problem, jac):
    # typed int64 / float64 as from Python, not as literals: one compiled version serves both
    if _is_sheet(problem):
        return lambda y, y_start, problem, jac: sheet_jacobian(y, np.float64(COMPLEX_STEP), problem, jac)

    def membrane(y, y_start, problem, jac):
        band, U, V = jac
        work = np.empty(y.shape[0])
        _, frame = membrane_rates(y_start, problem[0], problem[1], work)
        membrane_jacobian_at_frame(y, frame, np.float64(COMPLEX_STEP), np.int64(_NCOLOURS), problem, band, U, V)

    return membrane


@overload(_factorise, jit_options=_OVERLOAD)
def _factorise_impl(jac, c, lu):
    if len(lu) == 6:  # the sheet's factor (:mod:`.bending_step`); the membrane's has five arrays
        return lambda jac, c, lu: sheet_factor(jac, c, lu)

    def membrane(jac, c, lu):
        band, U, V = jac
        ab, piv, dinv, Z, K = lu
        half = np.int64(2)  # the membrane's band half-width (int64, as StructuredFactor passes it)
        return _factor(band, c, half, half, U, V, ab, piv, dinv, Z, K)

    return membrane


@overload(_iterate, jit_options=_OVERLOAD)
def _iterate_impl(y_predict, psi, c, scale, tol, maxiter, problem, jac, lu, y, d):
    if _is_sheet(problem):

        def sheet(y_predict, psi, c, scale, tol, maxiter, problem, jac, lu, y, d):
            return sheet_newton(
                y_predict, psi, c, scale, tol, maxiter, NEWTON_DIVERGENCE, CRATE_DOWN, lu, problem, y, d
            )

        return sheet

    def membrane(y_predict, psi, c, scale, tol, maxiter, problem, jac, lu, y, d):
        ab, piv, dinv, Z, K = lu
        half = np.int64(2)
        factor = (ab, half, half, piv, dinv, Z, K, jac[2])
        return newton_iterate(
            y_predict, psi, c, scale, tol, maxiter, NEWTON_DIVERGENCE, CRATE_DOWN, factor, problem, y, d
        )

    return membrane


# ------------------------------------------------------------------ the step
@njit(cache=True, error_model="numpy")
def _jacobian(ints, y, y_start, problem, jac):
    _evaluate_jacobian(y, y_start, problem, jac)
    ints[_NJEV] += 1
    ints[_CURRENT], ints[_WANT], ints[_HAVE_LU] = 1, 0, 0


@njit(cache=True, error_model="numpy")
def _attempt(ints, flts, D, h, problem, jac, lu, work):
    """:meth:`.bdf.BDF._attempt` and ``_newton``: ``(converged, iterations)`` into ``work``'s
    ``y``, ``d``; the prediction's error weights into ``scale``."""
    y_predict, psi, scale, y, d = work
    order = ints[_ORDER]
    _predict(D, order, _ALPHA[order], y_predict, psi)
    _weights(y_predict, problem, scale)
    for i in range(scale.shape[0]):
        scale[i] = flts[_ATOL] + flts[_RTOL] * scale[i]
    c = h / _ALPHA[order]
    if ints[_WANT]:
        _jacobian(ints, y_predict, D[0], problem, jac)
    tol = max(flts[_NTOL], NEWTON_TOL_FRACTION / _ERROR_CONST[order])
    while True:
        if not ints[_HAVE_LU]:
            ints[_NLU] += 1
            if not _factorise(jac, c, lu):
                return False, 0
            ints[_HAVE_LU] = 1
        maxiter = NEWTON_MAXITER if ints[_CURRENT] else NEWTON_MAXITER_STALE
        converged, k = _iterate(y_predict, psi, c, scale, tol, maxiter, problem, jac, lu, y, d)
        ints[_NNITER] += k
        ints[_NFEV] += k
        if converged:
            return True, k
        if ints[_CURRENT]:
            return False, k
        _jacobian(ints, y_predict, D[0], problem, jac)


@njit(cache=True, error_model="numpy")
def _rescale(ints, D, factor):
    """Step-size change by ``factor``: the differences rescaled, the factor dropped."""
    _change_D(D, ints[_ORDER], factor)
    ints[_NEQUAL], ints[_HAVE_LU] = 0, 0


@njit(cache=True, error_model="numpy")
def _change_order(ints, flts, D, scale, error_norm, safety):
    """:meth:`.bdf.BDF._change_order`."""
    order = ints[_ORDER]
    error_m = _wrms(D[order], scale, _ERROR_CONST[order - 1]) if order > 1 else math.inf
    error_p = _wrms(D[order + 2], scale, _ERROR_CONST[order + 1]) if order < MAX_ORDER else math.inf
    best, new_order = -1.0, order
    for k in range(order - 1, order + 2):
        err = error_m if k == order - 1 else (error_norm if k == order else error_p)
        fac = math.inf if err == 0.0 else err ** (-1.0 / (k + 1))
        if fac > best:
            best, new_order = fac, k
    ints[_ORDER] = new_order
    factor = min(flts[_CAP], safety * best)
    flts[_CAP] = MAX_FACTOR
    _rescale(ints, D, factor)
    flts[_H] *= factor


@njit(cache=True, error_model="numpy")
def bdf_step(ints, flts, D, problem, jac, lu, work, y_out):
    """:meth:`.bdf.BDF.step` (module docstring): ``STEP_OK`` with the new state in ``y_out``, or
    ``STEP_TOO_SMALL`` (the step size fell below the spacing of floats at ``t``)."""
    t = flts[_T]
    d = work[4]
    min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
    h_abs = flts[_H]
    if h_abs > flts[_MAXSTEP]:
        _rescale(ints, D, flts[_MAXSTEP] / h_abs)
        h_abs = flts[_MAXSTEP]
    elif h_abs < min_step:
        _rescale(ints, D, min_step / h_abs)
        h_abs = min_step
    newton_failed = False
    while True:
        if h_abs < min_step:
            flts[_H] = h_abs
            return STEP_TOO_SMALL
        t_new = t + h_abs
        if t_new >= flts[_TBOUND]:
            t_new = flts[_TBOUND]
            _rescale(ints, D, (t_new - t) / h_abs)
        h = t_new - t
        h_abs = h
        ok, n_iter = _attempt(ints, flts, D, h, problem, jac, lu, work)
        order = ints[_ORDER]
        if not ok:  # a fresh Jacobian at the retried step's own prediction
            ints[_NFAIL] += 1
            newton_failed = True
            ints[_CURRENT], ints[_WANT] = 0, 1
            _rescale(ints, D, FAIL_FACTOR)
            h_abs *= FAIL_FACTOR
            continue
        safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
        error_norm = _wrms(d, work[2], _ERROR_CONST[order])
        if error_norm > 1.0:
            ints[_NREJ] += 1
            factor = max(MIN_FACTOR, safety * error_norm ** (-1.0 / (order + 1)))
            _rescale(ints, D, factor)
            h_abs *= factor
            continue
        break
    ints[_NEQUAL] += 1
    flts[_TOLD], flts[_T], flts[_H] = t, t_new, h_abs
    y_new = work[3]
    for i in range(y_out.shape[0]):  # (a slice assignment compiles numba's shape-error path)
        y_out[i] = y_new[i]
    if not ints[_CURRENT] and n_iter >= SLOW_NEWTON:
        ints[_WANT] = 1
    ints[_CURRENT] = 0
    _accept(D, order, d)
    if newton_failed:
        flts[_CAP] = 1.0
    if ints[_NEQUAL] >= order + 1:
        _change_order(ints, flts, D, work[2], error_norm, safety)
    return STEP_OK


# a damaged cache entry is recompiled, and an entry compiled from other kernel source is stale
from .._numba_cache import recover_damaged_entries  # noqa: E402

recover_damaged_entries(globals())
