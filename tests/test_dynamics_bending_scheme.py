"""Discrete-operator checks of the bending scheme (elastocap.dynamics.bending, .sheet).

References: the dry annulus built directly from unscaled Bessel functions; dense complex-step and
central-difference Jacobians; a dense LU; exact identities (volume, force); an exact wet solution
``A + q R^2/4 + c I0(R/sqrt(beta))`` of ``lap H - beta lap^2 H = q``; and the static equilibria of
``tests/bending_statics_reference.py`` (solve_bvp), cached below and recomputed by a slow test.
"""

import math

import numpy as np
import pytest
from scipy.special import iv, kv
from test_dynamics_scheme import random_state

from elastocap.dynamics import Mesh, discrete_equilibrium
from elastocap.dynamics.bending import BendingDiscretization, BendingLoadDiscretization, closure_class
from elastocap.dynamics.discretization import ControlValues, Discretization
from elastocap.dynamics.force_control import LoadDiscretization
from elastocap.dynamics.sheet import DryAnnulus
from elastocap.physics import Physics
from elastocap.statics import equilibria

MODELS = [
    Physics(film=0.0, bending=1e-3),
    Physics(film=2e-2, bending=1e-2, edge="pinned", poisson_ratio=0.3),
    Physics(film=2e-2, adhesion=0.7, bending=1e-5),
]

#: static equilibria of tests/bending_statics_reference.py (solve_bvp, tol 1e-8; the same at
#: tol 1e-10 to 1e-15): (Gamma, H_inf, beta, edge) -> (R_M, H_M, F)
STATICS = {
    (1.0, 5.0, 1e-3, "clamped"): (0.2528214754018304, 4.982961601069509, 0.08059725499545714),
    (10.0, 5.0, 1e-3, "pinned"): (0.2580085520207376, 4.814562923563735, 0.08687427718681845),
}


def closures(model, mesh, gref, gamma, hinf, rate):
    yield BendingDiscretization(mesh, gref, model), ControlValues(gamma, hinf, rate)
    yield BendingLoadDiscretization(mesh, gref, model, href=hinf), ControlValues(gamma, 0.2)


# ----------------------------------------------------------------------------- the dry annulus
@pytest.mark.parametrize("edge, nu", [("clamped", 0.5), ("pinned", 0.3), ("pinned", -0.5)])
@pytest.mark.parametrize("beta", [1e-2, 1e-3])
def test_dry_annulus_relations_against_unscaled_bessel(beta, edge, nu):
    """A dry sheet built from I0, K0 directly (with the support's a, b): the two gap-control
    relations, the force-control relation, D_M and the profile come out of DryAnnulus."""
    rng = np.random.default_rng(1)
    ell, r_m = math.sqrt(beta), 0.6
    e = 0.0 if edge == "clamped" else 1.0 / (1.0 - nu)
    c, d = rng.standard_normal(2) / np.array([iv(0, 1 / ell), kv(0, r_m / ell)])
    kap = lambda r: c * iv(0, r / ell) + d * kv(0, r / ell)  # noqa: E731
    dkap = lambda r: (c * iv(1, r / ell) - d * kv(1, r / ell)) / ell  # noqa: E731
    a, b = -beta * kap(1.0), -beta * dkap(1.0) + e * kap(1.0)
    D = lambda r: a + b * np.log(r) + beta * kap(r)  # noqa: E731
    dD = lambda r: b / r + beta * dkap(r)  # noqa: E731
    # the support holds: D(1) = 0 and H'(1) = 0 (clamped) or H''(1) + nu H'(1) = 0 (pinned)
    d2D = -b + kap(1.0) - beta * dkap(1.0)  # (log R)'' = -1, kappa'' = kappa/beta - kappa'/R
    assert abs(D(1.0)) < 1e-14 * abs(a)
    assert abs(dD(1.0) if edge == "clamped" else d2D + nu * dD(1.0)) < 1e-12 * (abs(b) + abs(kap(1.0)))
    dry = DryAnnulus(beta, edge, nu)
    m11, m12, m21, m22 = dry.gap_relations(r_m)
    assert m11 * D(r_m) + m12 * dD(r_m) == pytest.approx(kap(r_m), rel=1e-11)
    assert m21 * D(r_m) + m22 * dD(r_m) == pytest.approx(dkap(r_m), rel=1e-11)
    p, r = dry.load_relations(r_m)
    assert p * kap(r_m) + r * b == pytest.approx(dkap(r_m), rel=1e-11)
    assert dry.clamp_offset(r_m, kap(r_m), b) == pytest.approx(D(r_m), rel=1e-11)
    radii = np.linspace(r_m, 1.0, 9)
    np.testing.assert_allclose(dry.profile(radii, r_m, D(r_m), b), D(radii), rtol=1e-10, atol=1e-12 * abs(D(r_m)))


