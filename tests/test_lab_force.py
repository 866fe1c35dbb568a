"""Lab load steps under force control and the adhesion test (sec:AdhesionTest, fig:WaitExpt)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from elastocap.dynamics import simulate
from elastocap.lab import Protocol, preset
from elastocap.lab.adhesion import adhesion_test
from elastocap.lab.presets import STANDARD_GRAVITY
from elastocap.statics import equilibria

LOAD = 2.7e-3 * STANDARD_GRAVITY  # N


@pytest.fixture(scope="module")
def stiff():
    """The load-test sheet at Gamma = 150 (T = 22 N/m): the dynamics reaches contact."""
    s = preset("load-test")
    return s.with_(tension=s.tension * s.gamma / 150.0)


def test_load_step_runs_under_force_control(stiff):
    p = Protocol(["hold for 0.5 s", "hang a 2.7 g load until detached or 10 min"], stiff)
    res = p.run(mesh=120)
    assert res.status == "detached" and any("detached" in e for e in res.events)
    load = res.step == 1
    np.testing.assert_allclose(res.force_N[load], LOAD, rtol=1e-9)  # F = L throughout
    assert res.gap_m[-1] == pytest.approx(0.15 * stiff.radius, rel=1e-6)  # the detach gap
    assert np.all(np.diff(res.gap_m[load]) >= 0)
    for seg in res.segments:
        assert np.abs(seg.volume_error).max() < 1e-10


def test_protocol_equals_plain_hold_then_load(stiff):
    """Hold + load through the protocol == simulate at fixed gap, then simulate(controls=...)."""
    p = Protocol(["hold for 0.5 s", "hang a 2.7 g load for 0.2 s"], stiff)
    res = p.run(mesh=120)
    ts = stiff.time_scale
    a = simulate(stiff.gamma, stiff.hinf, 0.5 / ts, mesh=120, times=np.linspace(0, 0.5 / ts, 41)[1:])
    b = simulate(
        stiff.gamma,
        None,
        0.2 / ts,
        initial=a,
        controls={"load": float(stiff.force_from_si(LOAD))},
        times=a.t[-1] + 0.2 / ts * np.geomspace(1e-7, 1.0, 40),
        stop_hinf=float(stiff.gap_to_hinf(0.15 * stiff.radius)),
    )
    assert b.status == res.status
    assert res.hinf[-1] == pytest.approx(b.hinf[-1], rel=1e-12)
    assert res.time_s[-1] == pytest.approx(b.t[-1] * ts, rel=1e-12)


def test_short_wait_drops_long_wait_holds(stiff):
    """The model's fig:WaitExpt: a 0.5 s wait drops the load, a 2 s wait keeps it: the load pulls
    the plate down until the sheet lies on the thin film, and the sealed drop then spreads under
    it until it floods the clamp (measured at t = 7.9; on a mesh that does not resolve the sealed
    meniscus it spread too slowly to get there within the hour).  The sharp model, film=0, stops
    earlier with a singular step.  Neither drops the load: outcome "attached"."""
    short = adhesion_test(stiff, "2.7 g", 0.5, mesh=120)
    long = adhesion_test(stiff, "2.7 g", "2 s", mesh=120)
    assert short.outcome == "detached" and 0 < short.t_hold < 10
    assert short.force_at_lift < LOAD and short.hinf_at_lift > stiff.hinf  # the plate jumps up
    assert long.outcome in ("held", "attached") and math.isinf(long.t_hold)
    assert long.result.status in ("completed", "flooded")
    assert long.force_at_lift > short.force_at_lift
    assert long.hinf_end < 0.2 * long.hinf_at_lift  # pulled down into contact
    seg = long.result.segments[-1]
    np.testing.assert_allclose(seg.force, float(stiff.force_from_si(LOAD)), rtol=1e-9)
    assert seg.h_min.min() > 0.9 * stiff.film  # the sheet rests on the film, never below it
    sharp = adhesion_test(stiff, "2.7 g", "2 s", mesh=120, film=0.0)
    assert sharp.outcome == "attached" and sharp.hinf_end < sharp.hinf_at_lift


def test_static_contact_holds_the_paper_load():
    """sec:AdhesionTest: the contacting equilibrium at 0.3 mm holds 2.7 g (F_eq = 42 mN)."""
    s = preset("load-test")
    (eq,) = [e for e in equilibria(s.gamma, s.hinf) if e.stable and e.contact]
    cap = float(s.force_to_si(eq.force))
    assert cap > LOAD
    held = adhesion_test(s, "2.7 g", 0, initial="contact", mesh=120)
    assert held.outcome == "attached" and held.force_at_lift == pytest.approx(cap)
    assert held.hinf_end < held.hinf_at_lift < s.hinf  # under a lighter load the plate sinks


def test_no_wait_from_the_flat_start_drops_at_once():
    s = preset("load-test")
    a = adhesion_test(s, "2.7 g", 0.0, mesh=60)
    assert a.outcome == "detached" and a.t_hold == 0.0 and a.force_at_lift == 0.0


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(load="3 m", t_wait=1.0), "load"),
        (dict(load=-1.0, t_wait=1.0), "load"),
        (dict(load="2.7 g", t_wait=-1.0), "t_wait"),
        (dict(load="2.7 g", t_wait=1.0, t_max=0), "t_max"),
    ],
)
def test_adhesion_test_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        adhesion_test(preset("load-test"), **kwargs)


@pytest.mark.parametrize(
    "h_end, outcome",
    [
        (47.66 * (1 - 1e-12), "failed"),
        (47.66, "failed"),
        (47.74, "failed"),
        (0.95 * 47.66, "failed"),
        (21.0, "attached"),
    ],
)
def test_a_load_step_failing_in_place_is_failed_not_attached(h_end, outcome):
    """A load step whose integrator fails with the plate where it was lifted says nothing about the
    outcome: "failed", whichever way round-off moved ``H_inf``; only a failure after the plate was
    pulled down (the sharp model's singular step above: 6.72 -> 2.14) counts as "attached"."""
    from elastocap.lab.adhesion import load_step_outcome

    assert load_step_outcome("failed", 47.66, h_end) == outcome
    assert load_step_outcome("flooded", 47.66, h_end) == "attached"
    assert load_step_outcome("completed", 47.66, h_end) == "held"


def test_the_adhesion_map_point_whose_load_step_fails_at_once_is_failed():
    """W = 2 on a 5 nm film: the load step's integrator fails two steps in (the plate 47.66 -> 47.74),
    before and after any change of the step; the map records "failed" (held NaN), not a held load."""
    from elastocap.lab.adhesion_map import adhesion_map_point

    point = adhesion_map_point(2.0, 5.0, 4.0, 0.03, cells=80)
    assert point["outcome"] == "failed" and math.isnan(point["held"]) and math.isnan(point["t_hold"])
