"""The laboratory's protocols with the sheet's own bending stiffness (sheet_model="bending").

References: the membrane's runs (beta -> 0), the invariants of the hand-off between runs (volume,
meniscus radius and time kept across a fresh mesh), the time-scale identity of the viscosity, and
hand computations for the map's verdict and the estimates at the seal.  Numbers in comments were
measured with these tests' settings.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from elastocap.dynamics import Mesh, simulate
from elastocap.lab import Protocol, preset
from elastocap.lab.adhesion_map import MAP_OUTPUTS, adhesion_map_point, map_system, reproduces
from elastocap.lab.handoff import fresh_mesh_start, next_segment
from elastocap.physics import Physics


def _hold_force(system, seconds=1.0, cells=60):
    r = Protocol([f"hold for {seconds:g} s"], system).run(mesh=cells)
    assert r.status == "completed", r.message
    return r, float(r.force_N[-1])


def test_presets_carry_the_papers_sheet_and_the_model_is_a_field():
    s = preset("load-test")
    assert (s.youngs_modulus, s.thickness, s.poisson_ratio) == pytest.approx((200e3, 100e-6, 0.5), rel=1e-12)
    assert s.sheet_model == "membrane" and s.physics.bending == 0.0
    sheet = s.with_(sheet_model="bending")
    # B = E tau^3 / (12 (1 - nu^2)) = 2.22e-8 N m, beta = B / (T L^2) with T = 2 N/m, L = 15 mm
    b = 200e3 * 1e-12 / (12 * 0.75)
    assert sheet.physics.bending == pytest.approx(b / (2.0 * 0.015**2), rel=1e-9)


def test_a_protocol_runs_with_the_sheets_physics_and_tends_to_the_membrane():
    """Hold 1 s at the load test (60 cells): the runs carry the sheet's beta; a thinner sheet
    (beta ~ 1e-6) is nearer the membrane than the paper's (beta = 4.9e-5): measured force
    differences 4.7 % and ~0.7 % of the membrane's."""
    base = preset("load-test")
    _, f0 = _hold_force(base)
    sheet = base.with_(sheet_model="bending")
    run, f1 = _hold_force(sheet)
    assert all(seg.params["bending"] == sheet.bending for seg in run.segments)
    thin = sheet.with_(thickness="27 um")
    assert thin.bending == pytest.approx(1.0e-6, rel=0.05)
    _, f2 = _hold_force(thin)
    assert abs(f1 - f0) > 0.01 * f0  # the sheet's stiffness is seen
    assert abs(f2 - f0) < 0.3 * abs(f1 - f0)  # sqrt(1e-6 / 4.9e-5) = 0.14


def test_a_bending_run_is_carried_over_to_a_fresh_smooth_mesh():
    """A non-contacting sheet on a mesh refined at the meniscus goes on on the default bending mesh
    of its cell count: the time continues, the volume and R_M are kept by the transfer."""
    phys = Physics(film=0.0, bending=1e-3)
    fine = Mesh.graded(60, refinement=60.0, smooth=True)
    state = simulate(1.0, 5.0, 0.2, physics=phys, mesh=fine)
    assert fresh_mesh_start(state) is not None  # refined and not in contact: a fresh mesh is due
    t0 = float(state.t[-1])
    res, note = next_segment(
        state,
        lambda origin: (5.0, 1.0),
        0.1,
        np.array([t0 + 0.05, t0 + 0.1]),
        fresh=True,
        stop_hinf=100.0,
        physics=phys,
    )
    assert note and "fresh 60-cell mesh" in note
    assert np.array_equal(res.mesh.nodes, Mesh.graded(60, smooth=True).nodes)
    assert res.t[0] == t0 and res.t[-1] == pytest.approx(t0 + 0.1, rel=1e-14)
    # the transfer keeps R_M; relaxing its stiff transient moves it by 3e-9 (measured)
    assert res.r_m[0] == pytest.approx(state.r_m[-1], rel=1e-7)
    assert np.max(np.abs(res.volume_error)) < 1e-13
    # the state settles towards the same equilibrium as on the fine mesh (O(h^2) apart)
    ref = simulate(1.0, 5.0, 0.1, initial=state, physics=phys)
    assert res.force[-1] == pytest.approx(ref.force[-1], rel=1e-3)


def test_continuing_a_bending_result_on_another_mesh_relaxes_the_transfer():
    """``simulate(initial=Result, mesh=...)`` of a sheet: the transferred state starts where the
    Result ended (force within 1e-3) and the run completes (a plain transfer's stiff transient
    is relaxed by the bending closure's transferred_state)."""
    phys = Physics(film=0.0, bending=1e-3)
    first = simulate(1.0, 5.0, 0.2, physics=phys, mesh=80)
    other = Mesh.graded(50, smooth=True)
    cont = simulate(1.0, 5.0, 0.1, initial=first, mesh=other, times=[first.t[-1] + 1e-6, first.t[-1] + 0.1])
    assert cont.status == "completed" and cont.params["bending"] == 1e-3
    assert cont.force[0] == pytest.approx(first.force[-1], rel=1e-3)
    assert np.max(np.abs(cont.volume_error)) < 1e-13


