"""Variable-order BDF (NDF) integrator with a structured Newton solver and a physical error norm.

The algorithm is that of scipy's ``scipy.integrate.BDF`` (quasi-constant step size, orders 1-5,
the numerical differentiation formulas of Shampine & Reichelt, SIAM J. Sci. Comput. 18, 1,
1997; backward differences ``D`` rescaled on step changes), rewritten here for reasons that
measurements on this problem made decisive:

* the Newton matrix ``I - c J`` is factorised through the problem's own structure
  (:class:`~.discretization.BorderedFactor`: banded LU plus Woodbury, O(n)) instead of a
  general sparse LU, and it is refactorised only when ``c = h / alpha_k`` changes;
* the error weights are supplied by the problem (``magnitude(y)``): the tolerance applies to
  the deflection where it is small and to the gap where that is smaller (a film or a neck),
  which a plain ``atol + rtol |y|`` cannot express;
* the simplified Newton iteration uses CVODE's convergence test, which accepts an increment at
  the round-off floor of the residual (the thin dimple neck makes that floor visible at late
  times; scipy's extrapolating test then declares a convergence failure and halves the step),
  with a tolerance relative to the error test (:data:`NEWTON_TOL_FRACTION`);
* the bordered part of the Jacobian (the meniscus coupling) can be refreshed at every step at a
  fraction of the cost of a full Jacobian (``refresh``), while the banded LU is reused (the
  solver no longer does: :mod:`.solver`, ``REFRESH_BORDER``);
* the Jacobian's age follows CVODE's policy (Hindmarsh et al., ACM TOMS 31, 363, 2005): a few
  iterations on an old Jacobian, then a fresh one; a fresh one after every convergence failure
  (the Jacobian of the failed attempt belongs to the predicted state of a step that was too
  long) and after a slowly converging step (:data:`NEWTON_MAXITER_STALE`, :data:`SLOW_NEWTON`);
* the per-step vector work (prediction, the Newton update and its norm, the rescaling and
  update of the differences, the error norms) is compiled (numba), one call each: on a few
  hundred unknowns a numpy expression costs more in call overhead than in arithmetic;
* the simplified Newton iteration can be one compiled call (``newton``: residual, bordered
  solve, update, convergence test), and for the membrane and the sheet under constant gap
  control the whole step is (``compiled``: :func:`.bdf_kernel.bdf_step`, this algorithm decision for
  decision).  Measured on the dimple Gamma = 100, H_inf = 5 to t = 1e4 (320 cells, default film
  and outputs; CPU s, medians, same invocation): Python step with compiled kernels 0.201,
  compiled Newton loop ~0.09, compiled step 0.066, at 568 steps and 2024 Newton iterations as
  before to a few and the same force error (6.7e-7 against Richardson): the ~100 Python calls
  of a step cost more than its ~75 us of arithmetic (:data:`.solver.MEASURED_COMPILED`; the
  sheet's in :mod:`.bending_step`).  Force control and time-dependent controls run the Python
  step (with the compiled Newton iteration).

A failed step is a status, not an exception (``step()`` returns ``(False, message)``); the
counters ``nfev``, ``njev``, ``nlu``, ``nrefresh``, ``nniter`` (Newton iterations) and the
accepted/rejected step counts are kept.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["BDF", "MAX_ORDER", "NEWTON_MAXITER", "NEWTON_MAXITER_STALE", "SLOW_NEWTON"]

#: highest order of the formulas
MAX_ORDER = 5
#: simplified-Newton iterations per attempt with a Jacobian evaluated for this step.  scipy and
#: CVODE stop at 3-4 and then cut the step; here an iteration is one compiled residual and one
#: banded solve, and with the film's disjoining pressure (~H^-9) the iteration on a neck lying on
#: the film contracts slowly but surely (measured in the module docstring of :mod:`.solver`).
NEWTON_MAXITER = 14
#: ... with a Jacobian from an earlier step: after this many a fresh Jacobian is evaluated and the
#: step retried at the same size (CVODE's ``maxcor`` = 3)
NEWTON_MAXITER_STALE = 3
#: a step that converged on an old Jacobian in this many iterations or more gets a fresh one next
SLOW_NEWTON = 3
#: Newton tolerance as a fraction of the local error allowed: the iteration stops when the error
#: left in the correction, times the error constant of the order, is below this share of the
#: error test's bound (CVODE's ``nlscoef``, 0.1 there; scipy uses an absolute 1e-3 whatever
#: the order).  Measured on the benchmark rows (dimple, touchdown): 0.1 cost 29 % more steps
#: (error-test rejections 4 -> 47); 0.003 needs 20 % fewer iterations than scipy's 1e-3 at
#: equal steps and force.
NEWTON_TOL_FRACTION = 0.003
#: bounds of the step-size change factor.  On the touchdown a growth cap of 2 or 4, a safety factor
#: of 0.8 or 1.0 (0.9 in :meth:`BDF.step`) and step-size changes between order changes move the
#: run along its work-precision curve, fewer steps for a larger force error; the best off it,
#: changes between order changes that grow the step >= 1.5x, saves 2 % of the steps
#: (:data:`.solver.MEASURED_TOUCHDOWN_LEVERS`)
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
#: step-size factor after a Newton convergence failure
FAIL_FACTOR = 0.5
#: an increment larger than this multiple of the previous one means divergence (CVODE's RDIV)
NEWTON_DIVERGENCE = 2.0
#: decay of the estimated contraction rate between iterations (CVODE's CRDOWN)
CRATE_DOWN = 0.3
_EPS = np.finfo(float).eps
#: NDF coefficients (Shampine & Reichelt 1997, table 1)
_KAPPA = np.array([0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0])
_GAMMA = np.hstack((0.0, np.cumsum(1.0 / np.arange(1, MAX_ORDER + 1))))
_ALPHA = (1.0 - _KAPPA) * _GAMMA
_ERROR_CONST = _KAPPA * _GAMMA + 1.0 / np.arange(1, MAX_ORDER + 2)


# --------------------------------------------------------------------- compiled vector work
@njit(cache=True)
def _predict(D, order, alpha, y, psi):
    """``y = sum_{j<=order} D_j`` and ``psi = sum_{1<=j<=order} gamma_j D_j / alpha_order``."""
    n = D.shape[1]
    for i in range(n):
        y[i] = D[0, i]
        psi[i] = 0.0
    g = 0.0
    for j in range(1, order + 1):
        g += 1.0 / j
        w = g / alpha
        for i in range(n):
            y[i] += D[j, i]
            psi[i] += w * D[j, i]


@njit(cache=True)
def _newton_rhs(c, f, psi, d, out):
    """``out = c f - psi - d``: the residual of the corrector equation in increment form."""
    for i in range(f.shape[0]):
        out[i] = c * f[i] - psi[i] - d[i]


@njit(cache=True)
def _newton_update(y, d, dy, scale):
    """``y += dy``, ``d += dy``; returns the rms of ``dy / scale`` (inf if not finite)."""
    s = 0.0
    n = dy.shape[0]
    for i in range(n):
        v = dy[i] / scale[i]
        s += v * v
        y[i] += dy[i]
        d[i] += dy[i]
    s = math.sqrt(s / n)
    return s if s < math.inf else math.inf


@njit(cache=True)
def _wrms(x, scale, const):
    s = 0.0
    n = x.shape[0]
    for i in range(n):
        v = const * x[i] / scale[i]
        s += v * v
    return math.sqrt(s / n)


@njit(cache=True)
def _change_matrix(order, factor, out):
    """scipy's ``compute_R``: the matrix rescaling backward differences by ``factor``."""
    for r in range(order + 1):
        for c in range(order + 1):
            out[r, c] = 1.0 if r == 0 else (0.0 if c == 0 else (r - 1 - factor * c) / r)
    for r in range(1, order + 1):
        for c in range(order + 1):
            out[r, c] *= out[r - 1, c]


