"""Compiled kernels of the bending scheme (:mod:`.bending`): the sixth-order right-hand side.

The arithmetic of :meth:`.bending.BendingDiscretization.fields` + ``meniscus_rate`` +
``cell_rates`` in one pass, as :mod:`.kernels` does for the membrane (whose kernels are left
as they are).  The meniscus data -- the ghost value ``d_M`` and the boundary fluxes ``d_xi(1)``
and ``kappa_xi(1)`` from the dry annulus (:mod:`.sheet`) -- are computed by the closure in Python
and passed in.  Generic in the scalar type (complex arrays compile a complex version, which the
complex-step Jacobian uses).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..statics.bending.kernel_forms import i0e, i1e, k0e, k1e
from .kernels import rates_from_pressure, subtract_film_pressure

__all__ = [
    "bending_rates_kernel",
    "bending_columns",
    "band_from_columns",
    "arrow_lu",
    "arrow_solve",
    "gap_boundary",
    "load_boundary",
    "load_clamp_height",
]


@njit(cache=True, error_model="numpy")
def bending_rates_kernel(
    d,
    S,
    d_m,
    s_d,
    s_k,
    sdot_given,
    href,
    hrate,
    g,
    gamma,
    beta,
    grad,
    grad2,
    inv_a,
    w,
    fi,
    flux_q,
    last_gap,
    a_eps,
    b_eps,
    film,
    out,
):
    """Rates ``d d_i / dt`` into ``out``; returns the kinematic meniscus rate ``dS/dt``.

    ``kappa_i`` is the finite-volume Laplacian of ``d`` (face fluxes ``grad (d_{i+1} - d_i)``,
    0 at the centre, ``s_d`` at the meniscus face), ``lambda_i`` that of ``kappa`` (``grad2``,
    ``s_k`` at the meniscus face), and ``P_i = (g/(Gamma S)) (kappa_i - (beta/S) lambda_i) - Pi(H_i)``.
    ``sdot_given`` NaN: the kinematic rate enters the moving-frame flux; a number: that value.
    """
    n = d.shape[0]
    kap = np.empty(n, dtype=out.dtype)
    prev = grad[0] * 0.0
    for i in range(n - 1):
        gr = grad[i] * (d[i + 1] - d[i])
        kap[i] = (gr - prev) * inv_a[i]
        prev = gr
    kap[n - 1] = (s_d - prev) * inv_a[n - 1]
    P = np.empty(n, dtype=out.dtype)
    prev = grad[0] * 0.0
    for i in range(n - 1):
        gr = grad2[i] * (kap[i + 1] - kap[i])
        P[i] = (gr - prev) * inv_a[i]
        prev = gr
    P[n - 1] = (s_k - prev) * inv_a[n - 1]
    k = g / (gamma * S)
    kb = beta / S
    for i in range(n):
        P[i] = k * (kap[i] - kb * P[i])
    subtract_film_pressure(P, d, href, g, a_eps, b_eps, film)
    return rates_from_pressure(P, d, S, d_m, sdot_given, href, hrate, g, inv_a, w, fi, flux_q, last_gap, out)


@njit(cache=True, error_model="numpy")
def bending_columns(
    Z,
    S,
    sdot,
    d_m,
    s_d,
    s_k,
    eps,
    href,
    hrate,
    g,
    gamma,
    beta,
    grad,
    grad2,
    inv_a,
    w,
    fi,
    flux_q,
    last_gap,
    a_eps,
    b_eps,
    film,
    D,
    dK,
):
    """Complex-step columns: ``D[:, k] = Im G(Z[:, k]; S[k], sdot[k]) / eps`` and ``dK[k]`` the
    same of the kinematic ``dS/dt`` (``sdot[k]`` frozen in the moving-frame flux).  ``d_m, s_d,
    s_k`` are the closure's meniscus data of each column."""
    n, ncol = Z.shape
    out = np.empty(n, dtype=np.complex128)
    z = np.empty(n, dtype=np.complex128)
    for k in range(ncol):
        for i in range(n):
            z[i] = Z[i, k]
        sk = bending_rates_kernel(
            z,
            S[k],
            d_m[k],
            s_d[k],
            s_k[k],
            sdot[k],
            href,
            hrate,
            g,
            gamma,
            beta,
            grad,
            grad2,
            inv_a,
            w,
            fi,
            flux_q,
            last_gap,
            a_eps,
            b_eps,
            film,
            out,
        )
        for i in range(n):
            D[i, k] = out[i].imag / eps
        dK[k] = sk.imag / eps


