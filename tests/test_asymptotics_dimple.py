"""Tests of the dimple-drainage predictions (Ap:Force Evolution) and power-law fits."""

import math

import numpy as np
import pytest
from scipy.optimize import fsolve

from elastocap.asymptotics.dimple import (
    contact_jacobian,
    contact_residuals,
    dimple_prediction,
    fit_power_law,
    paper_matrix,
)
from elastocap.statics import equilibria

POINTS = [(10.0, 2.5), (100.0, 5.0), (100.0, 7.5)]


def _paper_contact_equations(x, gamma, hinf, v):
    """eq:ContactCondition, eq:ContactGrad, eq:DimpleContactVol exactly as printed."""
    r, h, c = x
    return [
        h - gamma / (2 * h) * (r**2 - c**2 + 2 * c**2 * math.log(c / r)),
        hinf - (h - gamma / h * (r**2 - c**2) * math.log(r)),
        1 - v - math.pi * gamma / h * ((r**4 - c**4) / 4 + c**2 * r**2 * math.log(c / r)),
    ]


def _resolve(gamma, hinf, v, x0):
    sol, info, ier, msg = fsolve(_paper_contact_equations, x0, args=(gamma, hinf, v), xtol=1e-15, full_output=True)
    # ier == 3: "no further improvement" at xtol ~ machine precision is fine if converged
    assert ier in (1, 3), msg
    assert np.max(np.abs(_paper_contact_equations(sol, gamma, hinf, v))) < 1e-13
    return sol


@pytest.mark.parametrize("gamma,hinf", POINTS)
def test_f1_by_resolving_with_reduced_volume(gamma, hinf):
    p = dimple_prediction(gamma, hinf)
    x0 = np.array([p.r_m, p.h_m, p.c])
    eps = 1e-5
    xp = _resolve(gamma, hinf, +eps, x0)
    xm = _resolve(gamma, hinf, -eps, x0)
    dx_dv = (xp - xm) / (2 * eps)

    def force(x):  # the contacting form of eq:AdhesForce (equal to the log form via eq:ContactGrad)
        return 2 * math.pi * (x[0] ** 2 - x[2] ** 2) / x[1]

    df_dv = (force(xp) - force(xm)) / (2 * eps)
    assert -df_dv * p.v_coef == pytest.approx(p.f1, rel=1e-6)
    np.testing.assert_allclose(dx_dv * p.v_coef, [p.d_r_m, p.d_h_m, p.d_c], rtol=1e-6)
    assert force(x0) == pytest.approx(p.force_inf, rel=1e-10)


@pytest.mark.parametrize("gamma,hinf", POINTS)
def test_paper_matrix_gives_same_corrections(gamma, hinf):
    p = dimple_prediction(gamma, hinf)
    m = paper_matrix(p.r_m, p.h_m, p.c, gamma, hinf)
    x = np.linalg.solve(m, [0.0, 0.0, -p.h_m * p.v_coef])
    np.testing.assert_allclose(x, [p.d_r_m, p.d_h_m, p.d_c], rtol=1e-10)


def test_jacobian_against_complex_free_differences():
    p = dimple_prediction(10.0, 2.5)
    x = np.array([p.r_m, p.h_m, p.c])
    jac = contact_jacobian(x, 10.0, 2.5, 0.01)
    num = np.empty((3, 3))
    for j in range(3):
        h = 1e-6 * x[j]
        e = np.zeros(3)
        e[j] = h
        num[:, j] = (contact_residuals(x + e, 10.0, 2.5, 0.01) - contact_residuals(x - e, 10.0, 2.5, 0.01)) / (2 * h)
    np.testing.assert_allclose(jac, num, rtol=1e-7, atol=1e-8)


def test_prefactors_follow_from_similarity_solution():
    p = dimple_prediction(100.0, 5.0)
    (eq,) = [e for e in equilibria(100.0, 5.0) if e.contact]
    assert p.c == eq.c and p.suction == pytest.approx(2.0 / eq.h_m)
    # V_dimple = pi C^2 H_0 / 2 (parabolic dimple) and eq:DimpleVol agree
    assert p.v_coef == pytest.approx(0.5 * math.pi * p.c**2 * p.h0_coef, rel=1e-14)
    # neck: H = C Pi^-1/2 t^-1/2 alpha g(eta/beta); its far-left slope is -2 H_0/C
    slope_coef = p.hmin_coef / p.g_min * (-1.0) / p.width_coef  # d H / d X per t^-1/4
    assert slope_coef == pytest.approx(-2.0 * p.h0_coef / p.c, rel=1e-12)
    # and its far-right curvature is Gamma Pi
    curv = p.hmin_coef / p.g_min * p.k / p.width_coef**2  # per t^0
    assert curv == pytest.approx(p.gamma * p.suction, rel=1e-12)
    t = np.array([1e4, 1e6])
    assert np.all(p.force(t) < p.force_inf) == (p.f1 > 0)
    assert p.volume(1e4) == pytest.approx(p.v_coef / 10.0)


def test_non_contacting_point_rejected():
    with pytest.raises(ValueError, match="contacting"):
        dimple_prediction(1.0, 5.0)
    with pytest.raises(ValueError, match="gamma"):
        dimple_prediction(-1.0, 5.0)


def test_fit_power_law_exact_and_noisy():
    t = np.geomspace(1e3, 1e7, 60)
    fit = fit_power_law(t, 3.0 * t**-0.25, (1e4, 1e7))
    assert fit.exponent == pytest.approx(-0.25, abs=1e-12)
    assert fit.prefactor == pytest.approx(3.0, rel=1e-10)
    assert fit.stderr < 1e-10 and fit.t_range[0] >= 1e4
    rng = np.random.default_rng(1)
    sigma = 0.05
    z = []
    for _ in range(200):
        y = 0.1 * t**-0.5 * np.exp(sigma * rng.standard_normal(t.size))
        f = fit_power_law(t, y)
        z.append((f.exponent + 0.5) / f.stderr)
    z = np.asarray(z)
    # standardised errors ~ N(0,1): stderr is calibrated
    assert abs(z.mean()) < 0.3 and 0.8 < z.std() < 1.2
    # theoretical stderr of the slope
    lt = np.log(t)
    assert f.stderr == pytest.approx(sigma / math.sqrt(np.sum((lt - lt.mean()) ** 2)), rel=0.3)


def test_fit_power_law_bad_input():
    t = np.array([1.0, 2.0, 3.0, 4.0])
    with pytest.raises(ValueError, match="t_range"):
        fit_power_law(t, t, (10.0, 20.0))
    with pytest.raises(ValueError, match="t_range"):
        fit_power_law(t, t, (3.0, 1.0))
    with pytest.raises(ValueError, match="positive"):
        fit_power_law(t, -t)
    with pytest.raises(ValueError, match="same length"):
        fit_power_law(t, t[:2])
