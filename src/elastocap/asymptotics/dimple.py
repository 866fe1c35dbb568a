"""Late-time dimple drainage and the ``t^{-1/4}`` force law (appendix ``Ap:Force Evolution``).

At late times in the contacting regime a dimple of volume ``V_dimple`` is trapped
under the membrane and drains through a neck at ``R ~ C_inf`` whose shape is the
Jones-Wilson similarity solution (:mod:`.jones_wilson`).  With the meniscus
suction ``Pi = 2/H_M^inf``, ``eq:DimpleScaling`` and appendix ``Ap:SimSoln`` give

* ``H_0 = A Gamma^{1/2} Pi^{1/4} C_inf^{3/2} t^{-1/4}`` (dimple centre height),
* ``V_dimple = (pi/2) A Gamma^{1/2} Pi^{1/4} C_inf^{7/2} t^{-1/4}`` (``eq:DimpleVol``),
* ``H_min = alpha g_min C_inf Pi^{-1/2} t^{-1/2}`` (neck gap),
* neck width ``X_* = beta C_inf^{1/2} Gamma^{-1/2} Pi^{-3/4} t^{-1/4}`` (the unit of ``z``).

Outside the dimple the membrane is quasi-static: ``(R_M, H_M, C)`` obey
``eq:ContactCondition``, ``eq:ContactGrad`` and ``eq:DimpleContactVol`` (volume
``1 - V_dimple``).  Linearising about the equilibrium gives ``M x = v`` for
``x = (delta R_M, delta H_M, delta C)``; here ``M`` is re-derived as the exact
Jacobian of the three residuals (:func:`contact_residuals`), and
:func:`paper_matrix` is the matrix printed in the appendix (rows rescaled) for
comparison.  The force ``F = (2 pi/Gamma)(H_M - H_inf)/log R_M`` then gives
``F ~ F_inf - F_1 t^{-1/4}`` (``eq:algFdecay``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .jones_wilson import jones_wilson

__all__ = [
    "DimplePrediction",
    "PowerLawFit",
    "contact_residuals",
    "contact_jacobian",
    "paper_matrix",
    "dimple_prediction",
    "fit_power_law",
]

#: minimum number of points for a power-law fit
MIN_FIT_POINTS = 3


def contact_residuals(x, gamma: float, hinf: float, v_dimple: float = 0.0) -> np.ndarray:
    """Residuals of ``eq:ContactCondition``, ``eq:ContactGrad``, ``eq:DimpleContactVol``.

    Parameters
    ----------
    x : array_like
        ``(R_M, H_M, C)``.
    gamma, hinf : float
        Parameters.
    v_dimple : float
        Trapped volume (0 for the equilibrium ``eq:ContactVol``).

    Returns
    -------
    numpy.ndarray
        ``[G/2 (R^2 - C^2 + 2 C^2 log(C/R)) - H^2,
        H^2 - H H_inf - G (R^2 - C^2) log R,
        pi G ((R^4 - C^4)/4 + C^2 R^2 log(C/R)) - (1 - V) H]``.
    """
    r, h, c = x
    lcr = math.log(c / r)
    return np.array(
        [
            0.5 * gamma * (r * r - c * c + 2.0 * c * c * lcr) - h * h,
            h * h - h * hinf - gamma * (r * r - c * c) * math.log(r),
            math.pi * gamma * (0.25 * (r**4 - c**4) + c * c * r * r * lcr) - (1.0 - v_dimple) * h,
        ]
    )


def contact_jacobian(x, gamma: float, hinf: float, v_dimple: float = 0.0) -> np.ndarray:
    """Exact Jacobian ``d(residuals)/d(R_M, H_M, C)`` of :func:`contact_residuals`."""
    r, h, c = x
    lcr, lr = math.log(c / r), math.log(r)
    return np.array(
        [
            [gamma * (r - c * c / r), -2.0 * h, 2.0 * gamma * c * lcr],
            [-gamma * (2.0 * r * lr + (r * r - c * c) / r), 2.0 * h - hinf, 2.0 * gamma * c * lr],
            [
                math.pi * gamma * r * (r * r - c * c + 2.0 * c * c * lcr),
                -(1.0 - v_dimple),
                math.pi * gamma * c * (r * r - c * c + 2.0 * r * r * lcr),
            ],
        ]
    )


def paper_matrix(r: float, h: float, c: float, gamma: float, hinf: float) -> np.ndarray:
    """The matrix ``M`` as printed in appendix ``Ap:Force Evolution``.

    Its rows are those of :func:`contact_jacobian` times ``R_M``, ``-R_M`` and 1
    (row 3 uses ``eq:ContactCondition`` to write ``2 pi R_M H_M^2``), so with the
    paper's ``v = -H_M V_dimple e_3`` it gives the same corrections.
    """
    lrc, lr = math.log(r / c), math.log(r)
    return np.array(
        [
            [gamma * (r * r - c * c), -2.0 * r * h, -2.0 * gamma * r * c * lrc],
            [gamma * (r * r - c * c + 2.0 * r * r * lr), r * (hinf - 2.0 * h), -2.0 * gamma * r * c * lr],
            [2.0 * math.pi * r * h * h, -1.0, math.pi * gamma * c * (r * r - c * c - 2.0 * r * r * lrc)],
        ]
    )


def _force(x, gamma, hinf):
    """``F = (2 pi/Gamma)(H_M - H_inf)/log R_M``."""
    return 2.0 * math.pi * (x[1] - hinf) / (gamma * math.log(x[0]))


@dataclass(frozen=True)
class DimplePrediction:
    """Late-time asymptotics of a contacting equilibrium (coefficients of powers of ``t``).

    Attributes
    ----------
    gamma, hinf : float
        Parameters.
    r_m, h_m, c : float
        The stable contacting equilibrium ``R_M^inf, H_M^inf, C_inf``.
    force_inf : float
        ``F_inf`` (``eq:AdhesForce``).
    suction : float
        ``Pi = 2/H_M^inf``.
    k, A, alpha, beta, g_min : float
        Jones-Wilson constants (``eq:SimSolnConsts``).
    v_coef : float
        ``V_dimple = v_coef t^{-1/4}`` (``eq:DimpleVol``).
    h0_coef, hmin_coef, width_coef : float
        ``H(0) ~ h0_coef t^{-1/4}``, ``H_min ~ hmin_coef t^{-1/2}``,
        neck width ``~ width_coef t^{-1/4}`` (``eq:DimpleScaling`` with prefactors).
    d_r_m, d_h_m, d_c : float
        First-order corrections per unit ``t^{-1/4}`` (from ``M x = v``).
    f1 : float
        ``F ~ F_inf - f1 t^{-1/4}`` (``eq:algFdecay``).
    matrix : numpy.ndarray
        The Jacobian ``M`` (rows of :func:`contact_jacobian`).
    """

    gamma: float
    hinf: float
    r_m: float
    h_m: float
    c: float
    force_inf: float
    suction: float
    k: float
    A: float
    alpha: float
    beta: float
    g_min: float
    v_coef: float
    h0_coef: float
    hmin_coef: float
    width_coef: float
    d_r_m: float
    d_h_m: float
    d_c: float
    f1: float
    matrix: np.ndarray

    def force(self, t):
        """Two-term force ``F_inf - f1 t^{-1/4}``."""
        return self.force_inf - self.f1 * np.asarray(t, dtype=float) ** -0.25

    def volume(self, t):
        """Dimple volume ``v_coef t^{-1/4}``."""
        return self.v_coef * np.asarray(t, dtype=float) ** -0.25

    def h_center(self, t):
        """Dimple height ``H(0, t) ~ h0_coef t^{-1/4}``."""
        return self.h0_coef * np.asarray(t, dtype=float) ** -0.25

    def h_min(self, t):
        """Neck gap ``H_min ~ hmin_coef t^{-1/2}``."""
        return self.hmin_coef * np.asarray(t, dtype=float) ** -0.5

    def as_dict(self) -> dict:
        """Scalars as a JSON-friendly dict (the matrix as nested lists)."""
        out = {k: getattr(self, k) for k in self.__dataclass_fields__ if k != "matrix"}
        out["matrix"] = self.matrix.tolist()
        return out


def _contacting_equilibrium(gamma, hinf):
    from ..statics import equilibria, flood_reason

    eqs = equilibria(gamma, hinf)
    contacting = [e for e in eqs if e.contact and e.stable]
    if contacting:
        return contacting[-1]
    if not eqs:  # the drop floods the clamp: contact needs a larger clamp height
        raise ValueError(
            f"no stable contacting equilibrium at gamma={gamma:g}, hinf={hinf:g}: "
            f"{flood_reason(gamma, hinf)}; the dimple law needs a contacting state "
            "(increase hinf)."
        )
    raise ValueError(
        f"no stable contacting equilibrium at gamma={gamma:g}, hinf={hinf:g} (the membrane "
        "does not touch the plate); the dimple law needs a contacting state "
        "(decrease hinf or increase gamma)."
    )


def dimple_prediction(gamma: float, hinf: float) -> DimplePrediction:
    """Asymptotic late-time drainage prediction for ``(Gamma, H_inf)``.

    Parameters
    ----------
    gamma, hinf : float
        Deformability and clamp height; there must be a stable contacting
        equilibrium (``elastocap.statics.equilibria``).

    Returns
    -------
    DimplePrediction
    """
    from ..params import check_positive

    gamma = check_positive("gamma", gamma)
    hinf = check_positive("hinf", hinf)
    eq = _contacting_equilibrium(gamma, hinf)
    r, h, c = eq.r_m, eq.h_m, eq.c
    jw = jones_wilson()
    suction = 2.0 / h
    v_coef = 0.5 * math.pi * jw.A * math.sqrt(gamma) * suction**0.25 * c**3.5
    h0_coef = jw.A * math.sqrt(gamma) * suction**0.25 * c**1.5
    hmin_coef = jw.alpha * jw.g_min * c / math.sqrt(suction)
    width_coef = jw.beta * math.sqrt(c / gamma) * suction**-0.75
    m = contact_jacobian((r, h, c), gamma, hinf)
    # d(residual)/dV = (0, 0, H_M): M x = -H_M V e_3
    rhs = np.array([0.0, 0.0, -h * v_coef])
    d_r, d_h, d_c = np.linalg.solve(m, rhs)
    log_r = math.log(r)
    d_f = 2.0 * math.pi * (hinf - h) / (gamma * r * log_r**2) * d_r + 2.0 * math.pi / (gamma * log_r) * d_h
    return DimplePrediction(
        gamma=gamma,
        hinf=hinf,
        r_m=r,
        h_m=h,
        c=c,
        force_inf=float(eq.force),
        suction=suction,
        k=jw.k,
        A=jw.A,
        alpha=jw.alpha,
        beta=jw.beta,
        g_min=jw.g_min,
        v_coef=v_coef,
        h0_coef=h0_coef,
        hmin_coef=hmin_coef,
        width_coef=width_coef,
        d_r_m=float(d_r),
        d_h_m=float(d_h),
        d_c=float(d_c),
        f1=float(-d_f),
        matrix=m,
    )


@dataclass(frozen=True)
class PowerLawFit:
    """``y ~ prefactor t^exponent`` fitted by least squares in log-log coordinates.

    ``stderr`` is the standard error of the exponent (ordinary least squares,
    residual variance estimated from the fit; ``nan`` for 2 points).
    """

    exponent: float
    stderr: float
    prefactor: float
    n_points: int
    t_range: tuple[float, float]


def fit_power_law(t, y, t_range=None) -> PowerLawFit:
    """Fit ``y = a t^p`` on ``t_range[0] <= t <= t_range[1]`` (log-log least squares).

    Parameters
    ----------
    t, y : array_like
        Times (> 0) and positive values, e.g. ``H(0, t)`` or ``H_min(t)`` from a
        simulation (``eq:DimpleScaling`` predicts ``p = -1/4`` and ``-1/2``).
    t_range : (float, float), optional
        Window of times used; default all.

    Returns
    -------
    PowerLawFit
    """
    t = np.asarray(t, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if t.shape != y.shape:
        raise ValueError(f"`t` and `y` must have the same length, got {t.size} and {y.size}.")
    if t_range is None:
        lo, hi = -np.inf, np.inf
    else:
        try:
            lo, hi = (float(v) for v in t_range)
        except (TypeError, ValueError):
            raise ValueError(f"`t_range` must be a pair (t_min, t_max), got {t_range!r}.") from None
        if not lo < hi:
            raise ValueError(f"`t_range` must satisfy t_min < t_max, got {t_range!r}.")
    sel = np.isfinite(t) & np.isfinite(y) & (t >= lo) & (t <= hi)
    if np.any(sel & ((t <= 0) | (y <= 0))):
        raise ValueError("`t` and `y` must be positive inside `t_range` for a log-log fit.")
    if sel.sum() < MIN_FIT_POINTS:
        raise ValueError(f"`t_range` must contain at least {MIN_FIT_POINTS} finite points, got {int(sel.sum())}.")
    lt, ly = np.log(t[sel]), np.log(y[sel])
    n = lt.size
    lt_mean = lt.mean()
    sxx = np.sum((lt - lt_mean) ** 2)
    if sxx <= 0.0:
        raise ValueError("`t` must take at least two distinct values inside `t_range`.")
    slope = np.sum((lt - lt_mean) * (ly - ly.mean())) / sxx
    icept = ly.mean() - slope * lt_mean
    resid = ly - (icept + slope * lt)
    stderr = math.sqrt(np.sum(resid**2) / (n - 2) / sxx) if n > 2 else math.nan
    return PowerLawFit(
        exponent=float(slope),
        stderr=float(stderr),
        prefactor=float(math.exp(icept)),
        n_points=int(n),
        t_range=(float(t[sel].min()), float(t[sel].max())),
    )
