"""The refinement that follows the edge of the adhered region (elastocap.dynamics.edge_remesh)."""

import math

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

from elastocap.dynamics import Mesh, Result, simulate
from elastocap.dynamics.edge_remesh import (
    EDGE_FRACTION,
    EDGE_LEVEL,
    EDGE_RECENTRE,
    EDGE_SPREAD,
    adhered_edge,
    edge_layer_width,
    edge_mesh,
)
from elastocap.dynamics.mesh import _necks
from elastocap.dynamics.remesh import remap

EPS, W, GAMMA, R_M = 1e-3, 0.5, 1000.0, 0.94
SLOPE = math.sqrt(2 * GAMMA * W)  # dH/dR where the membrane leaves the film


def adhered_state(mesh, edge=0.995, film=1.2 * EPS):
    """A film ``film`` thick inside ``edge``, then the membrane rising at the Young-Dupre slope."""
    return film + SLOPE * R_M * np.maximum(mesh.nodes - edge, 0.0)


def edge_cell(mesh, xi):
    k = np.searchsorted(mesh.faces, xi) - 1
    return mesh.faces[k + 1] - mesh.faces[k]


def test_the_edge_is_where_the_gap_rises_through_the_level():
    mesh = Mesh.graded(320)
    kink = mesh.nodes[300]
    h = adhered_state(mesh, edge=kink)
    # the state is linear between the nodes either side of the crossing: the interpolation is exact
    expected = kink + (EDGE_LEVEL - 1.2) * EPS / (SLOPE * R_M)
    assert mesh.nodes[301] > expected
    assert adhered_edge(mesh, h, EPS) == pytest.approx(expected, abs=1e-12)
    assert adhered_edge(mesh, h + 1.0, EPS) is None  # nothing lies on the film
    assert adhered_edge(mesh, 0 * h + EPS, EPS) is None  # the film reaches the meniscus: sealed


def test_no_adhesion_or_no_film_never_refines():
    mesh = Mesh.graded(320)
    h = adhered_state(mesh)
    assert edge_mesh(mesh, h, EPS, 0.0, GAMMA, R_M) is None
    assert edge_mesh(mesh, h, 0.0, W, GAMMA, R_M) is None


@pytest.mark.parametrize("n", [320, 640, 1280])
def test_the_refinement_resolves_the_layer_with_a_fixed_fraction_of_the_cells(n):
    mesh = Mesh.graded(n)
    h = adhered_state(mesh)
    layer = edge_layer_width(EPS, W, GAMMA, R_M)
    assert layer == pytest.approx(EPS / (SLOPE * R_M))
    new = edge_mesh(mesh, h, EPS, W, GAMMA, R_M)
    x0, w0, fac = new.spec["edge"]
    assert new.n == n and fac > 0
    assert x0 == pytest.approx(adhered_edge(mesh, h, EPS)) and w0 == pytest.approx(EDGE_SPREAD * layer)
    # at least EDGE_FRACTION n cells across one layer width (before: the default cells, 9-36x wider)
    assert layer / edge_cell(new, x0) >= EDGE_FRACTION * n
    assert layer / edge_cell(mesh, x0) < 0.12 * n / 1280
    # the background grading is kept, and the nodes lie on the exact map: the ratio of
    # neighbouring cells varies smoothly within the refinement (measured 0.011, 0.0032, 8.4e-4
    # change per cell on 320/640/1280 cells), on the tabulated map it jumps (0.22, 0.22, 0.082)
    assert {k: v for k, v in new.spec.items() if k != "edge"} == mesh.spec
    tabulated = Mesh.graded(n, **mesh.spec | {"neck": [*_necks(mesh.spec["neck"]), new.spec["edge"]]})

    def ratio_jump(m):
        h_cells, near = np.diff(m.faces), np.abs(m.nodes - x0) < w0
        return np.max(np.abs(np.diff(h_cells[1:][near[1:]] / h_cells[:-1][near[1:]])))

    assert ratio_jump(new) < 0.02 * 320 / n and ratio_jump(tabulated) > 0.05
    # the spec rebuilds the same mesh (refined meshes, saved Results)
    again = Mesh.graded(n, **new.spec)
    np.testing.assert_array_equal(again.nodes, new.nodes)


