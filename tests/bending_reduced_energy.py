"""The reduced energy of the statics with bending: an independent check of equilibria and their stability.

For a meniscus radius ``R_M`` and a contact radius ``C`` (none: no contact) the energy

    Gamma U = pi int R (H'^2 + beta (lap H)^2) dR - pi beta (1 - nu) H'(1)^2 [pinned]
              - 2 pi Gamma R_M^2 - pi Gamma W C^2

is minimised over the sheet's shape alone, with the unit volume, the clamp ``H(1) = H_inf`` (and
``H'(1) = 0`` if clamped) and ``H = H' = 0`` at ``C`` (regularity at 0 without contact).  The
minimiser solves ``lap H - beta lap^2 H = lambda`` (a Lagrange multiplier) in the drop and 0
outside, smooth (C^3) across ``R_M``: here it is assembled from the raw homogeneous solutions
``1, log R, I0(R/l), K0(R/l)`` and ``R^2/4`` on *each side* of the meniscus, with the continuity
conditions written out and solved as one dense linear system, the volume and the energy by
adaptive quadrature.  Neither the meniscus condition ``lambda = 2 Gamma / H_M`` nor the contact
curvature ``H''(C+) = sqrt(2 Gamma W / beta)`` is imposed: they are the stationarity conditions of
``E(R_M, C)``.  The eliminated shape directions are stable (a strictly convex quadratic problem),
so the number of negative eigenvalues of the Hessian of ``E`` is the number of unstable modes of
the equilibrium.  Nothing here uses the package's closed forms.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad
from scipy.special import iv, kv

PI = math.pi


def _basis(r, ell, lo, order):
    """Derivatives ``order`` of ``[1, log R, I0(R/l)/I0(1/l), K0(R/l)/K0(lo/l), R^2/4]`` at ``r``."""
    x = r / ell
    s0, s1 = iv(0, 1.0 / ell), kv(0, lo / ell) if lo > 0 else 1.0
    if order == 0:
        return np.array([1.0, math.log(r), iv(0, x) / s0, kv(0, x) / s1, r * r / 4.0])
    if order == 1:
        return np.array([0.0, 1.0 / r, iv(1, x) / (ell * s0), -kv(1, x) / (ell * s1), r / 2.0])
    if order == 2:
        return np.array(
            [
                0.0,
                -1.0 / r**2,
                (iv(0, x) - iv(1, x) / x) / (ell**2 * s0),
                (kv(0, x) + kv(1, x) / x) / (ell**2 * s1),
                0.5,
            ]
        )
    d3i = (iv(1, x) - iv(0, x) / x + 2.0 * iv(1, x) / x**2) / ell**3
    d3k = -(kv(1, x) + kv(0, x) / x + 2.0 * kv(1, x) / x**2) / ell**3
    return np.array([0.0, 2.0 / r**3, d3i / s0, d3k / s1, 0.0])


def _laplacian(r, ell, lo):
    return _basis(r, ell, lo, 2) + _basis(r, ell, lo, 1) / r


def minimiser(r_m, c, gamma, hinf, beta, edge="clamped", nu=0.5):
    """Coefficients ``(wet[5], dry[5])`` of the constrained minimiser; ``wet[4]`` is ``lambda``."""
    ell = math.sqrt(beta)
    contact = c is not None and c > 0.0
    lo = c if contact else 0.0
    # unknowns: wet a0 a1 a2 a3 lam | dry b0 b1 b2 b3 (dry has no particular term)
    rows, rhs = [], []

    def wet(r, order):
        v = _basis(r, ell, lo, order)
        return np.concatenate([v, np.zeros(4)])

    def dry(r, order):
        v = _basis(r, ell, lo, order)
        return np.concatenate([np.zeros(5), v[:4]])

    for k in range(4):
        rows.append(wet(r_m, k) - dry(r_m, k))
        rhs.append(0.0)
    rows.append(dry(1.0, 0))
    rhs.append(hinf)
    rows.append(dry(1.0, 1) if edge == "clamped" else dry(1.0, 2) + nu * dry(1.0, 1))
    rhs.append(0.0)
    vol = np.zeros(9)
    for j in range(5):
        vol[j] = (
            2.0
            * PI
            * quad(lambda r: r * _basis(r, ell, lo, 0)[j], max(lo, 1e-300), r_m, epsabs=1e-14, epsrel=1e-13, limit=200)[
                0
            ]
        )
    rows.append(vol)
    rhs.append(1.0)
    if contact:
        rows += [wet(c, 0), wet(c, 1)]
        rhs += [0.0, 0.0]
        a = np.array(rows)
        sol = np.linalg.solve(a, rhs)
    else:  # regular at the centre: no log R, no K0
        a = np.array(rows)[:, [0, 2, 4, 5, 6, 7, 8]]
        s = np.linalg.solve(a, rhs)
        sol = np.array([s[0], 0.0, s[1], 0.0, s[2], s[3], s[4], s[5], s[6]])
    return sol[:5], np.concatenate([sol[5:], [0.0]]), lo


def reduced_energy(r_m, c, gamma, hinf, beta, adhesion=0.0, edge="clamped", nu=0.5):
    """``U`` (energy in units of ``gamma cos(theta) L^2``) of the constrained minimiser at ``(R_M, C)``."""
    ell = math.sqrt(beta)
    wet, dry, lo = minimiser(r_m, c, gamma, hinf, beta, edge, nu)

    def density(r, coef):
        d1 = coef @ _basis(r, ell, lo, 1)
        lap = coef @ _laplacian(r, ell, lo)
        return r * (d1 * d1 + beta * lap * lap)

    pts = [r_m - k * ell for k in (1, 3, 10) if r_m - k * ell > lo]
    e = quad(density, max(lo, 1e-300), r_m, args=(wet,), epsabs=1e-14, epsrel=1e-13, limit=400, points=pts)[0]
    pts = [v for v in (r_m + ell, r_m + 3 * ell, 1.0 - 3 * ell, 1.0 - ell) if r_m < v < 1.0]
    e += quad(density, r_m, 1.0, args=(dry,), epsabs=1e-14, epsrel=1e-13, limit=400, points=pts)[0]
    if edge == "pinned":
        h1 = dry @ _basis(1.0, ell, lo, 1)
        e -= beta * (1.0 - nu) * h1 * h1
    cc = c if (c is not None and c > 0.0) else 0.0
    return PI * e / gamma - 2.0 * PI * r_m * r_m - PI * adhesion * cc * cc


def contact_curvature(r_m, c, gamma, hinf, beta, edge="clamped", nu=0.5):
    """``H''(C+)`` of the constrained minimiser at ``(R_M, C)``."""
    wet, _, lo = minimiser(r_m, c, gamma, hinf, beta, edge, nu)
    return wet @ _basis(c, math.sqrt(beta), lo, 2)


def admissible_contact(r_m, c0, gamma, hinf, beta, edge="clamped", nu=0.5):
    """Without adhesion, the contact radius at which ``H''(C+) = 0`` near ``c0``.

    ``dE/dC = (pi beta C / Gamma) H''(C+)^2 >= 0`` at fixed ``R_M``: the energy rises with the contact,
    and a smaller contact than ``C*`` would make the sheet penetrate the plate (``H''(C+) < 0``), so
    a sharp-contact equilibrium is a constrained minimum in ``C`` (at the smallest admissible disc)
    and its stability is that of ``E(R_M, C*(R_M))``.
    """
    from scipy.optimize import brentq

    def f(log_c):  # near the onset C depends exponentially on the state: bracket in log C
        return contact_curvature(r_m, math.exp(log_c), gamma, hinf, beta, edge, nu)

    lo = hi = math.log(c0)
    top = math.log(0.5 * (c0 + r_m))
    for k in range(40):
        lo, hi = math.log(c0) - 0.05 * 2**k, min(math.log(c0) + 0.05 * 2**k, top)
        if f(lo) * f(hi) < 0.0:
            break
    return math.exp(brentq(f, lo, hi, xtol=1e-14, rtol=1e-14))


def energy_slope_in_c(r_m, c, gamma, hinf, beta, adhesion=0.0, edge="clamped", nu=0.5):
    """``dE/dC = (pi C / Gamma)(beta H''(C+)^2 - 2 Gamma W)`` at fixed ``R_M`` (the energy release of the
    contact edge; checked against differences of :func:`reduced_energy` in the tests).  Free of the
    quadrature's noise, so that the curvature in ``C`` is resolved for small contact discs."""
    k = contact_curvature(r_m, c, gamma, hinf, beta, edge, nu)
    return PI * c / gamma * (beta * k * k - 2.0 * gamma * adhesion)


