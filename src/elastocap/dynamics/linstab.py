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
    ``A v = sigma B v`` for ``v = (f_j, lap f_j, delta)``: the two meniscus
    conditions replace the rows of the outermost node and the volume condition
    closes the system for ``delta`` (all quantities scaled by ``H_M`` and ``Rbar``).
    Converges spectrally in ``N``.
``"bvp"``
    ``scipy.integrate.solve_bvp`` on ``y = (f, f', lap f, Hbar^3 (lap f)', I)`` with
    the singular term at ``x = 0`` handled by ``S``, ``sigma`` an unknown
    parameter, the six conditions of ``eq:LinStabBCs`` and the spectral
    eigenpair as initial guess.

Contacting equilibria have no growth rate, and a ``ValueError`` says so
(:data:`CONTACT_MESSAGE`).  Linearising ``eq:PDE`` about ``Hbar = 0`` on the contact
disc ``R < C`` gives the mobility ``Hbar^3 = 0`` there, so ``sigma f = 0``: every
perturbation of the dry disc is neutral (``sigma = 0`` with infinite multiplicity) and
the contact constraint ``H >= 0`` makes half of them inadmissible.  On the wet annulus
``C < R < R_M`` the mobility vanishes like ``(R - C)^6`` at the contact line
(``Hbar ~ (R - C)^2``), an irregular singular point, so the operator has no discrete
spectrum and no leading eigenvalue.  Physically the approach to a contacting state is
not exponential at all: fluid trapped under the membrane drains through a neck and the
force approaches its limit algebraically, ``F_inf - F ~ t^(-1/4)`` (``eq:DimpleScaling``,
:func:`elastocap.asymptotics.dimple_prediction`).  Static stability of a contacting
state is the Maddocks criterion of the equilibrium curve, ``Equilibrium.stable``; the
discrete Jacobian of the dynamics (:func:`elastocap.dynamics.discrete_growth_rate`) is
likewise defined for non-contacting states only.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "growth_rate",
    "spectral_growth_rate",
    "spectral_modes",
    "bvp_growth_rate",
    "meniscus_conditions",
    "CONTACT_MESSAGE",
]

#: why a contacting equilibrium has no growth rate, and what to use instead (module docstring)
CONTACT_MESSAGE = (
    "`equilibrium` is contacting: it has no exponential growth rate. The linearisation about "
    "H = 0 on the contact disc is degenerate (zero mobility H^3, and H >= 0 is a constraint), "
    "so there is no leading eigenvalue; the approach to a stable contacting state is algebraic, "
    "F_inf - F ~ t^(-1/4) (elastocap.asymptotics.dimple_prediction). Its static stability is "
    "Equilibrium.stable (Maddocks' fold criterion); growth_rate and discrete_growth_rate take "
    "non-contacting equilibria."
)

#: Chebyshev points on [-1, 1] (odd, so that x = 0 is not a node) for method="spectral"
N_CHEB = 41
#: successive sizes tried by method="spectral" until the leading eigenvalue settles
SPECTRAL_SIZES = (41, 61, 81, 121, 161)
#: relative change between two sizes accepted as converged
SPECTRAL_RTOL = 1.0e-7
#: absolute floor of that change, in units of the natural rate H_M^3/(Gamma Rbar^4)
SPECTRAL_ATOL = 1.0e-8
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
#: rates below this multiple of H_M^3/(Gamma Rbar^4) count as zero when matching modes
ZERO_RATE = 1.0e-6