@njit(cache=True)
def _change_D(D, order, factor):
    """Rescale the backward differences in place for a step-size change by ``factor``."""
    k = order + 1
    R = np.empty((k, k))
    U = np.empty((k, k))
    _change_matrix(order, factor, R)
    _change_matrix(order, 1.0, U)
    RU = np.zeros((k, k))  # R @ U by loops (k <= 6; numba's matmul compiles BLAS for seconds)
    for a in range(k):
        for b in range(k):
            for m in range(k):
                RU[a, b] += R[a, m] * U[m, b]
    n = D.shape[1]
    old = D[:k].copy()
    for r in range(k):
        for i in range(n):
            s = 0.0
            for j in range(k):
                s += RU[j, r] * old[j, i]
            D[r, i] = s


@njit(cache=True)
def _interpolate(D, order, t, h, s, out):
    """``out = D_0 + sum_j D_j prod_{m<j} (s - (t - m h)) / ((m + 1) h)``, the dense output."""
    n = D.shape[1]
    for i in range(n):
        out[i] = D[0, i]
    p = 1.0
    for j in range(order):
        p *= (s - (t - h * j)) / (h * (1 + j))
        for i in range(n):
            out[i] += D[j + 1, i] * p


@njit(cache=True)
def _accept(D, order, d):
    """Update the differences with the accepted correction ``d``."""
    n = D.shape[1]
    for i in range(n):
        D[order + 2, i] = d[i] - D[order + 1, i]
        D[order + 1, i] = d[i]
    for j in range(order, -1, -1):
        for i in range(n):
            D[j, i] += D[j + 1, i]


