"""The SI answer of `elastocap lab` against the dimensionless API, converted by hand (an identity).

The new user's question of the design notes: a membrane at 0.1 N/m, radius 10 mm, a 20 uL water
drop at 30 deg, clamp at 0.5 mm (it floods there) and at 1.5 mm (it holds).  Every number the lab
prints is recomputed from `elastocap.statics`, `elastocap.dynamics.simulate` and
`elastocap.detachment` with the scales of eq:NonDim written out here, not taken from the system.
"""

import json
import math

import numpy as np
import pytest

from elastocap import detachment, statics
from elastocap.cli import main
from elastocap.dynamics import simulate
from elastocap.lab import PhysicalSystem
from elastocap.lab.assessment import assess

GAMMA_S, THETA, T, V, L, MU = 72e-3, math.radians(30.0), 0.1, 20e-9, 10e-3, 1e-3
W = GAMMA_S * math.cos(THETA)
FORCE, HEIGHT, TIME, ENERGY = W * L**4 / V, V / L**2, 12 * MU * L**4 / (W * V), W * L**2
GAMMA = W * L**6 / (T * V**2)
OPTIONS = [
    "--tension",
    "0.1N/m",
    "--radius",
    "10mm",
    "--volume",
    "20uL",
    "--surface-tension",
    "72mN/m",
    "--contact-angle",
    "30deg",
    "--viscosity",
    "1mPa.s",
]
RUN = dict(t_end="60 s", cells=160)


def _system(gap, **sheet):
    return PhysicalSystem(
        surface_tension="72 mN/m",
        contact_angle="30 deg",
        tension="0.1 N/m",
        volume="20 uL",
        radius="10 mm",
        viscosity="1 mPa*s",
        gap=gap,
        **sheet,
    )


@pytest.fixture(scope="module")
def holding():
    return assess(_system("1.5 mm"), load="5 mN", **RUN)


def test_the_groups_are_those_of_eq_dimlessvars():
    s = _system("1.5 mm")
    assert s.gamma == pytest.approx(GAMMA, rel=1e-12) and s.hinf == pytest.approx(1.5e-3 / HEIGHT, rel=1e-12)
    assert s.time_scale == pytest.approx(TIME, rel=1e-12) and s.force_scale == pytest.approx(FORCE, rel=1e-12)


def test_equilibria_thresholds_and_capacity_in_si(holding):
    hinf = 1.5e-3 / HEIGHT
    raw = statics.equilibria(GAMMA, hinf)
    assert [(e.contact, e.stable) for e in holding.equilibria] == [(e.contact, e.stable) for e in raw]
    for got, e in zip(holding.equilibria, raw):
        assert got.force == pytest.approx(e.force * FORCE, rel=1e-12)
        assert got.r_m == pytest.approx(e.r_m * L, rel=1e-12) and got.c == pytest.approx(e.c * L, rel=1e-12)
        assert got.h_m == pytest.approx(e.h_m * HEIGHT, rel=1e-12)
    th = holding.thresholds
    assert th["flooding"] == pytest.approx(statics.flooding_height(GAMMA) * HEIGHT, rel=1e-12)
    assert th["contact_onset"] == pytest.approx(statics.contact_onset_height(GAMMA) * HEIGHT, rel=1e-12)
    folds = {f"{f.kind}_fold": f.hinf * HEIGHT for f in statics.fold_points(GAMMA)}
    assert folds and all(th[k] == pytest.approx(v, rel=1e-12) for k, v in folds.items())
    cap = statics.adhesive_capacity(GAMMA)
    assert holding.capacity.force == pytest.approx(cap.force * FORCE, rel=1e-12)
    assert holding.holds and holding.load == 5e-3


def test_the_approach_times_are_those_of_the_dynamics_in_seconds(holding):
    a = holding.approach
    res = simulate(GAMMA, 1.5e-3 / HEIGHT, 60.0 / TIME, initial="flat", mesh=160)
    t, f = res.t * TIME, res.force * FORCE
    target = max(e.force for e in holding.equilibria if e.stable)
    assert a.target_force == target and a.status == "completed"
    assert a.times[0.99] is None and f.max() < 0.99 * target  # the last percent comes later (900 s)
    for frac, got in a.times.items():
        if got is None:
            continue
        k = int(np.argmax(f >= frac * target))
        assert f[k] >= frac * target and (k == 0 or f[k - 1] < frac * target)
        assert t[k - 1] * (1 - 1e-6) <= got <= t[k] * (1 + 1e-6)  # between the samples that bracket it
        assert got == pytest.approx(np.interp(frac * target, f[k - 1 : k + 1], t[k - 1 : k + 1]), rel=1e-6)
    assert a.load_time is not None and a.load_time < a.times[0.9]
    assert a.t_end == pytest.approx(60.0, rel=1e-12)


