"""The membrane's compiled step (elastocap.dynamics.newton_kernel) against the Python it replaces."""

import numpy as np
import pytest
from test_dynamics_scheme import random_state

from elastocap.dynamics import Mesh, simulate
from elastocap.dynamics.bdf import BDF
from elastocap.dynamics.discretization import COMPLEX_STEP, BorderedJacobian, ControlValues, Discretization
from elastocap.dynamics.force_control import LoadDiscretization
from elastocap.dynamics.kernels import band_lu, band_matrix, band_solve
from elastocap.dynamics.linsolve import _pentadiagonal_lu, _pentadiagonal_substitute
from elastocap.dynamics.newton_kernel import error_magnitude_kernel, membrane_jacobian, membrane_jacobian_complex
from elastocap.dynamics.tangent_kernel import meniscus_tangent
from elastocap.physics import Physics

MODELS = [Physics(film=0.0), Physics(film=2e-2, adhesion=0.7)]
#: error weights of the Newton test (relative to the magnitude of the state)
SCALE = 1e-6


def _numpy_rates(disc, y, at):
    """The vectorised numpy reference (``fields`` + ``meniscus_rate`` + ``cell_rates``)."""
    Y = y[:, None]
    S, H, _, h_m, P, _ = disc.fields(Y, at)
    sdot = disc.meniscus_rate(P, h_m)
    return disc.cell_rates(Y, H, S, sdot, P, at)[:, 0], float(S[0]), float(sdot[0])


@pytest.mark.parametrize("model", MODELS, ids=str)
@pytest.mark.parametrize("dimple", [False, True])
def test_compiled_rates_match_the_numpy_scheme(model, dimple):
    disc = Discretization(Mesh.graded(60), 30.0, model)
    at = ControlValues(40.0, 3.0, 0.2)
    y = random_state(disc, at, np.random.default_rng(3), dimple=dimple)
    assert disc.compiled_arguments(at) is not None
    rate, S, sdot = disc._rhs_real(y, at)
    ref, S_ref, sdot_ref = _numpy_rates(disc, y, at)
    assert np.allclose(rate, ref, rtol=1e-11, atol=1e-11 * np.max(np.abs(ref)))
    assert S == pytest.approx(S_ref, rel=1e-14) and sdot == pytest.approx(sdot_ref, rel=1e-11)


def test_closures_without_a_compiled_form_keep_the_python_path():
    """Force control replaces the meniscus condition: no compiled arguments, Python iteration."""
    disc = LoadDiscretization(Mesh.graded(20), 10.0, href=3.0)
    at = ControlValues(10.0, 0.1)
    assert disc.compiled_arguments(at) is None
    y = random_state(disc, at, np.random.default_rng(1))
    factor = disc.newton_factor(disc.jacobian(y, at), 1e-3)
    assert disc.newton_iteration(at, y, 0 * y, 1e-3, factor, np.ones_like(y), 1e-3, 3, 2.0, 0.3) is None


def test_error_magnitude_kernel_is_the_numpy_expression_and_propagates_nan():
    rng = np.random.default_rng(0)
    d = rng.standard_normal(50)
    out = np.empty(50)
    error_magnitude_kernel(d, 1.3, 2.0, out)
    assert np.array_equal(out, np.minimum(np.max(np.abs(d)), np.abs(1.3 - 2.0 * d) / 2.0))
    d[7] = np.nan
    error_magnitude_kernel(d, 1.3, 2.0, out)
    assert np.all(np.isnan(out))


def newton_both_ways(disc, at, y, c, factor_type=None):
    """One simplified-Newton solve of ``y - c f(y) = y_p - psi`` by the compiled and the Python loop
    (also the sheet's: ``factor_type`` is then the factor both loops must get)."""
    jac = disc.jacobian(y, at)
    results = []
    for compiled in (True, False):
        bdf = BDF(
            lambda t, v: disc.rhs(v, at),
            lambda t, v: jac,
            0.0,
            y,
            1.0,
            rtol=1e-6,
            atol=1e-9,
            first_step=c,
            factor=disc.newton_factor,
            newton=(lambda t, *a: disc.newton_iteration(at, *a)) if compiled else None,
        )
        lu = bdf._factor(c)
        assert factor_type is None or type(lu) is factor_type
        psi = np.zeros_like(y)  # a backward-Euler step of size c from y
        scale = SCALE * (1e-3 + disc.error_magnitude(y, at))
        results.append(bdf._newton(0.0, y, c, psi, lu, scale, 14) + (bdf.nniter,))
    return results