def test_dry_annulus_jets_are_the_derivatives():
    """Complex R is a first-order jet (scipy's complex Bessel functions are not usable for the
    complex step): the imaginary parts equal central differences of the real functions."""
    dry = DryAnnulus(1e-3, "pinned", 0.2)
    for r in (0.2, 0.785, 0.95):  # 0.785: where ive(0, z) of AMOS loses a 1e-30 imaginary part
        h = 1e-6 * r
        for f in (dry.layers, dry.gap_relations, dry.load_relations):
            jet = np.array(f(complex(r, 1e-30))).imag / 1e-30
            fd = (np.array(f(r + h)) - np.array(f(r - h))) / (2 * h)
            np.testing.assert_allclose(jet, fd, rtol=1e-6, atol=1e-9 * np.abs(fd).max())


def test_dry_annulus_reduces_to_the_membrane_slope_condition():
    """beta -> 0 (clamped): l kappa_M = D_M/(R_M log R_M) - D'_M + O(l): the first gap-control
    relation times l tends to the membrane's slope condition eq:BCmeniscus, at rate l."""
    r_m = 0.4
    dev = []
    for beta in (1e-4, 1e-6, 1e-8):
        m11, m12, _, _ = DryAnnulus(beta).gap_relations(r_m)
        ell = math.sqrt(beta)
        dev.append(abs(ell * m11 * r_m * math.log(r_m) - 1.0) + abs(ell * m12 + 1.0))
    assert dev[2] < 1e-3 and dev[0] / dev[1] == pytest.approx(10.0, rel=0.1)


# ----------------------------------------------------------------------------- Jacobian
@pytest.mark.parametrize("model", MODELS, ids=str)
@pytest.mark.parametrize("n", [9, 40])
def test_jacobian_matches_dense_complex_step(n, model):
    rng = np.random.default_rng(n)
    for gamma, hinf, gref, rate in [(1.0, 5.0, 1.0, 0.0), (100.0, 3.0, 60.0, 0.3)]:
        for disc, at in closures(model, Mesh.graded(n, neck=(0.6, 0.05, 4.0)), gref, gamma, hinf, rate):
            y = random_state(disc, at, rng, dimple=True)
            jac = disc.jacobian(y, at)
            assert jac.band.shape == (7, n)  # half-width 3
            J, Jd = jac.toarray(), disc.dense_jacobian(y, at)
            scale = np.abs(Jd).max(axis=1, keepdims=True)
            assert np.max(np.abs(J - Jd) / scale) < 1e-12
            assert np.count_nonzero(J) == n * n  # the border is dense
            jb = disc.border(y, at, jac)
            for part in ("U", "V"):
                a, b = getattr(jb, part), getattr(jac, part)
                assert np.all(np.abs(a - b) <= 1e-12 * np.abs(b).max(0)), part


@pytest.mark.parametrize("model", MODELS[:2], ids=str)
def test_jacobian_against_central_differences(model):
    """Independent of complex arithmetic (and of the Bessel jets)."""
    rng = np.random.default_rng(3)
    for disc, at in closures(model, Mesh.graded(12), 10.0, 10.0, 4.0, 0.0):
        y = random_state(disc, at, rng, dimple=True)
        J = disc.jacobian(y, at).toarray()
        Jfd = np.empty_like(J)
        for j in range(y.size):
            e = np.zeros_like(y)
            e[j] = 1e-6 * max(abs(y[j]), 1e-3)
            Jfd[:, j] = (disc.rhs(y + e, at) - disc.rhs(y - e, at)) / (2 * e[j])
        assert np.max(np.abs(J - Jfd) / np.abs(J).max(axis=1, keepdims=True)) < 1e-6


