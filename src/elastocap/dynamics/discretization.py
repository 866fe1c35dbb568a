"""Conservative finite-volume discretisation of the lubrication model (appendix ``Ap:Numerics``).

Model.  The thin-film equation ``eq:PDE`` with the pressure of the membrane's normal stress
balance, including the disjoining pressure ``Pi(H)`` of a :class:`~elastocap.contact.ContactModel`
(zero for the paper's sharp model),

    dH/dt = (1/R) d/dR (R H^3 dP/dR),      P = -(1/Gamma) lap H - Pi(H),

on the wetted disc ``0 < R < R_M(t)`` with the meniscus conditions ``eq:BCsymm``-``eq:BCmeniscus``:
symmetry at ``R = 0``, the liquid pressure ``P = -2/H_M`` at the meniscus, the slope of the dry
log profile ``H'(R_M) = (H_M - H_inf)/(R_M log R_M)`` and ``dR_M/dt = -H_M^2 dP/dR(R_M)``.

Variables.  The domain is fixed, ``xi = R/R_M`` in [0, 1], and the unknowns are

    d_i = (H_ref - H_i) / Gamma_ref       (cells i = 0 .. n-1),

the *deflection* of the membrane below a reference height, scaled by a reference deformability
(``H_ref = H_inf(t)`` under gap control, a constant under force control; ``Gamma_ref`` is the
deformability at the start).  Carrying the deflection instead of the gap keeps every digit of
the quantities that matter when the membrane barely deforms: the pressure ``(Gamma_ref/Gamma)
lap_xi(d)/S`` and the force ``F = (2 pi/Gamma)(H_M - H_inf)/log R_M = -(2 pi Gamma_ref/Gamma)
d_M / log R_M`` (``eq:AdhesForce``) are computed without the cancellation of
``H_M - H_inf`` that loses all digits as ``Gamma -> 0`` or ``H_inf -> infinity``.  The gap
itself, ``H_i = H_ref - Gamma_ref d_i``, stays accurate to ``1e-16 H_ref`` absolutely, which is
ample for films down to ``1e-10 H_ref``.

Scheme.  ``beta = S d`` obeys a conservation law in the moving frame,

    d(beta)/dt + (1/xi) d/dxi (xi Qb) = S Hdot_ref / Gamma_ref,
    Qb = -xi beta Rdot_M/R_M + H^3 dP/dxi / Gamma_ref,

with zero flux at ``xi = 0`` and, at the meniscus face, the flux ``-R_M Rdot_M H_ref/Gamma_ref``
that the kinematic condition ``eq:BCmeniscus`` implies (the flux of the gap variable vanishes
there); the cell rates of ``d`` follow as ``d_i' = (beta_i' - S' d_i)/S``, ``S = R_M^2``.  The
volume ``2 pi int R H dR = pi S (H_ref - 2 Gamma_ref sum(A_i d_i))`` (``eq:VolND``) is therefore an
exact invariant of the semi-discrete system, and ``S`` is *not* an unknown: it is eliminated exactly
by the volume constraint,

    S(d) = 1 / (pi (H_ref - 2 Gamma_ref sum(A_i d_i))),

while the kinematic condition gives the meniscus speed ``S'`` that enters the moving-frame flux
(it equals ``dS(d)/dt`` identically).  Carrying ``S`` as an unknown beside a conserved volume leaves
a neutral mode in the Jacobian whose computed eigenvalue is round-off of entries up to ~1e16 (at
H_inf = 50 it came out anywhere in +-1e3): with the large steps of a settled run, ``I - c J`` then
turns singular at random (the "Factor is exactly singular" of large H_inf) or the Newton iteration
diverges.  Eliminating ``S`` removes the mode and makes the volume exact by construction.  This is
the scheme of the paper's gap variable
``alpha = R_M^2 H`` (cell averages on a :class:`~.mesh.Mesh`, ghost node mirrored about ``xi = 1``
carrying the slope condition, meniscus pressure ``-2/H_M`` at the boundary face), rewritten
exactly in the deflection: ``alpha_i = S (H_ref - Gamma_ref d_i)`` face by face.

Why ``d`` and not the conserved ``beta``: a change of ``S`` at fixed gaps changes every ``beta_i``
by ``~H_ref/Gamma_ref`` but no ``d_i``, so with ``beta`` as unknowns every cell is strongly coupled
to the meniscus motion and the Newton corrections of the thin neck cells (whose tolerance is set
by their small gap) depend on a cancellation that a Jacobian from an earlier step no longer
achieves: measured at Gamma = 100, H_inf = 5, Newton with the previous step's Jacobian failed in
57 % of the steps.  In ``d`` the coupling is ``xi d_xi Rdot/R``, small where the gap is small.

Jacobian.  Every cell depends on ``S`` (a dense function of ``d``) and, through the moving-frame
flux, on ``Sdot``, which depends on ``d_{n-2}, d_{n-1}, S``: the Jacobian is a pentadiagonal block
plus a rank-two border, ``J = B + g w^T + u vt^T`` with ``g = dG/dS``, ``w = dS/dd`` (dense,
``2 pi Gamma_ref A_j S^2``), ``u = dG/dSdot`` and ``vt = dSdot/dd + (dSdot/dS) w``.  The pieces are
computed exactly (to round-off) by complex-step differentiation of the kernel at frozen ``S`` and
``Sdot`` -- five colours for the band, one column for ``S``, one for ``Sdot``, seven complex columns
in one vectorised call -- and kept in this structure (:class:`BorderedJacobian`), so that the
Newton matrix ``I - c J`` is solved by a banded LU and the Woodbury formula in O(n).
:meth:`Discretization.dense_jacobian` differentiates the whole map column by column, the
independent check of the tests.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

from ..physics import PAPER, Physics
from .compiled_closure import CompiledMembrane
from .kernels import border_kernel, cell_rates_kernel, jacobian_columns
from .linsolve import BandFactor, BorderedFactor, structured_factor  # noqa: F401 (BandFactor re-exported)
from .mesh import Mesh
from .newton_kernel import (
    error_magnitude_kernel,
    membrane_jacobian,
    membrane_jacobian_at_frame,
    membrane_rates,
    state_summary,
)

__all__ = ["Discretization", "BorderedJacobian", "ControlValues", "COMPLEX_STEP", "force_from_meniscus"]

#: imaginary step of the complex-step derivatives (any tiny value is exact to round-off)
COMPLEX_STEP = 1e-30
_NCOLOURS = 5  # band half-width 2
_KL = _KU = 2


class ControlValues(NamedTuple):
    """The controls at one instant: ``Gamma(t)``, the closure's control ``c(t)`` (``H_inf`` under
    gap control, the load ``L`` under force control) and its rate ``dc/dt``."""

    gamma: float
    control: float
    rate: float = 0.0


class Discretization(CompiledMembrane):
    """The semi-discrete system ``dy/dt = rhs(y; controls)`` on a mesh (module docstring).

    Parameters
    ----------
    mesh : Mesh
        Radial mesh on ``xi`` in [0, 1].
    gamma_ref : float
        ``Gamma_ref`` of the deflection variable (the deformability at the start).
    physics : Physics
        Film, adhesion and sheet (:class:`elastocap.physics.Physics`); the default is the
        paper's model.  ``contact`` is its film law (:class:`~elastocap.contact.ContactModel`).
    """

    #: True for closures that carry the sheet's bending term (:mod:`.bending`); this one is the
    #: membrane's and refuses a physics with ``bending > 0`` rather than ignore it
    supports_bending = False

    @staticmethod
    def newton_factor(jac, c: float):
        """The factor of ``I - c J`` the integrator uses (:func:`.linsolve.structured_factor`:
        compiled banded LU plus Woodbury on the border)."""
        return structured_factor(jac, c)

    def __init__(self, mesh: Mesh, gamma_ref: float = 1.0, physics: Physics = PAPER):
        if not physics.membrane and not self.supports_bending:
            raise ValueError(
                "`physics.bending` > 0 needs the bending closure (elastocap.dynamics.bending.BendingDiscretization)."
            )
        self.mesh = mesh
        self.n = mesh.n
        self.gamma_ref = float(gamma_ref)
        self.physics = physics
        contact = self.contact = physics.contact
        self._fi = mesh.faces[1:-1, None]
        self._A = mesh.areas[:, None]
        self._dx = mesh.spacing[:, None]
        self._w = mesh.face_weights[:, None]
        self._h = mesh.last_gap
        self._areas = mesh.areas
        # 1-D copies for the real right-hand side (the hot path of the integrator)
        self._grad1 = mesh.faces[1:-1] / mesh.spacing  # f_{i+1/2} / dx
        self._inv_a1 = 1.0 / mesh.areas
        self._w1 = mesh.face_weights
        self._fi1 = mesh.faces[1:-1]
        self._flux_q = mesh.faces[1:-1] / (mesh.spacing * self.gamma_ref)
        self._pressure_free = contact.sharp
        # disjoining pressure coefficients for the compiled kernels: Pi = x^3 (A/eps x^6 - B/eps)
        self._film = (contact.film, *contact.kernel_coefficients)

    # ------------------------------------------------------------ closure hooks
    def reference(self, at: ControlValues):
        """``(H_ref, dH_ref/dt)`` of the deflection variable: the clamp height under gap control."""
        return at.control, at.rate

    def meniscus_condition(self, d_last, R, at: ControlValues, href):
        """``(d_M, d_xi(1))`` from the last cell's deflection ``d_last`` and ``R = R_M``: the
        ghost-node meniscus value and slope of the deflection (scalars or arrays, real or complex).

        Gap control: ``H'(R_M) = (H_M - H_inf)/(R_M log R_M)`` reads ``d_xi(1) = d_M / log R_M``,
        and the ghost node ``d_M = d_{n-1} + (1 - xi_{n-1}) d_xi(1)`` gives ``d_M`` in closed form.
        Force control (:mod:`.force_control`) overrides this hook.
        """
        L = np.log(R)
        d_m = L * d_last / (L - self._h)
        return d_m, d_m / L

    def hinf_of(self, y, at: ControlValues) -> float:
        """Clamp height of state ``y``: under gap control it is the control itself."""
        return float(at.control)

    def rebuilt(self, mesh: Mesh) -> "Discretization":
        """The same closure, frame and physics on another mesh (after a remesh)."""
        return type(self)(mesh, self.gamma_ref, self.physics)

    def adapted_mesh(self, y, at: ControlValues, heights, h_m, follow=False) -> Mesh | None:
        """The mesh the solver remeshes state ``y`` onto, or ``None`` to keep the current one:
        the sealed meniscus grading (:func:`.remesh.seal_mesh`) and, with adhesion, the refinement
        at the edge of the adhered region (:func:`.edge_remesh.edge_mesh`), else a refined closing neck
        (:func:`.remesh.neck_mesh`, or :func:`.remesh.follow_mesh` at the scheduled times).
        ``heights`` and ``h_m`` are the state's cell gaps and meniscus height."""
        from .edge_remesh import edge_mesh
        from .remesh import follow_mesh, neck_mesh, seal_mesh

        adhesive = self.physics.adhesion > 0.0
        following = adhesive and (self.mesh.spec or {}).get("edge") is not None
        new = seal_mesh(self.mesh, heights, h_m, self.physics.film, keep_sealed=following)
        if adhesive:  # the edge of the adhered region (.edge_remesh)
            r_m = float(np.sqrt(self.meniscus_area(np.asarray(y, dtype=float), at)))
            new = edge_mesh(self.mesh, heights, self.physics.film, self.physics.adhesion, at.gamma, r_m, onto=new)
        if new is None:
            new = (follow_mesh if follow else neck_mesh)(self.mesh, heights, h_m)
        return new

    # ------------------------------------------------------------ kernel pieces
    # arrays have shape (n, k) (cells x batch); S and R have shape (k,)
    def meniscus_area(self, d, at: ControlValues):
        """``S = R_M^2`` of deflections ``d`` from the volume constraint (module docstring)."""
        href, _ = self.reference(at)
        return 1.0 / (np.pi * (href - 2.0 * self.gamma_ref * (self._areas @ d)))

    def fields(self, d, at: ControlValues, S=None):
        """Gaps, pressures and meniscus data of a (batch of) state(s); ``S`` frozen if given."""
        if S is None:
            S = self.meniscus_area(d, at)
        R = np.sqrt(S)
        href, _ = self.reference(at)
        g = self.gamma_ref
        H = href - g * d
        d_m, slope = self.meniscus_condition(d[-1], R, at, href)
        flux = np.empty((self.n + 1,) + d.shape[1:], dtype=np.result_type(d, S))
        flux[0] = 0.0
        flux[1:-1] = self._fi * (d[1:] - d[:-1]) / self._dx
        flux[-1] = slope  # faces[-1] == 1
        lap = (flux[1:] - flux[:-1]) / self._A
        P = (g / at.gamma) * lap / S - self.contact.disjoining_pressure(H)
        return S, H, d_m, href - g * d_m, P, R

    def meniscus_rate(self, P, h_m):
        """``dS/dt = 2 R_M dR_M/dt`` from ``eq:BCmeniscus`` with the liquid pressure ``-2/H_M``."""
        return -2.0 * h_m**2 * (-2.0 / h_m - P[-1]) / self._h

    def cell_rates(self, d, H, S, sdot, P, at: ControlValues):
        """``d d_i / dt`` from the face fluxes of ``beta = S d`` (module docstring)."""
        href, hrate = self.reference(at)
        g = self.gamma_ref
        w = self._w
        h_f = (1.0 - w) * H[:-1] + w * H[1:]
        d_f = (1.0 - w) * d[:-1] + w * d[1:]
        q = -0.5 * self._fi * d_f * sdot + h_f**3 * (P[1:] - P[:-1]) / (self._dx * g)
        flux = np.empty((self.n + 1,) + q.shape[1:], dtype=q.dtype)
        flux[0] = 0.0
        flux[1:-1] = self._fi * q
        flux[-1] = -0.5 * sdot * href / g
        beta_rate = -(flux[1:] - flux[:-1]) / self._A + S * (hrate / g)
        return (beta_rate - sdot * d) / S

    # ------------------------------------------------------------ public maps
    def _kernel_args(self, at, href, hrate):
        film, a_eps, b_eps = self._film
        return (
            href,
            hrate,
            self.gamma_ref,
            at.gamma,
            self._grad1,
            self._inv_a1,
            self._w1,
            self._fi1,
            self._flux_q,
            self._h,
            a_eps,
            b_eps,
            film,
        )

    def _rhs_real(self, d, at: ControlValues):
        """``(rates, S, Sdot)`` of one real state by the compiled kernel (:mod:`.kernels`); the
        arithmetic of :meth:`fields` and :meth:`cell_rates`."""
        rate = np.empty(self.n)
        res = self.compiled_arguments(at)
        if res is not None:
            S, sdot = membrane_rates(np.ascontiguousarray(d, dtype=float), *res, rate)
            return rate, S, sdot
        href, hrate = self.reference(at)
        S = 1.0 / (np.pi * (href - 2.0 * self.gamma_ref * (self._areas @ d)))
        d_m, slope = self.meniscus_condition(d[-1], np.sqrt(S), at, href)  # nan for a bad iterate
        sdot = cell_rates_kernel(d, S, float(d_m), float(slope), np.nan, *self._kernel_args(at, href, hrate), rate)
        return rate, S, sdot

    def rhs(self, y, at: ControlValues):
        """Right-hand side ``dd/dt`` of the semi-discrete system, same shape as ``y``."""
        y = np.asarray(y)
        if y.ndim == 1 and y.dtype == float:
            return self._rhs_real(y, at)[0]
        Y = y[:, None] if y.ndim == 1 else y
        S, H, _, h_m, P, _ = self.fields(Y, at)
        sdot = self.meniscus_rate(P, h_m)
        out = self.cell_rates(Y, H, S, sdot, P, at)
        return out[:, 0] if y.ndim == 1 else out

    def meniscus_height(self, y, at: ControlValues) -> float:
        """``H_M`` of a state (the ghost-node value of the closure)."""
        d = np.asarray(y, dtype=float)
        href, _ = self.reference(at)
        d_m, _ = self.meniscus_condition(d[-1], np.sqrt(self.meniscus_area(d, at)), at, href)
        return float(href - self.gamma_ref * d_m)

    def meniscus_speed(self, y, at: ControlValues):
        """``(S, dS/dt)`` of a state: the meniscus radius squared and its kinematic rate."""
        _, S, sdot = self._rhs_real(np.asarray(y, dtype=float), at)
        return float(S), float(sdot)

    def jacobian(self, y, at: ControlValues, frame: float | None = None) -> "BorderedJacobian":
        """Exact Jacobian ``d rhs / dd`` in its structure: band + rank-two border.

        Seven complex-step columns at frozen ``S`` and ``Sdot`` (:func:`.kernels.jacobian_columns`):
        five colours for the band, the ``S`` column, the ``Sdot`` column.  ``frame``: the frame
        speed the band and the ``S`` column are taken at instead of the kinematic ``Sdot`` of
        ``y`` (the integrator's Newton matrix,
        :func:`.newton_kernel.membrane_jacobian_at_frame`); ``None``: the exact Jacobian.
        """
        n, eps = self.n, COMPLEX_STEP
        y = np.ascontiguousarray(y, dtype=float)
        res = self.compiled_arguments(at)
        if res is not None:  # the same in one compiled call
            band, U, V = np.empty((2 * _KL + 1, n)), np.empty((n, 2)), np.empty((n, 2))
            if frame is None:
                membrane_jacobian(y, eps, _NCOLOURS, res, band, U, V)
            else:
                membrane_jacobian_at_frame(y, float(frame), eps, _NCOLOURS, res, band, U, V)
            return BorderedJacobian(band, U, V)
        href, hrate = self.reference(at)
        S0 = self.meniscus_area(y, at)
        ncol = _NCOLOURS + 2
        last = np.full(ncol, y[-1], dtype=complex)
        last[(n - 1) % _NCOLOURS] += 1j * eps
        Sb = np.full(ncol, S0, dtype=complex)
        Sb[_NCOLOURS] += 1j * eps
        d_m, slope = self.meniscus_condition(last, np.sqrt(Sb), at, href)
        args = self._kernel_args(at, href, hrate)
        sdot0 = self._rhs_real(y, at)[2] if frame is None else float(frame)
        band = np.empty((2 * _KL + 1, n))
        D = np.empty((n, ncol))
        dK = np.empty(ncol)
        jacobian_columns(
            y,
            S0,
            np.asarray(d_m, dtype=complex),
            np.asarray(slope, dtype=complex) + 0j,
            sdot0,
            eps,
            _NCOLOURS,
            *args,
            band,
            D,
            dK,
        )
        w = self._area_gradient(S0)
        vt = dK[_NCOLOURS] * w
        vt[n - 2] += dK[(n - 2) % _NCOLOURS]
        vt[n - 1] += dK[(n - 1) % _NCOLOURS]
        U, V = np.empty((n, 2)), np.empty((n, 2))
        U[:, 0], U[:, 1], V[:, 0], V[:, 1] = D[:, _NCOLOURS], D[:, -1], w, vt
        return BorderedJacobian(band, U, V)

    def _area_gradient(self, S):
        """``dS/dd_j = 2 pi Gamma_ref A_j S^2`` (from :meth:`meniscus_area`)."""
        return (2.0 * np.pi * self.gamma_ref * S * S) * self._areas

    def border(self, y, at: ControlValues, jac: "BorderedJacobian") -> "BorderedJacobian":
        """``jac`` with its rank-two border recomputed exactly at ``y``, the band kept.

        The border carries the stiff, fast-changing meniscus coupling.  It is assembled from its
        closed form (:func:`.kernels.border_kernel`; ``dSdot`` is the complex-step gradient of the
        scalar meniscus rate on the last two cells), at the cost of a few right-hand sides, so
        the Newton iteration can keep the banded part of an earlier step (:mod:`.bdf`).
        """
        n, eps = self.n, COMPLEX_STEP
        d = np.asarray(y, dtype=float)
        href, hrate = self.reference(at)
        rate, S, sdot = self._rhs_real(d, at)
        R = np.sqrt(S)
        _, slope_c = self.meniscus_condition(complex(d[-1]), complex(R, 0.5 * eps / R), at, href)
        U, V = np.empty((n, 2)), np.empty((n, 2))
        border_kernel(
            d,
            S,
            rate,
            slope_c.real,
            slope_c.imag / eps,
            href,
            hrate,
            self.gamma_ref,
            at.gamma,
            self._grad1,
            self._inv_a1,
            self._w1,
            self._fi1,
            self._flux_q,
            U[:, 0],
            U[:, 1],
        )
        dk2, dk1, dks = self._tail_rate_gradient(d[-2], d[-1], S, at, href)
        V[:, 0] = self._area_gradient(S)
        V[:, 1] = dks * V[:, 0]
        V[n - 2, 1] += dk2
        V[n - 1, 1] += dk1
        return BorderedJacobian(jac.band, U, V)

    def _tail_rate_gradient(self, d2, d1, S, at, href):
        """``dSdot/d(d_{n-2}, d_{n-1}, S)`` by complex step on the last two cells (scalars)."""
        eps, g = COMPLEX_STEP, self.gamma_ref
        grad, inv_a, h = self._grad1[-1], self._inv_a1[-1], self._h
        film = self.contact

        def rate(a, b, s):
            d_m, slope = self.meniscus_condition(b, s**0.5, at, href)
            p = (g / at.gamma) * (slope - grad * (b - a)) * inv_a / s
            if not film.sharp:
                p = p - film.disjoining_pressure(href - g * b)
            h_m = href - g * d_m
            return -2.0 * h_m * h_m * (-2.0 / h_m - p) / h

        step = 1j * eps
        return (rate(d2 + step, d1, S).imag / eps, rate(d2, d1 + step, S).imag / eps, rate(d2, d1, S + step).imag / eps)

    def dense_jacobian(self, y, at: ControlValues) -> np.ndarray:
        """Dense complex-step Jacobian of :meth:`rhs`, one column per unknown (for tests)."""
        y = np.asarray(y, dtype=float)
        m = y.size
        Y = np.repeat(y[:, None], m, axis=1).astype(complex)
        Y[np.arange(m), np.arange(m)] += 1j * COMPLEX_STEP
        return self.rhs(Y, at).imag / COMPLEX_STEP

    # ------------------------------------------------------------ states
    def volume(self, y, at: ControlValues) -> float:
        """Drop volume ``2 pi R_M^2 sum(A_i H_i)`` of a state, from its gaps (1 to round-off)."""
        d = np.asarray(y, dtype=float)
        return float(2.0 * np.pi * self.meniscus_area(d, at) * (self._areas @ self.gaps(d, at)))

    def gaps(self, y, at: ControlValues) -> np.ndarray:
        """Cell gaps ``H_i`` of a state."""
        href, _ = self.reference(at)
        return href - self.gamma_ref * np.asarray(y, dtype=float)

    def error_magnitude(self, y, at: ControlValues) -> np.ndarray:
        """Per-unknown magnitude that the relative tolerance applies to.

        ``min(max_j |d_j|, H_i / Gamma_ref)``: the deflection relative to its largest value (so
        that the force, which is the deflection at the meniscus, keeps ``rtol`` relative accuracy
        from the first instant of the flat start, while the exponentially small tail of the
        initial meniscus layer does not set the step) and the gap where that is smaller (a thin
        film or neck, whose flux ~H^3 needs the gap to relative accuracy).  Measured on the flat
        starts of Gamma = 1, 100, 1000, 1e4: against relative control of every cell's deflection
        this halves the steps to t = 1e-2 at the same force error (~1e-6 at rtol = 1e-6).
        """
        d = np.ascontiguousarray(y, dtype=float)
        out = np.empty(d.shape[0])
        error_magnitude_kernel(d, float(self.reference(at)[0]), self.gamma_ref, out)
        return out

    def state(self, at: ControlValues, *, heights=None, deflection=None, hinf=None):
        """State of cell gaps ``heights`` -- or, keeping every digit of a small deflection, of
        cell deflections ``deflection = hinf - H``.  (``R_M`` follows from the volume.)"""
        href, _ = self.reference(at)
        if deflection is not None:
            return (np.asarray(deflection, dtype=float) + (href - hinf)) / self.gamma_ref
        return (href - np.asarray(heights, dtype=float)) / self.gamma_ref

    def transferred_state(self, at: ControlValues, heights) -> np.ndarray:
        """The state the solver restarts from after remapping cell gaps ``heights`` onto this
        closure's mesh (:mod:`.remesh`): for the membrane, the state of those gaps."""
        return self.state(at, heights=heights)

    def flat_state(self, at: ControlValues):
        """The flat start ``H = H_inf``, ``R_M = 1/sqrt(pi H_inf)`` (volume exactly 1)."""
        return np.zeros(self.n)

    def state_from_profile(self, r_m, profile, at: ControlValues, *, floor=0.0):
        """State whose cells hold the averages of ``profile(R)`` on ``0 < R < r_m``.

        Gaps are floored at ``floor`` (for contacting profiles) and scaled so that the discrete
        volume with meniscus radius ``r_m`` is exactly 1 (a multiplicative change of the gap keeps
        it positive).
        """
        heights = self.mesh.cell_average(lambda x: profile(r_m * x))
        heights = np.maximum(heights, floor)
        heights = heights / (2.0 * np.pi * r_m**2 * (self.mesh.areas @ heights))
        return self.state(at, heights=heights)

    # ------------------------------------------------------------ diagnostics
    def diagnostics(self, y, at: ControlValues) -> dict:
        """Force, meniscus data and gaps of a state (scalars).

        ``force_pressure`` integrates the curvature pressure ``P + Pi(H) = (Gamma_ref/Gamma)
        lap_xi(d)/S`` of :meth:`fields` (here on the 1-D state: the solver asks at every output).
        """
        d = np.ascontiguousarray(y, dtype=float)
        g = self.gamma_ref
        href, _ = self.reference(at)
        # the sums of the volume by numpy's dot (its blocked accumulation keeps them to ~1e-15)
        S = float(self.meniscus_area(d, at))
        vol = float(self._areas @ (href - g * d))
        res = self.compiled_arguments(at)
        if res is not None:  # one compiled pass (newton_kernel.state_summary)
            d_m, h_min, h_center, curv = state_summary(d, S, *res)
        else:
            d_m, h_min, h_center, curv = self._summary(d, S, at, href)
        r = float(np.sqrt(S))  # NaN, not an exception, for a state without a meniscus
        hinf = self.hinf_of(y, at)
        # (2 pi/Gamma)(H_M - H_inf)/log R_M with H_M - H_inf = (href - hinf) - Gamma_ref d_M
        deflection_m = g * float(d_m) - (href - hinf)
        return {
            "force": float(-2.0 * np.pi / at.gamma * deflection_m / np.log(r)),
            "force_pressure": float(-2.0 * np.pi * S * curv),
            "r_m": r,
            "h_m": float(href - g * d_m),
            "h_center": float(h_center),
            "h_min": float(h_min),
            "volume": float(2.0 * np.pi * S * vol),
            "hinf": hinf,
        }

    def _summary(self, d, S, at, href):
        """:func:`.newton_kernel.state_summary` in numpy, for closures without a compiled form."""
        g = self.gamma_ref
        d_m, slope = self.meniscus_condition(d[-1], np.sqrt(S), at, href)
        H = href - g * d
        flux = np.empty(self.n + 1)
        flux[0] = 0.0
        flux[1:-1] = self._grad1 * np.diff(d)
        flux[-1] = slope  # faces[-1] == 1
        curvature = (g / at.gamma) * np.diff(flux) * self._inv_a1 / S
        h_min = min(float(H.min()), float(href - g * d_m))
        return float(d_m), h_min, float(H[0]), float(self._areas @ curvature)

    def profile(self, y, at: ControlValues):
        """Node positions ``R = R_M xi`` and heights ``H`` (cell values)."""
        d = np.asarray(y, dtype=float)
        return self.mesh.nodes * np.sqrt(self.meniscus_area(d, at)), self.gaps(d, at)