@njit(cache=True, error_model="numpy")
def band_from_columns(D, ncolours, band):
    """``band[half + o, i] = D[i, (i + o) % ncolours]`` (0 outside the matrix): the band of the
    coloured columns, half-width ``band.shape[0] // 2``."""
    n = D.shape[0]
    half = band.shape[0] // 2
    for o in range(-half, half + 1):
        for i in range(n):
            j = i + o
            band[half + o, i] = D[i, j % ncolours] if 0 <= j < n else 0.0


@njit(cache=True, error_model="numpy")
def arrow_lu(band, u, tail, c, ab, cd, piv):
    """LU with partial pivoting, in place, of ``A = I - c (B + u t^T)`` (:class:`.bending.BendingFactor`).

    ``B`` is banded (``band[m + o, i] = B[i, i + o]``), ``t`` has its three entries ``tail`` on the
    last three cells, so ``A`` is a band matrix whose last three columns are dense.  Columns
    ``0 .. n-4`` are held in LAPACK band storage ``ab`` (``kl = ku = m``, ``A[i, j] = ab[2m + i - j,
    j]``, the first ``m`` rows the pivoting's fill-in), the last three columns densely in ``cd``
    (n, 3).  The band columns are eliminated as LAPACK's ``dgbtf2`` does, the row operations
    carried into ``cd``; the remaining 3 x 3 block is factorised densely.  O(n m^2).  Returns
    ``info`` (0, or ``j + 1`` for a zero pivot) or -1 if an entry is not finite.
    """
    n = band.shape[1]
    m = band.shape[0] // 2
    kv = 2 * m
    nb = n - 3
    for r in range(ab.shape[0]):
        for j in range(n):
            ab[r, j] = 0.0
    for i in range(n):
        for k in range(3):
            cd[i, k] = -c * u[i] * tail[k]
        for o in range(-m, m + 1):
            j = i + o
            if 0 <= j < n:
                v = -c * band[m + o, i] + (1.0 if o == 0 else 0.0)
                if v != v or v - v != 0.0:
                    return -1
                if j < nb:
                    ab[kv + i - j, j] = v
                else:
                    cd[i, j - nb] += v
    for j in range(nb):
        km = min(m, n - 1 - j)
        p = j
        best = abs(ab[kv, j])
        for r in range(1, km + 1):
            v = abs(ab[kv + r, j])
            if v > best:
                best, p = v, j + r
        piv[j] = p
        if best == 0.0:
            return j + 1
        last = min(j + kv, nb - 1)
        if p != j:
            for cc in range(j, last + 1):
                tmp = ab[kv + j - cc, cc]
                ab[kv + j - cc, cc] = ab[kv + p - cc, cc]
                ab[kv + p - cc, cc] = tmp
            for k in range(3):
                tmp = cd[j, k]
                cd[j, k] = cd[p, k]
                cd[p, k] = tmp
        inv = 1.0 / ab[kv, j]
        for r in range(1, km + 1):
            ab[kv + r, j] *= inv
        for cc in range(j + 1, last + 1):
            a_jc = ab[kv + j - cc, cc]
            if a_jc != 0.0:
                for r in range(1, km + 1):
                    ab[kv + j + r - cc, cc] -= ab[kv + r, j] * a_jc
        for k in range(3):
            a_jk = cd[j, k]
            if a_jk != 0.0:
                for r in range(1, km + 1):
                    cd[j + r, k] -= ab[kv + r, j] * a_jk
    for jj in range(3):
        row = nb + jj
        p = row
        best = abs(cd[row, jj])
        for rr in range(row + 1, n):
            v = abs(cd[rr, jj])
            if v > best:
                best, p = v, rr
        piv[row] = p
        if best == 0.0:
            return row + 1
        if p != row:  # product form (as dgbtf2): the multipliers already stored stay put
            for k in range(jj, 3):
                tmp = cd[row, k]
                cd[row, k] = cd[p, k]
                cd[p, k] = tmp
        for rr in range(row + 1, n):
            l_r = cd[rr, jj] / cd[row, jj]
            cd[rr, jj] = l_r
            for k in range(jj + 1, 3):
                cd[rr, k] -= l_r * cd[row, k]
    return 0


