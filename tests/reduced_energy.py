"""The reduced energy of the statics: an independent check of equilibria and of their stability.

For a meniscus radius ``R_M`` and a contact radius ``C`` (``C = 0``: no contact), minimise the
energy of ``eq:QSEnergy``,

    U = (pi / Gamma) int_0^1 R H'^2 dR - 2 pi R_M^2 - pi W C^2,

over the membrane shape ``H`` alone, with the volume ``2 pi int_C^R_M R H dR = 1``, the clamp
``H(1) = H_inf`` and ``H = 0`` on the contact disc (``H'(0) = 0`` without contact).  The
Dirichlet energy is strictly convex and the constraints linear, so the minimiser is unique:
``H = k phi_1 + tau phi_2`` on ``(C, R_M)`` (a uniform pressure, free slope ``tau`` at ``C``) and
``H_inf + D log R`` outside, with ``H`` and ``H'`` continuous at ``R_M`` -- three linear equations
for ``(k, tau, D)``.  Neither the meniscus condition ``P = -2 / H_M`` nor the Young-Dupre slope
``tau = sqrt(2 Gamma W)`` is imposed: they are the stationarity conditions of the reduced
energy ``E(R_M, C)`` in ``R_M`` and ``C``.  Because the eliminated directions are all stable,
the number of negative eigenvalues of the Hessian of ``E`` is the number of unstable modes
of the equilibrium (its Morse index).  Nothing here uses the package's formulas.
"""

from __future__ import annotations

import math

import numpy as np

PI = math.pi


def energy_contact(r_m, c, gamma, hinf, adhesion):
    """Reduced energy and slope ``tau`` at ``C`` for a contact disc of radius ``c > 0``."""
    lg = math.log(r_m / c)
    phi1 = r_m * r_m - c * c - 2.0 * c * c * lg  # H = k phi1 + tau phi2 on (C, R_M)
    phi2 = c * lg
    dphi1, dphi2 = 2.0 * r_m - 2.0 * c * c / r_m, c / r_m
    i1 = 0.25 * (r_m**4 - c**4) - c * c * r_m * r_m * lg  # int_C^R_M R phi1 dR
    i2 = c * (0.5 * r_m * r_m * lg - 0.25 * (r_m * r_m - c * c))
    a = np.array([[phi1, phi2, -math.log(r_m)], [dphi1, dphi2, -1.0 / r_m], [2 * PI * i1, 2 * PI * i2, 0.0]])
    k, tau, d = np.linalg.solve(a, [hinf, 0.0, 1.0])
    amp = tau * c - 2.0 * k * c * c  # H' = 2 k R + amp / R
    dirichlet = k * k * (r_m**4 - c**4) + 2.0 * k * amp * (r_m * r_m - c * c) + amp * amp * lg - d * d * math.log(r_m)
    return PI / gamma * dirichlet - 2.0 * PI * r_m * r_m - PI * adhesion * c * c, tau


def energy_noncontact(r_m, gamma, hinf):
    """Reduced energy without contact (``H = H_0 + k R^2`` inside) and the centre height ``H_0``."""
    a = np.array(
        [[1.0, r_m * r_m, -math.log(r_m)], [0.0, 2.0 * r_m, -1.0 / r_m], [PI * r_m * r_m, 0.5 * PI * r_m**4, 0.0]]
    )
    h0, k, d = np.linalg.solve(a, [hinf, 0.0, 1.0])
    return PI / gamma * (k * k * r_m**4 - d * d * math.log(r_m)) - 2.0 * PI * r_m * r_m, h0


def gradient_and_hessian(eq, step=1e-4):
    """Central-difference gradient and Hessian of the reduced energy at an equilibrium.

    Variables ``(R_M, C)`` in contact, ``R_M`` alone otherwise; steps relative to each variable.
    Returns ``(gradient, eigenvalues, energy)``.
    """
    g, h, w = eq.gamma, eq.hinf, eq.adhesion
    if eq.contact:
        x0 = np.array([eq.r_m, eq.c])

        def f(x):
            return energy_contact(x[0], x[1], g, h, w)[0]
    else:
        x0 = np.array([eq.r_m])

        def f(x):
            return energy_noncontact(x[0], g, h)[0]

    n = len(x0)
    hs = step * x0
    grad = np.zeros(n)
    hess = np.zeros((n, n))
    for i in range(n):
        ei = np.zeros(n)
        ei[i] = hs[i]
        grad[i] = (f(x0 + ei) - f(x0 - ei)) / (2 * hs[i])
        for j in range(n):
            ej = np.zeros(n)
            ej[j] = hs[j]
            hess[i, j] = (f(x0 + ei + ej) - f(x0 + ei - ej) - f(x0 - ei + ej) + f(x0 - ei - ej)) / (4 * hs[i] * hs[j])
    return grad, np.linalg.eigvalsh(0.5 * (hess + hess.T)), f(x0)


def morse_index(eq, step=1e-4):
    """Number of negative eigenvalues of the reduced-energy Hessian, and the smallest |eigenvalue|."""
    _, eig, _ = gradient_and_hessian(eq, step)
    return int(np.sum(eig < 0.0)), float(np.min(np.abs(eig)))