def test_the_refinement_moves_only_once_the_edge_has_moved_by_a_fraction_of_its_width():
    mesh = Mesh.graded(320)
    first = edge_mesh(mesh, adhered_state(mesh), EPS, W, GAMMA, R_M)
    # placed from a crossing between coarse nodes, it is moved once more on its own cells, then kept
    first = edge_mesh(first, adhered_state(first), EPS, W, GAMMA, R_M)
    x0, w0, fac = first.spec["edge"]
    assert x0 == pytest.approx(0.995 + (EDGE_LEVEL - 1.2) * EPS / (SLOPE * R_M), abs=1e-8)
    assert edge_mesh(first, adhered_state(first), EPS, W, GAMMA, R_M) is None
    shift = 0.9 * EDGE_RECENTRE * w0
    assert edge_mesh(first, adhered_state(first, edge=0.995 - shift), EPS, W, GAMMA, R_M) is None
    shift = 1.1 * EDGE_RECENTRE * w0
    moved = edge_mesh(first, adhered_state(first, edge=0.995 - shift), EPS, W, GAMMA, R_M)
    x1, w1, f1 = moved.spec["edge"]
    assert x1 == pytest.approx(x0 - shift, abs=1e-12) and (w1, f1) == (w0, fac)
    # the same Gaussian moved: the cells away from it stay where they were
    far = first.nodes < 0.98
    np.testing.assert_allclose(moved.nodes[far], first.nodes[far], rtol=0, atol=1e-9)
    # the edge gone (the film reaches the meniscus again): the refinement is dropped
    gone = edge_mesh(moved, 0 * moved.nodes + EPS, EPS, W, GAMMA, R_M)
    assert "edge" not in gone.spec and gone.spec == mesh.spec


def test_soft_transfer_leaves_the_finest_cells_alone():
    mesh = Mesh.graded(320)
    first = edge_mesh(mesh, adhered_state(mesh), EPS, W, GAMMA, R_M)
    w0 = first.spec["edge"][1]
    moved = edge_mesh(first, adhered_state(first, edge=0.995 - w0), EPS, W, GAMMA, R_M)
    h = adhered_state(first) + 1.5 * np.exp(-3 * first.nodes**2)  # a blister at the centre
    for soft in (False, True):
        out = remap(first, h, moved, soft=soft)
        assert np.all(out > 0)
        assert (moved.areas @ out) / (first.areas @ h) - 1 == pytest.approx(0.0, abs=1e-14)
    hard, soft = remap(first, h, moved), remap(first, h, moved, soft=True)
    finest = np.diff(moved.faces) < 2 * np.diff(moved.faces).min()
    interpolated = PchipInterpolator(first.nodes, h)(moved.nodes)
    # the multiplicative rescaling moves every fine cell by the (relative) volume defect, the
    # soft transfer leaves them at the interpolated values
    defect = abs(hard[finest] / interpolated[finest] - 1).max()
    assert defect > 1e-9
    assert np.abs(soft[finest] / interpolated[finest] - 1).max() < 0.01 * defect


def test_an_adhesive_touchdown_run_refines_its_edge_after_the_reopening():
    """Gamma = 1000, H_inf = 5, W = 1, eps = 2e-3 on 160 cells to t = 150: the drop has reopened
    (t ~ 40) and the refinement sits on the adhered edge, which lies in cells that resolve it."""
    r = simulate(GAMMA, 5.0, 150.0, times=[150.0], film=2e-3, adhesion=1.0, mesh=160)
    assert r.status == "completed"
    x0, w0, _ = r.mesh.spec["edge"]
    edge = adhered_edge(r.mesh, r.h[-1], 2e-3)
    layer = edge_layer_width(2e-3, 1.0, GAMMA, r.r_m[-1])
    assert abs(edge - x0) < EDGE_RECENTRE * w0
    assert layer / edge_cell(r.mesh, edge) >= 0.9 * EDGE_FRACTION * 160
    # a Result on such a mesh is written and read back with it (the mesh spec's "edge")
    back = Result.from_dataset(r.to_dataset())
    assert back.mesh.spec["edge"] == pytest.approx(r.mesh.spec["edge"], rel=1e-15)
    np.testing.assert_array_equal(back.mesh.nodes, r.mesh.nodes)
