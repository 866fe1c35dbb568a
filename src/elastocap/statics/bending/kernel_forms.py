"""The closed forms of the sheet with bending and its inner width solve, compiled.

:mod:`.solution` and :mod:`.branches` write the closed-form solution, its two branches and the
annulus-width solve of the contacting branch for Python floats (the reference).  Here the same
arithmetic -- the same expressions in the same order, the same iterations and stopping rules --
is compiled by numba, with the exponentially scaled Bessel functions taken from
``scipy.special.cython_special`` (the functions behind ``scipy.special.i0e, i1e, k0e, k1e``), so
the results are those of the Python path bit for bit (the tests check it).

A curve's fixed numbers travel in one float array ``ctx`` (:func:`context`): ``gamma, beta, l,
kappa, w1, w2`` (the edge weights of ``w1 H' + w2 H'' = 0``), the clamp values ``i0e, i1e, k0e,
k1e`` at ``1/l``, ``W``, ``nu``, and in its last slot the width guess of the next inner solve
(NaN: none), the state of :class:`.structure.Model`, then a failure flag (1.0 where the Python
path would raise: the kernels' callers then let it answer).
"""

from __future__ import annotations

import math

import llvmlite.binding as llvm
import numpy as np
from numba import njit, types
from numba.extending import get_cython_function_address

from . import branches as bb
from . import solution as so

__all__ = [
    "context",
    "noncontact_state",
    "contact_width",
    "contact_state",
    "hinf_width",
    "brent_kind",
    "brent_plain",
    "brent_contact",
]


def _scaled_bessel(name: str):
    """``scipy.special.<name>`` as a function numba calls by symbol (so that kernels can be cached)."""
    symbol = f"elastocap_{name}"
    llvm.add_symbol(symbol, get_cython_function_address("scipy.special.cython_special", name))
    return types.ExternalFunction(symbol, types.float64(types.float64))


i0e, i1e, k0e, k1e = (_scaled_bessel(n) for n in ("i0e", "i1e", "k0e", "k1e"))

PI = math.pi
EULER_GAMMA = so.EULER_GAMMA
LOG_X_SMALL = math.log(so.X_SMALL)
WIDTH_FLOOR, WIDTH_FLOOR_C, NO_SUCTION = bb.WIDTH_FLOOR, bb.WIDTH_FLOOR_C, bb.NO_SUCTION
EPS = 2.220446049250313e-16
#: slots of ``ctx``
GAMMA, BETA, ELL, KAPPA, W1, W2, I0X, I1X, K0X, K1X, ADHESION, NU, LAST, FAIL = range(14)
#: what :func:`brent_kind` finds the zero of
CENTRE, FLOOD, WIDTH, NC_HINF, CONTACT_HINF = range(5)
#: the contact-radius terms argument of the zeros that do not use it
NO_TERMS = (0.0,) * 18

_jit = njit(cache=True, error_model="numpy")


@_jit
def context(gamma, beta, adhesion, pinned, nu):
    """The ``ctx`` array of a curve (:class:`.structure.Model`): ``pinned`` selects the edge."""
    ctx = np.empty(14)
    ell = math.sqrt(beta)
    big_x = 1.0 / ell
    ctx[GAMMA], ctx[BETA], ctx[ELL] = gamma, beta, ell
    ctx[KAPPA] = math.sqrt(2.0 * gamma * adhesion / beta)
    ctx[W1], ctx[W2] = (nu, 1.0) if pinned else (1.0, 0.0)
    ctx[I0X], ctx[I1X], ctx[K0X], ctx[K1X] = i0e(big_x), i1e(big_x), k0e(big_x), k1e(big_x)
    ctx[ADHESION], ctx[NU], ctx[LAST], ctx[FAIL] = adhesion, nu, math.nan, 0.0
    return ctx


# --------------------------------------------------------------------------- solution.py
@_jit
def contact_scales(log_xc):
    if log_xc < LOG_X_SMALL:
        return 0.0, math.log(2.0) - EULER_GAMMA - log_xc, 1.0
    xc = math.exp(log_xc)
    return xc, k0e(xc), xc * k1e(xc)


@_jit
def _i2e_small(a):
    t, term, s = 0.25 * a * a, 0.5 * 0.25 * a * a, 0.0
    for k in range(12):
        s += term
        term *= t / ((k + 1) * (k + 3))
    return s * math.exp(-a)


