"""The sheet's compiled step (elastocap.dynamics.bending_step, bdf_kernel) against the Python it replaces.

References: the bending closure's own Python path (``_rhs_real``, ``jacobian``, ``BendingFactor``,
which the scheme's tests check against numpy, dense and finite-difference references) and the
Python BDF step with the Python Newton loop.
"""

import numpy as np
import pytest
from test_dynamics_bending_scheme import MODELS, closures
from test_dynamics_compiled_step import newton_both_ways
from test_dynamics_scheme import random_state

from elastocap.dynamics import Mesh, Ramp, simulate
from elastocap.dynamics.bdf import BDF
from elastocap.dynamics.bending import BendingDiscretization, BendingFactor, BendingLoadDiscretization
from elastocap.dynamics.bending_kernels import band_from_columns
from elastocap.dynamics.bending_step import sheet_factor, sheet_rates, sheet_solve
from elastocap.dynamics.discretization import COMPLEX_STEP, ControlValues
from elastocap.dynamics.force_control import simulate_load
from elastocap.physics import Physics


def _python_jacobian(disc, y, at):
    """The bending Jacobian assembled in Python around the kernels (as ``jacobian`` was before it
    became one compiled call): complex columns with the meniscus data column by column."""
    n, nc = disc.n, 7
    _, S0, sdot0 = disc._rhs_real(y, at)
    Z = np.repeat(y[:, None], nc + 2, axis=1).astype(complex)
    for k in range(nc):
        Z[k::nc, k] += 1j * COMPLEX_STEP
    Sc = np.full(nc + 2, S0, dtype=complex)
    Sc[nc] += 1j * COMPLEX_STEP
    sd = np.full(nc + 2, sdot0, dtype=complex)
    sd[nc + 1] += 1j * COMPLEX_STEP
    D, dK = disc._columns(y, at, Z, Sc, sd)
    band = np.empty((7, n))
    band_from_columns(D, nc, band)
    tail = [dK[j % nc] for j in (n - 3, n - 2, n - 1)]
    return band, np.array([D[:, nc], D[:, nc + 1], disc._area_gradient(S0)]), np.array([dK[nc], *tail])


@pytest.mark.parametrize("model", MODELS, ids=str)
def test_compiled_rates_jacobian_and_factor_are_the_python_ones(model):
    """Gap and force control, a dimpled random state: the compiled residual and Jacobian are the
    Python path's to round-off of each array's largest entry, and the compiled factor solves
    ``(I - c J) x = r`` with a backward error at round-off (the dense reference of the factor is
    ``test_factor_solves_like_a_dense_lu``)."""
    rng = np.random.default_rng(7)
    for disc, at in closures(model, Mesh.graded(60), 20.0, 20.0, 4.0, 0.1):
        y = random_state(disc, at, rng, dimple=True)
        problem = disc.compiled_problem(at)
        rate = np.empty(disc.n)
        S, sdot = sheet_rates(y, problem, rate)
        ref, S_ref, sdot_ref = disc._rhs_real(y, at)
        assert np.max(np.abs(rate - ref)) <= 1e-13 * np.max(np.abs(ref))
        assert S == pytest.approx(S_ref, rel=1e-14) and sdot == pytest.approx(sdot_ref, rel=1e-12)
        J = disc.jacobian(y, at)
        want = _python_jacobian(disc, y, at)
        got, lu = J.step_arrays()
        for a, b in zip(got, want):
            assert np.max(np.abs(a - b)) <= 1e-13 * np.max(np.abs(b))
        A0 = J.toarray()
        for c in (1e-6, 1e-2):
            assert sheet_factor(got, c, lu)
            r = rng.standard_normal(disc.n)
            x = np.empty(disc.n)
            sheet_solve(lu, r, x)
            A = np.eye(disc.n) - c * A0
            backward = np.abs(A @ x - r).max() / (np.abs(A).sum(1).max() * np.abs(x).max() + np.abs(r).max())
            assert backward < 1e-14


