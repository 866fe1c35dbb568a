"""Adaptive neck refinement: conservative positive remap, trigger, and a run that needs it."""

import numpy as np

from elastocap.dynamics import Mesh, load, simulate
from elastocap.dynamics.remesh import NECK_CELLS, neck_mesh, remap


def neck_state(mesh, x0=0.6, width=0.012, depth=1e-2):
    x = mesh.nodes
    return (0.3 + 0.1 * x**2) * (1 - (1 - depth) * np.exp(-((x - x0) / width) ** 2))


def test_remap_conserves_volume_and_positivity():
    old = Mesh.graded(80)
    a = neck_state(old)
    new = Mesh.graded(80, neck=(0.6, 0.01, 20.0))
    b = remap(old, a, new)
    assert np.all(b > 0)
    assert abs((new.areas * b).sum() / (old.areas * a).sum() - 1) < 1e-14
    # a smooth profile is transferred accurately (node values; error falls with the spacing)
    smooth = lambda m: 1 + np.cos(3 * m.nodes)  # noqa: E731
    err = [np.abs(remap(m, smooth(m), new) - smooth(new)).max()
           for m in (Mesh.graded(80), Mesh.graded(160))]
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
    fixed = simulate(150.0, 5.0, 1.0, times=[0.5, 1.0], adapt=False)
    assert fixed.status == "failed" and "H <= 0" in fixed.message
    r = simulate(150.0, 5.0, 1.0, times=[0.1, 0.5, 1.0])
    assert r.status == "completed" and r.stats["nremesh"] >= 1
    assert np.max(np.abs(r.volume_error)) < 1e-10 and np.min(r.h) > 0
    assert not np.array_equal(r.nodes[0], r.nodes[-1])
    ref = simulate(150.0, 5.0, 1.0, mesh=Mesh.graded(640, neck=(0.985, 0.01, 40.0)),
                   times=[0.1, 0.5, 1.0])
    assert abs(r.force[-1] / ref.force[-1] - 1) < 2e-3
    assert abs(r.h_min[-1] / ref.h_min[-1] - 1) < 0.1
    path = tmp_path / "adaptive.nc"
    r.to_netcdf(path)
    back = load(path)
    np.testing.assert_array_equal(back.nodes, r.nodes)
    np.testing.assert_array_equal(back.faces, r.faces)
    rr, hh = back.profile(1)
    assert np.all(np.diff(rr) > 0) and np.all(hh > 0)
