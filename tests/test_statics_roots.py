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