@_jit
def _i0_minus_one_scaled(a):
    if a > 0.5:
        return i0e(a) - math.exp(-a)
    t, term, s = 0.25 * a * a, 0.25 * a * a, 0.0
    for k in range(1, 14):
        s += term
        term *= t / ((k + 1) * (k + 1))
    return s * math.exp(-a)


@_jit
def noncontact_terms(r_m, ctx):
    """:func:`.solution.noncontact_terms`: ``(c1, Q, dphi_clamp, dphi_centre)``."""
    ell = ctx[ELL]
    a, big_x = r_m / ell, 1.0 / ell
    w1, w2 = ctx[W1], ctx[W2]
    i0a, i1a, k0a, k1a = i0e(a), i1e(a), k0e(a), k1e(a)
    i0x, i1x, k0x, k1x = ctx[I0X], ctx[I1X], ctx[K0X], ctx[K1X]
    e_ma = math.exp(a - big_x)
    iw = i1a * e_ma
    dp1 = 0.5 * r_m * r_m - r_m * iw * k1x
    d2p1 = -0.5 * r_m * r_m + (r_m / ell) * iw * (k0x + k1x / big_x)
    di1 = i1x / (ell * i0x)
    d2i1 = (1.0 - i1x / (big_x * i0x)) / (ell * ell)
    c1 = -(w1 * dp1 + w2 * d2p1) / (w1 * di1 + w2 * d2i1)
    i_m = i0a / i0x * e_ma
    beta = ell * ell
    i2a = i0a - 2.0 * i1a / a if a > 1e-3 else _i2e_small(a)
    q_coef = r_m * r_m / 8.0 + beta * (a * i1a * k0a + 2.0 * i1a * k1a - 1.0) + c1 * i2a / i0x * e_ma
    p_clamp = 0.5 * r_m * r_m * (-math.log(r_m)) + beta * a * i1a * (k0x * e_ma - k0a)
    dphi_clamp = p_clamp + c1 * (1.0 - i_m)
    i0m1 = i0a - math.exp(-a) if a > 0.5 else _i0_minus_one_scaled(a)
    dphi_centre = r_m * r_m / 4.0 - beta * a * k1a * i0m1 + c1 * (i_m - math.exp(-big_x) / i0x)
    return c1, q_coef, dphi_clamp, dphi_centre


@_jit
def _log_c(xc, k0c, ell):
    if xc > 0.0:
        return math.log(xc) + math.log(ell)
    return math.log(2.0) - EULER_GAMMA - k0c + math.log(ell)


@_jit
def contact_constants(log_xc, ctx):
    """:func:`.solution.contact_constants` (the 18 terms fixed by the contact radius)."""
    ell = ctx[ELL]
    xc, k0c, xk1c = contact_scales(log_xc)
    c = ell * xc
    big_x = 1.0 / ell
    beta = ell * ell
    w1, w2 = ctx[W1], ctx[W2]
    i0x, i1x, k0x, k1x = ctx[I0X], ctx[I1X], ctx[K0X], ctx[K1X]
    if xc > 0.0:
        i0c, i1c = i0e(xc), i1e(xc)
    else:
        i0c, i1c = 1.0, 0.0
    e_c = math.exp(xc - big_x)
    i_c = i0c * e_c / i0x
    ci_c = xc * i1c * e_c / i0x
    ck_c = -xk1c / k0c
    ekx = e_c / k0c
    e_b = w1 - w2
    e_i = w1 * i1x / (ell * i0x) + w2 * (1.0 - i1x / (big_x * i0x)) / beta
    e_k = (-w1 * k1x / ell + w2 * (k0x + k1x / big_x) / beta) * ekx
    m12 = ci_c - i_c * ck_c
    m22 = e_i - i_c * e_k
    det = m22 - e_b * m12
    log_c = log_xc + math.log(ell)
    dk_1 = k0x * e_c / k0c - 1.0
    return (xc, k0c, xk1c, c, i0c, i1c, e_c, i_c, ck_c, e_b, e_k, w1, w2, m12, det, log_c, _log_c(xc, k0c, ell), dk_1)


