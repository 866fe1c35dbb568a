"""The membrane's integrator step in compiled calls: residual, Jacobian and simplified Newton.

On the 320 cells of the default mesh a right-hand side is ~3 us of arithmetic and a bordered
solve ~3 us, but the Python around them (the closure's hooks, the controls, the argument
tuples, the counters) cost ~30 us per Newton iteration, most of a step's time.  Here the whole
simplified-Newton iteration of :meth:`.bdf.BDF._newton` -- residual, ``c f - psi - d``, the
bordered solve of :mod:`.linsolve`, update, CVODE's convergence test -- is one compiled call
(:func:`newton_iterate`), and so are the right-hand side with its meniscus condition
(:func:`membrane_rates`) and the structured complex-step Jacobian (:func:`membrane_jacobian`).

The arithmetic is that of :class:`~.discretization.Discretization` (the volume constraint for
``S``, the closure's ghost-node meniscus condition, :func:`.kernels.cell_rates_kernel`); the
meniscus condition is selected by ``mode``: 0 gap control (``d_xi(1) = d_M / log R_M``), 1 force
control (a given slope ``load_slope``, :mod:`.force_control`).  The tests check every function
against the Python reference it replaces.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types
from numba.extending import overload

from .kernels import cell_rates_kernel, jacobian_columns
from .linsolve import _solve
from .tangent_kernel import tangent_columns, unpack_arguments

#: options of the overloads' compiled versions.  Not disk-cached: they are compiled into the cached
#: kernels that call them (``bdf_kernel.bdf_step``), so entries of their own saved nothing (a cold
#: compile of the dynamics 47.3 s of CPU without, 47.7 s with) and escaped the damaged-file and
#: stale-source checks of :mod:`elastocap._numba_cache`
_OVERLOAD = {"error_model": "numpy"}

__all__ = [
    "membrane_rates",
    "newton_iterate",
    "membrane_jacobian",
    "membrane_jacobian_at_frame",
    "membrane_jacobian_complex",
    "error_magnitude_kernel",
    "gaps_and_area",
    "state_summary",
]

#: gap control and force control (the ``mode`` argument)
GAP, LOAD = 0, 1


@njit(cache=True, error_model="numpy")
def _area(d, href, g, areas):
    """``S = 1 / (pi (H_ref - 2 Gamma_ref sum(A_i d_i)))``, the volume constraint."""
    s = 0.0
    for i in range(d.shape[0]):
        s += areas[i] * d[i]
    return 1.0 / (np.pi * (href - 2.0 * g * s))


@njit(cache=True, error_model="numpy")
def _meniscus(mode, load_slope, d_last, R, last_gap):
    """``(d_M, d_xi(1))`` of the closure (``Discretization.meniscus_condition``); real or complex."""
    if mode == GAP:
        L = np.log(R)
        d_m = L * d_last / (L - last_gap)
        return d_m, d_m / L
    slope = load_slope + 0.0 * R
    return d_last + last_gap * slope, slope


@njit(cache=True, error_model="numpy")
def membrane_rates(d, par, geom, out):
    """Rates ``dd/dt`` of a real state into ``out``; returns ``(S, dS/dt)``.  ``par``, ``geom``:
    the closure's numbers and mesh rows (:func:`.tangent_kernel.unpack_arguments`)."""
    mode, load_slope, href, hrate, g, gamma, areas, grad, inv_a, w, fi, flux_q, last_gap, a_eps, b_eps, film = (
        unpack_arguments(par, geom)
    )
    S = _area(d, href, g, areas)
    d_m, slope = _meniscus(mode, load_slope, d[d.shape[0] - 1], np.sqrt(S), last_gap)
    sdot = cell_rates_kernel(
        d, S, d_m, slope, np.nan, href, hrate, g, gamma, grad, inv_a, w, fi, flux_q, last_gap, a_eps, b_eps, film, out
    )
    return S, sdot


