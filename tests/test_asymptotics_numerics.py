"""The late-time dimple laws against the lubrication numerics (issue 4, eq:DimpleScaling).

Gamma = 10, H_inf = 2.5 (the paper's fig:ForceDynamics inset case), from the flat
start, on a mesh with extra cells at the neck xi = C_inf/R_M^inf.
"""

import numpy as np
import pytest

from elastocap.asymptotics import dimple_prediction, fit_power_law

GAMMA, HINF = 10.0, 2.5
#: Gaussian neck refinement (width in xi, relative density) of the dynamics mesh
NECK_WIDTH, NECK_FACTOR = 0.02, 30.0


def _run(t_end, cells):
    from elastocap import simulate
    from elastocap.dynamics import Mesh

    p = dimple_prediction(GAMMA, HINF)
    mesh = Mesh.graded(cells, neck=(p.c / p.r_m, NECK_WIDTH, NECK_FACTOR))
    res = simulate(GAMMA, HINF, t_end, mesh=mesh)
    assert res.status == "completed", res.message
    return p, np.asarray(res.t), np.asarray(res.force), np.asarray(res.h_center), np.asarray(res.h_min)


@pytest.fixture(scope="module")
def short_run():
    return _run(1e5, 240)


def test_dimple_height_and_neck_gap_short_horizon(short_run):
    p, t, force, hc, hmin = short_run
    late = t >= 1e4
    # prefactors of eq:DimpleScaling (A, alpha g_min from the Jones-Wilson solution)
    ratio_h0 = hc[late] / p.h_center(t[late])
    ratio_hmin = hmin[late] / p.h_min(t[late])
    assert np.all(np.abs(ratio_h0 - 1) < 0.03) and np.all(np.abs(ratio_hmin - 1) < 0.05)
    assert abs(ratio_h0[-1] - 1) < abs(ratio_h0[0] - 1)  # approaching the asymptote
    e0 = fit_power_law(t, hc, (1e4, 1e5))
    e1 = fit_power_law(t, hmin, (1e4, 1e5))
    assert abs(e0.exponent + 0.25) < 0.03
    assert abs(e1.exponent + 0.5) < 0.03
    # force still approaching F_inf from below, at the rate t^-1/4 times a shrinking factor
    scaled = (p.force_inf - force[late]) * t[late] ** 0.25
    assert np.all(np.diff(scaled) < 0) and np.all(scaled > p.f1)


def test_force_approach_short_horizon():
    from elastocap.asymptotics.compare import force_approach

    fa = force_approach(GAMMA, HINF, 1e4, cells=120)
    assert fa.status == "completed"
    np.testing.assert_allclose(fa.deficit, fa.deficit_fine + (fa.deficit_fine - fa.deficit_coarse) / 3)
    np.testing.assert_allclose(fa.error, fa.deficit - fa.prediction.f1 * fa.t**-0.25)
    late = fa.t >= 1e3
    assert np.all(np.abs(fa.h_center[late] / fa.prediction.h_center(fa.t[late]) - 1) < 0.06)
    # refinement moves the force towards the extrapolated value (fine closer than coarse)
    assert np.all(np.abs(fa.deficit_fine - fa.deficit)[late] < np.abs(fa.deficit_coarse - fa.deficit)[late])


@pytest.mark.slow
def test_force_converges_at_second_order():
    """(F_240 - F_120)/(F_480 - F_240) ~ 4 at t = 1e5 (justifies the Richardson factor 1/3)."""
    from elastocap.asymptotics.compare import force_approach

    a = force_approach(GAMMA, HINF, 1e5, cells=120)
    b = force_approach(GAMMA, HINF, 1e5, cells=240)
    ratio = (a.deficit_fine[-1] - a.deficit_coarse[-1]) / (b.deficit_fine[-1] - b.deficit_coarse[-1])
    assert 3.0 < ratio < 6.0
    # the two extrapolations agree to ~1 % of the deficit
    assert abs(a.deficit[-1] - b.deficit[-1]) < 0.03 * b.deficit[-1]


@pytest.mark.slow
def test_late_time_laws_to_1e7_with_mesh_extrapolation():
    """Exponents on [1e5, 1e7]; (F_inf - F) t^1/4 -> F1 with a residual ~ t^-1/4.

    F_inf - F(t) at t = 1e7 is ~1e-5, the size of the discretisation error of the force
    on 240 cells, so the force is Richardson-extrapolated from 240 and 480 cells
    (second-order scheme).  About 2.5 minutes on one core.
    """
    from elastocap.asymptotics.compare import force_approach

    fa = force_approach(GAMMA, HINF, 1e7, cells=240)
    assert fa.status == "completed"
    p, t = fa.prediction, fa.t
    for lo, hi in [(1e5, 1e6), (1e6, 1e7), (1e5, 1e7)]:
        assert abs(fit_power_law(t, fa.h_center, (lo, hi)).exponent + 0.25) < 0.03
        assert abs(fit_power_law(t, fa.h_min, (lo, hi)).exponent + 0.5) < 0.03
    resid = fa.deficit * t**0.25 - p.f1
    fit = fit_power_law(t, resid, (1e5, 1e7))
    assert abs(fit.exponent + 0.25) < 0.05
    # the paper's inset: F - (F_inf - F1 t^-1/4) is O(t^-1/2)
    assert abs(fit_power_law(t, fa.error, (1e5, 1e7)).exponent + 0.5) < 0.05
