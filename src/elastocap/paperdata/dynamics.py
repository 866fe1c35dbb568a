"""Data of the figures of section 'Dynamics': ``fig:DynamicForce`` (9a, 9b) and ``fig:DimpleFormation`` (10).

Film policy: these figures reproduce the paper's own (sharp-contact) model, so every run that
the sharp model can do passes ``film=0`` explicitly (the dynamics' default thin film changes the
late-time dimple: at Gamma = 100 the neck reaches the film at t ~ 1000).  Only the Gamma = 1000
curve of 9b, where the sharp model seals the meniscus at t ~ 1e-3 and stops, runs with the film
:data:`FILM_9B` (``docs/film.md``), and the figure says so.

Each run is one cacheable computation (:mod:`elastocap._cache`) returning only what
the figure draws, so the runs of a figure can go to different worker processes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._cache import resolve, spec

HINF = 5.0
GAMMAS_9A = (0.5, 1.0, 2.0, 5.0)
GAMMAS_9B = (20.0, 50.0, 100.0, 150.0, 1000.0)  # 20 is non-contacting at H_inf = 5: skipped
#: Gamma of 9b above which the sharp model seals the meniscus (fails) and the film is used
SHARP_LIMIT_9B = 150.0
#: film thickness eps of those runs (the dynamics' default, elastocap.contact.DEFAULT_FILM)
FILM_9B = 1e-3
#: at H_inf = 5 this Gamma floods (no equilibrium with R_M < 1): named on the figure
FLOODS_9B = 1e4
T_END_9B = 1e5
TIMES_10 = (0.0, 1e-3, 1e-2, 0.1, 1.0, 100.0)
#: |F - F_inf|/F_inf below this is mesh error, not dynamics: not drawn in 9a
FLOOR_9A = 1e-7
#: e-folding times of the slowest mode simulated in 9a, and output samples
EFOLDS_9A = 12.0
SAMPLES_9A = 400
#: earliest time drawn in 9b
T_MIN_9B = 1e-4


@dataclass(frozen=True)
class Approach:
    """``F(t)`` approaching the equilibrium force ``force_inf`` from the flat start.

    ``deficit = (F_inf - F)/F_inf`` at the output times ``t``; ``sigma`` the linear-stability
    rate of the equilibrium (9a); ``status`` and ``t_stop`` of the run.
    """

    gamma: float
    hinf: float
    force_inf: float
    t: np.ndarray
    deficit: np.ndarray
    status: str
    t_stop: float
    sigma: float = float("nan")
    t_end: float = float("nan")
    film: float = 0.0


def noncontact_approach(gamma, hinf, cells=None) -> Approach | None:
    """Flat start relaxing to the stable non-contacting equilibrium for 12 e-folding times (None if none).

    The slowest rate ``sigma`` is that of the linear-stability problem (``Ap:LinStab``);
    tight tolerances (``rtol = 1e-10``) resolve the exponential tail down to ~1e-7.
    """
    from ..dynamics import growth_rate, simulate
    from ..statics import equilibria

    eq = [e for e in equilibria(gamma, hinf) if e.stable and not e.contact]
    if not eq:
        return None
    eq = eq[0]
    sigma = growth_rate(eq)
    t_end = EFOLDS_9A / abs(sigma)
    times = np.linspace(t_end / SAMPLES_9A, t_end, SAMPLES_9A)
    res = simulate(gamma, hinf, t_end, times=times, mesh=cells, rtol=1e-10, atol=1e-14, film=0.0)
    return Approach(
        gamma,
        hinf,
        eq.force,
        res.t,
        (eq.force - res.force) / eq.force,
        res.status,
        float(res.t[-1]),
        float(sigma),
        float(t_end),
    )


def contact_approach(gamma, hinf, t_end, cells=None, film=0.0) -> Approach | None:
    """Flat start draining to the stable contacting equilibrium until ``t_end`` (None if not contacting);
    ``film`` 0 is the paper's model."""
    from ..dynamics import simulate
    from ..statics import equilibria

    eq = [e for e in equilibria(gamma, hinf) if e.stable]
    if not eq or not eq[-1].contact:
        return None
    eq = eq[-1]
    res = simulate(gamma, hinf, t_end, mesh=cells, film=film)
    return Approach(
        gamma, hinf, eq.force, res.t, (eq.force - res.force) / eq.force, res.status, float(res.t[-1]), film=float(film)
    )


def units_9a(gammas=GAMMAS_9A, hinf: float = HINF, cells: int | None = None) -> dict:
    return {g: spec(noncontact_approach, float(g), float(hinf), cells) for g in gammas}


def data_9a(gammas=GAMMAS_9A, hinf: float = HINF, cells: int | None = None) -> dict:
    """``{gamma: Approach}`` of ``fig:DynamicForce`` (a); non-contacting Gammas only."""
    return {g: a for g, a in resolve(units_9a(gammas, hinf, cells)).items() if a is not None}


def units_9b(gammas=GAMMAS_9B, hinf: float = HINF, t_end: float = T_END_9B, cells: int | None = None) -> dict:
    return {
        g: spec(contact_approach, float(g), float(hinf), float(t_end), cells, 0.0 if g <= SHARP_LIMIT_9B else FILM_9B)
        for g in gammas
    }


@dataclass(frozen=True)
class ContactApproaches:
    """The contacting approaches of ``fig:DynamicForce`` (b) by Gamma, and the flooding height of
    :data:`FLOODS_9B` (no equilibrium at that Gamma below it)."""

    runs: dict
    floods_gamma: float
    flood_hinf: float


def data_9b(
    gammas=GAMMAS_9B, hinf: float = HINF, t_end: float = T_END_9B, cells: int | None = None
) -> ContactApproaches:
    """``fig:DynamicForce`` (b): the runs of the contacting Gammas only."""
    from ..statics import flooding_height

    runs = {g: a for g, a in resolve(units_9b(gammas, hinf, t_end, cells)).items() if a is not None}
    return ContactApproaches(runs, FLOODS_9B, float(flooding_height(FLOODS_9B)))


@dataclass(frozen=True)
class Snapshot:
    """Membrane profile ``H(R)`` on ``-R_M..R_M`` mirrored, at output time ``t``."""

    t: float
    r: np.ndarray
    h: np.ndarray
    r_m: float


def dimple_snapshots(gamma, hinf, times, cells=None) -> tuple:
    """The flat start at ``(gamma, hinf)`` at each of ``times`` (0 is the flat start itself)."""
    from ..dynamics import simulate

    out = np.asarray([t for t in times if t > 0], dtype=float)
    res = simulate(gamma, hinf, float(out.max()), times=out, mesh=cells, film=0.0)
    snaps = []
    for t in times:
        k = int(np.argmin(np.abs(res.t - t)))
        r, h = res.profile(k)
        snaps.append(
            Snapshot(float(res.t[k]), np.concatenate([-r[::-1], r]), np.concatenate([h[::-1], h]), float(res.r_m[k]))
        )
    return tuple(snaps)


def units_10(gamma: float = 100.0, hinf: float = HINF, times=TIMES_10, cells: int | None = None) -> dict:
    return {"snapshots": spec(dimple_snapshots, float(gamma), float(hinf), times, cells)}


def data_10(gamma: float = 100.0, hinf: float = HINF, times=TIMES_10, cells: int | None = None) -> tuple:
    """Six snapshots of ``fig:DimpleFormation``."""
    return resolve(units_10(gamma, hinf, times, cells))["snapshots"]
