"""Compiled kernels of the grid statics: every equilibrium at many points in one pass.

:mod:`.branches` writes the explicit branch functions once, for plain floats (the reference,
used by :func:`~elastocap.statics.equilibria`) and numpy arrays; :mod:`.solve` finds the root of
each monotone piece of :mod:`.structure` by a bracketed Newton iteration.  Here the same
arithmetic -- the same expressions in the same order, the same series, the same iteration and
stopping rules -- is compiled by numba and run over arrays of points, so that a grid point
costs the arithmetic of its roots instead of the Python around them.  The tests check the
kernels against :func:`~elastocap.statics.equilibria` point by point.

Branch codes of the piece tables: :data:`NONCONTACT` (parameter ``R_M``), :data:`SHARP`
(the contacting branch without adhesion, parameter ``s = C / R_M``) and :data:`ADHESIVE` (the
contacting branch with adhesion, parameter ``q = log(s / (1 - s))``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import branches as br

__all__ = ["NONCONTACT", "SHARP", "ADHESIVE", "solve_points", "hinf_at", "hinf_slope", "empty_outputs"]

NONCONTACT, SHARP, ADHESIVE = 0, 1, 2
#: point status codes written by :func:`solve_points`
OK, NO_CONVERGENCE = 0, 1

PI = br.PI
PI2 = br.PI2
SERIES_DELTA = br.SERIES_DELTA
SERIES_TERMS = br.SERIES_TERMS
A_COEF = tuple(br._A_COEF)
B_COEF = tuple(br._B_COEF)
G_COEF = tuple(br._G_COEF)
D_COEF = tuple(br._D_COEF)
DG_COEF = tuple(br._DG_COEF)
Q_MIN = br.ADHESIVE_Q_MIN
EPS = 2.220446049250313e-16
#: the tolerances of :mod:`.solve` (imported there from :mod:`.structure`)
XTOL = 1e-15
RTOL = 4.0 * EPS
SMALL_ROOT = 1e-2
#: :func:`solve_points` drops a root within this relative distance in ``R_M`` of the previous one
DUPLICATE_RTOL = 1e-13
MAXITER = 100

_jit = njit(cache=True, error_model="numpy")


# --------------------------------------------------------------------------- branches
@_jit
def nc_state(r, gamma):
    """``(H_M, H_inf)`` on the non-contacting branch (:func:`.branches.noncontact_state`)."""
    r2 = r * r
    h_m = (1.0 + math.sqrt(1.0 + PI2 * gamma * r2 * r2 * r2)) / (2.0 * PI * r2)
    return h_m, h_m - gamma * r2 * math.log(r) / h_m


@_jit
def nc_dhinf(r, gamma):
    """``dH_inf/dR_M`` on the non-contacting branch (:func:`.branches.noncontact_dhinf`)."""
    r2 = r * r
    q = math.sqrt(1.0 + PI2 * gamma * r2 * r2 * r2)
    h_m = (1.0 + q) / (2.0 * PI * r2)
    dq = 3.0 * PI2 * gamma * r2 * r2 * r / q
    dh_m = dq / (2.0 * PI * r2) - (1.0 + q) / (PI * r2 * r)
    lr = math.log(r)
    g = r2 * lr
    dg = r * (2.0 * lr + 1.0)
    return dh_m - gamma * (dg * h_m - g * dh_m) / (h_m * h_m)


@_jit
def nc_energy(r, h_m, gamma):
    """Energy of a non-contacting state (:func:`.branches.noncontact_energy`)."""
    r2 = r * r
    return PI * gamma * r2 * r2 * (1.0 - 4.0 * math.log(r)) / (4.0 * h_m * h_m) - 2.0 * PI * r2


@_jit
def contact_ab(s):
    """``(u, a(u), b(u))`` of the sharp contacting branch (:func:`.branches._ab_scalar`)."""
    u = s * s
    delta = (1.0 - s) * (1.0 + s)
    if delta < SERIES_DELTA:
        a = 0.0
        b = 0.0
        p = 1.0
        for n in range(SERIES_TERMS):
            a += A_COEF[n] * p
            b += B_COEF[n] * p
            p *= delta
        return u, a, b
    if u == 0.0:
        return 0.0, 1.0, 0.25
    lu = math.log(u)
    return u, 1.0 - u + u * lu, 0.25 * (1.0 - u * u) + 0.5 * u * lu


@_jit
def sharp_state(s, gamma):
    """``(R_M, H_M, C, H_inf)`` on the sharp contacting branch (:func:`.branches.contact_state`)."""
    u, a, b = contact_ab(s)
    r_m = (a / (2.0 * PI2 * gamma * b * b)) ** (1.0 / 6.0)
    r2 = r_m * r_m
    h_m = PI * gamma * r2 * r2 * b
    hinf = h_m - gamma * r2 * (1.0 - u) * math.log(r_m) / h_m
    return r_m, h_m, s * r_m, hinf


@_jit
def sharp_dhinf(s, gamma):
    """``dH_inf/ds`` on the sharp contacting branch (:func:`.branches.contact_dhinf`)."""
    u, a, b = contact_ab(s)
    lu = math.log(u)
    da = lu
    db = 0.5 * (1.0 - u + lu)
    r_m = (a / (2.0 * PI2 * gamma * b * b)) ** (1.0 / 6.0)
    r2 = r_m * r_m
    h_m = PI * gamma * r2 * r2 * b
    lr = math.log(r_m)
    dlr = (da / a - 2.0 * db / b) / 6.0
    dlh = 4.0 * dlr + db / b
    k = gamma * r2 * (1.0 - u) * lr / h_m
    dk = gamma * r2 / h_m * (2.0 * dlr * (1.0 - u) * lr - lr + (1.0 - u) * dlr) - k * dlh
    dhinf_du = h_m * dlh - dk
    return dhinf_du * 2.0 * s


@_jit
def sharp_energy(r_m, h_m, c, gamma):
    """Energy of a sharp contacting state (:func:`.branches.contact_energy`)."""
    c4log = c**4.0 * math.log(r_m / c) if c > 0.0 else 0.0
    r2 = r_m * r_m
    c2 = c * c
    w = r2 - c2
    inner = 0.25 * (r2 * r2 - c2 * c2) - c2 * w + c4log - w * w * math.log(r_m)
    return PI * gamma * inner / (h_m * h_m) - 2.0 * PI * r2


@_jit
def _series_a(x):
    out = 0.0 * x
    for i in range(len(A_COEF) - 1, -1, -1):
        out = out * x + A_COEF[i]
    return out


@_jit
def _series_b(x):
    out = 0.0 * x
    for i in range(len(B_COEF) - 1, -1, -1):
        out = out * x + B_COEF[i]
    return out


@_jit
def _series_d(x):
    out = 0.0 * x
    for i in range(len(D_COEF) - 1, -1, -1):
        out = out * x + D_COEF[i]
    return out


@_jit
def _series_g(x):
    out = 0.0 * x
    for i in range(len(G_COEF) - 1, -1, -1):
        out = out * x + G_COEF[i]
    return out


@_jit
def _series_dg(x):
    out = 0.0 * x
    for i in range(len(DG_COEF) - 1, -1, -1):
        out = out * x + DG_COEF[i]
    return out


@_jit
def adhesive_terms(q):
    """The q-only terms of the adhesive branch (:func:`.branches._terms_scalar`)."""
    if q <= Q_MIN:
        return 0.0, 0.0, 1.0, 1.0, 0.25, 0.0, 0.0, 0.0, 0.0, math.inf, math.inf, 0.0
    if q >= 0.0:
        z = math.exp(-q)
        s, eps, ls = 1.0 / (1.0 + z), z / (1.0 + z), -math.log1p(z)
    else:
        z = math.exp(q)
        s, eps, ls = z / (1.0 + z), 1.0 / (1.0 + z), q - math.log1p(z)
    u = s * s
    delta = eps * (1.0 + s)
    lu = 2.0 * ls
    e = -s * ls
    de = -ls - 1.0
    if delta < SERIES_DELTA:
        a, b = _series_a(delta), _series_b(delta)
        db = s * _series_d(delta)
    else:
        a, b = 1.0 - u + u * lu, 0.25 * (1.0 - u * u) + 0.5 * u * lu
        db = s * (delta + lu)
    if eps < SERIES_DELTA:
        g = s * _series_g(eps)
        dg = _series_g(eps) - s * _series_dg(eps)
    else:
        g = e - 0.5 * s * delta
        dg = de - 0.5 * (1.0 - 3.0 * u)
    return s, u, delta, a, b, e, g, 2.0 * s * lu, db, de, dg, s * eps


@_jit
def adhesive_state(q, gamma, sigma):
    """``(R_M, H_M, C, H_inf, dry)`` on the adhesive branch (:func:`.branches.adhesive_contact_state`)."""
    s, u, delta, a, b, e, g, da, db, de, dg, dsdq = adhesive_terms(q)
    root = math.sqrt(sigma * sigma * e * e + 2.0 * gamma * a)
    m = 0.5 * (sigma * e + root)
    qq = PI * (gamma * b / m + sigma * g)
    r_m = qq ** (-1.0 / 3.0)
    h_m = r_m * m
    dry = r_m * (gamma * delta / m + sigma * s)
    hinf = h_m + dry * math.log(qq) / 3.0
    return r_m, h_m, s * r_m, hinf, dry


@_jit
def adhesive_energy(r_m, h_m, c, gamma, sigma):
    """Energy of an adhesive contacting state (:func:`.branches.adhesive_contact_energy`)."""
    lrc = math.log(r_m / c) if c > 0.0 else 0.0
    k = gamma / (2.0 * h_m)
    r2 = r_m * r_m
    c2 = c * c
    w = r2 - c2
    amp = sigma * c - 2.0 * k * c2
    dry = gamma * w / h_m + sigma * c
    dirichlet = k * k * (r2 * r2 - c2 * c2) + 2.0 * k * amp * w + amp * amp * lrc - dry * dry * math.log(r_m)
    return PI * dirichlet / gamma - 2.0 * PI * r2 - PI * sigma * sigma * c2 / (2.0 * gamma)


@_jit
def hinf_at(code, p, gamma, sigma):
    """``H_inf`` at the curve parameter ``p`` of branch ``code`` (:func:`.structure.hinf_at`)."""
    if code == NONCONTACT:
        return nc_state(p, gamma)[1]
    if code == SHARP:
        return sharp_state(p, gamma)[3]
    return adhesive_state(p, gamma, sigma)[3]


@_jit
def nc_hinf_slope(r, gamma):
    """``(H_inf, dH_inf/dR_M)`` on the non-contacting branch in one pass (the expressions of
    :func:`nc_state` and :func:`nc_dhinf`; :func:`.branches.noncontact_hinf_slope`)."""
    r2 = r * r
    q = math.sqrt(1.0 + PI2 * gamma * r2 * r2 * r2)
    h_m = (1.0 + q) / (2.0 * PI * r2)
    lr = math.log(r)
    hinf = h_m - gamma * r2 * lr / h_m
    dq = 3.0 * PI2 * gamma * r2 * r2 * r / q
    dh_m = dq / (2.0 * PI * r2) - (1.0 + q) / (PI * r2 * r)
    g = r2 * lr
    dg = r * (2.0 * lr + 1.0)
    return hinf, dh_m - gamma * (dg * h_m - g * dh_m) / (h_m * h_m)


@_jit
def sharp_hinf_slope(s, gamma):
    """``(H_inf, dH_inf/ds)`` on the sharp contacting branch in one pass (:func:`sharp_state`,
    :func:`sharp_dhinf`)."""
    u, a, b = contact_ab(s)
    r_m = (a / (2.0 * PI2 * gamma * b * b)) ** (1.0 / 6.0)
    r2 = r_m * r_m
    h_m = PI * gamma * r2 * r2 * b
    lr = math.log(r_m)
    hinf = h_m - gamma * r2 * (1.0 - u) * lr / h_m
    lu = math.log(u)
    da = lu
    db = 0.5 * (1.0 - u + lu)
    dlr = (da / a - 2.0 * db / b) / 6.0
    dlh = 4.0 * dlr + db / b
    k = gamma * r2 * (1.0 - u) * lr / h_m
    dk = gamma * r2 / h_m * (2.0 * dlr * (1.0 - u) * lr - lr + (1.0 - u) * dlr) - k * dlh
    dhinf_du = h_m * dlh - dk
    return hinf, dhinf_du * 2.0 * s


@_jit
def adhesive_hinf_slope(q, gamma, sigma):
    """``(H_inf, dH_inf/dq)`` on the adhesive branch in one pass (:func:`adhesive_state` and
    :func:`.branches.adhesive_contact_dhinf`)."""
    s, u, delta, a, b, e, g, da, db, de, dg, dsdq = adhesive_terms(q)
    root = math.sqrt(sigma * sigma * e * e + 2.0 * gamma * a)
    m = 0.5 * (sigma * e + root)
    qq = gamma * b / m + sigma * g
    pq = PI * qq
    r_m = pq ** (-1.0 / 3.0)
    h_m = r_m * m
    d = gamma * delta / m + sigma * s
    dry = r_m * d
    log_q = math.log(pq)
    hinf = h_m + dry * log_q / 3.0
    dm = 0.5 * (sigma * de + (sigma * sigma * e * de + gamma * da) / root)
    dq = gamma * (db * m - b * dm) / (m * m) + sigma * dg
    lr = -log_q / 3.0
    dlr = -dq / (3.0 * qq)
    dh_m = r_m * (dm + m * dlr)
    dd = gamma * (-2.0 * s * m - delta * dm) / (m * m) + sigma
    ddry = r_m * (dd + d * dlr)
    return hinf, (dh_m - ddry * lr - dry * dlr) * dsdq


@_jit
def hinf_slope(code, p, gamma, sigma):
    """``(H_inf, dH_inf/dp)`` at the curve parameter ``p`` of branch ``code``."""
    if code == NONCONTACT:
        return nc_hinf_slope(p, gamma)
    if code == SHARP:
        return sharp_hinf_slope(p, gamma)
    return adhesive_hinf_slope(p, gamma, sigma)


# --------------------------------------------------------------------------- roots
@_jit
def newton_bracketed(code, gamma, sigma, hinf, a, b, fa, fb, xtol, rtol):
    """Root of ``H_inf(p) - hinf`` on ``[a, b]``: :func:`._roots.newton_bracketed`, step for step.

    Returns ``(root, converged)``.
    """
    if fa == 0.0:
        return a, True
    if fb == 0.0:
        return b, True
    if fa > 0.0:
        a, b, fa, fb = b, a, fb, fa
    x = a - fa * (b - a) / (fb - fa)
    for _ in range(MAXITER):
        hx, d = hinf_slope(code, x, gamma, sigma)
        fx = hx - hinf
        if fx == 0.0:
            return x, True
        if fx < 0.0:
            a = x
        else:
            b = x
        step = fx / d if d != 0.0 else math.inf
        x_new = x - step
        if not (min(a, b) < x_new < max(a, b)):
            x_new = 0.5 * (a + b)
        tol = 2.0 * EPS * abs(x_new) + 0.5 * (xtol + rtol * abs(x_new))
        if abs(x_new - x) <= tol or abs(b - a) <= tol:
            return x_new, True
        x = x_new
    return x, False


@_jit
def solve_piece(code, p_lo, p_hi, h_lo, h_hi, lo_open, hi_open, gamma, hinf, sigma):
    """The root on one monotone piece (:func:`.solve._solve_piece`): ``(p, found, converged)``."""
    top = max(h_lo, h_hi)
    bottom = min(h_lo, h_hi)
    if not (bottom <= hinf <= top):
        return 0.0, False, True
    if (hi_open and hinf == h_hi) or (lo_open and hinf == h_lo):
        return 0.0, False, True
    a, b = p_lo, p_hi
    if math.isinf(h_lo):
        a = min(0.5 / math.sqrt(PI * hinf), 0.5 * b)
        if a < SMALL_ROOT and 8.0 * a < b and hinf_at(code, 8.0 * a, gamma, sigma) < hinf:
            b = 8.0 * a
    fa = hinf_at(code, a, gamma, sigma) - hinf
    fb = hinf_at(code, b, gamma, sigma) - hinf
    if fa == 0.0:
        return a, True, True
    if fb == 0.0:
        return b, True, True
    if fa * fb > 0.0:
        return 0.0, False, True
    xtol = XTOL * min(1.0, a / SMALL_ROOT) if a > 0.0 else XTOL
    p, converged = newton_bracketed(code, gamma, sigma, hinf, a, b, fa, fb, xtol, RTOL)
    return p, True, converged


@_jit
def state(code, p, gamma, sigma):
    """``(R_M, H_M, C, contact, force, energy)`` at the curve parameter ``p`` (:func:`.solve.make_equilibrium`)."""
    if code == NONCONTACT:
        h_m, _ = nc_state(p, gamma)
        return p, h_m, 0.0, False, 2.0 * PI * (p * p) / h_m, nc_energy(p, h_m, gamma)
    if code == SHARP:
        r_m, h_m, c, _ = sharp_state(p, gamma)
        contact = c > 0.0
        energy = sharp_energy(r_m, h_m, c, gamma) if contact else nc_energy(r_m, h_m, gamma)
        return r_m, h_m, c, contact, 2.0 * PI * (r_m * r_m - c * c) / h_m, energy
    r_m, h_m, c, _, dry = adhesive_state(p, gamma, sigma)
    if c > 0.0:
        return r_m, h_m, c, True, 2.0 * PI * dry / gamma, adhesive_energy(r_m, h_m, c, gamma, sigma)
    return r_m, h_m, c, False, 2.0 * PI * (r_m * r_m - c * c) / h_m, nc_energy(r_m, h_m, gamma)


# --------------------------------------------------------------------------- points
@njit(cache=True, error_model="numpy")
def solve_points(
    gidx,
    hinf,
    gammas,
    sigmas,
    code,
    p_lo,
    p_hi,
    h_lo,
    h_hi,
    lo_open,
    hi_open,
    stable,
    n_pieces,
    r_m,
    h_m,
    c,
    force,
    energy,
    is_stable,
    is_contact,
    n_total,
    n_contact,
    n_stable,
    status,
):
    """Every equilibrium at each point ``(gammas[gidx[i]], hinf[i])``, sorted by ``R_M``
    (:func:`.solve.find_equilibria`, step for step).

    ``code ... stable`` are the piece tables of the distinct ``gammas`` (row ``j``: the pieces of
    ``structure(gammas[j], W)``, ``n_pieces[j]`` of them); the outputs are rows of width
    ``r_m.shape[1]`` (at least the largest ``n_pieces``), written from the left and left
    untouched beyond ``n_total[i]``.  ``status[i]`` is :data:`NO_CONVERGENCE` if a Newton
    iteration did not converge (never observed).
    """
    for i in range(hinf.shape[0]):
        j = gidx[i]
        gamma, sigma, h = gammas[j], sigmas[j], hinf[i]
        adhesive = sigma > 0.0
        n = 0
        for k in range(n_pieces[j]):
            cd = code[j, k]
            p, found, converged = solve_piece(
                cd, p_lo[j, k], p_hi[j, k], h_lo[j, k], h_hi[j, k], lo_open[j, k], hi_open[j, k], gamma, h, sigma
            )
            if not converged:
                status[i] = NO_CONVERGENCE
            if not found:
                continue
            junction = (p <= Q_MIN) if adhesive else (p == 0.0)
            if cd != NONCONTACT and junction and n > 0 and not is_contact[i, n - 1]:
                continue  # the onset point was already found on the non-contacting side
            rm, hm, cc, ct, f, e = state(cd, p, gamma, sigma)
            if n > 0 and abs(rm - r_m[i, n - 1]) <= DUPLICATE_RTOL * rm and ct == is_contact[i, n - 1]:
                continue  # the same root at the shared end of two pieces (a fold)
            r_m[i, n], h_m[i, n], c[i, n], is_contact[i, n], force[i, n], energy[i, n] = rm, hm, cc, ct, f, e
            is_stable[i, n] = stable[j, k]
            n += 1
        _sort_row(i, n, r_m, h_m, c, force, energy, is_stable, is_contact)
        nc = 0
        ns = 0
        for k in range(n):
            nc += is_contact[i, k]
            ns += is_stable[i, k]
        n_total[i], n_contact[i], n_stable[i] = n, nc, ns


@_jit
def _sort_row(i, n, r_m, h_m, c, force, energy, is_stable, is_contact):
    """Stable insertion sort of the first ``n`` entries of row ``i`` by ``R_M``."""
    for k in range(1, n):
        m = k
        while m > 0 and r_m[i, m] < r_m[i, m - 1]:
            for arr in (r_m, h_m, c, force, energy):
                arr[i, m], arr[i, m - 1] = arr[i, m - 1], arr[i, m]
            is_stable[i, m], is_stable[i, m - 1] = is_stable[i, m - 1], is_stable[i, m]
            is_contact[i, m], is_contact[i, m - 1] = is_contact[i, m - 1], is_contact[i, m]
            m -= 1


def empty_outputs(n_points: int, width: int, fill: float) -> dict:
    """Output arrays for :func:`solve_points` (floats set to ``fill`` where no equilibrium is)."""
    out = {key: np.full((n_points, width), fill) for key in ("r_m", "h_m", "c", "force", "energy")}
    out |= {key: np.zeros((n_points, width), dtype=np.bool_) for key in ("stable", "contact")}
    out |= {key: np.zeros(n_points, dtype=np.int8) for key in ("n_total", "n_contact", "n_stable", "status")}
    return out


# a damaged cache entry is recompiled, and an entry compiled from other kernel source is stale
from .._numba_cache import recover_damaged_entries  # noqa: E402

recover_damaged_entries(globals())
