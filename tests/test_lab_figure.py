"""Tests of the lab's dimensional branch tables and figure 6."""

from __future__ import annotations

import numpy as np
import pytest

from elastocap.lab import preset


def test_branch_table_si_agrees_with_equilibria():
    """Interpolating the SI table at a gap reproduces the independently solved equilibria."""
    s = preset("experiment-1")
    df = s.branch_table(n=2000)
    assert df.gap.max() <= 0.15 * s.radius * (1 + 1e-12)
    g = df.gap.to_numpy() - s.gap
    idx = np.nonzero(np.sign(g[:-1]) != np.sign(g[1:]))[0]
    eqs = s.equilibria()
    assert len(idx) == len(eqs) == 3
    f = df.force.to_numpy()
    w = g[idx] / (g[idx] - g[idx + 1])  # linear interpolation to the root gap = s.gap
    forces = sorted(f[idx] + w * (f[idx + 1] - f[idx]))
    np.testing.assert_allclose(forces, sorted(e.force for e in eqs), rtol=2e-3)
    # the flooding end: meniscus at the clamp
    assert df.r_m.iloc[-1] == pytest.approx(s.radius, rel=1e-3)


def test_figure_6_builds_two_labelled_panels():
    from elastocap.figures import make_figure

    fig = make_figure("6", quick=True)
    ax_f, ax_r = fig.axes
    assert "mN" in ax_f.get_ylabel() and "mm" in ax_r.get_ylabel()
    assert "h_\\infty" in ax_f.get_xlabel()
    assert ax_f.get_yscale() == "log"
    # three experiments, each with contact / non-contact / unstable pieces
    styles = {(round(line.get_linewidth(), 1), line.get_linestyle()) for line in ax_f.lines}
    assert {(2.6, "-"), (1.1, "-"), (1.1, "--")} <= styles
    assert len(ax_f.get_legend().get_texts()) == 3
