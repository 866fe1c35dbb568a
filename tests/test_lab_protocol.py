"""Tests of elastocap.lab protocols: parsing, compiled controls, runs."""

from __future__ import annotations

import numpy as np
import pytest

from elastocap.lab import PRESETS, Protocol, parse_step, preset, ureg
from elastocap.lab.protocol import DETACH_ASPECT, STAGE_SPEED, PiecewiseLinear, sharp_rise
from elastocap.lab.steps import EXAMPLES

Q = ureg.Quantity


# ------------------------------------------------------------------ parsing
@pytest.mark.parametrize(
    "text, kind, checks",
    [
        ("hold for 10 minutes", "hold", {"duration": Q(600, "s")}),
        ("Rest for 1 h", "hold", {"duration": Q(3600, "s")}),
        ("hold at 0.3 mm for 15 s", "hold", {"gap": Q(0.3, "mm"), "duration": Q(15, "s")}),
        (
            "lower 5 um every 100 s until the force rises sharply",
            "stairs",
            {"distance": Q(5, "um"), "period": Q(100, "s"), "until": "sharp_rise", "direction": -1},
        ),
        ("raise 10 µm every 1 min 4 times", "stairs", {"count": 4, "direction": 1}),
        ("retract at 5 um/s until detached", "move", {"speed": Q(5, "um/s"), "until": "detached", "direction": 1}),
        ("retract at 5 um / s for 2 min", "move", {"duration": Q(120, "s")}),
        ("lower to 0.6 mm at 2 um/s", "move", {"gap": Q(0.6, "mm"), "direction": -1}),
        ("ramp tension to 7.1 N/m over 10 s", "tension", {"tension": Q(7.1, "N/m"), "duration": Q(10, "s")}),
        ("set tension to 7100 mN/m", "tension", {"tension": Q(7.1, "N/m"), "duration": None}),
        (
            "lift a 2.7 g load until detached or 1 hour",
            "load",
            {"load": Q(2.7, "g"), "until": "detached", "duration": Q(1, "hour")},
        ),
        ("hang a 26 mN load for 5 min", "load", {"load": Q(26, "mN")}),
    ],
)
def test_parse_valid_steps(text, kind, checks):
    step = parse_step(text)
    assert step.text == text and step.kind == kind and str(step) == text
    for name, want in checks.items():
        got = getattr(step, name)
        if isinstance(want, ureg.Quantity):
            assert got.to(want.units).magnitude == pytest.approx(want.magnitude)
        else:
            assert got == want
    assert hash(step) == hash(parse_step(text))  # frozen, hashable, deterministic
    assert parse_step(step) is step
    with pytest.raises(AttributeError):
        step.kind = "other"


def test_all_documented_examples_parse():
    assert {parse_step(e).kind for e in EXAMPLES} == {"hold", "stairs", "move", "tension", "load"}


@pytest.mark.parametrize(
    "text, why",
    [
        ("jump for 3 s", "unknown wording"),
        ("hold for 3 mm", "must be a time"),
        ("hold", "needs 'for TIME'"),
        ("hold for 10", "no units"),
        ("lower 5 um every 100 s until tea time", "unknown stop condition"),
        ("retract at 5 um until detached", "must be a speed"),
        ("ramp tension to 7 N over 10 s", "must be a tension"),
        ("lift a 2.7 m load", "mass or a force"),
        ("hold for -3 s", "must be positive"),
        ("hold until the force rises sharply", "applies to stepwise lowering"),
        ("hold for 3 s until detached or 1 h", "not both"),
        ("lower 5 um every 100 s 0 times", "must be positive"),
        ("hold for 5 blorps", "'blorps' is not a unit"),
    ],
)
def test_parse_invalid_steps_name_the_step_and_list_examples(text, why):
    with pytest.raises(ValueError) as info:
        parse_step(text)
    msg = str(info.value)
    assert repr(text) in msg and why in msg
    assert "Valid examples" in msg and EXAMPLES[0] in msg


def test_parse_rejects_non_strings():
    with pytest.raises(ValueError, match="must be a string"):
        parse_step(3)


