"""The own BDF integrator and its compiled Newton-matrix solver, against independent references.

References: a dense solve of ``(I - c J) x = r``; the exact solution of a stiff linear system;
the convergence order of the fixed-order formulas; the Jacobian policy's counters.
"""

import numpy as np
import pytest

from elastocap.dynamics import Mesh
from elastocap.dynamics.bdf import BDF, NEWTON_MAXITER_STALE, _change_D
from elastocap.dynamics.discretization import BorderedJacobian, ControlValues, Discretization
from elastocap.dynamics.linsolve import StructuredFactor, structured_factor
from elastocap.physics import Physics


def dense(jac, half):
    n = jac.band.shape[1]
    A = np.zeros((n, n))
    for k in range(-half, half + 1):
        for i in range(max(0, -k), min(n, n - k)):
            A[i, i + k] = jac.band[half + k, i]
    return A + jac.U @ jac.V.T


def random_bordered(rng, n, half, rank=2):
    band = rng.standard_normal((2 * half + 1, n))
    for k in range(-half, half + 1):  # entries outside the matrix are unused: poison them
        if k < 0:
            band[half + k, :-k] = np.nan
        elif k > 0:
            band[half + k, n - k :] = np.nan
    return BorderedJacobian(
        np.nan_to_num(band, nan=0.0), rng.standard_normal((n, rank)), rng.standard_normal((n, rank))
    )


@pytest.mark.parametrize("half", [1, 2, 3, 4])
@pytest.mark.parametrize("rank", [1, 2, 3])
def test_structured_factor_matches_a_dense_solve(half, rank):
    """Banded LU + Woodbury = dense LU for every band half-width (the bending sheet's is wider)."""
    rng = np.random.default_rng(10 * half + rank)
    n = 37
    jac = random_bordered(rng, n, half, rank)
    for c in (1e-6, 0.1, 3.0):
        r = rng.standard_normal(n)
        F = structured_factor(jac, c)
        A = np.eye(n) - c * dense(jac, half)
        xd = np.linalg.solve(A, r)
        cond = np.linalg.cond(A)
        assert np.max(np.abs(F.solve(r) - xd)) < 1e-13 * cond * np.abs(xd).max()
        # a new border on the same banded LU
        other = BorderedJacobian(jac.band, rng.standard_normal((n, rank)), rng.standard_normal((n, rank)))
        A2 = np.eye(n) - c * dense(other, half)
        x2 = np.linalg.solve(A2, r)
        assert np.max(np.abs(F.rebordered(other).solve(r) - x2)) < 1e-13 * np.linalg.cond(A2) * np.abs(x2).max()


def test_structured_factor_on_the_scheme_and_singular_input():
    rng = np.random.default_rng(3)
    disc = Discretization(Mesh.graded(60, neck=(0.6, 0.05, 4.0)), 30.0, Physics(film=2e-2))
    at = ControlValues(30.0, 4.0)
    y = disc.state(at, heights=np.full(60, 4.0) * (1 + 0.1 * rng.random(60)))
    jac = disc.jacobian(y, at)
    for c in (1e-9, 1e-2, 10.0):
        r = rng.standard_normal(60)
        np.testing.assert_allclose(
            StructuredFactor(jac, c).solve(r), jac.factor(c).solve(r), rtol=1e-9, atol=1e-12 * np.abs(r).max()
        )
    bad = BorderedJacobian(np.zeros((5, 4)), np.zeros((4, 2)), np.zeros((4, 2)))
    bad.band[2] = 1.0  # I - 1 * I = 0
    with pytest.raises(np.linalg.LinAlgError):
        StructuredFactor(bad, 1.0)
    nan = BorderedJacobian(np.full((5, 4), np.nan), np.zeros((4, 2)), np.zeros((4, 2)))
    with pytest.raises(np.linalg.LinAlgError):
        StructuredFactor(nan, 1.0)


