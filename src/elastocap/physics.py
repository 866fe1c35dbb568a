"""The physics of the sheet and of contact beyond the paper's two numbers ``(Gamma, H_inf)``.

The paper's model (``eq:EqlEqn``-``eq:ContactVol``, ``eq:PDE``-``eq:BCmeniscus``) is a tense
membrane with sharp contact and no interaction between the solids.  :class:`Physics` holds what
the package adds to it, as one frozen, hashable, validated object that every solver takes under
one name, ``physics``: the statics, the dynamics, the asymptotics, the detachment, the laboratory
layer, the sweeps and the explorer.  Caches keyed on it stay valid, and no kernel grows a flag.

``film`` eps
    Thickness of the liquid film the sheet keeps on the plate, in units of ``V/L^2``; it enters
    the dynamics as a disjoining pressure (:class:`elastocap.contact.ContactModel`, which holds
    the film law).  ``0`` is the paper's sharp contact.  The statics are the ``eps -> 0`` limit
    and do not depend on it.
``adhesion`` W
    Work of adhesion of sheet and plate across the liquid, ``W = w / (gamma cos theta)``.
``bending`` beta
    Dimensionless bending stiffness ``beta = B / (T L^2)``, ``B = E tau^3 / (12 (1 - nu^2))``;
    0 is the paper's membrane.  The liquid pressure becomes
    ``P = -(1/Gamma)(lap H - beta lap^2 H) - Pi(H)`` (``docs/bending.md``).
``edge``
    Support of the sheet at ``R = 1``: ``"clamped"`` (``H = H_inf``, ``H' = 0``) or
    ``"pinned"`` (``H = H_inf``, no bending moment); the same for a membrane.
``poisson_ratio`` nu
    Enters only the moment-free condition of a pinned bending sheet, ``H'' + nu H'/R = 0``.

``Physics(film=0, adhesion=0, bending=0)`` -- :data:`PAPER` -- is the paper exactly.  The
default film is :data:`~elastocap.contact.DEFAULT_FILM`, the film the dynamics use when none is
given.  Constraints that hold for one solver only (the dynamics' film range and the strength of
the film's attraction) are checked by that solver, once, at its public entry
(:meth:`Physics.check_dynamics`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from functools import cached_property

from .contact import ADHESION_MAX, ATTRACTION_MAX, DEFAULT_FILM, FILM_RANGE, ContactModel
from .params import Range, check

__all__ = ["Physics", "PAPER", "EDGES", "PHYSICS_RANGES", "BENDING_RANGE", "physics_from"]

#: supports of the sheet at the clamp radius
EDGES = ("clamped", "pinned")
#: bending stiffnesses beta the solvers accept besides 0: the statics answer to 1e-7 from 1e-10
#: (layers of width 1e-5) to 1e2, above which the closed forms lose digits to cancellation in thin
#: wet annuli (the sheet is then within 2e-4 of the rigid plate's force at Gamma = 10;
#: docs/bending.md)
BENDING_RANGE = (1e-10, 1e2)
#: one rule per field (``elastocap.params.check``)
PHYSICS_RANGES = {
    "film": Range(0.0, math.inf, "the film thickness eps in units of V/L^2"),
    "adhesion": Range(0.0, 1e300, "the work of adhesion W = w / (gamma cos theta)"),
    "bending": Range(*BENDING_RANGE, "the bending stiffness beta = B / (T L^2)", zero=True),
    "poisson_ratio": Range(-1.0, 0.5, "the Poisson ratio nu of the sheet", open_lo=True),
}


@dataclass(frozen=True)
class Physics:
    """Film, adhesion, bending stiffness and edge support (module docstring).

    Parameters
    ----------
    film : float
        Film thickness ``eps >= 0`` (units of ``V/L^2``); default
        :data:`~elastocap.contact.DEFAULT_FILM`, 0 for the paper's sharp contact.
    adhesion : float
        ``W = w / (gamma cos theta) >= 0``; 0 is the paper.
    bending : float
        ``beta = B / (T L^2)``: 0 (the paper's membrane) or within :data:`BENDING_RANGE`.
    edge : {"clamped", "pinned"}
        Support at ``R = 1``.
    poisson_ratio : float
        ``nu`` in ``(-1, 0.5]`` (used by a pinned bending sheet only).

    Examples
    --------
    >>> Physics(film=0.0) == PAPER
    True
    >>> Physics(adhesion=0.1).contact.adhesion
    0.1
    """

    film: float = DEFAULT_FILM
    adhesion: float = 0.0
    bending: float = 0.0
    edge: str = "clamped"
    poisson_ratio: float = 0.5

    def __post_init__(self):
        for name, rule in PHYSICS_RANGES.items():
            object.__setattr__(self, name, check(name, getattr(self, name), rule))
        if self.edge not in EDGES:
            raise ValueError(f"`edge` must be one of {', '.join(map(repr, EDGES))}, got {self.edge!r}.")
        if self.film > 0.0:
            self.contact  # noqa: B018  (refuses a film and adhesion whose coefficients overflow)

    # ------------------------------------------------------------------ derived views
    @cached_property
    def contact(self) -> ContactModel:
        """The film law (disjoining pressure) of this film and adhesion."""
        return ContactModel(film=self.film, adhesion=self.adhesion)

    @property
    def sharp(self) -> bool:
        """True without a film (the paper's sharp contact)."""
        return self.film == 0.0

    @property
    def membrane(self) -> bool:
        """True without bending stiffness (the paper's membrane)."""
        return self.bending == 0.0

    @property
    def is_paper(self) -> bool:
        """True for the paper's model: sharp contact, no adhesion, a membrane."""
        return self.sharp and self.adhesion == 0.0 and self.membrane

    @cached_property
    def statics(self) -> "Physics":
        """The fields the statics depend on, with the rest at canonical values (film 0; for a
        membrane the edge and Poisson ratio too): equal for physics with equal statics."""
        if self.membrane:
            return Physics(film=0.0, adhesion=self.adhesion)
        nu = self.poisson_ratio if self.edge == "pinned" else 0.5
        return Physics(film=0.0, adhesion=self.adhesion, bending=self.bending, edge=self.edge, poisson_ratio=nu)

    @property
    def bending_length(self) -> float:
        """``sqrt(beta)``: the width of the bending layers at the clamp and the contact edge (units of L)."""
        return math.sqrt(self.bending)

    def replace(self, **changes) -> "Physics":
        """A copy with some fields changed (validated like the constructor)."""
        return replace(self, **changes)

    # ------------------------------------------------------------------ solver constraints
    def check_dynamics(self) -> "Physics":
        """``self`` if the dynamics accept it, else ``ValueError`` naming the field.

        The film must be 0 (sharp) or within :data:`~elastocap.contact.FILM_RANGE`; an adhesion
        needs a film (the sharp model has nothing to carry it), ``W <= ADHESION_MAX`` and
        ``W eps^2 <= ATTRACTION_MAX`` (a stronger attraction acts across the whole gap).
        """
        if self.sharp:
            if self.adhesion > 0.0:
                raise ValueError(
                    "`adhesion` > 0 needs a film (`film` > 0) in the dynamics: the sharp "
                    "model has no interaction between sheet and plate to carry it."
                )
            return self
        lo, hi = FILM_RANGE
        if not lo <= self.film <= hi:
            raise ValueError(
                f"`film` must be 0 (sharp contact) or from {lo:g} to {hi:g} (units of V/L^2) "
                f"in the dynamics, got {self.film!r}."
            )
        w_max = min(ADHESION_MAX, ATTRACTION_MAX / self.film**2)
        if self.adhesion > ADHESION_MAX or self.adhesion * self.film**2 > ATTRACTION_MAX * (
            1.0 + 1e-12
        ):  # W = w_max is allowed
            raise ValueError(
                f"`adhesion` must be at most {w_max:.4g} with `film` = {self.film:g} in the "
                f"dynamics (W <= {ADHESION_MAX:g} and W eps^2 <= {ATTRACTION_MAX:g}: a stronger "
                f"film attraction acts across the gap), got {self.adhesion!r}."
            )
        return self

    # ------------------------------------------------------------------ records
    def as_dict(self) -> dict:
        """The fields as a flat dict (NetCDF attributes, JSON, sweep parameters)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_dict(cls, values: dict) -> "Physics":
        """The inverse of :meth:`as_dict`; unknown keys are refused, missing ones take defaults."""
        unknown = set(values) - {f.name for f in fields(cls)}
        if unknown:
            raise ValueError(
                f"unknown physics field(s) {sorted(unknown)}; allowed: {', '.join(f.name for f in fields(cls))}."
            )
        return cls(**values)

    def __str__(self) -> str:
        parts = ["sharp contact" if self.sharp else f"film {self.film:g}"]
        if self.adhesion:
            parts.append(f"adhesion {self.adhesion:g}")
        parts.append("membrane" if self.membrane else f"bending {self.bending:g} ({self.edge})")
        return ", ".join(parts)


#: the paper's model: sharp contact, no adhesion, a membrane
PAPER = Physics(film=0.0)


def physics_from(physics: Physics | None = None, *, base: Physics | None = None, **shorthands) -> Physics:
    """The :class:`Physics` of a public function's arguments (converted and validated once).

    ``physics`` is the object itself; ``shorthands`` are plain-number keywords of the public
    boundary (``film=``, ``adhesion=``, ``bending=``, ``edge=``, ``poisson_ratio=``; ``None``
    means not given).  Given shorthands change ``physics`` (or ``base``, default ``Physics()``),
    so that ``equilibria(100, 5, adhesion=0.1)`` and
    ``equilibria(100, 5, physics=Physics(adhesion=0.1))`` are the same call.
    """
    given = {k: v for k, v in shorthands.items() if v is not None}
    if physics is None:
        physics = Physics() if base is None else base
    elif not isinstance(physics, Physics):
        raise ValueError(f"`physics` must be an elastocap.Physics, got {type(physics).__name__} {physics!r}.")
    return physics.replace(**given) if given else physics