def test_factor_solves_like_a_dense_lu():
    """(I - c J) x = r: backward error of the banded LU with dense last columns + Sherman-Morrison
    at the round-off level of a dense LU, for every step size, and for a rhs of one-ulp noise in
    the last cells at the discrete equilibrium of the default mesh -- where the membrane's
    Woodbury on the band alone was ~10 Newton tolerances off (measured 11 x the error weight)."""
    rng = np.random.default_rng(7)
    g, h = 1.0, 5.0
    at = ControlValues(g, h)
    disc = BendingDiscretization(Mesh.graded(320), g, Physics(film=0.0, bending=1e-3))
    eq = equilibria(g, h)[0]
    y = discrete_equilibrium(disc, at, disc.state_from_profile(eq.r_m, eq.profile, at))
    jac = disc.jacobian(y, at)
    J = jac.toarray()
    noise = np.zeros(disc.n)
    noise[-5:] = 1e-16 * rng.standard_normal(5)
    f = disc.rhs(y, at)
    df = disc.rhs(y * (1 + noise), at) - f
    assert np.abs(df).max() > 1e2  # the rhs' round-off floor there (entries of J ~1e21)
    weight = 1e-7 * min(1.0, 1 / (np.pi * h * h)) + 1e-6 * disc.error_magnitude(y, at)
    for c in (1e-9, 1e-4, 1.0):
        A = np.eye(disc.n) - c * J
        lu = jac.factor(c)
        for r in (rng.standard_normal(disc.n), df):
            x = lu.solve(r)
            backward = np.abs(A @ x - r).max() / (np.abs(A).sum(1).max() * np.abs(x).max() + np.abs(r).max())
            assert backward < 1e-14
        xd = np.linalg.solve(A, df)
        assert np.abs(lu.solve(df) - xd).max() < 1e-4 * weight.min()  # measured <= 1.2e-6
        x2 = lu.rebordered(jac).solve(df)
        np.testing.assert_allclose(x2, lu.solve(df), rtol=1e-12, atol=1e-20)


@pytest.mark.parametrize("n", [4, 7, 12, 40])
def test_arrow_lu_solves_band_plus_dense_last_columns(n):
    """The compiled LU of I - c (B + u t^T) (band of half-width 3, t on the last three cells)
    against a dense solve, on random matrices whose entries span decades (pivoting throughout);
    a wrong interchange in the last 3 x 3 block once gave errors of 1e-2 here."""
    from elastocap.dynamics.bending_kernels import arrow_lu, arrow_solve
    from elastocap.dynamics.discretization import BorderedJacobian

    rng = np.random.default_rng(n)
    for _ in range(4):
        band = rng.standard_normal((7, n)) * np.exp(3 * rng.standard_normal((7, n)))
        u, tail = rng.standard_normal(n), 10 * rng.standard_normal(3)
        t = np.zeros(n)
        t[-3:] = tail
        A = np.eye(n) - 0.7 * (BorderedJacobian(band, np.zeros((n, 2)), np.zeros((n, 2))).toarray() + np.outer(u, t))
        ab, cd, piv = np.empty((10, n)), np.empty((n, 3)), np.empty(n, dtype=np.int64)
        assert arrow_lu(band, u, tail, 0.7, ab, cd, piv) == 0
        r = rng.standard_normal(n)
        x = r.copy()
        arrow_solve(ab, cd, piv, 3, x)
        xd = np.linalg.solve(A, r)
        assert np.abs(x - xd).max() < 1e-12 * np.linalg.cond(A) * np.abs(xd).max()
        assert np.abs(A @ x - r).max() < 1e-14 * np.abs(A).sum(1).max() * np.abs(x).max()


def test_compiled_boundary_is_the_dry_annulus():
    """The compiled meniscus data (bending_kernels.gap_boundary/load_boundary, scipy's Cephes
    Bessel functions) against the numpy reference (DryAnnulus), real and complex (the jets)."""
    rng = np.random.default_rng(4)
    mesh = Mesh.graded(30)
    for model in MODELS:
        for disc, at in closures(model, mesh, 20.0, 20.0, 4.0, 0.0):
            y = random_state(disc, at, rng)
            S = disc.meniscus_area(y, at)
            href, _ = disc.reference(at)
            for dz in (0.0, 1e-30j):
                ref = disc.boundary(y[-2] + dz, y[-1], S + dz, at, href)
                fast = disc.boundary_compiled(y[-2] + dz, y[-1], S + dz, at)
                np.testing.assert_allclose(np.real(fast), np.real(ref), rtol=1e-13)
                np.testing.assert_allclose(
                    np.imag(fast), np.imag(ref), rtol=1e-11, atol=1e-13 * np.abs(np.imag(ref)).max()
                )


