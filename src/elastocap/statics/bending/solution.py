"""The exact static solution of the sheet with bending stiffness, for a given geometry.

The operator
------------
With ``beta = B / (T L^2)`` the static sheet obeys (``eq:EqlEqn`` with bending)

    lap H - beta lap^2 H = q  (C < R < R_M, q = 2 Gamma / H_M),     = 0  (R_M < R < 1),

``lap f = (R f')' / R``.  Write ``l = sqrt(beta)`` (the bending length) and ``x = R / l``.  The
homogeneous solutions are ``1, log R, I0(x), K0(x)``.  A particular solution for ``q = 1`` that
has ``H, H', H'', H'''`` continuous at the meniscus (a pressure step carries no line force) is

    P(R) = R^2/4 + beta (1 - a K1(a) I0(x))                       (R < R_M),
    P(R) = R_M^2/4 + (R_M^2/2) log(R/R_M) + beta a I1(a) K0(x)    (R > R_M),   a = R_M / l,

(the Wronskian ``a (I0 K1 + I1 K0)(a) = 1`` makes it C^3); its Laplacian is
``lap P = u(x) = 1 - a K1(a) I0(x)`` inside and ``a I1(a) K0(x)`` outside.  Every equilibrium is
``H = q P + A + B log R + c i(R) + d k(R)`` with the scaled layer functions

    i(R) = I0(x) / I0(1/l)      (the clamp layer, 1 at R = 1),
    k(R) = K0(x) / K0(C/l)      (the contact layer, 1 at R = C),

both evaluated with exponentially scaled Bessel functions (``i0e, i1e, k0e, k1e``) and the
exponents combined analytically (``I0(x)/I0(X) = i0e(x)/i0e(X) exp(x - X)``), so nothing
overflows for ``beta`` down to 1e-10 and ``i, k`` lie in ``[0, 1]``.

Conditions
----------
* not in contact: regularity at ``R = 0`` drops ``log R`` and ``K0``; the edge condition fixes
  ``c`` (per unit ``q``); ``A`` is left to the volume.
* in contact on ``R < C``: ``H(C) = 0``, ``C H'(C) = 0`` and ``l^2 lap H(C) = l^2 kappa`` with
  ``kappa = H''(C+) = sqrt(2 Gamma W / beta)`` (the bending Young-Dupre; ``W = 0``: the curvature
  is continuous), plus the edge condition: four linear equations for ``(A, B, c, d)``.  Written with
  ``lap H(C) = q u(C/l) + (c i(C) + d) / l^2`` instead of ``H''(C)`` they stay regular as
  ``C -> 0`` (``C k'(C) = -x_C K1/K0 -> 0`` like ``1 / log C``), where the contacting solution tends
  to the non-contacting one touching at the centre.  The contact radius enters through
  ``log(C / l)``: states with ``C`` below the floating-point range are represented too.
* edge at ``R = 1``: clamped ``H' = 0``, or pinned and moment-free ``H'' + nu H' = 0``.

The solution is linear in the two sources ``q`` and ``kappa``; this module returns the
coefficients for each, the heights at ``R_M`` and ``R = 1`` relative to the contact (or centre)
and the volume integrals, all in closed form.  No validation here.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy.special import i0e, i1e, k0e, k1e

#: Euler's constant (small-argument form of K0)
EULER_GAMMA = 0.5772156649015329
#: below this ``x_C = C / l`` the small-argument forms ``K0 = log(2/x) - gamma_E``, ``x K1 = 1``
#: are used (their relative error, ~ x^2 log x, is then below 1e-200)
X_SMALL = 1e-100

#: Taylor coefficients of the third derivative of I0: (2k)(2k-1)(2k-2) / (4^k (k!)^2), k = 2..7
I3_SERIES = tuple((2 * k) * (2 * k - 1) * (2 * k - 2) / (4**k * math.factorial(k) ** 2) for k in range(2, 8))

CLAMPED = "clamped"
PINNED = "pinned"


@lru_cache(maxsize=256)
def clamp_values(ell: float):
    """``(i0e, i1e, k0e, k1e)`` at ``X = 1 / l`` (the clamp), cached per bending length."""
    big_x = 1.0 / ell
    return float(i0e(big_x)), float(i1e(big_x)), float(k0e(big_x)), float(k1e(big_x))


def layer_length(beta: float) -> float:
    """The bending length ``l = sqrt(beta)`` (in units of the clamp radius)."""
    return math.sqrt(beta)


def _edge_weights(edge: str, nu: float):
    """``(w1, w2)`` of the edge condition ``w1 H'(1) + w2 H''(1) = 0``."""
    return (1.0, 0.0) if edge == CLAMPED else (nu, 1.0)


