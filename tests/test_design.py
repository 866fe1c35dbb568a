"""Design for a load (elastocap.lab.designer, `elastocap design`): the paper's load test, confirmed by the lab.

The done-when of the design: a request for the paper's load test (2.7 g = 26.5 mN, the load-test
preset's oil and PVS sheet) returns settings that `elastocap lab` then confirms by running them.
The other tests check the scan against the single-point statics in SI (an identity), the Pareto
set by its definition, each binding constraint of an infeasible request and the bad input of the CLI.
"""

import json
import math

import numpy as np
import pytest

from elastocap.cli import main
from elastocap.lab import preset
from elastocap.lab.designer import DEFAULT_MARGIN, design, parse_range

LOAD = "2.7 g"
#: a coarse scan and few, coarse dynamics runs: the default suite stays fast
QUICK = dict(points={"volume": 6, "tension": 4, "gap": 14}, candidates=4, cells=120)


@pytest.fixture(scope="module")
def load_test():
    return design(LOAD, max_wait="30 s", base=preset("load-test"), **QUICK)


def _lab_json(answer, capsys):
    from elastocap.cli.design import _base_options

    argv = ["lab", *_base_options(answer).split(), *answer.lab_command().split(), "--json"]
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_the_paper_load_test_design_is_confirmed_by_the_lab(load_test, capsys):
    d = load_test
    assert d.status == "feasible" and d.binding == ""
    rec = d.recommended
    assert rec.force >= DEFAULT_MARGIN * d.load and rec.wait <= 30.0
    lab = _lab_json(d, capsys)
    assert lab["holds"] and lab["load_N"] == pytest.approx(2.7e-3 * 9.80665, rel=1e-9)  # 2.7 g times g_n
    strongest = max(e["force_N"] for e in lab["equilibria"] if e["stable"])
    assert strongest >= DEFAULT_MARGIN * d.load
    weakest = min(e["force_N"] for e in lab["equilibria"] if e["stable"])
    assert weakest == pytest.approx(rec.force, rel=1e-6)  # the printed options round to 10 digits
    # the lab's dynamics are the design's run (same start, physics, mesh and t_end): the same wait
    assert lab["approach"]["load_time"] == pytest.approx(rec.wait, rel=1e-6)
    work = {r["strategy"]: r["work_J"] for r in lab["detachment"]["strategies"]}
    assert work[rec.release_strategy] == pytest.approx(rec.release_work, rel=1e-6)


def test_the_scan_is_the_single_point_statics_in_si(load_test):
    scan, base = load_test.scan, load_test.base
    rng = np.random.default_rng(0)
    checked = 0
    for i in rng.choice(scan["force"].size, 12, replace=False):
        s = base.with_(volume=float(scan["volume"][i]), tension=float(scan["tension"][i]), gap=float(scan["gap"][i]))
        assert scan["gamma"][i] == pytest.approx(s.gamma, rel=1e-12)
        assert scan["hinf"][i] == pytest.approx(s.hinf, rel=1e-12)
        stable = [e for e in s.equilibria() if e.stable]
        if not stable:
            assert math.isnan(scan["force"][i])
            continue
        assert scan["force"][i] == pytest.approx(min(e.force for e in stable), rel=1e-10)
        checked += 1
    assert checked >= 4


def test_the_pareto_set_is_the_non_dominated_feasible_settings(load_test):
    feasible = [s for s in load_test.settings if s.feasible]
    assert feasible and all(s.pareto <= s.feasible for s in load_test.settings)

    def dominates(a, b):
        ge = a.force >= b.force and a.wait <= b.wait and a.release_work <= b.release_work
        return ge and (a.force > b.force or a.wait < b.wait or a.release_work < b.release_work)

    for s in feasible:
        assert s.pareto == (not any(dominates(o, s) for o in feasible))
    assert load_test.recommended.release_work == min(s.release_work for s in load_test.pareto)
    table = load_test.table()
    assert list(table.pareto) == [s.pareto for s in load_test.settings]