class BorderedJacobian:
    """``J = B + U V^T``: banded ``B`` plus a rank-two border (module docstring).

    Attributes
    ----------
    band : ndarray, shape (2 m + 1, n)
        ``band[m + k, i] = B[i, i + k]`` for ``k = -m .. m``; the half-width ``m`` is 2 for the
        membrane (pentadiagonal), 3 for the bending sheet (:mod:`.bending`).
    U, V : ndarray, shape (n, 2)
        ``U = [dG/dS, dG/dSdot]``, ``V = [dS/dd, dSdot/dd + (dSdot/dS) dS/dd]``.
    """

    def __init__(self, band, U, V):
        self.band, self.U, self.V = band, U, V
        self.n = band.shape[1]

    def toarray(self) -> np.ndarray:
        n = self.n
        half = self.band.shape[0] // 2
        J = np.zeros((n, n))
        i = np.arange(n)
        for k in range(-half, half + 1):
            j = i + k
            ok = (j >= 0) & (j < n)
            J[i[ok], j[ok]] = self.band[half + k, i[ok]]
        return J + self.U @ self.V.T

    def tosparse(self) -> sp.csc_matrix:
        return sp.csc_matrix(self.toarray())

    def factor(self, c: float) -> "BorderedFactor":
        """LU of ``I - c J`` (banded LAPACK factorisation plus Woodbury)."""
        return BorderedFactor(self, c)


def force_from_meniscus(h_m, r_m, gamma, hinf):
    """Adhesion force ``F = (2 pi / Gamma)(H_M - H_inf)/log R_M`` (``eq:AdhesForce``)."""
    return 2.0 * np.pi / gamma * (h_m - hinf) / np.log(r_m)