def contact_scales(log_xc: float):
    """``(x_C, K0(x_C) e^x_C, x_C K1(x_C))`` at ``log(x_C)``; small-argument forms below :data:`X_SMALL`."""
    if log_xc < math.log(X_SMALL):
        return 0.0, math.log(2.0) - EULER_GAMMA - log_xc, 1.0
    xc = math.exp(log_xc)
    return xc, float(k0e(xc)), xc * float(k1e(xc))


# ---------------------------------------------------------------------------
# the particular solution P and its Laplacian u
# ---------------------------------------------------------------------------
def _p_inside(r, r_m, ell):
    """``(P, R P', u, x u')`` at ``R <= R_M`` (scalar)."""
    x, a = r / ell, r_m / ell
    kw = float(k1e(a)) * math.exp(x - a)  # K1(a) I0(x) / i0e(x), the exponents combined
    i0, i1 = float(i0e(x)), float(i1e(x))
    u = 1.0 - a * kw * i0
    return r * r / 4.0 + ell * ell * u, r * r / 2.0 - r * r_m * kw * i1, u, -a * x * kw * i1


def _p_outside(r, r_m, ell, derivatives=1):
    """``(P, P', P'')`` at ``R >= R_M`` (scalar; P'' only when ``derivatives == 2``)."""
    x, a = r / ell, r_m / ell
    iw = float(i1e(a)) * math.exp(a - x)  # I1(a) K0(x) / k0e(x)
    k0, k1 = float(k0e(x)), float(k1e(x))
    p = 0.25 * r_m * r_m + 0.5 * r_m * r_m * math.log(r / r_m) + ell * r_m * iw * k0
    dp = 0.5 * r_m * r_m / r - r_m * iw * k1
    if derivatives == 1:
        return p, dp, 0.0
    return p, dp, -0.5 * r_m * r_m / (r * r) + (r_m / ell) * iw * (k0 + k1 / x)


