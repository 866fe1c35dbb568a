"""Late-time numerics of the dimple against the asymptotic theory (``fig:ForceDynamics``).

:func:`force_approach` runs the lubrication model (``elastocap.simulate``) from the flat start
on meshes of ``n``, ``2 n`` (and optionally ``4 n``) cells whose refinement *follows the neck*
(``adapt="follow"``, :func:`elastocap.dynamics.remesh.follow_mesh`: re-centred and re-sized at
fixed times so the neck of width ``X_* ~ t^(-1/4)`` (``eq:DimpleScaling``) keeps ``n/16`` cells
across it), and returns ``F_inf - F(t)`` on each with the Richardson extrapolation
``F_fine + (F_fine - F_coarse)/3`` of the two finest (the scheme is second order).

Why the extrapolation is needed (measured, Gamma = 10, H_inf = 2.5, ``benchmarks/asymptotics.py``):
the force carries an O(h^2) discretisation error of about ``1.2e-5 (160/n)^2`` that is almost
independent of t (the same at t = 1e3 and 1e7, and hardly changed by refining the neck, which
stays resolved), i.e. it belongs to the quasi-static membrane outside the neck, while
``F_inf - F`` is only ``3.0e-5`` at ``t = 1e7``.  At t = 1e7 the raw deficit changes by 7.6 %
(320 -> 640 cells) and 1.9 % (640 -> 1280) -- the ratio of successive differences is 4.00 --
while the extrapolations of (160, 320) and (320, 640) differ by 1.8e-4 of the deficit, those
of (320, 640) and (640, 1280) by 5e-6.  A raw change below 1e-3 would need ~10^4 cells.
Robustness at n = 160: 3 or 6 follow remeshes per decade instead of 4 move the (320, 640)
extrapolation by < 2e-6 (relative); n/12 instead of n/16 neck cells (fewer outer cells) gives
an error ratio of 3.85 and a 4.7e-3 change, i.e. 160 cells is the coarsest usable level.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics.solver import SolverOptions
from .dimple import DimplePrediction, dimple_prediction

__all__ = ["ForceApproach", "force_approach"]

#: default coarsest mesh (the others have 2x, 4x as many cells)
CELLS = 160
#: mesh adaptation of the runs (neck-following refinement, see :mod:`elastocap.dynamics.solver`)
ADAPT = "follow"
#: meniscus grading of the dimple meshes (cell density at xi = 1 relative to the centre).
#: Ungraded, not the dynamics default 3: with a fine last cell the meniscus pressure -- and
#: through R_M-dot the moving-frame flux of every cell -- carries round-off noise ~ h^-2 that
#: stalls BDF's Newton iterations at late times (``benchmarks/asymptotics.py``, 640 cells to t = 1e7: 24564 steps,
#: 69 s with grading 3; 3482 steps, 7 s ungraded), while the force error grows only ~1.4x.
MENISCUS_REFINEMENT = 1.0
#: observed order of the dynamics scheme for the force (2: Richardson factor 1/3)
ORDER = 2


@dataclass(frozen=True)
class ForceApproach:
    """Numerical ``F_inf - F(t)`` on two meshes, extrapolated, and the theory.

    Attributes
    ----------
    prediction : DimplePrediction
        The asymptotic theory (``F_inf``, ``F1``, prefactors).
    t : numpy.ndarray
        Output times (shared by both runs).
    deficit_coarse, deficit_fine, deficit : numpy.ndarray
        ``F_inf - F(t)`` on the two finest meshes, and extrapolated from them.
    h_center, h_min : numpy.ndarray
        ``H(0, t)`` and the smallest gap on the finest mesh.
    cells : int
        Coarsest mesh size.
    status : str
        ``"completed"`` when all runs completed, otherwise the first bad status.
    levels : tuple of int
        Cells of every run (``cells * 2^j``).
    deficits : tuple of numpy.ndarray
        ``F_inf - F(t)`` of every run, coarsest first.
    stats : tuple of dict
        Solver counters of every run (``nsteps``, ``nremesh``, ``wall_time``, ...).
    neck_cells : tuple of int
        Cells of the final state of every run in the neck, where ``H < 2 H_min``.
    """

    prediction: DimplePrediction
    t: np.ndarray
    deficit_coarse: np.ndarray
    deficit_fine: np.ndarray
    deficit: np.ndarray
    h_center: np.ndarray
    h_min: np.ndarray
    cells: int
    status: str
    levels: tuple = ()
    deficits: tuple = ()
    stats: tuple = ()
    neck_cells: tuple = ()

    @property
    def extrapolated_coarse(self) -> np.ndarray | None:
        """Richardson extrapolation from the two *coarsest* meshes (3 levels only)."""
        if len(self.deficits) < 3:
            return None
        a, b = self.deficits[0], self.deficits[1]
        return b + (b - a) / (2.0**ORDER - 1.0)

    @property
    def convergence_ratio(self) -> np.ndarray | None:
        """``(d_2n - d_n)/(d_4n - d_2n)``: 4 for a second-order error (3 levels only)."""
        if len(self.deficits) < 3:
            return None
        a, b, c = self.deficits[:3]
        return (b - a) / (c - b)

    @property
    def theory(self) -> np.ndarray:
        """Leading asymptotic deficit ``F1 t^{-1/4}`` (``eq:algFdecay``)."""
        return self.prediction.f1 * self.t**-0.25

    @property
    def error(self) -> np.ndarray:
        """``(F_inf - F1 t^{-1/4}) - F(t)`` from the extrapolated force (``O(t^{-1/2})``)."""
        return self.deficit - self.theory


def force_approach(
    gamma: float, hinf: float, t_end: float = 1e7, *, cells: int = CELLS, times=None, levels: int = 2
) -> ForceApproach:
    """Simulate the approach to a contacting equilibrium on ``levels`` meshes and extrapolate.

    Parameters
    ----------
    gamma, hinf : float
        A point with a stable contacting equilibrium.
    t_end : float
        Final time (the ``t^{-1/4}`` law needs ``t >~ 1e4``).
    cells : int
        Cells of the coarsest mesh; the others have ``2^j cells``.  Wall times to ``t = 1e7``
        (``benchmarks/asymptotics.py``, shared 2-core machine): 1.6 s, 2.4 s, 7 s, 80 s for 160 .. 1280 cells
        (beyond ~640 cells round-off in the meniscus closure stalls BDF's Newton iterations).
    times : array_like, optional
        Output times; default 20 per decade from ``t = 1``.
    levels : int
        2 (``cells``, ``2 cells``) or 3 (also ``4 cells``, for the convergence check).

    Returns
    -------
    ForceApproach
    """
    from ..dynamics import NECK_REFINEMENT, NECK_WIDTH, Mesh, simulate
    from ..params import check_positive

    t_end = check_positive("t_end", t_end)
    if isinstance(cells, bool) or not isinstance(cells, (int, np.integer)) or cells < 20:
        raise ValueError(f"`cells` must be an integer >= 20, got {cells!r}.")
    if levels not in (2, 3):
        raise ValueError(f"`levels` must be 2 or 3, got {levels!r}.")
    pred = dimple_prediction(gamma, hinf)
    if times is None:
        times = np.geomspace(1.0, t_end, int(round(20 * np.log10(t_end))) + 1) if t_end > 1 else np.array([t_end])
    sizes = tuple(int(cells) * 2**j for j in range(levels))
    band = (pred.c / pred.r_m, NECK_WIDTH, NECK_REFINEMENT)  # the default mesh's neck band
    # the sharp model of the paper: the asymptotic theory is that of a neck closing without a film
    runs = [
        simulate(
            gamma,
            hinf,
            t_end,
            times=times,
            options=SolverOptions(adapt=ADAPT),
            film=0,
            mesh=Mesh.graded(n, refinement=MENISCUS_REFINEMENT, neck=band),
        )
        for n in sizes
    ]
    status = next((r.status for r in runs if r.status != "completed"), "completed")
    m = min(len(r.t) for r in runs)
    t = np.asarray(runs[0].t)[:m]
    keep = t > 0
    defs = tuple((pred.force_inf - np.asarray(r.force)[:m])[keep] for r in runs)
    d_coarse, d_fine = defs[-2], defs[-1]
    d_ext = d_fine + (d_fine - d_coarse) / (2.0**ORDER - 1.0)
    return ForceApproach(
        prediction=pred,
        t=t[keep],
        deficit_coarse=d_coarse,
        deficit_fine=d_fine,
        deficit=d_ext,
        h_center=np.asarray(runs[-1].h_center)[:m][keep],
        h_min=np.asarray(runs[-1].h_min)[:m][keep],
        cells=int(cells),
        status=status,
        levels=sizes,
        deficits=defs,
        stats=tuple(dict(r.stats) for r in runs),
        neck_cells=tuple(int(np.count_nonzero(r.alpha[-1] < 2.0 * r.alpha[-1].min())) for r in runs),
    )
