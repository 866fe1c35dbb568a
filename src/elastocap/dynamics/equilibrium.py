"""Discrete steady states of the lubrication scheme and their linearisation (``Ap:LinStab``).

:func:`discrete_equilibrium` finds the steady state of the semi-discrete system nearest a
guess (uniform pressure ``-2/H_M`` and volume 1); :func:`discrete_growth_rate` is the leading
eigenvalue of the exact Jacobian there, restricted to the volume-preserving subspace -- the
discrete counterpart of the linear-stability growth rate ``sigma`` of
:func:`elastocap.dynamics.linstab.growth_rate`, to which it converges at second order.
"""

from __future__ import annotations

import numpy as np

from ..physics import PAPER, Physics
from .discretization import COMPLEX_STEP, ControlValues, Discretization
from .mesh import DEFAULT_CELLS, Mesh

__all__ = [
    "discrete_equilibrium",
    "jacobian_at",
    "discrete_growth_rate",
    "sheet_physics",
    "NEWTON_TOL",
    "NEWTON_MAXITER",
]

#: Newton tolerance / iteration cap for the discrete equilibrium
NEWTON_TOL = 1e-13
NEWTON_MAXITER = 50


def discrete_equilibrium(disc: Discretization, at: ControlValues, y0) -> np.ndarray:
    """Discrete steady state near ``y0``: uniform pressure ``P_i = -2/H_M`` (volume 1 is built in).

    Newton's method on the ``n`` equations ``H_M (P_i + 2/H_M) = 0`` with a dense complex-step
    Jacobian (exact).  Raises ``RuntimeError`` if it does not converge.
    """
    n = disc.n

    def res(Y):
        _, _, _, h_m, P, _ = disc.fields(Y, at)
        return (P + 2.0 / h_m) * h_m

    y = np.array(y0, dtype=float)
    for _ in range(NEWTON_MAXITER):
        Y = np.repeat(y[:, None], n + 1, axis=1).astype(complex)
        Y[np.arange(n), np.arange(n)] += 1j * COMPLEX_STEP
        R = res(Y)
        F, J = R.real[:, -1], R.imag[:, :n] / COMPLEX_STEP
        dy = np.linalg.solve(J, -F)
        lam = 1.0
        while not _admissible(disc, y + lam * dy, at):
            lam *= 0.5
            if lam < 1e-6:
                raise RuntimeError("discrete equilibrium: Newton step leaves the admissible set")
        y = y + lam * dy
        if np.max(np.abs(dy)) <= NEWTON_TOL * np.max(np.abs(y)) or np.max(np.abs(F)) == 0:
            return y
    raise RuntimeError("discrete equilibrium: Newton did not converge")


def _admissible(disc, y, at):
    return 0.0 < disc.meniscus_area(y, at) < 1.0 and np.min(disc.gaps(y, at)) > 0.0


def sheet_physics(equilibrium) -> Physics:
    """The sheet physics of a static equilibrium (sharp contact: the statics have no film).

    Its ``bending``, ``edge`` and ``poisson_ratio`` attributes when ``bending > 0`` (an
    equilibrium of the bending statics; adhesion from its ``physics`` or ``adhesion``), else its
    ``physics`` if it carries one, else the paper's membrane.
    """
    ph = getattr(equilibrium, "physics", None)
    ph = ph.replace(film=0.0) if isinstance(ph, Physics) else PAPER
    bending = float(getattr(equilibrium, "bending", 0.0) or 0.0)
    if bending == 0.0:
        return ph
    adhesion = float(getattr(equilibrium, "adhesion", ph.adhesion) or 0.0)
    return ph.replace(
        bending=bending,
        adhesion=adhesion,
        edge=getattr(equilibrium, "edge", "clamped"),
        poisson_ratio=getattr(equilibrium, "poisson_ratio", 0.5),
    )


def jacobian_at(equilibrium, n: int = DEFAULT_CELLS, *, mesh=None, closure=Discretization, control=None):
    """``(J, y, disc, at)``: exact Jacobian at the discrete equilibrium nearest ``equilibrium``.

    ``closure`` (gap control by default) and its ``control`` value (``H_inf``; the load for
    force control) choose the linearisation; the steady state is the same under both.  An
    equilibrium of a sheet with bending (:func:`sheet_physics`) is linearised with the bending
    counterpart of ``closure`` (:func:`.bending.closure_class`: gap or force control).
    """
    if equilibrium.contact:
        from .linstab import CONTACT_MESSAGE

        raise ValueError(CONTACT_MESSAGE)
    from .bending import BendingLoadDiscretization, closure_class
    from .force_control import LoadDiscretization

    physics = sheet_physics(equilibrium)
    msh = mesh if isinstance(mesh, Mesh) else Mesh.graded(n)
    base = closure_class(Discretization, physics)(msh, gamma_ref=equilibrium.gamma, physics=physics)
    at = ControlValues(equilibrium.gamma, equilibrium.hinf)
    y0 = base.state_from_profile(equilibrium.r_m, equilibrium.profile, at)
    y = discrete_equilibrium(base, at, y0)
    if not issubclass(closure, (LoadDiscretization, BendingLoadDiscretization)):
        return base.jacobian(y, at), y, base, at
    load = base.diagnostics(y, at)["force"] if control is None else control
    disc = closure_class(closure, physics)(msh, equilibrium.gamma, physics, href=equilibrium.hinf)
    at_load = ControlValues(equilibrium.gamma, load)
    return disc.jacobian(y, at_load), y, disc, at_load


def discrete_growth_rate(
    equilibrium, n: int = DEFAULT_CELLS, *, mesh=None, return_all: bool = False, closure=Discretization
):
    """Leading eigenvalue (largest real part) of the linearised discrete system at ``equilibrium``.

    The state carries the volume constraint exactly (``R_M`` is eliminated by it,
    :mod:`.discretization`), so the Jacobian has no zero eigenvalue of the conserved volume to
    remove; the moving-frame coupling through ``R_M`` is included (``Ap:LinStab``).

    ``closure`` chooses the control (:class:`~.discretization.Discretization`: gap control;
    :class:`~.force_control.LoadDiscretization`: force control); an equilibrium of a sheet with
    bending (``equilibrium.bending > 0``, or its ``physics``) is linearised with the sixth-order
    bending scheme under the same control (:mod:`.bending`) -- the dynamic stability check of the
    bending statics.
    """
    J, y, disc, at = jacobian_at(equilibrium, n, mesh=mesh, closure=closure)
    lam = np.linalg.eigvals(J.toarray())
    lam = lam[np.argsort(-lam.real)]
    if return_all:
        return lam
    return float(lam[0].real) if abs(lam[0].imag) < 1e-12 * abs(lam[0]) else complex(lam[0])
