"""All equilibria of the sheet with bending at a point ``(Gamma, H_inf)``, and their result object.

The curve of equilibria at fixed ``(Gamma, beta, W, edge)`` is cut into monotone pieces at its
folds and flooding points (:mod:`.structure`); each piece holds at most one root of
``H_inf(p) = hinf``, bracketed and found by Brent's method (with the annulus width of the
contacting branch solved inside, :mod:`.branches`).  Stability is the fold parity (Maddocks).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ...params import check, check_gamma, check_hinf
from ...physics import BENDING_RANGE, PHYSICS_RANGES, Physics
from ..compiled import compiled_active, note_python_call
from ..solve import Equilibrium
from . import branches as bb
from . import solution as so
from .structure import BRANCH_CONTACT, BRANCH_NONCONTACT, Model, model_of, solve_piece_state, structure

__all__ = [
    "BendingEquilibrium",
    "bending_equilibria",
    "find_bending_equilibria",
    "bending_state",
    "check_bending",
    "check_edge",
    "BETA_MIN",
    "BETA_MAX",
    "EDGES",
]

#: the range of the bending stiffness beta = B / (T L^2) answered to 1e-7 (tests): below it the
#: layers are thinner than 1e-5 (use the membrane); above it the closed forms lose
#: (sqrt(beta) / w)^k ulps to cancellation in wet annuli of width w (the sheet is then within
#: 2e-4 of the rigid plate's force at Gamma = 10)
BETA_MIN, BETA_MAX = BENDING_RANGE
EDGES = (so.CLAMPED, so.PINNED)
#: contacting roots with theta below this are the onset state (H_inf differs from the onset
#: height by ~1e-12 of the branch's slope): reported once, on the non-contacting side
ONSET_TIE = 1e-12


def check_bending(value) -> float:
    """``beta`` as a float in ``[BETA_MIN, BETA_MAX]``, or ``ValueError`` naming it."""
    x = check("bending", value, PHYSICS_RANGES["bending"])
    if x == 0.0:
        raise ValueError(
            "`bending` = 0 is the membrane: use elastocap.statics.equilibria (or give "
            f"beta in [{BETA_MIN:g}, {BETA_MAX:g}])."
        )
    return x


def check_edge(edge, poisson_ratio) -> tuple[str, float]:
    """The edge condition (``"clamped"`` or ``"pinned"``) and a Poisson ratio in ``(-1, 0.5]``
    (the rules of :class:`~elastocap.physics.Physics`)."""
    ph = Physics(film=0.0, edge=edge, poisson_ratio=poisson_ratio)
    return ph.edge, ph.poisson_ratio


@dataclass(frozen=True)
class BendingEquilibrium(Equilibrium):
    """One static equilibrium of the sheet with bending stiffness (``eq:EqlEqn`` with ``-beta lap^2 H``).

    The attributes of :class:`~elastocap.statics.Equilibrium` -- its ``physics`` carries
    ``bending`` (``beta = B / (T L^2)``), ``edge`` (``"clamped"``: ``H'(1) = 0``; ``"pinned"``:
    ``H'' + nu H' = 0`` at ``R = 1``) and ``poisson_ratio`` (``nu``, used by the pinned edge only),
    which are also properties here -- and

    Attributes
    ----------
    log_contact_ratio : float
        ``log(C / sqrt(beta))`` in contact (exact even where ``C`` underflows to 0.0), else ``-inf``.
    pressure : float
        ``q = 2 Gamma / H_M`` (``-Gamma`` times the liquid pressure).
    coefficients : tuple
        ``(A, B, c, d)`` of ``H = q P + A + B log R + c i(R) + d k(R)`` (:mod:`.solution`).
    contact_line_force : float
        Force of the contact line on the sheet, ``(2 pi beta / Gamma) C (lap H)'(C+)``: positive when
        the plate pushes up (compressive); 0 without contact.
    unstable_modes : int
        Number of unstable modes at fixed ``(Gamma, H_inf)`` (fold parity; ``stable`` is ``== 0``).
    """

    log_contact_ratio: float = field(default=-math.inf, compare=False)
    pressure: float = field(default=math.nan, compare=False)
    coefficients: tuple = field(default=(0.0, 0.0, 0.0, 0.0), compare=False, repr=False)
    contact_line_force: float = field(default=0.0, compare=False)
    unstable_modes: int = field(default=0, compare=False)

    @property
    def bending(self) -> float:
        """``beta = B / (T L^2)`` of the sheet."""
        return self.physics.bending

    @property
    def edge(self) -> str:
        """The edge condition at ``R = 1``."""
        return self.physics.edge

    @property
    def poisson_ratio(self) -> float:
        """``nu`` of the pinned edge's moment-free condition."""
        return self.physics.poisson_ratio

    @property
    def contact_slope(self) -> float:
        """``H'(C) = 0``: a sheet with bending leaves the plate tangentially (its curvature jumps)."""
        return 0.0

    @property
    def contact_curvature(self) -> float:
        """``H''(C+) = sqrt(2 Gamma W / beta)`` in contact (bending Young-Dupre), 0 otherwise."""
        return bb.contact_curvature(self.gamma, self.bending, self.adhesion) if self.contact else 0.0

    def derivative(self, r, order: int = 0):
        """``d^order H / dR^order`` (``order`` 0..3) at radii ``r`` in ``[0, 1]``; 0 on the contact disc."""
        arr = np.asarray(r, dtype=float)
        if np.any(~np.isfinite(arr)) or np.any(arr < 0.0) or np.any(arr > 1.0):
            raise ValueError("`r` must lie in [0, 1].")
        if order not in (0, 1, 2, 3):
            raise ValueError(f"`order` must be 0, 1, 2 or 3, got {order!r}.")
        ell = math.sqrt(self.bending)
        out = so.profile_derivatives(
            arr,
            order,
            ell=ell,
            r_m=self.r_m,
            c=self.c,
            log_xc=self.log_contact_ratio,
            q=self.pressure,
            coef=self.coefficients,
        )
        if self.contact:
            out = np.where(arr <= self.c, 0.0, out)
        return float(out) if np.ndim(r) == 0 else out

    def profile(self, r):
        """Sheet height ``H`` at radii ``r`` (``0 <= r <= 1``); 0 on the contact disc."""
        return self.derivative(r, 0)

    def slope(self, r):
        """``dH/dR`` at radii ``r``."""
        return self.derivative(r, 1)

    def as_dict(self) -> dict:
        out = super().as_dict()
        out.update(
            {
                "bending": self.bending,
                "edge": self.edge,
                "poisson_ratio": self.poisson_ratio,
                "contact_line_force": self.contact_line_force,
                "unstable_modes": self.unstable_modes,
            }
        )
        return out


def bending_state(
    branch: str,
    p: float,
    gamma: float,
    beta: float,
    *,
    adhesion: float = 0.0,
    edge: str = so.CLAMPED,
    poisson_ratio: float = 0.5,
    modes: int = 0,
    model: Model | None = None,
    width: float | None = None,
) -> BendingEquilibrium | None:
    """The equilibrium at curve parameter ``p`` (``R_M``, or ``theta`` in contact), with its own ``H_inf``.

    ``width``: the annulus width of the contacting state when known (from the root solve that found
    ``p``), else solved from the model's last width.  None on a flooded stretch of the contacting
    branch.  No validation here.
    """
    m = model or model_of(gamma, beta, adhesion, edge, poisson_ratio)
    physics = _sheet_physics(adhesion, beta, edge, poisson_ratio)
    common = dict(unstable_modes=modes)
    stable = modes == 0
    if branch == BRANCH_NONCONTACT:
        h_m, hinf, q, _, c1 = bb.noncontact_state(p, gamma, m.ell, edge, poisson_ratio)
        force = 2.0 * math.pi * p * p / h_m
        a_coef = bb.noncontact_constant(p, h_m, q, c1, m.ell)
        return BendingEquilibrium(
            gamma,
            hinf,
            p,
            h_m,
            0.0,
            False,
            force,
            stable,
            bb.energy(force, hinf, h_m, p, 0.0, adhesion),
            p,
            physics,
            pressure=q,
            coefficients=(a_coef, 0.0, q * c1, 0.0),
            **common,
        )
    w = m.width(p) if width is None else width
    if w is None:
        return None
    r_m, h_m, c, hinf, q, coef = bb.contact_state(p, w, gamma, m.ell, m.kappa, edge, poisson_ratio)
    force = bb.clamp_force(gamma, q, r_m, coef[1])
    line = force - 2.0 * math.pi * w * (r_m + c) / h_m  # F minus the pressure on the wet annulus
    return BendingEquilibrium(
        gamma,
        hinf,
        r_m,
        h_m,
        c,
        True,
        force,
        stable,
        bb.energy(force, hinf, h_m, r_m, c, adhesion),
        p,
        physics,
        log_contact_ratio=bb.log_xc(p),
        pressure=q,
        coefficients=coef,
        contact_line_force=-line,
        **common,
    )


@lru_cache(maxsize=256)
def _sheet_physics(adhesion: float, beta: float, edge: str, nu: float) -> Physics:
    """The statics physics of a sheet (:attr:`~elastocap.physics.Physics.statics`), built once."""
    return Physics(film=0.0, adhesion=adhesion, bending=beta, edge=edge, poisson_ratio=nu).statics


def bending_equilibria(
    gamma, hinf, *, bending, adhesion=0.0, edge=so.CLAMPED, poisson_ratio=0.5
) -> list[BendingEquilibrium]:
    """All equilibria with ``R_M < 1`` of the sheet with bending at ``(gamma, hinf)``, sorted by ``R_M``.

    Parameters
    ----------
    gamma, hinf : float
        Deformability and clamp height (``eq:DimlessVars``).
    bending : float
        ``beta = B / (T L^2)`` in ``[BETA_MIN, BETA_MAX]``.
    adhesion : float
        Solid-solid work of adhesion ``W >= 0``; the sheet leaves the plate with
        ``H''(C+) = sqrt(2 Gamma W / beta)``.
    edge : {"clamped", "pinned"}
        Edge condition at ``R = 1`` besides ``H = H_inf``.
    poisson_ratio : float
        ``nu`` of the pinned edge's moment-free condition ``H'' + nu H' = 0``.

    Returns
    -------
    list of BendingEquilibrium
        Empty when the drop floods.  The contact onset (``C = 0``) is reported as non-contacting.
    """
    physics = Physics(
        film=0.0, adhesion=adhesion, bending=check_bending(bending), edge=edge, poisson_ratio=poisson_ratio
    )
    return find_bending_equilibria(check_gamma(gamma), check_hinf(hinf), physics)


def find_bending_equilibria(gamma: float, hinf: float, physics: Physics) -> list[BendingEquilibrium]:
    """:func:`bending_equilibria` for validated floats and a :class:`~elastocap.physics.Physics`
    with ``bending > 0`` (no checks: :func:`elastocap.statics.equilibria` and the package's callers)."""
    if compiled_active():
        from .compiled import point

        found = point(gamma, hinf, physics)
        if found is not None:
            return found
    else:
        note_python_call("bending cached")
    beta, adhesion, edge, nu = physics.bending, physics.adhesion, physics.edge, physics.poisson_ratio
    st = structure(gamma, beta, adhesion, edge, nu)
    model = model_of(gamma, beta, adhesion, edge, nu)
    out: list[BendingEquilibrium] = []
    for piece in st.pieces:
        found = solve_piece_state(model, piece, hinf)
        if found is None:
            continue
        p, w = found
        if piece.branch == BRANCH_CONTACT and p <= ONSET_TIE and out and not out[-1].contact:
            continue  # the onset point, already found on the non-contacting side
        eq = bending_state(
            piece.branch,
            p,
            gamma,
            beta,
            adhesion=adhesion,
            edge=edge,
            poisson_ratio=nu,
            modes=piece.modes,
            model=model,
            width=w,
        )
        if eq is None:
            continue
        if out and abs(eq.r_m - out[-1].r_m) <= 1e-12 * eq.r_m and eq.contact == out[-1].contact:
            continue  # the same root at the shared end of two pieces (a fold)
        out.append(eq)
    out.sort(key=lambda e: e.r_m)
    return out
