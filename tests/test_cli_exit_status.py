"""Exit statuses tell the truth (0 done, 1 did not complete, 2 bad input) and errors are one line."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from elastocap import cli
from elastocap.cli import COMMANDS, build_parser, exit_status_table, main

README = Path(__file__).resolve().parents[1] / "README.md"


def _failed(simulate):
    """A wrapper of ``simulate`` whose runs end with status failed (partial results kept)."""

    def run(*args, **kwargs):
        res = simulate(*args, **kwargs)
        res.status, res.message = "failed", "forced failure (test)"
        return res

    return run


def test_lab_run_that_fails_exits_1_and_keeps_its_record(tmp_path, monkeypatch, capsys):
    from elastocap import dynamics

    monkeypatch.setattr(dynamics, "simulate", _failed(dynamics.simulate))
    p = tmp_path / "p.toml"
    p.write_text('steps = ["hold for 0.01 s"]\n[system]\npreset = "experiment-2"\n[run]\nsamples = 2\ncells = 20\n')
    assert main(["lab", "run", str(p), "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "failed" and (tmp_path / "p.nc").stat().st_size > 0
    assert main(["lab", "run", str(p)]) == 1
    assert "status: failed" in capsys.readouterr().out


def test_simulate_that_fails_exits_1_in_both_output_modes(tmp_path, monkeypatch, capsys):
    from elastocap import dynamics

    monkeypatch.setattr(dynamics, "simulate", _failed(dynamics.simulate))
    argv = ["simulate", "--gamma", "1", "--hinf", "5", "--t-end", "1e-4", "--cells", "20", "-o", str(tmp_path / "r.nc")]
    assert main(argv) == 1 and main([*argv, "--json"]) == 1
    assert json.loads(capsys.readouterr().out.splitlines()[-1])["status"] == "failed"
    assert (tmp_path / "r.nc").exists()  # partial results are kept


def test_detach_that_does_not_detach_exits_1(monkeypatch, capsys):
    import elastocap.detachment as det

    real = det.yank

    class Attached:
        def __init__(self, res):
            self.d = res.as_dict() | {"status": "attached"}

        def as_dict(self):
            return self.d

    monkeypatch.setattr(det, "yank", lambda g, h: Attached(real(g, h)))
    assert main(["detach", "--gamma", "100", "--hinf", "5", "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["status"] == "attached"
    monkeypatch.setattr(det, "yank", real)
    assert main(["detach", "--gamma", "100", "--hinf", "5"]) == 0


def test_paper_with_a_claim_not_reproduced_exits_1(tmp_path, monkeypatch, capsys):
    import elastocap.figures.render as figs
    import elastocap.paper as paper
    from elastocap.figures.style import new_figure

    def tiny(name, quick=False):
        fig, ax = new_figure()
        ax.plot([0, 1], [1, 0])
        return fig

    monkeypatch.setattr(figs, "make_figure", tiny)
    monkeypatch.setattr(paper, "CLAIMS", [paper.Claim("always right", "1", dict, ("2a",), "1", lambda n: True)])
    assert main(["paper", "-o", str(tmp_path / "ok"), "--only", "2a", "--jobs", "1"]) == 0
    monkeypatch.setattr(
        paper,
        "CLAIMS",
        [
            paper.Claim("never right", "1", dict, ("2a",), "2", lambda n: False),
            paper.Claim("breaks", "1", lambda: 1 / 0, ("2a",), "", bool),
        ],
    )
    assert main(["paper", "-o", str(tmp_path / "bad"), "--only", "2a", "--jobs", "1"]) == 1
    err = capsys.readouterr().err
    assert "claim not reproduced: never right" in err and "claim not computed: breaks" in err


def test_unexpected_errors_are_one_line_exit_1_with_traceback_on_request(monkeypatch, capsys):
    import numpy as np

    from elastocap.cli import equilibria

    def boom(args):
        raise RuntimeError("Factor is exactly\nsingular")

    monkeypatch.setattr(equilibria, "run", boom)
    argv = ["equilibria", "--gamma", "1", "--hinf", "5"]
    monkeypatch.delenv(cli.DEBUG_ENV, raising=False)
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert err == (
        "elastocap: internal error: RuntimeError: Factor is exactly singular "
        f"(set {cli.DEBUG_ENV}=1 for the traceback)\n"
    )
    monkeypatch.setenv(cli.DEBUG_ENV, "1")
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert err.startswith("Traceback") and err.rstrip().endswith("Factor is exactly singular")

    def singular(args):  # a numerical failure numpy raises as a ValueError subclass is not bad input
        raise np.linalg.LinAlgError("Singular matrix")

    monkeypatch.delenv(cli.DEBUG_ENV)
    monkeypatch.setattr(equilibria, "run", singular)
    assert main(argv) == 1 and "internal error: LinAlgError" in capsys.readouterr().err


def test_warnings_are_one_line(monkeypatch, capsys):
    import warnings

    from elastocap.cli import equilibria

    def warn(args):
        warnings.warn("drop wider than\nthe clamp", UserWarning, stacklevel=2)
        return 0

    monkeypatch.setattr(equilibria, "run", warn)
    assert main(["equilibria", "--gamma", "1", "--hinf", "5"]) == 0
    assert capsys.readouterr().err == "elastocap: warning: drop wider than the clamp\n"


def test_closed_stdout_ends_quietly(tmp_path):
    """``elastocap simulate ... --json | head -c 10``: no BrokenPipeError traceback."""
    env = dict(os.environ, PYTHONPATH=str(Path(cli.__file__).resolve().parents[2]))
    cmd = [
        sys.executable,
        "-m",
        "elastocap",
        "simulate",
        "--gamma",
        "1",
        "--hinf",
        "5",
        "--t-end",
        "1e-4",
        "--cells",
        "20",
        "--json",
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    proc.stdout.close()  # the reader is gone before anything is written: every write hits EPIPE
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 1 and err == ""
    shell = subprocess.run(" ".join(cmd) + " | head -c 10", shell=True, capture_output=True, env=env, timeout=60)
    assert shell.stdout == b'{"gamma": ' and shell.stderr == b""


def test_help_of_every_subcommand_documents_the_exit_statuses(capsys):
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    assert list(sub.choices) == COMMANDS
    for name in [*COMMANDS, "lab run"]:
        assert main([*name.split(), "--help"]) == 0
        text = " ".join(capsys.readouterr().out.split())
        assert re.search(r"exit status: 0 done; 1 .+; 2 bad input", text), name
        meaning = getattr(cli._command_module(name.split()[0]), "EXIT_1", None)
        if meaning:
            assert " ".join(meaning.split()) in text, name


def test_readme_shows_the_generated_exit_status_table():
    assert exit_status_table() in README.read_text(encoding="utf-8")


@pytest.mark.parametrize("argv", [["--version"], ["--help"]])
def test_version_and_help_exit_0(argv, capsys):
    assert main(argv) == 0 and capsys.readouterr().out


def test_a_value_error_from_numerics_is_not_bad_input(monkeypatch, capsys):
    """The package's own ValueErrors are bad input (2); one escaping from scipy is a failure (1)."""
    import scipy.linalg

    from elastocap.cli import equilibria

    def numerics_fail(args):
        scipy.linalg.solve([[1.0, 0.0], [0.0, float("nan")]], [1.0, 1.0])  # ValueError inside scipy

    monkeypatch.setattr(equilibria, "run", numerics_fail)
    assert main(["equilibria", "--gamma", "1", "--hinf", "5"]) == 1
    assert "internal error: ValueError: array must not contain infs or NaNs" in capsys.readouterr().err

    def domain_error(args):  # a builtin's ValueError inside the package is numerical too
        import math

        return math.sqrt(-1.0)

    monkeypatch.setattr(equilibria, "run", domain_error)
    assert main(["equilibria", "--gamma", "1", "--hinf", "5"]) == 1
    assert "internal error: ValueError: math domain error" in capsys.readouterr().err
    monkeypatch.undo()
    # the package's own refusal deep inside a run: pi*H_inf < 1 floods from the flat start
    assert main(["simulate", "--gamma", "1", "--hinf", "0.2", "--t-end", "1"]) == 2
    assert capsys.readouterr().err.startswith("elastocap: error: `hinf` = 0.2 floods")


def test_a_file_name_the_terminal_cannot_print_does_not_fail_a_finished_run(tmp_path):
    """A non-UTF-8 file name on a strict UTF-8 stdout: the file is written, the name escaped, exit 0."""
    env = dict(os.environ, PYTHONPATH=str(Path(cli.__file__).resolve().parents[2]), PYTHONIOENCODING="utf-8:strict")
    name = os.fsdecode(b"a\xff.nc")
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "elastocap",
            "simulate",
            "--gamma",
            "1",
            "--hinf",
            "5",
            "--t-end",
            "1e-4",
            "--cells",
            "20",
            "-o",
            name,
        ],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        timeout=60,
    )
    assert proc.returncode == 0 and proc.stderr == b"", proc.stderr
    assert b"written to a\\udcff.nc" in proc.stdout and (tmp_path / name).stat().st_size > 0