def test_an_impossible_load_binds_the_load_and_runs_no_dynamics():
    d = design("2 N", max_wait="30 s", base=preset("load-test"), **QUICK)
    assert d.status == "infeasible" and d.held == 0 and d.settings == []
    assert d.binding.startswith("load:") and f"{d.best_static * 1e3:.4g} mN" in d.binding
    with pytest.raises(ValueError, match="infeasible"):
        d.system()


def test_a_too_short_wait_and_a_too_small_release_work_bind_in_turn():
    base = preset("load-test")
    quick = {**QUICK, "candidates": 2}
    short = design(LOAD, max_wait="0.05 s", base=base, **quick)
    assert short.status == "infeasible" and short.binding.startswith("max_wait:")
    cheap = design(LOAD, max_wait="30 s", max_release_work="1 nJ", base=base, **quick)
    assert cheap.status == "infeasible" and cheap.binding.startswith("max_release_work:")
    assert all("max_release_work" in s.fails for s in cheap.settings)


def test_ranges_parse_with_units_and_fixed_values():
    assert parse_range("volume", "1uL..20uL") == pytest.approx((1e-9, 20e-9))
    assert parse_range("tension", "0.5..10N/m") == pytest.approx((0.5, 10.0))
    assert parse_range("gap", "0.1..2mm") == pytest.approx((1e-4, 2e-3))
    assert parse_range("volume", "1e-9..2e-8") == pytest.approx((1e-9, 2e-8))
    assert parse_range("gap", "0.3 mm") == pytest.approx((3e-4, 3e-4))
    with pytest.raises(ValueError, match="`volume`.*backwards"):
        parse_range("volume", "20uL..1uL")
    with pytest.raises(ValueError, match="`gap`"):
        parse_range("gap", "1..2 N/m")