def test_the_dry_annulus_kernels_are_cached_on_disk():
    """The boundary kernels call scipy's Bessel functions by symbol (the statics' kernel_forms), so
    numba caches them like every other kernel: no warning at compile, and an index on disk (with
    the former ctypes pointers numba could not cache them and each process compiled them, ~1.7 s)."""
    import os
    import warnings

    from numba.core.errors import NumbaWarning

    from elastocap.dynamics import bending_kernels as bk

    mesh = Mesh.graded(12)
    with warnings.catch_warnings():
        warnings.simplefilter("error", NumbaWarning)
        for model in MODELS:
            for disc, at in closures(model, mesh, 20.0, 20.0, 4.0, 0.0):
                y = random_state(disc, at, np.random.default_rng(5))
                disc.rhs(y, at)
                disc.jacobian(y, at)
    assert bk.gap_boundary.signatures and bk.load_boundary.signatures
    for kernel in (bk._layers, bk.gap_boundary, bk.load_boundary):  # (_layers: inside the others)
        assert os.path.exists(kernel._cache._cache_file._index_path), kernel


# ----------------------------------------------------------------------------- identities
@pytest.mark.parametrize("model", MODELS, ids=str)
def test_volume_is_exact_and_the_force_is_the_pressure_integral(model):
    """S is eliminated by the volume (1 to round-off); the kinematic dS/dt equals the rate of
    S(d) the cell rates imply; F = (2 pi/Gamma) R_M (H' - beta kappa')(R_M) equals -2 pi int R
    (P + Pi) dR exactly (the discrete Laplacians telescope); the compiled kernel equals numpy."""
    rng = np.random.default_rng(1)
    for disc, at in closures(model, Mesh.graded(60), 30.0, 30.0, 5.0, 0.7):
        y = random_state(disc, at, rng, dimple=True)
        assert disc.volume(y, at) == pytest.approx(1.0, abs=1e-14)
        f = disc.rhs(y, at)
        S, sdot = disc.meniscus_speed(y, at)
        href, hrate = disc.reference(at)
        implied = np.pi * S**2 * (2 * 30.0 * (disc.mesh.areas @ f) - hrate)
        assert abs(implied - sdot) <= 1e-12 * (abs(sdot) + np.pi * S**2 * 60 * (disc.mesh.areas @ np.abs(f)))
        d = disc.diagnostics(y, at)
        if isinstance(disc, BendingLoadDiscretization):
            assert d["force"] == at.control
            assert d["force_pressure"] == pytest.approx(at.control, rel=1e-10)
        else:
            # the sum telescopes: equal but for round-off in the bending term (measured 3.5e-12)
            assert d["force"] == pytest.approx(d["force_pressure"], rel=1e-10)
        ref = disc.rhs(y[:, None].astype(complex), at)[:, 0].real
        np.testing.assert_allclose(f, ref, rtol=1e-12, atol=1e-13 * np.abs(ref).max())


def test_load_closure_returns_the_clamp_height_of_the_gap_closure():
    """The same state under gap control with H_inf and force control with the load L = F(state):
    identical meniscus data and rates, and hinf_of gives H_inf back."""
    rng = np.random.default_rng(2)
    model = Physics(film=0.0, bending=1e-3, edge="pinned", poisson_ratio=0.4)
    mesh = Mesh.graded(50)
    gap = BendingDiscretization(mesh, 20.0, model)
    at = ControlValues(20.0, 4.0)
    y = random_state(gap, at, rng, dimple=True)
    load = gap.diagnostics(y, at)["force"]
    ctl = BendingLoadDiscretization(mesh, 20.0, model, href=4.0)
    at_l = ControlValues(20.0, load)
    assert ctl.hinf_of(y, at_l) == pytest.approx(4.0, rel=1e-12)
    np.testing.assert_allclose(ctl.rhs(y, at_l), gap.rhs(y, at), rtol=1e-9, atol=1e-11 * np.abs(gap.rhs(y, at)).max())


