"""The two equilibrium branches of the sheet with bending, in one curve parameter each.

Non-contacting branch (parameter ``R_M``)
    With ``H = q Phi + A`` (:func:`.solution.noncontact_terms`) the volume gives
    ``A = (1 - q V_Phi) / (pi R_M^2)`` and the meniscus ``H(R_M) = 2 Gamma / q`` then reads
    ``Q q^2 + q / (pi R_M^2) - 2 Gamma = 0``: a quadratic whose positive root is

        H_M = 2 Gamma / q = (1/(pi R_M^2) + sqrt(1/(pi R_M^2)^2 + 8 Gamma Q)) / 2,

    and ``H_inf = H_M + q (Phi(1) - Phi(R_M))``: explicit in ``R_M``, as for the membrane
    (``Q = R_M^2 / 8`` at ``beta = 0`` gives ``eq:RmTrans``).  The branch is physical while the
    centre height ``H(0) = H_M - q (Phi(R_M) - Phi(0))`` is positive: the profile is monotone
    (``lap H = q (u + c1 i / l^2)`` decreases with ``R`` and so changes sign once), so first
    contact is at the centre, at the onset radius where ``H(0) = 0``.

Contacting branch (parameter ``theta``)
    The contact radius enters through ``log(C / l) = theta - 1/theta`` (``theta > 0``): near the
    onset (``theta -> 0``) the contact layer makes the solution depend on ``C`` through
    ``1 / K0(C / l) ~ 1 / log(l / C) ~ theta``, so ``H_inf`` is smooth and linear in ``theta``
    there; ``theta = 1`` is ``C = l``; large ``theta`` is ``C ~ l e^theta``.  At fixed ``C`` the
    width ``w = R_M - C`` of the wet annulus solves one scalar equation (meniscus and volume):

        q^2 H_q(R_M) + kappa q H_kappa(R_M) = 2 Gamma,   q = (1 - kappa V_kappa) / V_q,

    with ``kappa = sqrt(2 Gamma W / beta)``; without adhesion ``Gamma = H_q(R_M) / (2 V_q^2)``
    decreases monotonically from infinity (``w -> 0``) as the annulus widens, and with it the
    root is unique too (``q`` falls to zero before the residual can turn); it is bracketed in
    ``log w`` between :data:`WIDTH_FLOOR` bending lengths and ``1 - C`` (flooding) and located
    by Brent's method.  The contacting branch is thus the curve ``(C, w(C))`` traced in ``theta``.

Forces and energy (both branches)
    The clamp force ``F = (2 pi / Gamma)[H'(1) - beta (lap H)'(1)]`` equals
    ``(2 pi / Gamma)(q R_M^2 / 2 + B)`` exactly (``B``: the ``log R`` coefficient; the Bessel terms
    cancel), i.e. ``2 pi R_M^2 / H_M`` without contact (``eq:AdhesForce``, unchanged by bending) and
    the pressure on the wet annulus plus the contact-line force in contact.  Integrating
    ``int R (H'^2 + beta (lap H)^2) dR`` by parts with the sheet equation gives the energy in
    boundary terms: ``U = F H_inf / 2 - 1 / H_M - 2 pi R_M^2 - pi W C^2`` for both edges (for the
    pinned edge with the Gaussian-curvature term ``-pi beta (1 - nu) H'(1)^2 / Gamma``, which the
    moment-free condition makes cancel the boundary term).
"""

from __future__ import annotations

import math

from scipy.special import i0e, k1e

from .._roots import brent
from . import solution as so

PI = math.pi
#: smallest wet-annulus width searched, in bending lengths (at most this fraction of 1) and in
#: contact radii: in thinner annuli the closed forms lose ~(l/w)^2 and ~(C/w)^4 ulps to
#: cancellation (noise below w ~ 1e-4 C is seen); no root in range needs them (tests)
WIDTH_FLOOR = 1e-2
WIDTH_FLOOR_C = 1e-3
#: the contacting-branch parameter at the onset junction (C = l exp(-1e300): no output differs
#: from the onset state)
THETA_JUNCTION = 1e-300
#: residual assigned where the pressure parameter q would be <= 0 (the adhesive solution alone
#: holds more than the drop): "annulus too wide"
NO_SUCTION = -1e3


def log_xc(theta: float) -> float:
    """``log(C / l) = theta - 1 / theta``."""
    return theta - 1.0 / theta


def theta_of(log_ratio: float) -> float:
    """Inverse of :func:`log_xc`: the positive root of ``theta^2 - L theta - 1 = 0``."""
    root = math.sqrt(log_ratio * log_ratio + 4.0)
    return 2.0 / (root - log_ratio) if log_ratio < 0.0 else 0.5 * (log_ratio + root)


