"""The `elastocap` command: equilibria, figure, version, help and usage errors."""

import json
import subprocess
import sys

import pytest

from elastocap.cli import main


def run(*args):
    return subprocess.run([sys.executable, "-m", "elastocap", *args], capture_output=True, text=True, timeout=120)


def test_version_and_help():
    r = run("--version")
    assert r.returncode == 0 and r.stdout.startswith("elastocap ")
    r = run("--help")
    assert r.returncode == 0
    from elastocap.cli import COMMANDS

    lines = r.stdout.splitlines()
    for cmd in COMMANDS:  # one line per subcommand: its name followed by its help
        assert any(line.split()[:1] == [cmd] and len(line.split()) > 1 for line in lines), cmd


def test_equilibria_json_exact_keys(capsys):
    assert main(["equilibria", "--gamma", "100", "--hinf", "8", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert list(out) == ["gamma", "hinf", "adhesion", "bending", "edge", "rigid_force", "flooded", "equilibria"]
    assert out["rigid_force"] == pytest.approx(2 / 64)
    assert out["flooded"] is False and len(out["equilibria"]) == 3
    assert list(out["equilibria"][0]) == ["r_m", "h_m", "c", "force", "contact", "stable", "energy", "adhesion"]
    assert [e["stable"] for e in out["equilibria"]] == [True, False, True]


def test_equilibria_table_and_flooded(capsys):
    assert main(["equilibria", "--gamma", "100", "--hinf", "5"]) == 0
    text = capsys.readouterr().out
    assert "contact" in text and "stable" in text
    assert main(["equilibria", "--gamma", "100", "--hinf", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["flooded"] is True and out["equilibria"] == []


@pytest.mark.parametrize(
    "args,word",
    [
        (["equilibria", "--gamma", "-1", "--hinf", "8"], "--gamma"),
        (["equilibria", "--gamma", "nan", "--hinf", "8"], "--gamma"),
        (["equilibria", "--gamma", "1", "--hinf", "inf"], "--hinf"),
        (["equilibria", "--gamma", "abc", "--hinf", "0"], "--gamma"),
        (["figure", "99"], "unknown figure"),
        (["figure", "2a", "-o", "/nonexistent/dir/x.png"], "output"),
        (["figure", "2a", "-o", "x.jpg"], "output"),
        (["nosuchcommand"], "invalid choice"),
    ],
)
def test_usage_errors_one_line_exit_2(args, word):
    r = run(*args)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and word in lines[0], r.stderr
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize("name", ["2a", "2b", "3a", "3b", "4"])
def test_figures_write_files(tmp_path, name):
    from elastocap.figures import make_figure

    fig = make_figure(name)
    ax = fig.axes[0]
    assert ax.get_xlabel() and ax.get_ylabel()
    if name in ("2a", "2b", "4"):
        assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    for ext in (".png", ".svg"):
        path = tmp_path / f"f{name}{ext}"
        assert main(["figure", name, "-o", str(path)]) == 0
        assert path.stat().st_size > 5000
