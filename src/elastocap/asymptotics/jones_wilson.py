"""The Jones-Wilson neck similarity solution (appendix ``Ap:SimSoln``).

In the neck between the trapped dimple and the meniscus region the membrane
shape is self-similar (``eq:simProb``); rescaled by ``f(eta) = alpha g(eta/beta)``
it becomes the classic problem of Jones & Wilson (1978)::

    g^3 g''' = 1,      g' -> -1  (z -> -inf),      g'' -> k  (z -> +inf),

whose solution is unique up to a translation.  This module computes ``g`` and
the constant ``k`` (the paper quotes k ~ 1.21), and from it ``A``, ``alpha`` and
``beta`` of ``eq:SimSolnConsts``.

Method
------
The far-left behaviour is a one-parameter family modulo the symmetries of the
equation: with ``u = -z -> +inf`` every solution with ``g' -> -1`` is a
translate of

    g = u + c - (1/2) log u + (11/24 - c/2 + (1/4) log u) / u + O(log^2 u / u^2),

(the logarithm comes from ``g''' ~ -z^{-3}``; the quadratic mode is excluded by
``g' -> -1`` and ``c`` is the translation freedom).  We therefore take ``c = 0``,
start at ``u = U_START`` from this two-term expansion (truncation error in
``g'`` of order ``log^2 U / U^3``), and integrate the initial-value problem to
``z = Z_END`` with an 8th-order Runge-Kutta method at tight tolerance.  Since
``g''' = g^{-3}`` is integrable, ``g''(z)`` converges to ``k``; the remaining
tail ``int_Z^inf g^{-3} dz`` is added using the parabolic far-right form
``g ~ k z^2/2 + b z + d``.  Finally the solution is translated so that its
minimum lies at ``z = 0``.

The scaling symmetry ``g -> lam g(z/mu)`` with ``lam^4 = mu^3`` maps the slope
``-1`` to ``-s`` and ``k`` to ``s^5 k``; this is why errors in the start data
matter mainly through ``g'`` and why they are tiny here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

__all__ = ["JonesWilson", "jones_wilson", "left_asymptote", "similarity_constants"]

#: start of the integration, u = -z (far-left expansion is accurate to ~log^2(u)/u^3)
U_START = 1.0e5
#: end of the integration (far-right tail beyond is added analytically)
Z_END = 200.0
#: relative / absolute tolerances of the DOP853 integration
RTOL = 1.0e-13
ATOL = 1.0e-14
#: step of the finite difference in :meth:`JonesWilson.residual`
RESIDUAL_STEP = 1.0e-2
#: number of stored profile points
N_PROFILE = 2001


def left_asymptote(u, c: float = 0.0, order: int = 2):
    """Far-left expansion of ``g``, ``g'`` and ``g''`` at ``u = -z`` (u large).

    Parameters
    ----------
    u : float or array
        Distance to the left, ``u = -z > 0``.
    c : float
        The translation constant of ``g ~ -z + c - (1/2) log(-z)``.
    order : {1, 2}
        Number of correction terms beyond ``-z + c``: 1 keeps ``-(1/2) log u``,
        2 adds the ``(p + q log u)/u`` term.

    Returns
    -------
    numpy.ndarray
        ``[g, dg/dz, d2g/dz2]`` at ``z = -u``.
    """
    u = np.asarray(u, dtype=float)
    log_u = np.log(u)
    g = u + c - 0.5 * log_u
    gp = -(1.0 - 0.5 / u)
    gpp = 0.5 / u**2
    if order >= 2:
        # g'''(u) = -g^{-3} expanded to O(u^{-4}): (3c - 3/2 log u) u^{-4}
        p, q = 11.0 / 24.0 - 0.5 * c, 0.25
        a1, b1 = 0.5 * c - 5.0 / 24.0, -0.25
        a2, b2 = 1.0 / 6.0 - c, 0.5
        g = g + (p + q * log_u) / u
        gp = gp - (a1 + b1 * log_u) / u**2
        gpp = gpp + (a2 + b2 * log_u) / u**3
    return np.array([g, gp, gpp])


def similarity_constants(k: float) -> tuple[float, float, float]:
    """``(A, alpha, beta)`` of ``eq:SimSolnConsts`` for a given ``k``.

    ``A = (2^9 k)^{-1/4}``, ``alpha = 1/(2^7 A^2)``, ``beta = 1/(2^8 A^3)``;
    then ``f(eta) = alpha g(eta/beta)`` solves ``f^3 f''' = A/16`` with
    ``f' -> -2A`` and ``f'' -> 1`` (``eq:simProb``).
    """
    a = (2.0**9 * k) ** -0.25
    return a, 1.0 / (2.0**7 * a**2), 1.0 / (2.0**8 * a**3)


@dataclass(frozen=True)
class JonesWilson:
    """The solution of ``g^3 g''' = 1``, ``g' -> -1`` (left), ``g'' -> k`` (right).

    Normalised so that the minimum of ``g`` is at ``z = 0``.

    Attributes
    ----------
    k : float
        Far-right curvature ``lim g''``.
    A, alpha, beta : float
        Constants of ``eq:SimSolnConsts``.
    z, g : numpy.ndarray
        Stored profile (a sample of the dense solution).
    g_min : float
        Minimum gap ``g(0)``.
    c_left : float
        Left intercept: ``g = -z + c_left - (1/2) log(-z) + o(1)``.
    b_right, d_right : float
        Right parabola: ``g = k z^2/2 + b_right z + d_right + O(z^{-3})``.
    """

    k: float
    A: float
    alpha: float
    beta: float
    z: np.ndarray = field(repr=False)
    g: np.ndarray = field(repr=False)
    g_min: float
    c_left: float
    b_right: float
    d_right: float
    _sol: object = field(repr=False, compare=False)
    _z_range: tuple = field(repr=False, compare=False)

    def __call__(self, z, derivative: int = 0):
        """Evaluate ``g`` (or its first/second derivative) at ``z``.

        Inside the integrated range the dense output is used; outside, the
        far-field expansions.
        """
        if derivative not in (0, 1, 2):
            raise ValueError(f"`derivative` must be 0, 1 or 2, got {derivative!r}.")
        z = np.asarray(z, dtype=float)
        zl, zr = self._z_range
        out = np.empty(z.shape)
        inside = (z >= zl) & (z <= zr)
        if np.any(inside):
            out[inside] = self._sol(z[inside])[derivative]
        left = z < zl
        if np.any(left):
            out[left] = left_asymptote(-z[left], self.c_left)[derivative]
        right = z > zr
        if np.any(right):
            zz = z[right]
            out[right] = (
                0.5 * self.k * zz**2 + self.b_right * zz + self.d_right,
                self.k * zz + self.b_right,
                np.full(zz.shape, self.k),
            )[derivative]
        return out if out.ndim else float(out)

    def residual(self, z, h: float = RESIDUAL_STEP) -> np.ndarray:
        """``g^3 g''' - 1``, with ``g'''`` a 4th-order central difference of ``g''``.

        Meaningful where ``g'''`` is not tiny, i.e. ``|z| <~ 30``; use
        :meth:`curvature_jump` for an integral check on wide ranges.
        """
        z = np.asarray(z, dtype=float)
        d = [self(z + s * h, 2) for s in (-2.0, -1.0, 1.0, 2.0)]
        g3 = (d[0] - 8.0 * d[1] + 8.0 * d[2] - d[3]) / (12.0 * h)
        return self(z) ** 3 * g3 - 1.0

    def curvature_jump(self, z1: float, z2: float) -> tuple[float, float]:
        """``(g''(z2) - g''(z1), int g^{-3} dz over [z1, z2])``: equal for a solution."""
        from scipy.integrate import quad

        pts = [p for p in (-10.0, 0.0, 10.0) if z1 < p < z2]
        val, _ = quad(
            lambda s: self(s) ** -3,
            z1,
            z2,
            points=pts or None,
            epsabs=1e-15,
            epsrel=1e-12,
            limit=500,
        )
        return float(self(z2, 2) - self(z1, 2)), float(val)


def _rhs(_z, y):
    return [y[1], y[2], y[0] ** -3]


def _tail_curvature(g, gp, k, z_end):
    """``int_{z_end}^inf g^{-3} dz`` along the parabola with ``g'' = k``."""
    from scipy.integrate import quad

    def integrand(s):
        return (g + gp * s + 0.5 * k * s * s) ** -3

    val, _ = quad(integrand, 0.0, np.inf, epsabs=1e-16, epsrel=1e-12)
    return val


@lru_cache(maxsize=8)
def jones_wilson(u_start: float = U_START, z_end: float = Z_END, rtol: float = RTOL) -> JonesWilson:
    """Solve the Jones-Wilson problem (``eq:simProb`` rescaled) by shooting.

    Parameters
    ----------
    u_start : float
        Left start ``z = -u_start`` of the integration (>= 100).
    z_end : float
        Right end of the integration (>= 20); the tail is added analytically.
    rtol : float
        Relative tolerance of the DOP853 integration.

    Returns
    -------
    JonesWilson
    """
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    from ..params import check_positive

    u_start = check_positive("u_start", u_start)
    z_end = check_positive("z_end", z_end)
    rtol = check_positive("rtol", rtol)
    if u_start < 100.0:
        raise ValueError(f"`u_start` must be >= 100 for the far-left expansion, got {u_start}.")
    if z_end < 20.0:
        raise ValueError(f"`z_end` must be >= 20 for the far-right tail, got {z_end}.")
    sol = solve_ivp(
        _rhs,
        (-u_start, z_end),
        left_asymptote(u_start),
        method="DOP853",
        rtol=rtol,
        atol=ATOL,
        dense_output=True,
    )
    if not sol.success:  # pragma: no cover - smooth problem
        raise RuntimeError(f"Jones-Wilson integration failed: {sol.message}")
    g_end, gp_end, gpp_end = sol.y[:, -1]
    k = gpp_end
    for _ in range(3):  # fixed point: tail depends weakly on k
        k = gpp_end + _tail_curvature(g_end, gp_end, k, 0.0)
    # minimum of g: g' changes sign once (g'' > 0 everywhere)
    z_min = brentq(lambda s: sol.sol(s)[1], -50.0, 50.0, xtol=1e-14, rtol=1e-15)
    dense = sol.sol

    def shifted(s):
        return dense(np.asarray(s) + z_min)

    z_lo, z_hi = -u_start - z_min, z_end - z_min
    # far-right parabola in shifted coordinates from the end state
    # g = k x^2/2 + b x + d with x = z - z_hi exact up to O(tail); re-expand about 0
    b_end = gp_end - k * z_hi
    d_end = g_end - gp_end * z_hi + 0.5 * k * z_hi**2
    zs = np.concatenate(
        [
            -np.geomspace(-z_lo, 10.0, N_PROFILE // 4, endpoint=False),
            np.linspace(-10.0, 10.0, N_PROFILE // 2, endpoint=False),
            np.geomspace(10.0, z_hi, N_PROFILE - 3 * (N_PROFILE // 4)),
        ]
    )
    a, alpha, beta = similarity_constants(k)
    g_profile = shifted(zs)[0]
    zs.setflags(write=False)  # the result is cached: keep it immutable
    g_profile.setflags(write=False)
    return JonesWilson(
        k=float(k),
        A=float(a),
        alpha=float(alpha),
        beta=float(beta),
        z=zs,
        g=g_profile,
        g_min=float(dense(z_min)[0]),
        c_left=float(-z_min),
        b_right=float(b_end),
        d_right=float(d_end),
        _sol=shifted,
        _z_range=(z_lo, z_hi),
    )
