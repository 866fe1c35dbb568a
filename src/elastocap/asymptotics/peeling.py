"""Viscous peeling of the sealed drop: the laws of Lister, Peng & Neufeld in this model's variables.

After the meniscus seals onto the film (``docs/film.md``) the liquid sits in a central blister
whose edge advances over the film ring, peeling the sheet off it -- the problem of J. R. Lister,
G. G. Peng & J. A. Neufeld, "Viscous control of peeling an elastic sheet by bending and pulling",
Phys. Rev. Lett. 111, 154501 (2013).  Their propagation laws, derived here in the variables of
``eq:PDE`` (``H`` in ``V/L^2``, ``R`` in ``L``, time in ``t*``, ``P = -(1/Gamma)(lap H -
beta lap^2 H) - Pi(H)``, ``dH/dt = (1/R)(R H^3 P_R)_R``):

Near a front advancing at speed ``U`` into a film of thickness ``h_f`` the flow is locally
one-dimensional and steady in the front's frame, ``H^3 P_x = -U (H - h_f)`` (no flux far ahead).

* **Peeling by bending** (the tip shorter than the bending length ``sqrt(beta)``): ``P =
  (beta/Gamma) H_xxxx``, so ``(beta/Gamma) H^3 H''''' = -U (H - h_f)``.  With ``H = h_f eta``,
  ``x = L z``, ``L^5 = beta h_f^3/(Gamma U)``: ``eta''''' = (1 - eta)/eta^3``, ``eta -> 1`` ahead
  (three decaying modes, ``lambda^5 = -1``) and ``eta ~ K z^2/2`` behind (no cubic or quartic
  growth: the outer blister has a finite curvature).  The eigenvalue ``K = 1.3505``
  (:func:`bending_tip_constant`; Lister et al. give 1.35) sets the curvature ``kappa =
  H''`` the outer blister must have at its edge, ``kappa = K h_f / L^2``, i.e.

      U = K^(-5/2) (beta/Gamma) h_f^(1/2) kappa^(5/2)        (:func:`bending_peeling_speed`)

  -- dimensionally ``U = K^(-5/2) (B/(12 mu)) h_f^(1/2) kappa^(5/2)``.  The speed vanishes like
  ``h_f^(1/2)`` as the film thins: a bending sheet cannot be peeled off a dry substrate.
* **Peeling by pulling** (tension outside the bending length): the outer sheet meets the film
  at a slope ``theta``; the bending-tension layer of width ``sqrt(beta)`` turns it into the tip
  curvature ``kappa = theta/sqrt(beta)``, and the bending tip gives

      U = K^(-5/2) h_f^(1/2) theta^(5/2) / (Gamma beta^(1/4))   (:func:`pulling_peeling_speed`)

  -- dimensionally ``(T/(12 mu)) (h_f/l_b)^(1/2) theta^(5/2) K^(-5/2)``, ``l_b = sqrt(B/T)``.
  Without bending (the membrane) the tip is tension-dominated itself, ``H''' = Gamma U (H -
  h_f)/H^3``, Tanner's/Cox-Voinov's law ``theta^3 ~ 3 Gamma U log(l/h_f)``: the speed then
  depends on the film only logarithmically, the reading of ``docs/film.md`` for the membrane's
  sealed stage.

:func:`peeling_front` measures the front of a run's state (position, film, curvature, slope)
for the comparison (``benchmarks/bending_dynamics.py``, ``docs/bending.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

__all__ = [
    "bending_tip_constant",
    "bending_peeling_speed",
    "pulling_peeling_speed",
    "PeelingFront",
    "peeling_front",
    "FRONT_LEVEL",
]

#: the front is where the gap, going out from the blister, first falls below this many film
#: thicknesses h_f (the tip's shape is that of a travelling wave: any level in it moves at U)
FRONT_LEVEL = 2.0


@lru_cache(maxsize=None)
def bending_tip_constant(extent: float = 80.0) -> float:
    """``K`` of the bending tip ``eta''''' = (1 - eta)/eta^3`` (module docstring).

    ``solve_bvp`` on ``z`` in ``[-extent, 20]``: ahead, the two growing modes of the linearised
    equation (``lambda = exp(+-i pi/5)``) are excluded; behind, the far field of ``eta ~ K z^2/2``
    with its first corrections (``eta''' = -2/(3 K^2 z^2)``, ``eta'''' = 4/(3 K^2 z^3)``,
    ``eta'' = K + 2/(3 K^2 z)``) and the translation fixed by ``eta(-extent) = K extent^2/2``.
    Measured: 1.35019, 1.35033, 1.35043, 1.35046 for extents 30, 40, 60, 80.
    """
    from scipy.integrate import solve_bvp

    lam = np.exp(1j * np.pi / 5.0)
    w = lam ** (-np.arange(5))  # left eigenvector of the growing mode
    z0 = -float(extent)

    def fun(z, y, p):
        return np.vstack([y[1], y[2], y[3], y[4], (1.0 - y[0]) / y[0] ** 3])

    def bc(ya, yb, p):
        k = p[0]
        c = w @ (yb - np.array([1.0, 0.0, 0.0, 0.0, 0.0]))
        return np.array(
            [
                ya[4] - 4.0 / (3.0 * k * k * z0**3),
                ya[3] + 2.0 / (3.0 * k * k * z0**2),
                ya[2] - (k + 2.0 / (3.0 * k * k * z0)),
                c.real,
                c.imag,
                ya[0] - 0.5 * k * z0 * z0,
            ]
        )

    z = np.linspace(z0, 20.0, 4001)
    blend = 0.5 * (1.0 - np.tanh(z))
    eta = 1.0 + blend * 0.66 * z * z
    y = np.vstack([eta, np.gradient(eta, z), np.gradient(np.gradient(eta, z), z), np.zeros_like(z), np.zeros_like(z)])
    sol = solve_bvp(fun, bc, z, y, p=[1.33], tol=1e-10, max_nodes=500000)
    if not sol.success:
        raise RuntimeError(f"the bending tip did not converge: {sol.message}")
    return float(sol.p[0])


def bending_peeling_speed(beta: float, gamma: float, h_f: float, kappa: float) -> float:
    """``U = K^(-5/2) (beta/Gamma) h_f^(1/2) kappa^(5/2)``: peeling by bending (module docstring)."""
    return bending_tip_constant() ** -2.5 * beta / gamma * math.sqrt(h_f) * kappa**2.5


def pulling_peeling_speed(beta: float, gamma: float, h_f: float, theta: float) -> float:
    """``U = K^(-5/2) h_f^(1/2) theta^(5/2) / (Gamma beta^(1/4))``: pulling, with the bending tip."""
    return bending_tip_constant() ** -2.5 * math.sqrt(h_f) * theta**2.5 / (gamma * beta**0.25)


@dataclass(frozen=True)
class PeelingFront:
    """The blister's edge in one output of a run (lengths in ``L``, heights in ``V/L^2``).

    Attributes
    ----------
    radius : float
        ``R_f``, where the gap first falls below ``FRONT_LEVEL h_f`` going out from the centre.
    film : float
        ``h_f``, the smallest gap of the film ring between the front and the meniscus.
    curvature : float
        ``kappa``, the largest ``H''`` of the sheet behind the front (the outer blister's edge
        curvature the bending tip must match; the tip itself rounds it off within ~``l_p``).
    slope : float
        ``theta``, the largest ``|H'|`` behind the front.
    tip : float
        ``l_p = sqrt(K h_f/kappa)``, the length of the bending tip.
    """

    radius: float
    film: float
    curvature: float
    slope: float
    tip: float


def peeling_front(result, k: int = -1, level: float = FRONT_LEVEL) -> PeelingFront | None:
    """The peeling front of output ``k`` of a Result with a film, or ``None`` without one."""
    eps = float(result.params.get("film", 0.0) or 0.0)
    H = np.asarray(result.h[k], dtype=float)
    R = np.asarray(result.nodes[k], dtype=float) * float(result.r_m[k])
    if not eps > 0.0 or H[0] < 30.0 * eps:
        return None
    ring = np.flatnonzero(H < 3.0 * eps)
    if ring.size < 3 or ring[0] < 3:
        return None
    i0 = int(ring[0])
    h_f = float(H[i0:].min())
    cut = level * h_f
    i = int(np.flatnonzero(H < cut)[0])
    if i < 2:
        return None
    r_f = R[i - 1] + (H[i - 1] - cut) / (H[i - 1] - H[i]) * (R[i] - R[i - 1])
    j = np.arange(1, i)
    slope = np.diff(H) / np.diff(R)
    curv = 2.0 * (slope[j] - slope[j - 1]) / (R[j + 1] - R[j - 1])
    behind = R[j] > 0.5 * r_f
    kappa = float(curv[behind].max())
    theta = float(np.abs(slope[:i]).max())
    return PeelingFront(float(r_f), h_f, kappa, theta, math.sqrt(bending_tip_constant() * h_f / kappa))
