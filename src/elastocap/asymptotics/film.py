"""Thin-film asymptotics: the regularised steady state and the contact time of the dimple.

With the disjoining pressure of :mod:`elastocap.contact` the membrane never touches the plate:
where the sharp model has contact (``H = 0`` on ``R < C``, ``eq:ContactCondition``-
``eq:ContactVol``) the regularised model has a flat film.  This module gives the leading
correction in the film thickness ``eps`` by matched asymptotics, and the times at which the
sharp dynamics would first feel the film.

Regularised equilibrium (uniform liquid pressure ``-P_s``, ``P_s = 2/H_M``)
---------------------------------------------------------------------------
* **Film** (``R < C``): ``-(1/Gamma) lap H - Pi(H) = -P_s`` with ``H`` flat gives
  ``Pi(h_f) = P_s``, the flat-film thickness :meth:`~elastocap.contact.ContactModel.film_thickness`.
  For ``W = 0``, ``Pi = 2 eps^8/H^9`` and ``h_f = eps^(8/9) H_M^(1/9)``.
* **Edge layer**: multiplying the planar balance ``H''/Gamma = P_s - Pi(H)`` by ``H'`` and
  integrating from the film gives ``H'^2/(2 Gamma) = P_s (H - h_f) + e(H) - e(h_f)`` with the film
  energy ``e(H) = int_H^inf Pi``.  Far from the film (``e(H) -> 0``) this is the first integral
  of the outer parabola ``H = delta + sigma (R - C) + Gamma P_s (R - C)^2/2``,
  ``H'^2/(2 Gamma) = sigma^2/(2 Gamma) + P_s (H - delta)``, if
  ``sigma = sqrt(2 Gamma W)`` (the Young-Dupre slope of the statics) and

      delta = h_f + (W + e(h_f)) / P_s + K / (Gamma C P_s),

  where ``K`` (:func:`edge_curvature_integral`) carries the axisymmetric term ``H'/R`` across the
  layer: O(eps sqrt(W/Gamma)), the same order as ``h_f`` with adhesion, negligible without.

  For ``W = 0``, ``e(H) = (eps/H)^8/4`` and ``Pi(h_f) = P_s`` give ``e(h_f) = P_s h_f / 8``, so
  ``delta = (9/8) h_f``: the outer membrane is the sharp contact solution lifted by
  ``(9/8) eps^(8/9) H_M^(1/9)``.  For ``W > 0`` the film sits at the energy minimum
  (``e(h_f) = -W + O(eps^2 P_s^2)``) and ``delta = h_f + O(eps^2)``, ``h_f ~ eps (A/B)^(1/6)``.
* **Outer** (``C < R < R_M``): ``lap H = Gamma P_s`` with ``H(C) = delta``, ``H'(C) = sigma``,
  the meniscus height ``H_M``, the dry slope condition ``eq:BCmeniscus`` and the volume
  ``pi C^2 h_f + 2 pi int_C^R_M R H dR = 1`` -- three equations for ``(R_M, H_M, C)``
  (:func:`film_residuals`), which at ``eps = 0`` are the sharp statics with adhesion ``W``
  (for ``W = 0`` exactly ``eq:ContactCondition``-``eq:ContactVol``).

The corrections to the steady state are therefore ``O(eps^(8/9))`` for ``W = 0`` and ``O(eps)``
for ``W > 0``; the neglected terms (the edge layer's own volume, and curvature corrections inside
the layer beyond ``K``) are smaller by the layer width over ``C``: ``eps^(4/9)`` for ``W = 0``
(the layer is ``sqrt(h_f/(Gamma P_s))`` wide), ``eps/sigma`` for ``W > 0``.  Measured against the
discrete steady state (:func:`elastocap.asymptotics.film_study.regularised_steady_state`,
extrapolated in the mesh): 1e-8 relative at Gamma = 1000, eps = 1e-3.

Contact time of the dimple
--------------------------
Before the film acts, the neck of the draining dimple thins like ``H_min ~ hmin_coef t^(-1/2)``
(``eq:DimpleScaling``; ``hmin_coef = alpha g_min C_inf Pi^(-1/2)`` from
:func:`~elastocap.asymptotics.dimple_prediction`, ``Pi = 2/H_M^inf``).  It reaches ``theta``
times the flat-film thickness ``h_f(Pi)`` at

    t_c = (hmin_coef / (theta h_f))^2   ~ eps^(-16/9)   (W = 0),

and a gap of ``theta eps`` at ``(hmin_coef/(theta eps))^2 ~ eps^(-2)``
(:func:`contact_time_prediction`).  For ``theta >= 2`` the repulsion there is below
``theta^-9 = 0.2 %`` of the suction, so the sharp law holds up to ``t_c``.  (A threshold
``theta eps`` is a poor definition: the film under the suction ``Pi`` is ``(H_M/eps)^(1/9) eps``
thick, more than ``2 eps`` once ``H_M > 512 eps``, and the neck may never reach ``2 eps``.)

The sealed meniscus
-------------------
At large Gamma the meniscus seals (``H_M -> 0`` in finite time in the sharp model).  With a film
it comes to rest on the film, and the same first integral across the meniscus edge layer, now
from the film (``H = h_f``, slope 0) to the meniscus (``H = H_M``, the dry slope
``s = (H_inf - H_M)/(R_M |log R_M|)`` of ``eq:BCmeniscus``) at the uniform suction ``2/H_M``, reads

    s^2/(2 Gamma) = 2 - P_s h_f + e(H_M) - e(h_f),      P_s = 2/H_M

(:func:`sealed_meniscus_height`).  For ``W = 0``, with ``u = H_M/eps`` this is
``s^2/(2 Gamma) = 2 - (9/4) u^(-8/9) + u^(-8)/4``, whose right side vanishes with its slope at
``u = 1``: ``H_M -> eps`` as the dry slope goes to zero (``u - 1 ~ (3/8) s/sqrt(2 Gamma)``), and
``H_M = 1.15 eps`` at Gamma = 1000, H_inf = 5 just after the seal (``s^2/(2 Gamma) = 0.09``).
So ``H_M > eps`` and the film under it, ``u^(1/9) eps``, is thicker than ``eps``.  The meniscus
suction can hold a dry slope up to ``s^2/(2 Gamma) = 2 + W`` (the meniscus acts as an adhesive line of energy
``2 gamma cos(theta)``, plus the solids' ``w``), so the seal reopens when the spreading drop
reaches the radius ``R_open`` at which ``H_inf/(R_open |log R_open|) = sqrt(2 Gamma (2 + W))``
(:func:`reopening_radius`); the force is then ``F_open = (2 pi/Gamma) H_inf/|log R_open|``.

While sealed, the liquid reaching the advancing meniscus crosses a ring of film of width ``l``
next to it; there the film is flat, ``P = -Pi(H)``, so the flux
``Q = -H^3 dP/dR`` integrates to ``Q l = int_0^(2/H_M) H(p)^3 dp`` (for ``W = 0``:
``3 eps^(8/3) H_M^(-2/3)``) and the kinematic condition ``dR_M/dt = Q/H_M`` gives the ring law

    U l = 3 eps (eps/H_M)^(5/3)   (W = 0; about 2.4 eps)

(:func:`ring_flux`): a ring of film ``l ~ eps/U`` wide, thinner as ``eps -> 0``.

Both laws hold on meshes that resolve the meniscus edge layer, ``~H_M/s`` wide (0.05-0.09 eps
in R at Gamma = 1000): measured within 0.4 % (``H_M``) and 2-4 % (ring law, t < 0.1) at
eps = 1e-3 with last cells eps/90 wide.  The default 320-cell mesh puts its last node 6e-4 from
the meniscus; its ghost-node ``H_M`` is then 7-55 eps instead of 1.15 eps, and the sealed stage
runs 2-3x too slowly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..contact import ContactModel
from ..params import check_positive
from ..physics import Physics

__all__ = [
    "RegularisedEquilibrium",
    "film_residuals",
    "regularised_equilibrium_asymptotic",
    "edge_offset",
    "edge_curvature_integral",
    "ContactTimePrediction",
    "contact_time_prediction",
    "sealed_meniscus_height",
    "reopening_radius",
    "ring_flux",
    "STEADY_STATE_EXPONENT",
    "CONTACT_TIME_EXPONENT",
]

#: leading power of eps in the steady-state correction: eps^(8/9) without adhesion (the film
#: under a suction P_s is (2 eps^8/P_s)^(1/9) thick), eps with adhesion (film at the energy minimum)
STEADY_STATE_EXPONENT = {False: 8.0 / 9.0, True: 1.0}

#: t_c ~ h_f^-2 ~ eps^(-16/9) for a threshold proportional to the film thickness (W = 0)
CONTACT_TIME_EXPONENT = -16.0 / 9.0

_NEWTON_TOL = 1e-11  # relative step; the quadrature of K leaves residuals ~1e-13
_NEWTON_MAXITER = 60


def _model(physics) -> ContactModel:
    """The film law of ``physics`` (an :class:`elastocap.physics.Physics`; its film and adhesion)."""
    if isinstance(physics, Physics):
        return physics.contact
    raise ValueError(f"`physics` must be an elastocap.Physics, got {physics!r}.")


def edge_offset(
    physics: Physics, suction: float, gamma: float | None = None, c: float | None = None
) -> tuple[float, float]:
    """``(h_f, delta)``: flat-film thickness and lift of the outer membrane (module docstring).

    ``delta = h_f + (W + e(h_f))/P_s + K/(Gamma C P_s)``: ``(9/8) h_f`` for ``W = 0``; both 0
    without a film.  With ``gamma`` and the edge radius ``c`` the curvature term ``K`` of the
    edge layer (:func:`edge_curvature_integral`) is included; it is O(eps sqrt(W/Gamma)/C)
    -- the same order as ``h_f`` when ``W > 0`` (measured: -1.9 % of ``h_f`` at Gamma = 100,
    W = 0.01 and -6.4 % at W = 0.1, C ~ 0.6), negligible for ``W = 0`` (+0.03 %).
    """
    contact = _model(physics)
    suction = check_positive("suction", suction)
    if contact.sharp:
        return 0.0, 0.0
    h_f = contact.film_thickness(suction)
    delta = h_f + (contact.adhesion + float(contact.film_energy(h_f))) / suction
    if gamma is not None and c is not None:
        delta += edge_curvature_integral(physics, suction, gamma) / (gamma * c * suction)
    return h_f, delta


def edge_curvature_integral(physics: Physics, suction: float, gamma: float) -> float:
    """``K = int (H'_edge - H'_outer) dH`` over the edge layer, both slopes as functions of ``H``.

    The axisymmetric term ``H'/R`` of the Laplacian adds ``(1/(Gamma R)) int H'^2 dR`` to the
    first integral; across the thin edge layer (``R ~ C``) the difference between the layer's
    ``H'_edge = sqrt(2 Gamma (P_s (H - h_f) + e(H) - e(h_f)))`` and the outer parabola's
    ``H'_outer = sqrt(2 Gamma (P_s (H - h_f) - e(h_f)))`` leaves ``K/(Gamma C)``, which shifts
    the outer membrane by ``K/(Gamma C P_s)``.  ``K < 0`` with adhesion (the attraction slows
    the rise); quadrature in ``log H`` from ``h_f`` to ``1e5 h_f``.
    """
    from scipy.integrate import quad

    contact = _model(physics)
    if contact.sharp:
        return 0.0
    h_f = contact.film_thickness(suction)
    e_f = float(contact.film_energy(h_f))

    def integrand(s):
        h = h_f * math.exp(s)
        edge = suction * (h - h_f) + float(contact.film_energy(h)) - e_f
        outer = suction * (h - h_f) - e_f
        return (math.sqrt(2.0 * gamma * max(edge, 0.0)) - math.sqrt(2.0 * gamma * max(outer, 0.0))) * h

    # without adhesion H'_outer vanishes below h_f + e(h_f)/P_s: a kink, integrated piecewise
    kink = math.log1p(e_f / (suction * h_f)) if e_f > 0.0 else 0.0
    pieces = [(0.0, kink), (kink, math.log(1e5))] if kink > 0.0 else [(0.0, math.log(1e5))]
    return float(sum(quad(integrand, a, b, limit=200, epsabs=1e-16, epsrel=1e-9)[0] for a, b in pieces))


def film_residuals(x, gamma: float, hinf: float, physics: Physics) -> np.ndarray:
    """Residuals of the leading-order regularised equilibrium in ``x = (R_M, H_M, C)``.

    ``[H(R_M) - H_M, R_M log(R_M) H'(R_M) - (H_M - H_inf), volume - 1]`` for the outer profile
    ``H = delta + b log(R/C) + Gamma P_s (R^2 - C^2)/4``, ``b = C (sigma - Gamma P_s C/2)``
    (module docstring); with ``film = 0`` they are the sharp statics with adhesion ``W``.
    """
    r, h, c = (float(v) for v in x)
    ps = 2.0 / h
    sigma = math.sqrt(2.0 * gamma * physics.adhesion)
    h_f, delta = edge_offset(physics, ps, gamma, c)
    a = 0.25 * gamma * ps
    b = c * (sigma - 2.0 * a * c)
    lrc = math.log(r / c)
    h_r = delta + b * lrc + a * (r * r - c * c)
    slope = b / r + 2.0 * a * r
    outer = (
        delta * 0.5 * (r * r - c * c)
        + b * (0.5 * r * r * lrc - 0.25 * (r * r - c * c))
        + 0.25 * a * (r * r - c * c) ** 2
    )
    return np.array(
        [h_r - h, r * math.log(r) * slope - (h - hinf), math.pi * c * c * h_f + 2.0 * math.pi * outer - 1.0]
    )


@dataclass(frozen=True)
class RegularisedEquilibrium:
    """Leading-order regularised contacting equilibrium (module docstring).

    Attributes
    ----------
    gamma, hinf : float
        Parameters.
    physics : Physics
        Film and adhesion.
    r_m, h_m, c : float
        Meniscus radius and height, edge of the film region.
    film_thickness, offset : float
        ``h_f`` under the suction ``2/H_M`` and the lift ``delta`` of the outer membrane.
    force : float
        ``F = (2 pi/Gamma)(H_M - H_inf)/log R_M`` (``eq:AdhesForce``).
    """

    gamma: float
    hinf: float
    physics: Physics
    r_m: float
    h_m: float
    c: float
    film_thickness: float
    offset: float
    force: float


def regularised_equilibrium_asymptotic(
    gamma: float, hinf: float, physics: Physics, start=None
) -> RegularisedEquilibrium:
    """Solve :func:`film_residuals` by Newton's method from the sharp statics (or ``start``).

    Parameters
    ----------
    gamma, hinf : float
        Deformability and clamp height with a stable contacting equilibrium of the statics
        at the same adhesion (``elastocap.equilibria(gamma, hinf, adhesion=W)``).
    physics : Physics
        Film thickness and adhesion.
    start : (R_M, H_M, C), optional
        Initial guess; default the sharp statics' stable contacting equilibrium.

    Raises
    ------
    ValueError
        Bad input, or no stable contacting equilibrium to start from.
    RuntimeError
        If Newton's method does not converge.
    """
    gamma = check_positive("gamma", gamma)
    hinf = check_positive("hinf", hinf)
    contact = _model(physics)
    if start is None:
        from ..statics import equilibria

        eqs = [e for e in equilibria(gamma, hinf, physics=physics) if e.contact and e.stable]
        if not eqs:
            raise ValueError(
                f"no stable contacting equilibrium at gamma={gamma:g}, hinf={hinf:g}, adhesion={contact.adhesion:g}."
            )
        start = (eqs[-1].r_m, eqs[-1].h_m, eqs[-1].c)
    x = np.array(start, dtype=float)
    step = 1e-7
    for _ in range(_NEWTON_MAXITER):
        f = film_residuals(x, gamma, hinf, physics)
        jac = np.empty((3, 3))
        for j in range(3):  # central differences: the residuals are smooth, 3x3
            dx = np.zeros(3)
            dx[j] = step * max(abs(x[j]), 1e-3)
            jac[:, j] = (
                film_residuals(x + dx, gamma, hinf, physics) - film_residuals(x - dx, gamma, hinf, physics)
            ) / (2.0 * dx[j])
        dx = np.linalg.solve(jac, -f)
        lam = 1.0
        while not (0.0 < x[2] + lam * dx[2] < x[0] + lam * dx[0] < 1.0 and x[1] + lam * dx[1] > 0.0):
            lam *= 0.5
            if lam < 1e-8:
                raise RuntimeError("regularised equilibrium: Newton step leaves 0 < C < R_M < 1")
        x = x + lam * dx
        if np.max(np.abs(dx) / np.abs(x)) < _NEWTON_TOL or np.max(np.abs(f)) == 0.0:
            break
    else:
        raise RuntimeError("regularised equilibrium: Newton did not converge")
    r, h, c = (float(v) for v in x)
    h_f, delta = edge_offset(physics, 2.0 / h, gamma, c)
    return RegularisedEquilibrium(
        gamma, hinf, physics, r, h, c, h_f, delta, 2.0 * math.pi / gamma * (h - hinf) / math.log(r)
    )


@dataclass(frozen=True)
class ContactTimePrediction:
    """When the sharp neck law ``H_min = hmin_coef t^(-1/2)`` reaches the film.

    Attributes
    ----------
    hmin_coef : float
        ``alpha g_min C_inf Pi^(-1/2)`` (``eq:DimpleScaling``).
    suction : float
        ``Pi = 2/H_M^inf``.
    film_thickness : float
        ``h_f(Pi)``, the flat film under the meniscus suction.
    theta : float
        Threshold factor.
    t_film : float
        ``(hmin_coef/(theta h_f))^2``: time at which ``H_min = theta h_f`` (``~ eps^(-16/9)``).
    t_eps : float
        ``(hmin_coef/(theta eps))^2``: time at which ``H_min = theta eps`` (``~ eps^(-2)``).
    """

    hmin_coef: float
    suction: float
    film_thickness: float
    theta: float
    t_film: float
    t_eps: float


def contact_time_prediction(gamma: float, hinf: float, physics: Physics, theta: float = 2.0) -> ContactTimePrediction:
    """Predicted contact time of the dimple neck (module docstring), for ``W = 0`` films."""
    from .dimple import dimple_prediction

    contact = _model(physics)
    theta = check_positive("theta", theta)
    if contact.sharp:
        raise ValueError("`physics` must have a film (film > 0): the sharp neck never closes.")
    if contact.adhesion:
        raise ValueError(
            "`physics` must have adhesion 0: the neck law eq:DimpleScaling is the statics without adhesion."
        )
    p = dimple_prediction(gamma, hinf)
    h_f = contact.film_thickness(p.suction)
    return ContactTimePrediction(
        p.hmin_coef,
        p.suction,
        h_f,
        theta,
        (p.hmin_coef / (theta * h_f)) ** 2,
        (p.hmin_coef / (theta * contact.film)) ** 2,
    )


def _dry_slope(hinf, r_m, h_m):
    """Slope ``(H_inf - H_M)/(R_M |log R_M|)`` of the dry log profile (``eq:BCmeniscus``)."""
    return (hinf - h_m) / (r_m * abs(math.log(r_m)))


def sealed_meniscus_height(gamma: float, hinf: float, r_m: float, physics: Physics) -> float:
    """Height ``H_M`` of a meniscus resting on the film at radius ``r_m`` (module docstring).

    Solves ``s^2/(2 Gamma) = 2 - P_s h_f + e(H_M) - e(h_f)`` (``P_s = 2/H_M``, ``h_f = h_f(P_s)``,
    ``s`` the dry slope) for ``H_M`` on ``(eps, H_inf)`` by bisection on ``log H_M`` (the excess
    of the suction's capacity over the bending needed increases with ``H_M``, so the root is
    unique).  ``H_M/eps`` is O(1) while ``r_m`` is below :func:`reopening_radius` and grows to
    O(``H_inf``/eps) past it: that is the seal reopening.  ``nan`` if there is no root.
    """
    gamma = check_positive("gamma", gamma)
    hinf = check_positive("hinf", hinf)
    r_m = check_positive("r_m", r_m)
    contact = _model(physics)
    if not r_m < 1.0:
        raise ValueError(f"`r_m` must be below 1, got {r_m!r}.")
    if contact.sharp:
        raise ValueError("`physics` must have a film (film > 0).")

    def excess(h_m):  # capacity of the suction minus the bending the dry slope needs
        ps = 2.0 / h_m
        h_f = contact.film_thickness(ps)
        s = _dry_slope(hinf, r_m, h_m)
        return (
            ps * (h_m - h_f) + float(contact.film_energy(h_m)) - float(contact.film_energy(h_f)) - s * s / (2.0 * gamma)
        )

    lo, hi = contact.film * (1.0 + 1e-9), hinf * (1.0 - 1e-12)
    if excess(lo) >= 0.0 or excess(hi) <= 0.0:
        return math.nan
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        if mid in (lo, hi):
            break
        lo, hi = (lo, mid) if excess(mid) > 0.0 else (mid, hi)
    return math.sqrt(lo * hi)


def reopening_radius(gamma: float, hinf: float, adhesion: float = 0.0) -> tuple[float, float]:
    """``(R_open, F_open)``: where a sealed meniscus lifts off, and the force there.

    ``H_inf/(R |log R|) = sqrt(2 Gamma (2 + W))`` on ``e^-1 < R < 1`` (the dry slope grows with R
    there), the ``eps -> 0`` limit of :func:`sealed_meniscus_height` losing its root;
    ``F_open = (2 pi/Gamma) H_inf/|log R_open|``.  ``nan`` if the slope is exceeded already at
    ``R = e^-1`` (the seal cannot form).
    """
    gamma = check_positive("gamma", gamma)
    hinf = check_positive("hinf", hinf)
    if adhesion < 0.0:
        raise ValueError(f"`adhesion` must be >= 0, got {adhesion!r}.")
    target = hinf / math.sqrt(2.0 * gamma * (2.0 + adhesion))  # = R |log R|
    lo, hi = math.exp(-1.0), 1.0
    if target >= lo:  # max of R |log R| is 1/e at R = 1/e
        return math.nan, math.nan
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        lo, hi = (mid, hi) if mid * abs(math.log(mid)) > target else (lo, mid)
    r = 0.5 * (lo + hi)
    return r, 2.0 * math.pi * hinf / (gamma * abs(math.log(r)))


def ring_flux(h_m: float, physics: Physics, order: int = 48) -> float:
    """``Q l = int_0^(2/H_M) H(p)^3 dp``: flux times width of a flat film ring (module docstring).

    ``H(p)`` is the flat film under the suction ``p`` (:meth:`ContactModel.film_thickness`); for
    ``W = 0`` the closed form is ``3 eps^(8/3) H_M^(-2/3)``.  Gauss-Legendre quadrature in
    ``u = (p H_M/2)^(1/3)``, which removes the ``p^(-1/3)`` singularity.
    """
    h_m = check_positive("h_m", h_m)
    contact = _model(physics)
    if contact.sharp:
        return 0.0
    pm = 2.0 / h_m
    x, w = np.polynomial.legendre.leggauss(order)
    u = 0.5 * (x + 1.0)
    total = 0.0
    for ui, wi in zip(u, w):
        total += 0.5 * wi * contact.film_thickness(pm * ui**3) ** 3 * 3.0 * pm * ui * ui
    return float(total)
