"""Whole-run checks of elastocap.dynamics.simulate against statics, linear stability and itself."""

import numpy as np
import pytest

from elastocap.dynamics import Jump, Mesh, Ramp, Result, discrete_equilibrium, discrete_growth_rate, load, simulate
from elastocap.dynamics.discretization import ControlValues, Discretization
from elastocap.statics import equilibria


@pytest.fixture(scope="module")
def run_g1():
    return simulate(1.0, 5.0, 1e-2)


@pytest.fixture(scope="module")
def run_contact():
    return simulate(100.0, 5.0, 1e4, film=0)  # the paper's sharp model (fig:DynamicForce b)


def test_noncontacting_run_reaches_static_equilibrium(run_g1):
    r = run_g1
    eq = [e for e in equilibria(1.0, 5.0) if e.stable][0]
    assert r.status == "completed" and r.success
    assert abs(r.force[-1] / eq.force - 1) < 1e-5
    assert abs(r.r_m[-1] / eq.r_m - 1) < 1e-5
    assert abs(r.h_m[-1] / eq.h_m - 1) < 1e-5
    assert np.max(np.abs(r.volume_error)) < 1e-10
    # flat start: R_M(0) = 1/sqrt(pi H_inf); a flat membrane pulls nothing at the clamp
    assert np.isclose(r.r_m[0], 1 / np.sqrt(5 * np.pi), rtol=1e-14)
    assert r.force[0] == 0.0 and r.force[1] > 0
    assert r.stats["nsteps"] < 400 and r.stats["njev"] < 100


def test_late_decay_rate_matches_discrete_growth_rate():
    """F - F_inf ~ exp(sigma t) with sigma the leading eigenvalue of the linearised scheme."""
    g, h = 10.0, 5.0
    eq = equilibria(g, h)[0]
    mesh = Mesh.graded(80)
    sigma = discrete_growth_rate(eq, mesh=mesh)
    assert -2.1e4 < sigma < -1.9e4  # DESIGN.md: -20190 at Gamma = 10
    disc = Discretization(mesh, g)
    at = ControlValues(g, h)
    y = discrete_equilibrium(disc, at, disc.state_from_profile(eq.r_m, eq.profile, at))
    f_inf = disc.diagnostics(y, at)["force"]
    r = simulate(g, h, 1e-3, mesh=mesh, times=np.geomspace(1e-6, 1e-3, 300), rtol=1e-10, atol=1e-14, film=0)
    dF = np.abs(r.force - f_inf) / f_inf
    ok = (dF < 1e-4) & (dF > 1e-7)
    assert ok.sum() > 5
    rate = np.polyfit(r.t[ok], np.log(dF[ok]), 1)[0]
    assert abs(rate / sigma - 1) < 0.01


def test_discrete_growth_rate_converges_to_bvp():
    eq = equilibria(1.0, 5.0)[0]
    s = [discrete_growth_rate(eq, n) for n in (40, 80, 160)]
    order = np.log2((s[0] - s[1]) / (s[1] - s[2]))
    assert 1.7 < order < 2.5
    try:
        from elastocap.dynamics import growth_rate
    except (ImportError, AttributeError):
        pytest.skip("linstab BVP not available")
    assert abs(s[2] / growth_rate(eq) - 1) < 1e-3


def test_contacting_run_drains_dimple(run_contact):
    r = run_contact
    eq = [e for e in equilibria(100.0, 5.0) if e.stable][0]
    assert eq.contact and r.status == "completed"
    assert np.min(r.h_min) > 0 and np.all(r.h > 0)
    late = r.t > 10
    assert np.all(np.diff(r.h_min[late]) < 0)  # neck keeps closing
    assert np.all(np.diff(r.force[late]) > 0)  # force approaches F_inf from below
    assert abs(r.force[-1] / eq.force - 1) < 5e-3
    assert abs(r.r_m[-1] / eq.r_m - 1) < 5e-3
    # neck at the static contact radius, closing like t^(-1/2) (eq:DimpleScaling)
    k = np.argmin(r.h[-1])
    assert abs(r.xi[k] * r.r_m[-1] / eq.c - 1) < 0.02
    i, j = np.searchsorted(r.t, [1e3, 1e4])
    slope = np.log(r.h_min[j] / r.h_min[i]) / np.log(r.t[j] / r.t[i])
    assert -0.6 < slope < -0.4
    assert np.max(np.abs(r.volume_error)) < 1e-10


