"""The late-time dimple laws against the lubrication numerics (eq:DimpleScaling).

Gamma = 10, H_inf = 2.5 (the paper's fig:ForceDynamics inset case), from the flat start, on
the default mesh (graded, with a band at the neck xi = C_inf/R_M^inf) whose refinement follows
the neck (``adapt="follow"``), on n, 2n and 4n cells (``force_approach(levels=3)``).

The default-suite test runs to t = 1e5 on 120/240/480 cells (~8 s); the slow tests run
to t = 1e7 on 160/320/640 cells (about 1.5 minutes, one shared fixture).
"""

import numpy as np
import pytest

from elastocap.asymptotics import fit_power_law
from elastocap.asymptotics.compare import force_approach
from elastocap.dynamics.remesh import FOLLOW_CELLS, FOLLOW_FRACTION

GAMMA, HINF = 10.0, 2.5


def _neck_cells_ok(fa):
    """The neck (H < 2 H_min) kept its share of the cells on every mesh to the end."""
    return all(c >= 0.6 * max(FOLLOW_CELLS, FOLLOW_FRACTION * n) for c, n in zip(fa.neck_cells, fa.levels))


@pytest.fixture(scope="module")
def short():
    return force_approach(GAMMA, HINF, 1e5, cells=120, levels=3)


def test_short_horizon_exponents_and_mesh_convergence(short):
    fa = short
    assert fa.status == "completed" and fa.levels == (120, 240, 480)
    assert _neck_cells_ok(fa)
    p, t = fa.prediction, fa.t
    # exponents of eq:DimpleScaling, loosely at this horizon
    e0 = fit_power_law(t, fa.h_center, (1e4, 1e5)).exponent
    e1 = fit_power_law(t, fa.h_min, (1e4, 1e5)).exponent
    assert abs(e0 + 0.25) < 0.03 and abs(e1 + 0.5) < 0.03
    # prefactors (A, alpha g_min from the Jones-Wilson solution), approached from the numerics
    late = t >= 1e4
    assert np.all(np.abs(fa.h_center[late] / p.h_center(t[late]) - 1) < 0.03)
    assert np.all(np.abs(fa.h_min[late] / p.h_min(t[late]) - 1) < 0.05)
    # second-order mesh convergence of F_inf - F: successive differences shrink by ~4 ...
    ratio = fa.convergence_ratio[late]
    assert np.all((3.3 < ratio) & (ratio < 4.7)), ratio
    # ... so the extrapolations from (n, 2n) and (2n, 4n) agree far better than the raw runs
    raw = np.abs(fa.deficits[2] - fa.deficits[1]) / fa.deficit
    ext = np.abs(fa.extrapolated_coarse - fa.deficit) / fa.deficit
    assert np.all(ext[late] < 0.1 * raw[late]) and np.all(ext[late] < 2e-3)
    # force still approaching F_inf from below at the rate t^-1/4 times a shrinking factor
    scaled = fa.deficit[late] * t[late] ** 0.25
    assert np.all(np.diff(scaled) < 0) and np.all(scaled > p.f1)
    np.testing.assert_allclose(fa.deficit, fa.deficit_fine + (fa.deficit_fine - fa.deficit_coarse) / 3)
    np.testing.assert_allclose(fa.error, fa.deficit - p.f1 * t**-0.25)


def test_force_approach_rejects_bad_levels():
    with pytest.raises(ValueError, match="levels"):
        force_approach(GAMMA, HINF, 10.0, cells=40, levels=4)
    with pytest.raises(ValueError, match="cells"):
        force_approach(GAMMA, HINF, 10.0, cells=10)


@pytest.fixture(scope="module")
def long():
    fa = force_approach(GAMMA, HINF, 1e7, cells=160, levels=3)
    assert fa.status == "completed"
    return fa


@pytest.mark.slow
def test_late_time_exponents_to_1e7(long):
    """H(0) ~ t^-1/4 and H_min ~ t^-1/2 (eq:DimpleScaling) within 0.03 on [1e5, 1e7]."""
    t = long.t
    for lo, hi in [(1e5, 1e6), (1e6, 1e7), (1e5, 1e7)]:
        assert abs(fit_power_law(t, long.h_center, (lo, hi)).exponent + 0.25) < 0.03
        assert abs(fit_power_law(t, long.h_min, (lo, hi)).exponent + 0.5) < 0.03


@pytest.mark.slow
def test_force_deficit_tends_to_f1_with_residual_t_quarter(long):
    """(F_inf - F) t^1/4 -> F1 (eq:algFdecay) with a residual ~ t^-1/4; inset error ~ t^-1/2."""
    p, t = long.prediction, long.t
    resid = long.deficit * t**0.25 - p.f1
    assert np.all(resid[t >= 1e5] > 0)
    fit = fit_power_law(t, resid, (1e5, 1e7))
    assert abs(fit.exponent + 0.25) < 0.05
    assert abs(fit_power_law(t, long.error, (1e5, 1e7)).exponent + 0.5) < 0.05


@pytest.mark.slow
def test_mesh_convergence_at_1e7(long):
    """At t = 1e7 (H_min ~ 1.3e-5, neck ~ 1e-3 wide) the force converges at second order on
    n, 2n, 4n and the extrapolated F_inf - F changes by < 1e-3 (relative) from (n, 2n) to
    (2n, 4n); the neck keeps its cells (no spurious closure)."""
    k = -1
    assert long.t[k] == pytest.approx(1e7)
    assert 3.3 < long.convergence_ratio[k] < 4.7
    change = abs(long.extrapolated_coarse[k] - long.deficit[k]) / long.deficit[k]
    assert change < 1e-3, change
    assert _neck_cells_ok(long), long.neck_cells