@pytest.mark.parametrize("model", MODELS, ids=str)
def test_compiled_clamp_height_under_a_load_is_the_dry_annulus(model):
    """``H_inf`` of the sheet under a load by the compiled kernel against DryAnnulus in numpy, and
    the clamp height of the gap closure whose state it is (the load the gap closure's force)."""
    rng = np.random.default_rng(5)
    mesh = Mesh.graded(40)
    gap = BendingDiscretization(mesh, 20.0, model)
    at_gap = ControlValues(20.0, 4.0)
    for _ in range(3):
        y = random_state(gap, at_gap, rng, dimple=True)
        load = BendingLoadDiscretization(mesh, 20.0, model, href=4.0)
        at = ControlValues(20.0, gap.force_of(y, at_gap))
        assert load.hinf_of(y, at) == pytest.approx(load.hinf_reference(y, at), rel=1e-12)
        assert load.hinf_of(y, at) == pytest.approx(4.0, rel=1e-9)


def test_a_singular_newton_matrix_is_refused_by_the_compiled_factor():
    disc = BendingDiscretization(Mesh.graded(20), 10.0, Physics(bending=1e-3))
    at = ControlValues(10.0, 3.0)
    jac, lu = disc.jacobian(random_state(disc, at, np.random.default_rng(0)), at).step_arrays()
    jac[0][:] = 0.0
    jac[0][3] = 1.0  # I - c B with B = I / c: a zero pivot
    assert not sheet_factor(jac, 1.0, lu)
    jac[0][3, 4] = np.nan
    assert not sheet_factor(jac, 0.5, lu)


@pytest.mark.parametrize("load", [False, True], ids=["gap", "load"])
@pytest.mark.parametrize("c", [1e-4, 1e-3])
def test_compiled_newton_iteration_is_the_python_iteration(load, c):
    """A backward-Euler step of size ``c`` from a state of a sheet's run (t = 1), gap and force
    control: converged, with the same iterations and iterates (to round-off of the state: the
    increment ``d`` is ~1e-6 of it) in both loops."""
    physics = Physics(bending=1e-4)
    run = simulate(30.0, 3.0, 1.0, times=[1.0], physics=physics)
    if load:
        disc = BendingLoadDiscretization(run.mesh, 30.0, physics, href=3.0)
        at = ControlValues(30.0, float(run.force[-1]))
    else:
        disc = BendingDiscretization(run.mesh, 30.0, physics)
        at = ControlValues(30.0, 3.0)
    y = disc.state(ControlValues(30.0, 3.0), deflection=run.deflection[-1], hinf=3.0)
    (ok_c, k_c, y_c, d_c, n_c), (ok_p, k_p, y_p, d_p, n_p) = newton_both_ways(disc, at, y, c, BendingFactor)
    assert ok_c and ok_p and k_c == k_p == n_c == n_p and k_c >= 2
    assert np.allclose(y_c, y_p, rtol=1e-12, atol=1e-13 * np.max(np.abs(y_p)))
    assert np.allclose(d_c, d_p, rtol=1e-8, atol=1e-13 * np.max(np.abs(y_p)))


def _python_step(monkeypatch, newton_too):
    monkeypatch.setattr(BendingDiscretization, "compiled_step_arguments", lambda self, at: None)
    if newton_too:
        monkeypatch.setattr(BendingDiscretization, "newton_iteration", lambda self, *a: None)


@pytest.mark.parametrize("physics", [Physics(bending=1e-4, film=0.0), Physics(bending=1e-4)], ids=["sharp", "film"])
def test_compiled_bdf_step_of_the_sheet_takes_the_steps_of_the_python_step(monkeypatch, physics):
    """Gamma = 100, H_inf = 5 to t = 100, beta = 1e-4, sharp and default film: the whole compiled
    step, the Python step with the compiled Newton iteration and the Python step with the Python
    iteration take the same steps, iterations and Jacobians (to a few, from round-off), and the
    same forces to 1e-8."""
    times = [1e-6, 1e-2, 1.0, 100.0]
    runs = [simulate(100.0, 5.0, 100.0, times=times, physics=physics)]
    _python_step(monkeypatch, newton_too=False)
    runs.append(simulate(100.0, 5.0, 100.0, times=times, physics=physics))
    _python_step(monkeypatch, newton_too=True)
    runs.append(simulate(100.0, 5.0, 100.0, times=times, physics=physics))
    slow = runs[-1]
    assert slow.status == "completed" and slow.stats["nsteps"] > 100
    for fast in runs[:2]:
        assert fast.status == "completed"
        assert np.allclose(fast.force, slow.force, rtol=1e-8, atol=0)
        for key in ("nsteps", "nniter", "njev", "nlu", "nrejected_error"):
            assert abs(fast.stats[key] - slow.stats[key]) <= 0.01 * slow.stats[key] + 2, key


