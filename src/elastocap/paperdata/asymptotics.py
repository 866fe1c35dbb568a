"""Data of the asymptotic figures: the Jones-Wilson solution (``Ap:SimSoln``) and `fig:ForceDynamics` (11)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._cache import resolve, spec

#: plotted range of z in the Jones-Wilson panels (a) and (b)
Z_PROFILE = 8.0
Z_DERIV = 60.0
#: figure 11 defaults: the paper's inset case, and a horizon that shows the t^-1/4 law
GAMMA_11, HINF_11 = 10.0, 2.5
T_END_11 = 1e7
CELLS_11 = 160
#: earliest time used in the inset (late-time regime)
T_INSET = 1e4


@dataclass(frozen=True)
class NeckSolution:
    """``g(z)`` of ``g^3 g''' = 1`` on ``z``, and the far-field distances on ``u = |z|``.

    ``left = 1 + g'(-u)``, ``right = k - g''(u)``; ``solution`` is the
    :class:`~elastocap.asymptotics.JonesWilson` with its constants.
    """

    solution: object
    z: np.ndarray
    g: np.ndarray
    u: np.ndarray
    left: np.ndarray
    right: np.ndarray


def data_jones_wilson(z_profile: float = Z_PROFILE, z_deriv: float = Z_DERIV, n: int = 600) -> NeckSolution:
    """The similarity solution and its approach to the far-field asymptotes."""
    from ..asymptotics import jones_wilson

    jw = jones_wilson()
    z = np.linspace(-z_profile, z_profile, n)
    u = np.geomspace(1.0, z_deriv, n)
    return NeckSolution(jw, z, jw(z), u, 1.0 + jw(-u, 1), jw.k - jw(u, 2))


def units_11(gamma: float = GAMMA_11, hinf: float = HINF_11, t_end: float = T_END_11, cells: int = CELLS_11) -> dict:
    from ..asymptotics.compare import force_approach

    return {"runs": spec(force_approach, float(gamma), float(hinf), float(t_end), cells=int(cells))}


@dataclass(frozen=True)
class DimpleForce:
    """The Richardson-extrapolated force deficit of ``force_approach`` and the inset's late-time fit.

    ``inset_x = t^-1/2`` and ``inset_err`` (the two-term expansion's error) for
    ``t >= min(T_INSET, t_end / 10)``; ``inset_slope`` of the line through the origin.
    """

    gamma: float
    hinf: float
    cells: int
    approach: object
    inset_x: np.ndarray
    inset_err: np.ndarray
    inset_slope: float


def data_11(
    gamma: float = GAMMA_11, hinf: float = HINF_11, t_end: float = T_END_11, cells: int = CELLS_11
) -> DimpleForce:
    """`fig:ForceDynamics`: numerics on ``cells`` and ``2 cells`` against ``F1 t^-1/4``."""
    fa = resolve(units_11(gamma, hinf, t_end, cells))["runs"]
    t = fa.t
    late = t >= min(T_INSET, t[-1] / 10.0)
    x = t[late] ** -0.5
    err = fa.error[late]
    return DimpleForce(float(gamma), float(hinf), int(cells), fa, x, err, float(x @ err / (x @ x)))
