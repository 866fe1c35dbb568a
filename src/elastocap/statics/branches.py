"""Explicit parametrisations of the two equilibrium branches.

Both branches of the static problem ``eq:EqlEqn``-``eq:VolND`` can be written in
closed form in one curve parameter, with the clamp height ``H_inf`` an explicit
function of it (see ``../shared/DESIGN.md``):

Non-contacting branch (parameter ``R_M``)
    The volume constraint ``eq:VolND`` gives ``pi R_M^2 H_M^2 - H_M - pi Gamma
    R_M^4 / 4 = 0``, whose positive root is
    ``H_M = (1 + sqrt(1 + pi^2 Gamma R_M^6)) / (2 pi R_M^2)``; slope continuity at
    the meniscus then gives ``H_inf = H_M - Gamma R_M^2 log(R_M) / H_M``.  Together
    they are equivalent to the single transcendental equation ``eq:RmTrans``.  The
    branch is physical while ``H(0) = H_M - Gamma R_M^2 / (2 H_M) >= 0``, i.e. for
    ``R_M^6 <= 8 / (pi^2 Gamma)`` (the contact-onset radius).

Contacting branch (parameter ``s = C / R_M``, ``u = s^2``)
    With ``a(u) = 1 - u + u log u`` and ``b(u) = (1 - u^2)/4 + (u/2) log u``,
    ``eq:ContactCondition`` reads ``H_M^2 = Gamma R_M^2 a / 2`` and
    ``eq:ContactVol`` reads ``H_M = pi Gamma R_M^4 b``, so that
    ``R_M = (a / (2 pi^2 Gamma b^2))^(1/6)``, ``H_M = pi Gamma R_M^4 b`` and, from
    ``eq:ContactGrad``, ``H_inf = H_M - Gamma R_M^2 (1 - u) log(R_M) / H_M``.
    ``a / b^2`` increases monotonically from 16 at ``s = 0`` (where the branch
    meets the non-contacting one at the contact-onset point) to infinity as
    ``s -> 1``, so ``R_M`` increases along the branch.

Every function here takes plain floats (fast scalar path using :mod:`math`) or
numpy arrays (vectorised path); no validation is done here — that happens at
the public edges.  Derivatives with respect to the curve parameter are exact
(analytic), for fold location.
"""

from __future__ import annotations

import math

import numpy as np

PI = math.pi
PI2 = PI * PI

#: below this ``delta = 1 - s^2`` the series forms of a(u), b(u) are used
SERIES_DELTA = 0.1
#: number of series terms (0.1**20 = 1e-20)
SERIES_TERMS = 20

_A_COEF = [0.0, 0.0] + [1.0 / (n * (n - 1)) for n in range(2, SERIES_TERMS)]
_B_COEF = [0.0, 0.0, 0.0] + [1.0 / (2 * n * (n - 1)) for n in range(3, SERIES_TERMS)]


def onset_radius(gamma):
    """Meniscus radius at contact onset, ``R_M^6 = 8 / (pi^2 Gamma)``."""
    return (8.0 / (PI2 * gamma)) ** (1.0 / 6.0)


# ---------------------------------------------------------------------------
# non-contacting branch
# ---------------------------------------------------------------------------
def noncontact_state(r_m, gamma):
    """Return ``(h_m, hinf)`` on the non-contacting branch at meniscus radius ``r_m``."""
    if isinstance(r_m, np.ndarray):
        log = np.log
        sqrt = np.sqrt
    else:
        log = math.log
        sqrt = math.sqrt
    r2 = r_m * r_m
    h_m = (1.0 + sqrt(1.0 + PI2 * gamma * r2 * r2 * r2)) / (2.0 * PI * r2)
    hinf = h_m - gamma * r2 * log(r_m) / h_m
    return h_m, hinf


