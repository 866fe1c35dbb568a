"""The membrane closure's hooks for the compiled step (:mod:`.newton_kernel`, :mod:`.bdf_kernel`).

:class:`~.discretization.Discretization` inherits them: they hand the integrator the closure's
numbers and mesh rows as two arrays (``compiled_arguments``), run the simplified-Newton
iteration in one compiled call (``newton_iteration``), say whether whole steps can be compiled
(``compiled_step_arguments``) and check an accepted state in one pass (``admissibility``).  A
closure that replaces the membrane's right-hand side, meniscus condition, Jacobian, factor or
error weights (force control) gets ``None`` and keeps the Python path through the same
:class:`~.bdf.BDF` interface; the sheet of :mod:`.bending` has hooks of its own
(:mod:`.bending_step`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .linsolve import StructuredFactor
from .newton_kernel import GAP, gaps_and_area, newton_iterate

if TYPE_CHECKING:
    from .discretization import ControlValues

__all__ = ["CompiledMembrane"]


def _membrane():
    from .discretization import Discretization  # (imports this module)

    return Discretization


class CompiledMembrane:
    """Mixin of :class:`~.discretization.Discretization` (module docstring)."""

    def compiled_meniscus(self, at: ControlValues):
        """``(mode, load_slope)`` of this closure's meniscus condition for the compiled step
        (:mod:`.newton_kernel`), or ``None`` if it has none: gap control unless a subclass
        replaced :meth:`meniscus_condition` (and did not say how to compile it)."""
        if type(self).meniscus_condition is _membrane().meniscus_condition:
            return GAP, 0.0
        return None

    def compiled_arguments(self, at: ControlValues):
        """``(par, geom)``, the arguments after ``d`` of :func:`.newton_kernel.membrane_rates` at
        ``at``, or ``None`` when this closure's right-hand side is not the membrane's (the sheet's)."""
        cached = self.__dict__.get("_compiled_at")
        if cached is not None and cached[0] is at:  # Newton and the Jacobian ask at one t
            return cached[1]
        res = None
        if type(self)._rhs_real is _membrane()._rhs_real:
            meniscus = self.compiled_meniscus(at)
            res = None if meniscus is None else self._compiled_tuple(meniscus, at)
        self._compiled_at = (at, res)
        return res

    def _compiled_tuple(self, meniscus, at):
        href, hrate = self.reference(at)
        film, a_eps, b_eps = self._film
        par = np.array([*meniscus, href, hrate, self.gamma_ref, at.gamma, self._h, a_eps, b_eps, film], dtype=float)
        geom = self.__dict__.get("_geom")
        if geom is None:
            geom = self._geom = np.zeros((6, self.n))
            for row, values in enumerate((self._areas, self._grad1, self._inv_a1, self._w1, self._fi1, self._flux_q)):
                geom[row, : values.size] = values
        return par, geom

    def compiled_step_arguments(self, at: ControlValues):
        """``(par, geom)`` for whole compiled steps (:mod:`.bdf_kernel`: this closure's
        right-hand side, Jacobian, factor and error weights, the membrane's), else ``None``."""
        cls, membrane = type(self), _membrane()
        own = all(
            getattr(cls, name) is getattr(membrane, name)
            for name in ("jacobian", "newton_factor", "error_magnitude", "gaps", "reference")
        )
        return self.compiled_arguments(at) if own else None

    def newton_iteration(self, at: ControlValues, y_predict, psi, c, LU, scale, tol, maxiter, divergence, crate_down):
        """The simplified Newton iteration of :meth:`.bdf.BDF._newton` in one compiled call
        (:func:`.newton_kernel.newton_iterate`): ``(converged, iterations, y, d)``, or ``None``
        when this closure or factor has no compiled form (the integrator then iterates in Python)."""
        res = self.compiled_arguments(at)
        if res is None or type(LU) is not StructuredFactor:
            return None
        y, d = np.empty_like(y_predict), np.empty_like(y_predict)
        converged, k = newton_iterate(
            y_predict, psi, c, scale, tol, maxiter, divergence, crate_down, LU.arrays, res, y, d
        )
        return converged, k, y, d

    def admissibility(self, y, at: ControlValues):
        """``(H, min H, S)`` of a state in one compiled pass (:meth:`gaps`, :meth:`meniscus_area`;
        ``min H`` NaN if a gap is not finite): what the solver checks after every step."""
        d = np.ascontiguousarray(y, dtype=float)
        H = np.empty(d.shape[0])
        h_min, S = gaps_and_area(d, float(self.reference(at)[0]), self.gamma_ref, self._areas, H)
        return H, h_min, S
