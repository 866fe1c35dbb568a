"""The equilibrium curve of the sheet with bending at fixed ``(Gamma, beta, W, edge)``: pieces, folds, stability.

As for the membrane (:mod:`elastocap.statics.structure`), the non-contacting branch (parameter
``R_M``, :mod:`.branches`) and the contacting branch (parameter ``theta``, ``log(C/l) = theta -
1/theta``) join at the contact onset (``H(0) = 0``, ``theta -> 0``) into one curve on which
``H_inf`` is explicit (non-contacting) or one bracketed scalar root away (contacting).  The curve
is cut at its extrema in ``H_inf`` (the saddle-node folds) and where it floods (``R_M = 1``) into
monotone pieces, each holding at most one equilibrium at any ``H_inf``.

Folds
-----
``H_inf`` is sampled along each branch (:data:`NC_SAMPLES`, :data:`CONTACT_SAMPLES`, clustered
at the ends and, on the contacting branch, uniform in ``theta`` below ``C = l`` and in ``C``
above); every sampled local extremum is refined by Brent's bounded minimisation of ``-+H_inf``
to :data:`FOLD_XTOL` in the parameter, which puts ``H_inf`` at the fold at its extreme value to
round-off (it is stationary there).  The onset junction is a *corner* fold when ``H_inf``
reverses there: the non-contacting branch arrives with a finite ``dH_inf/dR_M`` and the
contacting branch leaves linearly in ``theta``.

Stability (Maddocks)
--------------------
Equilibria are critical points of ``U`` at fixed volume and clamp height, and ``dU/dH_inf = F``
along the curve, so the number of unstable modes changes by one at each fold and nowhere else;
it is zero at the small-drop end.  Its change at a fold follows from the energy: near the fold
the state of lower energy is the more stable, and ``U_after - U_before = -int (F_after -
F_before) dH_inf`` from the fold -- at an upper fold the stretch of larger force is the more
stable, at a lower fold that of smaller force.  The forces of the two stretches are compared at
a common ``H_inf`` next to the fold (:data:`MODE_PROBE` of the shorter stretch).  The tests check
the labels against the Morse index of an independent reduced energy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .._roots import brent, brent_carry, fminbound
from ..compiled import compiled_active, note_python_call
from . import branches as bb
from . import solution as so

BRANCH_NONCONTACT = "non-contact"
BRANCH_CONTACT = "contact"
LOWER, UPPER = "lower", "upper"

#: samples of the non-contacting branch (R_M from NC_SAMPLE_MIN of its end)
NC_SAMPLES = 48
NC_SAMPLE_MIN = 0.02
#: samples of the contacting branch: in theta below C = l, in C above
CONTACT_SAMPLES_LOG = 8
CONTACT_SAMPLES = 36
JUNCTION_SAMPLES = 8
#: folds are located to this tolerance in the curve parameter
FOLD_XTOL = 1e-11
#: sampled H_inf differences below this (relative) are round-off, not extrema (a flat top sampled
#: finely would otherwise show spurious fold pairs)
ROUNDOFF = 1e-13
#: force comparison at a fold: probe this fraction of the shorter stretch's H_inf span
MODE_PROBE = 1e-3
#: relative parameter step of the force differences at a fold
FD_STEP = 1e-6


@dataclass(frozen=True)
class Piece:
    """A monotone physical piece of the curve: parameters ``p_lo < p_hi``, ``H_inf`` there, stability.

    ``modes`` is the number of unstable modes (fold parity); ``p_lo_open``/``p_hi_open`` mark
    flooded ends (``R_M = 1``, excluded); ``h_lo = inf`` at the small-drop end.
    """

    branch: str
    p_lo: float
    p_hi: float
    h_lo: float
    h_hi: float
    modes: int
    p_lo_open: bool = False
    p_hi_open: bool = False
    samples: tuple = ()  # interior (p, H_inf) samples of the curve, to narrow root brackets
    widths: tuple = ()  # contacting pieces: the annulus widths at p_lo, the samples and p_hi

    @property
    def stable(self) -> bool:
        return self.modes == 0


@dataclass(frozen=True)
class Fold:
    """A saddle-node fold (local extremum of ``H_inf`` along the curve); ``corner`` at the onset junction."""

    gamma: float
    hinf: float
    r_m: float
    h_m: float
    c: float
    branch: str
    parameter: float
    kind: str
    corner: bool = False


@dataclass(frozen=True)
class Structure:
    """Pieces, folds, onset and flooding of the curve at fixed ``(gamma, beta, adhesion, edge, nu)``."""

    gamma: float
    beta: float
    adhesion: float
    edge: str
    nu: float
    pieces: tuple
    folds: tuple
    onset_radius: float | None
    onset_hinf: float | None
    flood_hinf: float


class Model:
    """The fixed parameters of one curve and its branch functions (no validation).

    The annulus width of a contacting state is solved from a guess, the last width found (or one
    given by :meth:`seed`: a neighbouring state's), so an operation that seeds its first guess
    from the structure is a function of its inputs alone, bit for bit (the compiled twin,
    :mod:`.kernels`, repeats it step for step).
    """

    def __init__(self, gamma, beta, adhesion, edge, nu):
        self.gamma, self.beta, self.adhesion, self.edge, self.nu = gamma, beta, adhesion, edge, nu
        self.ell = so.layer_length(beta)
        self.kappa = bb.contact_curvature(gamma, beta, adhesion)
        self._last = None  # the last width found: the guess of the next solve (neighbouring theta)

    def width(self, theta):
        """Annulus width at ``theta`` (None where the drop floods)."""
        w = bb.contact_width(theta, self.gamma, self.ell, self.kappa, self.edge, self.nu, guess=self._last)
        if w is not None:
            self._last = w
        return w

    def seed(self, w):
        """Make the width ``w`` (of a neighbouring state; NaN or None: none) the guess of the next solve."""
        if w is not None and w == w:
            self._last = w

    def hinf_width(self, branch, p):
        """``(H_inf, w)`` at curve parameter ``p`` (``(NaN, None)`` on a flooded contacting stretch,
        ``w`` NaN without contact)."""
        if branch == BRANCH_NONCONTACT:
            return bb.noncontact_state(p, self.gamma, self.ell, self.edge, self.nu)[1], math.nan
        w = self.width(p)
        if w is None:
            return math.nan, None
        return bb.contact_state(p, w, self.gamma, self.ell, self.kappa, self.edge, self.nu)[3], w

    def hinf(self, branch, p):
        """``H_inf`` at curve parameter ``p`` (NaN on a flooded contacting stretch)."""
        return self.hinf_width(branch, p)[0]

    def state_at(self, branch, p, w):
        """``(H_inf, F)`` at curve parameter ``p`` with annulus width ``w`` (unused without contact)."""
        if branch == BRANCH_NONCONTACT:
            h_m, hinf = bb.noncontact_state(p, self.gamma, self.ell, self.edge, self.nu)[:2]
            return hinf, 2.0 * math.pi * p * p / h_m
        r_m, _, _, hinf, q, coef = bb.contact_state(p, w, self.gamma, self.ell, self.kappa, self.edge, self.nu)
        return hinf, bb.clamp_force(self.gamma, q, r_m, coef[1])

    def force(self, branch, p):
        """The clamp force at curve parameter ``p`` (its width solved from the current guess)."""
        w = math.nan if branch == BRANCH_NONCONTACT else self.width(p)
        return self.state_at(branch, p, w)[1]

    def flood_residual(self, theta):
        return bb.flood_residual(theta, self.gamma, self.ell, self.kappa, self.edge, self.nu)


def contact_grid(ell: float) -> np.ndarray:
    """Samples of ``theta`` from the onset junction to ``C -> 1``.

    Geometric next to the junction (:data:`JUNCTION_SAMPLES` from ``1e-8``): there ``H_inf = H_on +
    K theta + K2 theta^2 + ...``, and where ``K`` changes sign (the upper fold reaching the onset
    corner as ``beta`` grows) a dip of width ``~ -K / K2`` appears, found as long as one sample lies
    inside it; a dip narrower than 1e-8 is shallower than ``1e-8 |K|``.
    """
    theta_full = bb.theta_of(math.log((1.0 - 1e-9) / ell))
    near = np.geomspace(1e-8, 0.5 / CONTACT_SAMPLES_LOG, JUNCTION_SAMPLES)
    if theta_full <= 1.0:
        x = 0.5 - 0.5 * np.cos(np.pi * np.linspace(0.0, 1.0, CONTACT_SAMPLES_LOG + CONTACT_SAMPLES))
        rest = (theta_full * x)[1:]
        return np.concatenate([[bb.THETA_JUNCTION], near[near < rest[0]], rest])
    low = np.linspace(0.0, 1.0, CONTACT_SAMPLES_LOG + 1)[1:-1]
    x = 0.5 - 0.5 * np.cos(np.pi * np.linspace(0.0, 1.0, CONTACT_SAMPLES))
    c = ell + (1.0 - 1e-9 - ell) * x
    high = np.array([bb.theta_of(math.log(v / ell)) for v in c])
    return np.concatenate([[bb.THETA_JUNCTION], near, low, high])


def nc_fractions() -> np.ndarray:
    """``R_M / R_end`` of the samples of the non-contacting branch (clustered at both ends)."""
    x = 0.5 - 0.5 * np.cos(np.pi * np.linspace(0.0, 1.0, NC_SAMPLES))
    return NC_SAMPLE_MIN + (1.0 - NC_SAMPLE_MIN) * x


def _runs(model, r_on):
    """Physical sample runs ``[(branch, params, hinfs, widths, open_lo, open_hi)]`` along the curve
    (``widths``: the annulus widths of contacting samples, NaN without contact)."""
    r_end = r_on if r_on is not None else 1.0
    r = r_end * nc_fractions()
    if r_on is None:
        r = r[:-1]  # R_M = 1 floods
    ps = [float(v) for v in r]
    runs = [
        (
            BRANCH_NONCONTACT,
            ps,
            [model.hinf(BRANCH_NONCONTACT, v) for v in ps],
            [math.nan] * len(ps),
            False,
            r_on is None,
        )
    ]
    grid = [float(v) for v in contact_grid(model.ell)]
    samples = [model.hinf_width(BRANCH_CONTACT, t) for t in grid]
    ok = [w is not None for _, w in samples]
    k = 0
    while k < len(grid):
        if not ok[k]:
            k += 1
            continue
        j = k
        while j + 1 < len(grid) and ok[j + 1]:
            j += 1
        ps, hs, ws = grid[k : j + 1], [h for h, _ in samples[k : j + 1]], [w for _, w in samples[k : j + 1]]
        open_lo, open_hi = k > 0, j < len(grid) - 1
        if open_lo:  # the flooding crossing between the samples k-1 and k
            t = _flood_crossing(model, grid[k - 1], grid[k], ws[0])
            if t is not None:
                ps.insert(0, t[0])
                hs.insert(0, model.state_at(BRANCH_CONTACT, *t)[0])
                ws.insert(0, t[1])
        if open_hi:
            t = _flood_crossing(model, grid[j + 1], grid[j], ws[-1])
            if t is not None:
                ps.append(t[0])
                hs.append(model.state_at(BRANCH_CONTACT, *t)[0])
                ws.append(t[1])
        runs.append((BRANCH_CONTACT, ps, hs, ws, open_lo, open_hi))
        k = j + 1
    return runs


def _flood_crossing(model, outside, inside, w_inside):
    """``(theta, w)`` between a flooded sample and a physical one (of width ``w_inside``) where
    ``R_M = 1``, or None if the sample is unphysical for another reason (the annulus below the
    width floor)."""
    f_out, f_in = model.flood_residual(outside), model.flood_residual(inside)
    if not (f_out > 0.0 > f_in):
        return None
    t = brent(model.flood_residual, min(outside, inside), max(outside, inside), xtol=1e-15, rtol=8.9e-16)
    return _inside(model, t, inside, w_inside)


def ulp(x: float) -> float:
    """The spacing of doubles at ``x > 0`` (``numpy.spacing`` for normal numbers)."""
    return math.ldexp(1.0, math.frexp(x)[1] - 53)


def _inside(model, t, towards, w_towards):
    """The flooding parameter ``t`` nudged towards ``towards`` until the state exists (``R_M < 1``):
    ``(theta, w)``."""
    step = 4.0 * ulp(t) * (1.0 if towards > t else -1.0)
    model.seed(w_towards)
    for _ in range(60):
        w = model.width(t)
        if w is not None:
            return t, w
        t += step
        step *= 2.0
    return towards, w_towards


def _refine_fold(model, branch, a, b, sign, guess):
    """Extremum of ``H_inf`` on ``[a, b]`` (``sign = +1`` a maximum), the width solves guessed from
    ``guess`` on: ``(p, H_inf, w)``, the state at ``p`` solved once more (its width from the last
    guess), so that the fold's ``H_inf`` and its state agree."""
    model.seed(guess)
    p, _ = fminbound(lambda x: -sign * model.hinf(branch, x), a, b, xatol=FOLD_XTOL * max(1.0, abs(b)))
    h, w = model.hinf_width(branch, p)
    return p, h, w


def _cuts(model, branch, ps, hs, ws):
    """The cut list of one run: ``[(p, h, w, kind)]``, the refined folds inserted."""
    cuts = [(ps[0], hs[0], ws[0], None)]
    for i in range(1, len(ps) - 1):
        d0, d1 = hs[i] - hs[i - 1], hs[i + 1] - hs[i]
        noise = ROUNDOFF * abs(hs[i])
        if d0 * d1 < 0.0 and abs(d0) > noise and abs(d1) > noise:
            sign = 1.0 if d0 > 0.0 else -1.0
            p, h, w = _refine_fold(model, branch, ps[i - 1], ps[i + 1], sign, ws[i])
            if cuts[-1][0] < p < ps[i + 1]:
                cuts.append((p, h, w, UPPER if sign > 0 else LOWER))
    cuts.append((ps[-1], hs[-1], ws[-1], None))
    return cuts


def _mode_change(model, before: Piece, after: Piece, kind: str, corner: bool) -> int:
    """``+1`` or ``-1`` unstable modes across the fold from ``before`` to ``after`` (module docstring).

    Upper fold: ``+1`` when the force on ``after`` is below that on ``before`` at a common height
    just under the fold (lower fold: above it, just over).  At a smooth fold this is the sign of
    ``dF/dp`` there (Maddocks); at the onset corner, and where that difference vanishes, the forces
    are compared at a probe height (:data:`MODE_PROBE` of the shorter stretch, inside both: the
    pieces are monotone in ``H_inf``).  The corner used to be judged by the slopes ``dF/dH_inf`` of
    the two stretches, which a smooth fold closer to the onset than the samples resolve (Gamma =
    28.19482, beta = 1e-4, where the contacting stretch's slope is ~1e6) turned the wrong way.
    """
    sign = 1.0 if kind == UPPER else -1.0
    if not corner:
        p = after.p_lo
        dp = FD_STEP * max(min(after.p_hi - after.p_lo, before.p_hi - before.p_lo), 1e-300)
        model.seed(_end_width(after, at_end=False))
        f_after = model.force(after.branch, p + dp)
        model.seed(_end_width(before, at_end=True))
        df = f_after - model.force(before.branch, p - dp)
        if df != 0.0:
            return 1 if sign * df < 0.0 else -1
    span = min(abs(before.h_hi - before.h_lo), abs(after.h_hi - after.h_lo))
    h_probe = after.h_lo - sign * MODE_PROBE * span
    f_before = model.state_at(before.branch, *solve_piece_state(model, before, h_probe, strict=False))[1]
    f_after = model.state_at(after.branch, *solve_piece_state(model, after, h_probe, strict=False))[1]
    return 1 if sign * (f_after - f_before) < 0.0 else -1


def _end_width(piece: Piece, at_end: bool) -> float:
    """The annulus width at one end of a piece (NaN without contact)."""
    if not piece.widths:
        return math.nan
    return piece.widths[-1] if at_end else piece.widths[0]


def solve_piece(model, piece: Piece, hinf: float, strict: bool = True):
    """The curve parameter on ``piece`` where ``H_inf = hinf``, or None (``strict``: ends excluded if open)."""
    found = solve_piece_state(model, piece, hinf, strict)
    return None if found is None else found[0]


def solve_piece_state(model, piece: Piece, hinf: float, strict: bool = True):
    """``(p, w)``: the curve parameter on ``piece`` where ``H_inf = hinf`` and the annulus width of
    that state (NaN without contact), or None (``strict``: ends excluded if open).

    The bracket is narrowed to the two samples of the piece that straddle ``hinf``; the width
    solves start from the width at the lower one.
    """
    lo, hi = min(piece.h_lo, piece.h_hi), max(piece.h_lo, piece.h_hi)
    if not lo <= hinf <= hi:
        return None
    if strict and ((piece.p_hi_open and hinf == piece.h_hi) or (piece.p_lo_open and hinf == piece.h_lo)):
        return None
    nodes = [(piece.p_lo, piece.h_lo), *piece.samples, (piece.p_hi, piece.h_hi)]
    k = next(i for i in range(len(nodes) - 1) if (nodes[i][1] - hinf) * (nodes[i + 1][1] - hinf) <= 0.0)
    (a, h_a), (b, h_b) = nodes[k], nodes[k + 1]
    w_a, w_b = (piece.widths[k], piece.widths[k + 1]) if piece.widths else (math.nan, math.nan)
    if math.isinf(h_a):  # small drops: H_inf ~ 1 / (pi R_M^2) -> infinity
        a = min(0.5 / math.sqrt(math.pi * hinf), 0.5 * b)
        while model.hinf(piece.branch, a) < hinf:
            a *= 0.5
        h_a = model.hinf(piece.branch, a)
    fa, fb = h_a - hinf, h_b - hinf
    if fa == 0.0:
        return a, w_a
    if fb == 0.0:
        return b, w_b
    if fa * fb > 0.0:
        return None
    xtol = 1e-15 * min(1.0, abs(a)) if a > 0.0 else 1e-300
    if piece.branch == BRANCH_CONTACT:
        model.seed(w_a)  # the inner solves start from the bracketing sample's annulus width

        def f(p):
            h, w = model.hinf_width(BRANCH_CONTACT, p)
            return h - hinf, w

        return brent_carry(f, a, b, fa, fb, w_a, w_b, xtol=xtol, rtol=8.9e-16)
    return brent(lambda p: model.hinf(piece.branch, p) - hinf, a, b, xtol=xtol, rtol=8.9e-16, fa=fa, fb=fb), math.nan


def _assemble(model, runs):
    """Pieces (with mode counts) and folds along the runs, in curve order."""
    pieces, folds = [], []
    modes = 0
    prev = None  # the last piece, when the curve continues from it without a flooded gap
    for branch, ps, hs, ws, open_lo, open_hi in runs:
        cuts = _cuts(model, branch, ps, hs, ws)
        h_first = math.inf if (branch == BRANCH_NONCONTACT) else cuts[0][1]
        for k in range(len(cuts) - 1):
            (p0, h0, w0, kind0), (p1, h1, w1, _) = cuts[k], cuts[k + 1]
            inner = [i for i, p in enumerate(ps) if p0 < p < p1]
            samples = tuple((ps[i], hs[i]) for i in inner)
            widths = (w0, *(ws[i] for i in inner), w1) if branch == BRANCH_CONTACT else ()
            piece = Piece(
                branch,
                p0,
                p1,
                h_first if k == 0 else h0,
                h1,
                modes,
                open_lo and k == 0,
                open_hi and k == len(cuts) - 2,
                samples,
                widths,
            )
            corner = k == 0 and prev is not None and branch == BRANCH_CONTACT and not open_lo
            if corner:
                d_prev = prev.h_hi - prev.h_lo
                d_here = h1 - h0
                kind0 = (UPPER if d_prev > 0.0 else LOWER) if d_prev * d_here < 0.0 else None
            if kind0 is not None and prev is not None:
                modes += _mode_change(model, prev, piece, kind0, corner)
                piece = Piece(branch, p0, p1, piece.h_lo, h1, modes, piece.p_lo_open, piece.p_hi_open, samples, widths)
                folds.append(_fold(model, branch, p0, w0, kind0, corner))
            pieces.append(piece)
            prev = piece
        if open_hi:
            prev = None
    return pieces, folds


def _fold(model, branch, p, w, kind, corner) -> Fold:
    if branch == BRANCH_NONCONTACT:
        h_m, hinf = bb.noncontact_state(p, model.gamma, model.ell, model.edge, model.nu)[:2]
        return Fold(model.gamma, hinf, p, h_m, 0.0, branch, p, kind, corner)
    r_m, h_m, c, hinf, _, _ = bb.contact_state(p, w, model.gamma, model.ell, model.kappa, model.edge, model.nu)
    return Fold(model.gamma, hinf, r_m, h_m, c, branch, p, kind, corner)


@lru_cache(maxsize=1024)
def structure(gamma: float, beta: float, adhesion: float = 0.0, edge: str = so.CLAMPED, nu: float = 0.5) -> Structure:
    """Pieces and folds of the equilibrium curve (cached; no validation: done at the public edges).

    Computed by the compiled twin (:mod:`.compiled`, the same structure bit for bit) when
    :func:`elastocap.statics.compiled.compiled_active` says so.
    """
    if compiled_active():
        from .compiled import structure_object

        st = structure_object(gamma, beta, adhesion, edge, nu)
        if st is not None:
            return st
    else:
        note_python_call("bending fresh")
    model = Model(gamma, beta, adhesion, edge, nu)
    r_on = bb.onset_radius(gamma, model.ell, edge, nu)
    h_on = None if r_on is None else model.hinf(BRANCH_NONCONTACT, r_on)
    runs = _runs(model, r_on)  # without an onset (r_on None) every contacting run would be an island
    pieces, folds = _assemble(model, runs)
    flood = pieces[-1].h_hi if pieces[-1].p_hi_open else math.nan
    return Structure(gamma, beta, adhesion, edge, nu, tuple(pieces), tuple(folds), r_on, h_on, flood)


@lru_cache(maxsize=1024)
def model_of(gamma, beta, adhesion=0.0, edge=so.CLAMPED, nu=0.5) -> Model:
    """The (cached) :class:`Model` of a curve (its last annulus width: the guess of its next solve)."""
    return Model(gamma, beta, adhesion, edge, nu)