def test_reproduces_reads_the_experiment_as_stated():
    waits = (1.0, 4.0, 10.0, 15.0)
    assert reproduces(waits, [0, 0, 1, 1]) is True
    assert reproduces(waits, [0, 0, 0, 1]) is False  # 10 s must hold too
    assert reproduces(waits, [1, 0, 1, 1]) is False  # 1 s must drop
    assert reproduces(waits, [0, 0, 0, 0]) is False
    assert reproduces(waits, [0, math.nan, 1, 1]) is None
    assert reproduces((1.0, 7.0, 10.0), [0, 1, 1]) is True  # a wait between 4 and 10 s decides nothing


def test_viscosity_only_rescales_time():
    """At fixed W and film the test depends on t_wait / t* alone: mu = 0.03 Pa s with a 1 s wait is
    mu = 0.15 Pa s with a 5 s wait (force at lift equal; t_hold scaled by the ratio of t*)."""
    a = adhesion_map_point(0.0, 44.0, 1.0, 0.03, cells=60)
    b = adhesion_map_point(0.0, 44.0, 5.0, 0.15, cells=60)
    assert set(a) == set(MAP_OUTPUTS)
    assert a["t_star"] * 5.0 == pytest.approx(b["t_star"], rel=1e-12)
    assert a["force_at_lift"] == pytest.approx(b["force_at_lift"], rel=1e-6)
    assert a["outcome"] == b["outcome"] == "detached" and a["held"] == 0.0
    assert a["t_hold"] * 5.0 == pytest.approx(b["t_hold"], rel=1e-4)
    assert a["beta"] == pytest.approx(4.938e-5, rel=1e-3) and a["load"] == pytest.approx(0.0264780, rel=1e-5)


def test_map_system_sets_adhesion_film_viscosity_and_model():
    s = map_system(2.0, 5.0, 0.03, "membrane")
    assert s.adhesion == pytest.approx(2.0, rel=1e-12) and s.film_thickness == pytest.approx(5e-9)
    assert s.viscosity == 0.03 and s.physics.bending == 0.0
    assert map_system().film_thickness is None and map_system().physics.bending > 0


def test_the_sweep_registers_the_map_task():
    from elastocap.sweep.tasks import TASKS, task_parameters

    spec = TASKS["adhesion_map"]
    assert spec.outputs == MAP_OUTPUTS
    required, optional = task_parameters(spec)
    assert required == ["adhesion", "film_nm", "t_wait", "viscosity"]
    assert {"sheet_model", "cells", "t_max"} <= set(optional)


def test_seal_estimates_by_hand():
    from elastocap.paperdata.adhesion_map import seal_estimates

    s = preset("load-test").with_(sheet_model="bending")
    est = seal_estimates(s, 5e-8, 5e-3)
    p = 2 * 0.029 / 5e-8  # gamma_s cos(theta) = 29 mN/m exactly in the preset
    assert est["suction"] == pytest.approx(p, rel=1e-9) and est["suction_over_modulus"] == pytest.approx(p / 200e3)
    h = 5e-8 / (10e-9 / 0.015**2)  # H_M in units of V/L^2
    width = (s.bending * h * h / (2 * s.gamma)) ** 0.25 * 0.015
    assert est["seal_width"] == pytest.approx(width, rel=1e-9)
    assert est["coating_deflection"] == pytest.approx(p * width / (200e3 / 0.75), rel=1e-9)
    assert est["coating_over_film"] == pytest.approx(est["coating_deflection"] / s.film_thickness_used)
    assert est["perimeter_bending_lengths"] == pytest.approx(2 * math.pi * 5e-3 / s.bending_length)


def _map_numbers(reproducing):
    return {
        "adhesions": [0.0, 2.0],
        "films": [5.0, 200.0],
        "waits": [4.0, 10.0],
        "viscosities": [0.03, 0.15],
        "n": 16,
        "n_regions": 8,
        "reproducing": reproducing,
        "undecided": [],
        "outcomes": {"detached": 16},
        "f_min": 3.6e-3,
        "f_max": 4.1e-3,
        "hold_max": 1.7,
        "load": 0.0265,
        "beta": 4.9e-5,
        "film_nm": 44.0,
        "h_m": 5e-8,
        "r_m": 5e-3,
        "seal_wait": 15.0,
        "suction": 1.16e6,
        "suction_over_modulus": 5.8,
        "seal_width": 5.6e-6,
        "coating_deflection": 2.4e-5,
        "coating_over_film": 550.0,
        "perimeter_bending_lengths": 300.0,
        "bending_length": 1.05e-4,
    }


def test_the_map_claim_says_disagreement_unless_a_region_reproduces():
    from elastocap.paperdata.claims import CLAIMS

    claim = next(c for c in CLAIMS if c.text.startswith("Adhesion test mapped"))
    assert claim.finding and claim.follows == "9d"
    text = claim.phrased(_map_numbers([]))
    assert text.startswith("DISAGREEMENT: no region") and "µm" in text and "sec:concl" in text
    assert not claim.agrees(_map_numbers([]))
    found = _map_numbers([(2.0, 5.0, 0.03)])
    assert claim.agrees(found) and claim.phrased(found).startswith("agreement in W = 2, film 5 nm")


