"""A pure-Python Brent-Dekker root finder for cheap scalar functions.

``scipy.optimize.brentq`` wraps every evaluation in a NaN check through numpy,
which costs more than our closed-form branch functions themselves; this is the
same algorithm (Brent 1973, ``zeroin``) without that overhead, used on the hot
path of :func:`elastocap.statics.equilibria`.
"""

from __future__ import annotations

import math

EPS = 2.220446049250313e-16


def brent(
    f,
    a: float,
    b: float,
    *,
    xtol: float = 1e-15,
    rtol: float = 4 * EPS,
    maxiter: int = 200,
    fa: float | None = None,
    fb: float | None = None,
) -> float:
    """Root of ``f`` in ``[a, b]`` where ``f(a)`` and ``f(b)`` differ in sign.

    Raises ``ValueError`` if the bracket is not a sign change or ``f`` returns NaN.
    """
    fa = f(a) if fa is None else fa
    fb = f(b) if fb is None else fb
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if math.isnan(fa) or math.isnan(fb) or (fa > 0.0) == (fb > 0.0):
        raise ValueError("brent: f(a) and f(b) must be finite and of opposite signs")
    c, fc = a, fa
    d = e = b - a
    two_eps, copysign, _abs = 2.0 * EPS, math.copysign, abs  # locals: this loop is the hot path
    for _ in range(maxiter):
        if (fb > 0.0) == (fc > 0.0):
            c, fc = a, fa
            d = e = b - a
        if _abs(fc) < _abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        ab = _abs(b)
        tol = two_eps * ab + 0.5 * (xtol + rtol * ab)
        m = 0.5 * (c - b)
        if _abs(m) <= tol or fb == 0.0:
            return b
        if _abs(e) >= tol and _abs(fa) > _abs(fb):
            s = fb / fa
            if a == c:  # secant
                p, q = 2.0 * m * s, 1.0 - s
            else:  # inverse quadratic interpolation
                q, r = fa / fc, fb / fc
                p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0.0:
                q = -q
            else:
                p = -p
            if 2.0 * p < min(3.0 * m * q - _abs(tol * q), _abs(e * q)):
                e, d = d, p / q
            else:
                d = e = m
        else:
            d = e = m
        a, fa = b, fb
        b += d if _abs(d) > tol else copysign(tol, m)
        fb = f(b)
        if fb != fb:
            raise ValueError("brent: f returned NaN")
    return b


def newton_bracketed(
    f, df, a: float, b: float, fa: float, fb: float, *, xtol: float = 1e-15, rtol: float = 4 * EPS, maxiter: int = 100
) -> float:
    """Root of a monotone ``f`` on ``[a, b]`` (``f(a)``, ``f(b)`` of opposite signs) by Newton's
    method with the exact derivative ``df``, safeguarded by bisection.

    The bracket shrinks at every step, so the iteration cannot leave ``[a, b]``; steps that
    would, or that reduce ``|f|`` too slowly, are replaced by bisection.  Quadratic
    convergence needs ~5 iterations where Brent's method needs ~15 evaluations here.
    """
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if (fa > 0.0) == (fb > 0.0):
        raise ValueError("newton_bracketed: f(a) and f(b) must have opposite signs")
    if fa > 0.0:  # orient so that f(a) < 0 < f(b)
        a, b, fa, fb = b, a, fb, fa
    x = a - fa * (b - a) / (fb - fa)  # start from the secant point
    for _ in range(maxiter):
        fx = f(x)
        if fx == 0.0:
            return x
        if fx < 0.0:
            a = x
        else:
            b = x
        d = df(x)
        step = fx / d if d != 0.0 else math.inf
        x_new = x - step
        if not (min(a, b) < x_new < max(a, b)):
            x_new = 0.5 * (a + b)  # Newton left the bracket: bisect
        tol = 2.0 * EPS * abs(x_new) + 0.5 * (xtol + rtol * abs(x_new))
        if abs(x_new - x) <= tol or abs(b - a) <= tol:
            return x_new
        x = x_new
    raise RuntimeError(f"newton_bracketed: no convergence in {maxiter} iterations (bracket [{a!r}, {b!r}])")