# --------------------------------------------------------- compiled controls
def test_piecewise_linear_values_and_breakpoints():
    c = PiecewiseLinear((0.0, 1.0, 1.0), (1.0, 1.0, 3.0), (2.0, 2.0, 5.0), (2.0, 5.0, 7.0))
    assert c(-1) == 2.0 and c(0.5) == 2.0
    assert c(1.0) == 5.0  # right-continuous jump through a zero-length piece
    assert c(2.0) == pytest.approx(6.0) and c(10.0) == 7.0
    assert c.breakpoints == (1.0, 3.0)


def test_compiled_tension_change():
    s = preset("tension-change")
    p = Protocol(PRESETS["tension-change"].protocol, s)
    c = p.compile()
    ts = s.time_scale
    np.testing.assert_allclose(c.boundaries * ts, [0, 60, 70, 130], atol=1e-9)
    for t, tension in [(30, 2.5), (65, 4.8), (70, 7.1), (100, 7.1)]:
        assert c.gamma(t / ts) == pytest.approx(s.gamma_from_tension(tension), rel=1e-12)
        assert c.hinf(t / ts) == pytest.approx(s.hinf, rel=1e-12)
    assert list(c.step_index(np.array([30, 65, 100]) / ts)) == [0, 1, 2]
    assert min(abs(b * ts - 60) for b in c.gamma.breakpoints) < 1e-9


def test_compiled_staircase_and_retraction():
    s = preset("experiment-1")  # gap 0.75 mm
    p = Protocol(["lower 5 um every 100 s 3 times", "hold for 50 s", "retract at 5 um/s until detached"], s)
    c = p.compile()
    ts, gap = s.time_scale, (lambda t: s.hinf_to_gap(c.hinf(t / ts)))
    assert gap(0.5) == pytest.approx(0.75e-3 - STAGE_SPEED * 0.5)  # stairs move at stage speed
    assert gap(50) == pytest.approx(0.745e-3)
    assert gap(250) == pytest.approx(0.735e-3)
    assert gap(320) == pytest.approx(0.735e-3)  # hold
    t_det = 350 + (DETACH_ASPECT * s.radius - 0.735e-3) / 5e-6
    np.testing.assert_allclose(c.boundaries * ts, [0, 300, 350, t_det], rtol=1e-8)
    assert gap(350 + 100) == pytest.approx(0.735e-3 + 100 * 5e-6)
    assert gap(t_det) == pytest.approx(DETACH_ASPECT * s.radius)


def test_compile_errors():
    s = preset("experiment-1")
    with pytest.raises(ValueError, match="wrong side"):
        Protocol(["lower to 1 mm at 1 um/s"], s).compile()
    with pytest.raises(ValueError, match="gap"):
        Protocol(["hold for 1 s"], s.with_(gap=None))
    with pytest.raises(ValueError, match="viscosity"):
        Protocol(["hold for 1 s"], s.with_(viscosity=None))


def test_compiled_load_test_holds_the_gap_nominally():
    """A load step compiles with its nominal length; its gap is an output (held nominally)."""
    p = PRESETS["load-test"]
    c = Protocol(p.protocol, p.system).compile()
    np.testing.assert_allclose(c.boundaries * p.system.time_scale, [0.0, 15.0, 3615.0])
    assert c.hinf(0.0) == c.hinf(c.t_end) == pytest.approx(p.system.hinf)


def test_sharp_rise_detection():
    t = np.linspace(0, 1, 11)
    flat = 1 - 0.5 * np.exp(-50 * t)  # relaxes quickly: not sharp
    creeping = 1 + 2 * t**2  # keeps rising: sharp
    assert not sharp_rise(t, flat, 0, 1)
    assert sharp_rise(t, creeping, 0, 1)
    assert not sharp_rise(t, creeping, 0.95, 1.0)  # too few samples


# ------------------------------------------------------------------- runs
try:
    from elastocap.dynamics import simulate
except ImportError:  # the dynamics solver is optional for the lab's parsing and compiling
    simulate = None
needs_dynamics = pytest.mark.skipif(simulate is None, reason="elastocap.dynamics.simulate missing")