@njit(cache=True, error_model="numpy")
def _update(y, d, dy, scale):
    """``y += dy``, ``d += dy``; the rms of ``dy / scale`` (inf if not finite)."""
    s = 0.0
    n = dy.shape[0]
    for i in range(n):
        v = dy[i] / scale[i]
        s += v * v
        y[i] += dy[i]
        d[i] += dy[i]
    s = math.sqrt(s / n)
    return s if s < math.inf else math.inf


def _rates_into(y, problem, f):
    """The closure's right-hand side at ``y`` into ``f`` (:func:`newton_iterate`'s residual)."""


def _solve_into(lu, b, x):
    """``x = (I - c J)^-1 b`` with the factor arrays ``lu`` (:func:`newton_iterate`'s solve)."""


@overload(_rates_into, jit_options=_OVERLOAD)
def _rates_into_impl(y, problem, f):
    if isinstance(problem, types.BaseTuple) and len(problem) == 3:  # the sheet's (par, geom, dry)
        from .bending_step import sheet_rates

        def sheet(y, problem, f):
            sheet_rates(y, problem, f)

        return sheet

    def membrane(y, problem, f):
        membrane_rates(y, problem[0], problem[1], f)

    return membrane


@overload(_solve_into, jit_options=_OVERLOAD)
def _solve_into_impl(lu, b, x):
    if len(lu) == 6:  # the sheet's factor (:func:`.bending_step.sheet_factor`)
        from .bending_step import sheet_solve

        return lambda lu, b, x: sheet_solve(lu, b, x)

    def membrane(lu, b, x):
        ab, kl, ku, piv, dinv, Z, K, V = lu
        _solve(ab, kl, ku, piv, dinv, Z, K, V, b, x)

    return membrane


@njit(cache=True, error_model="numpy")
def newton_iterate(y_predict, psi, c, scale, tol, maxiter, divergence, crate_down, lu, res, y, d):
    """Simplified Newton on ``y - c f(y) = y_predict - psi`` into ``y`` and ``d = y - y_predict``.

    The membrane's ``lu = (ab, kl, ku, piv, dinv, Z, K, V)`` is a :class:`~.linsolve.StructuredFactor`'s
    arrays and ``res = (par, geom)`` the arguments of :func:`membrane_rates`; the sheet's are the factor
    of :func:`.bending_step.sheet_factor` and its ``(par, geom, dry)`` (``bending_step.sheet_newton`` is
    this function), chosen at compile time by their types.  The convergence test is that of
    :meth:`.bdf.BDF._newton` (CVODE's, with ``divergence`` and ``crate_down``).  Returns
    ``(converged, iterations)``.
    """
    n = y.shape[0]
    f, r, dy = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        y[i] = y_predict[i]
        d[i] = 0.0
    dy_norm_old = -1.0
    crate = 1.0
    for k in range(maxiter):
        _rates_into(y, res, f)
        for i in range(n):
            r[i] = c * f[i] - psi[i] - d[i]
        _solve_into(lu, r, dy)
        dy_norm = _update(y, d, dy, scale)
        if not dy_norm < math.inf:  # a non-finite residual or solve
            return False, k + 1
        if dy_norm_old >= 0.0:
            if dy_norm > divergence * dy_norm_old:
                return False, k + 1
            crate = max(crate_down * crate, dy_norm / dy_norm_old)
        if dy_norm * min(1.0, crate) <= tol:
            return True, k + 1
        dy_norm_old = dy_norm
    return False, maxiter