# ---------------------------------------------------------------------------
# non-contacting geometry
# ---------------------------------------------------------------------------
def noncontact_terms(r_m: float, ell: float, edge: str = CLAMPED, nu: float = 0.5):
    """Closed-form pieces of the non-contacting solution ``H = q Phi + A``, ``Phi = P + c1 i``.

    Returns ``(c1, Q, dphi_clamp, dphi_centre)`` with

    * ``c1`` the clamp-layer coefficient per unit ``q`` (from the edge condition);
    * ``Q = Phi(R_M) - V_Phi / (pi R_M^2)`` (``V_Phi = 2 pi int_0^R_M R Phi dR``), so that the
      meniscus condition and the volume give ``H_M = 1/(pi R_M^2) + q Q`` with ``q = 2 Gamma / H_M``;
    * ``dphi_clamp = Phi(1) - Phi(R_M)`` and ``dphi_centre = Phi(R_M) - Phi(0)`` (the deflections:
      ``H_inf = H_M + q dphi_clamp`` and ``H(0) = H_M - q dphi_centre``).
    """
    a, big_x = r_m / ell, 1.0 / ell
    w1, w2 = _edge_weights(edge, nu)
    i0a, i1a, k0a, k1a = float(i0e(a)), float(i1e(a)), float(k0e(a)), float(k1e(a))
    i0x, i1x, k0x, k1x = clamp_values(ell)
    e_ma = math.exp(a - big_x)
    iw = i1a * e_ma  # I1(a) K0(X) / k0e(X)
    dp1 = 0.5 * r_m * r_m - r_m * iw * k1x
    d2p1 = -0.5 * r_m * r_m + (r_m / ell) * iw * (k0x + k1x / big_x)
    di1 = i1x / (ell * i0x)  # i'(1)
    d2i1 = (1.0 - i1x / (big_x * i0x)) / (ell * ell)  # i''(1)
    c1 = -(w1 * dp1 + w2 * d2p1) / (w1 * di1 + w2 * d2i1)
    i_m = i0a / i0x * e_ma  # i(R_M)
    beta = ell * ell
    # Q = R_M^2/8 + beta [a I1 K0 + 2 I1 K1 - 1](a) + c1 I2(a)/I0(X)   (I2 = I0 - 2 I1 / a)
    i2a = i0a - 2.0 * i1a / a if a > 1e-3 else _i2e_small(a)
    q_coef = r_m * r_m / 8.0 + beta * (a * i1a * k0a + 2.0 * i1a * k1a - 1.0) + c1 * i2a / i0x * e_ma
    p_clamp = 0.5 * r_m * r_m * (-math.log(r_m)) + beta * a * i1a * (k0x * e_ma - k0a)
    dphi_clamp = p_clamp + c1 * (1.0 - i_m)
    # Phi(R_M) - Phi(0) = R_M^2/4 - beta a K1(a) (I0(a) - 1) + c1 (i(R_M) - i(0))
    i0m1 = i0a - math.exp(-a) if a > 0.5 else _i0_minus_one_scaled(a)  # (I0(a) - 1) e^-a
    dphi_centre = r_m * r_m / 4.0 - beta * a * k1a * i0m1 + c1 * (i_m - math.exp(-big_x) / i0x)
    return c1, q_coef, dphi_clamp, dphi_centre


def _i2e_small(a):
    """``I2(a) e^-a`` by its series (small ``a``, where ``I0 - 2 I1 / a`` cancels)."""
    t, term, s = 0.25 * a * a, 0.5 * 0.25 * a * a, 0.0  # I2 = sum (a/2)^(2k+2) / (k! (k+2)!)
    for k in range(12):
        s += term
        term *= t / ((k + 1) * (k + 3))
    return s * math.exp(-a)


def _i0_minus_one_scaled(a):
    """``(I0(a) - 1) e^-a`` without cancellation at small ``a``."""
    if a > 0.5:
        return float(i0e(a)) - math.exp(-a)
    t, term, s = 0.25 * a * a, 0.25 * a * a, 0.0
    for k in range(1, 14):
        s += term
        term *= t / ((k + 1) * (k + 1))
    return s * math.exp(-a)


# ---------------------------------------------------------------------------
# contacting geometry
# ---------------------------------------------------------------------------
def contact_terms(log_xc: float, width: float, ell: float, edge: str = CLAMPED, nu: float = 0.5):
    """Closed-form pieces of the contacting solution ``H = q H_q + kappa H_kappa`` on ``C < R < 1``.

    Parameters
    ----------
    log_xc : float
        ``log(C / l)`` (the contact radius in bending lengths, logarithmically).
    width : float
        ``R_M - C > 0``, the width of the wet annulus (carried directly, no cancellation).

    Returns
    -------
    tuple
        ``(hm_q, hm_k, v_q, v_k, h1_q, h1_k, coef_q, coef_k)``: the heights at ``R_M`` and at
        ``R = 1`` and the volumes ``2 pi int_C^R_M R H dR`` of the unit-``q`` and unit-``kappa``
        solutions, and their coefficients ``(A, B, c, d)``.  :func:`contact_constants` and
        :func:`contact_terms_at`: the part fixed by the contact radius, computed once per radius
        by the inner width solve, and the rest.
    """
    return contact_terms_at(contact_constants(log_xc, ell, edge, nu), width, ell)