@pytest.mark.parametrize("model", MODELS, ids=str)
@pytest.mark.parametrize("c", [1e-4, 1e-2])
def test_compiled_newton_iteration_is_the_python_iteration(model, c):
    """A backward-Euler step of size ``c`` from a state of a run (t = 1): converged, with the
    same iterations and iterates (to round-off) in both loops."""
    run = simulate(30.0, 3.0, 1.0, times=[1.0], physics=model)
    disc = Discretization(run.mesh, 30.0, model)
    at = ControlValues(30.0, 3.0)
    y = disc.state(at, deflection=run.deflection[-1], hinf=3.0)
    (ok_c, k_c, y_c, d_c, n_c), (ok_p, k_p, y_p, d_p, n_p) = newton_both_ways(disc, at, y, c)
    assert ok_c and ok_p and k_c == k_p == n_c == n_p and k_c >= 2
    assert np.allclose(y_c, y_p, rtol=1e-12, atol=1e-13 * np.max(np.abs(y_p)))
    assert np.allclose(d_c, d_p, rtol=1e-9, atol=1e-12 * np.max(np.abs(d_p)))


def test_run_with_the_compiled_step_matches_the_python_loop(monkeypatch):
    """Gamma = 100, H_inf = 5 to t = 10 (default film): the force of the two loops agrees to the
    error of the run (rtol 1e-6), and the step counts to a few steps."""
    fast = simulate(100.0, 5.0, 10.0, times=[1e-3, 1.0, 10.0])
    monkeypatch.setattr(Discretization, "newton_iteration", lambda self, *a: None)
    slow = simulate(100.0, 5.0, 10.0, times=[1e-3, 1.0, 10.0])
    assert np.allclose(fast.force, slow.force, rtol=1e-7)
    assert abs(fast.stats["nsteps"] - slow.stats["nsteps"]) <= 0.02 * slow.stats["nsteps"] + 2


@pytest.mark.parametrize("model", MODELS + [Physics(film=5e-2)], ids=str)
@pytest.mark.parametrize("dimple", [False, True])
def test_tangent_jacobian_is_the_complex_step_jacobian(model, dimple):
    """Forward-mode columns in real arithmetic against the complex-step kernel, to round-off of
    each array's largest entry (the two differ only in rounding)."""
    disc = Discretization(Mesh.graded(90), 30.0, model)
    at = ControlValues(40.0, 3.0, 0.2)
    y = random_state(disc, at, np.random.default_rng(11), dimple=dimple)
    res = disc.compiled_arguments(at)
    got = []
    for complex_step in (False, True):
        band, U, V = np.empty((5, disc.n)), np.empty((disc.n, 2)), np.empty((disc.n, 2))
        (membrane_jacobian_complex if complex_step else membrane_jacobian)(y, COMPLEX_STEP, 5, res, band, U, V)
        got.append((band, U, V))
    for tangent, cstep in zip(*got):
        assert np.max(np.abs(tangent - cstep)) <= 1e-13 * np.max(np.abs(cstep))
        big = np.abs(cstep) > 1e-6 * np.max(np.abs(cstep))
        assert np.allclose(tangent[big], cstep[big], rtol=1e-10, atol=0)


def test_meniscus_tangent_is_the_derivative_of_the_meniscus_condition():
    """Gap control: the tangents of (d_M, slope) in d_last and S against complex steps of
    ``Discretization.meniscus_condition``."""
    disc = Discretization(Mesh.graded(30), 10.0)
    at = ControlValues(10.0, 3.0)
    d_last, S, h = 0.03, 0.2, disc.mesh.last_gap
    for t_last, tS in ((1.0, 0.0), (0.0, 1.0)):
        d_m, td_m, slope, tslope = meniscus_tangent(0, 0.0, d_last, t_last, S, tS, h)
        z = disc.meniscus_condition(d_last + 1e-30j * t_last, np.sqrt(S + 1e-30j * tS), at, 3.0)
        assert d_m == pytest.approx(z[0].real, rel=1e-15) and slope == pytest.approx(z[1].real, rel=1e-15)
        assert td_m == pytest.approx(z[0].imag / 1e-30, rel=1e-13)
        assert tslope == pytest.approx(z[1].imag / 1e-30, rel=1e-13)


