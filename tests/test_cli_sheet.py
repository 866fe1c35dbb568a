"""``elastocap equilibria --bending/--edge/--poisson-ratio``: the sheet's statics from the command
line, the same numbers as the API, and bad values refused in one line with exit status 2."""

import json

import pytest

import elastocap as ec
from elastocap.cli import main


def test_bending_options_give_the_sheets_equilibria(capsys):
    assert (
        main(
            [
                "equilibria",
                "--gamma",
                "100",
                "--hinf",
                "8.233",
                "--adhesion",
                "0.05",
                "--bending",
                "1e-3",
                "--edge",
                "pinned",
                "--json",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    ref = ec.equilibria(100.0, 8.233, physics=ec.Physics(adhesion=0.05, bending=1e-3, edge="pinned"))
    assert (out["bending"], out["edge"]) == (1e-3, "pinned") and len(out["equilibria"]) == len(ref) == 5
    assert [e["force"] for e in out["equilibria"]] == [e.force for e in ref]
    assert [e["unstable_modes"] for e in out["equilibria"]] == [e.unstable_modes for e in ref]


def test_membrane_is_the_default_and_bending_zero_is_the_membrane(capsys):
    assert main(["equilibria", "--gamma", "100", "--hinf", "8", "--json", "--bending", "0"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [e["r_m"] for e in out["equilibria"]] == [e.r_m for e in ec.equilibria(100.0, 8.0)]


@pytest.mark.parametrize(
    "argv, option",
    [
        (["--bending", "1e5"], "--bending"),
        (["--bending", "-1e-3"], "--bending"),
        (["--bending", "nan"], "--bending"),
        (["--bending", "1e-12"], "--bending"),
        (["--poisson-ratio", "0.7"], "--poisson-ratio"),
        (["--edge", "glued"], "--edge"),
        (["--edge", "pinned"], "--edge pinned needs --bending > 0"),  # a membrane: nothing to pin
        (["--edge", "pinned", "--bending", "0"], "--edge pinned needs --bending > 0"),
        (["--poisson-ratio", "0.3", "--bending", "1e-3"], "--poisson-ratio enters only a pinned"),  # clamped
        (["--poisson-ratio", "0.3", "--edge", "pinned"], "--edge pinned needs"),
    ],
)
def test_bad_sheet_options_are_one_line_and_exit_2(argv, option, capsys):
    assert main(["equilibria", "--gamma", "100", "--hinf", "8", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and option in err[0]


def test_a_pinned_sheet_takes_a_poisson_ratio(capsys):
    argv = ["equilibria", "--gamma", "100", "--hinf", "8", "--json", "--bending", "1e-3", "--edge", "pinned"]
    assert main([*argv, "--poisson-ratio", "0.3"]) == 0
    out = json.loads(capsys.readouterr().out)
    ref = ec.equilibria(100.0, 8.0, physics=ec.Physics(bending=1e-3, edge="pinned", poisson_ratio=0.3))
    assert [e["force"] for e in out["equilibria"]] == pytest.approx([e.force for e in ref], rel=1e-12)


@pytest.mark.parametrize(
    "argv",
    [
        ["lab", "--preset", "experiment-1", "--no-dynamics", "--no-detach", "--edge", "pinned"],
        ["lab", "--preset", "experiment-1", "--no-dynamics", "--no-detach", "--edge", "pinned", "--json"],
        ["design", "--preset", "load-test", "--load", "1g", "--max-wait", "10min", "--edge", "pinned"],
    ],
    ids=["lab", "lab-json", "design"],
)
def test_the_system_options_refuse_a_pinned_membrane_as_equilibria_does(argv, capsys):
    """``--edge pinned`` on the lab's membrane (its default sheet model) is refused in one line,
    exit 2, as ``equilibria --edge pinned`` without ``--bending`` is: the lab solved the clamped
    membrane and reported 'sheet membrane, pinned edge' (JSON ``"edge": "pinned"``)."""
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--edge pinned needs --sheet-model bending" in err[0]


def test_the_lab_takes_a_pinned_bending_sheet(capsys):
    argv = ["lab", "--preset", "experiment-1", "--no-dynamics", "--no-detach", "--json"]
    assert main([*argv, "--edge", "pinned", "--sheet-model", "bending"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (out["system"]["edge"], out["system"]["sheet_model"]) == ("pinned", "bending")