def _base(eq):
    """``(gamma, hinf, rbar, hm, G)`` of a non-contacting equilibrium, validated."""
    from ..params import check_positive

    for name in ("gamma", "hinf", "r_m", "h_m"):
        if not hasattr(eq, name):
            raise ValueError(f"`equilibrium` must have a `{name}` attribute (an Equilibrium).")
    if getattr(eq, "contact", False) or float(getattr(eq, "c", 0.0) or 0.0) > 0.0:
        raise ValueError(CONTACT_MESSAGE)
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
    # Unknowns v = (f_j, L_j, d) with L = lap f (a first-order-in-lap split:
    # collocating lap^2 directly has entries ~N^8 and loses ~1e-4 at N = 61) and the
    # scaled meniscus amplitude d = (2 Gamma Rbar / H_M) delta; eigenvalue
    # s = sigma Gamma Rbar^4 / H_M^3, heights h = Hbar/H_M.  All entries are O(1)-O(N^4).
    #   rows 0..m-1   : L - lap f = 0      (row 0 -> slope condition at x = 1)
    #   rows m..2m-1  : s f = -[h^3 lap L + 3 h^2 h_x L_x]
    #                   (row m -> curvature condition at x = 1)
    #   row 2m        : volume (eq:VolND) Rbar^2 int_0^1 x f dx + Rbar H_M delta = 0, i.e.
    #                   (2 Gamma Rbar^2 / H_M^2) int_0^1 x f dx + d = 0  (B = 0).
    # The volume row (not the kinematic condition sigma delta = H_M^2 (lap f)'(Rbar)/Gamma,
    # which it implies for sigma != 0) excludes the sigma = 0 static mode that changes
    # the drop volume: with the kinematic row that mode is an exact eigenvalue and
    # would have to be filtered out, which fails when the meniscus coupling is weak.
    h, hx = h / hm, hx / hm
    eye = np.eye(m)
    a = np.zeros((2 * m + 1, 2 * m + 1))
    b = np.zeros((2 * m + 1, 2 * m + 1))
    fs, ls, dl = slice(0, m), slice(m, 2 * m), 2 * m
    a[fs, fs] = -lap
    a[fs, ls] = eye
    a[ls, ls] = -((h**3)[:, None] * lap + (3.0 * h**2 * hx)[:, None] * d1)
    b[ls, fs] = eye
    coupling = 2.0 * gamma * rbar**2 / hm**2
    a[0, :] = 0.0
    a[0, fs] = d1[0]
    a[0, 0] -= 1.0 / math.log(rbar)
    a[0, dl] = 1.0
    a[m, :] = 0.0
    a[m, m] = 1.0
    a[m, 0] = coupling
    a[m, dl] = rbar * grad / hm
    b[m, :] = 0.0
    a[dl, fs] = coupling * _volume_weights(n)
    a[dl, dl] = 1.0
    w, v = eig(a, b)
    delta = v[2 * m, :] * hm / (2.0 * gamma * rbar)
    ok = np.isfinite(w) & (np.abs(delta) > 0.0)
    w = w[ok] * hm**3 / (gamma * rbar**4)
    vec = v[:m, ok] / delta[ok]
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
        Hbar^3 (lap_x f)_x, I_x)`` in units of ``Rbar``; ``p`` is the internal scaled
        parameter ``sigma Gamma Rbar^4 / H_M^3``).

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
    # Scaled unknowns: F/fs, F_x/fs, lap F/fs, q/(H_M^3 fs), I/fs and the parameter
    # sigma Gamma Rbar^4 / H_M^3 are O(1) whatever (Gamma, H_inf) (unscaled, |q| and
    # sigma reach 1e8 at H_inf ~ 100 and solve_bvp then refines without end).
    fs = max(float(np.max(np.abs(y0[0]))), np.finfo(float).tiny)
    factors = np.array([fs, fs, fs, hm**3 * fs, fs])
    y0 = y0 / factors[:, None]
    scale = gamma * rbar**4 / hm**3
    smat = np.diag([0.0, -1.0, 0.0, -1.0, 0.0])
    norms = np.array([rbar * hm, fs / rbar, fs / rbar**2])

    def fun(xx, y, p):
        h, _ = _hbar(xx, gamma, rbar, hm)
        return np.vstack([y[1], y[2], y[3] / (h / hm) ** 3, -p[0] * y[0], xx * y[0]])

    def bc(ya, yb, p):
        yb = yb * factors
        res = meniscus_conditions(equilibrium, yb[0], yb[1] / rbar, yb[2] / rbar**2, rbar**2 * yb[4])
        return np.array([ya[1], ya[3], ya[4], *(res / norms)])

    sol = solve_bvp(fun, bc, x, y0, p=[sigma0 * scale], S=smat, tol=tol, max_nodes=BVP_MAX_NODES)
    if not sol.success:
        raise RuntimeError(f"solve_bvp did not converge for the growth rate: {sol.message}")
    sigma = float(sol.p[0] / scale)
    if abs(sigma - sigma0) > MODE_MATCH_RTOL * max(abs(sigma0), gap):
        raise RuntimeError(
            f"solve_bvp converged to sigma = {sigma:.6g}, not the leading spectral mode {sigma0:.6g}; increase n_guess."
        )
    if full_output:
        scaled = sol.sol
        sol.y, sol.yp = sol.y * factors[:, None], sol.yp * factors[:, None]
        sol.sol = lambda xx: scaled(xx) * factors[:, None]
    return (sigma, sol) if full_output else sigma


