"""Figure 6d: the loading protocol of sec:expts at the three experiments' own parameters.

The three protocol runs (about 2 s each) are computed once for the module through the
process-wide memo of :mod:`elastocap._cache`; the figure test then finds them there.
"""

from __future__ import annotations

import numpy as np
import pytest

from elastocap.paperdata.lab import HOLD, LOWER, PROTOCOLS_6D, RETRACT, data_6d


@pytest.fixture(scope="module")
def dynamics():
    return data_6d(sheet_runs=())  # the membrane's runs (the sheet's: tests/test_lab_sheet.py)


def test_every_protocol_run_lowers_holds_and_ruptures(dynamics):
    assert set(dynamics.runs) == set(PROTOCOLS_6D) == {"experiment-1", "experiment-2", "experiment-3"}
    for name, run in dynamics.runs.items():
        assert run.status == "detached", (name, run.status, run.events)
        assert any("detached" in e for e in run.events), name
        assert {LOWER, HOLD, RETRACT} <= set(np.unique(run.step)), name
        for arr in (run.time_s, run.gap_m, run.force_N, run.radius_m):
            assert np.all(np.isfinite(arr)), name
        assert np.all(np.diff(run.time_s) > 0), name
        # held for the protocol's 10 minutes at one gap
        held = run.step == HOLD
        assert np.ptp(run.gap_m[held]) == 0.0
        assert run.time_s[held][-1] - run.time_s[held][0] == pytest.approx(600.0, abs=20.0)


def test_snap_to_contact_is_within_one_stair_of_the_static_fold(dynamics):
    """Measured (5 um stairs from 0.62 mm): the force rose sharply after the stair to 0.570, 0.570,
    0.595 mm; the lower fold of the stable non-contacting branch is at 0.5729, 0.5721, 0.5970 mm.
    The snap happens on the first stair below the fold, never above it."""
    for name, run in dynamics.runs.items():
        fold = dynamics.fold_gaps[name]
        assert run.stair_m == pytest.approx(5e-6)
        assert np.isfinite(run.snap_gap), (name, run.events)
        assert fold - run.stair_m <= run.snap_gap <= fold, (name, run.snap_gap, fold)
        # before the last stair the membrane is not in contact: the force is far below the contacting force
        lowered = run.force_N[run.step == LOWER]
        assert lowered[0] < 0.1 * dynamics.hold_static_force[name]


def test_hold_force_approaches_the_static_contacting_force_from_below(dynamics):
    """Measured at the end of the 10-minute hold (default 35 nm film, 320 cells): 41.85, 49.47 and
    49.87 mN against the static stable contacting force at the hold gap of 52.98, 53.62 and
    52.96 mN, i.e. 79.0 %, 92.3 % and 94.2 %.  The hold is NOT within a few percent at Gamma = 1125:
    the fluid trapped under the membrane drains slowly (fig:DynamicForce b) and the force is still
    rising when the retraction starts; the static force is an upper bound the hold nears."""
    ratios = {}
    for name, run in dynamics.runs.items():
        f = run.force_N[run.step == HOLD]
        ratios[name] = f[-1] / dynamics.hold_static_force[name]
        assert 0.75 < ratios[name] < 1.0, (name, ratios[name])
    assert ratios["experiment-2"] > 0.9 and ratios["experiment-3"] > 0.9, ratios
    f1 = dynamics.runs["experiment-1"].force_N[dynamics.runs["experiment-1"].step == HOLD]
    assert f1[-1] > f1[0] * 1.05  # still approaching


def test_retraction_is_hysteretic(dynamics):
    """At every gap the approach visited above the snap, the retraction (still in contact) pulls
    with more than ten times the approach's force (measured: 2-3 mN approaching, 30-50 mN
    retracting); and contact is lost only near the static contacting branch's fold (0.91-0.93 mm)
    far above the snap gap."""
    for name, run in dynamics.runs.items():
        down = (run.step == LOWER) & (run.gap_m > run.snap_gap)
        up = np.flatnonzero(run.step == RETRACT)
        up = np.concatenate([[up[0] - 1], up])  # the retraction starts from the end of the hold
        assert run.step[up[0]] == HOLD
        g_up, f_up = run.gap_m[up], run.force_N[up]
        assert np.all(np.diff(g_up) > 0)
        shared = [(g, f) for g, f in zip(run.gap_m[down], run.force_N[down]) if g >= g_up[0]]
        assert len(shared) >= 3, name
        for g, f in shared:
            assert np.interp(g, g_up, f_up) > 10.0 * f, (name, g)
        # the force halves (loss of contact) well above the snap gap
        drop = g_up[np.argmax(f_up < 0.5 * f_up[0])]
        assert drop > run.snap_gap + 0.2e-3, (name, drop)


def test_figure_6d_writes_a_png(dynamics, tmp_path):
    from elastocap.cli import main

    out = tmp_path / "f6d.png"
    assert main(["figure", "6d", "--quick", "-o", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 50_000
    from elastocap.figures import make_figure

    fig = make_figure("6d", quick=True)
    axes = fig.axes
    assert len(axes) == 3 and len(axes[0].child_axes) == 1  # three panels, a zoom on the approach
    for ax in axes:
        assert ax.get_xlabel() and ax.get_ylabel() and "(" in ax.get_ylabel()
    assert len(axes[0].get_legend().get_texts()) == 3
    assert axes[0].get_yscale() == "log"


def test_paper_registers_6d_with_its_runs():
    from elastocap.figures import FIGURES
    from elastocap.paper import RUN_COSTS, plan

    entry = FIGURES["6d"]
    assert entry.quick and entry.data == "lab:6d" and entry.draw == "lab_figs:figure_6d"
    assert entry.label == "fig:Experiment" and "beyond the paper" in entry.caption.lower()
    units, _ = plan(["6d"])
    specs = [s for ss in units.values() for s in ss] if isinstance(units, dict) else list(units)
    runs = [s for s in specs if s.name == "experiment_protocol_run"]
    assert len(runs) == len(set(runs)) == 6  # the membrane's and the sheet's
    assert sum(dict(s.kwargs).get("sheet_model") == "bending" for s in runs) == 3
    assert "experiment_protocol_run" in RUN_COSTS
