"""Detachment figures 12 and 13: built from computed curves, the shaded area is the work."""

import numpy as np
import pytest

from elastocap.detachment import yank
from elastocap.figures import make_figure
from elastocap.figures.detachment_figs import HINF_PLOT_MAX
from elastocap.statics import equilibria


def _area(poly_collection):
    total = 0.0
    for path in poly_collection.get_paths():
        v = path.vertices
        x, y = v[:, 0], v[:, 1]
        total += 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    return total


def test_figure_12_shaded_area_is_the_yank_work_up_to_the_axis_end():
    fig = make_figure("12")
    ax_a, ax_b = fig.axes[:2]
    assert "H_\\infty" in ax_a.get_xlabel() and "F" in ax_a.get_ylabel()
    shaded = sum(_area(c) for c in ax_a.collections if c.get_array() is None)
    u_end = [e for e in equilibria(100.0, HINF_PLOT_MAX) if e.stable][0].energy
    expected = yank(100.0, 5.0).work + u_end  # int_5^20 F dH = W - int_20^inf F dH = W + U(20)
    assert shaded == pytest.approx(expected, rel=2e-4)  # trapezoidal polygon of ~700 rows
    assert len(ax_b.collections) >= 3  # dark pull-off areas and the light saved area


def test_figure_13_paths_over_regime_map():
    fig = make_figure("13", quick=True)
    ax = fig.axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    labels = [line.get_label() for line in ax.get_lines()]
    assert any(lab.startswith("yank") for lab in labels)
    assert any(lab.startswith("optimal") for lab in labels)
    styles = {line.get_label().split(",")[0]: line.get_linestyle() for line in ax.get_lines()}
    assert styles["yank"] == "--" and styles["optimal $\\Delta\\Gamma$ = 65.55"] == ":"


def test_figures_14a_14b_from_dynamic_runs():
    from elastocap.detachment import optimal_detachment
    from elastocap.detachment.dynamic import dynamic_yank
    from elastocap.figures.detachment_figs import figure_14a, figure_14b

    fig_b = figure_14b(rates=(0.5, 1.0), cells=100)
    ax = fig_b.axes[0]
    assert ax.get_xscale() == "log" and "W" in ax.get_ylabel()
    lines = {line.get_label(): line for line in ax.get_lines()}
    assert lines["quasi-static yank"].get_ydata()[0] == pytest.approx(yank(100.0, 5.0).work)
    assert lines["optimal quasi-static (peel to contact loss)"].get_ydata()[0] == pytest.approx(
        optimal_detachment(100.0, 5.0).work
    )
    xs = lines["dynamic yank"]
    assert list(xs.get_xdata()) == [0.5, 1.0]
    # the figure is the paper's sharp model: the same number as the library call with film=0
    assert xs.get_ydata()[1] == pytest.approx(dynamic_yank(100.0, 5.0, 1.0, cells=100, film=0).work, rel=1e-12)
    assert xs.get_ydata()[1] > xs.get_ydata()[0] > 0
    fig_a = figure_14a(rates=(1.0,), cells=100)  # reuses the cached run
    labels = [line.get_label() for line in fig_a.axes[0].get_lines()]
    assert labels[0].startswith("quasi-static") and "1" in labels[1]
