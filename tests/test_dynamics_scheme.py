"""Discrete-operator checks of elastocap.dynamics: mesh, Jacobian, conservation, force identity."""

import numpy as np
import pytest

from elastocap.dynamics import Mesh, discrete_equilibrium
from elastocap.dynamics.discretization import ControlValues, Discretization
from elastocap.physics import Physics
from elastocap.statics import equilibria


def random_state(disc, at, rng, dimple=False):
    """A positive, wiggly (optionally dimpled) state of volume 1 with a random meniscus radius."""
    n = disc.n
    xi = disc.mesh.nodes
    shape = np.full(n, 1.0)
    if dimple:  # a dimpled profile: bulge at the centre, narrow neck at xi ~ 0.6
        shape = 0.3 + 2.0 * (1 - (xi / 0.6) ** 2) ** 2 * (xi < 0.6) + 0.02 + (xi - 0.6) ** 2 * 3
    shape = shape * (1 + 0.2 * rng.standard_normal(n) ** 2)
    r_m = 0.3 + 0.5 * rng.random()
    heights = shape / (2 * np.pi * r_m**2 * (disc.mesh.areas @ shape))
    return disc.state(at, heights=heights)


def test_mesh_geometry():
    m = Mesh.graded(50, refinement=12.0)
    assert m.faces[0] == 0 and m.faces[-1] == 1 and m.nodes[0] == 0
    assert np.isclose(m.areas.sum(), 0.5, rtol=0, atol=1e-15)
    h = np.diff(m.faces)
    assert h[-1] < h[1] / 5  # graded towards the meniscus
    # smooth grading: neighbouring width ratios tend to 1 like 1/n
    dev = [
        np.max(np.abs(np.diff(mm.faces)[2:] / np.diff(mm.faces)[1:-1] - 1))
        for mm in (m, Mesh.graded(200, refinement=12.0))
    ]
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


MODELS = [Physics(film=0.0), Physics(film=2e-2), Physics(film=2e-2, adhesion=0.7)]


@pytest.mark.parametrize("model", MODELS, ids=str)
@pytest.mark.parametrize("dimple", [False, True])
@pytest.mark.parametrize("n", [7, 40])
def test_jacobian_matches_dense_complex_step(n, dimple, model):
    rng = np.random.default_rng(n + dimple)
    for gamma, hinf, gref, rate in [(1.0, 5.0, 1.0, 0.0), (100.0, 3.0, 60.0, 0.3)]:
        disc = Discretization(Mesh.graded(n, neck=(0.6, 0.05, 4.0)), gref, model)
        at = ControlValues(gamma, hinf, rate)
        y = random_state(disc, at, rng, dimple)
        jac = disc.jacobian(y, at)
        J = jac.toarray()
        Jd = disc.dense_jacobian(y, at)
        scale = np.abs(Jd).max(axis=1, keepdims=True)  # row-wise, rows span many decades
        assert np.max(np.abs(J - Jd) / scale) < 1e-10
        # the border is really dense: J has no zero entry beyond the band
        assert np.count_nonzero(J) == n * n
        # the closed-form border refresh reproduces the rank-two border (complex step) to round-off
        jb = disc.border(y, at, jac)
        for part in ("U", "V"):
            a, b = getattr(jb, part), getattr(jac, part)
            assert np.all(np.abs(a - b) <= 1e-10 * np.abs(b) + 1e-13 * np.abs(b).max(0)), part


