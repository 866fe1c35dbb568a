"""The lubrication dynamics of a sheet with bending stiffness: the sixth-order scheme.

Model.  With ``beta = B/(T L^2)`` the liquid pressure on the wet disc ``0 < R < R_M(t)`` is

    P = -(1/Gamma)(lap H - beta lap^2 H) - Pi(H),      dH/dt = (1/R) d/dR (R H^3 dP/dR)

(``eq:PDE`` with the sheet's bending term), with symmetry at ``R = 0`` (``H' = (lap H)' = 0`` and
zero flux), the meniscus pressure ``P(R_M) = -2/H_M`` and the kinematic condition
``dR_M/dt = -H_M^2 dP/dR(R_M)`` (``eq:BCmeniscus``).  The dry annulus ``R_M < R < 1`` is the
quasi-static sheet of :mod:`.sheet`, joined with ``H, H', H'', H'''`` continuous; it supplies two
conditions at ``R_M`` in place of the membrane's slope condition (:class:`~.sheet.DryAnnulus`).
The force is the clamp's, ``F = (2 pi/Gamma)[H'(1) - beta (lap H)'(1)] = (2 pi/Gamma) R_M
(H' - beta (lap H)')(R_M)``: the vertical force is the same across the dry annulus.

Scheme.  The membrane's (:mod:`.discretization`): deflections ``d_i = (H_ref - H_i)/Gamma_ref``
at the nodes of a vertex-centred mesh in ``xi = R/R_M``, ``S = R_M^2`` eliminated by the volume
(so the volume is 1 to round-off by construction), ``beta = S d`` conserved with the moving-frame
flux, the meniscus pressure ``-2/H_M`` at the boundary face.  The pressure gains a second
finite-volume Laplacian: ``kappa_i = lap_xi(d)_i`` with face fluxes ``f (d_{i+1} - d_i)/dx``,
0 at ``xi = 0`` and the boundary slope ``s_d = d_xi(1)`` at ``xi = 1``; ``lambda_i =
lap_xi(kappa)_i`` likewise with 0 at ``xi = 0`` (symmetry) and ``s_k = kappa_xi(1)``, except that
the face between the central disc and the first annulus takes the difference of ``kappa`` as one
of cell averages (``xi_1^2 / (<xi^2>_1 - <xi^2>_0)`` times the plain gradient; without it the
central cell's pressure had an O(1) truncation error, 3.6e-4 relative, while the interior's is
O(h^2)); then

    P_i = (Gamma_ref / (Gamma S)) (kappa_i - (beta/S) lambda_i) - Pi(H_i).

The boundary data come from ghost values at the meniscus face, ``d_M = d_{n-1} + h s_d`` and
``kappa_M = kappa_{n-1} + h s_k`` (``h = 1 - xi_{n-1}``, half a cell), joined to the dry annulus:
under gap control ``(kappa_M, kappa'_M) = M (D_M, D'_M)`` (``H_ref = H_inf``, so ``D_M = -Gamma_ref
d_M``; in ``xi``: ``kappa^R = -Gamma_ref kappa/S``, ``d/dR = R_M^-1 d/dxi``), i.e.

    s_d [1/(A S) - m11 h - m12/R_M] + s_k h/S       = m11 d_{n-1} + q/(A S),
    s_d [-m21 h - m22/R_M]          + s_k /(S R_M)  = m21 d_{n-1},

with ``A`` the last cell's area, ``q = f_{n-3/2} (d_{n-1} - d_{n-2})/dx`` the flux into it
(:meth:`BendingDiscretization.boundary`); under force control the two conditions of
:meth:`~.sheet.DryAnnulus.load_relations` (:class:`BendingLoadDiscretization`).  ``beta = 0``
is the membrane's scheme (:class:`~.discretization.Discretization`, which is unchanged and is the
one used for a membrane).

Jacobian.  ``rhs_i`` depends on ``P_{i-1..i+1}``, ``P_i`` on ``kappa_{i-1..i+1}``, ``kappa_i`` on
``d_{i-1..i+1}``: the band has half-width 3 (seven colours); the boundary data depend on
``d_{n-2}, d_{n-1}, S`` and the kinematic rate on ``d_{n-3}, d_{n-2}, d_{n-1}, S``.  As for the
membrane, ``J = B + g w^T + u vt^T`` (:class:`~.discretization.BorderedJacobian`, its banded LU of
half-width 3 and the Woodbury formula), every piece by complex step at frozen ``S`` and ``Sdot``:
seven colours, the ``S`` column and the ``Sdot`` column, nine complex columns in one compiled call.

Integration.  Residual, Jacobian, factor (:class:`BendingFactor`) and the simplified Newton
iteration are compiled (:mod:`.bending_step`), and under constant controls the integrator's whole
step is one compiled call (:func:`.bdf_kernel.bdf_step`, :meth:`~BendingDiscretization.compiled_step_arguments`).
"""

