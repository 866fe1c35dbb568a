"""Tests of the linear-stability growth rate (appendix Ap:LinStab)."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from elastocap.dynamics.linstab import (
    bvp_growth_rate,
    growth_rate,
    meniscus_conditions,
    spectral_modes,
)
from elastocap.statics import equilibria, fold_points


def _nc_state(gamma, rm):
    """Non-contacting closed form (independent of elastocap.statics): H_M, H_inf."""
    hm = (1.0 + math.sqrt(1.0 + math.pi**2 * gamma * rm**6)) / (2.0 * math.pi * rm**2)
    hinf = hm - gamma * rm**2 * math.log(rm) / hm
    return SimpleNamespace(gamma=gamma, hinf=hinf, r_m=rm, h_m=hm, c=0.0, contact=False)


def _profile(st, r):
    return st.h_m - st.gamma * (st.r_m**2 - r**2) / (2.0 * st.h_m)


@pytest.mark.parametrize(
    "gamma,hinf,expected",
    [(1.0, 5.0, -2.6e5), (10.0, 5.0, -20190.0)],  # DESIGN.md values
)
def test_design_values(gamma, hinf, expected):
    (eq,) = [e for e in equilibria(gamma, hinf) if not e.contact]
    sigma = growth_rate(eq)
    assert sigma == pytest.approx(expected, rel=0.01 if abs(expected) > 1e5 else 1e-4)


@pytest.mark.parametrize("gamma,hinf", [(1.0, 5.0), (10.0, 5.0), (100.0, 7.5), (1.0, 1.0), (3.0, 2.0)])
def test_bvp_and_spectral_agree(gamma, hinf):
    eqs = [e for e in equilibria(gamma, hinf) if not e.contact]
    assert eqs
    for eq in eqs:
        s_bvp = growth_rate(eq, method="bvp")
        s_spec = growth_rate(eq, method="spectral")
        assert s_spec == pytest.approx(s_bvp, rel=1e-6)


def test_sign_structure_three_equilibria():
    eqs = equilibria(100.0, 7.5)
    assert len(eqs) == 3
    small, middle, contacting = eqs
    assert not small.contact and not middle.contact and contacting.contact
    assert growth_rate(small) < 0.0
    assert growth_rate(middle) > 0.0
    assert growth_rate(middle, method="spectral") > 0.0
    assert small.stable and not middle.stable
    with pytest.raises(ValueError, match="contacting"):
        growth_rate(contacting)


def test_growth_rate_vanishes_at_the_fold():
    # sigma changes sign where dH_inf/dR_M = 0 along the non-contacting branch
    (fold,) = [f for f in fold_points(100.0) if f.branch == "non-contact"]
    rf = fold.r_m
    sig = [growth_rate(_nc_state(100.0, rf * (1 + d))) for d in (-0.02, -0.01, 0.01, 0.02)]
    assert sig[0] < sig[1] < 0.0 < sig[2] < sig[3]
    at_fold = growth_rate(_nc_state(100.0, rf))
    # linear through zero: |sigma(fold)| tiny compared with the slope times the offset
    assert abs(at_fold) < 1e-4 * abs(sig[2] - sig[1])
    assert abs(growth_rate(_nc_state(100.0, rf), method="spectral")) < 1e-4 * abs(sig[2] - sig[1])


def test_boundary_conditions_against_family_derivative():
    # f = dH/dR_M (Eulerian) along the static family: satisfies the volume and
    # curvature conditions and the slope condition up to -(dH_inf/dR_M)/(R log R)
    gamma, rm, h = 10.0, 0.4, 1e-5
    st, sp, sm = _nc_state(gamma, rm), _nc_state(gamma, rm + h), _nc_state(gamma, rm - h)
    r = np.linspace(0.0, rm, 2001)
    f = (_profile(sp, r) - _profile(sm, r)) / (2 * h)
    # derivatives of f at R_M from the exact quadratic profile (f is quadratic in R)
    c2 = (f[-1] - f[0]) / rm**2
    df, lap_f = 2 * c2 * rm, 4 * c2
    vol = np.trapezoid(r * f, r)
    dhinf = (sp.hinf - sm.hinf) / (2 * h)
    res = meniscus_conditions(st, f[-1], df, lap_f, vol)
    scale = 2 * gamma / st.h_m
    assert abs(res[0]) < 1e-6 * st.r_m * st.h_m
    assert res[1] == pytest.approx(-dhinf / (rm * math.log(rm)), rel=1e-6, abs=1e-8 * scale)
    assert abs(res[2]) < 1e-6 * scale


def test_kinematic_condition_holds_for_bvp_mode():
    # sigma = H_M^2 (lap f)'(Rbar)/Gamma was not imposed (volume was): check it
    (eq,) = [e for e in equilibria(10.0, 5.0) if not e.contact]
    sigma, sol = bvp_growth_rate(eq, full_output=True)
    q1 = sol.y[3, -1]  # Hbar^3 (lap_x f)_x at x = 1, scaled units
    sig_kin = eq.h_m**2 * q1 / eq.h_m**3 / (eq.gamma * eq.r_m**3)
    assert sig_kin == pytest.approx(sigma, rel=1e-5)


def test_spectral_convergence():
    (eq,) = [e for e in equilibria(1.0, 1.0) if not e.contact]
    ref = growth_rate(eq, method="bvp")
    errs = [abs(spectral_modes(eq, n)[0][0] - ref) / abs(ref) for n in (21, 25, 31)]
    assert errs[0] > errs[1] > errs[2] or errs[2] < 1e-9
    assert errs[0] < 1e-6 and errs[2] < 1e-8
    # second mode resolved too, and stable modes are ordered
    sig = spectral_modes(eq, 41)[0]
    assert np.all(np.diff(sig[:4]) < 0)


def test_matches_discrete_jacobian():
    dyn = pytest.importorskip("elastocap.dynamics")
    if not hasattr(dyn, "discrete_growth_rate"):
        pytest.skip("elastocap.dynamics.discrete_growth_rate not available")
    for gamma, hinf in [(10.0, 5.0), (100.0, 7.5)]:
        for eq in [e for e in equilibria(gamma, hinf) if not e.contact]:
            sd = dyn.discrete_growth_rate(eq, 200)
            assert sd == pytest.approx(growth_rate(eq), rel=1e-4)


def test_bad_input():
    with pytest.raises(ValueError, match="method"):
        growth_rate(_nc_state(1.0, 0.3), method="fd")
    with pytest.raises(ValueError, match="Equilibrium"):
        growth_rate(object())
    with pytest.raises(ValueError, match="r_m"):
        growth_rate(SimpleNamespace(gamma=1.0, hinf=1.0, r_m=1.2, h_m=1.0))
    with pytest.raises(ValueError, match="n"):
        spectral_modes(_nc_state(1.0, 0.3), 20)


@pytest.mark.parametrize(
    "gamma,hinf",
    [
        (1e-3, 94.86832980505136),  # weak meniscus coupling, sigma ~ -4e14
        (1e4, 57.326567532262025),  # middle branch with Hbar(0) ~ 0.1 H_M
        (1.0, 0.7535659294528739),  # R_M ~ 0.95, near flooding, Hbar(0) ~ 0.03 H_M
        (1e5, 150.3561700881818),
    ],
)
def test_extreme_parameters_both_methods_agree(gamma, hinf):
    eqs = [e for e in equilibria(gamma, hinf) if not e.contact]
    assert eqs
    for eq in eqs:
        s_bvp, s_spec = growth_rate(eq), growth_rate(eq, method="spectral")
        assert s_spec == pytest.approx(s_bvp, rel=1e-6)
        assert (s_bvp < 0) == eq.stable


def test_matches_decay_of_a_simulation():
    # independent: the lubrication solver relaxing from the flat start (Gamma = 1, H_inf = 1)
    from elastocap import simulate

    (eq,) = equilibria(1.0, 1.0)
    sigma = growth_rate(eq)
    times = np.linspace(0.5, 2.0, 31)
    res = simulate(1.0, 1.0, 2.0, times=times, rtol=1e-10, atol=1e-13)
    assert res.status == "completed"
    t, r_m = np.asarray(res.t), np.asarray(res.r_m)
    sel = (t >= 0.6) & (t <= 1.0)
    d = np.abs(r_m - r_m[-1])[sel]  # r_m(2) is converged to ~1e-11
    rate = np.polyfit(t[sel], np.log(d), 1)[0]
    assert rate == pytest.approx(sigma, rel=1e-3)