def test_force_at_t1_converges_at_second_order():
    F = [
        simulate(100.0, 5.0, 1.0, mesh=Mesh.graded(n), times=[1.0], rtol=1e-9, atol=1e-13).force[-1]
        for n in (40, 80, 160)
    ]
    order = np.log2((F[0] - F[1]) / (F[1] - F[2]))
    assert order > 1.9, (F, order)


def test_time_dependent_controls_conserve_volume():
    ramp = simulate(10.0, Ramp(5.0, 100.0), 2e-2, mesh=80)
    assert ramp.status == "completed"
    assert np.isclose(ramp.hinf[-1], 7.0) and np.isclose(ramp.hinf[0], 5.0)
    assert np.max(np.abs(ramp.volume_error)) < 1e-10
    assert ramp.force[-1] < ramp.force[ramp.t.searchsorted(1e-3)]  # pulling weakens adhesion
    step = simulate(Jump(1.0, 20.0, 1e-3), 5.0, 1e-2, mesh=80)
    assert step.status == "completed" and np.max(np.abs(step.volume_error)) < 1e-10
    eq20 = equilibria(20.0, 5.0)[0]
    assert abs(step.force[-1] / eq20.force - 1) < 1e-3
    eq1 = equilibria(1.0, 5.0)[0]
    before = np.flatnonzero(step.t < 1e-3)[-1]
    assert abs(step.force[before] / eq1.force - 1) < 1e-3
    detach = simulate(10.0, Ramp(5.0, 100.0), 1.0, mesh=60, stop_hinf=6.0)
    assert detach.status == "detached" and detach.hinf[-1] >= 6.0 and detach.t[-1] < 0.02


def test_flooding_is_a_status_and_keeps_data():
    r = simulate(1.0, 0.5, 10.0, mesh=60)  # no equilibrium for H_inf < 0.6757 at Gamma = 1
    assert r.status == "flooded" and "R_M = 1" in r.message
    assert r.r_m[-1] == pytest.approx(1.0, abs=1e-6)
    assert np.all(np.diff(r.t) > 0) and len(r.t) > 10 and np.all(np.isfinite(r.force))


def test_start_from_equilibrium_and_continue(run_g1):
    eq = equilibria(1.0, 5.0)[0]
    r = simulate(1.0, 5.0, 1.0, initial=eq)
    assert np.max(np.abs(r.force / eq.force - 1)) < 1e-5
    c = simulate(1.0, 5.0, 1.0, initial=run_g1)
    assert c.t[0] == run_g1.t[-1] and np.isclose(c.t[-1], run_g1.t[-1] + 1.0)
    assert np.allclose(c.force, run_g1.force[-1], rtol=1e-9)