@needs_dynamics
def test_single_hold_equals_plain_simulation():
    s = preset("experiment-1")
    res = Protocol(["hold for 60 s"], s).run(samples=12)
    tau = 60 / s.time_scale
    ref = simulate(s.gamma, s.hinf, tau, times=tau * np.linspace(0, 1, 13)[1:])
    assert res.status == ref.status == "completed"
    np.testing.assert_allclose(res.t, ref.t, rtol=1e-14)
    np.testing.assert_allclose(res.force, ref.force, rtol=1e-10)
    np.testing.assert_allclose(res.r_m, ref.r_m, rtol=1e-10)
    assert np.all(res.step == 0)


@needs_dynamics
def test_tension_change_run_records_steps_and_si():
    p = PRESETS["tension-change"]
    res = Protocol(p.protocol, p.system).run(samples=8)
    assert res.status == "completed"
    assert np.all(np.diff(res.t) > 0)
    assert list(np.unique(res.step)) == [0, 1, 2]
    np.testing.assert_allclose(res.time_s[-1], 130.0, rtol=1e-9)
    np.testing.assert_allclose(res.tension_N_per_m[res.step == 2], 7.1, rtol=1e-12)
    # raising the tension lowers Gamma and the (non-contacting) adhesion force
    assert res.force_N[-1] < res.force_N[res.step == 0][-1]
    ds = res.to_dataset()
    assert ds["force"].attrs["units"] == "N" and ds["time"].attrs["units"] == "s"
    assert ds.attrs["steps"].splitlines()[1] == "ramp tension to 7.1 N/m over 10 s"
    df = res.to_dataframe()
    np.testing.assert_allclose(df["force"].to_numpy(), res.force_N)


@needs_dynamics
def test_staircase_stops_when_the_force_rises_near_the_static_fold():
    """Stepwise lowering (section 'Experiments') snaps towards contact on the first stair past
    the lower fold of the equilibrium curve (located independently by the closed-form
    branches: 0.5729 mm here), where the non-contacting equilibrium disappears."""
    from closed_form_branches import branch_curve

    s = preset("experiment-1").with_(gap="0.6 mm")
    tab = branch_curve(s.gamma)
    d = np.diff(tab["hinf"])
    fold_gap = s.hinf_to_gap(tab["hinf"][1:-1][np.sign(d[:-1]) != np.sign(d[1:])].min())
    res = Protocol(["lower 5 um every 100 s until the force rises sharply"], s).run(mesh=120)
    assert any("rose" in e for e in res.events), res.events
    assert fold_gap - 5e-6 - 1e-12 <= res.gap_m[-1] < fold_gap
    assert res.force_N[-1] > 5 * res.force_N[res.time_s < 100][-1]


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_mag = st.floats(1e-3, 1e4, allow_nan=False).map(lambda x: float(f"{x:.6g}"))


@settings(max_examples=60, deadline=None)
@given(x=_mag, y=_mag, tu=st.sampled_from(["s", "min", "hour", "ms"]), lu=st.sampled_from(["um", "mm", "nm", "µm"]))
def test_parse_round_trips_quantities(x, y, tu, lu):
    step = parse_step(f"lower {x} {lu} every {y} {tu} until the force rises sharply")
    assert step.si("distance") == pytest.approx(Q(x, lu).to("m").magnitude, rel=1e-12)
    assert step.si("period") == pytest.approx(Q(y, tu).to("s").magnitude, rel=1e-12)
    hold = parse_step(f"hold at {x} {lu} for {y} {tu}")
    assert hold.si("gap") == step.si("distance") and hold.si("duration") == step.si("period")


@needs_dynamics
def test_stepwise_run_equals_one_simulation_with_compiled_controls():
    """Continuing step by step is the same as one run with the compiled hinf(t), Gamma(t)."""
    p = PRESETS["tension-change"]
    proto = Protocol(p.protocol, p.system)
    c = proto.compile()
    # the two runs take different steps (restarts at step boundaries, constants passed as
    # numbers), so they agree to the integrator's accuracy: run both tightly
    res = proto.run(samples=8, rtol=1e-8)
    ref = simulate(c.gamma, c.hinf, c.t_end, times=res.t[1:], rtol=1e-8)
    assert ref.status == "completed"
    np.testing.assert_allclose(ref.t, res.t, rtol=1e-12)
    np.testing.assert_allclose(ref.force[1:], res.force[1:], rtol=1e-4)
    np.testing.assert_allclose(ref.r_m, res.r_m, rtol=1e-5)