@njit(cache=True, error_model="numpy")
def _complex_columns(y, S0, sdot0, eps, ncolours, res, band, D, dK):
    """The columns of :func:`membrane_jacobian` by complex steps (:func:`.kernels.jacobian_columns`)."""
    mode, load_slope, href, hrate, g, gamma, areas, grad, inv_a, w, fi, flux_q, last_gap, a_eps, b_eps, film = (
        unpack_arguments(*res)
    )
    n, ncol = y.shape[0], ncolours + 2
    d_m = np.empty(ncol, dtype=np.complex128)
    slope = np.empty(ncol, dtype=np.complex128)
    for k in range(ncol):
        last = complex(y[n - 1])
        if k == (n - 1) % ncolours:
            last += 1j * eps
        Sb = complex(S0)
        if k == ncolours:
            Sb += 1j * eps
        d_m[k], slope[k] = _meniscus(mode, load_slope, last, np.sqrt(Sb), last_gap)
    jacobian_columns(
        y, S0, d_m, slope, sdot0, eps, ncolours, href, hrate, g, gamma, grad, inv_a, w, fi, flux_q, last_gap,
        a_eps, b_eps, film, band, D, dK,
    )  # fmt: skip


@njit(cache=True, error_model="numpy")
def membrane_jacobian(y, eps, ncolours, res, band, U, V):
    """``J = band + U V^T`` at ``y`` (``Discretization.jacobian``): ``ncolours`` colours for the
    band, the ``S`` and the ``Sdot`` columns at frozen ``S``, ``Sdot``, and the rank-two border
    ``U = [dG/dS, dG/dSdot]``, ``V = [dS/dd, dSdot/dd + (dSdot/dS) dS/dd]``; the columns are
    tangents in real arithmetic (:func:`.tangent_kernel.tangent_columns`; ``eps`` unused)."""
    membrane_jacobian_at_frame(y, np.nan, eps, ncolours, res, band, U, V)


@njit(cache=True, error_model="numpy")
def membrane_jacobian_at_frame(y, frame, eps, ncolours, res, band, U, V):
    """:func:`membrane_jacobian` with the band and the ``S`` column taken at the frame speed
    ``frame`` instead of the kinematic ``Sdot`` of ``y`` (NaN: that one, the exact Jacobian).

    ``G(d, S, Sdot)``, the rates at a given frame speed, is linear in ``Sdot``; the Jacobian is
    ``G_d + G_S (dS/dd)^T + G_Sdot (dSdot/dd)^T``, and only ``G_d`` and ``G_S`` depend on the
    ``Sdot`` they are taken at.  The integrator evaluates its Jacobian at the predicted state,
    whose kinematic ``Sdot`` can be far off that of the step's solution (at a sealed meniscus it
    is the curvature of cells ``~eps/90`` wide, and a predictor error of 1e-4 in their gaps
    turned ``Sdot = 2e-5`` into ``-2.8``): the band then carries a moving-frame advection that
    the solution does not have, and the simplified Newton iteration diverges
    (:data:`.solver.FRAME_FROM_STEP_START`)."""
    n, ncol = y.shape[0], ncolours + 2
    rate = np.empty(n)
    S0, sdot0 = membrane_rates(y, *res, rate)
    if frame == frame:  # not NaN: the rates at that frame speed
        _rates_at_frame(y, S0, frame, res, rate)
        sdot0 = frame
    D, dK = np.empty((n, ncol)), np.empty(ncol)
    tangent_columns(y, S0, sdot0, rate, ncolours, res, band, D, dK)
    _border_columns(S0, D, dK, ncolours, res, U, V)


@njit(cache=True, error_model="numpy")
def _rates_at_frame(d, S, frame, res, out):
    """Rates of a real state with meniscus area ``S`` in a frame moving at ``frame`` (not the
    kinematic ``Sdot``) into ``out``."""
    mode, load_slope, href, hrate, g, gamma, areas, grad, inv_a, w, fi, flux_q, last_gap, a_eps, b_eps, film = (
        unpack_arguments(*res)
    )
    d_m, slope = _meniscus(mode, load_slope, d[d.shape[0] - 1], np.sqrt(S), last_gap)
    cell_rates_kernel(
        d, S, d_m, slope, frame, href, hrate, g, gamma, grad, inv_a, w, fi, flux_q, last_gap, a_eps, b_eps, film, out
    )


