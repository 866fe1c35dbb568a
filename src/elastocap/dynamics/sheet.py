"""The dry annulus of a sheet with bending stiffness: what it imposes on the wet disc at ``R_M``.

On ``R_M < R < 1`` there is no liquid and the sheet is quasi-static (its own relaxation is
instantaneous on the time scale of the flow), so it obeys the static sheet equation of the
bending model, ``lap H - beta lap^2 H = 0``, with the support at ``R = 1`` and ``H, H', H'', H'''``
continuous at ``R_M`` (a pressure step carries no line force).  Write ``kappa = lap H``,
``l = sqrt(beta)`` and ``D = H - H_inf``.  Then ``kappa - beta lap kappa = 0`` and

    kappa = c i(R) + d k(R),    D = a + b log R + beta kappa,
    i(R) = I0(R/l) / I0(1/l),   k(R) = K0(R/l) / K0(R_M/l)

(``i`` is the clamp layer, 1 at ``R = 1``; ``k`` the meniscus layer, 1 at ``R_M``).  The support:

* ``D(1) = 0`` gives ``a = -beta kappa(1)``;
* clamped, ``H'(1) = 0``: ``b = -beta kappa'(1)``; pinned and moment-free,
  ``H''(1) + nu H'(1) = 0`` (with ``kappa'' = kappa/beta - kappa'/R``): ``b = -beta kappa'(1) +
  e kappa(1)`` with ``e = 1/(1 - nu)``.  So ``b = -beta kappa'(1) + e kappa(1)``, ``e = 0`` clamped.

``R (H' - beta kappa') = b`` is the same at every radius of the dry annulus (its derivative is
``R (lap H - beta lap^2 H) = 0``): it is the vertical force, ``F = 2 pi b / Gamma``, which at the
clamp reads ``F = (2 pi/Gamma)[H'(1) - beta (lap H)'(1)]``.

Two free coefficients remain, ``(c, d)``, and the four continuity conditions at ``R_M`` leave two
conditions on the wet problem.  With ``D_M = H_M - H_inf``, ``D'_M = H'(R_M)``, ``L = log R_M``:

    D_M / beta  = G11 c + G12 d,     D'_M / beta = G21 c + G22 d,
    kappa_M     = i_M c + d,         kappa'_M    = i'_M c + k'_M d,

    G11 = i_M - 1 - i'(1) L + (e/beta) L,     G12 = 1 - k(1) - k'(1) L + (e/beta) k(1) L,
    G21 = i'_M - i'(1)/R_M + e/(beta R_M),    G22 = k'_M - k'(1)/R_M + e k(1)/(beta R_M),

so that, under gap control (``H_inf`` given), ``(kappa_M, kappa'_M) = M (D_M, D'_M)`` with
``M = K G^-1 / beta`` (:meth:`DryAnnulus.gap_relations`).  At ``beta -> 0`` (clamped) the first row
reads ``l kappa_M = D_M/(R_M L) - D'_M + O(l)``: the membrane's slope condition ``eq:BCmeniscus``
with a bending correction, and the second ``kappa'_M = -kappa_M / l``: the meniscus layer.

Under force control (``b = Gamma L_load/(2 pi)`` given, ``H_inf`` free) the conditions are
``R_M (D'_M - beta kappa'_M) = b`` and ``kappa'_M = p kappa_M + r b``
(:meth:`DryAnnulus.load_relations`), and ``H_inf = H_M - D_M`` follows (:meth:`DryAnnulus.clamp_offset`).
The relations are written so that no exponentially small determinant is inverted (``i_M`` and
``k(1)`` are ~``exp(-(1 - R_M)/l)``).

Scaled Bessel functions (``scipy.special.ive``, ``kve``) with the exponents combined analytically
keep every quantity finite for ``beta`` down to 1e-8 (``l = 1e-4``, arguments up to 1e4).
Every function takes ``R`` real or complex (scalar or array): the complex-step Jacobian
differentiates through them (:meth:`DryAnnulus.layers` evaluates the Bessel functions as
first-order jets).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import ive, kve

__all__ = ["DryAnnulus", "edge_factor"]


def edge_factor(edge: str, poisson_ratio: float) -> float:
    """``e`` of the support: 0 clamped, ``1/(1 - nu)`` pinned (module docstring)."""
    return 0.0 if edge == "clamped" else 1.0 / (1.0 - poisson_ratio)


class DryAnnulus:
    """The quasi-static dry sheet ``R_M < R < 1`` of bending stiffness ``beta`` (module docstring).

    Parameters
    ----------
    beta : float
        ``beta = B / (T L^2) > 0``.
    edge : {"clamped", "pinned"}
    poisson_ratio : float
        ``nu`` of the pinned edge's moment-free condition.
    """

    def __init__(self, beta: float, edge: str = "clamped", poisson_ratio: float = 0.5):
        self.beta = float(beta)
        self.ell = math.sqrt(self.beta)
        self.edge, self.nu = edge, float(poisson_ratio)
        self.e = edge_factor(edge, self.nu)
        big = 1.0 / self.ell
        self._big = big
        self._i0x = float(ive(0, big))
        self._di1 = float(ive(1, big)) / (self._i0x * self.ell)  # i'(1)
        self._k0x = float(kve(0, big))
        self._k1x = float(kve(1, big))

    # ------------------------------------------------------------------ layer functions
    def layers(self, R):
        """``(i_M, i'_M, k'_M, k(1), k'(1))`` at meniscus radius ``R`` (``i'(1)`` is a constant).

        A complex ``R`` is treated as a first-order jet ``R0 + i delta``: value at ``R0`` plus
        ``i delta`` times the derivative, from the real Bessel functions (``I0' = I1``,
        ``I1' = I0 - I1/x``, ``K0' = -K1``, ``K1' = -K0 - K1/x``).  That is the complex step
        exactly; scipy's complex Bessel functions (AMOS) are not usable for it: they lose every
        digit of a 1e-30 imaginary part at some arguments (measured: ``ive(0, 24.8 + 1e-30j)``
        has an imaginary part 3e8 times too large).
        """
        ell, big = self.ell, self._big
        a = np.real(R) / ell
        i0, i1 = ive(0, a), ive(1, a)  # I0, I1 at a, times exp(-a)
        k0, k1 = kve(0, a), kve(1, a)  # K0, K1 at a, times exp(a)
        grow = np.exp(a - big) / self._i0x  # exp(a - 1/l) / I0e(1/l): I0(a)/I0(1/l) = i0 grow
        decay = np.exp(a - big) / k0  # K0(1/l) / K0(a) = kve0(1/l) decay
        ratio = k1 / k0  # K1/K0 at a
        i_m, di_m = i0 * grow, i1 * grow / ell
        dk_m = -ratio / ell
        k_1 = self._k0x * decay
        dk_1 = -self._k1x * decay / ell
        if not np.iscomplexobj(R):
            return i_m, di_m, dk_m, k_1, dk_1
        step = np.imag(R) / ell  # delta a
        return (
            i_m + 1j * step * (i1 * grow),
            di_m + 1j * step * ((i0 - i1 / a) * grow / ell),
            dk_m + 1j * step * ((1.0 + ratio / a - ratio * ratio) / ell),
            k_1 + 1j * step * (k_1 * ratio),
            dk_1 + 1j * step * (dk_1 * ratio),
        )

    def _g(self, R, lay):
        i_m, di_m, dk_m, k_1, dk_1 = lay
        L = np.log(R)
        eb = self.e / self.beta
        g11 = i_m - 1.0 - self._di1 * L + eb * L
        g12 = 1.0 - k_1 - dk_1 * L + eb * k_1 * L
        g21 = di_m - self._di1 / R + eb / R
        g22 = dk_m - dk_1 / R + eb * k_1 / R
        return g11, g12, g21, g22

    # ------------------------------------------------------------------ the two conditions
    def gap_relations(self, R):
        """``(m11, m12, m21, m22)``: ``kappa_M = m11 D_M + m12 D'_M``, ``kappa'_M = m21 D_M + m22 D'_M``."""
        lay = self.layers(R)
        i_m, di_m, dk_m = lay[0], lay[1], lay[2]
        g11, g12, g21, g22 = self._g(R, lay)
        det = self.beta * (g11 * g22 - g12 * g21)
        return (
            (i_m * g22 - g21) / det,
            (g11 - i_m * g12) / det,
            (di_m * g22 - dk_m * g21) / det,
            (dk_m * g11 - di_m * g12) / det,
        )

    def _load_matrix(self, lay):
        i_m, di_m, dk_m, k_1, dk_1 = lay
        e1 = -self.beta * self._di1 + self.e
        e2 = -self.beta * dk_1 + self.e * k_1
        return e1, e2, i_m * e2 - e1

    def load_relations(self, R):
        """``(p, r)``: ``kappa'_M = p kappa_M + r b`` when the force ``b = R (H' - beta kappa')`` is given."""
        lay = self.layers(R)
        i_m, di_m, dk_m = lay[0], lay[1], lay[2]
        e1, e2, det = self._load_matrix(lay)
        return (di_m * e2 - dk_m * e1) / det, (dk_m * i_m - di_m) / det

    def clamp_offset(self, R, kappa_m, b):
        """``D_M = H_M - H_inf`` of the dry sheet with meniscus curvature ``kappa_M`` and force ``b``."""
        lay = self.layers(R)
        i_m, k_1 = lay[0], lay[3]
        e1, e2, det = self._load_matrix(lay)
        c = (e2 * kappa_m - b) / det
        d = (i_m * b - e1 * kappa_m) / det
        return -self.beta * (c + d * k_1) + b * np.log(R) + self.beta * kappa_m

    def coefficients(self, R, d_m, b):
        """``(a, c, d)`` of the dry sheet with ``D_M`` and force ``b`` given (``b`` is the log coefficient)."""
        lay = self.layers(R)
        i_m, _, _, k_1, dk_1 = lay
        g11, g12, _, _ = self._g(R, lay)
        e1, e2, _ = self._load_matrix(lay)
        # D_M/beta - (e/beta - i'(1)) ... : D_M = beta (g11 c + g12 d) and b = e1 c + e2 d
        det = g11 * e2 - g12 * e1
        c = (d_m / self.beta * e2 - g12 * b) / det
        d = (g11 * b - e1 * d_m / self.beta) / det
        return -self.beta * (c + d * k_1), c, d

    def profile(self, radii, r_m: float, d_m: float, b: float):
        """``D = H - H_inf`` at ``radii`` in ``[R_M, 1]`` of the dry sheet with ``D_M`` and force ``b``."""
        radii = np.asarray(radii, dtype=float)
        a, c, d = self.coefficients(r_m, d_m, b)
        ell, big = self.ell, self._big
        x = radii / ell
        i_r = ive(0, x) * np.exp(x - big) / self._i0x
        k_r = kve(0, x) * np.exp(r_m / ell - x) / kve(0, r_m / ell)
        return a + b * np.log(radii) + self.beta * (c * i_r + d * k_r)
