"""Dynamic (constant-rate) yanking: the H* criteria, the quasi-static tail, the approach to the quasi-static work."""

import math

import numpy as np
import pytest

from elastocap.detachment import yank
from elastocap.detachment.dynamic import FORCE_RTOL, WINDOW_RATIO, WORK_RTOL, dynamic_yank
from elastocap.statics import equilibria

G0, H0 = 100.0, 5.0


@pytest.mark.parametrize("args, name", [((G0, H0, -1.0), "rate"), ((G0, H0, 0.0), "rate"),
                                        ((G0, 10.0, 1.0), "hinf"), ((G0, H0, 1.0, {"cells": 3}), "cells")])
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
    assert d.work_dynamic == pytest.approx(np.trapezoid(d.force, d.hinf), rel=1e-12)
    w_qs = yank(G0, H0).work
    assert 0.0 < (d.work - w_qs) / w_qs < 0.1  # viscous resistance adds work; rate 1 is still gentle
    assert d.peak_hinf < 8.3427  # the peak precedes the quasi-static snap at a slow pull
    assert math.isfinite(d.peak_force) and d.peak_force >= d.force[0]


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