def morse_index(eq, step=1e-4):
    """``(index, eigenvalues, gradient)`` of the reduced-energy Hessian at the equilibrium ``eq``.

    In adhesive contact the variables are ``(R_M, C)``: ``dE/dR_M`` by central differences of the
    energy, ``dE/dC`` by :func:`energy_slope_in_c`, and the Hessian by central differences of that
    gradient (the mixed entry from ``dE/dC``, the accurate one).  Without contact ``R_M`` alone;
    without adhesion in contact ``R_M`` along the admissible curve ``C*(R_M)`` (:func:`admissible_contact`).
    """
    g, h, b, w, edge, nu = eq.gamma, eq.hinf, eq.bending, eq.adhesion, eq.edge, eq.poisson_ratio
    hr = step * eq.r_m
    if eq.contact and w > 0.0:
        hc = step * eq.c

        def g_r(r, c):
            return (
                reduced_energy(r + hr, c, g, h, b, w, edge, nu) - reduced_energy(r - hr, c, g, h, b, w, edge, nu)
            ) / (2 * hr)

        def g_c(r, c):
            return energy_slope_in_c(r, c, g, h, b, w, edge, nu)

        r0, c0 = eq.r_m, eq.c
        grad = np.array([g_r(r0, c0), g_c(r0, c0)])
        h_rr = (g_r(r0 + hr, c0) - g_r(r0 - hr, c0)) / (2 * hr)
        h_cc = (g_c(r0, c0 + hc) - g_c(r0, c0 - hc)) / (2 * hc)
        h_cr = (g_c(r0 + hr, c0) - g_c(r0 - hr, c0)) / (2 * hr)
        eig = np.linalg.eigvalsh(np.array([[h_rr, h_cr], [h_cr, h_cc]]))
        return int(np.sum(eig < 0.0)), eig, grad
    if eq.contact:

        def f(r):
            return reduced_energy(r, admissible_contact(r, eq.c, g, h, b, edge, nu), g, h, b, 0.0, edge, nu)
    else:

        def f(r):
            return reduced_energy(r, None, g, h, b, w, edge, nu)

    r0 = eq.r_m
    grad = np.array([(f(r0 + hr) - f(r0 - hr)) / (2 * hr)])
    eig = np.array([(f(r0 + 2 * hr) - 2 * f(r0) + f(r0 - 2 * hr)) / (4 * hr * hr)])
    return int(np.sum(eig < 0.0)), eig, grad
