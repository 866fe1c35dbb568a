"""The membrane's structured Jacobian by forward-mode (tangent) differentiation, real arithmetic.

:func:`.kernels.jacobian_columns` differentiates the compiled right-hand side by complex step:
seven complex evaluations of the whole scheme (five colours of the band, the ``S`` column at
frozen ``Sdot``, the ``Sdot`` column), exact to round-off.  Complex division and powers make
that the dearest call of the membrane's step once the Newton loop is compiled.  Here the scheme
(:func:`.kernels.cell_rates_kernel`: pressure, film pressure, fluxes in the moving frame, the
kinematic meniscus rate) is linearised once at the state in real arithmetic -- the film
pressure's derivative, the flux coefficients of ``t H_f`` and ``t (P_{i+1} - P_i)`` -- and the
seven directions are pushed through that linear map, each a cheap pass without divisions or
powers.  Measured on 320 cells, in one process: 0.4-0.5 of the complex-step kernel's time
(that was ~25 us, quiet).  The tests check the Jacobian against the complex-step one to
round-off of each array's largest entry.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["meniscus_tangent", "tangent_columns", "unpack_arguments"]


@njit(cache=True)
def unpack_arguments(par, geom):
    """The compiled membrane's arguments from their two arrays (two arguments dispatch in ~1 us,
    sixteen in ~4): ``par = [mode, load_slope, H_ref, dH_ref/dt, Gamma_ref, Gamma, last_gap,
    a_eps, b_eps, eps]`` and the mesh rows ``geom = [areas, grad, 1/areas, face weights,
    faces, flux factors]`` (the face rows padded to ``n``).  Returns ``(mode, load_slope, href,
    hrate, g, gamma, areas, grad, inv_a, w, fi, flux_q, last_gap, a_eps, b_eps, film)``."""
    return (
        int(par[0]), par[1], par[2], par[3], par[4], par[5], geom[0], geom[1], geom[2], geom[3], geom[4], geom[5],
        par[6], par[7], par[8], par[9],
    )  # fmt: skip


@njit(cache=True, error_model="numpy")
def meniscus_tangent(mode, load_slope, d_last, t_last, S, tS, last_gap):
    """``(d_M, t d_M, slope, t slope)`` of the closure's meniscus condition (mode 0: gap control,
    ``d_xi(1) = d_M / log R_M``; 1: the given slope of force control) and their tangents."""
    if mode == 0:
        L = 0.5 * np.log(S)
        tL = 0.5 * tS / S
        den = L - last_gap
        d_m = L * d_last / den
        td_m = (tL * d_last + L * t_last) / den - d_m * tL / den
        return d_m, td_m, d_m / L, td_m / L - d_m * tL / (L * L)
    return d_last + last_gap * load_slope, t_last, load_slope, 0.0


@njit(cache=True, error_model="numpy")
def _linearise_pressure(d, S, slope, href, g, gamma, grad, inv_a, a_eps, b_eps, film, P, Pc, fp):
    """Cell pressures ``P`` (curvature and film), the curvature part before its factor
    ``Gamma_ref / (Gamma S)`` (``Pc``) and the film pressure's derivative ``fp = dPi/dd_i``."""
    n = d.shape[0]
    prev = 0.0
    for i in range(n - 1):
        gr = grad[i] * (d[i + 1] - d[i])
        Pc[i] = (gr - prev) * inv_a[i]
        prev = gr
    Pc[n - 1] = (slope - prev) * inv_a[n - 1]
    k = g / (gamma * S)
    for i in range(n):
        P[i] = Pc[i] * k
        fp[i] = 0.0
    if film > 0.0:
        for i in range(n):
            hh = href - g * d[i]
            x = film / hh
            x3 = x * x * x
            P[i] -= x3 * (a_eps * (x3 * x3) - b_eps)
            fp[i] = 3.0 * x * x * (3.0 * a_eps * (x3 * x3) - b_eps) * (x * g / hh)


@njit(cache=True, error_model="numpy")
def _linearise_fluxes(d, P, frame, href, g, w, fi, flux_q, df, cdf, c3):
    """Face deflections ``df`` and the coefficients of the flux's tangent: ``cdf`` of ``t df``
    (through ``H_f^3``) and ``c3`` of ``t (P_{i+1} - P_i)``."""
    for i in range(d.shape[0] - 1):
        df[i] = d[i] + w[i] * (d[i + 1] - d[i])
        hf = href - g * df[i]
        c3[i] = hf * hf * hf * flux_q[i]
        cdf[i] = -3.0 * g * hf * hf * (P[i + 1] - P[i]) * flux_q[i]


