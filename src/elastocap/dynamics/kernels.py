"""Compiled kernels of the finite-volume scheme (the integrator's hot path).

:class:`~.discretization.Discretization` writes the scheme once in vectorised numpy
(:meth:`~.discretization.Discretization.fields` and ``cell_rates``), the reference that every
test and every diagnostic uses.  The integrator evaluates the right-hand side and the
Jacobian thousands of times per run on arrays of a few hundred cells, where numpy spends most
of its time in call overhead; these loops, compiled by numba, do the same arithmetic in one pass
(the tests check them against the numpy reference to round-off, real and complex).

The closure-specific meniscus data (the ghost value ``d_M`` and slope ``d_xi(1)``) are computed
by the closure's hook in Python and passed in, so the kernels know nothing of gap or force
control.  They are generic in the scalar type: called with complex arrays they compile a
complex version, which the complex-step Jacobian uses.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["cell_rates_kernel", "border_kernel"]


@njit(cache=True, error_model="numpy")
def cell_rates_kernel(
    d, S, d_m, slope, sdot_given, href, hrate, g, gamma, grad, inv_a, w, fi, flux_q, last_gap, a_eps, b_eps, film, out
):
    """Rates ``d d_i / dt`` into ``out`` and the meniscus rate ``dS/dt`` (returned).

    ``sdot_given`` NaN: the kinematic rate of ``eq:BCmeniscus`` is used in the moving-frame
    flux; a number: that value (a frozen ``Sdot`` for the Jacobian's border column).  The
    arithmetic is that of ``Discretization.fields`` + ``meniscus_rate`` + ``cell_rates``.
    """
    n = d.shape[0]
    P = np.empty(n, dtype=out.dtype)
    prev = grad[0] * 0.0
    for i in range(n - 1):
        gr = grad[i] * (d[i + 1] - d[i])
        P[i] = (gr - prev) * inv_a[i]
        prev = gr
    P[n - 1] = (slope - prev) * inv_a[n - 1]
    k = g / (gamma * S)
    for i in range(n):
        P[i] = P[i] * k
    subtract_film_pressure(P, d, href, g, a_eps, b_eps, film)
    return rates_from_pressure(P, d, S, d_m, sdot_given, href, hrate, g, inv_a, w, fi, flux_q, last_gap, out)


@njit(cache=True, error_model="numpy")
def subtract_film_pressure(P, d, href, g, a_eps, b_eps, film):
    """``P_i -= Pi(H_i)``, the film's disjoining pressure (none for ``film == 0``), in place."""
    if film > 0.0:
        for i in range(d.shape[0]):
            x = film / (href - g * d[i])
            x3 = x * x * x
            P[i] -= x3 * (a_eps * (x3 * x3) - b_eps)


@njit(cache=True, error_model="numpy")
def rates_from_pressure(P, d, S, d_m, sdot_given, href, hrate, g, inv_a, w, fi, flux_q, last_gap, out):
    """Rates ``d d_i / dt`` into ``out`` from the cell pressures ``P`` (membrane or sheet: the flux,
    the moving frame and the clamp's rate are the same); returns the kinematic ``dS/dt``."""
    n = d.shape[0]
    h_m = href - g * d_m
    sdot = -2.0 * h_m * h_m * (-2.0 / h_m - P[n - 1]) / last_gap
    s_frame = sdot if sdot_given != sdot_given else sdot_given + 0.0 * sdot  # NaN test
    prevq = P[0] * 0.0
    for i in range(n - 1):
        df = d[i] + w[i] * (d[i + 1] - d[i])
        hf = href - g * df
        q = (fi[i] * (-0.5 * s_frame)) * (fi[i] * df) + (hf * hf * hf) * (P[i + 1] - P[i]) * flux_q[i]
        out[i] = -(q - prevq) * inv_a[i]
        prevq = q
    out[n - 1] = -((-0.5 * s_frame * href / g) - prevq) * inv_a[n - 1]
    for i in range(n):
        out[i] = (out[i] + S * (hrate / g) - s_frame * d[i]) / S
    return sdot


@njit(cache=True, error_model="numpy")
def border_kernel(d, S, rate, slope, dslope, href, hrate, g, gamma, grad, inv_a, w, fi, flux_q, col, u):
    """The border columns at frozen ``Sdot``: ``u = dG/dSdot`` and ``col = dG/dS``.

    ``u`` is the moving-frame flux per unit ``Sdot`` (faces ``-f^2 d_f / 2``, meniscus face
    ``-H_ref / (2 g)``); ``col`` follows from ``dP/dS = -(curvature part)/S`` plus the ghost
    slope's dependence on ``S`` (``dslope``) through the lubrication fluxes (module docstring of
    :mod:`.discretization`).  ``rate`` is the right-hand side at the state.
    """
    n = d.shape[0]
    prev_m = 0.0
    for i in range(n - 1):
        df = d[i] + w[i] * (d[i + 1] - d[i])
        m = -0.5 * fi[i] * fi[i] * df
        u[i] = (-(m - prev_m) * inv_a[i] - d[i]) / S
        prev_m = m
    u[n - 1] = (-(-0.5 * href / g - prev_m) * inv_a[n - 1] - d[n - 1]) / S
    k = g / (gamma * S)
    dP = np.empty(n)
    prev = 0.0
    for i in range(n - 1):
        gr = grad[i] * (d[i + 1] - d[i])
        dP[i] = -(gr - prev) * inv_a[i] * k / S
        prev = gr
    dP[n - 1] = -(slope - prev) * inv_a[n - 1] * k / S + k * dslope * inv_a[n - 1]
    prevq = 0.0
    for i in range(n - 1):
        df = d[i] + w[i] * (d[i + 1] - d[i])
        hf = href - g * df
        q = (hf * hf * hf) * (dP[i + 1] - dP[i]) * flux_q[i]
        col[i] = (-(q - prevq) * inv_a[i] + hrate / g) / S - rate[i] / S
        prevq = q
    col[n - 1] = (prevq * inv_a[n - 1] + hrate / g) / S - rate[n - 1] / S


@njit(cache=True, error_model="numpy")
def band_lu(ab, kl, ku, piv):
    """LU factorisation with partial pivoting of a band matrix in LAPACK storage, in place.

    ``ab`` has ``2 kl + ku + 1`` rows, ``A[i, j] = ab[kl + ku + i - j, j]`` and its first ``kl``
    rows are workspace for the fill-in (zero on entry).  The unblocked algorithm of LAPACK's
    ``dgbtf2``; returns ``info`` (0, or ``j + 1`` if ``U[j, j]`` is exactly zero).
    """
    n = ab.shape[1]
    kv = ku + kl
    ju = 0
    info = 0
    for j in range(n):
        km = min(kl, n - 1 - j)
        jp = 0
        best = abs(ab[kv, j])
        for r in range(1, km + 1):
            v = abs(ab[kv + r, j])
            if v > best:
                best, jp = v, r
        piv[j] = j + jp
        if ab[kv + jp, j] == 0.0:
            if info == 0:
                info = j + 1
            continue
        ju = max(ju, min(j + ku + jp, n - 1))
        if jp != 0:
            for c in range(j, ju + 1):
                tmp = ab[kv + jp + j - c, c]
                ab[kv + jp + j - c, c] = ab[kv + j - c, c]
                ab[kv + j - c, c] = tmp
        if km > 0:
            inv = 1.0 / ab[kv, j]
            for r in range(1, km + 1):
                ab[kv + r, j] *= inv
            for c in range(j + 1, ju + 1):
                a_jc = ab[kv + j - c, c]
                if a_jc != 0.0:
                    for r in range(1, km + 1):
                        ab[kv + j + r - c, c] -= ab[kv + r, j] * a_jc
    return info


@njit(cache=True, error_model="numpy")
def band_solve(ab, kl, ku, piv, b):
    """Solve ``A x = b`` in place (``b`` of shape (n,) or (n, m)) with :func:`band_lu`'s factors
    (LAPACK's ``dgbtrs`` without transposition)."""
    n = ab.shape[1]
    kv = ku + kl
    m = 1 if b.ndim == 1 else b.shape[1]
    bb = b.reshape((n, m))
    for j in range(n - 1):
        lm = min(kl, n - 1 - j)
        p = piv[j]
        for k in range(m):
            if p != j:
                tmp = bb[p, k]
                bb[p, k] = bb[j, k]
                bb[j, k] = tmp
            bj = bb[j, k]
            for r in range(1, lm + 1):
                bb[j + r, k] -= ab[kv + r, j] * bj
    for i in range(n - 1, -1, -1):
        hi = min(i + kv, n - 1)
        for k in range(m):
            s = bb[i, k]
            for c in range(i + 1, hi + 1):
                s -= ab[kv + i - c, c] * bb[c, k]
            bb[i, k] = s / ab[kv, i]


@njit(cache=True, error_model="numpy")
def jacobian_columns(
    y,
    S0,
    d_m,
    slope,
    sdot0,
    eps,
    ncolours,
    href,
    hrate,
    g,
    gamma,
    grad,
    inv_a,
    w,
    fi,
    flux_q,
    last_gap,
    a_eps,
    b_eps,
    film,
    band,
    D,
    dK,
):
    """Complex-step columns of the Jacobian at frozen ``S`` and ``Sdot`` (``ncolours`` colours of
    the band, then the ``S`` column, then the ``Sdot`` column) and the band they contain.

    Column ``k < ncolours`` perturbs every ``d_j`` with ``j % ncolours == k``; ``d_m``, ``slope``
    are the closure's ghost data for each column (complex).  ``D`` (n, ncolours + 2) receives
    ``dG/d(column)``, ``dK`` the gradient of the kinematic ``Sdot``, ``band`` (5, n) the
    pentadiagonal part ``band[2 + o, i] = dG_i / dd_{i+o}``.
    """
    n = y.shape[0]
    ncol = ncolours + 2
    z = np.empty(n, dtype=np.complex128)
    out = np.empty(n, dtype=np.complex128)
    for k in range(ncol):
        for i in range(n):
            z[i] = y[i]
            if k < ncolours and i % ncolours == k:
                z[i] += 1j * eps
        s = S0 + (1j * eps if k == ncolours else 0.0)
        frozen = sdot0 + (1j * eps if k == ncol - 1 else 0.0)
        sk = cell_rates_kernel(
            z,
            s,
            d_m[k],
            slope[k],
            frozen,
            href,
            hrate,
            g,
            gamma,
            grad,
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
    half = band.shape[0] // 2
    for o in range(-half, half + 1):
        for i in range(n):
            j = i + o
            band[half + o, i] = D[i, j % ncolours] if 0 <= j < n else 0.0


@njit(cache=True, error_model="numpy")
def band_matrix(band, c, kl, ku, ab):
    """``ab`` (LAPACK band storage, fill-in rows zeroed) of ``I - c B`` for ``band[kl + k, i] =
    B[i, i + k]``; returns False if an entry is not finite."""
    n = band.shape[1]
    kv = kl + ku
    for r in range(ab.shape[0]):
        for j in range(n):
            ab[r, j] = 0.0
    for k in range(-kl, ku + 1):
        for i in range(max(0, -k), min(n, n - k)):
            v = -c * band[kl + k, i]
            if v != v or v - v != 0.0:
                return False
            ab[kv - k, i + k] = v
    for j in range(n):
        ab[kv, j] += 1.0
    return True


# a damaged cache file is dropped and the kernel compiled again, instead of failing every call
from .._numba_cache import recover_damaged_entries  # noqa: E402

recover_damaged_entries(globals())
