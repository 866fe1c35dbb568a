"""An independent solution of the static boundary-value problem with bending (``scipy.integrate.solve_bvp``).

Nothing here uses the package's closed forms: the sheet equation ``lap H - beta lap^2 H = q`` is
integrated as the first-order system ``(H, H', M = lap H, M')`` on the wet region (``C < R < R_M``,
or ``0 < R < R_M`` with the regular singular point at the centre) and the dry annulus
(``R_M < R < 1``), both mapped onto ``t in [0, 1]``, with the volume ``2 pi int R H dR`` as a ninth
component.  The meniscus radius ``R_M``, the pressure parameter ``q = 2 Gamma / H_M`` and (in
contact) the contact radius ``C`` (as ``log C``) are unknown parameters, fixed by

* regularity ``H'(0) = M'(0) = 0`` or contact ``H = H' = 0``, ``M = H''(C+) = sqrt(2 Gamma W / beta)``;
* continuity of ``H, H', M, M'`` (i.e. of ``H ... H'''``) at ``R_M``;
* the edge: ``H(1) = H_inf`` and ``H'(1) = 0`` (clamped) or ``H'' + nu H' = 0`` (pinned);
* the meniscus ``H(R_M) = 2 Gamma / q`` and the unit volume.

The initial guess is the membrane's piecewise profile (no bending layers) at the given parameters;
the collocation solver has to find the layers itself.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_bvp

__all__ = ["solve_bending_bvp"]


def _rhs(t, y, p, beta, contact, log_map=True):
    r_m, q = p[0], p[1]
    c = math.exp(p[2]) if contact else 0.0  # the contact radius as log C (stays positive)
    ld = 1.0 - r_m
    h, g, m, n, _, hd, gd, md, nd = y
    rd = r_m + ld * t
    out = np.empty_like(y)
    if contact and log_map:  # R = C (R_M/C)^t: log R linear in t resolves the contact layer down to tiny C
        lr = math.log(max(r_m / c, 1.0 + 1e-12))
        rw = c * np.exp(t * lr)
        lw = rw * lr
        out[0], out[1] = lw * g, lw * (m - g / rw)
        out[2], out[3] = lw * n, lw * ((m - q) / beta - n / rw)
    elif contact:
        rw, lw = c + (r_m - c) * t, r_m - c
        out[0], out[1] = lw * g, lw * (m - g / rw)
        out[2], out[3] = lw * n, lw * ((m - q) / beta - n / rw)
    else:  # R = R_M t: the -G/t and -N/t terms are solve_bvp's singular term S y / t
        rw, lw = r_m * t, r_m
        out[0], out[1] = lw * g, lw * m
        out[2], out[3] = lw * n, lw * (m - q) / beta
    out[4] = lw * 2.0 * math.pi * rw * h
    out[5], out[6] = ld * gd, ld * (md - gd / rd)
    out[7], out[8] = ld * nd, ld * (md / beta - nd / rd)
    return out


def _wet_radius(t, r_m, c, log_map=True):
    """The wet region's radius at mesh coordinate ``t``: ``R_M t`` without contact, ``C (R_M/C)^t`` in contact
    (log R linear in t, so that the contact layer is resolved when C is far below the bending length)
    or ``C + (R_M - C) t``."""
    if c <= 0.0:
        return r_m * t
    return c * np.exp(t * math.log(r_m / c)) if log_map else c + (r_m - c) * t


def _bc(ya, yb, p, gamma, hinf, beta, kappa, contact, edge, nu):
    q = p[1]
    res = []
    if contact:
        res += [ya[0], ya[1], ya[2] - kappa]
    else:
        res += [ya[1], ya[3]]
    res += [ya[4]]
    res += [yb[k] - ya[5 + k] for k in range(4)]  # H, H', M, M' continuous at R_M
    res += [yb[5] - hinf]
    res += [yb[6]] if edge == "clamped" else [yb[7] - (1.0 - nu) * yb[6]]
    res += [yb[0] - 2.0 * gamma / q, yb[4] - 1.0]
    return np.array(res)


def _guess(t, r_m, q, c, hinf, contact_profile=True, log_map=True):
    """Membrane profile at the guessed parameters: a parabola in the drop (the contacting one with
    ``H = H' = 0`` at ``C`` when ``contact_profile``), a log in the dry annulus."""
    rw = _wet_radius(t, r_m, c, log_map)
    rd = r_m + (1.0 - r_m) * t
    dry = q * (r_m * r_m - c * c) / 2.0  # R H' in the dry annulus
    y = np.zeros((9, t.size))
    hm = hinf + dry * math.log(r_m)
    if c > 0.0 and contact_profile:  # the membrane's contacting profile, H = H' = 0 at C
        y[0] = q / 4.0 * (rw * rw - c * c + 2.0 * c * c * np.log(c / rw))
        y[1] = q / 2.0 * (rw - c * c / rw)
    else:
        y[0] = hm - q / 4.0 * (r_m * r_m - rw * rw)
        y[1] = q * rw / 2.0
    y[2] = q
    y[4] = 2.0 * math.pi * (hm * (rw * rw - c * c) / 2.0)
    y[5] = hinf + dry * np.log(rd)
    y[6] = dry / rd
    return y


def solve_bending_bvp(
    gamma, hinf, beta, *, r_m, q, c=None, adhesion=0.0, edge="clamped", nu=0.5, tol=1e-7, nodes=300, max_nodes=30000
):
    """Solve the static problem near the guessed ``(r_m, q, c)`` (``c=None``: not in contact).

    Returns a dict ``r_m, q, h_m, c, force, volume, sol, status`` (``sol`` is the solve_bvp
    solution; ``force = (2 pi / Gamma)[H'(1) - beta M'(1)]`` from the clamp).
    """
    contact = c is not None
    kappa = math.sqrt(2.0 * gamma * adhesion / beta)
    p0 = [r_m, q] + ([math.log(c)] if contact else [])
    S = None
    if not contact:
        S = np.zeros((9, 9))
        S[1, 1] = S[3, 3] = -1.0
    # first guesses (the contacting or the plain parabola in the drop; the wet region mapped
    # logarithmically or linearly) on a mesh clustered at both ends of each region, where the
    # layers of width sqrt(beta) sit: the first that converges
    attempts = [(False, False)]
    if contact:  # a disc far below the bending length needs the log map (its layer is logarithmic)
        tiny = c < 1e-3 * math.sqrt(beta)
        attempts = (
            [(True, True), (False, True), (False, False), (True, False)]
            if tiny
            else [(False, False), (True, False), (True, True), (False, True)]
        )
    for contact_profile, log_map in attempts:
        t = 0.5 - 0.5 * np.cos(np.pi * np.linspace(0.0, 1.0, nodes))
        y0 = _guess(t, r_m, q, c or 0.0, hinf, contact_profile, log_map)
        try:  # an attempt that diverges may overflow on its way: it is discarded by its status
            with np.errstate(all="ignore"):
                sol = solve_bvp(
                    lambda tt, y, p: _rhs(tt, y, p, beta, contact, log_map),
                    lambda ya, yb, p: _bc(ya, yb, p, gamma, hinf, beta, kappa, contact, edge, nu),
                    t,
                    y0,
                    p=np.array(p0),
                    S=S,
                    tol=tol,
                    max_nodes=max_nodes,
                    bc_tol=1e-10,
                )
        except (ValueError, OverflowError, FloatingPointError, np.linalg.LinAlgError):
            continue
        if sol.status == 0:
            break
    yb = sol.y[:, -1]
    pr = sol.p
    force = 2.0 * math.pi / gamma * (yb[6] - beta * yb[8])
    return {
        "r_m": float(pr[0]),
        "q": float(pr[1]),
        "h_m": float(2.0 * gamma / pr[1]),
        "c": float(math.exp(pr[2])) if contact else 0.0,
        "force": float(force),
        "volume": float(yb[4]),
        "sol": sol,
        "status": int(sol.status),
        "message": sol.message,
    }
