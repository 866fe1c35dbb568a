"""Linear stability of non-contacting equilibria (appendix ``Ap:LinStab``).

Perturb an equilibrium ``Hbar(R)``, ``Rbar`` at fixed ``(Gamma, H_inf)``:
``H = Hbar + eps f(R) e^{sigma t}``, ``R_M = Rbar + eps e^{sigma t}`` (the
meniscus amplitude is normalised to one; ``f`` is the Eulerian perturbation on
``0 < R < Rbar``).  Linearising ``eq:PDE`` with ``P = -Gamma^{-1} lap H``
(the base pressure is uniform) gives ``eq:LinStab1``::

    (1/R) [R Hbar^3 (lap f)']' + sigma Gamma f = 0,       I' = R f  (eq:LinStab2)

with, re-derived here from ``eq:BCsymm``-``eq:BCmeniscus`` and ``eq:VolND``
(they agree with ``eq:LinStabBCs``; with ``G = Hbar'(Rbar) = (H_M - H_inf)/(Rbar log Rbar)``
and ``delta H_M = f(Rbar) + G``):

* ``f'(0) = 0`` and ``(lap f)'(0) = 0`` (equivalent to ``f'''(0) = 0`` for a regular ``f``);
* volume: ``I(Rbar) = -Rbar H_M``;
* slope: ``f'(Rbar) + Hbar''(Rbar) = d/dR_M[(H_M - H_inf)/(R_M log R_M)]``, i.e.
  ``f' - f/(Rbar log Rbar) = -2 Gamma/H_M``;
* curvature: ``lap f(Rbar) = -2 Gamma delta H_M / H_M^2``;
* kinematics ``sigma = H_M^2 (lap f)'(Rbar) / Gamma`` follows from the ODE and the
  volume condition (integrate ``eq:LinStab1`` over the disc).

All lengths are scaled by ``Rbar`` (``x = R/Rbar``) in the solvers.  Two
independent methods:

``"spectral"``
    Chebyshev collocation of the even function ``f(x)`` (folded grid, no node at
    the origin, so regularity is built in) as a generalised eigenproblem
    ``A v = sigma B v`` for ``v = (f_j, delta)``: the two meniscus conditions
    replace the rows of the two outermost nodes and the kinematic condition is
    the evolution equation of ``delta``.  Converges spectrally in ``N``.
``"bvp"``
    ``scipy.integrate.solve_bvp`` on ``y = (f, f', lap f, Hbar^3 (lap f)', I)`` with
    the singular term at ``x = 0`` handled by ``S``, ``sigma`` an unknown
    parameter, the six conditions of ``eq:LinStabBCs`` and the spectral
    eigenpair as initial guess.

Contacting equilibria are not handled (the contact line is a free boundary of
its own): a ``ValueError`` is raised.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["growth_rate", "spectral_modes", "bvp_growth_rate", "meniscus_conditions"]

#: Chebyshev points on [-1, 1] (odd, so that x = 0 is not a node) for method="spectral"
N_CHEB = 41
#: default number of Chebyshev points used to seed the BVP
N_CHEB_GUESS = 41
#: solve_bvp tolerance and node cap
BVP_TOL = 1.0e-9
BVP_MAX_NODES = 20000
#: initial BVP mesh size
BVP_NODES = 201
#: largest relative difference between the spectral guess and the BVP answer
#: accepted as "the same mode" (otherwise the BVP converged to another mode)
MODE_MATCH_RTOL = 1.0e-3
METHODS = ("bvp", "spectral")
#: relative volume change above which an eigenvector is the inadmissible
#: volume-changing sigma = 0 mode
VOLUME_RTOL = 1.0e-3
#: rates below this multiple of H_M^3/(Gamma Rbar^4) count as zero when matching modes
ZERO_RATE = 1.0e-6


def _base(eq):
    """``(gamma, hinf, rbar, hm, G)`` of a non-contacting equilibrium, validated."""
    from ..params import check_positive

    for name in ("gamma", "hinf", "r_m", "h_m"):
        if not hasattr(eq, name):
            raise ValueError(f"`equilibrium` must have a `{name}` attribute (an Equilibrium).")
    if getattr(eq, "contact", False) or float(getattr(eq, "c", 0.0) or 0.0) > 0.0:
        raise ValueError(
            "`equilibrium` is contacting; growth_rate handles non-contacting equilibria only "
            "(use the discrete Jacobian of the dynamics solver for contacting states)."
        )
    gamma = check_positive("equilibrium.gamma", eq.gamma)
    hinf = check_positive("equilibrium.hinf", eq.hinf)
    rbar = check_positive("equilibrium.r_m", eq.r_m)
    hm = check_positive("equilibrium.h_m", eq.h_m)
    if rbar >= 1.0:
        raise ValueError(f"`equilibrium.r_m` must be < 1 (not flooded), got {rbar}.")
    if hm - gamma * rbar**2 / (2.0 * hm) < 0.0:
        raise ValueError("`equilibrium` has H(0) < 0: not a valid non-contacting equilibrium.")
    grad = (hm - hinf) / (rbar * math.log(rbar))
    return gamma, hinf, rbar, hm, grad


def meniscus_conditions(equilibrium, f, df, lap_f, vol_f):
    """Residuals of the three meniscus conditions of ``eq:LinStabBCs`` (``delta = 1``).

    Parameters
    ----------
    equilibrium : Equilibrium
        The non-contacting base state.
    f, df, lap_f : float
        ``f``, ``df/dR`` and ``lap f`` at ``R = Rbar`` (unscaled ``R``).
    vol_f : float
        ``I(Rbar) = int_0^Rbar R f dR``.

    Returns
    -------
    numpy.ndarray
        ``[I(Rbar) + Rbar H_M,  f' - f/(Rbar log Rbar) + 2 Gamma/H_M,
        lap f + 2 Gamma (f + G)/H_M^2]``; all zero for an admissible mode.  For the
        derivative ``f = dH/dR_M`` of the static family (at fixed Gamma, varying
        H_inf) the middle entry is ``-(dH_inf/dR_M)/(Rbar log Rbar)`` instead.
    """
    gamma, _hinf, rbar, hm, grad = _base(equilibrium)
    return np.array(
        [
            vol_f + rbar * hm,
            df - f / (rbar * math.log(rbar)) + 2.0 * gamma / hm,
            lap_f + 2.0 * gamma * (f + grad) / hm**2,
        ]
    )


def _hbar(x, gamma, rbar, hm):
    """Wet static profile and its x-derivative (``eq:EqlEqn``), x = R/Rbar."""
    h = hm - gamma * rbar**2 * (1.0 - x**2) / (2.0 * hm)
    hx = gamma * rbar**2 * x / hm
    return h, hx


def _cheb(n):
    """Chebyshev differentiation matrix and points x_j = cos(j pi / n) (Trefethen)."""
    x = np.cos(np.pi * np.arange(n + 1) / n)
    c = np.ones(n + 1)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** np.arange(n + 1)
    dx = x[:, None] - x[None, :]
    d = np.outer(c, 1.0 / c) / (dx + np.eye(n + 1))
    d -= np.diag(d.sum(axis=1))
    return d, x


def _even_operators(n):
    """Folded (even-function) first derivative and Laplacian on x_j > 0."""
    if n % 2 == 0 or n < 5:
        raise ValueError(f"`n` must be an odd integer >= 5, got {n!r}.")
    d, x = _cheb(n)
    h = (n + 1) // 2
    d2 = d @ d
    # u_{n-j} = u_j for even u: fold the columns of the negative half onto the positive one
    d1e = d[:h, :h] + d[:h, n : n - h : -1]
    d2e = d2[:h, :h] + d2[:h, n : n - h : -1]
    xp = x[:h]
    lap = d2e + d1e / xp[:, None]
    return xp, d1e, lap


def spectral_modes(equilibrium, n: int = N_CHEB):
    """Eigenvalues and eigenvectors of the Chebyshev discretisation of ``eq:LinStab1``.

    Parameters
    ----------
    equilibrium : Equilibrium
        A non-contacting equilibrium (fields ``gamma, hinf, r_m, h_m``).
    n : int
        Odd number of Chebyshev intervals on [-1, 1]; ``(n + 1)/2`` nodes in (0, 1].

    Returns
    -------
    sigma : numpy.ndarray
        Finite eigenvalues sorted by decreasing real part.
    x : numpy.ndarray
        The collocation nodes ``x = R/Rbar`` (``x[0] = 1``, the meniscus).
    vectors : numpy.ndarray
        Column ``i`` holds ``f(x)`` for ``sigma[i]`` normalised to a unit meniscus
        displacement (``delta = 1``).
    """
    from scipy.linalg import eig

    gamma, _hinf, rbar, hm, grad = _base(equilibrium)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
        raise ValueError(f"`n` must be an odd integer >= 5, got {n!r}.")
    xp, d1, lap = _even_operators(int(n))
    m = xp.size
    h, hx = _hbar(xp, gamma, rbar, hm)
    # Unknowns v = (f_j, L_j, delta) with L = lap f (a first-order-in-lap split:
    # collocating lap^2 directly has entries ~N^8 and loses ~1e-4 at N = 61).
    #   rows 0..m-1   : L - lap f = 0      (row 0 -> slope condition at x = 1)
    #   rows m..2m-1  : sigma f = -(Gamma Rbar^4)^{-1} [H^3 lap L + 3 H^2 H_x L_x]
    #                   (row m -> curvature condition at x = 1)
    #   row 2m        : kinematics sigma delta = H_M^2 (lap f)'(Rbar) / Gamma
    scale = 1.0 / (gamma * rbar**4)
    eye = np.eye(m)
    a = np.zeros((2 * m + 1, 2 * m + 1))
    b = np.zeros((2 * m + 1, 2 * m + 1))
    fs, ls, dl = slice(0, m), slice(m, 2 * m), 2 * m
    a[fs, fs] = -lap
    a[fs, ls] = eye
    a[ls, ls] = -scale * ((h**3)[:, None] * lap + (3.0 * h**2 * hx)[:, None] * d1)
    b[ls, fs] = eye
    log_r = math.log(rbar)
    a[0, :] = 0.0
    a[0, fs] = d1[0] / rbar
    a[0, 0] -= 1.0 / (rbar * log_r)
    a[0, dl] = 2.0 * gamma / hm
    a[m, :] = 0.0
    a[m, m] = 1.0 / rbar**2
    a[m, 0] = 2.0 * gamma / hm**2
    a[m, dl] = 2.0 * gamma * grad / hm**2
    b[m, :] = 0.0
    a[dl, ls] = hm**2 * d1[0] / (gamma * rbar**3)
    b[dl, dl] = 1.0
    w, v = eig(a, b)
    ok = np.isfinite(w) & (np.abs(v[2 * m, :]) > 0.0)
    w, v = w[ok], v[:, ok]
    vec = v[:m, :] / v[2 * m, :]
    # The linearised flow conserves volume, so the static perturbation that
    # changes the drop volume is an exact sigma = 0 mode of this eigenproblem.
    # It is not admissible (eq:VolND): drop modes whose volume change
    # Rbar^2 int_0^1 x f dx + Rbar H_M (delta = 1) does not vanish.
    vol = rbar**2 * (_volume_weights(n) @ vec) + rbar * hm
    keep = np.abs(vol) < VOLUME_RTOL * rbar * hm
    w, vec = w[keep], vec[:, keep]
    if w.size == 0:
        raise RuntimeError(f"no admissible mode resolved with n = {n}; increase n.")
    order = np.argsort(-w.real)
    return w.real[order], xp, vec[:, order].real


def _volume_weights(n):
    """Weights ``w`` with ``w @ f ~ int_0^1 x f(x) dx`` for even ``f`` on the folded grid."""
    from scipy.interpolate import BarycentricInterpolator

    xp, _, _ = _even_operators(n)
    xfull = np.concatenate([xp, -xp[::-1]])
    m = xp.size
    eye = np.eye(m)
    full = np.concatenate([eye, eye[::-1]], axis=0)  # even extension of each unit vector
    xg, wg = np.polynomial.legendre.leggauss(n + 8)
    xg, wg = 0.5 * (xg + 1.0), 0.5 * wg
    vals = BarycentricInterpolator(xfull, full)(xg)  # (len(xg), m)
    return (wg * xg) @ vals


def _bvp_guess(equilibrium, n, x_mesh):
    """Leading spectral eigenpair interpolated onto the BVP variables."""
    from scipy.interpolate import BarycentricInterpolator

    gamma, _hinf, rbar, hm, _grad = _base(equilibrium)
    sig, xp, vec = spectral_modes(equilibrium, n)
    f = vec[:, 0]
    _, d1, lap = _even_operators(n)
    fx = d1 @ f
    lf = lap @ f
    h, _ = _hbar(xp, gamma, rbar, hm)
    q = h**3 * (d1 @ lf)
    xfull = np.concatenate([xp, -xp[::-1]])

    def interp(vals, parity):
        full = np.concatenate([vals, parity * vals[::-1]])
        return BarycentricInterpolator(xfull, full)(x_mesh)

    y = np.vstack([interp(f, 1), interp(fx, -1), interp(lf, 1), interp(q, -1), np.zeros_like(x_mesh)])
    # I(x) = int_0^x s f(s) ds by the trapezoidal rule (a guess only)
    integrand = x_mesh * y[0]
    y[4, 1:] = np.cumsum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(x_mesh))
    return sig, y


def bvp_growth_rate(equilibrium, *, n_guess: int = N_CHEB_GUESS, tol: float = BVP_TOL, full_output=False):
    """Leading growth rate from ``solve_bvp`` on ``eq:LinStab1``-``eq:LinStabBCs``.

    Parameters
    ----------
    equilibrium : Equilibrium
        A non-contacting equilibrium.
    n_guess : int
        Chebyshev size of the spectral problem that seeds the BVP.
    tol : float
        ``solve_bvp`` tolerance.
    full_output : bool
        Also return the ``solve_bvp`` result (``x = R/Rbar``, ``y = (f, f_x, lap_x f,
        Hbar^3 (lap_x f)_x, I_x)`` in scaled units).

    Returns
    -------
    float or (float, OdeResult)
    """
    from scipy.integrate import solve_bvp

    gamma, _hinf, rbar, hm, _grad = _base(equilibrium)
    x = np.linspace(0.0, 1.0, BVP_NODES)
    sig_spec, y0 = _bvp_guess(equilibrium, n_guess, x)
    sigma0 = sig_spec[0]
    # modes are told apart on the scale of the gap to the next mode (sigma0 may be ~0 at a fold)
    gap = abs(sig_spec[1] - sigma0) if sig_spec.size > 1 else abs(sigma0)
    # floor: the natural rate H_M^3/(Gamma Rbar^4); mode spacings are O(10) of it
    gap = max(gap, ZERO_RATE * hm**3 / (gamma * rbar**4))
    scale = gamma * rbar**4  # s = sigma Gamma Rbar^4 is the parameter
    smat = np.diag([0.0, -1.0, 0.0, -1.0, 0.0])

    def fun(xx, y, p):
        h, _ = _hbar(xx, gamma, rbar, hm)
        return np.vstack([y[1], y[2], y[3] / h**3, -p[0] * y[0], xx * y[0]])

    def bc(ya, yb, p):
        return np.array(
            [
                ya[1],
                ya[3],
                ya[4],
                *meniscus_conditions(equilibrium, yb[0], yb[1] / rbar, yb[2] / rbar**2,
                                     rbar**2 * yb[4]),
            ]
        )

    sol = solve_bvp(fun, bc, x, y0, p=[sigma0 * scale], S=smat, tol=tol, max_nodes=BVP_MAX_NODES)
    if not sol.success:
        raise RuntimeError(f"solve_bvp did not converge for the growth rate: {sol.message}")
    sigma = float(sol.p[0] / scale)
    if abs(sigma - sigma0) > MODE_MATCH_RTOL * max(abs(sigma0), gap):
        raise RuntimeError(
            f"solve_bvp converged to sigma = {sigma:.6g}, not the leading spectral mode "
            f"{sigma0:.6g}; increase n_guess."
        )
    return (sigma, sol) if full_output else sigma


def growth_rate(equilibrium, *, method: str = "bvp") -> float:
    """Leading growth rate ``sigma`` of a non-contacting equilibrium (``Ap:LinStab``).

    Parameters
    ----------
    equilibrium : Equilibrium
        Non-contacting equilibrium (``elastocap.statics.equilibria``).
    method : {"bvp", "spectral"}
        ``"bvp"``: ``solve_bvp`` on ``eq:LinStab1``-``eq:LinStabBCs`` seeded by the
        spectral mode; ``"spectral"``: Chebyshev generalised eigenproblem.

    Returns
    -------
    float
        The eigenvalue with the largest real part: negative for a stable
        equilibrium, positive for the unstable middle one.  Perturbations of
        the force decay like ``exp(sigma t)``.
    """
    if method not in METHODS:
        raise ValueError(f"`method` must be one of {', '.join(METHODS)}, got {method!r}.")
    if method == "spectral":
        return float(spectral_modes(equilibrium)[0][0])
    return bvp_growth_rate(equilibrium)
