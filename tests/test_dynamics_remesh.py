"""Adaptive neck refinement: conservative positive remap, trigger, and a run that needs it."""

import numpy as np

from elastocap.dynamics import Mesh, SolverOptions, load, simulate
from elastocap.dynamics.remesh import NECK_CELLS, neck_mesh, remap


def neck_state(mesh, x0=0.6, width=0.012, depth=1e-2):
    x = mesh.nodes
    return (0.3 + 0.1 * x**2) * (1 - (1 - depth) * np.exp(-(((x - x0) / width) ** 2)))


def test_remap_conserves_volume_and_positivity():
    old = Mesh.graded(80)
    a = neck_state(old)
    new = Mesh.graded(80, neck=(0.6, 0.01, 20.0))
    b = remap(old, a, new)
    assert np.all(b > 0)
    assert abs((new.areas * b).sum() / (old.areas * a).sum() - 1) < 1e-14
    # a smooth profile is transferred accurately (node values; error falls with the spacing)
    smooth = lambda m: 1 + np.cos(3 * m.nodes)  # noqa: E731
    err = [np.abs(remap(m, smooth(m), new) - smooth(new)).max() for m in (Mesh.graded(80), Mesh.graded(160))]
    assert max(err) < 2e-4  # PCHIP + the O(h^2) volume rescaling


def test_neck_mesh_triggers_only_when_under_resolved():
    old = Mesh.graded(160)
    a = neck_state(old)
    assert np.count_nonzero(a < 2 * a.min()) < NECK_CELLS
    mesh, count = old, 0
    while (new := neck_mesh(mesh, neck_state(mesh), a_m=1.0)) is not None and count < 5:
        assert new.n == old.n
        mesh, count = new, count + 1
    b = neck_state(mesh)
    assert 1 <= count <= 3 and np.count_nonzero(b < 2 * b.min()) >= NECK_CELLS
    assert neck_mesh(old, 0.2 + 0 * a, a_m=1.0) is None  # no neck at all
    assert neck_mesh(old, a, a_m=0.05) is None  # minimum not deep compared with H_M


def test_adaptive_run_through_a_transient_neck(tmp_path):
    """Gamma = 150, H_inf = 5: a neck forms next to the meniscus; on the fixed default mesh it
    closes spuriously (t ~ 0.17), with refinement it stays open and agrees with a fixed mesh
    refined there by hand with twice the cells."""
    fixed = simulate(150.0, 5.0, 1.0, times=[0.5, 1.0], options=SolverOptions(adapt=False), film=0)
    assert fixed.status == "failed" and ("H <= 0" in fixed.message or "singular" in fixed.message)
    r = simulate(150.0, 5.0, 1.0, times=[0.1, 0.5, 1.0], film=0)
    assert r.status == "completed" and r.stats["nremesh"] >= 1
    assert np.max(np.abs(r.volume_error)) < 1e-10 and np.min(r.h) > 0
    assert not np.array_equal(r.nodes[0], r.nodes[-1])
    ref = simulate(150.0, 5.0, 1.0, mesh=Mesh.graded(640, neck=(0.985, 0.01, 40.0)), film=0, times=[0.1, 0.5, 1.0])
    assert abs(r.force[-1] / ref.force[-1] - 1) < 2e-3
    assert abs(r.h_min[-1] / ref.h_min[-1] - 1) < 0.1
    path = tmp_path / "adaptive.nc"
    r.to_netcdf(path)
    back = load(path)
    np.testing.assert_array_equal(back.nodes, r.nodes)
    np.testing.assert_array_equal(back.faces, r.faces)
    rr, hh = back.profile(1)
    assert np.all(np.diff(rr) > 0) and np.all(hh > 0)


def test_follow_mesh_keeps_a_fixed_share_of_cells_across_a_narrowing_neck():
    """The neck-following refinement (adapt="follow") puts ~n/16 cells across the neck
    whatever its width (X_* ~ t^-1/4 in eq:DimpleScaling); the remap stays conservative."""
    from elastocap.dynamics.remesh import FOLLOW_FRACTION, follow_mesh, neck_half_width

    def parabolic_neck(m, half):
        # H = H_min + curvature X^2 near the neck: H < 2 H_min on |X| < half exactly
        return 0.3 * np.minimum(1.0, (half / 0.1) ** 2 + ((m.nodes - 0.3) / 0.1) ** 2)

    n = 320
    target = FOLLOW_FRACTION * n
    for width in (0.03, 0.01, 0.003, 0.001):
        mesh = Mesh.graded(n)
        for _ in range(4):  # iterate: the half-width is re-measured on the refined mesh
            a = parabolic_neck(mesh, width)
            new = follow_mesh(mesh, a, a_m=1.0)
            b = remap(mesh, a, new)
            assert np.all(b > 0)
            assert abs((new.areas @ b) / (mesh.areas @ a) - 1) < 1e-14
            mesh = new
        a = parabolic_neck(mesh, width)
        cells = np.count_nonzero(a < 2 * a.min())
        assert 0.7 * target <= cells <= 1.5 * target, (width, cells)
        # the interpolated half-width is the exact one to O(h^2)
        assert abs(neck_half_width(mesh, a) / width - 1) < 0.02
    assert follow_mesh(Mesh.graded(n), 0.2 + 0 * Mesh.graded(n).nodes, a_m=1.0) is None