@_jit
def _source(src_q, src_k, beta, u_c, cdp_c, ck_c, w1, w2, dp1, d2p1, e_k, e_b, det, m12, i_c, p_c, log_c, diffs):
    """The unit-``q`` (``src_q = 1``) or unit-``kappa`` solution: one pass of the loop of
    :func:`.solution.contact_terms_at`."""
    dp_m, dp_1, vp, dlog_m, dlog_1, vlog, di_m, di_1, vi, dk_m, dk_1, vk = diffs
    s3 = beta * (src_k - src_q * u_c)
    b2 = -src_q * cdp_c - s3 * ck_c
    b4 = -src_q * (w1 * dp1 + w2 * d2p1) - s3 * e_k
    cc = (b4 - e_b * b2) / det
    bb_ = b2 - m12 * cc
    dd = s3 - cc * i_c
    return (
        src_q * dp_m + bb_ * dlog_m + cc * di_m + dd * dk_m,
        src_q * dp_1 + bb_ * dlog_1 + cc * di_1 + dd * dk_1,
        2.0 * math.pi * (src_q * vp + bb_ * vlog + cc * vi + dd * vk),
        -(src_q * p_c + bb_ * log_c + cc * i_c + dd),
        bb_,
        cc,
        dd,
    )


@_jit
def contact_terms_at(k, width, ctx):
    """:func:`.solution.contact_terms_at`: ``(hm_q, hm_k, v_q, v_k, h1_q, h1_k, coef_q, coef_k)``."""
    xc, k0c, xk1c, c, i0c, i1c, e_c, i_c, ck_c, e_b, e_k, w1, w2, m12, det, log_c, log_c_exact, dk_1 = k
    ell = ctx[ELL]
    r_m = c + width
    a, big_x = r_m / ell, 1.0 / ell
    beta = ell * ell
    i0x, k0x, k1x = ctx[I0X], ctx[K0X], ctx[K1X]
    i0a, i1a, k0a, k1a = i0e(a), i1e(a), k0e(a), k1e(a)
    kw = k1a * math.exp(xc - a)
    p_c = 0.25 * c * c + beta * (1.0 - a * kw * i0c)
    cdp_c = 0.5 * c * c - c * r_m * kw * i1c
    u_c = 1.0 - a * kw * i0c
    iw = i1a * math.exp(a - big_x)
    dp1 = 0.5 * r_m * r_m - r_m * iw * k1x
    d2p1 = -0.5 * r_m * r_m + (r_m / ell) * iw * (k0x + k1x / big_x)
    # _annulus_differences
    sum_r = r_m + c
    area = 0.5 * width * sum_r
    e_ca = math.exp(xc - a)
    e_ax = math.exp(a - big_x)
    dp_m = 0.25 * width * sum_r - beta * a * k1a * (i0a - i0c * e_ca)
    p_1 = 0.25 * r_m * r_m - 0.5 * r_m * r_m * math.log(r_m) + beta * a * i1a * k0x * e_ax
    int_p = (
        width * sum_r * (r_m * r_m + c * c) / 16.0
        + 0.5 * beta * width * sum_r
        - beta * beta * a * k1a * (a * i1a - xc * i1c * e_ca)
    )
    vp = int_p - p_c * area
    lrc = math.log1p(width / c) if c > 0.0 else math.log(r_m) - log_c_exact
    vlog = 0.25 * (r_m * r_m * (2.0 * lrc - 1.0) + c * c)
    di_m = i0a * e_ax / i0x - i_c
    vi = beta * (a * i1a * e_ax - xc * i1c * e_c) / i0x - i_c * area
    dk_m = k0a * e_ca / k0c - 1.0
    vk = -beta * (a * k1a * e_ca - xk1c) / k0c - area
    diffs = (dp_m, p_1 - p_c, vp, lrc, -log_c_exact, vlog, di_m, 1.0 - i_c, vi, dk_m, dk_1, vk)
    sq = _source(1.0, 0.0, beta, u_c, cdp_c, ck_c, w1, w2, dp1, d2p1, e_k, e_b, det, m12, i_c, p_c, log_c, diffs)
    sk = _source(0.0, 1.0, beta, u_c, cdp_c, ck_c, w1, w2, dp1, d2p1, e_k, e_b, det, m12, i_c, p_c, log_c, diffs)
    return sq[0], sk[0], sq[2], sk[2], sq[1], sk[1], (sq[3], sq[4], sq[5], sq[6]), (sk[3], sk[4], sk[5], sk[6])


# --------------------------------------------------------------------------- branches.py
@_jit
def log_xc(theta):
    return theta - 1.0 / theta


