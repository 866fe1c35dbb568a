"""Force control (hanging load): scheme identities, consistency with gap control, fates."""

from __future__ import annotations

import numpy as np
import pytest

from elastocap.dynamics import Mesh, simulate
from elastocap.dynamics.discretization import ControlValues, Discretization
from elastocap.dynamics.force_control import LoadDiscretization, hinf_under_load, load_growth_rate, simulate_load
from elastocap.physics import Physics
from elastocap.statics import equilibria


def _wavy_state(n=40, hinf=3.0, gamma_ref=7.0):
    m = Mesh.graded(n)
    g = Discretization(m, gamma_ref)
    at = ControlValues(1.0, hinf)
    heights = hinf * (1.0 + 0.1 * np.cos(3.0 * m.nodes) + 0.05 * m.nodes**2)
    r_m = 0.45
    heights /= 2 * np.pi * r_m**2 * (m.areas @ heights)
    return m, g.state(at, heights=heights)


@pytest.fixture(scope="module")
def settled():
    """Gap-controlled run at Gamma = 1, H_inf = 1 relaxed onto its equilibrium (rate -12.4)."""
    return simulate(1.0, 1.0, 3.0, mesh=120, rtol=1e-8)


@pytest.mark.parametrize("gamma, load", [(50.0, 0.3), (1.0, 4.0), (1000.0, 0.02)])
def test_sparse_jacobian_equals_dense_complex_step(gamma, load):
    m, y = _wavy_state()
    d = LoadDiscretization(m, 7.0, href=3.0)
    at = ControlValues(gamma, load)
    J, D = d.jacobian(y, at).toarray(), d.dense_jacobian(y, at)
    assert np.abs(J - D).max() <= 1e-12 * np.abs(D).max()


def test_load_closure_is_gap_closure_at_the_balancing_height():
    """rhs under load L == rhs under gap control at H_inf = H_M - Gamma L log R_M/(2 pi)."""
    m, y = _wavy_state()
    gamma, load = 50.0, 0.3
    d = LoadDiscretization(m, 7.0, href=3.0)
    at = ControlValues(gamma, load)
    h = d.hinf_of(y, at)
    # the same state in the gap closure's frame (H_ref = H_inf)
    g = Discretization(m, 7.0)
    at_gap = ControlValues(gamma, h)
    yg = g.state(at_gap, heights=d.gaps(y, at))
    a, b = d.rhs(y, at), g.rhs(yg, at_gap)
    sa, sb = d.meniscus_speed(y, at)[1], g.meniscus_speed(yg, at_gap)[1]
    assert abs(sa - sb) <= 1e-11 * abs(sb)  # same meniscus speed
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12 * np.abs(b).max())
    diag = d.diagnostics(y, at)
    assert diag["force"] == pytest.approx(load, rel=1e-13)  # eq:AdhesForce gives back L
    assert g.diagnostics(yg, at_gap)["force"] == pytest.approx(load, rel=1e-9)
    assert diag["hinf"] == h and h > diag["h_m"]  # log R_M < 0: plate above the meniscus
    assert d.volume(y, at) == pytest.approx(1.0, abs=1e-14)
    S = d.meniscus_area(y, at)  # conservative: dS/dt of the volume constraint = kinematic rate
    assert np.pi * S**2 * 2 * 7.0 * (m.areas @ a) == pytest.approx(sa, rel=1e-10)


def test_static_equilibrium_is_steady_under_its_own_load(settled):
    """Switching a relaxed gap-controlled state to L = F_eq leaves H_inf (and F) in place."""
    F = settled.force[-1]
    assert F == pytest.approx(equilibria(1.0, 1.0)[0].force, rel=1e-4)
    res = simulate(1.0, None, 0.05, initial=settled, controls={"load": F})
    assert res.status == "completed"
    # H_inf stays to within the simplified Newton's tolerance (a fraction of rtol = 1e-6;
    # measured 2.4e-8 with 14 Newton iterations allowed per step, below 1e-8 with 4)
    assert np.abs(res.hinf - 1.0).max() < 1e-7
    assert np.abs(res.force - F).max() < 1e-12 * F
    assert np.abs(res.volume_error).max() < 1e-10
    assert res.t[0] == settled.t[-1] and res.t[-1] == pytest.approx(settled.t[-1] + 0.05)


def test_load_above_the_force_detaches(settled):
    F = settled.force[-1]
    res = simulate(1.0, None, 10.0, initial=settled, controls={"load": 1.5 * F}, stop_hinf=10.0)
    assert res.status == "detached" and "H_inf reached 10" in res.message
    assert res.hinf[-1] == pytest.approx(10.0, rel=1e-6)  # stop located on the interpolant
    assert res.t[-1] < settled.t[-1] + 10.0  # partial result kept
    assert np.all(np.diff(res.hinf) >= 0) and res.hinf[0] > 1.0  # jump, then runaway
    assert np.all(np.diff(res.r_m) <= 0)  # the bridge thins
    assert np.abs(res.volume_error).max() < 1e-10
    assert np.abs(res.force / (1.5 * F) - 1).max() < 1e-10


def test_load_below_the_force_pulls_the_plate_down(settled):
    F = settled.force[-1]
    res = simulate(1.0, None, 0.02, initial=settled, controls={"load": 0.5 * F})
    assert res.hinf[0] < 1.0 and np.all(np.diff(res.hinf) <= 0)
    assert res.hinf[-1] < 0.6  # 0.89 -> 0.52 by t = 0.02 (it floods at t ~ 0.06)
    assert np.all(np.diff(res.r_m) >= 0)
    assert np.abs(res.volume_error).max() < 1e-10