def spectral_growth_rate(equilibrium, sizes=SPECTRAL_SIZES, rtol: float = SPECTRAL_RTOL) -> float:
    """Leading eigenvalue of :func:`spectral_modes`, refined until converged.

    The size grows through ``sizes`` until two successive leading eigenvalues agree
    to ``rtol`` (relative; a profile with ``Hbar(0) << H_M`` needs ~80 points), or
    to ``SPECTRAL_ATOL`` times the natural rate ``H_M^3/(Gamma Rbar^4)`` near a fold.

    Raises
    ------
    RuntimeError
        If the largest size is reached without convergence.
    """
    gamma, _hinf, rbar, hm, _grad = _base(equilibrium)
    floor = SPECTRAL_ATOL * hm**3 / (gamma * rbar**4)  # sigma ~ 0 near a fold
    prev = None
    for n in sizes:
        try:
            sig = float(spectral_modes(equilibrium, n)[0][0])
        except RuntimeError:  # no admissible mode resolved yet
            continue
        if prev is not None and abs(sig - prev) <= max(rtol * abs(sig), floor):
            return sig
        prev = sig
    raise RuntimeError(f"spectral growth rate not converged to {rtol:g} with n <= {sizes[-1]}.")


def growth_rate(equilibrium, *, method: str = "bvp") -> float:
    """Leading growth rate ``sigma`` of a non-contacting equilibrium (``Ap:LinStab``).

    Parameters
    ----------
    equilibrium : Equilibrium
        Non-contacting equilibrium (``elastocap.statics.equilibria``).  A contacting one
        raises ``ValueError`` (:data:`CONTACT_MESSAGE`: it has no growth rate; its
        stability is ``Equilibrium.stable``, its approach ``t^(-1/4)``).
    method : {"bvp", "spectral"}
        ``"bvp"``: ``solve_bvp`` on ``eq:LinStab1``-``eq:LinStabBCs`` seeded by the
        spectral mode; ``"spectral"``: Chebyshev generalised eigenproblem.

    Returns
    -------
    float
        The eigenvalue with the largest real part: negative for a stable
        equilibrium, positive for the unstable middle one.  Perturbations of
        the force decay like ``exp(sigma t)``.

    Notes
    -----
    Only ``gamma, hinf, r_m, h_m`` of the equilibrium are used: the wet profile is
    the closed form of ``eq:EqlEqn``.  Cost per call, measured by ``benchmarks/linstab.py``
    on a shared 2-core machine: 17-60 ms with ``"bvp"``, 8-24 ms with ``"spectral"``.  The
    two methods agree to ~1e-8 over Gamma in [1e-3, 1e5], H_inf in [0.3, 300].
    """
    if method not in METHODS:
        raise ValueError(f"`method` must be one of {', '.join(METHODS)}, got {method!r}.")
    if method == "spectral":
        return spectral_growth_rate(equilibrium)
    return bvp_growth_rate(equilibrium)