def newton_fdf(
    fdf, a: float, b: float, fa: float, fb: float, *, xtol: float = 1e-15, rtol: float = 4 * EPS, maxiter: int = 100
) -> float:
    """:func:`newton_bracketed` with ``fdf(x) = (f(x), df(x))`` from one call: the same iterates,
    bit for bit, for a function whose value and slope share most of their arithmetic."""
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if (fa > 0.0) == (fb > 0.0):
        raise ValueError("newton_fdf: f(a) and f(b) must have opposite signs")
    if fa > 0.0:
        a, b, fa, fb = b, a, fb, fa
    x = a - fa * (b - a) / (fb - fa)
    two_eps, inf, _abs = 2.0 * EPS, math.inf, abs  # locals: this loop is the hot path
    for _ in range(maxiter):
        fx, d = fdf(x)
        if fx == 0.0:
            return x
        if fx < 0.0:
            a = x
        else:
            b = x
        x_new = x - (fx / d if d != 0.0 else inf)
        if not (a < x_new < b if a < b else b < x_new < a):
            x_new = 0.5 * (a + b)
        ax = _abs(x_new)
        tol = two_eps * ax + 0.5 * (xtol + rtol * ax)
        if _abs(x_new - x) <= tol or _abs(b - a) <= tol:
            return x_new
        x = x_new
    raise RuntimeError(f"newton_fdf: no convergence in {maxiter} iterations (bracket [{a!r}, {b!r}])")


def _sign(x: float) -> float:
    return (x > 0) - (x < 0)


def fminbound(f, a: float, b: float, *, xatol: float = 1e-5, maxiter: int = 500):
    """``(x, f(x))`` at a local minimum of ``f`` on ``[a, b]``: Brent's bounded method.

    The algorithm of ``scipy.optimize.minimize_scalar(method="bounded")`` (Brent 1973,
    ``fmin``: golden section with parabolic steps) in plain floats, step for step, so that the
    results are identical while ``equilibria`` does not pay the ~0.5 s import of
    ``scipy.optimize`` in a fresh process.
    """
    sqrt_eps = math.sqrt(2.2e-16)
    golden_mean = 0.5 * (3.0 - math.sqrt(5.0))
    fulc = a + golden_mean * (b - a)
    nfc, xf = fulc, fulc
    rat = e = 0.0
    x = xf
    fx = f(x)
    num = 1
    ffulc = fnfc = fx
    xm = 0.5 * (a + b)
    tol1 = sqrt_eps * abs(xf) + xatol / 3.0
    tol2 = 2.0 * tol1
    while abs(xf - xm) > (tol2 - 0.5 * (b - a)):
        golden = 1
        if abs(e) > tol1:  # parabolic fit
            golden = 0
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
                    rat = tol1 * (_sign(xm - xf) + ((xm - xf) == 0))
            else:
                golden = 1
        if golden:
            e = a - xf if xf >= xm else b - xf
            rat = golden_mean * e
        x = xf + (_sign(rat) + (rat == 0)) * max(abs(rat), tol1)
        fu = f(x)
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
        if num >= maxiter:
            break
    return xf, fx


def brent_carry(
    f,
    a: float,
    b: float,
    fa: float,
    fb: float,
    pa,
    pb,
    *,
    xtol: float = 1e-15,
    rtol: float = 4 * EPS,
    maxiter: int = 200,
):
    """:func:`brent` for ``f(x) = (value, payload)``: the same iterates, and the root's payload.

    ``pa, pb`` are the payloads of the bracket ends.  The payload travels with its point through
    the iteration, so the root comes back with the payload of the evaluation that produced it
    (for the sheet with bending: the annulus width of the state whose ``H_inf`` was the root's).
    """
    if fa == 0.0:
        return a, pa
    if fb == 0.0:
        return b, pb
    if math.isnan(fa) or math.isnan(fb) or (fa > 0.0) == (fb > 0.0):
        raise ValueError("brent: f(a) and f(b) must be finite and of opposite signs")
    c, fc, pc = a, fa, pa
    d = e = b - a
    two_eps, copysign, _abs = 2.0 * EPS, math.copysign, abs
    for _ in range(maxiter):
        if (fb > 0.0) == (fc > 0.0):
            c, fc, pc = a, fa, pa
            d = e = b - a
        if _abs(fc) < _abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
            pa, pb, pc = pb, pc, pb
        ab = _abs(b)
        tol = two_eps * ab + 0.5 * (xtol + rtol * ab)
        m = 0.5 * (c - b)
        if _abs(m) <= tol or fb == 0.0:
            return b, pb
        if _abs(e) >= tol and _abs(fa) > _abs(fb):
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
            if 2.0 * p < min(3.0 * m * q - _abs(tol * q), _abs(e * q)):
                e, d = d, p / q
            else:
                d = e = m
        else:
            d = e = m
        a, fa, pa = b, fb, pb
        b += d if _abs(d) > tol else copysign(tol, m)
        fb, pb = f(b)
        if fb != fb:
            raise ValueError("brent: f returned NaN")
    return b, pb
