"""Trapped-pocket equilibria: a contact ring enclosing liquid, possible only with adhesion.

A *trapped pocket* is an axisymmetric state with a liquid pocket on ``0 <= R < C_1``, a ring
of solid-solid contact ``C_1 <= R <= C_2`` and the outer wet annulus ``C_2 < R < R_M`` that
ends at the meniscus.  The ring seals the pocket: its liquid cannot reach the meniscus, so
its volume ``V_p`` (in units of the drop volume) is conserved and is a parameter of the
state, not an unknown; the pocket pressure ``P_p`` is free.

The pocket (exact solution)
---------------------------
On ``R < C_1`` the uniform pressure ``P_p`` gives ``H = alpha (C_1^2 - R^2)`` with
``P_p = 4 alpha / Gamma`` (``eq:Poisson``, ``H'(0) = 0``, ``H(C_1) = 0``).  At the inner edge of
the ring the membrane must leave the plate at the Young-Dupre slope (``|H'(C_1)| = sigma =
sqrt(2 Gamma W)``, the same condition as at the outer edge), so ``alpha = sigma / (2 C_1)`` and

    V_p = pi sigma C_1^3 / 4,      P_p = 2 sigma / (Gamma C_1),      H(0) = sigma C_1 / 2.

*Without adhesion* (``W = 0``, the paper's contact conditions ``H = H' = 0``) this forces
``alpha = 0``: the pocket has no volume.  That is the paper's remark that no equilibrium with
an annular contact containing trapped fluid exists; with ``W > 0`` every pocket volume has
exactly one pocket, of radius ``C_1 = (4 V_p / (pi sigma))^(1/3)``.

The pocket is mechanically isolated: the ring is flat, so no tension is transmitted across
it, and the pocket's pressure force on the plate cancels the pull of its contact line,
``-P_p pi C_1^2 + 2 pi C_1 sigma / Gamma = 0``.  The outer region is therefore an ordinary
adhesive contacting equilibrium with the remaining volume ``1 - V_p``; by the scalings of
``eq:DimlessVars`` (``Gamma ~ V^-2``, ``H ~ V^-1``, ``F ~ V``, ``U`` independent of ``V``) it is
the unit-volume equilibrium at ``(Gamma / v^2, H_inf / v, W)`` with ``v = 1 - V_p``, heights
multiplied by ``v`` and forces divided by ``v``.  A pocket state exists for each outer
contacting equilibrium whose contact radius ``C_2`` exceeds ``C_1``.

Energy and stability
--------------------
Relative to full contact on ``R < C_2`` the pocket adds its membrane energy and returns its
adhesion, ``(pi / Gamma) int_0^C1 R H'^2 dR + pi W C_1^2 = (3/2) pi W C_1^2``.  At fixed
``V_p`` the pocket's energy as a function of ``C_1`` (after minimising over its shape, a
strictly convex Dirichlet problem) is ``4 V_p^2 / (pi Gamma C_1^4) + pi W C_1^2``, strictly
convex with its minimum exactly at the Young-Dupre radius above: the pocket is stable, and
the state is stable exactly when its outer equilibrium is (:func:`~elastocap.statics.equilibria`
labels).

Is the pocket volume set by energy?  ``dU/dV_p = P_p - P_outer = 2 sigma / (Gamma C_1) +
2 / H_M > 0`` (the pocket is pressurised, the outer liquid is in suction), so the energy
falls as liquid leaves the pocket.  If the seal leaks (a film, roughness) the pocket drains
completely: there is no pocket equilibrium with a free volume, only the one-parameter family
of sealed, constrained equilibria computed here -- which are the end states of drainage
only as long as the seal holds.  This is the static counterpart of the draining dimple of
``eq:DimpleScaling``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..params import as_float, check_gamma, check_hinf
from . import branches as br
from .solve import Equilibrium, find_equilibria, statics_physics

__all__ = ["TrappedPocket", "trapped_pocket_equilibria", "pocket_radius"]


@dataclass(frozen=True)
class TrappedPocket:
    """A sealed liquid pocket inside a contact ring, with the outer drop (module docstring).

    Attributes
    ----------
    gamma, hinf, adhesion, pocket_volume : float
        Inputs; ``pocket_volume`` is ``V_p`` in units of the total drop volume.
    c_inner, c_outer : float
        Inner and outer radii ``C_1 < C_2`` of the contact ring.
    r_m, h_m : float
        Meniscus radius and height.
    pocket_pressure, pocket_height : float
        ``P_p = 2 sigma / (Gamma C_1)`` and ``H(0) = sigma C_1 / 2``.
    force : float
        Force on the plate (that of the outer drop; the pocket's is zero).
    energy : float
        ``U`` of ``eq:QSEnergy`` with ``-pi W x`` (ring area).
    stable : bool
        Stability at fixed ``(gamma, hinf, pocket_volume)``.
    outer : Equilibrium
        The outer drop as the unit-volume equilibrium at ``(gamma / v^2, hinf / v)``.
    """

    gamma: float
    hinf: float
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
    outer: Equilibrium

    @property
    def outer_pressure(self) -> float:
        """Pressure of the outer liquid, ``-2 / H_M``."""
        return -2.0 / self.h_m

    def profile(self, r):
        """Membrane height at radii ``r`` in ``[0, 1]`` (pocket, ring, outer drop, dry annulus)."""
        import numpy as np

        r = np.asarray(r, dtype=float)
        if np.any(~np.isfinite(r)) or np.any(r < 0.0) or np.any(r > 1.0):
            raise ValueError("`r` must lie in [0, 1].")
        v = 1.0 - self.pocket_volume
        alpha = self.pocket_height / (self.c_inner * self.c_inner)
        pocket = alpha * (self.c_inner**2 - r * r)
        outer = v * np.asarray(self.outer.profile(r))
        out = np.where(r < self.c_inner, pocket, np.where(r <= self.c_outer, 0.0, outer))
        return float(out) if out.ndim == 0 else out

    def as_dict(self) -> dict:
        return {
            "c_inner": self.c_inner,
            "c_outer": self.c_outer,
            "r_m": self.r_m,
            "h_m": self.h_m,
            "pocket_volume": self.pocket_volume,
            "pocket_pressure": self.pocket_pressure,
            "pocket_height": self.pocket_height,
            "force": self.force,
            "energy": self.energy,
            "stable": self.stable,
            "adhesion": self.adhesion,
        }


def pocket_radius(gamma, adhesion=None, pocket_volume=None, *, physics=None) -> float:
    """Radius ``C_1 = (4 V_p / (pi sqrt(2 Gamma W)))^(1/3)`` of the pocket of volume ``V_p``."""
    sigma = br.contact_slope(check_gamma(gamma), statics_physics(physics, adhesion=adhesion).adhesion)
    if sigma == 0.0:
        raise ValueError("`adhesion` must be > 0: without adhesion no pocket has a volume (module docstring).")
    return (4.0 * _check_volume(pocket_volume) / (math.pi * sigma)) ** (1.0 / 3.0)


def _check_volume(value) -> float:
    try:
        x = as_float("pocket_volume", value)
    except ValueError:
        x = math.nan
    if not 0.0 < x < 1.0:
        raise ValueError(f"`pocket_volume` must be a number in (0, 1) (a fraction of the drop volume), got {value!r}.")
    return x


def trapped_pocket_equilibria(gamma, hinf, adhesion=None, pocket_volume=None, *, physics=None) -> list[TrappedPocket]:
    """All trapped-pocket equilibria at ``(gamma, hinf)`` with adhesion ``W`` and pocket volume ``V_p``.

    Parameters
    ----------
    gamma, hinf : float
        Deformability and clamp height (``eq:DimlessVars``).
    adhesion : float
        ``W >= 0`` (shorthand for ``physics=Physics(adhesion=W)``); for ``W = 0`` the answer is
        always empty (module docstring).
    pocket_volume : float
        Sealed volume ``0 < V_p < 1`` in units of the drop volume.

    Returns
    -------
    list of TrappedPocket
        One per contacting outer equilibrium with ``C_2 > C_1``, sorted by ``R_M``.
    """
    ph = statics_physics(physics, adhesion=adhesion)
    gamma, hinf, adhesion = check_gamma(gamma), check_hinf(hinf), ph.adhesion
    vp = _check_volume(pocket_volume)
    if not ph.membrane:
        from .bending import bending_trapped_pockets

        return bending_trapped_pockets(
            gamma,
            hinf,
            bending=ph.bending,
            adhesion=adhesion,
            pocket_volume=vp,
            edge=ph.edge,
            poisson_ratio=ph.poisson_ratio,
        )
    if adhesion == 0.0:
        return []
    v = 1.0 - vp
    sigma = br.contact_slope(gamma, adhesion)
    c1 = (4.0 * vp / (math.pi * sigma)) ** (1.0 / 3.0)
    g_o, h_o = gamma / (v * v), hinf / v
    check_gamma(g_o)
    pocket_energy = 1.5 * math.pi * adhesion * c1 * c1
    out = []
    for e in find_equilibria(g_o, h_o, ph):
        if not e.contact or e.c <= c1:
            continue
        out.append(
            TrappedPocket(
                gamma,
                hinf,
                adhesion,
                vp,
                c1,
                e.c,
                e.r_m,
                v * e.h_m,
                2.0 * sigma / (gamma * c1),
                0.5 * sigma * c1,
                e.force / v,
                e.energy + pocket_energy,
                e.stable,
                e,
            )
        )
    return out