@njit(cache=True, error_model="numpy")
def arrow_solve(ab, cd, piv, m, b):
    """Solve ``A x = b`` in place with the factors of :func:`arrow_lu` (``b`` of shape (n,))."""
    n = b.shape[0]
    kv = 2 * m
    nb = n - 3
    for j in range(nb):
        p = piv[j]
        if p != j:
            tmp = b[p]
            b[p] = b[j]
            b[j] = tmp
        bj = b[j]
        for r in range(1, min(m, n - 1 - j) + 1):
            b[j + r] -= ab[kv + r, j] * bj
    for jj in range(3):
        row = nb + jj
        p = piv[row]
        if p != row:
            tmp = b[p]
            b[p] = b[row]
            b[row] = tmp
        for rr in range(row + 1, n):
            b[rr] -= cd[rr, jj] * b[row]
    for jj in range(2, -1, -1):
        row = nb + jj
        s = b[row]
        for k in range(jj + 1, 3):
            s -= cd[row, k] * b[nb + k]
        b[row] = s / cd[row, jj]
    for j in range(nb - 1, -1, -1):
        s = b[j]
        for cc in range(j + 1, min(j + kv, nb - 1) + 1):
            s -= ab[kv + j - cc, cc] * b[cc]
        for k in range(3):
            s -= cd[j, k] * b[nb + k]
        b[j] = s / ab[kv, j]


# ---------------------------------------------------------------------------------------------
# the dry annulus in compiled code (the arithmetic of .sheet.DryAnnulus, for the hot path); the
# exponentially scaled Bessel functions are scipy's own (cython_special), bound to symbols by the
# statics' kernels so that these kernels are cached like the others
# ---------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def _layers(R, ell, big, i0x, k0x, k1x):
    """``(i_M, i'_M, k'_M, k(1), k'(1))`` of :meth:`.sheet.DryAnnulus.layers` at ``R`` (a complex
    ``R`` as the first-order jet of the complex step)."""
    a = R.real / ell
    i0, i1, k0, k1 = i0e(a), i1e(a), k0e(a), k1e(a)
    grow = math.exp(a - big) / i0x
    decay = math.exp(a - big) / k0
    ratio = k1 / k0
    step = (R - R.real) / ell  # i delta / l for the complex step, 0 for a real R
    i_m = i0 * grow + step * (i1 * grow)
    di_m = i1 * grow / ell + step * ((i0 - i1 / a) * grow / ell)
    dk_m = -ratio / ell + step * ((1.0 + ratio / a - ratio * ratio) / ell)
    k_1 = k0x * decay
    k_1 = k_1 + step * (k_1 * ratio)
    dk_1 = -k1x * decay / ell
    dk_1 = dk_1 + step * (dk_1 * ratio)
    return i_m, di_m, dk_m, k_1, dk_1