def noncontact_dhinf(r_m, gamma):
    """Exact ``d H_inf / d R_M`` along the non-contacting branch at fixed ``gamma``."""
    if isinstance(r_m, np.ndarray):
        log, sqrt = np.log, np.sqrt
    else:
        log, sqrt = math.log, math.sqrt
    r2 = r_m * r_m
    q = sqrt(1.0 + PI2 * gamma * r2 * r2 * r2)
    h_m = (1.0 + q) / (2.0 * PI * r2)
    dq = 3.0 * PI2 * gamma * r2 * r2 * r_m / q
    dh_m = dq / (2.0 * PI * r2) - (1.0 + q) / (PI * r2 * r_m)
    lr = log(r_m)
    g = r2 * lr
    dg = r_m * (2.0 * lr + 1.0)
    return dh_m - gamma * (dg * h_m - g * dh_m) / (h_m * h_m)


def noncontact_energy(r_m, h_m, gamma):
    """Dimensionless energy ``U`` of ``eq:QSEnergy`` on the non-contacting branch.

    ``Gamma U = pi int_0^1 R H'^2 dR - 2 pi Gamma R_M^2`` with ``H' = Gamma R / H_M``
    inside the drop and ``H' = Gamma R_M^2 / (H_M R)`` in the dry annulus gives
    ``U = pi Gamma R_M^4 (1 - 4 log R_M) / (4 H_M^2) - 2 pi R_M^2``.
    """
    log = np.log if isinstance(r_m, np.ndarray) else math.log
    r2 = r_m * r_m
    return PI * gamma * r2 * r2 * (1.0 - 4.0 * log(r_m)) / (4.0 * h_m * h_m) - 2.0 * PI * r2


# ---------------------------------------------------------------------------
# contacting branch
# ---------------------------------------------------------------------------
def _ab_scalar(s):
    u = s * s
    delta = (1.0 - s) * (1.0 + s)
    if delta < SERIES_DELTA:
        a = b = 0.0
        p = 1.0
        for n in range(SERIES_TERMS):
            a += _A_COEF[n] * p
            b += _B_COEF[n] * p
            p *= delta
        return u, a, b
    if u == 0.0:
        return 0.0, 1.0, 0.25
    lu = math.log(u)
    return u, 1.0 - u + u * lu, 0.25 * (1.0 - u * u) + 0.5 * u * lu


def _ab_array(s):
    s = np.asarray(s, dtype=float)
    u = s * s
    delta = (1.0 - s) * (1.0 + s)
    with np.errstate(divide="ignore", invalid="ignore"):
        lu = np.where(u > 0.0, np.log(np.where(u > 0.0, u, 1.0)), 0.0)
    a = 1.0 - u + u * lu
    b = 0.25 * (1.0 - u * u) + 0.5 * u * lu
    near = delta < SERIES_DELTA
    if np.any(near):
        d = delta[near]
        sa = np.zeros_like(d)
        sb = np.zeros_like(d)
        for n in range(SERIES_TERMS - 1, -1, -1):  # Horner
            sa = sa * d + _A_COEF[n]
            sb = sb * d + _B_COEF[n]
        a[near] = sa
        b[near] = sb
    return u, a, b


def contact_ab(s):
    """Return ``(u, a(u), b(u))`` for ``s = C / R_M`` (series near ``s = 1``)."""
    if isinstance(s, np.ndarray):
        return _ab_array(s)
    return _ab_scalar(s)


def contact_state(s, gamma):
    """Return ``(r_m, h_m, c, hinf)`` on the contacting branch at ``s = C / R_M``."""
    log = np.log if isinstance(s, np.ndarray) else math.log
    u, a, b = contact_ab(s)
    r_m = (a / (2.0 * PI2 * gamma * b * b)) ** (1.0 / 6.0)
    r2 = r_m * r_m
    h_m = PI * gamma * r2 * r2 * b
    hinf = h_m - gamma * r2 * (1.0 - u) * log(r_m) / h_m
    return r_m, h_m, s * r_m, hinf