@njit(cache=True, error_model="numpy")
def membrane_jacobian_complex(y, eps, ncolours, res, band, U, V):
    """:func:`membrane_jacobian` with complex-step columns of size ``eps`` (the reference of the
    tests; a separate function, so that the complex kernels compile only when asked for)."""
    n, ncol = y.shape[0], ncolours + 2
    rate = np.empty(n)
    S0, sdot0 = membrane_rates(y, *res, rate)
    D, dK = np.empty((n, ncol)), np.empty(ncol)
    _complex_columns(y, S0, sdot0, eps, ncolours, res, band, D, dK)
    _border_columns(S0, D, dK, ncolours, res, U, V)


@njit(cache=True, error_model="numpy")
def _border_columns(S0, D, dK, ncolours, res, U, V):
    """The rank-two border from the ``S`` and ``Sdot`` columns and the gradient ``dK``."""
    par, geom = res
    g, areas = par[4], geom[0]
    n, ncol = D.shape
    dS = 2.0 * np.pi * g * S0 * S0
    for i in range(n):
        wi = dS * areas[i]
        U[i, 0] = D[i, ncolours]
        U[i, 1] = D[i, ncol - 1]
        V[i, 0] = wi
        V[i, 1] = dK[ncolours] * wi
    V[n - 2, 1] += dK[(n - 2) % ncolours]
    V[n - 1, 1] += dK[(n - 1) % ncolours]


@njit(cache=True, error_model="numpy")
def error_magnitude_kernel(d, href, g, out):
    """``out_i = min(max_j |d_j|, |H_ref - g d_i| / g)`` (``Discretization.error_magnitude``)."""
    big = 0.0
    for i in range(d.shape[0]):
        a = abs(d[i])
        if a > big or a != a:  # a NaN stays (as np.max propagates it)
            big = a
    for i in range(d.shape[0]):
        h = abs(href - g * d[i]) / g
        out[i] = h if h < big or h != h else big


@njit(cache=True, error_model="numpy")
def gaps_and_area(d, href, g, areas, H):
    """Gaps ``H = H_ref - g d`` into ``H``; returns ``(min H, S)`` (NaN if any is not finite), the
    admissibility test of an accepted step (:mod:`.solver`) in one pass."""
    h_min = np.inf
    s = 0.0
    for i in range(d.shape[0]):
        h = href - g * d[i]
        H[i] = h
        if h < h_min or h != h:
            h_min = h if h_min == h_min else h_min
        s += areas[i] * d[i]
    return h_min, 1.0 / (np.pi * (href - 2.0 * g * s))


@njit(cache=True, error_model="numpy")
def state_summary(d, S, par, geom):
    """``(d_M, min H, H_0, sum A_i (P_i + Pi(H_i)))`` of a state with meniscus area ``S``: the
    numbers of ``Discretization.diagnostics`` in one pass (the curvature pressure summed cell by
    cell, so that its identity with the meniscus slope stays a check of the scheme)."""
    mode, load_slope, href, hrate, g, gamma, areas, grad, inv_a, w, fi, flux_q, last_gap, a_eps, b_eps, film = (
        unpack_arguments(par, geom)
    )
    n = d.shape[0]
    d_m, slope = _meniscus(mode, load_slope, d[n - 1], np.sqrt(S), last_gap)
    k = g / (gamma * S)
    h_min = href - g * d_m
    curv = prev = 0.0
    for i in range(n):
        h = href - g * d[i]
        if h < h_min or h != h:
            h_min = h if h_min == h_min else h_min
        flux = grad[i] * (d[i + 1] - d[i]) if i < n - 1 else slope
        curv += areas[i] * ((flux - prev) * inv_a[i] * k)
        prev = flux
    return d_m, h_min, href - g * d[0], curv


# a damaged cache entry is recompiled, and an entry compiled from other kernel source is stale
from .._numba_cache import recover_damaged_entries  # noqa: E402

recover_damaged_entries(globals())
