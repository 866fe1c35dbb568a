"""A pure-Python Brent-Dekker root finder for cheap scalar functions.

``scipy.optimize.brentq`` wraps every evaluation in a NaN check through numpy,
which costs more than our closed-form branch functions themselves; this is the
same algorithm (Brent 1973, ``zeroin``) without that overhead, used on the hot
path of :func:`elastocap.statics.equilibria`.
"""

from __future__ import annotations

import math

EPS = 2.220446049250313e-16


def brent(f, a: float, b: float, *, xtol: float = 1e-15, rtol: float = 4 * EPS, maxiter: int = 200,
          fa: float | None = None, fb: float | None = None) -> float:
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
    for _ in range(maxiter):
        if (fb > 0.0) == (fc > 0.0):
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 2.0 * EPS * abs(b) + 0.5 * (xtol + rtol * abs(b))
        m = 0.5 * (c - b)
        if abs(m) <= tol or fb == 0.0:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):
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
            if 2.0 * p < min(3.0 * m * q - abs(tol * q), abs(e * q)):
                e, d = d, p / q
            else:
                d = e = m
        else:
            d = e = m
        a, fa = b, fb
        b += d if abs(d) > tol else math.copysign(tol, m)
        fb = f(b)
        if math.isnan(fb):
            raise ValueError("brent: f returned NaN")
    return b
