"""Trapped-pocket equilibria of the sheet with bending: a sealed liquid pocket inside a contact ring.

First contact is at the centre (:mod:`.thresholds`), so a pocket is never trapped at onset; but
the states exist, as for the membrane (:mod:`elastocap.statics.pocket`), once the contact ring
``C_1 <= R <= C_2`` seals a volume ``V_p`` (a parameter, conserved while the seal holds).

The pocket (exact solution)
---------------------------
On ``R < C_1`` a uniform pocket pressure (``q_p = -Gamma P_p``) gives the regular solution
``H = A + q_p R^2 / 4 + c I0(R/l)``.  At the inner edge of the ring ``H = H' = 0`` and, by the
bending Young-Dupre condition, ``H''(C_1-) = kappa = sqrt(2 Gamma W / beta)``: three linear
conditions for ``(A, q_p, c)``.  With ``x_1 = C_1 / l`` and ``g = x_1 I0(x_1) / I1(x_1) (> 2)``:

    q_p = 2 kappa / (2 - g) < 0,    c = -q_p C_1 l / (2 I1(x_1)),    A = -q_p C_1^2/4 - c I0(x_1),

and ``V_p = 2 pi [A C_1^2/2 + q_p C_1^4/16 + c l C_1 I1(x_1)]``.  *Without adhesion* (``kappa = 0``)
the pocket is empty: no trapped fluid without solid-solid adhesion, as for the membrane.  As
``beta -> 0``, ``q_p -> -2 sigma / C_1`` with ``sigma = kappa l = sqrt(2 Gamma W)``: the membrane's pocket.

The ring is flat, so it transmits neither moment nor shear: the pocket's pressure and the
plate's reaction at ``C_1`` cancel, and the outer region is an ordinary contacting equilibrium of
volume ``v = 1 - V_p``, i.e. the unit-volume equilibrium at ``(Gamma / v^2, H_inf / v)`` with the same
``beta`` and ``W`` (heights times ``v``, forces over ``v``; ``kappa`` scales consistently).  By the
same integration by parts as :mod:`.branches` the pocket's sheet energy is ``-q_p V_p / (2 Gamma)``,
to which the adhesion it forgoes, ``pi W C_1^2``, is added.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.special import i0e, i1e

from ...params import check_adhesion, check_gamma, check_hinf
from .._roots import brent
from . import solution as so
from .solve import BendingEquilibrium, bending_equilibria, check_bending, check_edge

__all__ = ["BendingPocket", "bending_trapped_pockets", "pocket_solution"]


def pocket_solution(c1: float, kappa: float, ell: float):
    """``(q_p, V_p, H(0))`` of the pocket of radius ``c1`` (module docstring)."""
    x1 = c1 / ell
    i0, i1 = float(i0e(x1)), float(i1e(x1))  # the common e^x1 cancels in every ratio below
    g = x1 * i0 / i1 if x1 > 1e-4 else 2.0 + 0.25 * x1 * x1
    q_p = 2.0 * kappa / (2.0 - g)
    # H = q_p (R^2 - C1^2)/4 + c (I0(x) - I0(x1)) with c I1(x1) = -q_p C1 l / 2
    k = -q_p * c1 * ell / (2.0 * i1)  # c e^x1
    vol = 2.0 * math.pi * (q_p * (c1**4 / 16.0 - c1**4 / 8.0) + k * (ell * c1 * i1 - 0.5 * c1 * c1 * i0))
    h0 = -q_p * c1 * c1 / 4.0 + k * (math.exp(-x1) - i0)
    return q_p, vol, h0


@dataclass(frozen=True)
class BendingPocket:
    """A sealed pocket (``R < c_inner``), the contact ring up to ``c_outer`` and the outer drop."""

    gamma: float
    hinf: float
    bending: float
    adhesion: float
    pocket_volume: float
    c_inner: float
    c_outer: float
    r_m: float
    h_m: float
    pocket_pressure: float
    pocket_height: float
    force: float
    energy: float
    stable: bool
    outer: BendingEquilibrium

    def as_dict(self) -> dict:
        out = {
            k: getattr(self, k)
            for k in (
                "gamma",
                "hinf",
                "bending",
                "adhesion",
                "pocket_volume",
                "c_inner",
                "c_outer",
                "r_m",
                "h_m",
                "pocket_pressure",
                "pocket_height",
                "force",
                "energy",
                "stable",
            )
        }
        return out


def bending_trapped_pockets(
    gamma, hinf, *, bending, adhesion, pocket_volume, edge=so.CLAMPED, poisson_ratio=0.5
) -> list[BendingPocket]:
    """All trapped-pocket states at ``(gamma, hinf)`` with pocket volume ``V_p`` (empty for ``W = 0``)."""
    gamma, hinf, beta = check_gamma(gamma), check_hinf(hinf), check_bending(bending)
    adhesion = check_adhesion(adhesion)
    edge, nu = check_edge(edge, poisson_ratio)
    if (
        isinstance(pocket_volume, bool)
        or not isinstance(pocket_volume, (int, float))
        or not 0.0 < float(pocket_volume) < 1.0
    ):
        raise ValueError(f"`pocket_volume` must be a number in (0, 1), got {pocket_volume!r}.")
    vp = float(pocket_volume)
    if adhesion == 0.0:
        return []
    ell = math.sqrt(beta)
    kappa = math.sqrt(2.0 * gamma * adhesion / beta)
    c1 = _pocket_radius(vp, kappa, ell)
    q_p, _, h0 = pocket_solution(c1, kappa, ell)
    v = 1.0 - vp
    extra = -q_p * vp / (2.0 * gamma) + math.pi * adhesion * c1 * c1
    out = []
    for e in bending_equilibria(
        gamma / (v * v), hinf / v, bending=beta, adhesion=adhesion, edge=edge, poisson_ratio=nu
    ):
        if e.contact and e.c > c1:
            out.append(
                BendingPocket(
                    gamma,
                    hinf,
                    beta,
                    adhesion,
                    vp,
                    c1,
                    e.c,
                    e.r_m,
                    v * e.h_m,
                    -q_p / gamma,
                    h0,
                    e.force / v,
                    e.energy + extra,
                    e.stable,
                    e,
                )
            )
    return out


def _pocket_radius(vp, kappa, ell):
    """The pocket radius holding ``vp`` (``V_p`` grows monotonically with ``C_1``)."""

    def f(lc):
        return math.log(pocket_solution(math.exp(lc), kappa, ell)[1]) - math.log(vp)

    lo, hi = math.log(1e-6), 0.0
    while f(lo) > 0.0:
        lo -= 5.0
    return math.exp(brent(f, lo, hi, xtol=1e-15, rtol=8.9e-16)) if f(hi) > 0.0 else math.inf