def _spy_compiled_steps(monkeypatch):
    calls = []
    original = BDF._compiled_step

    def spy(self):
        calls.append(1)
        return original(self)

    monkeypatch.setattr(BDF, "_compiled_step", spy)
    return calls


def test_compiled_bdf_step_of_the_sheet_under_a_load_is_the_python_step(monkeypatch):
    """Force control of the sheet (L = 0.5 from the flat start at H_inf = 5: it detaches at
    t ~ 1.6e-5) steps in compiled calls, and its detachment time is that of the Python step with
    the Python Newton loop to 1e-6.  The step counts agree less closely (measured 548 / 531; 585
    with the compiled Newton iteration in the Python step): the detaching run has ~20-30 Newton
    failures, whose outcome round-off decides."""
    calls = _spy_compiled_steps(monkeypatch)
    kw = dict(hinf=5.0, physics=Physics(bending=1e-4))
    fast = simulate_load(100.0, 0.5, 1.0, **kw)
    assert len(calls) > 100
    _python_step(monkeypatch, newton_too=True)
    slow = simulate_load(100.0, 0.5, 1.0, **kw)
    assert len(calls) >= fast.stats["nsteps"]  # (none in the Python runs)
    assert fast.status == slow.status == "detached"
    assert fast.t[-1] == pytest.approx(slow.t[-1], rel=1e-6)
    assert abs(fast.stats["nsteps"] - slow.stats["nsteps"]) <= 0.2 * slow.stats["nsteps"]


def test_compiled_step_of_the_sheet_only_under_constant_controls(monkeypatch):
    """A ramped clamp keeps the Python step; a constant one steps in compiled calls."""
    calls = _spy_compiled_steps(monkeypatch)
    simulate(100.0, Ramp(5.0, 1e-3), 1.0, times=[1.0], bending=1e-4)
    assert not calls
    simulate(100.0, 5.0, 1.0, times=[1.0], bending=1e-4)
    assert len(calls) > 50


def _numpy_peeling_front(mesh, H, film, r_m):
    """The peeling front's search as it was written in numpy (the reference of the compiled one)."""
    level = 3.0 * film
    if not film > 0.0 or H[0] < 10.0 * level:
        return None
    below = np.flatnonzero(H < level)
    if below.size == 0 or below[0] < 2 or below[0] + 3 > H.size:
        return None
    i = int(below[0])
    if np.any(H[i : i + 3] >= level):
        return None
    x = mesh.nodes
    xf = x[i - 1] + (H[i - 1] - level) / (H[i - 1] - H[i]) * (x[i] - x[i - 1])
    lo = i - 1
    while lo > 1 and H[lo - 1] < 30.0 * film:
        lo -= 1
    R = x * r_m
    j = np.arange(max(lo, 1), min(i + 3, H.size - 1))
    curvature = (
        2.0 * ((H[j + 1] - H[j]) / (R[j + 1] - R[j]) - (H[j] - H[j - 1]) / (R[j] - R[j - 1])) / (R[j + 1] - R[j - 1])
    )
    kappa = float(curvature.max()) if curvature.size else 0.0
    h_f = float(H[i : i + 10].min())
    if not kappa > 0.0:
        return None
    return float(xf), float(np.sqrt(h_f / kappa))


def test_compiled_peeling_front_is_the_numpy_search():
    """Blisters on a film (a central bump falling onto ``eps`` at ``xi_b``, noise on the film),
    fronts near the centre and the rim, and profiles without a front: the compiled search finds
    the same front and tip length as the numpy one, or none where it finds none."""
    from elastocap.dynamics.bending_remesh import peeling_front

    rng = np.random.default_rng(9)
    mesh = Mesh.graded(80)
    x, film = mesh.nodes, 1e-3
    found = 0
    for xb in np.concatenate([rng.uniform(0.02, 0.98, 40), [0.0, 0.999]]):
        for bump in (1.0, 0.05, 0.02):
            H = film * (1.0 + 0.3 * rng.random(x.size)) + bump * np.clip(1.0 - (x / max(xb, 1e-9)) ** 2, 0, None) ** 2
            want = _numpy_peeling_front(mesh, H, film, 0.4)
            got = peeling_front(mesh, H, film, 0.4)
            if want is None:
                assert got is None
            else:
                found += 1
                assert got == pytest.approx(want, rel=1e-14)
    assert found > 20 and peeling_front(mesh, np.ones(80), 0.0, 0.4) is None
