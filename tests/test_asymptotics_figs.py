"""Tests of the Jones-Wilson figure (data drawn = library data, labelled axes)."""

import numpy as np

from elastocap.asymptotics import jones_wilson
from elastocap.cli import main
from elastocap.figures import FIGURES, make_figure


def test_jones_wilson_figure_draws_solution_and_asymptotes():
    assert "jones-wilson" in FIGURES
    fig = make_figure("jones-wilson")
    ax, bx = fig.axes[:2]
    jw = jones_wilson()
    line = ax.get_lines()[0]
    z, g = line.get_xdata(), line.get_ydata()
    np.testing.assert_allclose(g, jw(z), rtol=1e-14)
    assert ax.get_xlabel() == "$z$" and ax.get_ylabel() == "$g$"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("-z + c" in s for s in labels) and any("z^2" in s for s in labels)
    # far-right parabola: drawn curve meets g at z = 8 to plotting accuracy
    par = [ln for ln in ax.get_lines() if "z^2" in ln.get_label()][0]
    assert abs(par.get_ydata()[-1] - jw(par.get_xdata()[-1])) < 1e-3
    assert bx.get_xscale() == "log" and bx.get_yscale() == "log"


def test_figure_command_writes_png(tmp_path, capsys):
    out = tmp_path / "jw.png"
    assert main(["figure", "jones-wilson", "-o", str(out)]) == 0
    assert out.stat().st_size > 10_000