def test_growth_rate_matches_a_simulated_perturbation():
    """All equilibria are unstable under load; the measured rate equals the eigenvalue."""
    eq = equilibria(1.0, 1.0)[0]
    lam = load_growth_rate(eq, 120)
    assert eq.stable and lam > 0  # stable at fixed gap, unstable at fixed force
    assert load_growth_rate(eq, 240) == pytest.approx(lam, rel=1e-5)  # mesh-converged
    base = simulate(1.0, 1.0, 1e-12, initial=eq, mesh=120)  # the discrete equilibrium, as a Result
    F = base.force[-1]
    ts = np.linspace(0.1, 0.3, 5)
    res = simulate(
        1.0, None, 0.3, initial=base, controls={"load": F * (1 + 1e-7)}, times=base.t[-1] + ts, rtol=1e-9, atol=1e-13
    )
    dev = np.abs(res.hinf[1:] - 1.0)
    rate = np.polyfit(ts, np.log(dev), 1)[0]
    assert rate == pytest.approx(lam, rel=0.02)


def test_unstable_equilibria_too():
    for eq in [e for e in equilibria(100.0, 7.5) if not e.contact]:
        assert load_growth_rate(eq, 80) > 0


def test_flat_start_and_hinf_under_load():
    res = simulate_load(10.0, 0.05, 1e-3, hinf=3.0, mesh=60)
    assert res.status == "completed"
    k = -1
    assert res.hinf[k] == pytest.approx(hinf_under_load(res.h_m[k], res.r_m[k], 10.0, 0.05))


@pytest.mark.parametrize(
    "controls, match",
    [
        ({"load": -1.0}, "load"),
        ({"load": float("nan")}, "load"),
        ({"weight": 1.0}, "controls"),
        ("load", "controls"),
    ],
)
def test_bad_controls(controls, match):
    with pytest.raises(ValueError, match=match):
        simulate(1.0, 5.0, 1.0, controls=controls)


def test_flat_start_needs_hinf():
    with pytest.raises(ValueError, match="hinf"):
        simulate_load(1.0, 1.0, 1.0)


def test_jump_past_the_threshold_detaches_at_once(settled):
    F = settled.force[-1]
    res = simulate(1.0, None, 1.0, initial=settled, controls={"load": 20 * F}, stop_hinf=5.0)
    assert res.status == "detached" and len(res.t) == 1 and res.t[0] == settled.t[-1]
    # the jump: H_inf - H_M grows by the factor L/F (eq:AdhesForce at fixed state)
    assert res.hinf[0] - res.h_m[0] == pytest.approx(20 * (1.0 - settled.h_m[-1]), rel=1e-10)


def test_time_dependent_load_steps_up_at_its_breakpoint(settled):
    """A Jump of the load F -> 1.5 F: the state sits still until t_step, then detaches."""
    from elastocap.dynamics import Jump

    F, t0 = settled.force[-1], settled.t[-1]
    load = Jump(F, 1.5 * F, t0 + 0.01)
    res = simulate(1.0, None, 1.0, initial=settled, controls={"load": load}, stop_hinf=10.0)
    assert res.status == "detached" and res.t[-1] > t0 + 0.01
    before = res.t < t0 + 0.01
    assert np.abs(res.hinf[before] - 1.0).max() < 1e-8
    np.testing.assert_allclose(res.force[~before], 1.5 * F, rtol=1e-10)
    assert res.params["control"] == "load"


def test_a_continued_sheet_run_hangs_its_load_as_that_sheet():
    """``simulate_load(initial=<a sheet's Result>)`` without ``physics`` continues the sheet (its
    recorded bending), as ``simulate(..., controls=...)`` does -- it ran the paper's membrane on the
    sheet's state -- and the two calls give the same run."""
    held = simulate(100.0, 5.0, 1.0, mesh=40, bending=1e-3)
    load = 0.8 * float(held.force[-1])
    direct = simulate_load(100.0, load, 1.0, initial=held)
    routed = simulate(100.0, None, 1.0, initial=held, controls={"load": load})
    assert direct.physics.bending == held.physics.bending == 1e-3
    assert direct.status == routed.status
    assert direct.hinf[-1] == pytest.approx(routed.hinf[-1], rel=1e-9)
    membrane = simulate_load(100.0, load, 1.0, initial=held, physics=held.physics.replace(bending=0.0))
    assert abs(membrane.hinf[-1] / direct.hinf[-1] - 1) > 1e-4  # the physics matters: not the same run


@pytest.mark.parametrize(
    "physics",
    [Physics(film=0.0, adhesion=1.0), Physics(film=0.5), Physics(film=1e-3, adhesion=1e6)],
    ids=["sharp-with-adhesion", "film-too-thick", "adhesion-too-strong"],
)
def test_a_given_physics_the_dynamics_refuse_is_refused(physics):
    """A ``physics`` handed to ``simulate_load`` is checked as ``simulate`` checks it: it ran (and
    recorded, e.g. an adhesion the sharp model cannot carry) physics the dynamics refuse."""
    with pytest.raises(ValueError, match="`(film|adhesion)`"):
        simulate_load(100.0, 1.0, 1.0, hinf=5.0, mesh=20, physics=physics)
    with pytest.raises(ValueError, match="`(film|adhesion)`"):
        simulate(100.0, 5.0, 1.0, mesh=20, controls={"load": 1.0}, physics=physics)
