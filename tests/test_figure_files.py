"""Figure files are deterministic and guarded; one gravity constant for the whole package."""

import re
from pathlib import Path

import pytest

import elastocap.figures as figs
import elastocap.figures.render as render
from elastocap.figures.style import new_figure

SRC = Path(figs.__file__).resolve().parents[1]


def _tiny(name, quick=False):
    fig, ax = new_figure()
    ax.loglog([1, 10, 100], [2, 0.02, 2e-4], label="F")
    ax.set_xlabel(r"$H_\infty$")
    ax.legend()
    return fig


@pytest.mark.parametrize("ext", ["svg", "pdf", "png"])
def test_the_same_figure_gives_the_same_bytes(tmp_path, monkeypatch, ext):
    monkeypatch.setattr(render, "make_figure", _tiny)
    a, b = tmp_path / f"a.{ext}", tmp_path / f"b.{ext}"
    figs.save_figure("2a", str(a), dpi=50)
    figs.save_figure("2a", str(b), dpi=50)
    assert a.read_bytes() == b.read_bytes()
    if ext == "svg":
        assert b"<dc:date>" not in a.read_bytes()
    if ext == "pdf":
        assert b"/CreationDate" not in a.read_bytes()


@pytest.mark.parametrize(
    "kwargs, why",
    [
        (dict(dpi=100000), "`dpi` must be an integer from 10 to 1200"),
        (dict(dpi=0), "`dpi`"),
        (dict(dpi=72.5), "`dpi`"),
        (dict(path="x.gif"), "must end in .png, .pdf, .svg"),
        (dict(path="/no/such/dir/x.png"), "does not exist"),
        (dict(name="99"), "unknown figure"),
    ],
)
def test_bad_figure_requests_are_refused_before_the_figure_is_built(tmp_path, monkeypatch, kwargs, why):
    def never(name, quick=False):
        raise AssertionError("figure built before its arguments were checked")

    monkeypatch.setattr(render, "make_figure", never)
    args = {"name": "2a", "path": str(tmp_path / "x.png"), "dpi": 100} | kwargs
    with pytest.raises(ValueError, match=re.escape(why)):
        figs.save_figure(args["name"], args["path"], dpi=args["dpi"])


def test_figure_dpi_is_refused_on_the_command_line(capsys):
    from elastocap.cli import main

    assert main(["figure", "2a", "-o", "x.png", "--dpi", "100000"]) == 2
    assert "--dpi must be an integer from 10 to 1200" in capsys.readouterr().err


def test_one_gravity_constant(monkeypatch):
    """The paper's load-test claim weighs the load with the package's STANDARD_GRAVITY."""
    from elastocap.lab import presets
    from elastocap.paperdata import claims

    claim = next(c for c in claims.CLAIMS if c.numbers is claims.load_capacity)
    text, ok = claim.evaluate()
    assert ok and f"load {2.7e-3 * presets.STANDARD_GRAVITY * 1e3:.1f} mN" in text
    monkeypatch.setattr(presets, "STANDARD_GRAVITY", 1000.0)  # a heavier planet: the claim follows
    text, ok = claim.evaluate()
    assert "load 2700.0 mN" in text and not ok
    literals = [
        (p.name, m.group())
        for p in SRC.rglob("*.py")
        for m in re.finditer(r"(?<![\d.])9\.8\d*", p.read_text(encoding="utf-8"))
    ]
    assert literals == [("presets.py", "9.80665")]