def test_adapt_argument_is_validated():
    import pytest

    with pytest.raises(ValueError, match="adapt"):
        simulate(10.0, 2.5, 1.0, mesh=40, options=SolverOptions(adapt="sometimes"))


def test_follow_run_remeshes_on_schedule_conserving_volume():
    """adapt="follow" on the dimple (Gamma = 10, H_inf = 2.5): one remesh per scheduled time
    (FOLLOW_PER_DECADE per decade from FOLLOW_START), volume conserved to round-off through
    every remap, H > 0, and the neck ends with its share of the cells (a fixed mesh of the same
    size has fewer there)."""
    from elastocap.dynamics.remesh import FOLLOW_CELLS
    from elastocap.dynamics.solver import FOLLOW_PER_DECADE, FOLLOW_START

    t_end, n = 1e4, 120
    r = simulate(10.0, 2.5, t_end, mesh=Mesh.graded(n, refinement=1.0), options=SolverOptions(adapt="follow"), film=0)
    assert r.status == "completed"
    scheduled = int(np.floor(FOLLOW_PER_DECADE * np.log10(t_end / FOLLOW_START) + 1e-9))
    assert r.stats["nremesh"] == scheduled  # t_end itself is not a remesh point
    # early on the neck is wide and needs no extra cells (the mesh stays put); later it moves
    assert 3 <= len({tuple(x) for x in r.nodes}) <= scheduled + 1
    assert np.max(np.abs(r.volume_error)) < 1e-12 and np.min(r.alpha) > 0
    a = r.alpha[-1]
    cells = np.count_nonzero(a < 2 * a.min())
    fixed = simulate(
        10.0, 2.5, t_end, mesh=Mesh.graded(n, refinement=1.0), options=SolverOptions(adapt=False), film=0, times=[t_end]
    )
    b = fixed.alpha[-1]
    assert cells >= 0.7 * FOLLOW_CELLS and cells > 2 * np.count_nonzero(b < 2 * b.min())


def test_a_remesh_transfer_failing_in_its_arithmetic_is_a_failed_run_with_its_data(monkeypatch):
    """A transfer whose Jacobian divides by zero (seen with the sheet on a coarse mesh: numba's
    'complex division by zero') ended `simulate` with a ZeroDivisionError and nothing kept."""
    import elastocap as ec
    from elastocap.dynamics import solver

    complete = ec.simulate(1000.0, 5.0, 100.0)
    assert complete.stats["nremesh"] >= 1 and complete.status == "completed"

    def singular(*args, **kwargs):
        raise ZeroDivisionError("complex division by zero")

    monkeypatch.setattr(solver, "_remeshed", singular)
    r = ec.simulate(1000.0, 5.0, 100.0)
    assert r.status == "failed" and "remeshing failed" in r.message and "ZeroDivisionError" in r.message
    assert r.stats["nremesh"] == 0 and 0.0 < r.t[-1] < 100.0 and r.t.size >= 2
    assert np.all(np.isfinite(r.force))
    # the run up to the failure is the complete run's (same steps until the first remesh)
    k = np.searchsorted(complete.t, r.t[-2])
    assert complete.t[k] == r.t[-2] and abs(complete.force[k] - r.force[-2]) <= 1e-12 * abs(complete.force[k])


def test_a_transfer_to_an_inadmissible_state_ends_the_run_on_the_last_good_one():
    """A sheet with beta = 1e-8 (Gamma = 1000, H_inf = 0.4): the 7th remesh's transfer gave R_M = 1.09
    and min H = -1880 (the dry annulus's Bessel layers overflow past the clamp), the integrator failed
    on it and its last sample was that state, with a NaN force.  The transfer is now checked like an
    accepted step: the run fails at the remesh and keeps the last admissible state."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow reaches the user either
        r = simulate(1000.0, 0.4, 1000.0, bending=1e-8)
    assert r.status == "failed" and "remeshing failed" in r.message and "not admissible" in r.message
    assert np.isfinite(r.force).all() and np.isfinite(r.h_m).all()
    assert r.h_min.min() > 0.0 and r.r_m.max() < 1.0
