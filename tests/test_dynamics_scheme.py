"""Discrete-operator checks of elastocap.dynamics: mesh, Jacobian, conservation, force identity."""

import numpy as np
import pytest

from elastocap.dynamics import Mesh, discrete_equilibrium
from elastocap.dynamics.discretization import Discretization
from elastocap.statics import equilibria


def random_state(disc, hinf, rng, dimple=False):
    y = disc.flat_state(hinf)
    n = disc.n
    xi = disc.mesh.nodes
    if dimple:  # a dimpled profile: bulge at the centre, narrow neck at xi ~ 0.6
        shape = 0.3 + 2.0 * (1 - (xi / 0.6) ** 2) ** 2 * (xi < 0.6) + 0.02 + (xi - 0.6) ** 2 * 3
        y[:n] = shape
    y[:n] *= 1 + 0.2 * rng.standard_normal(n) ** 2
    y[:n] /= disc.volume(y)
    y[n] = 0.3 + 0.5 * rng.random()
    return y


def test_mesh_geometry():
    m = Mesh.graded(50, refinement=12.0)
    assert m.faces[0] == 0 and m.faces[-1] == 1 and m.nodes[0] == 0
    assert np.isclose(m.areas.sum(), 0.5, rtol=0, atol=1e-15)
    h = np.diff(m.faces)
    assert h[-1] < h[1] / 5  # graded towards the meniscus
    # smooth grading: neighbouring width ratios tend to 1 like 1/n
    dev = [np.max(np.abs(np.diff(mm.faces)[2:] / np.diff(mm.faces)[1:-1] - 1))
           for mm in (m, Mesh.graded(200, refinement=12.0))]
    assert dev[0] < 0.2 and dev[1] < dev[0] / 3
    u = Mesh.uniform(50)
    assert np.allclose(np.diff(u.nodes), np.diff(u.nodes)[0])
    assert m.refined().n == 100
    # cell averages integrate xi^2 exactly (Gauss rule, weight xi)
    avg = m.cell_average(lambda x: x**2)
    assert np.isclose(2 * np.pi * (avg * m.areas).sum(), np.pi / 2, rtol=1e-13)


def test_mesh_bad_input():
    with pytest.raises(ValueError, match="`n`"):
        Mesh.graded(2)
    with pytest.raises(ValueError, match="refinement"):
        Mesh.graded(10, refinement=-1)
    with pytest.raises(ValueError, match="interleave"):
        Mesh(np.array([0.0, 0.9, 0.5]), np.array([0.0, 0.3, 0.7, 1.0]))


@pytest.mark.parametrize("dimple", [False, True])
@pytest.mark.parametrize("n", [7, 40])
def test_jacobian_matches_dense_complex_step(n, dimple):
    rng = np.random.default_rng(n + dimple)
    disc = Discretization(Mesh.graded(n, neck=(0.6, 0.05, 4.0)))
    for gamma, hinf in [(1.0, 5.0), (100.0, 3.0)]:
        y = random_state(disc, hinf, rng, dimple)
        J = disc.jacobian(y, gamma, hinf).toarray()
        Jd = disc.dense_jacobian(y, gamma, hinf)
        scale = np.abs(Jd).max(axis=1, keepdims=True)  # row-wise, rows span 1e-3..1e13
        assert np.max(np.abs(J - Jd) / scale) < 1e-10
        # every column of the border is really dense, and the band is pentadiagonal
        assert np.count_nonzero(J[:, -1]) == n + 1 - 1 or np.count_nonzero(J[:, -1]) == n + 1
        assert np.all(J[:-1, :-3][np.triu(np.ones((n, n - 2)), 3) > 0] == 0)


def test_jacobian_against_central_differences():
    """Independent of complex arithmetic: second-order central differences, step-refined."""
    rng = np.random.default_rng(3)
    disc = Discretization(Mesh.graded(12))
    y = random_state(disc, 4.0, rng, dimple=True)
    J = disc.jacobian(y, 10.0, 4.0).toarray()
    Jfd = np.empty_like(J)
    for j in range(y.size):
        e = np.zeros_like(y)
        e[j] = 1e-6 * max(abs(y[j]), 1e-3)
        Jfd[:, j] = (disc.rhs(y + e, 10.0, 4.0) - disc.rhs(y - e, 10.0, 4.0)) / (2 * e[j])
    scale = np.abs(J).max(axis=1, keepdims=True)
    assert np.max(np.abs(J - Jfd) / scale) < 1e-6


def test_volume_conserved_by_rhs_and_jacobian():
    rng = np.random.default_rng(1)
    disc = Discretization(Mesh.graded(60))
    y = random_state(disc, 5.0, rng, dimple=True)
    f = disc.rhs(y, 30.0, 5.0)
    w = disc.weights
    terms = np.abs(w[:-1] * f[:-1]).sum()
    assert abs(w @ f) < 1e-13 * terms
    J = disc.jacobian(y, 30.0, 5.0)
    assert np.max(np.abs(w @ J.toarray())) < 1e-13 * np.abs(w[:, None] * J.toarray()).sum(0).max()


def test_force_identity_and_statics():
    """F = (2pi/Gamma)(H_M-H_inf)/log R_M equals -2pi int R P dR (eq:AdhesForce) discretely,
    and at the discrete equilibrium it converges to the static force at second order."""
    rng = np.random.default_rng(2)
    disc = Discretization(Mesh.graded(30))
    y = random_state(disc, 5.0, rng, dimple=True)
    d = disc.diagnostics(y, 20.0, 5.0)
    assert np.isclose(d["force"], d["force_pressure"], rtol=1e-12)
    eq = equilibria(1.0, 5.0)[0]
    errs = []
    for n in (40, 80, 160):
        disc = Discretization(Mesh.graded(n))
        y = discrete_equilibrium(disc, 1.0, 5.0, disc.state_from_profile(eq.r_m, eq.profile))
        dd = disc.diagnostics(y, 1.0, 5.0)
        assert np.isclose(dd["volume"], 1.0, rtol=1e-13)
        errs.append(abs(dd["force"] / eq.force - 1))
        assert abs(dd["r_m"] / eq.r_m - 1) < 1e-4
    order = np.log2(errs[0] / errs[1]), np.log2(errs[1] / errs[2])
    assert min(order) > 1.8, (errs, order)