def test_admissibility_is_gaps_and_area_and_flags_non_finite_states():
    disc = Discretization(Mesh.graded(40), 10.0)
    at = ControlValues(10.0, 3.0)
    y = random_state(disc, at, np.random.default_rng(2))
    H, h_min, S = disc.admissibility(y, at)
    assert np.array_equal(H, disc.gaps(y, at)) and h_min == H.min()
    assert S == pytest.approx(disc.meniscus_area(y, at), rel=1e-14)
    y[3] = np.nan
    assert np.isnan(disc.admissibility(y, at)[1])
    y[3] = -np.inf  # an infinite gap: no meniscus (S = 0), rejected by the solver
    assert disc.admissibility(y, at)[2] == 0.0


@pytest.mark.parametrize("n", [5, 6, 41])
def test_pentadiagonal_kernels_are_the_general_band_kernels(n):
    """The unrolled LU and substitution of kl = ku = 2 against LAPACK-order general ones, with
    pivoting (a random band, c = 3)."""
    rng = np.random.default_rng(n)
    band = rng.standard_normal((5, n))
    ab = np.empty((7, n))
    assert band_matrix(band, 3.0, 2, 2, ab)
    general, penta = ab.copy(), ab.copy()
    piv_g, piv_p = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
    assert band_lu(general, 2, 2, piv_g) == 0 and _pentadiagonal_lu(penta, piv_p) == 0
    assert np.array_equal(piv_g, piv_p) and np.any(piv_g != np.arange(n))
    assert np.allclose(penta, general, rtol=1e-14, atol=1e-14)
    b = rng.standard_normal(n)
    x_g, x_p = b.copy(), b.copy()
    band_solve(general, 2, 2, piv_g, x_g)
    _pentadiagonal_substitute(penta, piv_p, 1.0 / penta[4], x_p)
    A = np.eye(n) - 3.0 * BorderedJacobian(band, np.zeros((n, 1)), np.zeros((n, 1))).toarray()
    assert np.allclose(x_p, x_g, rtol=1e-12, atol=1e-12 * np.abs(x_g).max())
    assert np.allclose(A @ x_p, b, atol=1e-10 * np.linalg.cond(A))


@pytest.mark.parametrize("model", MODELS, ids=str)
def test_compiled_diagnostics_are_the_numpy_ones(model):
    """``diagnostics`` by one compiled pass and by numpy (the path of closures without one);
    the pressure force equals the meniscus force (the scheme's discrete identity)."""
    disc = Discretization(Mesh.graded(50), 30.0, model)
    at = ControlValues(40.0, 3.0)
    y = random_state(disc, at, np.random.default_rng(4), dimple=True)
    fast = disc.diagnostics(y, at)
    href = disc.reference(at)[0]
    S = disc.meniscus_area(y, at)
    d_m, h_min, h_center, curv = disc._summary(y, S, at, href)
    assert fast["r_m"] == pytest.approx(np.sqrt(S), rel=1e-14)
    assert fast["h_m"] == pytest.approx(href - 30.0 * d_m, rel=1e-13)
    assert fast["h_min"] == pytest.approx(h_min, rel=1e-14) and fast["h_center"] == pytest.approx(h_center, rel=1e-14)
    assert fast["volume"] == pytest.approx(1.0, rel=1e-13)
    assert fast["force_pressure"] == pytest.approx(-2 * np.pi * S * curv, rel=1e-10)
    assert fast["force_pressure"] == pytest.approx(fast["force"], rel=1e-9)


def test_dense_output_is_the_backward_difference_polynomial():
    """The compiled interpolant against the polynomial written in numpy, and through the step's
    end points (y at t, and the previous step's y at t - h)."""
    A = -np.diag(np.linspace(1.0, 50.0, 6))
    bdf = BDF(lambda t, y: A @ y, lambda t, y: _Dense(A), 0.0, np.ones(6), 1.0, rtol=1e-6, atol=1e-9, first_step=1e-4)
    for _ in range(12):
        y_prev = bdf.y.copy()
        assert bdf.step()[0]
    interp = bdf.dense_output()
    order, h = bdf.order, bdf.h_abs
    D = bdf.D[: order + 1]
    for s in (bdf.t - 0.3 * h, bdf.t - 0.9 * h, bdf.t):
        p = np.cumprod((s - (bdf.t - h * np.arange(order))) / (h * (1 + np.arange(order))))
        assert np.allclose(interp(s), D[0] + D[1:].T @ p, rtol=1e-14, atol=1e-15)
    assert np.allclose(interp(bdf.t), bdf.y, rtol=1e-14)
    assert np.allclose(interp(bdf.t_old), y_prev, rtol=1e-6)