def test_the_detachment_work_is_the_dimensionless_work_in_joules(holding):
    hinf = 1.5e-3 / HEIGHT
    d = holding.detachment
    assert d["energy_scale_J"] == pytest.approx(ENERGY, rel=1e-12) and d["start"] == "contact"
    rows = {r["strategy"]: r for r in d["strategies"]}
    assert rows["yank"]["work_J"] == pytest.approx(detachment.yank(GAMMA, hinf).work * ENERGY, rel=1e-12)
    opt = detachment.optimal_detachment(GAMMA, hinf)
    assert rows["optimal"]["work_J"] == pytest.approx(opt.work * ENERGY, rel=1e-12)
    assert rows["optimal"]["work_J"] < rows["yank"]["work_J"]
    t_peel = W * L**6 / ((GAMMA - opt.delta_gamma) * V**2)
    assert rows["optimal"]["peel_to_tension_N_per_m"] == pytest.approx(t_peel, rel=1e-12)


def test_the_new_users_question_is_answered_in_si_by_one_command(capsys):
    assert main(["lab", *OPTIONS, "--gap", "0.5mm", "--cells", "80", "--t-end", "10s"]) == 0
    captured = capsys.readouterr()
    out = captured.out
    flood = statics.flooding_height(GAMMA) * HEIGHT
    cap = statics.adhesive_capacity(GAMMA).force * FORCE
    assert statics.equilibria(GAMMA, 0.5e-3 / HEIGHT) == []  # it floods at 0.5 mm
    assert "equilibria at h_inf = 0.5 mm, T = 0.1 N/m:" in out and "none: the drop floods" in out
    assert "will it hold? no: at 0.5 mm no equilibrium" in out
    assert f"flooding below {flood * 1e3:.4g} mm" in out
    assert f"static capacity (largest force of a stable state at this tension): {cap * 1e3:.4g} mN" in out
    assert "approach (dynamics from the flat start at 0.5 mm" in out and "run to 10 s" in out
    assert "no stable state at the gap: nothing to detach" in out
    assert "gamma_s/T << 1 is violated" in captured.err  # every validity warning, one line each


def test_the_json_answer_carries_the_same_numbers(holding, capsys):
    assert main(["lab", *OPTIONS, "--gap", "1.5mm", "--load", "5mN", "--cells", "160", "--t-end", "60s", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["holds"] is True and rep["load_N"] == pytest.approx(5e-3)
    assert rep["approach"]["times_s"]["50%"] == pytest.approx(holding.approach.times[0.5], rel=1e-12)
    assert rep["detachment"]["strategies"][1]["work_J"] == pytest.approx(
        holding.detachment["strategies"][1]["work_J"], rel=1e-12
    )
    assert rep["thresholds_m"]["flooding"] == pytest.approx(holding.thresholds["flooding"], rel=1e-12)


def test_an_approach_short_of_99_percent_says_where_the_run_ended(capsys):
    assert main(["lab", *OPTIONS, "--gap", "1.5mm", "--cells", "160", "--t-end", "60s", "--no-detach"]) == 0
    out = capsys.readouterr().out
    assert "99 % at - (not within the run)" in out
    assert "(at the end of the run, 60 s, the force is " in out


@pytest.mark.parametrize("margin, warned", [(0.9, True), (1.1, False)])
def test_an_optimal_peel_beyond_hookes_law_is_warned(margin, warned):
    # the optimal strategy ends at T_peel (eq:NonDim by hand); "violated" is T/(E tau) > MARGINAL = 0.5
    opt = detachment.optimal_detachment(GAMMA, 1.5e-3 / HEIGHT)
    t_peel = W * L**6 / ((GAMMA - opt.delta_gamma) * V**2)
    e_tau = margin * t_peel / 0.5
    a = assess(_system("1.5 mm", youngs_modulus=e_tau / 1e-4, thickness=1e-4), dynamics=False)
    peel = [w for w in a.warnings if "optimal strategy raises the tension" in w]
    assert bool(peel) is warned
    if warned:
        assert f"{t_peel:.3g} N/m" in peel[0] and f"T/(E tau) = {t_peel / e_tau:.2g}" in peel[0]


def test_the_command_line_warns_of_the_peel_beyond_hookes_law_in_one_line(capsys):
    opt = detachment.optimal_detachment(GAMMA, 1.5e-3 / HEIGHT)
    t_peel = W * L**6 / ((GAMMA - opt.delta_gamma) * V**2)
    e = 0.9 * t_peel / 0.5 / 1e-4  # E tau just below 2 T_peel
    args = [
        "lab",
        *OPTIONS,
        "--gap",
        "1.5mm",
        "--no-dynamics",
        "--youngs-modulus",
        f"{e:.6g}Pa",
        "--thickness",
        "0.1mm",
    ]
    assert main(args) == 0
    lines = [x for x in capsys.readouterr().err.splitlines() if "optimal strategy raises the tension" in x]
    assert len(lines) == 1 and f"{t_peel:.3g} N/m" in lines[0]