from __future__ import annotations

import math

import numpy as np

from ..physics import Physics
from .bending_kernels import (
    bending_columns,
    bending_rates_kernel,
    gap_boundary,
    load_boundary,
    load_clamp_height,
)
from .bending_step import GAP, LOAD, sheet_factor, sheet_jacobian, sheet_newton, sheet_solve
from .discretization import COMPLEX_STEP, BorderedJacobian, ControlValues, Discretization
from .mesh import Mesh
from .sheet import DryAnnulus

__all__ = [
    "BendingDiscretization",
    "BendingLoadDiscretization",
    "BendingJacobian",
    "BendingFactor",
    "closure_class",
    "BAND_HALF_WIDTH",
]

#: band half-width of the bending scheme's Jacobian (module docstring)
BAND_HALF_WIDTH = 3
#: linearly implicit Euler steps that relax a remapped state (BendingDiscretization.transferred_state)
RELAX_STEPS = (1e-12, 1e-11, 1e-10)


class BendingDiscretization(Discretization):
    """The semi-discrete bending system ``dy/dt = rhs(y; controls)`` under gap control.

    Parameters as :class:`~.discretization.Discretization`; ``physics.bending > 0``.
    """

    supports_bending = True

    @staticmethod
    def newton_factor(jac, c: float):
        """The bending Jacobian's own factor (:class:`BendingFactor`: the membrane's Woodbury on
        the band loses every digit at this stiffness, see there)."""
        return jac.factor(c)

    def __init__(self, mesh: Mesh, gamma_ref: float = 1.0, physics: Physics = Physics(bending=1e-4)):
        if physics.membrane:
            raise ValueError(
                "`physics.bending` must be > 0 for a BendingDiscretization (use Discretization for the membrane)."
            )
        super().__init__(mesh, gamma_ref, physics)
        self.beta = physics.bending
        self.dry = DryAnnulus(physics.bending, physics.edge, physics.poisson_ratio)
        self._q_grad = float(self._grad1[-1])
        self._a_last = float(mesh.areas[-1])
        dry = self.dry  # constants of the compiled boundary (bending_kernels.gap_boundary)
        self._dry_args = (
            dry.ell,
            dry._big,
            dry._di1,
            dry._i0x,
            dry._k0x,
            dry._k1x,
            dry.e,
            dry.beta,
            self._a_last,
            self._h,
            self._q_grad,
        )
        # second Laplacian: the kappa_i are cell averages; the central disc's average sits lower
        # (in xi^2) than the annuli's, so its face gradient is taken between those averages
        f = mesh.faces
        avg = 0.5 * (f[1:3] ** 2 + f[:2] ** 2)  # cell averages of xi^2 over cells 0 and 1
        self._centre_factor = float(mesh.nodes[1] ** 2 / (avg[1] - avg[0]))
        self._grad2 = self._grad1.copy()
        self._grad2[0] *= self._centre_factor

    # ------------------------------------------------------------ closure hook
    def boundary(self, d2, d1, S, at: ControlValues, href):
        """``(d_M, s_d, s_k)``: ghost meniscus deflection and the boundary fluxes ``d_xi(1)``,
        ``kappa_xi(1)`` from the last two cells and ``S`` (module docstring); arrays or scalars,
        real or complex."""
        R = np.sqrt(S)
        m11, m12, m21, m22 = self.dry.gap_relations(R)
        a, h = self._a_last, self._h
        q = self._q_grad * (d1 - d2)
        a11 = 1.0 / (a * S) - m11 * h - m12 / R
        a12 = h / S
        a21 = -m21 * h - m22 / R
        a22 = 1.0 / (S * R)
        r1 = m11 * d1 + q / (a * S)
        r2 = m21 * d1
        det = a11 * a22 - a12 * a21
        s_d = (r1 * a22 - a12 * r2) / det
        s_k = (a11 * r2 - a21 * r1) / det
        return d1 + h * s_d, s_d, s_k

    def boundary_compiled(self, d2, d1, S, at: ControlValues):
        """:meth:`boundary` by the compiled kernel, for scalars (real, or complex for the
        complex step): the integrator's hot path (the numpy :meth:`boundary` is the reference)."""
        return gap_boundary(d2, d1, S, *self._dry_args)

    # ------------------------------------------------------------ kernel pieces
    def fields(self, d, at: ControlValues, S=None):
        """Gaps, pressures and meniscus data of a (batch of) state(s); ``S`` frozen if given."""
        if S is None:
            S = self.meniscus_area(d, at)
        R = np.sqrt(S)
        href, _ = self.reference(at)
        g = self.gamma_ref
        H = href - g * d
        d_m, s_d, s_k = self.boundary(d[-2], d[-1], S, at, href)
        kap = self._laplacian(d, s_d)
        lam = self._laplacian(kap, s_k, self._centre_factor)
        P = (g / at.gamma) * (kap - self.beta * lam / S) / S - self.contact.disjoining_pressure(H)
        return S, H, d_m, href - g * d_m, P, R

    def _laplacian(self, u, boundary_flux, centre_factor=1.0):
        """Finite-volume ``lap_xi`` of cell values ``u`` with zero flux at 0, ``boundary_flux`` at 1
        (the first interior face's flux times ``centre_factor``)."""
        flux = np.empty((self.n + 1,) + u.shape[1:], dtype=np.result_type(u, boundary_flux))
        flux[0] = 0.0
        flux[1:-1] = self._fi * (u[1:] - u[:-1]) / self._dx
        flux[1] = flux[1] * centre_factor
        flux[-1] = boundary_flux
        return (flux[1:] - flux[:-1]) / self._A

    def _kernel_args(self, at, href, hrate):
        film, a_eps, b_eps = self._film
        return (
            href,
            hrate,
            self.gamma_ref,
            at.gamma,
            self.beta,
            self._grad1,
            self._grad2,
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
        """``(rates, S, Sdot)`` of one real state by the compiled kernel."""
        href, hrate = self.reference(at)
        S = 1.0 / (np.pi * (href - 2.0 * self.gamma_ref * (self._areas @ d)))
        d_m, s_d, s_k = self.boundary_compiled(float(d[-2]), float(d[-1]), float(S), at)
        rate = np.empty(self.n)
        sdot = bending_rates_kernel(d, S, d_m, s_d, s_k, np.nan, *self._kernel_args(at, href, hrate), rate)
        return rate, S, sdot

    def meniscus_height(self, y, at: ControlValues) -> float:
        d = np.asarray(y, dtype=float)
        href, _ = self.reference(at)
        d_m, _, _ = self.boundary_compiled(float(d[-2]), float(d[-1]), float(self.meniscus_area(d, at)), at)
        return float(href - self.gamma_ref * d_m)

    # ------------------------------------------------------------ Jacobian
    def _columns(self, y, at, Z, Sc, sd):
        href, hrate = self.reference(at)
        ncol = Z.shape[1]
        meniscus = np.empty((3, ncol), dtype=complex)
        for k in range(ncol):
            meniscus[:, k] = self.boundary_compiled(Z[-2, k], Z[-1, k], Sc[k], at)
        D, dK = np.empty((self.n, ncol)), np.empty(ncol)
        bending_columns(
            Z, Sc, sd, meniscus[0], meniscus[1], meniscus[2], COMPLEX_STEP, *self._kernel_args(at, href, hrate), D, dK
        )
        return D, dK

    def jacobian(self, y, at: ControlValues) -> "BendingJacobian":
        """Exact Jacobian in its structure: band of half-width 3 + rank-two border (module
        docstring), by one compiled call (:func:`.bending_step.sheet_jacobian`; the columns of
        :meth:`_columns` in the same order)."""
        n = self.n
        band, border, small = np.empty((2 * BAND_HALF_WIDTH + 1, n)), np.empty((3, n)), np.empty(4)
        y = np.ascontiguousarray(y, dtype=float)
        sheet_jacobian(y, COMPLEX_STEP, self.compiled_problem(at), (band, border, small))
        return BendingJacobian(band, border[0], border[1], border[2], small[0], small[1:])

    def border(self, y, at: ControlValues, jac: "BendingJacobian") -> "BendingJacobian":
        """``jac`` with its rank-two border recomputed exactly at ``y`` (five complex columns:
        ``S``, ``Sdot`` and the kinematic rate's three cells), the band kept."""
        n, eps = self.n, COMPLEX_STEP
        y = np.asarray(y, dtype=float)
        _, S0, sdot0 = self._rhs_real(y, at)
        Z = np.repeat(y[:, None], 5, axis=1).astype(complex)
        for k, j in enumerate((n - 3, n - 2, n - 1)):
            Z[j, 2 + k] += 1j * eps
        Sc = np.full(5, S0, dtype=complex)
        Sc[0] += 1j * eps
        sd = np.full(5, sdot0, dtype=complex)
        sd[1] += 1j * eps
        D, dK = self._columns(y, at, Z, Sc, sd)
        return BendingJacobian(jac.band, D[:, 0], D[:, 1], self._area_gradient(S0), dK[0], dK[2:5])

    # ------------------------------------------------------------ compiled step (.bending_step)
    def compiled_problem(self, at: ControlValues):
        """``(par, geom, dry)`` of :mod:`.bending_step` at ``at`` (cached for one ``at``)."""
        cached = self.__dict__.get("_problem_at")
        if cached is not None and cached[0] is at:  # Newton and the Jacobian ask at one t
            return cached[1]
        href, hrate = self.reference(at)
        film, a_eps, b_eps = self._film
        mode, load = (LOAD, self._load(at)[0]) if isinstance(self, BendingLoadDiscretization) else (GAP, 0.0)
        par = np.array(
            [mode, load, href, hrate, self.gamma_ref, at.gamma, self.beta, self._h, a_eps, b_eps, film], dtype=float
        )
        rows = self.__dict__.get("_sheet_rows")
        if rows is None:
            geom = np.zeros((7, self.n))
            values = (self._areas, self._grad1, self._grad2, self._inv_a1, self._w1, self._fi1, self._flux_q)
            for row, v in enumerate(values):
                geom[row, : v.size] = v
            rows = self._sheet_rows = (geom, np.array(self._dry_args, dtype=float))
        problem = (par, *rows)
        self._problem_at = (at, problem)
        return problem

    def compiled_step_arguments(self, at: ControlValues):
        """The sheet's ``problem`` for whole compiled steps (:func:`.bdf_kernel.bdf_step`), under gap
        or force control, when this closure's right-hand side, Jacobian, factor, error weights and
        meniscus are the sheet's; else ``None``."""
        cls = type(self)
        own = all(
            getattr(cls, name) is getattr(BendingDiscretization, name)
            for name in ("_rhs_real", "jacobian", "newton_factor", "error_magnitude", "gaps")
        )
        control = next(
            (base for base in (BendingLoadDiscretization, BendingDiscretization) if isinstance(self, base)), None
        )
        own = own and all(getattr(cls, name) is getattr(control, name) for name in ("reference", "boundary_compiled"))
        return self.compiled_problem(at) if own else None

    def newton_iteration(self, at: ControlValues, y_predict, psi, c, LU, scale, tol, maxiter, divergence, crate_down):
        """The simplified Newton iteration of :meth:`.bdf.BDF._newton` in one compiled call
        (:func:`.bending_step.sheet_newton`): ``(converged, iterations, y, d)``, or ``None`` for a
        factor that is not a :class:`BendingFactor` or a closure with its own right-hand side."""
        if type(LU) is not BendingFactor or type(self)._rhs_real is not BendingDiscretization._rhs_real:
            return None
        y, d = np.empty_like(y_predict), np.empty_like(y_predict)
        converged, k = sheet_newton(
            y_predict, psi, c, scale, tol, maxiter, divergence, crate_down, LU.arrays, self.compiled_problem(at), y, d
        )
        return converged, k, y, d

    # ------------------------------------------------------------ remeshing
    def adapted_mesh(self, y, at: ControlValues, heights, h_m, follow=False) -> Mesh | None:
        """The sheet's remeshing rules (:mod:`.bending_remesh`): with a film, the sealed meniscus
        graded to the bending seal layer and the blister's peeling front refined; then the
        membrane's closing-neck rules (:mod:`.remesh`)."""
        from .bending_remesh import bending_seal_mesh, front_mesh, seal_layer
        from .remesh import follow_mesh, neck_mesh

        film = self.physics.film
        if film > 0.0:
            r_m = math.sqrt(float(self.meniscus_area(np.asarray(y, dtype=float), at)))
            layer = seal_layer(self.beta, at.gamma, film) / r_m
            new = bending_seal_mesh(self.mesh, heights, h_m, film, layer)
            if new is None:
                new = front_mesh(self.mesh, heights, film, r_m)
            if new is not None:
                return new
        return (follow_mesh if follow else neck_mesh)(self.mesh, heights, h_m)

    def transferred_state(self, at: ControlValues, heights) -> np.ndarray:
        """The remapped state with its stiffest transient relaxed (``RELAX_STEPS``).

        A transfer between meshes leaves an error at the level of the interpolation in every cell,
        which the sixth-order operator (eigenvalues to ~1e21) turns into a transient far faster
        than the integrator's first step can resolve once ``t`` is large (its float spacing sets
        the smallest step): measured at Gamma = 1000, H_inf = 5, beta = 1e-4, restarts after
        remeshes at t = 150-170 failed with steps below 1e-13.  Three linearly implicit Euler
        steps of ``1e-12, 1e-11, 1e-10`` (the exact Jacobian) damp every mode faster than
        ~1e11 and leave the slow ones (rates below ~1e6 at these times) unchanged to ~1e-4 of
        their change per unit time; the time they take is not counted (1.1e-10).  The volume is
        conserved by each step.
        """
        y = self.state(at, heights=heights)
        for dt in RELAX_STEPS:
            try:
                y = y + self.jacobian(y, at).factor(dt).solve(dt * self.rhs(y, at))
            except np.linalg.LinAlgError:
                break
        return y

    # ------------------------------------------------------------ diagnostics
    def boundary_fluxes(self, y, at: ControlValues):
        """``(S, d_M, s_d, s_k)`` of a real state."""
        d = np.asarray(y, dtype=float)
        href, _ = self.reference(at)
        S = float(self.meniscus_area(d, at))
        d_m, s_d, s_k = self.boundary(d[-2], d[-1], S, at, href)
        return S, float(d_m), float(s_d), float(s_k)

    def force_of(self, y, at: ControlValues) -> float:
        """``F = (2 pi/Gamma) R_M (H' - beta (lap H)')(R_M) = -(2 pi Gamma_ref/Gamma)(s_d - beta s_k/S)``."""
        S, _, s_d, s_k = self.boundary_fluxes(y, at)
        return -2.0 * math.pi * self.gamma_ref / at.gamma * (s_d - self.beta * s_k / S)

    def diagnostics(self, y, at: ControlValues) -> dict:
        """Force, meniscus data and gaps of a state (scalars)."""
        Y = np.asarray(y, dtype=float)[:, None]
        S, H, d_m, h_m, P, R = self.fields(Y, at)
        r, hm = float(R[0]), float(h_m[0])
        pi_h = self.contact.disjoining_pressure(H[:, 0])
        return {
            "force": self.force_of(y, at),
            "force_pressure": float(-2.0 * np.pi * r**2 * (self._A[:, 0] @ (P[:, 0] + pi_h))),
            "r_m": r,
            "h_m": hm,
            "h_center": float(H[0, 0]),
            "h_min": float(min(H[:, 0].min(), hm)),
            "volume": self.volume(Y[:, 0], at),
            "hinf": self.hinf_of(y, at),
        }


class BendingJacobian(BorderedJacobian):
    """``J = B + g w^T + u vt^T`` of the bending scheme, with ``vt = dSdot/dS w + t``.

    The pieces as in :class:`~.discretization.BorderedJacobian` (``U = [g, u]``, ``V = [w, vt]``),
    and kept apart: ``g = dG/dS``, ``u = dG/dSdot``, ``w = dS/dd``, ``dks = dSdot/dS`` (the
    kinematic rate's dependence on ``S``) and ``tail``, the three entries of ``t = dSdot/dd`` on the
    last cells.  :class:`BendingFactor` solves ``(I - c J) x = r`` from this splitting.
    """

    def __init__(self, band, g, u, w, dks, tail):
        self.g, self.u, self.w = g, u, w
        self.dks, self.tail = float(dks), np.asarray(tail, dtype=float)
        n = band.shape[1]
        vt = dks * w
        vt[n - 3 :] += self.tail
        super().__init__(band, np.column_stack([g, u]), np.column_stack([w, vt]))

    def factor(self, c: float) -> "BendingFactor":
        return BendingFactor(self, c)

    def step_arrays(self):
        """``(jac, lu)``: copies of this Jacobian's pieces and room for its factor, the arrays of
        the compiled step (:mod:`.bending_step`), which updates them in place."""
        return tuple(a.copy() for a in self.pieces), _factor_room(self.n, self.band.shape[0] // 2)

    @property
    def pieces(self):
        """``(band, [g, u, w], [dks, tail])``: the ``jac`` argument of :mod:`.bending_step`."""
        got = self.__dict__.get("_pieces")
        if got is None:
            got = self._pieces = (
                np.ascontiguousarray(self.band, dtype=float),
                np.array([self.g, self.u, self.w], dtype=float),
                np.array([self.dks, *self.tail], dtype=float),
            )
        return got


def _factor_room(n: int, m: int):
    """Room for a factor of :func:`.bending_step.sheet_factor` (band half-width ``m``)."""
    return (
        np.empty((3 * m + 1, n)),
        np.empty((n, 3)),
        np.empty(n, dtype=np.int64),
        np.empty(n),
        np.empty(n),
        np.empty(1),
    )


class BendingFactor:
    """Solver for ``(I - c J) x = r`` with ``J = B + u t^T + (g + dks u) w^T`` (O(n) per solve).

    Why not the membrane's Woodbury on the banded ``I - c B``: at frozen ``S`` and ``Sdot`` the
    band part has a soft mode (a change of volume that the frozen meniscus does not feel), and
    for the sixth-order operator (entries ~1e21 at 320 cells) ``I - c B`` is numerically singular
    (condition ~1e18 against ~1e16 for ``I - c J``).  The round-off of the right-hand side near the
    meniscus then projects onto it and the border must cancel it to every digit: measured at
    Gamma = 1, H_inf = 5, beta = 1e-3 on the default mesh, the Woodbury solution of a rhs
    perturbed by one ulp in the last cells was ~10 times the Newton tolerance off (residual 26 %
    of the rhs), and the integrator took 1.5e5 steps to t = 1 with 1e5 Newton failures.  The
    kinematic coupling ``u t^T`` removes the soft mode, so it is kept in the factorised matrix:
    ``t`` lives on the last three cells, so ``I - c (B + u t^T)`` is a band matrix with three
    dense last columns, factorised with partial pivoting (:func:`.bending_kernels.arrow_lu`,
    backward stable like a dense LU on these systems); the remaining rank one, ``(g + dks u)
    w^T``, is Sherman-Morrison's, with a capacitance ~1 here (measured 0.997).
    """

    def __init__(self, jac: BendingJacobian, c: float):
        self.c, self.n = c, jac.n
        #: the ``lu`` argument of :func:`.bending_step.sheet_newton`
        self.arrays = _factor_room(jac.n, jac.band.shape[0] // 2)
        if not sheet_factor(jac.pieces, c, self.arrays):  # one compiled call
            raise np.linalg.LinAlgError("the sheet's Newton matrix I - c J is singular")

    def rebordered(self, jac: BendingJacobian) -> "BendingFactor":
        """The factor for ``jac`` (its kinematic border is inside the banded LU: refactorised)."""
        return BendingFactor(jac, self.c)

    def solve(self, r) -> np.ndarray:
        x = np.empty(self.n)
        sheet_solve(self.arrays, np.ascontiguousarray(r, dtype=float), x)
        return x


class BendingLoadDiscretization(BendingDiscretization):
    """:class:`BendingDiscretization` under force control: a hanging load ``L`` (the control).

    The force is imposed, ``R_M (H' - beta (lap H)')(R_M) = b = Gamma L/(2 pi)``, i.e.
    ``s_d - beta s_k/S = -b/Gamma_ref``; the dry annulus with that force gives
    ``kappa'_M = p kappa_M + r b`` (:meth:`~.sheet.DryAnnulus.load_relations`), and ``H_inf =
    H_M - D_M`` is an output (:meth:`~.sheet.DryAnnulus.clamp_offset`).  ``href`` is the fixed
    reference height of the deflection variable.
    """

    def __init__(self, mesh: Mesh, gamma_ref: float = 1.0, physics: Physics = Physics(bending=1e-4), *, href: float):
        super().__init__(mesh, gamma_ref, physics)
        self.href = float(href)

    def reference(self, at: ControlValues):
        return self.href, 0.0

    def _load(self, at):
        b = at.gamma * at.control / (2.0 * np.pi)
        return b, -b / self.gamma_ref

    def boundary_compiled(self, d2, d1, S, at: ControlValues):
        b, _ = self._load(at)
        return load_boundary(d2, d1, S, *self._dry_args, b, self.gamma_ref)

    def boundary(self, d2, d1, S, at: ControlValues, href):
        R = np.sqrt(S)
        p, r = self.dry.load_relations(R)
        b, sigma = self._load(at)
        a, h, g, beta = self._a_last, self._h, self.gamma_ref, self.beta
        q = self._q_grad * (d1 - d2)
        s_k = (p * (sigma - q) / (a * S) - r * b / g) / (1.0 / (S * R) - p * h / S - p * beta / (a * S * S))
        s_d = sigma + beta * s_k / S
        return d1 + h * s_d, s_d, s_k

    def hinf_of(self, y, at: ControlValues) -> float:
        """``H_inf = H_M - D_M`` of the dry sheet carrying the load, by the compiled kernel
        (:func:`.bending_kernels.load_clamp_height`; :meth:`hinf_reference` is the numpy path)."""
        d = np.asarray(y, dtype=float)
        S = float(self.meniscus_area(d, at))
        b, _ = self._load(at)
        return load_clamp_height(float(d[-2]), float(d[-1]), S, *self._dry_args, b, self.gamma_ref, self.href)

    def hinf_reference(self, y, at: ControlValues) -> float:
        """:meth:`hinf_of` by :class:`~.sheet.DryAnnulus` in numpy (the reference of the tests)."""
        S, d_m, s_d, s_k = self.boundary_fluxes(y, at)
        d = np.asarray(y, dtype=float)
        kap_last = (s_d - self._q_grad * (d[-1] - d[-2])) / self._a_last
        kappa_m = -self.gamma_ref * (kap_last + self._h * s_k) / S
        b, _ = self._load(at)
        h_m = self.href - self.gamma_ref * d_m
        return float(h_m - self.dry.clamp_offset(math.sqrt(S), kappa_m, b))

    def diagnostics(self, y, at: ControlValues) -> dict:
        out = super().diagnostics(y, at)
        out["force"] = float(at.control)
        return out

    def rebuilt(self, mesh: Mesh) -> "BendingLoadDiscretization":
        return type(self)(mesh, self.gamma_ref, self.physics, href=self.href)


def closure_class(base: type, physics: Physics) -> type:
    """The closure of ``physics`` for the control of ``base``: ``base`` itself for a membrane,
    its bending counterpart (gap or force control) for a sheet with ``bending > 0``."""
    if physics.membrane or getattr(base, "supports_bending", False):
        return base
    from .force_control import LoadDiscretization

    if issubclass(base, LoadDiscretization):
        return BendingLoadDiscretization
    if issubclass(base, Discretization):
        return BendingDiscretization
    raise ValueError(f"no bending closure for {base.__name__}.")