@pytest.mark.parametrize(
    "argv, option",
    [
        (["--load", "heavy"], "--load"),
        (["--max-wait", "30 mN"], "--max-wait"),
        (["--volume", "20uL..1uL"], "--volume"),
        (["--gap", "0.1..2N"], "--gap"),
        (["--margin", "0.5"], "--margin"),
        (["--max-release-work", "3 mm"], "--max-release-work"),
        (["--radius", "-3mm"], "--radius"),
    ],
)
def test_bad_input_is_exit_2_naming_the_option(argv, option, capsys):
    base = {"--load": "26.5mN", "--max-wait": "30s"}
    args = dict(base)
    args.update(dict(zip(argv[::2], argv[1::2])))
    flat = [x for kv in args.items() for x in kv]
    assert main(["design", *flat, "--candidates", "1", "--cells", "60"]) == 2
    err = capsys.readouterr().err
    assert option in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_an_infeasible_request_is_a_complete_answer_exit_0(capsys):
    assert (
        main(
            [
                "design",
                "--load",
                "2N",
                "--max-wait",
                "30s",
                "--volume",
                "1uL..20uL",
                "--gap",
                "0.1..2mm",
                "--tension",
                "0.5..10N/m",
                "--json",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "infeasible" and out["binding"].startswith("load:") and out["recommended"] is None


def test_the_cli_prints_the_table_the_recommendation_and_writes_the_figure(tmp_path, capsys):
    fig = tmp_path / "design.png"
    assert (
        main(
            [
                "design",
                "--load",
                "2.7g",
                "--max-wait",
                "30s",
                "--volume",
                "20uL",
                "--tension",
                "10N/m",
                "--gap",
                "0.3..0.6mm",
                "--candidates",
                "2",
                "--cells",
                "120",
                "-o",
                str(fig),
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "status: feasible" in out and "confirm: elastocap lab " in out and f"wrote {fig}" in out
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = [line for line in out.splitlines() if line.startswith(" * ")]
    assert rows and all(float(r.split()[1]) == pytest.approx(20.0) for r in rows)  # the fixed volume


def test_a_setting_that_violates_the_model_says_so():
    """T/(E tau) = 30 N/m / (200 kPa x 100 um) = 1.5: the Hookean assumption is violated (reported)."""
    d = design(
        LOAD,
        max_wait="30 s",
        base=preset("load-test"),
        volume="20uL",
        tension="30N/m",
        gap="0.3mm",
        candidates=1,
        cells=120,
    )
    (s,) = d.settings
    assert any("T/(E tau) << 1 is violated" in w for w in s.warnings)
    assert "T/(E tau)" in d.table().warnings[0]


def test_a_candidate_whose_release_peels_beyond_hookes_law_says_so():
    """The load-test sheet has E tau = 200 kPa x 100 um = 20 N/m; at T = 10 N/m the optimal release
    raises the tension to T_peel ~ 15 N/m, T_peel/(E tau) ~ 0.76 > 0.5: the candidate's warnings say it
    (the same text as the lab's strategy_warnings, computed from the candidate's own release)."""
    from elastocap.lab.assessment import detachment_work, strategy_warnings
    from elastocap.lab.designer import _at

    d = design(
        LOAD,
        max_wait="30 s",
        base=preset("load-test"),
        volume="20uL",
        tension="10N/m",
        gap="0.55mm",
        candidates=1,
        cells=120,
    )
    (s,) = d.settings
    peel = [w for w in s.warnings if "optimal strategy raises the tension" in w]
    assert len(peel) == 1
    system = _at(preset("load-test"), s.volume, s.tension, s.gap)
    tension = next(
        r["peel_to_tension_N_per_m"] for r in detachment_work(system)["strategies"] if r["strategy"] == "optimal"
    )
    assert tension / 20.0 > 0.5 and f"{tension:.3g} N/m" in peel[0]
    assert peel == strategy_warnings(system, detachment_work(system))


@pytest.mark.parametrize(
    "command",
    [
        ["design", "--load", "26.5mN", "--max-wait", "30s", "-o"],
        ["lab", "--preset", "experiment-1", "--no-dynamics", "--uncertainty-figure"],
    ],
)
def test_a_figure_path_is_checked_before_computing(command, tmp_path, capsys):
    assert main([*command, str(tmp_path / "fig.txt")]) == 2
    assert ".png, .pdf or .svg" in capsys.readouterr().err
    assert not (tmp_path / "fig.txt").exists()


def test_the_json_of_a_feasible_design(capsys):
    assert (
        main(
            [
                "design",
                "--load",
                "2.7g",
                "--max-wait",
                "30s",
                "--volume",
                "20uL",
                "--tension",
                "10N/m",
                "--gap",
                "0.5..0.6mm",
                "--candidates",
                "1",
                "--cells",
                "120",
                "--json",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "feasible" and out["recommended"]["pareto"] is True
    assert out["lab_command"].startswith("--volume 20uL --tension 10N/m --gap ")
    assert out["held_with_margin"] <= out["scanned"] == 40


def test_settings_that_hold_but_cannot_start_flat_bind_the_wait():
    from elastocap.lab.designer import _binding

    text = _binding([], 3, 0.05, 0.0265, 1.25, 30.0, None)
    assert text.startswith("max_wait:") and "pi H_inf <= 1" in text


@pytest.mark.slow
def test_a_bending_sheet_design_is_confirmed_by_the_lab():
    """sheet_model='bending': the scan runs per tension (beta = B/(T L^2)), the dynamics and the
    detachment with the sheet's beta; the lab's answer at the recommended setting agrees."""
    from elastocap.lab.assessment import assess

    base = preset("load-test").with_(sheet_model="bending")
    d = design(
        LOAD,
        max_wait="30 s",
        base=base,
        volume="20uL",
        tension="5..10N/m",
        gap="0.3..0.6mm",
        points={"tension": 2, "gap": 6},
        candidates=2,
        cells=120,
    )
    assert d.status == "feasible"
    rec = d.recommended
    check = assess(d.system(), load=LOAD, t_end="30 s", cells=120)
    assert d.system().physics.bending > 0 and check.holds
    assert check.approach.load_time == pytest.approx(rec.wait, rel=1e-9)
    work = {r["strategy"]: r["work_J"] for r in check.detachment["strategies"]}
    assert work[rec.release_strategy] == pytest.approx(rec.release_work, rel=1e-9)
