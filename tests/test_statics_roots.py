"""The pure-Python Brent solver agrees with scipy's brentq and rejects bad brackets."""

import math

import pytest
from scipy.optimize import brentq as scipy_brentq

from elastocap.statics._roots import brent

CASES = [  # f, a, b, absolute tolerance on the root
    (lambda x: x**3 - 2 * x - 5, 2.0, 3.0, 1e-14),
    (lambda x: math.cos(x) - x, 0.0, 1.0, 1e-14),
    (lambda x: math.exp(x) - 1e-8, -30.0, 5.0, 1e-14),
    # triple root: f is below round-off within ~cbrt(eps) of it, so both solvers stop there
    (lambda x: (x - 1e-3) ** 3, -1.0, 1.0, 1e-5),
    (lambda x: math.log(x) + 40.0, 1e-30, 1.0, 1e-14),
]


@pytest.mark.parametrize("f,a,b,tol", CASES)
def test_matches_scipy(f, a, b, tol):
    ours = brent(f, a, b, xtol=1e-15)
    ref = scipy_brentq(f, a, b, xtol=1e-15, rtol=4 * 2.220446049250313e-16, maxiter=2000)
    assert ours == pytest.approx(ref, rel=1e-12, abs=tol)


def test_bad_bracket_and_nan():
    with pytest.raises(ValueError):
        brent(lambda x: x * x + 1, -1.0, 1.0)
    with pytest.raises(ValueError):
        brent(lambda x: math.nan, -1.0, 1.0)


def test_newton_bracketed_matches_brent_and_stays_in_the_bracket():
    from elastocap.statics._roots import newton_bracketed

    f, df = (lambda x: math.exp(x) - 1e-8), (lambda x: math.exp(x))
    seen = []
    root = newton_bracketed(lambda x: (seen.append(x), f(x))[1], df, -30.0, 5.0, f(-30.0), f(5.0))
    assert root == pytest.approx(math.log(1e-8), rel=1e-14)
    assert all(-30.0 <= x <= 5.0 for x in seen) and len(seen) < 40
    with pytest.raises(ValueError):
        newton_bracketed(f, df, 0.0, 1.0, f(0.0), f(1.0))
