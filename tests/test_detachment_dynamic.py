"""Dynamic (constant-rate) yanking: the H* criteria, the quasi-static tail, the approach to the quasi-static work."""

import math

import numpy as np
import pytest

from elastocap.detachment import dynamic as dynamic_module
from elastocap.detachment import yank
from elastocap.detachment.dynamic import FORCE_RTOL, WINDOW_RATIO, WORK_RTOL, dynamic_yank
from elastocap.statics import equilibria

G0, H0 = 100.0, 5.0


@pytest.mark.parametrize(
    "args, name",
    [
        ((G0, H0, -1.0), "rate"),
        ((G0, H0, 0.0), "rate"),
        ((G0, 10.0, 1.0), "hinf"),
        ((G0, H0, 1.0, {"cells": 3}), "cells"),
        ((G0, H0, 1.0, {"lifted_cells": 5}), "lifted_cells"),
        ((G0, H0, 1.0, {"lifted_cells": 40.5}), "lifted_cells"),
    ],
)
def test_bad_input(args, name):
    kw = args[3] if len(args) > 3 else {}
    with pytest.raises(ValueError, match=f"`{name}`"):
        dynamic_yank(*args[:3], **kw)


def test_slow_pull_meets_criteria_and_adds_exact_tail():
    d = dynamic_yank(G0, H0, 1.0, cells=100)
    assert d.status == "detached", d.message
    assert d.h_star >= WINDOW_RATIO * H0
    assert d.force_error <= FORCE_RTOL and d.work_error <= WORK_RTOL
    u_star = [e for e in equilibria(G0, d.h_star) if e.stable][0].energy
    assert d.work_tail == pytest.approx(-u_star, rel=1e-12)  # quasi-static H* -> inf: U(inf) = 0
    assert d.work == pytest.approx(d.work_dynamic + d.work_tail, rel=1e-14)
    # independent: trapezoid of the returned samples
    assert d.work_dynamic == pytest.approx(np.trapezoid(d.pull_force, d.pull_hinf), rel=1e-12)
    w_qs = yank(G0, H0).work
    assert 0.0 < (d.work - w_qs) / w_qs < 0.1  # viscous resistance adds work; rate 1 is still gentle
    assert d.peak_hinf < 8.3427  # the peak precedes the quasi-static snap at a slow pull
    assert math.isfinite(d.peak_force) and d.peak_force >= d.pull_force[0]


@pytest.mark.slow
def test_work_decreases_monotonically_towards_quasi_static_as_rate_drops():
    w_qs = yank(G0, H0).work
    gaps = []
    for rate in (10.0, 1.0, 0.1):
        d = dynamic_yank(G0, H0, rate)
        assert d.status == "detached", d.message
        gaps.append((d.work - w_qs) / w_qs)
        print(f"rate {rate:g}: W = {d.work:.6f}, gap {100 * gaps[-1]:.3f} %, H* = {d.h_star:.3f}")
    assert gaps[0] > gaps[1] > gaps[2]
    assert abs(gaps[2]) < 0.03


def test_fast_pull_is_mesh_converged_to_H12():
    """A fast pull (rate 100) stopped at H_inf = 12: 320 and 640 cells agree to 1e-3 (criteria untestable there)."""
    ws = []
    for cells in (320, 640):
        d = dynamic_yank(G0, H0, 100.0, cells=cells, stages=(2.4,))
        assert d.status == "unconverged" and d.h_star == pytest.approx(12.0)
        assert math.isnan(d.force_error)
        ws.append(d.work_dynamic)
    assert ws[0] == pytest.approx(ws[1], rel=1e-3)
    assert ws[0] > 2.0 * (yank(G0, H0).parts["before_snap"])  # viscous resistance: far above quasi-static