@njit(cache=True, error_model="numpy")
def gap_boundary(d2, d1, S, ell, big, di1, i0x, k0x, k1x, e, beta, a_last, h, q_grad):
    """``(d_M, s_d, s_k)`` of :meth:`.bending.BendingDiscretization.boundary` (gap control)."""
    R = S**0.5
    i_m, di_m, dk_m, k_1, dk_1 = _layers(R, ell, big, i0x, k0x, k1x)
    L = np.log(R)
    eb = e / beta
    g11 = i_m - 1.0 - di1 * L + eb * L
    g12 = 1.0 - k_1 - dk_1 * L + eb * k_1 * L
    g21 = di_m - di1 / R + eb / R
    g22 = dk_m - dk_1 / R + eb * k_1 / R
    det = beta * (g11 * g22 - g12 * g21)
    m11 = (i_m * g22 - g21) / det
    m12 = (g11 - i_m * g12) / det
    m21 = (di_m * g22 - dk_m * g21) / det
    m22 = (dk_m * g11 - di_m * g12) / det
    q = q_grad * (d1 - d2)
    a11 = 1.0 / (a_last * S) - m11 * h - m12 / R
    a12 = h / S
    a21 = -m21 * h - m22 / R
    a22 = 1.0 / (S * R)
    r1 = m11 * d1 + q / (a_last * S)
    r2 = m21 * d1
    dt = a11 * a22 - a12 * a21
    s_d = (r1 * a22 - a12 * r2) / dt
    s_k = (a11 * r2 - a21 * r1) / dt
    return d1 + h * s_d, s_d, s_k


@njit(cache=True, error_model="numpy")
def load_boundary(d2, d1, S, ell, big, di1, i0x, k0x, k1x, e, beta, a_last, h, q_grad, b, g):
    """``(d_M, s_d, s_k)`` of :meth:`.bending.BendingLoadDiscretization.boundary` (force ``b``)."""
    R = S**0.5
    i_m, di_m, dk_m, k_1, dk_1 = _layers(R, ell, big, i0x, k0x, k1x)
    e1 = -beta * di1 + e
    e2 = -beta * dk_1 + e * k_1
    det = i_m * e2 - e1
    p = (di_m * e2 - dk_m * e1) / det
    r = (dk_m * i_m - di_m) / det
    sigma = -b / g
    q = q_grad * (d1 - d2)
    s_k = (p * (sigma - q) / (a_last * S) - r * b / g) / (1.0 / (S * R) - p * h / S - p * beta / (a_last * S * S))
    s_d = sigma + beta * s_k / S
    return d1 + h * s_d, s_d, s_k


@njit(cache=True, error_model="numpy")
def load_clamp_height(d2, d1, S, ell, big, di1, i0x, k0x, k1x, e, beta, a_last, h, q_grad, b, g, href):
    """``H_inf = H_M - D_M`` of :meth:`.bending.BendingLoadDiscretization.hinf_of` (force ``b``):
    the meniscus data of :func:`load_boundary`, the curvature ``kappa_M`` and
    :meth:`.sheet.DryAnnulus.clamp_offset`, for a real state."""
    d_m, s_d, s_k = load_boundary(d2, d1, S, ell, big, di1, i0x, k0x, k1x, e, beta, a_last, h, q_grad, b, g)
    kap_last = (s_d - q_grad * (d1 - d2)) / a_last
    kappa_m = -g * (kap_last + h * s_k) / S
    R = math.sqrt(S)
    i_m, _, _, k_1, dk_1 = _layers(R, ell, big, i0x, k0x, k1x)
    e1 = -beta * di1 + e
    e2 = -beta * dk_1 + e * k_1
    det = i_m * e2 - e1
    c = (e2 * kappa_m - b) / det
    d = (i_m * b - e1 * kappa_m) / det
    offset = -beta * (c + d * k_1) + b * math.log(R) + beta * kappa_m
    return href - g * d_m - offset


# a damaged cache entry is recompiled, and an entry compiled from other kernel source is stale
from .._numba_cache import recover_damaged_entries  # noqa: E402

recover_damaged_entries(globals())
