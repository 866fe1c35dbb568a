"""The contact model: a thin liquid film and solid-solid adhesion between membrane and plate.

The paper's model (``eq:EqlEqn``-``eq:ContactVol``, ``eq:PDE``-``eq:BCmeniscus``) treats
contact as sharp: the membrane lies on the plate (``H = 0``) with continuous slope at the edge
``R = C`` of the contact disc, and nothing acts between the two solids.  Its conclusion names
what is missing -- solid-solid adhesion and the physics of the last nanometres of gap.
:class:`ContactModel` holds both, as one frozen, hashable object that the statics, the
dynamics and the laboratory layer take (``film=0`` and ``adhesion=0`` is the paper exactly):

``adhesion`` W
    the work of adhesion ``w`` of the two solids across the liquid per unit area, in units of
    ``gamma cos(theta)``: ``W = w / (gamma cos theta)``.  In the sharp statics it sets the slope
    at which the tense membrane leaves the plate (small-slope Young-Dupre for a membrane,
    ``T h'(c)^2 / 2 = w``, i.e. ``H'(C) = sqrt(2 Gamma W)`` in the variables of ``eq:NonDim``).

``film`` eps
    the thickness of the liquid film that the membrane keeps on the plate (surface roughness or a
    precursor film), in units of ``V/L^2``.  In the dynamics it enters as a disjoining pressure.

Disjoining pressure
-------------------
With a film, the normal stress balance of the membrane, ``T lap h = -p`` (``eq:Poisson``),
gains the pressure ``pi(h)`` that the film exerts between the two surfaces:
``T lap h = -(p + pi(h))``, so that the liquid pressure that drives the flow ``eq:Flux`` is
``p = -T lap h - pi(h)``; in the dimensionless variables of ``eq:NonDim``

    P = -(1/Gamma) lap H - Pi(H).

We take the two-power form of Schwartz & Eley (J. Colloid Interface Sci. 202, 173, 1998) with
the exponents of a 9-3 wall potential (a Lennard-Jones 12-6 interaction integrated over a
half-space), ``x = eps / H``:

    Pi(H) = (A x^9 - B x^3) / eps,        A = B + 2.

Its two coefficients are fixed by two physical statements:

* ``A - B = 2``: at ``H = eps`` the film pushes back with the Laplace pressure ``2/eps`` of a
  meniscus of height ``eps``.  A meniscus can therefore pull the membrane down to ~``eps`` but
  not below (at the meniscus ``P = -2/H_M`` and ``-2/H_M + Pi(H_M) > 0`` once ``H_M < eps``):
  this removes the finite-time seal ``H_M -> 0`` of the sharp model.  The same bound holds in a
  neck: the gap can close to O(eps) and no further.
* ``min_H e(H) = -W`` for the film energy ``e(H) = int_H^inf Pi dH'``: the depth of the
  interaction energy is the adhesion energy, the standard link between a disjoining pressure
  and a work of adhesion.  Then ``W = (B/kappa) x0^2`` with ``kappa = 8/3`` and the minimum at
  ``x0 = (B / A)^(1/6)``; ``W`` increases monotonically with ``B`` and ``B(0) = 0``.

For ``W = 0`` it is a purely repulsive ``Pi = 2 eps^8 / H^9``; for ``W >> 1`` it tends to the
textbook form with ``Pi(eps) = 0`` and ``e(eps) = -W``.  Why these exponents: the repulsion is
short-ranged (``Pi / (2/eps) = (eps/H)^9``, below 1e-9 ten film thicknesses away), so runs
whose gaps stay well above ``eps`` are unchanged to many digits; the long-ranged ``H^-3``
attraction carries the adhesion energy; and for ``W = 0`` the film under a suction ``P_s``
has the thickness ``(2 eps^8 / P_s)^(1/9)``, which tends to zero almost linearly in ``eps``.

Link to the sharp statics: across the edge of a film region at uniform liquid pressure ``-P_s``
a first integral of ``-(1/Gamma) H'' = P + Pi(H)`` gives ``H'^2 / (2 Gamma) = -e(H_f) - P_s
H_f`` far from the film (thickness ``H_f``, where ``Pi(H_f) = P_s``): as ``eps -> 0`` this is
``W``, the Young-Dupre condition of the statics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .params import check_finite

__all__ = ["ContactModel", "SHARP", "FILM_EXPONENTS", "DEFAULT_FILM", "FILM_RANGE", "ATTRACTION_MAX", "ADHESION_MAX"]

#: film thickness used by the dynamics when none is given (``simulate(film=None)``): the
#: thickest film that changes runs without touchdown by about 1e-4 in F(t) (Gamma = 100,
#: H_inf = 5 to t = 1e4: 8.7e-5; thinner films cost 2-4 times more), 35 nm in the paper's main
#: experiment; measured by ``benchmarks/film.py`` (docs/film.md)
DEFAULT_FILM = 1e-3
#: film thicknesses ``eps`` (units of V/L^2) the dynamics accept, besides 0 (the sharp model).
#: Below 1e-12 the film's stiffness dPi/dH ~ 18/eps^2 leaves the range the integrator was measured on
#: (Gamma = 100, H_inf = 5 to t = 100 completes at 1e-12 with the dimple neck at 0.016, F equal to
#: the eps = 1e-3 run to 1e-9; a run with the neck on so thin a film was not measured) and near
#: 1e-308 its coefficients
#: overflow; above 0.1 the "film" is no longer thin against the gaps of the model (H_inf > 1/pi):
#: at eps = 10, H_inf = 5 the disjoining pressure lifts the flat membrane (F = -0.7 "completed").
FILM_RANGE = (1e-12, 0.1)
#: largest ``W eps^2`` the dynamics accept.  The film's attraction is long-ranged,
#: ``Pi ~ -(8/3) W eps^2 / H^3`` far from the plate, i.e. (4/3) W eps^2 / H^2 of the meniscus
#: suction 2/H at a gap H; above 1e-3 it acts across the whole gap (W = 1e6, eps = 1e-3 at
#: Gamma = 10, H_inf = 5 moves F by 6.5 % without any contact) and the film no longer stands
#: for the sharp adhesion of the statics.
ATTRACTION_MAX = 1e-3
#: largest adhesion W the dynamics accept whatever the film: W = 1e3 at eps = 1e-3 runs through
#: touchdown (Gamma = 100, H_inf = 5 to t = 100, 16236 steps); W = 1e21 at eps = 1e-12 (inside
#: ATTRACTION_MAX) fails at t = 0.09 with the neck at 5e-4, where the attraction B eps^2 / H^3
#: is 2e7, and W = 1e6 at eps = 1e-3 fails at t = 4e-3
ADHESION_MAX = 1e3
#: exponents (n, m) of the two-power disjoining pressure (module docstring)
FILM_EXPONENTS = (9, 3)
_N, _M = FILM_EXPONENTS
#: kappa of ``W = (B / kappa) x0^(m-1)`` (module docstring)
_KAPPA = (_N - 1) * (_M - 1) / (_N - _M)
#: A - B: the film's pressure at H = eps in units of 1/eps (module docstring)
_CONTACT_PRESSURE = 2.0
#: largest adhesion W: B ~ (8/3) W and its bisection stay finite (1e300 statics refuse anyway)
_MAX_ADHESION = 1e300


def _attraction(adhesion: float) -> float:
    """``B`` such that the film energy has depth ``adhesion`` (monotone scalar root)."""
    if adhesion == 0.0:
        return 0.0

    def depth(b):  # W(B) - adhesion, increasing in B
        return b / _KAPPA * (b / (b + _CONTACT_PRESSURE)) ** ((_M - 1) / (_N - _M)) - adhesion

    lo, hi = 0.0, max(4.0 * _KAPPA * adhesion, 1.0)
    while depth(hi) < 0.0:
        lo, hi = hi, 2.0 * hi
    for _ in range(200):  # bisection to round-off: cheap, done once per model
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        lo, hi = (mid, hi) if depth(mid) < 0.0 else (lo, mid)
    return 0.5 * (lo + hi)


@dataclass(frozen=True)
class ContactModel:
    """How the membrane and the plate interact near contact (module docstring).

    Parameters
    ----------
    film : float
        Film thickness ``eps >= 0`` in units of ``V/L^2``; 0 is the paper's sharp contact
        (no disjoining pressure).
    adhesion : float
        Dimensionless work of adhesion ``W = w / (gamma cos theta) >= 0`` (at most 1e300);
        0 is the paper.  A film and adhesion whose coefficient ``A/eps`` overflows are refused.

    Examples
    --------
    >>> m = ContactModel(film=1e-3)
    >>> round(m.disjoining_pressure(1e-3), 12)   # 2/eps at H = eps
    2000.0
    """

    film: float = 0.0
    adhesion: float = 0.0

    def __post_init__(self):
        for name in ("film", "adhesion"):
            value = check_finite(name, getattr(self, name)) + 0.0  # -0.0 is 0
            if value < 0.0:
                raise ValueError(f"`{name}` must be a finite number >= 0, got {value!r}.")
            object.__setattr__(self, name, value)
        if self.adhesion > _MAX_ADHESION:
            raise ValueError(f"`adhesion` must be at most {_MAX_ADHESION:g}, got {self.adhesion!r}.")
        b = _attraction(self.adhesion)
        # not fields (eq and hash ignore them): B, and the coefficients A/eps, B/eps of the kernels
        object.__setattr__(self, "_b", b)
        if self.film > 0.0:
            a_eps = (b + _CONTACT_PRESSURE) / self.film
            if not math.isfinite(a_eps):  # Pi would be inf * 0 = NaN far from the plate
                raise ValueError(
                    f"`film` = {self.film!r} with `adhesion` = {self.adhesion!r}: the "
                    f"film's pressure scale A/eps = {a_eps} overflows (give a thicker film "
                    "or a smaller adhesion)."
                )
            object.__setattr__(self, "_a_eps", a_eps)
            object.__setattr__(self, "_b_eps", b / self.film)

    # ------------------------------------------------------------------ coefficients
    @property
    def sharp(self) -> bool:
        """True for the paper's sharp contact (no film)."""
        return self.film == 0.0

    @property
    def attraction(self) -> float:
        """``B`` of the module docstring (0 without adhesion)."""
        return self._b

    @property
    def repulsion(self) -> float:
        """``A = B + 2`` of the module docstring."""
        return self.attraction + _CONTACT_PRESSURE

    @property
    def kernel_coefficients(self) -> tuple[float, float]:
        """``(A/eps, B/eps)``: ``Pi = x^3 (A/eps x^6 - B/eps)``, ``x = eps/H`` (zeros if sharp)."""
        if self.film == 0.0:
            return 0.0, 0.0
        return self._a_eps, self._b_eps

    @property
    def contact_slope_squared_over_gamma(self) -> float:
        """``H'(C)^2 / Gamma = 2 W`` at the edge of sharp contact (Young-Dupre)."""
        return 2.0 * self.adhesion

    # ------------------------------------------------------------------ film laws
    def disjoining_pressure(self, h):
        """``Pi(H)`` (module docstring); zero for a sharp model.  Works on complex arrays."""
        if self.film == 0.0:
            return 0.0 * h
        x = self.film / h
        x3 = x * x * x
        if self._b == 0.0:
            return self._a_eps * (x3 * x3 * x3)
        return x3 * (self._a_eps * (x3 * x3) - self._b_eps)

    def disjoining_slope(self, h):
        """``dPi/dH``."""
        if self.film == 0.0:
            return 0.0 * h
        x = self.film / h
        x3 = x * x * x
        return (-9.0 * self.repulsion * x3 * x3 * x3 + 3.0 * self.attraction * x3) / (self.film * h)

    def film_energy(self, h):
        """``e(H) = int_H^inf Pi dH'`` per unit area, in units of ``gamma cos theta``."""
        if self.film == 0.0:
            return 0.0 * h
        x = self.film / h
        x2 = x * x
        return self.repulsion * x2**4 / 8.0 - self.attraction * x2 / 2.0

    def film_thickness(self, suction: float) -> float:
        """Thickness of a flat film under the liquid suction ``P_s = -P >= 0``: ``Pi(H_f) = P_s``.

        ``Pi`` decreases monotonically from infinity through ``P_s`` on ``H`` below the energy
        minimum, so the root is unique there (bisection on ``log H``).
        """
        suction = check_finite("suction", suction)
        if self.film == 0.0:
            return 0.0
        if suction < 0.0:
            raise ValueError(f"`suction` must be >= 0, got {suction!r}.")
        if self.attraction == 0.0:
            return self.film * (_CONTACT_PRESSURE / (self.film * suction)) ** (1.0 / 9.0) if suction > 0.0 else math.inf
        lo = self.film * 1e-3
        hi = self.film * (self.repulsion / self.attraction) ** (1.0 / 6.0)  # Pi = 0 here
        for _ in range(200):
            mid = math.sqrt(lo * hi)
            if mid in (lo, hi):
                break
            lo, hi = (mid, hi) if self.disjoining_pressure(mid) > suction else (lo, mid)
        return math.sqrt(lo * hi)

    def __str__(self) -> str:
        if self.sharp and self.adhesion == 0.0:
            return "sharp contact (paper)"
        return f"film {self.film:g}, adhesion {self.adhesion:g}"


#: the paper's model: sharp contact, no adhesion
SHARP = ContactModel()
