"""The sharp piece structure (``W = 0``) of many ``Gamma`` at once, compiled.

:func:`.structure.structure` cuts the equilibrium curve at fixed ``Gamma`` into monotone pieces
between its folds (Brent's method on the exact ``dH_inf/dp`` from the bracket of
:func:`.structure._noncontact_folds` / :func:`.structure._sharp_contact_folds`, one bounded
maximisation just above the cusp) and its flooding point (bracketed Newton,
:func:`.structure.contact_flood_parameter`).  About 85 us of Python per ``Gamma``: a sweep over
a million distinct ``Gamma`` would spend a minute and a half there.  :func:`sharp_tables` runs
the same algorithms -- the same brackets, iterations and stopping rules, the arithmetic of
:mod:`.grid_kernels` -- compiled, and writes the piece tables that
:func:`.grid_kernels.solve_points` reads; the tests check them against
:func:`.structure.structure` piece by piece, bit for bit.

The adhesive structure (``W > 0``: a sampled scan of the contacting branch with pair detection
and force comparisons at folds) stays in Python (:func:`.structure._adhesive_structure`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import grid_kernels as gk
from .structure import CONTACT_END_OFFSET, CUSP_GAMMA_BELOW, FOLD_XTOL, NC_SAMPLE_MIN

__all__ = ["sharp_tables", "sharp_row", "WIDTH"]

#: at most two folds on the non-contacting branch and one on the contacting one: five pieces
WIDTH = 5
EPS = gk.EPS
XTOL, RTOL = gk.XTOL, gk.RTOL
#: a fold that could not be located (Brent's method met a NaN; never observed)
FAILED = 1

_jit = njit(cache=True, error_model="numpy")


@_jit
def _slope(code, x, gamma):
    return gk.nc_dhinf(x, gamma) if code == gk.NONCONTACT else gk.sharp_dhinf(x, gamma)


@_jit
def brent(code, gamma, a, b, xtol, rtol):
    """Zero of ``dH_inf/dp`` on ``[a, b]``: :func:`._roots.brent`, step for step.  ``(x, ok)``."""
    fa = _slope(code, a, gamma)
    fb = _slope(code, b, gamma)
    if fa == 0.0:
        return a, True
    if fb == 0.0:
        return b, True
    if math.isnan(fa) or math.isnan(fb) or (fa > 0.0) == (fb > 0.0):
        return b, False
    c, fc = a, fa
    d = e = b - a
    for _ in range(200):
        if (fb > 0.0) == (fc > 0.0):
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        ab = abs(b)
        tol = 2.0 * EPS * ab + 0.5 * (xtol + rtol * ab)
        m = 0.5 * (c - b)
        if abs(m) <= tol or fb == 0.0:
            return b, True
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
        a, fa = b, fb
        b += d if abs(d) > tol else math.copysign(tol, m)
        fb = _slope(code, b, gamma)
        if math.isnan(fb):
            return b, False
    return b, True


@_jit
def _sign(x):
    """``(x > 0) - (x < 0)`` of :func:`._roots._sign`, plus 1 at ``x == 0`` (the rounding of fminbound's steps)."""
    if x > 0.0:
        return 1.0
    return 1.0 if x == 0.0 else -1.0


@_jit
def max_nc_slope(gamma, a, b, xatol):
    """``(x, -dH_inf/dR_M)`` at the maximum of ``dH_inf/dR_M`` on ``[a, b]``: :func:`._roots.fminbound`."""
    sqrt_eps = math.sqrt(2.2e-16)
    golden_mean = 0.5 * (3.0 - math.sqrt(5.0))
    fulc = a + golden_mean * (b - a)
    nfc, xf = fulc, fulc
    rat = e = 0.0
    x = xf
    fx = -gk.nc_dhinf(x, gamma)
    num = 1
    ffulc = fnfc = fx
    xm = 0.5 * (a + b)
    tol1 = sqrt_eps * abs(xf) + xatol / 3.0
    tol2 = 2.0 * tol1
    while abs(xf - xm) > (tol2 - 0.5 * (b - a)):
        golden = True
        if abs(e) > tol1:
            golden = False
            r = (xf - nfc) * (fx - ffulc)
            q = (xf - fulc) * (fx - fnfc)
            p = (xf - fulc) * q - (xf - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            r = e
            e = rat
            if (abs(p) < abs(0.5 * q * r)) and (p > q * (a - xf)) and (p < q * (b - xf)):
                rat = (p + 0.0) / q
                x = xf + rat
                if ((x - a) < tol2) or ((b - x) < tol2):
                    rat = tol1 * _sign(xm - xf)
            else:
                golden = True
        if golden:
            e = a - xf if xf >= xm else b - xf
            rat = golden_mean * e
        x = xf + _sign(rat) * max(abs(rat), tol1)
        fu = -gk.nc_dhinf(x, gamma)
        num += 1
        if fu <= fx:
            if x >= xf:
                a = xf
            else:
                b = xf
            fulc, ffulc = nfc, fnfc
            nfc, fnfc = xf, fx
            xf, fx = x, fu
        else:
            if x < xf:
                a = x
            else:
                b = x
            if (fu <= fnfc) or (nfc == xf):
                fulc, ffulc = nfc, fnfc
                nfc, fnfc = x, fu
            elif (fu <= ffulc) or (fulc == xf) or (fulc == nfc):
                fulc, ffulc = x, fu
        xm = 0.5 * (a + b)
        tol1 = sqrt_eps * abs(xf) + xatol / 3.0
        tol2 = 2.0 * tol1
        if num >= 500:
            break
    return xf, fx


@_jit
def _log_g(s, target):
    u, a, b = gk.contact_ab(s)
    lu = math.log(u)
    return math.log(a) - 2.0 * math.log(b) - target, 2.0 * s * (lu / a - (1.0 - u + lu) / b)


@_jit
def flood_parameter(gamma):
    """``s`` where the sharp contacting branch floods: :func:`.structure.contact_flood_parameter`."""
    target = math.log(2.0 * gk.PI2 * gamma)
    a, b = 0.0, 1.0 - 1e-12
    u, aa, bb = gk.contact_ab(b)
    fa, fb = math.log(16.0) - target, math.log(aa) - 2.0 * math.log(bb) - target
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if fa > 0.0:
        a, b, fa, fb = b, a, fb, fa
    x = a - fa * (b - a) / (fb - fa)
    for _ in range(gk.MAXITER):
        fx, d = _log_g(x, target)
        if fx == 0.0:
            return x
        if fx < 0.0:
            a = x
        else:
            b = x
        x_new = x - (fx / d if d != 0.0 else math.inf)
        if not (min(a, b) < x_new < max(a, b)):
            x_new = 0.5 * (a + b)
        tol = 2.0 * EPS * abs(x_new) + 0.5 * (XTOL + RTOL * abs(x_new))
        if abs(x_new - x) <= tol or abs(b - a) <= tol:
            return x_new
        x = x_new
    return math.nan


@_jit
def _folds(code, lo, hi, gamma, out):
    """Folds on one branch into ``out``: ``(count, first sign, last sign, ok)`` (the folds of
    :func:`.structure._noncontact_folds` or :func:`.structure._sharp_contact_folds`)."""
    if code == gk.NONCONTACT:
        a, b = hi * NC_SAMPLE_MIN, hi
    else:
        a, b = lo + CONTACT_END_OFFSET * (hi - lo), hi - CONTACT_END_OFFSET * (hi - lo)
    d_lo, d_hi = _slope(code, a, gamma), _slope(code, b, gamma)
    n, ok = 0, True
    if code == gk.NONCONTACT and d_lo < 0.0 < d_hi or code != gk.NONCONTACT and d_lo * d_hi < 0.0:
        out[0], ok = brent(code, gamma, a, b, FOLD_XTOL, RTOL)
        n = 1
    elif code == gk.NONCONTACT and d_lo < 0.0 and d_hi < 0.0 and gamma > CUSP_GAMMA_BELOW:
        x_max, f_min = max_nc_slope(gamma, a, hi, 1e-14)
        if -f_min > 0.0:
            out[0], ok0 = brent(code, gamma, a, x_max, FOLD_XTOL, RTOL)
            out[1], ok1 = brent(code, gamma, x_max, hi, FOLD_XTOL, RTOL)
            n, ok = 2, ok0 and ok1
    return n, math.copysign(1.0, d_lo), math.copysign(1.0, d_hi), ok


@_jit
def sharp_row(gamma, row):
    """The pieces of :func:`.structure.structure` ``(gamma, 0)`` into ``row`` (:data:`WIDTH` x 8:
    code, p_lo, p_hi, h_lo, h_hi, lo_open, hi_open, stable; :func:`.structure._sharp_structure`,
    step for step).  Returns ``(number of pieces, status)``."""
    folds = np.empty(2)
    edges = np.empty(4)
    r_on = (8.0 / (gk.PI2 * gamma)) ** (1.0 / 6.0)
    n_branches = 1 if r_on >= 1.0 else 2
    unstable, prev_sign, n, status = False, -1.0, 0, 0
    for k in range(n_branches):
        cd = gk.NONCONTACT if k == 0 else gk.SHARP
        lo = 0.0
        if cd == gk.NONCONTACT:
            hi, flood_end = (1.0, True) if n_branches == 1 else (r_on, False)
        else:
            hi, flood_end = flood_parameter(gamma), True
        nf, s_first, s_last, ok = _folds(cd, lo, hi, gamma, folds)
        if not ok or hi != hi:
            status = FAILED
        if s_first != prev_sign and s_first != 0.0:
            unstable = not unstable  # an extremum exactly at the junction of the branches
        edges[0] = lo
        for f in range(nf):
            edges[f + 1] = folds[f]
        edges[nf + 1] = hi
        h_prev = math.inf if cd == gk.NONCONTACT else gk.hinf_at(cd, lo, gamma, 0.0)
        for e in range(nf + 1):
            h_next = gk.hinf_at(cd, edges[e + 1], gamma, 0.0)
            row[n, 0], row[n, 1], row[n, 2], row[n, 3], row[n, 4] = cd, edges[e], edges[e + 1], h_prev, h_next
            row[n, 5], row[n, 6], row[n, 7] = 0.0, 1.0 if flood_end and e == nf else 0.0, 0.0 if unstable else 1.0
            n += 1
            h_prev = h_next
            if e < nf:
                unstable = not unstable
        prev_sign = s_last if s_last != 0.0 else prev_sign
    return n, status


@njit(cache=True, error_model="numpy")
def sharp_tables(gammas, code, p_lo, p_hi, h_lo, h_hi, lo_open, hi_open, stable, n_pieces, status):
    """Piece tables of :func:`.structure.structure` ``(gamma, 0)`` for each of ``gammas`` (rows of
    width :data:`WIDTH`; :func:`sharp_row` each)."""
    row = np.zeros((WIDTH, 8))
    for j in range(gammas.shape[0]):
        n, status[j] = sharp_row(gammas[j], row)
        for k in range(n):
            code[j, k], p_lo[j, k], p_hi[j, k] = int(row[k, 0]), row[k, 1], row[k, 2]
            h_lo[j, k], h_hi[j, k] = row[k, 3], row[k, 4]
            lo_open[j, k], hi_open[j, k], stable[j, k] = row[k, 5] != 0.0, row[k, 6] != 0.0, row[k, 7] != 0.0
        n_pieces[j] = n


# a damaged cache entry is recompiled, and an entry compiled from other kernel source is stale
from .._numba_cache import recover_damaged_entries  # noqa: E402

recover_damaged_entries(globals())