class BDF:
    """Integrate ``dy/dt = fun(t, y)`` from ``t0`` towards ``t_bound``.

    Parameters
    ----------
    fun : callable(t, y) -> ndarray
    jac : callable(t, y) -> object with ``factor(c)`` returning an object with ``solve(b)``
        (solves ``(I - c J) x = b``); e.g. :class:`~.discretization.BorderedJacobian`.
    t0, y0, t_bound : float, ndarray, float
    rtol : float
        Relative tolerance.
    atol : float or ndarray
        Absolute tolerance (per unknown).
    magnitude : callable(y) -> ndarray, optional
        The magnitude that ``rtol`` applies to (default ``|y|``); error weights are
        ``atol + rtol * magnitude(y)``.
    first_step, max_step : float
    refresh : callable(J, t, y) -> J, optional
        Cheap partial update of a Jacobian (the bordered part), applied at the predicted state of
        every step that reuses an older Jacobian; the factorisation must then offer
        ``rebordered(J)`` (reusing its banded LU).
    factor : callable(J, c) -> object with ``solve(b)``, optional
        Factorisation of ``I - c J`` (default ``J.factor(c)``), e.g.
        :func:`.linsolve.structured_factor`.
    newton : callable, optional
        ``newton(t, y_predict, psi, c, LU, scale, tol, maxiter, divergence, crate_down)``: the
        whole simplified-Newton iteration of :meth:`_newton` (same test, same constants) in one
        call, returning ``(converged, iterations, y, d)`` -- or ``None``, and the iteration runs
        in Python (e.g. :meth:`.discretization.Discretization.newton_iteration`, compiled).
    compiled : tuple, optional
        The closure's arguments under constant controls (``compiled_step_arguments`` of the
        membrane's or the sheet's closure): every step is then one compiled call,
        :func:`.bdf_kernel.bdf_step` (the same algorithm; ``fun``,
        ``jac``, ``factor``, ``newton`` and ``magnitude`` serve the first right-hand side and
        Jacobian only).  Needs a scalar ``atol`` and no ``refresh``.
    """

    def __init__(
        self,
        fun,
        jac,
        t0,
        y0,
        t_bound,
        *,
        rtol,
        atol,
        magnitude=None,
        first_step,
        max_step=np.inf,
        refresh=None,
        factor=None,
        newton=None,
        compiled=None,
    ):
        self.fun, self.jac, self.refresh, self.newton = fun, jac, refresh, newton
        self.factor = factor if factor is not None else (lambda J, c: J.factor(c))
        self.t = float(t0)
        self.y = np.array(y0, dtype=float)
        self.t_bound = float(t_bound)
        self.rtol, self.atol = float(rtol), atol
        self.magnitude = magnitude if magnitude is not None else np.abs
        self.max_step = float(max_step)
        self.newton_tol = 10.0 * _EPS / self.rtol  # the round-off floor of the increment
        self.nfev = self.njev = self.nlu = self.nrefresh = self.nniter = 0
        self.naccepted = self.nrejected = self.nnewton_fail = 0
        n = self.y.size
        self._rhs, self._psi, self._y_predict = np.empty(n), np.empty(n), np.empty(n)
        f = self._f(self.t, self.y)
        self.h_abs = min(float(first_step), self.t_bound - self.t)
        D = np.zeros((MAX_ORDER + 3, n))
        D[0] = self.y
        D[1] = f * self.h_abs
        self.D = D
        self.order = 1
        self.n_equal_steps = 0
        self.growth_cap = MAX_FACTOR
        self.J = self._jac(self.t, self.y)
        self.current_jac = True
        self.want_jac = False  # evaluate a fresh Jacobian at the next attempt
        self.LU = None
        self.t_old = None
        self._compiled = None
        if compiled is not None and refresh is None and np.ndim(atol) == 0:
            self._compile_state(compiled)

    # ----------------------------------------------------------------- compiled stepping
    def _compile_state(self, compiled):
        """The state arrays of :func:`.bdf_kernel.bdf_step` (its module docstring)."""
        n = self.y.size
        J = self.J
        self._compiled = compiled
        self._ints = np.array([1, 0, 1, 0, 0, self.nfev, self.njev, 0, 0, 0, 0], dtype=np.int64)
        self._flts = np.array(
            [
                self.t,
                self.h_abs,
                MAX_FACTOR,
                self.t_bound,
                self.max_step,
                self.rtol,
                float(self.atol),
                self.newton_tol,
                0.0,
            ]
        )
        step_arrays = getattr(J, "step_arrays", None)  # a closure's own Jacobian (the sheet's)
        if step_arrays is not None:
            self._jac_arrays, self._lu_arrays = step_arrays()
        else:
            self._jac_arrays = (
                np.ascontiguousarray(J.band, dtype=float),
                np.array(J.U, dtype=float),
                np.array(J.V, dtype=float),
            )
            k = J.U.shape[1]
            self._lu_arrays = (
                np.empty((7, n)),
                np.empty(n, dtype=np.int64),
                np.empty(n),
                np.empty((n, k)),
                np.empty((k, k)),
            )
        self._work = tuple(np.empty(n) for _ in range(5))

    def _compiled_step(self):
        from .bdf_kernel import STEP_TOO_SMALL, bdf_step

        ints, flts = self._ints, self._flts
        y_new = np.empty(self.y.size)
        status = bdf_step(ints, flts, self.D, self._compiled, self._jac_arrays, self._lu_arrays, self._work, y_new)
        self.order, self.n_equal_steps = int(ints[0]), int(ints[1])
        self.current_jac, self.want_jac = bool(ints[2]), bool(ints[3])
        self.nfev, self.njev, self.nlu, self.nniter = int(ints[5]), int(ints[6]), int(ints[7]), int(ints[8])
        self.nrejected, self.nnewton_fail = int(ints[9]), int(ints[10])
        self.h_abs, self.growth_cap = float(flts[1]), float(flts[2])
        if status == STEP_TOO_SMALL:
            t = self.t
            return False, f"step size {self.h_abs:.3g} below the spacing of floating-point numbers at t = {t:.6g}"
        self.naccepted += 1
        self.t_old, self.t, self.y = float(flts[8]), float(flts[0]), y_new
        return True, None

    # ----------------------------------------------------------------- helpers
    def _f(self, t, y):
        self.nfev += 1
        return self.fun(t, y)

    def _jac(self, t, y):
        self.njev += 1
        self.current_jac, self.want_jac = True, False
        return self.jac(t, y)

    def _factor(self, c):
        self.nlu += 1
        return self.factor(self.J, c)

    def _scale(self, y):
        return self.atol + self.rtol * self.magnitude(y)

    def _newton(self, t_new, y_predict, c, psi, LU, scale, maxiter):
        """Simplified Newton on ``y - c f(y) = y_predict - psi``; returns (converged, iters, y, d).

        Convergence test of CVODE (Hindmarsh et al., ACM TOMS 31, 363, 2005): with the
        contraction rate ``crate`` estimated from successive increments (1 before the second
        increment: CVODE keeps it from the previous solve, which measured worse here -- a single
        iteration was then often accepted and the error test rejected the step), the iterate is
        converged when ``|dy| min(1, crate) <= NEWTON_TOL_FRACTION / error_const[order]`` and has
        diverged when an increment more than doubles.
        Unlike a test that extrapolates ``rate^k / (1 - rate)``, it accepts an increment that has
        reached the round-off floor of the residual, where the measured rate is noise.
        """
        tol = max(self.newton_tol, NEWTON_TOL_FRACTION / _ERROR_CONST[self.order])
        if self.newton is not None:
            got = self.newton(t_new, y_predict, psi, c, LU, scale, tol, maxiter, NEWTON_DIVERGENCE, CRATE_DOWN)
            if got is not None:
                self.nniter += got[1]
                self.nfev += got[1]
                return got
        d = np.zeros_like(y_predict)
        y = y_predict.copy()
        r = self._rhs
        dy_norm_old = None
        crate = 1.0
        for k in range(maxiter):
            self.nniter += 1
            f = self._f(t_new, y)
            _newton_rhs(c, f, psi, d, r)
            dy = LU.solve(r)
            dy_norm = _newton_update(y, d, dy, scale)
            if not dy_norm < math.inf:  # a non-finite residual or solve
                return False, k + 1, y, d
            if dy_norm_old is not None:
                if dy_norm > NEWTON_DIVERGENCE * dy_norm_old:
                    return False, k + 1, y, d
                crate = max(CRATE_DOWN * crate, dy_norm / dy_norm_old)
            if dy_norm * min(1.0, crate) <= tol:
                return True, k + 1, y, d
            dy_norm_old = dy_norm
        return False, maxiter, y, d

    # ----------------------------------------------------------------- stepping
    def _attempt(self, t_new, h, order, LU):
        """Predict and correct one step of size ``h``; returns ``(LU, y_new, d, n_iter)``,
        ``y_new`` None when the Newton iteration failed on a fresh Jacobian."""
        D = self.D
        y_predict, psi = self._y_predict, self._psi
        _predict(D, order, _ALPHA[order], y_predict, psi)
        scale = self.scale = self._scale(y_predict)
        c = h / _ALPHA[order]
        if self.want_jac:
            self.J, LU = self._jac(t_new, y_predict), None
        elif self.refresh is not None and not self.current_jac:
            self.J = self.refresh(self.J, t_new, y_predict)
            self.nrefresh += 1
            if LU is not None:
                try:
                    LU = LU.rebordered(self.J)
                except np.linalg.LinAlgError:
                    LU = None
        while True:
            if LU is None:
                try:
                    LU = self._factor(c)
                except np.linalg.LinAlgError:
                    return None, None, None, 0
            maxiter = NEWTON_MAXITER if self.current_jac else NEWTON_MAXITER_STALE
            converged, n_iter, y_new, d = self._newton(t_new, y_predict, c, psi, LU, scale, maxiter)
            if converged:
                return LU, y_new, d, n_iter
            if self.current_jac:
                return None, None, None, n_iter
            self.J, LU = self._jac(t_new, y_predict), None

    def step(self):
        """Advance by one accepted step; returns ``(True, None)`` or ``(False, message)``."""
        if self._compiled is not None:
            return self._compiled_step()
        t, D = self.t, self.D
        min_step = 10.0 * abs(math.nextafter(t, math.inf) - t)
        h_abs = self.h_abs
        if h_abs > self.max_step:
            _change_D(D, self.order, self.max_step / h_abs)
            h_abs, self.n_equal_steps, self.LU = self.max_step, 0, None
        elif h_abs < min_step:
            _change_D(D, self.order, min_step / h_abs)
            h_abs, self.n_equal_steps, self.LU = min_step, 0, None
        order = self.order
        LU = self.LU
        newton_failed = False
        while True:
            if h_abs < min_step:
                return False, f"step size {h_abs:.3g} below the spacing of floating-point numbers at t = {t:.6g}"
            t_new = t + h_abs
            if t_new >= self.t_bound:
                t_new = self.t_bound
                _change_D(D, order, (t_new - t) / h_abs)
                self.n_equal_steps, LU = 0, None
            h = t_new - t
            h_abs = h
            LU, y_new, d, n_iter = self._attempt(t_new, h, order, LU)
            if y_new is None:
                # the Jacobian of this attempt belongs to the predicted state of a step that was
                # too long: the retry gets a fresh one at its own predicted state
                self.nnewton_fail += 1
                newton_failed = True
                self.current_jac, self.want_jac = False, True
                _change_D(D, order, FAIL_FACTOR)
                h_abs *= FAIL_FACTOR
                self.n_equal_steps, LU = 0, None
                continue
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            scale = self.scale  # the weights of the prediction (CVODE: of the step's start)
            error_norm = _wrms(d, scale, _ERROR_CONST[order])
            if error_norm > 1.0:
                self.nrejected += 1
                factor = max(MIN_FACTOR, safety * error_norm ** (-1.0 / (order + 1)))
                _change_D(D, order, factor)
                h_abs *= factor
                self.n_equal_steps, LU = 0, None
                continue
            break
        self.naccepted += 1
        self.n_equal_steps += 1
        self.t_old, self.t, self.y = t, t_new, y_new
        self.h_abs, self.LU = h_abs, LU
        if not self.current_jac and n_iter >= SLOW_NEWTON:
            self.want_jac = True
        self.current_jac = False
        _accept(D, order, d)
        if newton_failed:
            # CVODE's rule: no growth right after a convergence failure (the failed step size is
            # where Newton stopped converging; growing again at once fails again)
            self.growth_cap = 1.0
        if self.n_equal_steps < order + 1:
            return True, None
        self._change_order(order, error_norm, scale, safety)
        return True, None

    def _change_order(self, order, error_norm, scale, safety):
        """Order and step size for the next step from the error estimates of orders q-1, q, q+1."""
        D = self.D
        error_m = _wrms(D[order], scale, _ERROR_CONST[order - 1]) if order > 1 else math.inf
        error_p = _wrms(D[order + 2], scale, _ERROR_CONST[order + 1]) if order < MAX_ORDER else math.inf
        best, new_order = -1.0, order
        for k, err in ((order - 1, error_m), (order, error_norm), (order + 1, error_p)):
            fac = math.inf if err == 0.0 else err ** (-1.0 / (k + 1))
            if fac > best:
                best, new_order = fac, k
        self.order = new_order
        factor = min(self.growth_cap, safety * best)
        self.growth_cap = MAX_FACTOR
        _change_D(D, self.order, factor)
        self.h_abs *= factor
        self.n_equal_steps, self.LU = 0, None

    def dense_output(self):
        """Interpolant ``y(t)`` on the last step ``[t_old, t]`` (backward-difference polynomial)."""
        order, h, t = self.order, self.h_abs, self.t
        D = self.D[: order + 1].copy()

        def interp(s):
            out = np.empty(D.shape[1])
            _interpolate(D, order, t, h, float(s), out)
            return out

        return interp


# a damaged cache entry is recompiled, and an entry compiled from other kernel source is stale
from .._numba_cache import recover_damaged_entries  # noqa: E402

recover_damaged_entries(globals())
