"""The membrane's structured Jacobian by forward-mode (tangent) differentiation, real arithmetic.

:func:`.kernels.jacobian_columns` differentiates the compiled right-hand side by complex step:
seven complex evaluations of the whole scheme (five colours of the band, the ``S`` column at
frozen ``Sdot``, the ``Sdot`` column), exact to round-off.  Complex division and powers make
that ~100 us on 320 cells, a third of a dimple run once the Newton loop is compiled.  Here the
same seven directional derivatives are propagated by hand through the same arithmetic
(:func:`.kernels.cell_rates_kernel`: pressure, film pressure, fluxes in the moving frame, the
kinematic meniscus rate) in real numbers, a value and a tangent per quantity; the tests check
the Jacobian against the complex-step one to round-off.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["rates_tangent", "meniscus_tangent", "tangent_columns", "unpack_arguments"]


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
def _pressure_tangent(d, td, S, tS, slope, tslope, href, g, gamma, grad, inv_a, a_eps, b_eps, film, P, tP):
    """Cell pressures ``P`` (curvature and film) and their tangents ``tP``."""
    n = d.shape[0]
    prev = tprev = 0.0
    for i in range(n - 1):
        gr = grad[i] * (d[i + 1] - d[i])
        tgr = grad[i] * (td[i + 1] - td[i])
        P[i] = (gr - prev) * inv_a[i]
        tP[i] = (tgr - tprev) * inv_a[i]
        prev, tprev = gr, tgr
    P[n - 1] = (slope - prev) * inv_a[n - 1]
    tP[n - 1] = (tslope - tprev) * inv_a[n - 1]
    k = g / (gamma * S)
    tk = -k * tS / S
    for i in range(n):
        tP[i] = tP[i] * k + P[i] * tk
        P[i] *= k
    if film > 0.0:
        for i in range(n):
            hh = href - g * d[i]
            x = film / hh
            tx = x * g * td[i] / hh
            x3 = x * x * x
            P[i] -= x3 * (a_eps * (x3 * x3) - b_eps)
            tP[i] -= 3.0 * x * x * (3.0 * a_eps * (x3 * x3) - b_eps) * tx


@njit(cache=True, error_model="numpy")
def rates_tangent(d, td, S, tS, d_m, td_m, slope, tslope, frame, tframe, res, P, tP, out, tout):
    """Rates at the frozen frame speed ``frame`` (``Sdot``) into ``out`` and their tangent into
    ``tout``; returns the tangent of the kinematic ``Sdot``.  ``res = (par, geom)`` as in
    :func:`.newton_kernel.membrane_rates` (the meniscus mode unused)."""
    _, _, href, hrate, g, gamma, areas, grad, inv_a, w, fi, flux_q, last_gap, a_eps, b_eps, film = unpack_arguments(*res)
    n = d.shape[0]
    _pressure_tangent(d, td, S, tS, slope, tslope, href, g, gamma, grad, inv_a, a_eps, b_eps, film, P, tP)
    h_m = href - g * d_m
    th_m = -g * td_m
    pl, tpl = P[n - 1], tP[n - 1]
    tsdot = (4.0 * th_m + 4.0 * h_m * th_m * pl + 2.0 * h_m * h_m * tpl) / last_gap
    prevq = tprevq = 0.0
    for i in range(n - 1):
        df = d[i] + w[i] * (d[i + 1] - d[i])
        tdf = td[i] + w[i] * (td[i + 1] - td[i])
        hf = href - g * df
        thf = -g * tdf
        a1 = -0.5 * fi[i] * fi[i]
        dp, tdp = P[i + 1] - P[i], tP[i + 1] - tP[i]
        q = a1 * frame * df + hf * hf * hf * dp * flux_q[i]
        tq = a1 * (tframe * df + frame * tdf) + (3.0 * hf * hf * thf * dp + hf * hf * hf * tdp) * flux_q[i]
        out[i] = -(q - prevq) * inv_a[i]
        tout[i] = -(tq - tprevq) * inv_a[i]
        prevq, tprevq = q, tq
    out[n - 1] = -((-0.5 * frame * href / g) - prevq) * inv_a[n - 1]
    tout[n - 1] = -((-0.5 * tframe * href / g) - tprevq) * inv_a[n - 1]
    for i in range(n):
        rate = (out[i] + S * (hrate / g) - frame * d[i]) / S
        tnum = tout[i] + tS * (hrate / g) - tframe * d[i] - frame * td[i]
        out[i] = rate
        tout[i] = (tnum - rate * tS) / S
    return tsdot


@njit(cache=True, error_model="numpy")
def tangent_columns(y, S0, sdot0, ncolours, res, band, D, dK):
    """The columns of :func:`.kernels.jacobian_columns` (same layout of ``band``, ``D``, ``dK``)
    by :func:`rates_tangent`: column ``k < ncolours`` is the direction of every ``d_j`` with
    ``j % ncolours == k``, then ``S``, then the frozen ``Sdot``."""
    par = res[0]
    mode, load_slope, last_gap = int(par[0]), par[1], par[6]
    n = y.shape[0]
    td = np.empty(n)
    P, tP, out, tout = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    for k in range(ncolours + 2):
        for i in range(n):
            td[i] = 1.0 if (k < ncolours and i % ncolours == k) else 0.0
        tS = 1.0 if k == ncolours else 0.0
        tframe = 1.0 if k == ncolours + 1 else 0.0
        d_m, td_m, slope, tslope = meniscus_tangent(mode, load_slope, y[n - 1], td[n - 1], S0, tS, last_gap)
        dK[k] = rates_tangent(y, td, S0, tS, d_m, td_m, slope, tslope, sdot0, tframe, res, P, tP, out, tout)
        for i in range(n):
            D[i, k] = tout[i]
    half = band.shape[0] // 2
    for o in range(-half, half + 1):
        for i in range(n):
            j = i + o
            band[half + o, i] = D[i, j % ncolours] if 0 <= j < n else 0.0