@pytest.mark.parametrize("model", MODELS[:2], ids=str)
def test_bordered_solver_matches_dense_solve(model):
    """Banded LU + Sherman-Morrison solves (I - c J) x = r like a dense LU, for all step sizes."""
    rng = np.random.default_rng(7)
    disc = Discretization(Mesh.graded(60, neck=(0.6, 0.05, 4.0)), 30.0, model)
    at = ControlValues(30.0, 4.0)
    y = random_state(disc, at, rng, dimple=True)
    jac = disc.jacobian(y, at)
    J = jac.toarray()
    for c in (1e-9, 1e-4, 1e-1, 10.0):
        r = rng.standard_normal(60)
        x = jac.factor(c).solve(r)
        xd = np.linalg.solve(np.eye(60) - c * J, r)
        assert np.max(np.abs(x - xd)) < 1e-7 * np.max(np.abs(xd))
        # a new border on the same band factor
        x2 = jac.factor(c).rebordered(jac).solve(r)
        np.testing.assert_allclose(x2, x, rtol=1e-12, atol=1e-14 * np.abs(x).max())


def test_gap_scheme_is_the_paper_scheme_in_the_deflection():
    """d alpha_i/dt of the paper's gap variable alpha = S H equals S' H_ref + S H_ref' - G_ref d(S d_i)/dt
    of the deflection scheme: the same scheme, rewritten exactly (film 0)."""
    rng = np.random.default_rng(4)
    mesh = Mesh.graded(30)
    for gref in (1.0, 25.0):
        disc = Discretization(mesh, gref)
        at = ControlValues(10.0, 4.0, 0.2)
        y = random_state(disc, at, rng, dimple=True)
        f = disc.rhs(y, at)
        S, sdot = disc.meniscus_speed(y, at)
        d = y
        alpha_rate = sdot * 4.0 + S * 0.2 - gref * (sdot * d + S * f)
        # direct gap-variable scheme (flux form of Ap:Numerics)
        H = disc.gaps(y, at)
        _, _, _, h_m, P, R = disc.fields(y[:, None], at)
        P, h_m, R = P[:, 0], float(h_m[0]), float(R[0])
        w, fi, dx, A = mesh.face_weights, mesh.faces[1:-1], mesh.spacing, mesh.areas
        a = S * H
        a_f = (1 - w) * a[:-1] + w * a[1:]
        rdot = sdot / (2 * R)
        q = -(a_f**3) / R**6 * (P[1:] - P[:-1]) / dx - fi * a_f * rdot / R
        flux = np.concatenate([[0.0], fi * q, [0.0]])
        direct = -(flux[1:] - flux[:-1]) / A
        np.testing.assert_allclose(alpha_rate, direct, rtol=1e-10, atol=1e-12 * np.abs(direct).max())


def test_jacobian_against_central_differences():
    """Independent of complex arithmetic: second-order central differences, step-refined."""
    rng = np.random.default_rng(3)
    disc = Discretization(Mesh.graded(12), 10.0, Physics(film=0.05, adhesion=0.2))
    at = ControlValues(10.0, 4.0)
    y = random_state(disc, at, rng, dimple=True)
    J = disc.jacobian(y, at).toarray()
    Jfd = np.empty_like(J)
    for j in range(y.size):
        e = np.zeros_like(y)
        e[j] = 1e-6 * max(abs(y[j]), 1e-3)
        Jfd[:, j] = (disc.rhs(y + e, at) - disc.rhs(y - e, at)) / (2 * e[j])
    scale = np.abs(J).max(axis=1, keepdims=True)
    assert np.max(np.abs(J - Jfd) / scale) < 1e-6


@pytest.mark.parametrize("model", MODELS, ids=str)
def test_meniscus_speed_is_the_rate_of_the_volume_constraint(model):
    """R_M is eliminated by the volume; the kinematic meniscus speed (eq:BCmeniscus) that enters
    the moving frame must equal the rate of change of S(d) that the cell rates imply: the
    semi-discrete scheme conserves the volume exactly, for a moving clamp too."""
    rng = np.random.default_rng(1)
    disc = Discretization(Mesh.graded(60), 30.0, model)
    at = ControlValues(30.0, 5.0, 0.7)
    y = random_state(disc, at, rng, dimple=True)
    assert disc.volume(y, at) == pytest.approx(1.0, abs=1e-14)
    f = disc.rhs(y, at)
    S, sdot = disc.meniscus_speed(y, at)
    # S = 1/(pi (H_ref - 2 G sum A d)):  dS/dt = pi S^2 (2 G sum A d' - H_ref')
    implied = np.pi * S**2 * (2 * 30.0 * (disc.mesh.areas @ f) - 0.7)
    terms = np.pi * S**2 * 2 * 30.0 * (disc.mesh.areas @ np.abs(f))
    assert abs(implied - sdot) <= 1e-12 * (abs(sdot) + terms)


