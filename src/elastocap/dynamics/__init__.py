"""Lubrication dynamics of the membrane and drop (section 'Dynamics', appendix ``Ap:Numerics``).

The thin-film equation ``eq:PDE`` with the meniscus conditions ``eq:BCsymm``-``eq:BCmeniscus``,
optionally with the disjoining pressure of a thin film (:mod:`elastocap.contact`), is solved on
the fixed domain ``xi = R/R_M`` in a deflection variable by a volume-conserving finite-volume
scheme (:mod:`.discretization`) on a mesh graded towards the meniscus (:mod:`.mesh`), integrated
by a variable-order BDF method (:mod:`.bdf`) with an exact structured Jacobian (:mod:`.solver`).
Results are :class:`Result` objects (:mod:`.result`).

Public API: :func:`simulate`, :class:`Result`, :func:`load`, :func:`discrete_growth_rate`,
:func:`discrete_equilibrium`, :func:`jacobian_at`, the controls :class:`Ramp` and :class:`Jump`,
:class:`SolverOptions`, and ``growth_rate`` (re-exported lazily from :mod:`.linstab`).
"""

from __future__ import annotations

from .controls import Jump, Ramp
from .equilibrium import discrete_equilibrium, discrete_growth_rate, jacobian_at
from .mesh import DEFAULT_CELLS, Mesh
from .result import Result, load
from .simulate import simulate
from .solver import DEFAULT_ATOL, DEFAULT_RTOL, FIRST_STEP, SolverOptions
from .start import CONTACT_FLOOR, NECK_REFINEMENT, NECK_WIDTH, default_mesh, default_times

__all__ = [
    "simulate",
    "Result",
    "load",
    "Mesh",
    "Ramp",
    "Jump",
    "SolverOptions",
    "discrete_growth_rate",
    "discrete_equilibrium",
    "jacobian_at",
    "default_times",
    "default_mesh",
    "growth_rate",
    "DEFAULT_CELLS",
    "DEFAULT_RTOL",
    "DEFAULT_ATOL",
    "FIRST_STEP",
    "NECK_WIDTH",
    "NECK_REFINEMENT",
    "CONTACT_FLOOR",
]


def __getattr__(name):
    if name == "Step":  # the name of version 0.2, which the laboratory's protocol steps also bear
        import warnings

        warnings.warn(
            "elastocap.dynamics.Step is deprecated; use elastocap.dynamics.Jump", DeprecationWarning, stacklevel=2
        )
        return Jump
    if name == "growth_rate":
        from .linstab import growth_rate

        return growth_rate
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