def contact_constants(log_xc: float, ell: float, edge: str = CLAMPED, nu: float = 0.5) -> tuple:
    """The terms of :func:`contact_terms` that depend on the contact radius only (not on the width).

    ``(xc, k0c, xk1c, c, i0c, i1c, e_c, i_c, ck_c, e_b, e_k, w1, w2, m12, det, log_c, log_c_exact, dk_1)``
    with the clamp values of :func:`clamp_values` implied by ``ell``.
    """
    xc, k0c, xk1c = contact_scales(log_xc)
    c = ell * xc
    big_x = 1.0 / ell
    beta = ell * ell
    w1, w2 = _edge_weights(edge, nu)
    i0x, i1x, k0x, k1x = clamp_values(ell)
    i0c, i1c = (float(i0e(xc)), float(i1e(xc))) if xc > 0.0 else (1.0, 0.0)
    e_c = math.exp(xc - big_x)
    i_c = i0c * e_c / i0x  # i(C)
    ci_c = xc * i1c * e_c / i0x  # C i'(C)
    ck_c = -xk1c / k0c  # C k'(C)
    ekx = e_c / k0c  # K0-normalisation carried to R = 1
    e_b = w1 - w2
    e_i = w1 * i1x / (ell * i0x) + w2 * (1.0 - i1x / (big_x * i0x)) / beta
    e_k = (-w1 * k1x / ell + w2 * (k0x + k1x / big_x) / beta) * ekx
    m12 = ci_c - i_c * ck_c
    m22 = e_i - i_c * e_k
    det = m22 - e_b * m12
    log_c = log_xc + math.log(ell)
    dk_1 = k0x * e_c / k0c - 1.0
    return (xc, k0c, xk1c, c, i0c, i1c, e_c, i_c, ck_c, e_b, e_k, w1, w2, m12, det, log_c, _log_c(xc, k0c, ell), dk_1)


def contact_terms_at(constants: tuple, width: float, ell: float):
    """:func:`contact_terms` from the :func:`contact_constants` of the contact radius."""
    xc, k0c, xk1c, c, i0c, i1c, e_c, i_c, ck_c, e_b, e_k, w1, w2, m12, det, log_c, log_c_exact, dk_1 = constants
    r_m = c + width
    a, big_x = r_m / ell, 1.0 / ell
    beta = ell * ell
    i0x, i1x, k0x, k1x = clamp_values(ell)
    bess_a = (float(i0e(a)), float(i1e(a)), float(k0e(a)), float(k1e(a)))
    kw = bess_a[3] * math.exp(xc - a)  # K1(a) I0(x_C) / i0e(x_C)
    p_c = 0.25 * c * c + beta * (1.0 - a * kw * i0c)
    cdp_c = 0.5 * c * c - c * r_m * kw * i1c
    u_c = 1.0 - a * kw * i0c
    iw = bess_a[1] * math.exp(a - big_x)  # I1(a) K0(X) / k0e(X)
    dp1 = 0.5 * r_m * r_m - r_m * iw * k1x
    d2p1 = -0.5 * r_m * r_m + (r_m / ell) * iw * (k0x + k1x / big_x)
    diffs = _annulus_differences(
        xc, c, width, r_m, ell, k0c, xk1c, (i0x, k0x), (i0c, i1c), bess_a, p_c, (e_c, i_c, log_c_exact, dk_1)
    )
    dp_m, dp_1, vp, dlog_m, dlog_1, vlog, di_m, di_1, vi, dk_m, dk_1, vk = diffs
    out = []
    for src_q, src_k in ((1.0, 0.0), (0.0, 1.0)):
        s3 = beta * (src_k - src_q * u_c)  # c i(C) + d = l^2 (kappa - q u(x_C))
        b2 = -src_q * cdp_c - s3 * ck_c
        b4 = -src_q * (w1 * dp1 + w2 * d2p1) - s3 * e_k
        cc = (b4 - e_b * b2) / det
        bb = b2 - m12 * cc
        dd = s3 - cc * i_c
        out.append(
            (
                src_q * dp_m + bb * dlog_m + cc * di_m + dd * dk_m,
                src_q * dp_1 + bb * dlog_1 + cc * di_1 + dd * dk_1,
                2.0 * math.pi * (src_q * vp + bb * vlog + cc * vi + dd * vk),
                (-(src_q * p_c + bb * log_c + cc * i_c + dd), bb, cc, dd),
            )
        )
    (hm_q, h1_q, v_q, coef_q), (hm_k, h1_k, v_k, coef_k) = out
    return hm_q, hm_k, v_q, v_k, h1_q, h1_k, coef_q, coef_k


