"""Conservative finite-volume discretisation of the lubrication model (appendix ``Ap:Numerics``).

In the fixed domain xi = R/R_M with the conserved variable alpha = R_M^2 H the thin-film
equation ``eq:PDE`` reads ``d(alpha)/dt + div(Qhat) = 0`` with

    Qhat = -(alpha^3 / R_M^6) dPhat/dxi - xi alpha Rdot_M / R_M,
    Phat = -(1 / (Gamma R_M^4)) lap_xi alpha   (= P, the dimensionless pressure),

and the meniscus moves by ``eq:BCmeniscus``, ``Rdot_M = -(alpha(1)^2 / R_M^5) dPhat/dxi(1)``.

Closure (see ``/work/shared/DESIGN.md``):

* unknowns ``y = (alpha_0, ..., alpha_{n-1}, R_M)``, cell averages on a :class:`~.mesh.Mesh`;
* zero total flux through ``xi = 0`` and through the meniscus face ``xi = 1`` (the latter *is*
  the kinematic condition ``eq:BCmeniscus``), so the volume ``2 pi sum(A_i alpha_i)`` (``eq:VolND``)
  is conserved to round-off;
* the meniscus value ``alpha_M`` comes from a ghost node mirrored about ``xi = 1``, with the
  slope condition ``H'(R_M) = (H_M - H_inf)/(R_M log R_M)``, i.e.
  ``alpha_xi(1) = (alpha_M - R_M^2 H_inf) / log R_M``;
* the meniscus pressure ``P = -2/H_M`` at the boundary face gives both the curvature condition
  and, through the one-sided pressure gradient, ``Rdot_M``.

Jacobian.  Every cell depends on ``Rdot_M`` (moving-frame flux) and ``Rdot_M`` depends on
``alpha_{n-2}, alpha_{n-1}, R_M``: the Jacobian is a pentadiagonal block plus a dense ``R_M``
column plus the rank-one border ``u v^T`` with ``u = dG/dRdot`` (dense) and ``v = grad Rdot``
(three entries).  Each piece is computed *exactly* (to round-off, no truncation error) by
complex-step forward differentiation of the same kernel: five colours for the banded part at
frozen ``Rdot_M``, one column for ``R_M``, one for ``Rdot_M`` -- seven complex columns in a
single vectorised kernel call.  :func:`dense_jacobian` differentiates the *whole* map column by
column and is the independent check used by the tests.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .mesh import Mesh

__all__ = ["Discretization", "COMPLEX_STEP"]

#: imaginary step of the complex-step derivatives (any tiny value is exact to round-off)
COMPLEX_STEP = 1e-30
_NCOLOURS = 5  # band half-width 2


class Discretization:
    """The semi-discrete system ``dy/dt = rhs(y; Gamma, H_inf)`` on a mesh.

    Parameters
    ----------
    mesh : Mesh
        Radial mesh on ``xi`` in [0, 1].
    """

    def __init__(self, mesh: Mesh):
        self.mesh = mesh
        self.n = mesh.n
        self._f = mesh.faces
        self._fi = mesh.faces[1:-1, None]
        self._A = mesh.areas[:, None]
        self._dx = mesh.spacing[:, None]
        self._w = mesh.face_weights[:, None]
        self._h = mesh.last_gap
        self.weights = np.concatenate([2.0 * np.pi * mesh.areas, [0.0]])  # volume functional

    # ------------------------------------------------------------ kernel pieces
    # arrays have shape (n, k) (cells x batch); R has shape (k,)
    def meniscus_height(self, alpha, R, hinf):
        """``alpha_M`` at xi = 1 from the ghost-node slope condition, and the slope alpha_xi(1)."""
        L = np.log(R)
        h = self._h
        a_m = (L * alpha[-1] - h * R**2 * hinf) / (L - h)
        slope = (a_m - R**2 * hinf) / L
        return a_m, slope

    def meniscus_condition(self, alpha, R, gamma, hinf):
        """``(alpha_M, alpha_xi(1))`` of the meniscus closure; the gap-controlled one here.

        Hook for other boundary conditions at the meniscus (force control,
        :mod:`.force_control`, overrides it); the default ignores ``gamma``.
        """
        return self.meniscus_height(alpha, R, hinf)

    def pressure(self, alpha, R, gamma, hinf):
        """Cell pressures ``Phat_i`` (eq. for Phat in ``Ap:Numerics``), ``alpha_M`` and slope."""
        a_m, slope = self.meniscus_condition(alpha, R, gamma, hinf)
        flux = np.empty((self.n + 1,) + alpha.shape[1:], dtype=np.result_type(alpha, R))
        flux[0] = 0.0
        flux[1:-1] = self._fi * (alpha[1:] - alpha[:-1]) / self._dx
        flux[-1] = slope  # faces[-1] == 1
        lap = (flux[1:] - flux[:-1]) / self._A
        return -lap / (gamma * R**4), a_m, slope

    def meniscus_speed(self, P, a_m, R):
        """``Rdot_M`` from ``eq:BCmeniscus`` with the meniscus pressure ``-2/H_M``."""
        p_m = -2.0 * R**2 / a_m
        return -(a_m**2 / R**5) * (p_m - P[-1]) / self._h

    def cell_rates(self, alpha, R, rdot, P):
        """``d alpha_i / dt`` from the face fluxes (zero total flux at both ends)."""
        a_f = (1.0 - self._w) * alpha[:-1] + self._w * alpha[1:]
        q = (-(a_f**3) / R**6 * (P[1:] - P[:-1]) / self._dx - self._fi * a_f * rdot / R)
        flux = np.zeros((self.n + 1,) + q.shape[1:], dtype=q.dtype)
        flux[1:-1] = self._fi * q
        return -(flux[1:] - flux[:-1]) / self._A

    # ------------------------------------------------------------ public maps
    def split(self, y):
        """``(alpha[:, None], R[None])`` views of a state vector (or a batch (n+1, k))."""
        y = np.asarray(y)
        if y.ndim == 1:
            y = y[:, None]
        return y[: self.n], y[self.n]

    def rhs(self, y, gamma, hinf):
        """Right-hand side ``dy/dt`` of the semi-discrete system, same shape as ``y``."""
        alpha, R = self.split(y)
        P, a_m, _ = self.pressure(alpha, R, gamma, hinf)
        rdot = self.meniscus_speed(P, a_m, R)
        out = np.concatenate([self.cell_rates(alpha, R, rdot, P), rdot[None]], axis=0)
        return out[:, 0] if np.ndim(y) == 1 else out

    def jacobian(self, y, gamma, hinf) -> sp.csc_matrix:
        """Exact sparse Jacobian ``d rhs / dy``: band + R_M column + rank-one border."""
        n, hstep = self.n, COMPLEX_STEP
        y = np.asarray(y, dtype=float)
        ncol = _NCOLOURS + 2
        Y = np.repeat(y[:, None], ncol, axis=1).astype(complex)
        cols = np.arange(n)
        Y[cols, cols % _NCOLOURS] += 1j * hstep
        Y[n, _NCOLOURS] += 1j * hstep
        alpha, R = Y[:n], Y[n]
        P, a_m, _ = self.pressure(alpha, R, gamma, hinf)
        rdot_b = self.meniscus_speed(P, a_m, R)
        rdot0 = rdot_b[-1].real
        rdot = np.full(ncol, rdot0, dtype=complex)
        rdot[-1] += 1j * hstep
        D = self.cell_rates(alpha, R, rdot, P).imag / hstep  # (n, ncol)
        dK = rdot_b.imag / hstep
        # banded part at frozen Rdot
        rows, colsj, vals = [], [], []
        i = np.arange(n)
        for off in range(-2, 3):
            j = i + off
            ok = (j >= 0) & (j < n)
            rows.append(i[ok]); colsj.append(j[ok]); vals.append(D[i[ok], j[ok] % _NCOLOURS])
        # dense R_M column at frozen Rdot
        rows.append(i); colsj.append(np.full(n, n)); vals.append(D[:, _NCOLOURS])
        # rank-one border u v^T, v = grad Rdot (alpha_{n-2}, alpha_{n-1}, R_M)
        u = np.concatenate([D[:, -1], [1.0]])
        vj = np.array([n - 2, n - 1, n])
        vv = np.array([dK[(n - 2) % _NCOLOURS], dK[(n - 1) % _NCOLOURS], dK[_NCOLOURS]])
        for jj, vval in zip(vj, vv):
            rows.append(np.arange(n + 1)); colsj.append(np.full(n + 1, jj)); vals.append(u * vval)
        J = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(colsj))),
                          shape=(n + 1, n + 1))
        return J.tocsc()

    def dense_jacobian(self, y, gamma, hinf) -> np.ndarray:
        """Dense complex-step Jacobian of :meth:`rhs`, one column per unknown (for tests)."""
        y = np.asarray(y, dtype=float)
        m = y.size
        Y = np.repeat(y[:, None], m, axis=1).astype(complex)
        Y[np.arange(m), np.arange(m)] += 1j * COMPLEX_STEP
        return self.rhs(Y, gamma, hinf).imag / COMPLEX_STEP

    # ------------------------------------------------------------ diagnostics
    def hinf_of(self, y, gamma, hinf) -> float:
        """Clamp height of state ``y``: under gap control it is the control itself.

        (:class:`~.force_control.LoadDiscretization` computes it from the state.)
        """
        return float(hinf)

    def rebuilt(self, mesh: Mesh) -> "Discretization":
        """The same closure on another mesh (after a remesh)."""
        return type(self)(mesh)

    def volume(self, y):
        """Drop volume ``2 pi sum(A_i alpha_i)`` (``eq:VolND``); 1 for a valid state."""
        return float(self.weights @ np.asarray(y, dtype=float))

    def diagnostics(self, y, gamma, hinf) -> dict:
        """Force, meniscus data and gaps of a state (scalars)."""
        alpha, R = self.split(np.asarray(y, dtype=float))
        P, a_m, slope = self.pressure(alpha, R, gamma, hinf)
        R = float(R[0]); a_m = float(a_m[0])
        h_m = a_m / R**2
        return {
            "force": float(force_from_meniscus(h_m, R, gamma, hinf)),
            "force_pressure": float(-2.0 * np.pi * R**2 * (self._A[:, 0] @ P[:, 0])),
            "r_m": R,
            "h_m": h_m,
            "h_center": float(alpha[0, 0]) / R**2,
            "h_min": float(min(alpha[:, 0].min(), a_m)) / R**2,
            "volume": self.volume(y),
        }

    def profile(self, y):
        """Node positions ``R = R_M xi`` and heights ``H = alpha/R_M^2`` (plus the meniscus)."""
        alpha, R = self.split(np.asarray(y, dtype=float))
        return self.mesh.nodes * R[0], alpha[:, 0] / R[0] ** 2

    def flat_state(self, hinf):
        """The flat start ``H = H_inf``, ``R_M = 1/sqrt(pi H_inf)`` (volume exactly 1)."""
        R0 = 1.0 / np.sqrt(np.pi * hinf)
        return np.concatenate([np.full(self.n, R0**2 * hinf), [R0]])

    def state_from_profile(self, r_m, profile, *, floor=0.0):
        """State whose cells hold the averages of ``profile(R)`` on ``0 < R < r_m``.

        ``alpha`` is floored at ``floor * R_M^2`` (for contacting profiles) and rescaled so the
        discrete volume is exactly 1.
        """
        alpha = r_m**2 * self.mesh.cell_average(lambda x: profile(r_m * x))
        alpha = np.maximum(alpha, floor * r_m**2)
        y = np.concatenate([alpha, [r_m]])
        y[: self.n] /= self.volume(y)
        return y


def force_from_meniscus(h_m, r_m, gamma, hinf):
    """Adhesion force ``F = (2 pi / Gamma)(H_M - H_inf)/log R_M`` (``eq:AdhesForce``)."""
    return 2.0 * np.pi / gamma * (h_m - hinf) / np.log(r_m)