class _Dense:
    """A dense Jacobian with the factor interface of :class:`.bdf.BDF`."""

    def __init__(self, A):
        self.A = A

    def factor(self, c):
        lu = np.linalg.inv(np.eye(len(self.A)) - c * self.A)
        return type("F", (), {"solve": lambda self, b: lu @ b})()


@pytest.mark.parametrize("film", [0.0, None])
def test_compiled_bdf_step_takes_the_steps_of_the_python_step(monkeypatch, film):
    """Gamma = 100, H_inf = 5 to t = 100, sharp and default film: the whole compiled step
    (bdf_kernel) and the Python step (compiled Newton inside) take the same steps, iterations
    and Jacobians (to a few, from round-off), and the same forces to 1e-8."""
    kw = {} if film is None else {"film": film}
    times = [1e-6, 1e-2, 1.0, 100.0]
    fast = simulate(100.0, 5.0, 100.0, times=times, **kw)
    monkeypatch.setattr(Discretization, "compiled_step_arguments", lambda self, at: None)
    slow = simulate(100.0, 5.0, 100.0, times=times, **kw)
    assert np.allclose(fast.force, slow.force, rtol=1e-8, atol=0)
    for key in ("nsteps", "nniter", "njev", "nlu", "nrejected_error"):
        assert abs(fast.stats[key] - slow.stats[key]) <= 0.01 * slow.stats[key] + 2, key
    assert fast.stats["nsteps"] > 100


def test_compiled_bdf_step_only_under_constant_controls(monkeypatch):
    """A ramped clamp (its right-hand side changes with t) keeps the Python step."""
    from elastocap.dynamics import Ramp

    calls = []
    original = BDF._compiled_step

    def spy(self):
        calls.append(1)
        return original(self)

    monkeypatch.setattr(BDF, "_compiled_step", spy)
    simulate(100.0, Ramp(5.0, 1e-3), 1.0, times=[1.0])
    assert not calls
    simulate(100.0, 5.0, 1.0, times=[1.0])
    assert len(calls) > 50


def _rates_in_a_frame(disc, Y, at, frame):
    """The numpy reference's rates of the states ``Y`` (columns) in a frame moving at ``frame``."""
    S, H, _, _, P, _ = disc.fields(Y, at)
    return disc.cell_rates(Y, H, S, np.full(Y.shape[1], frame), P, at)


@pytest.mark.parametrize("model", MODELS + [LoadDiscretization], ids=str)
def test_jacobian_in_another_frame_is_the_derivative_at_that_frame_speed(model):
    """``jacobian(y, at, frame=f)`` (the integrator's Newton matrix) is ``d/dd`` of the rates at
    the frozen frame speed ``f`` -- a dense complex-step derivative of the numpy scheme -- plus
    the exact rank-one coupling through the kinematic ``Sdot`` (``u vt^T``); ``frame`` = the
    kinematic ``Sdot`` of ``y`` is the exact Jacobian.  Compiled (tangent) and complex-step
    (force control) forms alike."""
    if model is LoadDiscretization:
        disc, at = LoadDiscretization(Mesh.graded(40), 10.0, href=3.0), ControlValues(10.0, 0.1)
    else:
        disc, at = Discretization(Mesh.graded(40), 30.0, model), ControlValues(40.0, 3.0, 0.2)
    y = random_state(disc, at, np.random.default_rng(5), dimple=True)
    exact = disc.jacobian(y, at)
    sdot = disc.meniscus_speed(y, at)[1]
    assert np.allclose(
        disc.jacobian(y, at, frame=sdot).toarray(),
        exact.toarray(),
        rtol=0,
        atol=1e-12 * np.max(np.abs(exact.toarray())),
    )
    frame = sdot + 3.0 * (1.0 + abs(sdot))
    n = disc.n
    Y = np.repeat(y[:, None], n, axis=1).astype(complex)
    Y[np.arange(n), np.arange(n)] += 1j * COMPLEX_STEP
    ref = _rates_in_a_frame(disc, Y, at, frame).imag / COMPLEX_STEP + np.outer(exact.U[:, 1], exact.V[:, 1])
    got = disc.jacobian(y, at, frame=frame).toarray()
    assert np.max(np.abs(got - ref)) <= 1e-11 * np.max(np.abs(ref))
    assert np.max(np.abs(got - exact.toarray())) > 1e-3 * np.max(np.abs(ref))  # the frame matters