def contact_radius(theta: float, ell: float) -> float:
    """``C = l exp(theta - 1/theta)`` (0.0 below the floating-point range)."""
    lx = log_xc(theta)
    return ell * math.exp(lx) if lx > -745.0 else 0.0


def contact_curvature(gamma: float, beta: float, adhesion: float) -> float:
    """``kappa = H''(C+) = sqrt(2 Gamma W / beta)``, the bending Young-Dupre condition."""
    return math.sqrt(2.0 * gamma * adhesion / beta)


# ---------------------------------------------------------------------------
# non-contacting branch
# ---------------------------------------------------------------------------
def noncontact_state(r_m: float, gamma: float, ell: float, edge: str, nu: float):
    """``(h_m, hinf, q, h_centre, c1)`` on the non-contacting branch at meniscus radius ``r_m``."""
    c1, q_coef, dphi_clamp, dphi_centre = so.noncontact_terms(r_m, ell, edge, nu)
    inv_area = 1.0 / (PI * r_m * r_m)
    h_m = 0.5 * (inv_area + math.sqrt(inv_area * inv_area + 8.0 * gamma * q_coef))
    q = 2.0 * gamma / h_m
    return h_m, h_m + q * dphi_clamp, q, h_m - q * dphi_centre, c1


def noncontact_constant(r_m, h_m, q, c1, ell) -> float:
    """``A = H_M - q Phi(R_M)`` of the non-contacting profile ``H = q (P + c1 i) + A``, with
    ``P(R_M) = R_M^2/4 + beta (1 - a K1(a) I0(a))`` and ``i(R_M) = I0(a) / I0(1/l)``, ``a = R_M / l``."""
    a, big_x = r_m / ell, 1.0 / ell
    i0a = float(i0e(a))
    p_m = 0.25 * r_m * r_m + ell * ell * (1.0 - a * float(k1e(a)) * i0a)
    i_m = i0a / so.clamp_values(ell)[0] * math.exp(a - big_x)
    return h_m - q * (p_m + c1 * i_m)


def noncontact_hinf(r_m, gamma, ell, edge, nu) -> float:
    return noncontact_state(r_m, gamma, ell, edge, nu)[1]


def onset_radius(gamma: float, ell: float, edge: str, nu: float) -> float | None:
    """Meniscus radius at which the centre touches the plate (``H(0) = 0``), or None if ``>= 1``."""

    def centre(r):
        return noncontact_state(r, gamma, ell, edge, nu)[3]

    hi = 1.0 - 1e-12
    if centre(hi) > 0.0:
        return None
    lo = 0.5 * hi
    while centre(lo) <= 0.0:
        lo *= 0.5
    return brent(centre, lo, hi, xtol=1e-15, rtol=8.9e-16)


# ---------------------------------------------------------------------------
# contacting branch
# ---------------------------------------------------------------------------
def _residual(lx, width, gamma, ell, kappa, edge, nu):
    """``log(q^2 H_q + kappa q H_kappa) - log(2 Gamma)`` at ``(log(C/l), w)``, and the terms."""
    return residual_at(so.contact_constants(lx, ell, edge, nu), width, gamma, ell, kappa)


def residual_at(constants, width, gamma, ell, kappa):
    """:func:`_residual` from the :func:`.solution.contact_constants` of the contact radius."""
    terms = so.contact_terms_at(constants, width, ell)
    hm_q, hm_k, v_q, v_k = terms[:4]
    q = (1.0 - kappa * v_k) / v_q
    lhs = q * q * hm_q + kappa * q * hm_k
    if q <= 0.0 or lhs <= 0.0:
        return NO_SUCTION, q, terms
    return math.log(lhs) - math.log(2.0 * gamma), q, terms


def width_bounds(theta: float, ell: float):
    """``(w_min, w_max)``: the floor of the annulus width and the flooding width ``1 - C``."""
    c = contact_radius(theta, ell)
    return max(WIDTH_FLOOR * min(ell, 1.0), WIDTH_FLOOR_C * c), 1.0 - c


def flood_residual(theta, gamma, ell, kappa, edge, nu) -> float:
    """The residual at ``R_M = 1``: negative where a contacting state with ``R_M < 1`` exists."""
    lx = log_xc(theta)
    return _residual(lx, width_bounds(theta, ell)[1], gamma, ell, kappa, edge, nu)[0]


