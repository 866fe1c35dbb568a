"""Quasi-static detachment strategies of `fig:WorkofAdhesion` and `fig:DetachPaths`.

Starting from a stable contacting equilibrium ``(Gamma_0, H_inf^0)``:

* :func:`yank` -- pull off at fixed tension, ``H_inf -> inf`` (dashed path of
  `fig:DetachPaths`);
* :func:`peel_then_yank` -- first lower ``Gamma`` by ``delta_gamma`` at fixed
  ``H_inf`` (raise the tension), then pull off (solid path);
* :func:`optimal_detachment` -- the ``delta_gamma`` that minimises the work of
  separation ``eq:Wadh`` (dotted path).

Because the equilibrium energy ``U`` (``eq:QSEnergy``) is a state function and
ends at ``U = 0`` when ``H_inf = inf``, every path has
``W_sep = -U(Gamma_0, H_inf^0) + (energy lost in snaps)``: the strategies differ only
in what the snap from contact to non-contact dissipates.  That loss grows with
``Gamma`` along the upper fold curve, so lowering ``Gamma`` before the pull helps
until contact is lost; beyond the contact-loss point the state is already out of
contact, the path has no further snap and ``W_sep`` is constant (a plateau).  The
optimum reported is the smallest minimising ``delta_gamma`` -- the contact-loss
point, as the paper states (``Gamma = 100, H_inf = 5``: ``delta_gamma = 65.553``, 4.98 %
saved; ``Gamma = 1000, H_inf = 20``: 2.88 %).  Near the cusp, where the upper fold
is non-contacting, contact is lost continuously (kind "onset") and the plateau
starts only where the pull no longer crosses a fold (e.g. at the cusp
``Gamma = 7.976`` for ``Gamma_0 = 12, H_inf = 2``, 1.0 % saved).

Every strategy takes ``physics=`` (or ``adhesion=``, ``bending=``).  At ``Gamma = 100,
H_inf = 5`` peeling to the contact-loss point still saves about 5 %: 4.99 % with ``W = 0.01``,
4.92 % with ``W = 0.1``, 4.85 % with ``beta = 1e-4`` and 4.56 % with ``beta = 1e-3``
(``tests/test_detachment_physics.py``).  A peel raises the tension, so a sheet's ``beta``
falls with ``Gamma`` along it (:func:`.quasistatic.tension_physics`); the scan of
``delta_gamma`` stops where ``beta`` would leave its range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from ..params import as_float, check_gamma, check_hinf
from ..physics import BENDING_RANGE, PAPER, Physics
from ..statics.solve import statics_physics
from ..statics.thresholds import ContactLoss
from ..statics.thresholds import contact_loss_gamma as _statics_contact_loss
from .quasistatic import PathWork, check_tension_range, gamma_to, hinf_to, start_state
from .quasistatic import trace_path as _follow

__all__ = [
    "Detachment",
    "OptimalDetachment",
    "ContactLoss",
    "yank",
    "peel_then_yank",
    "optimal_detachment",
    "peel_contact_loss",
]

#: points of the delta_gamma scan (guards the bounded minimisation against local minima)
SCAN_POINTS = 33
#: the scan stops at Gamma_0 * (1 - DELTA_GAMMA_MAX_FRAC) ... Gamma must stay positive
DELTA_GAMMA_MAX_FRAC = 0.999
#: absolute tolerance of the bounded minimisation, relative to Gamma_0
MIN_XTOL = 1e-10
#: works within this relative distance of the minimum count as minimal (plateau detection)
PLATEAU_RTOL = 1e-10
#: the reported optimum on a plateau: this far (relative to Gamma_0) past its located left edge,
#: so that the optimal path loses contact during the peel, not in the pull that follows
PLATEAU_STEP = 1e-8
#: a sheet's contact loss is sought down to this fraction of Gamma_0 (or the end of the bending range)
LOSS_GAMMA_FLOOR = 1e-6
#: relative precision in Gamma of a sheet's continuous contact loss (bisection)
LOSS_RTOL = 1e-13
#: the search for a sheet's contact loss lowers Gamma by this factor at a time
LOSS_STEP = 10.0**-0.25


@dataclass(frozen=True)
class Detachment:
    """A detachment strategy and its quasi-static work of separation ``eq:Wadh``."""

    from .._html import repr_html as _repr_html_  # Jupyter: table and profile plot

    strategy: str
    gamma0: float
    hinf0: float
    delta_gamma: float
    path: PathWork
    yank_work: float

    @property
    def work(self) -> float:
        return self.path.work

    @property
    def parts(self) -> dict:
        return self.path.parts

    @property
    def physics(self) -> Physics:
        """The statics physics of the path (:attr:`PathWork.physics`)."""
        return self.path.physics

    @property
    def saving_vs_yank(self) -> float:
        """Relative saving ``(W_yank - W_sep) / W_yank``."""
        return (self.yank_work - self.work) / self.yank_work

    def as_dict(self) -> dict:
        return {
            "strategy": self.strategy,
            "gamma": self.gamma0,
            "hinf": self.hinf0,
            "delta_gamma": self.delta_gamma,
            "work": self.work,
            "parts": self.parts,
            "saving_vs_yank": self.saving_vs_yank,
            "yank_work": self.yank_work,
            "status": self.path.status,
            "physics": self.physics.as_dict(),
            "path": self.path.as_dict(),
        }


@dataclass(frozen=True)
class OptimalDetachment:
    """The optimal peel-then-yank strategy found by :func:`optimal_detachment`."""

    from .._html import repr_html as _repr_html_  # Jupyter: table and profile plot

    gamma0: float
    hinf0: float
    delta_gamma: float
    best: Detachment
    contact_loss: ContactLoss
    plateau: bool
    scan: tuple[tuple[float, float], ...]

    strategy = "optimal"

    @property
    def work(self) -> float:
        return self.best.work

    @property
    def parts(self) -> dict:
        return self.best.parts

    @property
    def yank_work(self) -> float:
        return self.best.yank_work

    @property
    def saving_vs_yank(self) -> float:
        return self.best.saving_vs_yank

    @property
    def path(self) -> PathWork:
        return self.best.path

    @property
    def physics(self) -> Physics:
        return self.best.physics

    def as_dict(self) -> dict:
        d = self.best.as_dict()
        d.update(
            {
                "strategy": "optimal",
                "contact_loss": self.contact_loss.as_dict(),
                "contact_loss_delta_gamma": self.gamma0 - self.contact_loss.gamma,
                "plateau": self.plateau,
                "scan": [list(p) for p in self.scan],
            }
        )
        return d


def _check_start(gamma, hinf0, physics=None, adhesion=None, bending=None):
    """Validated ``(gamma, hinf0, statics physics)`` of a public call; ``ValueError`` naming
    ``hinf`` when the start is not a stable contacting state."""
    ph = statics_physics(physics, adhesion=adhesion, bending=bending)
    gamma = check_gamma(gamma)
    hinf0 = check_hinf(hinf0)
    start_state(gamma, hinf0, "contact", ph)
    return gamma, hinf0, ph


def yank(gamma, hinf0, *, physics=None, adhesion=None, bending=None) -> Detachment:
    """Pull off at fixed ``Gamma``: ``H_inf: hinf0 -> inf`` (`fig:WorkofAdhesion` a).

    ``W_sep = int_{H_inf^0}^inf F dH_inf`` along the followed branch, computed from
    ``eq:QSEnergy`` (the snaps at folds are reported in ``parts``).  ``physics`` (or the
    shorthands ``adhesion=W``, ``bending=beta``) is the sheet and contact physics
    (:class:`elastocap.physics.Physics`; default the paper's membrane).
    """
    return _yank(*_check_start(gamma, hinf0, physics, adhesion, bending))


def _yank(gamma: float, hinf0: float, physics: Physics = PAPER) -> Detachment:
    pw = _follow(gamma, hinf0, (hinf_to(math.inf),), "contact", physics)
    return Detachment("yank", gamma, hinf0, 0.0, pw, pw.work)


def peel_then_yank(
    gamma, hinf0, delta_gamma, *, yank_work=None, physics=None, adhesion=None, bending=None
) -> Detachment:
    """Lower ``Gamma`` by ``delta_gamma`` at fixed ``H_inf``, then pull off (`fig:WorkofAdhesion` b).

    Parameters
    ----------
    gamma, hinf0 : float
        Start, a stable contacting equilibrium.
    delta_gamma : float
        ``0 <= delta_gamma < gamma``.
    yank_work : float, optional
        Work of :func:`yank` from the same start (and physics), if already known.
    physics, adhesion, bending : optional
        As in :func:`yank`.
    """
    gamma, hinf0, ph = _check_start(gamma, hinf0, physics, adhesion, bending)
    dg = _check_delta(delta_gamma, gamma)
    check_tension_range(ph, gamma, gamma - dg, "delta_gamma")
    return _peel_then_yank(gamma, hinf0, dg, yank_work, ph)


def _peel_then_yank(gamma: float, hinf0: float, dg: float, yank_work=None, physics: Physics = PAPER) -> Detachment:
    if yank_work is None:
        yank_work = _yank(gamma, hinf0, physics).work
    segs = (hinf_to(math.inf),) if dg == 0.0 else (gamma_to(gamma - dg), hinf_to(math.inf))
    pw = _follow(gamma, hinf0, segs, "contact", physics)
    return Detachment("peel", gamma, hinf0, dg, pw, float(yank_work))


def _check_delta(delta_gamma, gamma):
    dg = as_float("delta_gamma", delta_gamma)
    if not math.isfinite(dg) or dg < 0.0 or dg >= gamma:
        raise ValueError(f"`delta_gamma` must satisfy 0 <= delta_gamma < gamma = {gamma:g}, got {delta_gamma!r}.")
    return dg


def peel_contact_loss(gamma, hinf0, *, physics=None, adhesion=None, bending=None) -> ContactLoss:
    """Where the stable contacting state at fixed ``hinf0`` loses contact as ``Gamma`` decreases from ``gamma``.

    :func:`elastocap.statics.contact_loss_gamma` started at ``gamma``: either an upper fold
    (kind "fold", a snap; with adhesion or bending possibly the corner of the contact onset)
    or continuous shrinking of the contact to ``C = 0`` ("onset").  ``physics``, ``adhesion``,
    ``bending`` as in :func:`yank`.
    """
    gamma, hinf0, ph = _check_start(gamma, hinf0, physics, adhesion, bending)
    return _contact_loss(gamma, hinf0, ph)


def _contact_loss(gamma: float, hinf0: float, physics: Physics) -> ContactLoss:
    """:func:`peel_contact_loss` for validated arguments.

    A membrane's is the statics' threshold (:func:`elastocap.statics.contact_loss_gamma`); a
    sheet's bending stiffness scales with ``Gamma`` as the tension changes
    (:func:`.quasistatic.tension_physics`), so its state is followed by the path follower: the
    first snap out of contact, or the ``Gamma`` where the contact shrinks to ``C = 0``
    (bisection in ``log Gamma`` to :data:`LOSS_RTOL`).
    """
    if physics.membrane:
        return _statics_contact_loss(hinf0, gamma_start=gamma, physics=physics)
    g_low = gamma * max(BENDING_RANGE[0] / physics.bending, LOSS_GAMMA_FLOOR)
    g = gamma
    while g > g_low:  # a quarter decade at a time (the paths share their evaluations)
        g = max(g * LOSS_STEP, g_low)
        pw = _follow(gamma, hinf0, (gamma_to(g),), "contact", physics)
        if not pw.pieces[-1].contact_end or pw.status != "attached":
            break
    for snap in pw.snaps:
        if snap.contact_before and not snap.contact_after:
            return ContactLoss(snap.gamma, hinf0, "fold", physics.adhesion)
        if not snap.contact_before:  # pragma: no cover - lost continuously before a snap
            break
    lost = next((p for p in pw.pieces if p.contact_start and not p.contact_end), None)
    if lost is None:
        raise ValueError(
            f"`hinf` = {hinf0:g}: the sheet stays in contact down to Gamma = {g_low:g} "
            f"(beta = {physics.bending * g_low / gamma:.3g}), the end of the bending range."
        )

    def in_contact(g):
        return _follow(gamma, hinf0, (gamma_to(g),), "contact", physics).pieces[-1].contact_end

    lo, hi = math.log(min(lost.gamma_start, lost.gamma_end)), math.log(max(lost.gamma_start, lost.gamma_end))
    while hi - lo > LOSS_RTOL:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if in_contact(math.exp(mid)) else (mid, hi)
    return ContactLoss(math.exp(hi), hinf0, "onset", physics.adhesion)


def optimal_detachment(
    gamma, hinf0, *, n_scan: int = SCAN_POINTS, physics=None, adhesion=None, bending=None
) -> OptimalDetachment:
    """The peel-then-yank ``delta_gamma`` with the least work of separation ``eq:Wadh``.

    A scan of ``n_scan`` values of ``delta_gamma`` in ``[0, 0.999 gamma]``
    guards against local minima; a bounded scalar minimisation refines the
    best bracket.  When the minimum is a plateau (``W_sep`` constant once contact is
    lost) the smallest minimiser is located by Brent's method on
    ``W(delta_gamma) - W_min``; the optimum reported lies ``PLATEAU_STEP * gamma``
    past it, so that its path loses contact while peeling.

    ``physics``, ``adhesion``, ``bending`` as in :func:`yank`.

    Returns
    -------
    OptimalDetachment
        The optimum, its saving relative to :func:`yank`, the contact-loss point
        (:func:`peel_contact_loss`) and the scan.
    """
    gamma, hinf0, ph = _check_start(gamma, hinf0, physics, adhesion, bending)
    if int(n_scan) < 5:
        raise ValueError("`n_scan` must be at least 5.")
    w_yank = _yank(gamma, hinf0, ph).work

    def work(dg):
        return _peel_then_yank(gamma, hinf0, float(dg), w_yank, ph).work

    frac = DELTA_GAMMA_MAX_FRAC if ph.membrane else min(DELTA_GAMMA_MAX_FRAC, 1.0 - BENDING_RANGE[0] / ph.bending)
    grid = np.linspace(0.0, frac * gamma, int(n_scan))
    vals = np.array([w_yank] + [work(x) for x in grid[1:]])
    i = int(np.argmin(vals))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    res = minimize_scalar(work, bounds=(a, b), method="bounded", options={"xatol": MIN_XTOL * gamma})
    w_min = min(float(res.fun), float(vals[i]))
    tol = PLATEAU_RTOL * abs(w_min)
    near = np.nonzero(vals <= w_min + tol)[0]
    plateau = len(near) >= 2
    if plateau:
        j = int(near[0])
        if j > 0:
            edge = brentq(lambda x: work(x) - w_min - tol, grid[j - 1], grid[j], xtol=MIN_XTOL * gamma)
            dg_opt = min(edge + PLATEAU_STEP * gamma, float(grid[j]))
        else:
            dg_opt = 0.0
    else:
        dg_opt = float(res.x) if res.fun <= vals[i] else float(grid[i])
    best = _peel_then_yank(gamma, hinf0, _check_delta(dg_opt, gamma), w_yank, ph)
    loss = _contact_loss(gamma, hinf0, ph)
    return OptimalDetachment(
        gamma, hinf0, float(dg_opt), best, loss, plateau, tuple((float(x), float(v)) for x, v in zip(grid, vals))
    )