def contact_dhinf(s, gamma):
    """Exact ``d H_inf / d s`` along the contacting branch at fixed ``gamma``.

    Singular (like ``log s``) at ``s = 0``; finite for ``0 < s < 1``.
    """
    log = np.log if isinstance(s, np.ndarray) else math.log
    u, a, b = contact_ab(s)
    lu = log(u)
    da = lu  # d a / d u
    db = 0.5 * (1.0 - u + lu)  # d b / d u
    r_m = (a / (2.0 * PI2 * gamma * b * b)) ** (1.0 / 6.0)
    r2 = r_m * r_m
    h_m = PI * gamma * r2 * r2 * b
    lr = log(r_m)
    dlr = (da / a - 2.0 * db / b) / 6.0  # d log R_M / d u
    dlh = 4.0 * dlr + db / b  # d log H_M / d u
    k = gamma * r2 * (1.0 - u) * lr / h_m
    dk = gamma * r2 / h_m * (2.0 * dlr * (1.0 - u) * lr - lr + (1.0 - u) * dlr) - k * dlh
    dhinf_du = h_m * dlh - dk
    return dhinf_du * 2.0 * s


def contact_log_g(s):
    """``log(a / b^2)``; ``R_M = 1`` where it equals ``log(2 pi^2 Gamma)``."""
    log = np.log if isinstance(s, np.ndarray) else math.log
    _, a, b = contact_ab(s)
    return log(a) - 2.0 * log(b)


def contact_energy(r_m, h_m, c, gamma):
    """Dimensionless energy ``U`` of ``eq:QSEnergy`` on the contacting branch.

    With ``H' = (Gamma / H_M)(R - C^2 / R)`` on ``C < R < R_M`` and
    ``H' = Gamma (R_M^2 - C^2) / (H_M R)`` in the dry annulus,
    ``U = (pi Gamma / H_M^2)[(R_M^4 - C^4)/4 - C^2 (R_M^2 - C^2) + C^4 log(R_M / C)
    - (R_M^2 - C^2)^2 log R_M] - 2 pi R_M^2``.
    """
    if isinstance(r_m, np.ndarray):
        log = np.log
        c4log = np.where(c > 0.0, c**4 * np.log(np.where(c > 0.0, r_m / np.where(c > 0, c, 1.0), 1.0)), 0.0)
    else:
        log = math.log
        c4log = c**4 * math.log(r_m / c) if c > 0.0 else 0.0
    r2, c2 = r_m * r_m, c * c
    w = r2 - c2
    inner = 0.25 * (r2 * r2 - c2 * c2) - c2 * w + c4log - w * w * log(r_m)
    return PI * gamma * inner / (h_m * h_m) - 2.0 * PI * r2


# ---------------------------------------------------------------------------
# profiles and force
# ---------------------------------------------------------------------------
def profile(r, *, gamma, hinf, r_m, h_m, c):
    """Membrane height ``H(R)`` of an equilibrium (``c = 0`` when not in contact).

    Solves ``eq:EqlEqn`` piecewise: a parabola (plus the log term fixed by
    ``H = H' = 0`` at ``R = C``) in the wet region, ``H = 0`` on the contact disc,
    and ``H_inf + B log R`` in the dry annulus with ``B = Gamma (R_M^2 - C^2) / H_M``.
    """
    r = np.asarray(r, dtype=float)
    k = gamma / (2.0 * h_m)
    with np.errstate(divide="ignore", invalid="ignore"):
        if c > 0.0:
            rr = np.where(r > 0.0, r, 1.0)
            wet = k * (r * r - c * c + 2.0 * c * c * np.log(c / rr))
            wet = np.where(r <= c, 0.0, wet)
        else:
            wet = h_m - k * (r_m * r_m - r * r)
        dry = hinf + gamma * (r_m * r_m - c * c) / h_m * np.log(np.where(r > 0.0, r, 1.0))
    return np.where(r < r_m, wet, dry)


def force(r_m, h_m, c=0.0):
    """Adhesive force ``F = 2 pi (R_M^2 - C^2) / H_M`` (``eq:AdhesForce``)."""
    return 2.0 * PI * (r_m * r_m - c * c) / h_m