@_jit
def contact_radius(theta, ell):
    lx = log_xc(theta)
    return ell * math.exp(lx) if lx > -745.0 else 0.0


@_jit
def noncontact_state(r_m, ctx):
    """:func:`.branches.noncontact_state`: ``(h_m, hinf, q, h_centre, c1)``."""
    gamma = ctx[GAMMA]
    c1, q_coef, dphi_clamp, dphi_centre = noncontact_terms(r_m, ctx)
    inv_area = 1.0 / (PI * r_m * r_m)
    h_m = 0.5 * (inv_area + math.sqrt(inv_area * inv_area + 8.0 * gamma * q_coef))
    q = 2.0 * gamma / h_m
    return h_m, h_m + q * dphi_clamp, q, h_m - q * dphi_centre, c1


@_jit
def noncontact_constant(r_m, h_m, q, c1, ctx):
    """:func:`.branches.noncontact_constant`."""
    ell = ctx[ELL]
    a, big_x = r_m / ell, 1.0 / ell
    i0a = i0e(a)
    p_m = 0.25 * r_m * r_m + ell * ell * (1.0 - a * k1e(a) * i0a)
    i_m = i0a / ctx[I0X] * math.exp(a - big_x)
    return h_m - q * (p_m + c1 * i_m)


@_jit
def residual_at(k, width, ctx):
    """:func:`.branches.residual_at`: ``(residual, q, terms)``."""
    gamma, kappa = ctx[GAMMA], ctx[KAPPA]
    terms = contact_terms_at(k, width, ctx)
    hm_q, hm_k, v_q, v_k = terms[0], terms[1], terms[2], terms[3]
    q = (1.0 - kappa * v_k) / v_q
    lhs = q * q * hm_q + kappa * q * hm_k
    if q <= 0.0 or lhs <= 0.0:
        return NO_SUCTION, q, terms
    return math.log(lhs) - math.log(2.0 * gamma), q, terms


@_jit
def width_bounds(theta, ell):
    c = contact_radius(theta, ell)
    return max(WIDTH_FLOOR * min(ell, 1.0), WIDTH_FLOOR_C * c), 1.0 - c


@_jit
def flood_residual(theta, ctx):
    k = contact_constants(log_xc(theta), ctx)
    return residual_at(k, width_bounds(theta, ctx[ELL])[1], ctx)[0]


@_jit
def contact_state(theta, width, ctx):
    """:func:`.branches.contact_state`: ``(r_m, h_m, c, hinf, q, (A, B, c, d))``."""
    return contact_state_k(theta, contact_constants(log_xc(theta), ctx), width, ctx)


@_jit
def contact_state_k(theta, k, width, ctx):
    """:func:`contact_state` with the :func:`contact_constants` ``k`` of ``theta`` (the same numbers)."""
    kappa = ctx[KAPPA]
    _, q, terms = residual_at(k, width, ctx)
    hm_q, hm_k, h1_q, h1_k, coef_q, coef_k = terms[0], terms[1], terms[4], terms[5], terms[6], terms[7]
    c = contact_radius(theta, ctx[ELL])
    coef = (
        q * coef_q[0] + kappa * coef_k[0],
        q * coef_q[1] + kappa * coef_k[1],
        q * coef_q[2] + kappa * coef_k[2],
        q * coef_q[3] + kappa * coef_k[3],
    )
    return c + width, q * hm_q + kappa * hm_k, c, q * h1_q + kappa * h1_k, q, coef


# --------------------------------------------------------------------------- zeros
#: slots of the state of :func:`brent_advance`
_A, _B, _C, _FA, _FB, _FC, _PA, _PB, _PC, _D, _E = range(11)


@_jit
def brent_start(a, b, fa, fb, pa, pb):
    """The state of Brent's iteration (:func:`.._roots.brent_carry`) on the bracket ``[a, b]``."""
    st = np.empty(11)
    st[_A], st[_B], st[_C], st[_FA], st[_FB], st[_FC] = a, b, a, fa, fb, fa
    st[_PA], st[_PB], st[_PC], st[_D], st[_E] = pa, pb, pa, b - a, b - a
    return st


