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


def test_figure_7_tension_change_ends_on_the_static_force():
    """The run from strong adhesion loses contact in the ramp and relaxes to the static force."""
    from elastocap.figures import make_figure
    from elastocap.statics import equilibria

    s = preset("tension-change")
    fig = make_figure("7", quick=True)
    (ax,) = fig.axes
    assert "mN" in ax.get_ylabel() and "s" in ax.get_xlabel()
    dyn = [ln for ln in ax.lines if ln.get_label().startswith("dynamics")]
    assert len(dyn) == 1 and "failed" not in dyn[0].get_label()
    t, f = dyn[0].get_data()
    g_after = float(s.gamma_from_tension(7.1))
    (after,) = [e for e in equilibria(g_after, s.hinf) if e.stable]
    assert not after.contact
    assert f[-1] == pytest.approx(float(s.force_to_si(after.force)) * 1e3, rel=1e-3)
    before = max(e.force for e in equilibria(s.gamma, s.hinf) if e.stable)
    assert f[t < 60].mean() == pytest.approx(float(s.force_to_si(before)) * 1e3, rel=0.03)
    assert f[(t > 60) & (t < 70)].max() > f[t < 60].max()  # the dynamic overshoot in the ramp
    assert any(p.get_label().startswith("tension ramp") for p in ax.patches)


def test_figure_9d_at_the_tests_own_gamma():
    """fig:WaitExpt at Gamma = 1652 with the film: every wait up to 100 s drops the load, a longer
    wait holds it longer, and the force at lift stays below the load (the sealed drop)."""
    from elastocap.figures import FIGURES, make_figure
    from elastocap.paperdata.lab import data_9d, load_of_test

    fig = make_figure("9d", quick=True)
    ax, axf, axm = fig.axes
    assert ax.get_xscale() == ax.get_yscale() == "log"
    lines = {ln.get_label(): ln for ln in ax.lines}
    flat = next(v for k, v in lines.items() if "flat start" in k and k.endswith("detaches"))
    tw, th = flat.get_data()
    assert len(tw) == 3 and np.all(np.diff(th) > 0)  # a longer wait holds longer
    d = data_9d(**FIGURES["9d"].parameters(quick=True))
    assert d.system.gamma == pytest.approx(1651.64, rel=1e-4)
    for r in (*d.tests_flat, *d.tests_approach, *d.tests_sheet):
        assert r.outcome == "detached" and r.force_at_lift < load_of_test()
    assert d.hold_flat.force.max() < load_of_test() < d.hold_flat.static_force  # statics would hold it
    texts = " ".join(t.get_text() for t in ax.texts)
    assert "peeling" in texts and "4$ s" in texts and "10$ s" in texts and "nm film" in texts
    assert "sec:concl" in texts  # where the paper says it
    assert any("sheet" in k for k in lines) and "regions show the experiment" in axm.get_title()