def test_a_finding_does_not_decide_the_exit_status():
    from elastocap.paper import ClaimResult, Report

    report = Report(outdir=".")
    report.claims = [
        ClaimResult("a statics claim", "1", ("2a",), "1", True),
        ClaimResult("an experiment", "held", ("9d",), "dropped", False, finding=True),
    ]
    assert report.complete
    report.claims.append(ClaimResult("another statics claim", "2", ("2a",), "3", False))
    assert not report.complete


def test_the_sheets_loading_protocol_holds_below_its_own_static_contact_force():
    """Figure 6d's sheet run of experiment 1 (beta = 2.0e-5, 320 cells): it lowers, snaps on the
    membrane's stair (0.570 mm, below both folds), holds and ruptures; at the end of the hold its
    force is below the stable contacting force of the bending statics at the hold gap.  Measured:
    47.92 mN against 52.64 mN (91.0 %), where the membrane reaches 41.85 of 52.98 mN (79.0 %): the
    sheet's dimple drains faster."""
    from elastocap.paperdata.lab import HOLD, LOWER, RETRACT, data_6d

    d = data_6d(sheet_runs=("experiment-1",))
    sheet, membrane = d.runs_sheet["experiment-1"], d.runs["experiment-1"]
    assert sheet.status == "detached" and {LOWER, HOLD, RETRACT} <= set(np.unique(sheet.step))
    assert sheet.snap_gap == pytest.approx(membrane.snap_gap, abs=1e-9)
    system = d.tables["experiment-1"][0].with_(sheet_model="bending")
    gap = float(sheet.gap_m[sheet.step == HOLD][-1])
    static = max(e.force for e in system.with_(gap=gap).equilibria() if e.stable and e.contact)
    f_hold = float(sheet.force_N[sheet.step == HOLD][-1])
    assert 0.85 * static < f_hold < static
    f_membrane = float(membrane.force_N[membrane.step == HOLD][-1])
    assert f_hold / static > f_membrane / d.hold_static_force["experiment-1"] + 0.05


@pytest.mark.slow
def test_the_map_runs_as_a_sweep_and_matches_the_direct_call(tmp_path):
    """(22 s: a worker process and its compilation.)  Two points of the map through ``run_sweep``
    on one local worker: the store holds what
    :func:`adhesion_map_point` returns called directly (the outcome a string, the numbers equal)."""
    from elastocap.sweep import load_sweep, run_sweep

    rep = run_sweep(
        "adhesion_map",
        grid={"adhesion": [0.0], "film_nm": [44.0], "t_wait": [1.0, 4.0], "viscosity": [0.15]},
        fixed={"cells": 60},
        store=tmp_path / "map",
        workers=1,
        progress=False,
    )
    assert rep.n_run == 2 and rep.n_failed == 0
    ds = load_sweep(tmp_path / "map")
    for tw in (1.0, 4.0):
        row = ds.sel(adhesion=0.0, film_nm=44.0, t_wait=tw, viscosity=0.15)
        direct = adhesion_map_point(0.0, 44.0, tw, 0.15, cells=60)
        assert str(row.outcome.values) == direct["outcome"] == "detached"
        for key in ("force_at_lift", "t_hold", "beta", "eps", "h_m_at_lift"):
            assert float(row[key]) == pytest.approx(direct[key], rel=1e-9), key


def test_the_table_shows_a_finding_as_agreement_or_disagreement():
    from elastocap.paper import ClaimResult, Report, render_html

    report = Report(outdir=".")
    report.claims = [
        ClaimResult("an experiment", "held", ("9d",), "dropped", False, finding=True),
        ClaimResult("another", "held", ("9d",), "held", True, finding=True),
    ]
    page = render_html(report)
    assert "DISAGREEMENT" in page and "agreement</span>" in page and page.count("(experiment; a finding)") == 2


def test_the_map_claim_names_a_region_a_failed_run_leaves_undecided():
    """The paper's map (80 cells) has a failed load step (W = 2, 5 nm, 4 s, 0.03 Pa s: 'failed', no
    longer 'attached'); the table said '1 regions undecided (a run failed)' without saying where."""
    from elastocap.paperdata.claims import CLAIMS

    claim = next(c for c in CLAIMS if c.text.startswith("Adhesion test mapped"))
    one = _map_numbers([]) | {"undecided": [(2.0, 5.0, 0.03)], "outcomes": {"detached": 15, "failed": 1}}
    text = claim.phrased(one)
    assert "; 1 region undecided, a deciding run failed: W = 2, film 5 nm, μ = 0.03 Pa s." in text
    assert "1 failed" in text and not claim.agrees(one)
    two = one | {"undecided": [(2.0, 5.0, 0.03), (2.0, 5.0, 0.15)]}
    assert "; 2 regions undecided, a deciding run failed: W = 2, film 5 nm, μ = 0.03 Pa s; W = 2" in claim.phrased(two)
    assert "undecided" not in claim.phrased(_map_numbers([]))