@_jit
def brent_advance(st, xtol, rtol):
    """One step of :func:`.._roots.brent_carry` from the top of its loop: ``(done, x)``; when not
    done the caller evaluates ``(f, payload)`` at ``x`` into ``st[_FB], st[_PB]``.  (The iteration
    is driven by its callers so that the inner width solve and the outer root solve share it
    without a recursion, which numba's cache cannot hold.)"""
    a, b, c, fa, fb, fc = st[_A], st[_B], st[_C], st[_FA], st[_FB], st[_FC]
    pa, pb, pc, d, e = st[_PA], st[_PB], st[_PC], st[_D], st[_E]
    if (fb > 0.0) == (fc > 0.0):
        c, fc, pc = a, fa, pa
        d = e = b - a
    if abs(fc) < abs(fb):
        a, b, c = b, c, b
        fa, fb, fc = fb, fc, fb
        pa, pb, pc = pb, pc, pb
    ab = abs(b)
    tol = 2.0 * EPS * ab + 0.5 * (xtol + rtol * ab)
    m = 0.5 * (c - b)
    done = abs(m) <= tol or fb == 0.0
    if not done:
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:
                p, q = 2.0 * m * s, 1.0 - s
            else:
                q, r = fa / fc, fb / fc
                p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0.0:
                q = -q
            else:
                p = -p
            if 2.0 * p < min(3.0 * m * q - abs(tol * q), abs(e * q)):
                e, d = d, p / q
            else:
                d = e = m
        else:
            d = e = m
        a, fa, pa = b, fb, pb
        b += d if abs(d) > tol else math.copysign(tol, m)
    st[_A], st[_B], st[_C], st[_FA], st[_FB], st[_FC] = a, b, c, fa, fb, fc
    st[_PA], st[_PB], st[_PC], st[_D], st[_E] = pa, pb, pc, d, e
    return done, b


@_jit
def _bracket_ok(fa, fb):
    """``(done at an end, valid)``: the checks at the top of :func:`.._roots.brent`."""
    if fa == 0.0 or fb == 0.0:
        return True, True
    return False, not (math.isnan(fa) or math.isnan(fb) or (fa > 0.0) == (fb > 0.0))


@_jit
def _value(kind, x, ctx, k, target):
    """``f(x)`` of the functions :func:`brent_kind` finds the zero of (none needs a width solve)."""
    if kind == CENTRE:
        return noncontact_state(x, ctx)[3]
    if kind == FLOOD:
        return flood_residual(x, ctx)
    if kind == WIDTH:
        return residual_at(k, math.exp(x), ctx)[0]
    return noncontact_state(x, ctx)[1] - target


@_jit
def brent_kind(kind, a, b, fa, fb, xtol, rtol, ctx, k, target):
    """:func:`.._roots.brent` on the function ``kind`` (:data:`CENTRE`, :data:`FLOOD`, :data:`WIDTH`,
    :data:`NC_HINF`): ``(root, ok)``; ``ok`` is False where the Python iteration raises (no sign
    change, NaN)."""
    at_end, valid = _bracket_ok(fa, fb)
    if at_end:
        return (a if fa == 0.0 else b), True
    if not valid:
        return b, False
    st = brent_start(a, b, fa, fb, math.nan, math.nan)
    for _ in range(200):
        done, x = brent_advance(st, xtol, rtol)
        if done:
            return x, True
        fx = _value(kind, x, ctx, k, target)
        if fx != fx:
            return x, False
        st[_FB] = fx
    return st[_B], True


@_jit
def brent_plain(kind, a, b, xtol, rtol, ctx, k, target):
    """:func:`.._roots.brent` ``(f, a, b)`` (the end values evaluated here): ``(root, ok)``."""
    fa = _value(kind, a, ctx, k, target)
    fb = _value(kind, b, ctx, k, target)
    return brent_kind(kind, a, b, fa, fb, xtol, rtol, ctx, k, target)


@_jit
def _bracket_from_flood(k, w_min, w_max, ctx):
    """:func:`.branches._bracket_from_flood`: ``(lo, hi, f_lo, f_hi, found)``."""
    hi = w_max
    f_hi = residual_at(k, w_max, ctx)[0]
    if f_hi >= 0.0:
        return 0.0, 0.0, 0.0, 0.0, False
    lo = 0.5 * hi
    f_lo = residual_at(k, lo, ctx)[0]
    while f_lo <= 0.0:
        hi, f_hi, lo = lo, f_lo, 0.5 * lo
        if lo < w_min:
            return 0.0, 0.0, 0.0, 0.0, False
        f_lo = residual_at(k, lo, ctx)[0]
    return lo, hi, f_lo, f_hi, True