@njit(cache=True, error_model="numpy")
def _tangent(d, td, tS, td_m, tslope, tframe, frame, S, k, rate, lin, res, tP, tout):
    """The tangent ``tout`` of the rates at frozen frame speed ``frame`` along ``(td, tS, td_m,
    tslope, tframe)`` from the linearisation ``lin``; returns the tangent of the kinematic ``Sdot``."""
    _, _, href, hrate, g, gamma, areas, grad, inv_a, w, fi, flux_q, last_gap, a_eps, b_eps, film = unpack_arguments(
        *res
    )
    Pc, fp, df, cdf, c3, sdot_coef = lin
    n = d.shape[0]
    tk = -k * tS / S
    tprev = 0.0
    for i in range(n - 1):
        tgr = grad[i] * (td[i + 1] - td[i])
        tP[i] = (tgr - tprev) * inv_a[i] * k + Pc[i] * tk - fp[i] * td[i]
        tprev = tgr
    tP[n - 1] = (tslope - tprev) * inv_a[n - 1] * k + Pc[n - 1] * tk - fp[n - 1] * td[n - 1]
    tsdot = (sdot_coef[0] * (-g * td_m) + sdot_coef[1] * tP[n - 1]) / last_gap
    tprevq = 0.0
    for i in range(n - 1):
        a1 = -0.5 * fi[i] * fi[i]
        tdf = td[i] + w[i] * (td[i + 1] - td[i])
        tq = a1 * (tframe * df[i] + frame * tdf) + cdf[i] * tdf + c3[i] * (tP[i + 1] - tP[i])
        tout[i] = -(tq - tprevq) * inv_a[i]
        tprevq = tq
    tout[n - 1] = -((-0.5 * tframe * href / g) - tprevq) * inv_a[n - 1]
    for i in range(n):
        tout[i] = (tout[i] + tS * (hrate / g) - tframe * d[i] - frame * td[i] - rate[i] * tS) / S
    return tsdot


@njit(cache=True, error_model="numpy")
def tangent_columns(y, S0, sdot0, rate, ncolours, res, band, D, dK):
    """The columns of :func:`.kernels.jacobian_columns` (same layout of ``band``, ``D``, ``dK``)
    as tangents of the scheme linearised once at ``y`` (``rate``: its right-hand side): column
    ``k < ncolours`` is the direction of every ``d_j`` with ``j % ncolours == k``, then ``S``,
    then the frozen ``Sdot``."""
    mode, load_slope, href, hrate, g, gamma, areas, grad, inv_a, w, fi, flux_q, last_gap, a_eps, b_eps, film = (
        unpack_arguments(*res)
    )
    n = y.shape[0]
    P, Pc, fp, tP, td, tout = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    df, cdf, c3 = np.zeros(n), np.zeros(n), np.zeros(n)
    d_m, _, slope, _ = meniscus_tangent(mode, load_slope, y[n - 1], 0.0, S0, 0.0, last_gap)
    _linearise_pressure(y, S0, slope, href, g, gamma, grad, inv_a, a_eps, b_eps, film, P, Pc, fp)
    _linearise_fluxes(y, P, sdot0, href, g, w, fi, flux_q, df, cdf, c3)
    h_m = href - g * d_m
    sdot_coef = np.array([4.0 + 4.0 * h_m * P[n - 1], 2.0 * h_m * h_m])
    lin = (Pc, fp, df, cdf, c3, sdot_coef)
    k_s = g / (gamma * S0)
    for k in range(ncolours + 2):
        for i in range(n):
            td[i] = 1.0 if (k < ncolours and i % ncolours == k) else 0.0
        tS = 1.0 if k == ncolours else 0.0
        tframe = 1.0 if k == ncolours + 1 else 0.0
        _, td_m, _, tslope = meniscus_tangent(mode, load_slope, y[n - 1], td[n - 1], S0, tS, last_gap)
        dK[k] = _tangent(y, td, tS, td_m, tslope, tframe, sdot0, S0, k_s, rate, lin, res, tP, tout)
        for i in range(n):
            D[i, k] = tout[i]
    half = band.shape[0] // 2
    for o in range(-half, half + 1):
        for i in range(n):
            j = i + o
            band[half + o, i] = D[i, j % ncolours] if 0 <= j < n else 0.0


# a damaged cache entry is recompiled, and an entry compiled from other kernel source is stale
from .._numba_cache import recover_damaged_entries  # noqa: E402

recover_damaged_entries(globals())