def contact_width(theta, gamma, ell, kappa, edge, nu, guess=None) -> float | None:
    """Width ``w = R_M - C`` of the wet annulus on the contacting branch at ``theta``, or None.

    The residual is negative above the root (a wider annulus holds too much) and positive below
    it.  The root is bracketed by steps growing geometrically from ``guess`` (a neighbouring
    state's width) or, without one, down from the flooding width ``1 - C`` by halvings, so that
    the round-off of the closed forms in very thin annuli, far below any root in range, is never
    sampled; Brent's method in ``log w`` then locates it.  None when the drop floods at this
    contact radius (no root with ``R_M < 1``) or the root lies below :data:`WIDTH_FLOOR`.
    """
    w_min, w_max = width_bounds(theta, ell)
    if w_max <= w_min:
        return None
    constants = so.contact_constants(log_xc(theta), ell, edge, nu)

    def f(w):
        return residual_at(constants, w, gamma, ell, kappa)[0]

    bracket = _bracket_from_guess(f, guess, w_min, w_max) if guess is not None else None
    if bracket is None:
        bracket = _bracket_from_flood(f, w_min, w_max)
        if bracket is None:
            return None
    lo, hi, f_lo, f_hi = bracket
    if f_lo == 0.0:
        return lo
    y = brent(lambda yy: f(math.exp(yy)), math.log(lo), math.log(hi), xtol=1e-15, rtol=8.9e-16, fa=f_lo, fb=f_hi)
    return math.exp(y)


def _bracket_from_flood(f, w_min, w_max):
    """``(lo, hi, f(lo) > 0, f(hi) < 0)`` by halvings from the flooding width, or None."""
    hi, f_hi = w_max, f(w_max)
    if f_hi >= 0.0:
        return None
    lo = 0.5 * hi
    f_lo = f(lo)
    while f_lo <= 0.0:
        hi, f_hi, lo = lo, f_lo, 0.5 * lo
        if lo < w_min:
            return None
        f_lo = f(lo)
    return lo, hi, f_lo, f_hi


def _bracket_from_guess(f, guess, w_min, w_max):
    """A bracket grown geometrically (ratio 1.01, x4 per step) around ``guess``, or None if it
    reaches either bound (then :func:`_bracket_from_flood` decides)."""
    w0 = min(max(guess, w_min), w_max)
    f0 = f(w0)
    if f0 == 0.0:
        return w0, w0, 0.0, 0.0
    up = f0 > 0.0  # the root is wider than the guess
    ratio = 1.01
    for _ in range(8):
        w1 = w0 * ratio if up else w0 / ratio
        if w1 >= w_max or w1 <= w_min:
            return None
        f1 = f(w1)
        if (f1 < 0.0) == up or f1 == 0.0:
            return (w0, w1, f0, f1) if up else (w1, w0, f1, f0)
        square = ratio * ratio
        w0, f0, ratio = w1, f1, square * square  # ratio^4 (products: the compiled twin's arithmetic)
    return None


def contact_state(theta, width, gamma, ell, kappa, edge, nu):
    """``(r_m, h_m, c, hinf, q, coef)`` of the contacting state at ``(theta, w)``.

    ``coef = (A, B, c, d)`` of the full profile (sources included), for :func:`.solution.profile_derivatives`.
    """
    lx = log_xc(theta)
    _, q, terms = _residual(lx, width, gamma, ell, kappa, edge, nu)
    hm_q, hm_k, _, _, h1_q, h1_k, coef_q, coef_k = terms
    c = contact_radius(theta, ell)
    coef = tuple(q * a + kappa * b for a, b in zip(coef_q, coef_k))
    return c + width, q * hm_q + kappa * hm_k, c, q * h1_q + kappa * h1_k, q, coef


def contact_hinf(theta, gamma, ell, kappa, edge, nu) -> float:
    """``H_inf`` along the contacting branch (NaN where it floods)."""
    w = contact_width(theta, gamma, ell, kappa, edge, nu)
    if w is None:
        return math.nan
    return contact_state(theta, w, gamma, ell, kappa, edge, nu)[3]


# ---------------------------------------------------------------------------
# force and energy
# ---------------------------------------------------------------------------
def clamp_force(gamma, q, r_m, log_coefficient) -> float:
    """``F = (2 pi / Gamma)[H'(1) - beta (lap H)'(1)] = (2 pi / Gamma)(q R_M^2 / 2 + B)``."""
    return 2.0 * PI * (0.5 * q * r_m * r_m + log_coefficient) / gamma


def energy(force, hinf, h_m, r_m, c, adhesion) -> float:
    """``U = F H_inf / 2 - 1 / H_M - 2 pi R_M^2 - pi W C^2`` (module docstring), ``eq:QSEnergy`` with bending."""
    return 0.5 * force * hinf - 1.0 / h_m - 2.0 * PI * r_m * r_m - PI * adhesion * c * c