def _p_centre(r_m, ell):
    """``(P, R P', u, x u')`` at ``R = 0`` (the contact radius below the floating-point range)."""
    a = r_m / ell
    u = 1.0 - a * float(k1e(a)) * math.exp(-a)
    return ell * ell * u, 0.0, u, 0.0


def _annulus_differences(xc, c, width, r_m, ell, k0c, xk1c, clamp, bess_c, bess_a, p_c, at_c):
    """Differences of ``P, log R, i, k`` from their values at ``C`` (at ``R_M`` and ``R = 1``) and
    their moments ``int_C^R_M R (f(R) - f(C)) dR`` over the wet annulus (``at_c``: the terms at
    ``C`` of :func:`contact_constants`, ``(exp(x_C - X), i(C), log C, k(1) - 1)``)."""
    a, big_x = r_m / ell, 1.0 / ell
    beta = ell * ell
    i0x, k0x = clamp
    i0c, i1c = bess_c
    i0a, i1a, k0a, k1a = bess_a
    e_cx, i_c, log_c, dk_1 = at_c
    sum_r = r_m + c
    area = 0.5 * width * sum_r  # (R_M^2 - C^2) / 2
    e_ca = math.exp(xc - a)
    e_ax = math.exp(a - big_x)
    # P
    dp_m = 0.25 * width * sum_r - beta * a * k1a * (i0a - i0c * e_ca)
    p_1 = 0.25 * r_m * r_m - 0.5 * r_m * r_m * math.log(r_m) + beta * a * i1a * k0x * e_ax
    int_p = (
        width * sum_r * (r_m * r_m + c * c) / 16.0
        + 0.5 * beta * width * sum_r
        - beta * beta * a * k1a * (a * i1a - xc * i1c * e_ca)
    )
    vp = int_p - p_c * area
    # log R - log C
    lrc = math.log1p(width / c) if c > 0.0 else math.log(r_m) - log_c
    vlog = 0.25 * (r_m * r_m * (2.0 * lrc - 1.0) + c * c)
    # i - i(C)
    di_m = i0a * e_ax / i0x - i_c
    vi = beta * (a * i1a * e_ax - xc * i1c * e_cx) / i0x - i_c * area
    # k - 1
    dk_m = k0a * e_ca / k0c - 1.0
    vk = -beta * (a * k1a * e_ca - xk1c) / k0c - area
    return (dp_m, p_1 - p_c, vp, lrc, -log_c, vlog, di_m, 1.0 - i_c, vi, dk_m, dk_1, vk)


def _log_c(xc, k0c, ell):
    """``log C``; below :data:`X_SMALL` recovered from ``K0(x_C) = log 2 - gamma_E - log x_C``."""
    if xc > 0.0:
        return math.log(xc) + math.log(ell)
    return math.log(2.0) - EULER_GAMMA - k0c + math.log(ell)