def test_netcdf_round_trip(tmp_path, run_contact):
    path = tmp_path / "run.nc"
    run_contact.to_netcdf(path)
    back = load(path)
    assert isinstance(back, Result) and back.status == run_contact.status
    for name in ("t", "force", "r_m", "h_m", "h_center", "h_min", "volume_error", "alpha", "gamma", "hinf"):
        np.testing.assert_array_equal(getattr(back, name), getattr(run_contact, name))
    np.testing.assert_array_equal(back.mesh.faces, run_contact.mesh.faces)
    assert back.mesh.spec == run_contact.mesh.spec  # incl. the neck refinement tuple
    assert back.mesh.refined().n == 2 * back.mesh.n
    assert back.params["gamma"] == 100.0 and back.stats["nsteps"] == run_contact.stats["nsteps"]
    ds = back.to_dataset()
    assert ds["h"].dims == ("time", "xi") and ds["force"].attrs["long_name"].startswith("adhesion")
    more = simulate(100.0, 5.0, 10.0, initial=back)
    assert more.status == "completed" and more.force[-1] >= back.force[-1]


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(gamma=1.0, hinf=5.0, t_end=0.0), "t_end"),
        (dict(gamma=1.0, hinf=5.0, t_end=-1.0), "t_end"),
        (dict(gamma=-1.0, hinf=5.0, t_end=1.0), "gamma"),
        (dict(gamma=1.0, hinf=0.0, t_end=1.0), "hinf"),
        (dict(gamma=1.0, hinf=float("nan"), t_end=1.0), "hinf"),
        (dict(gamma=1.0, hinf=0.3, t_end=1.0), "floods"),
        (dict(gamma=1.0, hinf=5.0, t_end=1.0, initial="round"), "initial"),
        (dict(gamma=1.0, hinf=5.0, t_end=1.0, controls={"torque": 1}), "controls"),
        (dict(gamma=1.0, hinf=5.0, t_end=1.0, times=[0.5, 0.2]), "times"),
        (dict(gamma=1.0, hinf=5.0, t_end=1.0, mesh="fine"), "mesh"),
    ],
)
def test_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        simulate(**kwargs)


def test_discrete_growth_rate_signs_in_the_three_solution_region():
    """Gamma = 100, H_inf = 7.5: stable and unstable non-contacting equilibria (fig:Multiple Solns)."""
    eqs = [e for e in equilibria(100.0, 7.5) if not e.contact]
    assert [e.stable for e in eqs] == [True, False]
    s_stable, s_unstable = (discrete_growth_rate(e, 160) for e in eqs)
    assert s_stable < 0 < s_unstable
    try:
        from elastocap.dynamics import growth_rate
    except (ImportError, AttributeError):
        pytest.skip("linstab BVP not available")
    assert abs(s_unstable / growth_rate(eqs[1]) - 1) < 1e-3
    assert abs(s_stable / growth_rate(eqs[0]) - 1) < 1e-3


@pytest.mark.slow
def test_long_contacting_run_case_c():
    """Gamma = 10, H_inf = 2.5 to t = 1e6 (benchmark case c): neck ~ t^(-1/2), volume exact."""
    eq = [e for e in equilibria(10.0, 2.5) if e.stable][0]
    r = simulate(10.0, 2.5, 1e6, film=0)
    assert r.status == "completed" and eq.contact
    assert np.max(np.abs(r.volume_error)) < 1e-10 and np.min(r.h) > 0
    late = r.t > 100
    assert np.all(np.diff(r.h_min[late]) < 0) and np.all(np.diff(r.force[late]) > 0)
    assert abs(r.force[-1] / eq.force - 1) < 1e-4
    fine = simulate(10.0, 2.5, 1e6, mesh=r.mesh.refined(2), times=[1e6], film=0)
    assert abs(fine.force[-1] / r.force[-1] - 1) < 1e-5
    i, j = np.searchsorted(r.t, [1e4, 1e6])
    slope = np.log(r.h_min[j] / r.h_min[i]) / np.log(r.t[j] / r.t[i])
    assert -0.6 < slope < -0.4


def test_meniscus_touchdown_is_a_failed_status_not_an_exception():
    """Gamma = 1000, H_inf = 5: the gap closes at the meniscus at t ~ 1e-3 (see the report);
    the run must end with status 'failed', a message and its data, and no warning/exception."""
    r = simulate(1000.0, 5.0, 1.0, mesh=120, film=0)
    assert r.status == "failed" and ("H <= 0" in r.message or "singular" in r.message)
    assert len(r.t) > 10 and np.all(np.isfinite(r.force)) and np.all(r.h > 0)