class Linear:
    """``y' = A y`` with a stiff diagonal spectrum and a rank-one coupling, exact by eigenvectors."""

    def __init__(self, n=12, seed=0):
        rng = np.random.default_rng(seed)
        self.lam = -np.geomspace(1e-1, 1e6, n)
        self.u, self.v = 0.01 * rng.standard_normal(n), 0.01 * rng.standard_normal(n)
        self.A = np.diag(self.lam) + np.outer(self.u, self.v)
        self.njac = 0

    def fun(self, t, y):
        return self.A @ y

    def jac(self, t, y):
        self.njac += 1
        band = np.zeros((5, self.lam.size))
        band[2] = self.lam
        zero = np.zeros_like(self.u)  # rank two, as the scheme's border
        return BorderedJacobian(band, np.c_[self.u, zero], np.c_[self.v, zero])

    def exact(self, t, y0):
        w, V = np.linalg.eig(self.A)
        return (V @ (np.exp(w * t) * np.linalg.solve(V, y0))).real


@pytest.mark.parametrize("factor", [None, structured_factor])
def test_bdf_solves_a_stiff_linear_system_to_its_tolerance(factor):
    """Relative error at t = 10 within a small multiple of rtol, for rtol = 1e-4 .. 1e-8, and the
    error falls with the tolerance (the step control is doing its job)."""
    prob = Linear()
    y0 = np.ones(prob.lam.size)
    ref = prob.exact(10.0, y0)
    errs = []
    for rtol in (1e-4, 1e-6, 1e-8):
        bdf = BDF(prob.fun, prob.jac, 0.0, y0, 10.0, rtol=rtol, atol=1e-12, first_step=1e-8, factor=factor)
        while bdf.t < 10.0:
            ok, msg = bdf.step()
            assert ok, msg
        err = np.max(np.abs(bdf.y - ref)) / np.max(np.abs(ref))
        assert err < 30 * rtol, (rtol, err)
        errs.append(err)
        assert bdf.nniter >= bdf.naccepted  # at least one Newton iteration per step
    assert errs[0] > errs[1] > errs[2]


def test_change_of_step_size_interpolates_the_history_exactly():
    """Rescaling the backward differences of a polynomial of degree <= order reproduces the
    differences of the same polynomial on the new grid (scipy's ``change_D``)."""
    order, h, t0 = 4, 0.3, 2.0
    p = np.polynomial.Polynomial([0.3, -1.0, 0.5, 0.2, -0.05])

    def differences(step):
        vals = p(t0 - step * np.arange(order + 1))
        D = np.zeros((8, 1))
        cols = [vals]
        for k in range(order + 1):
            D[k, 0] = cols[-1][0]
            cols.append(cols[-1][:-1] - cols[-1][1:])
        return D

    D = differences(h)
    _change_D(D, order, 0.37)
    np.testing.assert_allclose(D[: order + 1], differences(0.37 * h)[: order + 1], rtol=1e-12, atol=1e-14)


def test_a_failed_newton_iteration_gets_a_fresh_jacobian_at_the_retried_step():
    """A Jacobian that is wrong for the state (here: stale after a jump of the dynamics) is
    replaced: after at most NEWTON_MAXITER_STALE iterations on it, and after every convergence
    failure, the retry evaluates a new one -- the run completes and matches the exact solution."""
    prob = Linear(seed=1)
    calls = []

    def jac(t, y):
        calls.append(t)
        J = prob.jac(t, y)
        if len(calls) == 1:  # the first Jacobian is badly wrong
            J = BorderedJacobian(J.band * 0.01, J.U, J.V)
        return J

    y0 = np.ones(prob.lam.size)
    bdf = BDF(prob.fun, jac, 0.0, y0, 1.0, rtol=1e-6, atol=1e-12, first_step=1e-6, factor=structured_factor)
    while bdf.t < 1.0:
        ok, msg = bdf.step()
        assert ok, msg
    assert bdf.njev >= 2 and calls[1] > 0.0
    np.testing.assert_allclose(bdf.y, prob.exact(1.0, y0), rtol=1e-4, atol=1e-9)
    assert NEWTON_MAXITER_STALE <= 4