# ---------------------------------------------------------------------------
# profiles (arrays)
# ---------------------------------------------------------------------------
def profile_derivatives(r, order, *, ell, r_m, c, log_xc, q, coef):
    """``d^order H / dR^order`` (``order`` 0..3) of ``H = q P + A + B log R + c i + d k`` at radii ``r``.

    ``coef = (A, B, c, d)`` already include the sources (``q`` multiplies only ``P``); ``c = 0``
    without contact (then ``B = d = 0``).  The contact disc ``R < C`` is not masked here.
    """
    r = np.asarray(r, dtype=float)
    aa, bb, cc, dd = coef
    x = r / ell
    a, big_x = r_m / ell, 1.0 / ell
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        xs = np.where(x > 0.0, x, 1.0)
        rs = np.where(r > 0.0, r, 1.0)
        out = q * _particular_array(r, x, xs, a, r_m, ell, order)
        ei = np.exp(x - big_x) / float(i0e(big_x))
        out = out + cc * ei * _bessel_i_derivative(x, xs, order) / ell**order
        if bb or dd:
            xc, k0c, _ = contact_scales(log_xc)
            ek = np.exp(xc - x) / k0c
            out = out + dd * ek * _bessel_k_derivative(xs, order) / ell**order
            out = out + bb * (np.log(rs), 1.0 / rs, -1.0 / rs**2, 2.0 / rs**3)[order]
        if order == 0:
            out = out + aa
    return out


def _bessel_i_derivative(x, xs, order):
    """``(d/dx)^order I0(x)`` divided by ``e^x`` (0 < order <= 3 needs ``xs > 0``)."""
    i0, i1 = i0e(x), i1e(x)
    if order == 0:
        return i0
    if order == 1:
        return i1
    if order == 2:
        return i0 - i1 / xs  # I0 - I1/x -> 1/2 at x = 0: no cancellation
    x2 = x * x  # I1 - I0/x + 2 I1/x^2 = I0''' = sum_k I3_SERIES[k] x^(2k+1): the series below 0.1
    series = np.zeros_like(x2)
    for coef in reversed(I3_SERIES):
        series = series * x2 + coef
    series = x * series * np.exp(-x)
    return np.where(x < 0.1, series, i1 - i0 / xs + 2.0 * i1 / xs**2)


def _bessel_k_derivative(xs, order):
    """``(d/dx)^order K0(x)`` multiplied by ``e^x``."""
    k0, k1 = k0e(xs), k1e(xs)
    return (k0, -k1, k0 + k1 / xs, -(k1 + k0 / xs + 2.0 * k1 / xs**2))[order]


def _particular_array(r, x, xs, a, r_m, ell, order):
    """``d^order P / dR^order`` at radii ``r`` (both sides of the meniscus)."""
    inside = r <= r_m
    xi = np.where(inside, x, a)  # keep both branches finite
    xo = np.where(inside, a, xs)
    kw = k1e(a) * np.exp(xi - a)
    iw = i1e(a) * np.exp(a - xo)
    rm2 = r_m * r_m
    ro = np.where(inside, r_m, r)
    if order == 0:
        pin = r * r / 4.0 + ell * ell * (1.0 - a * kw * i0e(xi))
        pout = 0.25 * rm2 + 0.5 * rm2 * np.log(ro / r_m) + ell * r_m * iw * k0e(xo)
    elif order == 1:
        pin = r / 2.0 - r_m * kw * i1e(xi)
        pout = 0.5 * rm2 / ro - r_m * iw * k1e(xo)
    elif order == 2:
        pin = 0.5 - (r_m / ell) * kw * _bessel_i_derivative(xi, np.where(xi > 0, xi, 1.0), 2)
        pout = -0.5 * rm2 / ro**2 + (r_m / ell) * iw * _bessel_k_derivative(xo, 2)
    else:
        pin = -(r_m / ell**2) * kw * _bessel_i_derivative(xi, np.where(xi > 0, xi, 1.0), 3)
        pout = rm2 / ro**3 + (r_m / ell**2) * iw * _bessel_k_derivative(xo, 3)
    return np.where(inside, pin, pout)
