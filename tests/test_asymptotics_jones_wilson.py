"""Tests of the Jones-Wilson similarity solution (appendix Ap:SimSoln)."""

import numpy as np
import pytest
from scipy.integrate import solve_bvp

from elastocap.asymptotics import jones_wilson, left_asymptote, similarity_constants


@pytest.fixture(scope="module")
def jw():
    return jones_wilson()


def _k_by_collocation(u0=1.0e5, z_right=60.0, tol=1e-10):
    """Independent k: collocation (solve_bvp) on a truncated, graded domain.

    Left (z = -u0): g, g', g'' from the one-term far-field form only (the
    logarithmic correction; no use of the module's second-order coefficients),
    whose error ~log^2(u0)/u0^2 in g' gives ~1e-8 in k at u0 = 1e5.  The
    far-right tail of g'' is added as the leading term 8/(5 k^3 z^5) of
    int g^-3 for g ~ k z^2/2.
    """
    ya = left_asymptote(u0, order=1)
    z = np.concatenate(
        [
            -np.geomspace(u0, 10.0, 300, endpoint=False),
            np.linspace(-10.0, 10.0, 200, endpoint=False),
            np.geomspace(10.0, z_right, 100),
        ]
    )
    guess = np.vstack([np.abs(z) + 1.0, np.tanh(z), 0.5 / (1 + z**2) + 0.6 * (1 + np.tanh(z))])

    def fun(x, y):
        return np.vstack([y[1], y[2], y[0] ** -3])

    def bc(a, b):
        return np.array([a[0] - ya[0], a[1] - ya[1], a[2] - ya[2]])

    sol = solve_bvp(fun, bc, z, guess, tol=tol, max_nodes=300000)
    assert sol.success, sol.message
    k = sol.y[2, -1]
    return k + 8.0 / (5.0 * k**3 * z_right**5)


def test_k_matches_paper_and_independent_collocation(jw):
    assert abs(jw.k - 1.21) < 0.005  # paper: k ~ 1.21
    assert abs(jw.A - 0.20) < 0.005  # paper: A ~ 0.20
    k2 = _k_by_collocation()
    assert abs(k2 - jw.k) / jw.k < 1e-6
    a2, _, _ = similarity_constants(k2)
    assert abs(a2 - jw.A) / jw.A < 1e-6


def test_left_expansion_is_second_order():
    # residual of g_uuu = -g^-3 for the two-term expansion decays like log^2(u)/u^2
    # (relative), one order faster than the one-term form (log(u)/u)
    for order, power in [(1, 1), (2, 2)]:
        rel = []
        for u in (1e2, 1e3):
            h = 1e-2 * u
            g = [left_asymptote(u + s * h, order=order)[2] for s in (-2, -1, 1, 2)]
            guuu = (g[0] - 8 * g[1] + 8 * g[2] - g[3]) / (12 * h)  # d/du of g_uu
            rel.append(abs(guuu * left_asymptote(u, order=order)[0] ** 3 + 1.0))
        slope = np.log10(rel[0] / rel[1])
        assert power - 0.4 < slope < power + 0.6


def test_k_independent_of_start_point_and_tolerance(jw):
    other = jones_wilson(u_start=3.0e3, z_end=80.0, rtol=1e-11)
    assert abs(other.k - jw.k) / jw.k < 1e-7
    a, _, _ = similarity_constants(other.k)
    assert abs(a - jw.A) / jw.A < 1e-7


def test_similarity_constants_satisfy_rescaled_problem(jw):
    # f = alpha g(eta/beta) solves f^3 f''' = A/16, f' -> -2A, f'' -> 1 (eq:simProb)
    a, al, be = jw.A, jw.alpha, jw.beta
    assert al**4 / be**3 == pytest.approx(a / 16.0, rel=1e-12)
    assert al / be == pytest.approx(2.0 * a, rel=1e-12)
    assert al * jw.k / be**2 == pytest.approx(1.0, rel=1e-12)
    assert a == pytest.approx((2.0**9 * jw.k) ** -0.25, rel=1e-14)


def test_residual_and_integral_identity(jw):
    z = np.linspace(-10.0, 10.0, 41)
    assert np.max(np.abs(jw.residual(z))) < 1e-7
    for z1, z2 in [(-5e3, -10.0), (-10.0, 10.0), (10.0, 150.0)]:
        jump, integral = jw.curvature_jump(z1, z2)
        assert jump == pytest.approx(integral, rel=1e-8, abs=1e-12)


def test_asymptotes(jw):
    # left: g' -> -1, g + z + log(-z)/2 -> c_left
    for u in (1e3, 1e4):
        g, gp, _ = jw(np.array([-u]), 0)[0], jw(-u, 1), jw(-u, 2)
        assert gp == pytest.approx(-1.0 + 0.5 / u, abs=5.0 * np.log(u) / u**2)
        assert g - u + 0.5 * np.log(u) == pytest.approx(jw.c_left, abs=5.0 * np.log(u) / u)
    # right: g'' -> k and g - (k z^2/2 + b z + d) -> 0 like z^-3
    for zz in (50.0, 100.0):
        assert jw(zz, 2) == pytest.approx(jw.k, abs=10.0 / zz**5)
        par = 0.5 * jw.k * zz**2 + jw.b_right * zz + jw.d_right
        assert abs(jw(zz) - par) < 10.0 / zz**3
    # normalised minimum at z = 0
    assert jw(0.0, 1) == pytest.approx(0.0, abs=1e-10)
    assert jw(0.0) == pytest.approx(jw.g_min, rel=1e-12)
    assert np.all(np.diff(jw.z) > 0) and np.all(jw.g > 0)


def test_bad_input():
    with pytest.raises(ValueError, match="u_start"):
        jones_wilson(u_start=10.0)
    with pytest.raises(ValueError, match="z_end"):
        jones_wilson(z_end=-1.0)
