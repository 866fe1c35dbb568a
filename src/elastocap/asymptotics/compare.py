"""Late-time numerics of the dimple against the asymptotic theory (issue 4, ``fig:ForceDynamics``).

:func:`force_approach` runs the lubrication model (``elastocap.simulate``) from
the flat start on two meshes that differ by a factor of two, both refined at
the neck ``xi = C_inf/R_M^inf``, and returns ``F_inf - F(t)`` on each together
with the Richardson extrapolation ``F_fine + (F_fine - F_coarse)/3`` (the scheme
is second order).  This matters: at late times ``F_inf - F`` is ``~1e-5``, the
size of the force's discretisation error on a few hundred cells (measured:
``(F_inf - F) t^{1/4}`` at ``t = 1e7`` is 7.4e-4 on 240 cells, 1.45e-3 on 480
and 1.69e-3 extrapolated, for ``Gamma = 10, H_inf = 2.5``; the values at 240,
360 and 480 cells at ``t = 1e5`` fit ``v_inf - c/n^2`` to 3 digits).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dimple import DimplePrediction, dimple_prediction

__all__ = ["ForceApproach", "force_approach"]

#: Gaussian neck refinement of the dynamics mesh: (width in xi, relative density)
NECK_WIDTH = 0.02
NECK_FACTOR = 30.0
#: default meshes (coarse, fine = 2 x coarse)
CELLS = 240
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
        ``F_inf - F(t)`` on ``cells`` and ``2 cells``, and extrapolated.
    h_center, h_min : numpy.ndarray
        ``H(0, t)`` and the smallest gap on the fine mesh.
    cells : int
        Coarse mesh size.
    status : str
        ``"completed"`` when both runs completed, otherwise the first bad status.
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

    @property
    def theory(self) -> np.ndarray:
        """Leading asymptotic deficit ``F1 t^{-1/4}`` (``eq:algFdecay``)."""
        return self.prediction.f1 * self.t**-0.25

    @property
    def error(self) -> np.ndarray:
        """``(F_inf - F1 t^{-1/4}) - F(t)`` from the extrapolated force (``O(t^{-1/2})``)."""
        return self.deficit - self.theory


def _mesh(pred, cells):
    from ..dynamics import Mesh

    return Mesh.graded(cells, neck=(pred.c / pred.r_m, NECK_WIDTH, NECK_FACTOR))


def force_approach(gamma: float, hinf: float, t_end: float = 1e7, *, cells: int = CELLS,
                   times=None) -> ForceApproach:
    """Simulate the approach to a contacting equilibrium on two meshes and extrapolate.

    Parameters
    ----------
    gamma, hinf : float
        A point with a stable contacting equilibrium.
    t_end : float
        Final time (the ``t^{-1/4}`` law needs ``t >~ 1e4``).
    cells : int
        Cells of the coarse mesh (the fine one has twice as many); cost grows
        like ``cells^2.6`` (about 17 s and 140 s to ``t = 1e7`` for 240 and 480).
    times : array_like, optional
        Output times; default 20 per decade from ``t = 1``.

    Returns
    -------
    ForceApproach
    """
    from ..dynamics import simulate
    from ..params import check_positive

    t_end = check_positive("t_end", t_end)
    if isinstance(cells, bool) or not isinstance(cells, (int, np.integer)) or cells < 20:
        raise ValueError(f"`cells` must be an integer >= 20, got {cells!r}.")
    pred = dimple_prediction(gamma, hinf)
    if times is None:
        times = np.geomspace(1.0, t_end, int(round(20 * np.log10(t_end))) + 1) if t_end > 1 \
            else np.array([t_end])
    runs = [simulate(gamma, hinf, t_end, mesh=_mesh(pred, n), times=times) for n in (cells, 2 * cells)]
    status = next((r.status for r in runs if r.status != "completed"), "completed")
    m = min(len(r.t) for r in runs)
    t = np.asarray(runs[0].t)[:m]
    d_coarse = pred.force_inf - np.asarray(runs[0].force)[:m]
    d_fine = pred.force_inf - np.asarray(runs[1].force)[:m]
    d_ext = d_fine + (d_fine - d_coarse) / (2.0**ORDER - 1.0)
    keep = t > 0
    return ForceApproach(
        prediction=pred,
        t=t[keep],
        deficit_coarse=d_coarse[keep],
        deficit_fine=d_fine[keep],
        deficit=d_ext[keep],
        h_center=np.asarray(runs[1].h_center)[:m][keep],
        h_min=np.asarray(runs[1].h_min)[:m][keep],
        cells=int(cells),
        status=status,
    )
