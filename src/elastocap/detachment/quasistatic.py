"""Quasi-static work of separation along a path in the (Gamma, H_inf) plane.

The work of separation ``eq:Wadh`` of a quasi-static detachment is the energy
put into the system: the sum of the changes of the equilibrium energy ``U`` of
``eq:QSEnergy`` over each *continuous* piece of the path.  Where the followed
stable state ceases to exist (a saddle-node fold is passed) the sheet snaps
to another stable state at the same ``(Gamma, H_inf)`` (below: which one); the energy
``U_before - U_after`` released in the snap is dissipated and cannot be
regained, so it is reported separately and is *not* part of the work.  Since
``U`` is a state function, ``W_sep = U_final - U_initial + (energy lost in snaps)``.

Which energy, in which units
----------------------------
``U`` (the ``energy`` of :class:`elastocap.statics.Equilibrium`) is the
dimensional energy ``pi T int r h_r^2 dr - 2 pi gamma cos(theta) r_m^2`` (membrane
stretching work against the tension plus surface energy; with adhesion ``- pi w c^2``, for a
sheet ``+ pi B int r (lap h)^2 dr``) divided by ``gamma cos(theta) L^2``.  That unit does not involve the tension ``T``, so it is
the same at every point of a path along which ``Gamma = gamma L^6 cos(theta) /
(T V^2)`` changes because ``T`` changes (peeling by raising the tension).  The
combination ``Gamma U`` of ``eq:QSEnergy`` is the same energy in units of
``T V^2 / L^4``, which change along such a path; differences of ``Gamma U`` at
different ``Gamma`` are not energy differences.  Hence all work here is
``Delta U``, in units of ``gamma cos(theta) L^2`` (forces in units of
``gamma L^4 cos(theta) / V`` times clamp displacements in units of ``V / L^2``,
consistent with ``dU/dH_inf = F``).  At fixed ``H_inf`` the envelope theorem
gives ``dU/dGamma = -(pi / Gamma^2) int_0^1 R H'^2 dR < 0``: raising the tension
costs energy.  With this choice the paper's case ``Gamma = 100, H_inf = 5``
saves 4.98 % by peeling to the contact-loss point (the paper: "typically in the
region of 5--10 %"); accounting in ``Gamma U`` would give 9.96 %.

The pull to infinity
--------------------
On the non-contacting branch ``H_M = (1 + sqrt(1 + pi^2 Gamma R_M^6)) / (2 pi R_M^2)
= 1/(pi R_M^2) + O(Gamma R_M^4)`` and ``H_inf = H_M + O(Gamma R_M^4 log R_M)`` as
``R_M -> 0``, so ``U = pi Gamma R_M^4 (1 - 4 log R_M) / (4 H_M^2) - 2 pi R_M^2
= -2 pi R_M^2 + O(Gamma R_M^8 log R_M) = -2 / H_inf + O(Gamma log H_inf / H_inf^4)``.
Thus ``U -> 0`` (the rigid tail ``int_H^inf 2/H'^2 dH' = 2/H``), and a segment
ending at ``H_inf = inf`` ends at ``U = 0`` exactly, with no truncation.

Following a state
-----------------
The physics is one :class:`elastocap.physics.Physics`: the paper's membrane, with adhesion
``W`` (the energy gains ``-pi W C^2``), or a sheet with bending stiffness ``beta`` (its
bending energy enters through ``U = F H_inf / 2 - 1/H_M - 2 pi R_M^2 - pi W C^2``,
:mod:`elastocap.statics.bending.branches`); ``dU/dH_inf = F`` holds on every branch (virtual
work) and ``U -> 0`` as ``H_inf -> inf`` on the small-drop branch of each.  The followed
stable state lives on a *run* of the equilibrium curve at fixed ``Gamma``
(:func:`elastocap.statics.solve.curve`; :mod:`.runs`): consecutive stable pieces joined
without a fold.  On a fixed-``Gamma`` segment it moves along its run until the run ends --
at a fold, smooth or the corner of the contact onset (with adhesion, or with bending where
the upper fold has moved to the onset, ``docs/bending.md``), or at flooding.  On a
fixed-``H_inf`` segment the runs themselves change with ``Gamma``; the state is followed by
its place among the equilibria at ``H_inf`` in curve order, which changes only where a fold
or a flooding end crosses ``H_inf`` (:mod:`.peeling`: a fixed ``Gamma`` grid, bisection of
each change to 1e-13, states matched across it by ``(R_M, C)``).  Such a segment changes the
tension: ``W = w / (gamma cos theta)`` does not involve ``T`` but ``beta = B / (T L^2)`` does,
and ``beta / Gamma`` is the sheet's, so a sheet's ``beta`` scales with ``Gamma`` along it
(:func:`tension_physics`).  The envelope theorem then still gives ``dU/dGamma = -(pi /
Gamma^2) int R H'^2 dR`` (the bending energy ``(pi beta / Gamma) int R (lap H)^2 dR`` has no
explicit ``Gamma``), which the tests check along adhesive and sheet peels.

Where a run ends at a fold the followed state has met its unstable partner, the next state
along the curve; past the fold both are gone.  At fixed ``(Gamma, H_inf)`` the lubrication
dynamics are a gradient flow of ``U`` (the viscous flow dissipates it): the state leaves the
fold along its one slow direction, towards the partner, and runs down the far branch of the
partner's unstable manifold.  We take that branch to join the neighbouring minimum along the
curve beyond the partner, as in a one-dimensional landscape where minima and saddles alternate
(an assumption where the states between carry several unstable modes).  The snap therefore
lands on the **first stable state beyond the partner along the curve** at the same
``(Gamma, H_inf)`` (the drop floods if there is none).  Without adhesion this is the only other stable state
(small drop <-> large contact).  With adhesion up to five equilibria coexist, two stable, e.g.
``Gamma = 100, W = 0.01, H_inf = 8.25``: between the contact's upper fold and the small drop
lie only unstable states (one and two unstable modes), and the snap lands on the small drop,
where the dynamic yank arrives too (tests).  Three stable states can coexist with adhesion below ``Gamma = 8 e^3 / pi^2`` (and with
bending, e.g. ``beta = 1e-2`` at ``Gamma ~ 450``): at ``Gamma = 10, W = 0.01,
2.7030 < H_inf < 2.7089`` the small drop, a large drop about to touch and the large contact; raising the clamp, the contact is lost at its upper fold and the
sheet lands on the large drop next to it, which a further pull takes over its own upper fold
to the small drop.  The energy ``U_before - U_after`` of every snap is positive (tests).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from functools import lru_cache

from ..params import check_gamma, check_hinf, check_positive
from ..physics import BENDING_RANGE, PAPER, Physics
from ..statics.solve import statics_physics
from . import peeling
from .runs import FLOOD, FOLD, INF, end_state, run_of, runs_at, state_on_run, states_at

__all__ = [
    "Segment",
    "hinf_to",
    "gamma_to",
    "Piece",
    "Snap",
    "PathWork",
    "follow_path",
    "limit_energy",
    "SMALL",
    "LARGE",
]

#: relative step back from a flooding point, where the last piece of work is recorded
FLOOD_BACKOFF = 1e-9

SMALL = "small"
LARGE = "large"
STATUS_DETACHED = "detached"
STATUS_ATTACHED = "attached"
STATUS_FLOODED = "flooded"


def limit_energy(gamma) -> float:
    """``lim_{H_inf -> inf} U`` at fixed ``gamma`` along the non-contacting branch: exactly 0.

    See the module docstring: ``U = -2/H_inf + O(Gamma log H_inf / H_inf^4)``.
    """
    check_positive("gamma", gamma)
    return 0.0


@dataclass(frozen=True)
class Segment:
    """One leg of a path: move ``variable`` ("hinf" or "gamma") to ``target``, the other fixed.

    ``target`` may be ``math.inf`` for ``variable == "hinf"`` (complete separation).
    """

    variable: str
    target: float

    def __post_init__(self):
        if self.variable not in ("hinf", "gamma"):
            raise ValueError(f"`variable` must be 'hinf' or 'gamma', got {self.variable!r}.")
        t = self.target
        if self.variable == "hinf" and isinstance(t, (int, float)) and t == math.inf:
            return
        object.__setattr__(self, "target", check_positive(self.variable, t))


def hinf_to(value) -> Segment:
    """Segment changing ``H_inf`` to ``value`` (``math.inf``: pull off) at fixed ``Gamma``."""
    return Segment("hinf", value)


def gamma_to(value) -> Segment:
    """Segment changing ``Gamma`` to ``value`` at fixed ``H_inf``."""
    return Segment("gamma", value)


@dataclass(frozen=True)
class Piece:
    """A continuous piece of a followed path: ``work = u_end - u_start`` (``eq:QSEnergy``)."""

    segment: int
    variable: str
    gamma_start: float
    hinf_start: float
    gamma_end: float
    hinf_end: float
    u_start: float
    u_end: float
    contact_start: bool
    contact_end: bool

    @property
    def work(self) -> float:
        return self.u_end - self.u_start


@dataclass(frozen=True)
class Snap:
    """A jump at a fold: ``loss = u_before - u_after`` is dissipated.

    ``fold`` is "lower" or "upper" (:mod:`elastocap.statics.structure`); ``corner`` is True at
    the corner fold of the contact onset.  ``state_before`` / ``state_after`` are the
    equilibria on either side (not part of :meth:`PathWork.as_dict`).
    """

    segment: int
    gamma: float
    hinf: float
    fold: str
    u_before: float
    u_after: float
    contact_before: bool
    contact_after: bool
    r_m_before: float
    r_m_after: float
    pieces_before: int = 0  # number of path pieces that precede the snap
    corner: bool = False
    state_before: object = field(default=None, compare=False, repr=False)
    state_after: object = field(default=None, compare=False, repr=False)

    @property
    def loss(self) -> float:
        return self.u_before - self.u_after

    def as_dict(self) -> dict:
        out = {
            f: getattr(self, f)
            for f in (
                "segment",
                "gamma",
                "hinf",
                "fold",
                "u_before",
                "u_after",
                "contact_before",
                "contact_after",
                "r_m_before",
                "r_m_after",
                "pieces_before",
                "corner",
            )
        }
        out["loss"] = self.loss
        return out


@dataclass(frozen=True)
class PathWork:
    """Quasi-static work of separation ``eq:Wadh`` along a path.

    Attributes
    ----------
    work : float
        Energy input: sum of ``Delta U`` over the continuous pieces
        (``before_snap + after_snap``), in units of ``gamma cos(theta) L^2``.
    before_snap, snap_loss, after_snap : float
        Work before the first snap, energy lost in all snaps, work after it.
    status : str
        "detached" (path ends at ``H_inf = inf``), "attached" (ends at finite
        ``H_inf``; ``work`` is the work so far) or "flooded" (the followed state
        flooded the gap, ``R_M -> 1``; partial results kept).
    physics : Physics
        The statics physics at the start ``gamma0`` (:attr:`elastocap.physics.Physics.statics`);
        a sheet's ``beta`` scales with ``Gamma`` along the path (:func:`tension_physics`).
    """

    gamma0: float
    hinf0: float
    segments: tuple[Segment, ...]
    pieces: tuple[Piece, ...]
    snaps: tuple[Snap, ...]
    u_initial: float
    u_final: float
    status: str
    message: str = ""
    vertices: tuple[tuple[float, float], ...] = field(default=(), compare=False)
    physics: Physics = PAPER

    @property
    def work(self) -> float:
        return float(sum(p.work for p in self.pieces))

    @property
    def snap_loss(self) -> float:
        return float(sum(s.loss for s in self.snaps))

    @property
    def before_snap(self) -> float:
        if not self.snaps:
            return self.work
        return float(sum(p.work for p in self.pieces[: self.snaps[0].pieces_before]))

    @property
    def after_snap(self) -> float:
        return self.work - self.before_snap

    @property
    def parts(self) -> dict:
        return {"before_snap": self.before_snap, "lost_in_snap": self.snap_loss, "after_snap": self.after_snap}

    def as_dict(self) -> dict:
        return {
            "gamma0": self.gamma0,
            "hinf0": self.hinf0,
            "work": self.work,
            "parts": self.parts,
            "status": self.status,
            "message": self.message,
            "u_initial": self.u_initial,
            "u_final": self.u_final,
            "physics": self.physics.as_dict(),
            "segments": [asdict(s) for s in self.segments],
            "pieces": [{**asdict(p), "work": p.work} for p in self.pieces],
            "snaps": [s.as_dict() for s in self.snaps],
            "vertices": [list(v) for v in self.vertices],
        }


# ---------------------------------------------------------------------------
# states
# ---------------------------------------------------------------------------
def start_state(gamma, hinf, start="contact", physics: Physics = PAPER):
    """The stable equilibrium ``start`` names at ``(gamma, hinf)``: "contact" (the last stable state
    along the curve, which must be in contact), "small" (the first) or "large" (the last).

    Raises ``ValueError`` naming ``hinf`` when the requested state does not exist.
    """
    stable = [e for e in states_at(gamma, hinf, physics) if e.stable]
    if not stable:
        raise ValueError(
            f"`hinf` = {hinf:g} floods the gap at gamma = {gamma:g}{_where(physics)}: no equilibrium to start from."
        )
    if start == "contact":
        if not stable[-1].contact:
            raise ValueError(
                f"`hinf` = {hinf:g} at gamma = {gamma:g}{_where(physics)} has no stable contacting equilibrium: "
                f"the start must be in contact (decrease hinf or increase gamma)."
            )
        return stable[-1]
    if start == SMALL:
        return stable[0]
    if start == LARGE:
        return stable[-1]
    raise ValueError(f"`start` must be 'contact', 'small' or 'large', got {start!r}.")


def tension_physics(physics: Physics, gamma0: float, gamma: float) -> Physics:
    """The statics physics at ``gamma`` of a path that started at ``gamma0`` with ``physics``.

    ``Gamma`` changes at fixed ``H_inf`` by changing the tension ``T``; the adhesion
    ``W = w / (gamma cos theta)`` does not involve ``T``, but the bending stiffness
    ``beta = B / (T L^2)`` does: ``beta / Gamma = B V^2 / (gamma cos(theta) L^8)`` is the
    sheet's, so ``beta = beta_0 Gamma / Gamma_0`` along the path.  No checks (the public
    entries keep ``beta`` within its range).
    """
    if physics.membrane or gamma == gamma0:
        return physics
    return _scaled(physics, physics.bending * gamma / gamma0)


@lru_cache(maxsize=4096)
def _scaled(physics: Physics, beta: float) -> Physics:
    return physics.replace(bending=beta)


def check_tension_range(physics: Physics, gamma0: float, gamma: float, name: str = "segments") -> None:
    """``ValueError`` naming ``name`` when ``beta_0 Gamma / Gamma_0`` leaves the range of ``bending``."""
    if physics.membrane:
        return
    lo, hi = BENDING_RANGE
    beta = physics.bending * gamma / gamma0
    if not lo <= beta <= hi:
        raise ValueError(
            f"`{name}`: Gamma = {gamma:g} takes the sheet's bending stiffness, which scales "
            f"with Gamma as the tension changes (beta = {physics.bending:g} Gamma / {gamma0:g}), "
            f"to {beta:.3g}, outside [{lo:g}, {hi:g}]."
        )


def _where(physics: Physics) -> str:
    return (f", adhesion = {physics.adhesion:g}" if physics.adhesion else "") + (
        f", bending = {physics.bending:g}" if physics.bending else ""
    )


def snap_target(gamma: float, hinf: float, physics: Physics, run, forward: bool):
    """The stable state a snap from the end of ``run`` lands on: the first beyond the partner.

    ``forward``: the run ended at its curve-later end (module docstring).  None when no stable
    state lies beyond at ``hinf`` (the drop floods).
    """
    runs = runs_at(gamma, physics)
    beyond = runs[run.index + 1 :] if forward else runs[: run.index][::-1]
    for other in beyond:
        eq = state_on_run(gamma, hinf, physics, other)
        if eq is not None:
            return eq
    return None


# ---------------------------------------------------------------------------
# the follower
# ---------------------------------------------------------------------------
class _Follower:
    def __init__(self, gamma, hinf, eq, physics):
        self.g, self.h, self.eq = gamma, hinf, eq
        self.base, self.gamma0 = physics, gamma
        self.u, self.contact = eq.energy, eq.contact
        self.pieces, self.snaps, self.vertices = [], [], [(gamma, hinf)]
        self.status, self.message = STATUS_ATTACHED, ""

    def piece_to(self, k, var, g, h, u, contact):
        self.pieces.append(Piece(k, var, self.g, self.h, g, h, self.u, u, self.contact, contact))
        self.g, self.h, self.u, self.contact = g, h, u, contact
        self.vertices.append((g, h))

    def snap_to(self, k, before, after, kind, corner):
        """Record the jump from ``before`` (where the path now is) to the stable state ``after``."""
        self.snaps.append(
            Snap(
                k,
                self.g,
                self.h,
                kind,
                before.energy,
                after.energy,
                before.contact,
                after.contact,
                before.r_m,
                after.r_m,
                len(self.pieces),
                corner,
                before,
                after,
            )
        )
        self.eq, self.u, self.contact = after, after.energy, after.contact

    def physics(self, g: float) -> Physics:
        """The statics physics at ``g`` (:func:`tension_physics`)."""
        return tension_physics(self.base, self.gamma0, g)

    def stop_flooded(self, k, g, h, why="the followed state floods the gap (R_M -> 1)"):
        self.status = STATUS_FLOODED
        self.message = f"segment {k}: {why} at Gamma = {g:.6g}, H_inf = {h:.6g}; work kept up to there"

    # -- fixed Gamma ----------------------------------------------------------
    def hinf_segment(self, k, target):
        if target == self.h:
            return True
        up = target > self.h
        g = self.g
        ph = self.physics(g)
        while True:
            run = run_of(g, ph, self.eq)
            if run is None:  # pragma: no cover - the statics lost a stable state
                raise RuntimeError(
                    f"the followed state at Gamma = {g:g}, H_inf = {self.h:g} lies on no stable "
                    "piece of the equilibrium curve."
                )
            if math.isinf(target) and run.top.kind == INF:
                self.piece_to(k, "hinf", g, target, limit_energy(g), False)
                self.status = STATUS_DETACHED
                return True
            if not math.isinf(target) and run.reaches(target):
                self.eq = state_on_run(g, target, ph, run)
                self.piece_to(k, "hinf", g, target, self.eq.energy, self.eq.contact)
                return True
            end = run.top if up else run.bottom
            if end.kind != FOLD:  # flooding (or the end of the curve): keep the work up to just before it
                self._flood_at(k, g, end.hinf, run, up, ph)
                return False
            before = end_state(g, ph, end)
            self.piece_to(k, "hinf", g, end.hinf, before.energy, before.contact)
            after = snap_target(g, end.hinf, ph, run, end is run.last)
            if after is None:
                self.stop_flooded(k, g, end.hinf, "no stable state beyond the fold (the drop floods)")
                return False
            self.snap_to(k, before, after, "upper" if up else "lower", end.corner)

    def _flood_at(self, k, g, h, run, up, ph):
        h_b = h * (1.0 - FLOOD_BACKOFF if up else 1.0 + FLOOD_BACKOFF)
        eq = state_on_run(g, h_b, ph, run)
        if eq is not None:
            self.eq = eq
            self.piece_to(k, "hinf", g, h_b, eq.energy, eq.contact)
        why = (
            "the followed state floods the gap (R_M -> 1)"
            if run.top.kind == FLOOD or run.bottom.kind == FLOOD
            else "the followed state reaches the end of the equilibrium curve"
        )
        self.stop_flooded(k, g, h, why)

    # -- fixed H_inf ----------------------------------------------------------
    def gamma_segment(self, k, target):
        g0, h, ph = self.g, self.h, self.physics
        if target == g0:
            return True
        if math.isinf(h):
            self.piece_to(k, "gamma", target, h, limit_energy(target), False)
            return True
        s0, s1 = states_at(g0, h, ph(g0)), states_at(target, h, ph(target))
        idx = peeling.nearest(s0, self.eq)
        for g_before, s_before, _, s_after in peeling.brackets(g0, s0, target, s1, h, ph):
            idx = self._cross(k, g_before, s_before, s_after, idx)
            if idx is None:
                return False
        self.eq = s1[idx]
        self.piece_to(k, "gamma", target, h, self.eq.energy, self.eq.contact)
        return True

    def _cross(self, k, g_lo, s_lo, s_hi, idx):
        """Carry the followed state (``s_lo[idx]``) across one bracket; its new index, or None (flooded)."""
        c = peeling.cross(s_lo, s_hi, idx)
        if c.kind == "continues":
            if not s_hi[c.index].stable:  # pragma: no cover - a stability change without a fold
                raise RuntimeError(
                    f"the statics label the followed state unstable at Gamma = {g_lo:.15g}, "
                    f"H_inf = {self.h:g} without a fold."
                )
            return c.index
        before, ph = s_lo[idx], self.physics(g_lo)
        if c.kind == "flood" or c.index is None:
            self.piece_to(k, "gamma", g_lo, self.h, before.energy, before.contact)
            self.stop_flooded(
                k,
                g_lo,
                self.h,
                "the followed state floods the gap (R_M -> 1)"
                if c.kind == "flood"
                else "no stable state beyond the fold (the drop floods)",
            )
            return None
        run = run_of(g_lo, ph, before)
        end = None if run is None else (run.last if c.forward else run.first)
        if end is not None and end.kind == FOLD:
            # the fold state itself: its H_inf is the state's to the bracket's 1e-13 in Gamma
            before = end_state(g_lo, ph, end)
        self.piece_to(k, "gamma", g_lo, self.h, before.energy, before.contact)
        rising = run.rising if run is not None else not c.forward
        kind = "upper" if c.forward == rising else "lower"
        self.snap_to(k, before, s_hi[c.index], kind, bool(end is not None and end.corner))
        return c.index


def follow_path(gamma, hinf, segments, *, start="contact", physics=None, adhesion=None, bending=None) -> PathWork:
    """Follow a stable equilibrium quasi-statically along ``segments`` and account the work.

    Parameters
    ----------
    gamma, hinf : float
        Starting point ``(Gamma_0, H_inf^0)``.
    segments : sequence of Segment
        Legs of the path (:func:`hinf_to`, :func:`gamma_to`), traversed in order.
    start : {"contact", "small", "large"}
        Which stable equilibrium to start from ("contact": the last stable state along the
        curve, which must be in contact, ``ValueError`` if it is not; "small"/"large": the
        first/last stable state along the curve).
    physics : Physics, optional
        The sheet and contact physics at the start (:class:`elastocap.physics.Physics`; its film
        does not enter the statics).  Default: the paper's membrane.  A ``gamma`` segment changes
        the tension, so a sheet's ``beta`` scales with ``Gamma`` along it (:func:`tension_physics`).
    adhesion, bending : float, optional
        Shorthands for ``physics.adhesion`` (``W >= 0``) and ``physics.bending`` (``beta``).

    Returns
    -------
    PathWork
        Work of separation ``eq:Wadh`` as the sum of ``Delta U`` (``eq:QSEnergy``)
        over continuous pieces, the snaps with their energy loss, and the status.
    """
    ph = statics_physics(physics, adhesion=adhesion, bending=bending)
    gamma = check_gamma(gamma)
    hinf = check_hinf(hinf)
    segs = tuple(segments)
    if not segs or not all(isinstance(s, Segment) for s in segs):
        raise ValueError("`segments` must be a non-empty sequence of Segment (use hinf_to / gamma_to).")
    for s in segs[:-1]:
        if s.variable == "hinf" and math.isinf(s.target):
            raise ValueError("`segments`: only the last segment may pull to hinf = inf.")
    for s in segs:
        if s.variable == "gamma":
            check_tension_range(ph, gamma, check_gamma(s.target))
    return trace_path(gamma, hinf, segs, start, ph)


def trace_path(gamma: float, hinf: float, segs: tuple, start: str = "contact", physics: Physics = PAPER) -> PathWork:
    """:func:`follow_path` for validated arguments and statics physics (no checks: the package's own callers)."""
    eq = start_state(gamma, hinf, start, physics)
    fol = _Follower(gamma, hinf, eq, physics)
    for k, seg in enumerate(segs):
        ok = fol.hinf_segment(k, seg.target) if seg.variable == "hinf" else fol.gamma_segment(k, seg.target)
        if not ok:
            break
    return PathWork(
        gamma,
        hinf,
        segs,
        tuple(fol.pieces),
        tuple(fol.snaps),
        eq.energy,
        fol.u,
        fol.status,
        fol.message,
        tuple(fol.vertices),
        physics,
    )