def test_force_identity_and_statics():
    """F = (2pi/Gamma)(H_M-H_inf)/log R_M equals -2pi int R (P + Pi) dR (eq:AdhesForce) discretely,
    and at the discrete equilibrium it converges to the static force at second order."""
    rng = np.random.default_rng(2)
    disc = Discretization(Mesh.graded(30), 20.0, Physics(film=0.05))
    at = ControlValues(20.0, 5.0)
    y = random_state(disc, at, rng, dimple=True)
    d = disc.diagnostics(y, at)
    assert np.isclose(d["force"], d["force_pressure"], rtol=1e-12)
    eq = equilibria(1.0, 5.0)[0]
    at = ControlValues(1.0, 5.0)
    errs = []
    for n in (40, 80, 160):
        disc = Discretization(Mesh.graded(n), 1.0)
        y = discrete_equilibrium(disc, at, disc.state_from_profile(eq.r_m, eq.profile, at))
        dd = disc.diagnostics(y, at)
        assert np.isclose(dd["volume"], 1.0, rtol=1e-13)
        errs.append(abs(dd["force"] / eq.force - 1))
        assert abs(dd["r_m"] / eq.r_m - 1) < 1e-4
    order = np.log2(errs[0] / errs[1]), np.log2(errs[1] / errs[2])
    assert min(order) > 1.8, (errs, order)


@pytest.mark.parametrize("gamma, hinf", [(1e-8, 5.0), (1e-4, 50.0), (1.0, 1e6), (1e-8, 1e6)])
def test_force_keeps_its_digits_for_a_barely_deformed_membrane(gamma, hinf):
    """The discrete equilibrium's force against the rigid limit 2/H_inf^2 (1 + O(Gamma)): the
    deflection variable keeps every digit where H_M - H_inf cancels catastrophically."""
    eq = equilibria(gamma, hinf)[0]
    at = ControlValues(gamma, hinf)
    disc = Discretization(Mesh.graded(80), gamma)
    y = discrete_equilibrium(disc, at, disc.state_from_profile(eq.r_m, eq.profile, at))
    f = disc.diagnostics(y, at)["force"]
    rigid = 2.0 / hinf**2
    # the deformable correction F/F_rigid - 1 = O(Gamma / H_inf^k) is itself resolved to O(h^2)
    assert abs(f / eq.force - 1) < 1e-10 + 1e-3 * abs(eq.force / rigid - 1)
    assert f / rigid - 1 > -1e-14  # deformability only adds adhesion (fig:EqlForce)


@pytest.mark.parametrize("model", MODELS, ids=str)
def test_compiled_kernels_reproduce_the_numpy_scheme(model):
    """The integrator's compiled right-hand side and border (dynamics.kernels) against the
    vectorised numpy reference (Discretization.fields / cell_rates), both closures."""
    from elastocap.dynamics.force_control import LoadDiscretization

    rng = np.random.default_rng(5)
    mesh = Mesh.graded(50, neck=(0.6, 0.05, 4.0))
    for disc, at in [
        (Discretization(mesh, 40.0, model), ControlValues(50.0, 4.0, 0.3)),
        (LoadDiscretization(mesh, 40.0, model, href=4.0), ControlValues(50.0, 0.2)),
    ]:
        y = random_state(disc, at, rng, dimple=True)
        fast, ref = disc.rhs(y, at), disc.rhs(y[:, None].astype(complex), at)[:, 0].real
        np.testing.assert_allclose(fast, ref, rtol=1e-12, atol=1e-13 * np.abs(ref).max())