def test_closure_selection_and_refusal():
    bend = Physics(bending=1e-4)
    assert closure_class(Discretization, Physics()) is Discretization
    assert closure_class(Discretization, bend) is BendingDiscretization
    assert closure_class(LoadDiscretization, bend) is BendingLoadDiscretization
    with pytest.raises(ValueError, match="bending"):
        Discretization(Mesh.graded(10), 1.0, bend)  # the membrane scheme never ignores bending
    with pytest.raises(ValueError, match="bending"):
        BendingDiscretization(Mesh.graded(10), 1.0, Physics())


# ----------------------------------------------------------------------------- exactness
def test_exact_wet_solution_has_uniform_pressure_to_second_order():
    """H = A + q R^2/4 + c I0(R/l) solves lap H - beta lap^2 H = q exactly, so P = -q/Gamma:
    the discrete pressure of its node values (S frozen at the exact R_M^2, uniform mesh) is
    uniform up to the truncation error, O(h^2): measured orders 2.00-2.03 at xi = 0, 0.5, 0.9
    on 40..320 cells (at 640 round-off, ~h^-4 eps, reaches the centre's 4e-6).  The last two
    cells hold the boundary closure's ghost values, which this profile (it ignores the dry
    annulus) does not satisfy; the steady states converge at second order (next tests).  Without
    the central face's cell-average correction the centre's error stayed at 3.6e-4."""
    g, beta, r_m, q = 10.0, 1e-3, 0.3, 5.0
    ell = math.sqrt(beta)
    c = -25.0 * beta / iv(0, r_m / ell)
    at = ControlValues(g, 5.0)
    errs = []
    for n in (40, 80, 160, 320):
        disc = BendingDiscretization(Mesh.uniform(n), g, Physics(film=0.0, bending=beta))
        R = r_m * disc.mesh.nodes
        y = disc.state(at, heights=4.0 + q * R**2 / 4 + c * iv(0, R / ell))
        P = disc.fields(y[:, None], at, S=np.array([r_m**2]))[4][:, 0]
        err = P * g / q + 1.0
        errs.append([abs(np.interp(x, disc.mesh.nodes, err)) for x in (0.0, 0.5, 0.9)])
    errs = np.array(errs)
    order = np.log2(errs[:-1] / errs[1:])
    assert np.all(order[:, 1:] > 1.95) and np.all(order[:2, 0] > 1.95), (errs, order)
    assert errs[-1, 2] < 2e-4


@pytest.mark.parametrize("key", list(STATICS), ids=str)
def test_discrete_equilibrium_converges_to_the_statics_at_second_order(key):
    """The discrete steady state (uniform pressure -2/H_M, volume 1) against solve_bvp of the
    static sixth-order problem: F, R_M, H_M at orders 2.00 (measured 2.00-2.02 on 40..320 cells;
    errors 1.6e-7 (40) to 2.4e-9 (320) at Gamma = 1, beta = 1e-3)."""
    g, h, beta, edge = key
    r_ref, hm_ref, f_ref = STATICS[key]
    at = ControlValues(g, h)
    eq = [e for e in equilibria(g, h) if not e.contact][0]  # the membrane as the first guess
    errs = []
    for n in (40, 80, 160):
        disc = BendingDiscretization(Mesh.graded(n), g, Physics(film=0.0, bending=beta, edge=edge))
        y = discrete_equilibrium(disc, at, disc.state_from_profile(eq.r_m, eq.profile, at))
        d = disc.diagnostics(y, at)
        assert d["volume"] == pytest.approx(1.0, abs=1e-14)
        errs.append([d["force"] / f_ref - 1, d["r_m"] / r_ref - 1, d["h_m"] / hm_ref - 1])
    errs = np.abs(np.array(errs))
    assert errs[-1, 0] < 2e-6
    order = np.log2(errs[:-1] / errs[1:])
    assert np.all((order > 1.9) & (order < 2.2)), (errs, order)


@pytest.mark.slow
@pytest.mark.parametrize("key", list(STATICS), ids=str)
def test_cached_statics_are_the_bvp_solution(key):
    from bending_statics_reference import static_sheet

    g, h, beta, edge = key
    eq = [e for e in equilibria(g, h) if not e.contact][0]
    st = static_sheet(g, h, beta, guess=eq, edge=edge, tol=1e-8)
    np.testing.assert_allclose((st.r_m, st.h_m, st.force), STATICS[key], rtol=1e-10)