def test_coarse_mesh_after_lift_off_keeps_the_work(monkeypatch):
    """Moving to the coarse mesh once the membrane has left the plate changes int F dH by < 1e-6.

    Same output grid in both runs (no snap refinement), pull to H_inf = 12 on 100 cells.
    """
    monkeypatch.setattr(dynamic_module, "SNAP_REFINE", 1)
    kw = {"cells": 100, "stages": (2.4,)}
    lifted = dynamic_yank(G0, H0, 1.0, **kw)
    fine = dynamic_yank(G0, H0, 1.0, lifted_cells=None, **kw)
    snap = yank(G0, H0).path.snaps[0].hinf
    assert snap <= lifted.stats["lifted_at"] < 12.0 and "lifted_at" not in fine.stats
    assert lifted.h_star == fine.h_star == pytest.approx(12.0)
    assert lifted.work_dynamic == pytest.approx(fine.work_dynamic, rel=1e-6)
    got = np.interp(fine.pull_hinf, lifted.pull_hinf, lifted.pull_force)
    # at the dynamic release (F falls by 90 % within one output spacing, H_inf = 8.55..8.58) each
    # run is off one at rtol = 1e-9 by up to 8e-4 (the integration error of the near-singular
    # release), elsewhere by < 2e-6: there the curves agree to the runs' accuracy
    steep = np.abs(np.gradient(fine.pull_force)) > 0.05 * np.abs(fine.pull_force)
    assert 1 <= steep.sum() <= 6
    np.testing.assert_allclose(got[~steep], fine.pull_force[~steep], rtol=1e-4)
    np.testing.assert_allclose(got[steep], fine.pull_force[steep], rtol=2e-3)


@pytest.mark.slow
def test_snap_quadrature_converges_with_the_output_refinement(monkeypatch):
    """The snap falls between two samples: refining the output there converges int F dH."""
    works = {}
    for refine in (1, 10, 100):
        monkeypatch.setattr(dynamic_module, "SNAP_REFINE", refine)
        works[refine] = dynamic_yank(G0, H0, 1.0, cells=100, stages=(2.4,)).work_dynamic
    err_10 = abs(works[10] - works[100])
    err_1 = abs(works[1] - works[100])
    print(works)
    assert err_10 < 1e-5 * works[100]
    assert err_1 > 10 * err_10  # the unrefined grid's error is the snap's Delta F dH / 2


def test_yank_path_matches_the_path_follower():
    """The height-by-height quasi-static yank gives follow_path's states and works (across the snap)."""
    from elastocap.detachment.quasistatic import follow_path, hinf_to

    qs = yank(G0, H0)
    path = dynamic_module._YankPath(G0, qs)
    h_snap = qs.path.snaps[0].hinf
    for a, b in ((5.5, 7.0), (6.0, h_snap), (7.0, 12.0), (h_snap * 1.001, 30.0), (9.0, 45.0)):
        pw = follow_path(G0, H0, [hinf_to(a), hinf_to(b)])
        work = sum(p.work for p in pw.pieces if p.segment == 1)
        assert path.work(a, b) == pytest.approx(work, rel=1e-13, abs=1e-15)
        followed = follow_path(G0, H0, [hinf_to(b)])
        eq = [e for e in equilibria(G0, b) if e.stable][0 if followed.snaps else -1]
        assert path.state(b).force == eq.force


def test_deprecated_pull_names_warn_and_alias():
    """``hinf``/``force`` of a DynamicDetachment were the sampled pull: kept as warning aliases."""
    from elastocap.detachment.dynamic import DynamicDetachment

    d = DynamicDetachment(
        100.0,
        5.0,
        1.0,
        1.0,
        0.5,
        6.0,
        0.0,
        0.0,
        0.3,
        5.5,
        1.4,
        "detached",
        "",
        np.array([5.0, 6.0]),
        np.array([0.3, 0.1]),
    )
    with pytest.warns(DeprecationWarning, match="pull_hinf"):
        assert d.hinf is d.pull_hinf
    with pytest.warns(DeprecationWarning, match="pull_force"):
        assert d.force is d.pull_force
    assert d.as_dict()["hinf"] == 5.0  # the start height, as before