@_jit
def _bracket_from_guess(k, guess, w_min, w_max, ctx):
    """:func:`.branches._bracket_from_guess`: ``(lo, hi, f_lo, f_hi, found)``."""
    w0 = min(max(guess, w_min), w_max)
    f0 = residual_at(k, w0, ctx)[0]
    if f0 == 0.0:
        return w0, w0, 0.0, 0.0, True
    up = f0 > 0.0
    ratio = 1.01
    for _ in range(8):
        w1 = w0 * ratio if up else w0 / ratio
        if w1 >= w_max or w1 <= w_min:
            return 0.0, 0.0, 0.0, 0.0, False
        f1 = residual_at(k, w1, ctx)[0]
        if (f1 < 0.0) == up or f1 == 0.0:
            if up:
                return w0, w1, f0, f1, True
            return w1, w0, f1, f0, True
        square = ratio * ratio
        w0, f0, ratio = w1, f1, square * square
    return 0.0, 0.0, 0.0, 0.0, False


@_jit
def contact_width(theta, ctx):
    """:func:`.branches.contact_width` from the guess in ``ctx`` (NaN: none): ``(w, ok)``, ``w``
    NaN where the drop floods (None in Python); the guess becomes ``w`` when one is found."""
    k = contact_constants(log_xc(theta), ctx)
    return contact_width_k(theta, k, ctx)


@_jit
def contact_width_k(theta, k, ctx):
    """:func:`contact_width` with the :func:`contact_constants` ``k`` of ``theta``."""
    ell = ctx[ELL]
    w_min, w_max = width_bounds(theta, ell)
    if w_max <= w_min:
        return math.nan, True
    guess = ctx[LAST]
    found = False
    lo = hi = f_lo = f_hi = 0.0
    if guess == guess:
        lo, hi, f_lo, f_hi, found = _bracket_from_guess(k, guess, w_min, w_max, ctx)
    if not found:
        lo, hi, f_lo, f_hi, found = _bracket_from_flood(k, w_min, w_max, ctx)
        if not found:
            return math.nan, True
    if f_lo == 0.0:
        w = lo
    else:
        y, ok = brent_kind(WIDTH, math.log(lo), math.log(hi), f_lo, f_hi, 1e-15, 8.9e-16, ctx, k, 0.0)
        if not ok:
            return math.nan, False
        w = math.exp(y)
    ctx[LAST] = w
    return w, True


@_jit
def hinf_width(theta, ctx):
    """:meth:`.structure.Model.hinf_width` on the contacting branch: ``(H_inf, w)`` (NaN, NaN where
    it floods or the solve failed, which sets ``ctx[FAIL]``).  The contact radius's terms are
    computed once for the width solve and the state (they are the same numbers)."""
    ell = ctx[ELL]
    w_min, w_max = width_bounds(theta, ell)
    if w_max <= w_min:
        return math.nan, math.nan
    k = contact_constants(log_xc(theta), ctx)
    w, ok = contact_width_k(theta, k, ctx)
    if not ok:
        ctx[FAIL] = 1.0
        return math.nan, math.nan
    if w != w:
        return math.nan, math.nan
    return contact_state_k(theta, k, w, ctx)[3], w


@_jit
def brent_contact(a, b, fa, fb, wa, wb, xtol, rtol, ctx, target):
    """:func:`.._roots.brent_carry` on ``H_inf - target`` along the contacting branch, the width of
    each state carried: ``(root, width, ok)``."""
    at_end, valid = _bracket_ok(fa, fb)
    if at_end:
        return (a, wa, True) if fa == 0.0 else (b, wb, True)
    if not valid:
        return b, wb, False
    st = brent_start(a, b, fa, fb, wa, wb)
    for _ in range(200):
        done, x = brent_advance(st, xtol, rtol)
        if done:
            return x, st[_PB], True
        h, w = hinf_width(x, ctx)
        if h != h:
            return x, w, False
        st[_FB], st[_PB] = h - target, w
    return st[_B], st[_PB], True


# a damaged cache entry is recompiled, and an entry compiled from other kernel source is stale
from ..._numba_cache import recover_damaged_entries  # noqa: E402

recover_damaged_entries(globals())
