"""Where contact starts and floods, the folds and the adhesive capacity of the sheet with bending.

* :func:`bending_onset_height` -- the clamp height at which the non-contacting sheet touches the
  plate.  The profile without contact is monotone in ``R`` (:mod:`.branches`), so first contact is
  always at the centre (``H(0) = 0``), never on a ring: there is no trapped pocket at onset;
* :func:`bending_flooding_height` -- where the last piece of the curve floods (``R_M = 1``);
* :func:`bending_fold_points` -- the saddle-node folds (exact extrema of ``H_inf``);
* :func:`bending_adhesive_capacity` -- the largest force over the stable equilibria at fixed
  ``Gamma`` (over ``H_inf``).

All take plain floats and validate them; the structure is cached per parameter set.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...params import check_adhesion, check_gamma
from . import solution as so
from .solve import bending_state, check_bending, check_edge
from .structure import Structure, model_of, structure

__all__ = [
    "bending_structure",
    "bending_fold_points",
    "bending_onset_height",
    "bending_flooding_height",
    "bending_adhesive_capacity",
    "BendingCapacity",
]

#: samples per stable piece when locating the largest force
CAPACITY_SAMPLES = 65


def bending_structure(gamma, *, bending, adhesion=0.0, edge=so.CLAMPED, poisson_ratio=0.5) -> Structure:
    """The monotone pieces, folds, onset and flooding of the equilibrium curve at fixed ``gamma``."""
    edge, nu = check_edge(edge, poisson_ratio)
    return structure(check_gamma(gamma), check_bending(bending), check_adhesion(adhesion), edge, nu)


def bending_fold_points(gamma, *, bending, adhesion=0.0, edge=so.CLAMPED, poisson_ratio=0.5) -> list:
    """The saddle-node folds at fixed ``gamma`` in curve order (``Fold.corner``: at the onset junction)."""
    return list(
        bending_structure(gamma, bending=bending, adhesion=adhesion, edge=edge, poisson_ratio=poisson_ratio).folds
    )


def bending_onset_height(gamma, *, bending, adhesion=0.0, edge=so.CLAMPED, poisson_ratio=0.5) -> float | None:
    """Clamp height at which the non-contacting sheet first touches the plate (at its centre), or None.

    None when the drop floods (``R_M = 1``) before the centre touches.  Independent of ``W``.
    """
    return bending_structure(
        gamma, bending=bending, adhesion=adhesion, edge=edge, poisson_ratio=poisson_ratio
    ).onset_hinf


def bending_flooding_height(gamma, *, bending, adhesion=0.0, edge=so.CLAMPED, poisson_ratio=0.5) -> float:
    """Clamp height at which the last piece of the curve floods (NaN if it ends at a fold)."""
    return bending_structure(
        gamma, bending=bending, adhesion=adhesion, edge=edge, poisson_ratio=poisson_ratio
    ).flood_hinf


@dataclass(frozen=True)
class BendingCapacity:
    """The supremum of the static force over stable states at fixed ``Gamma`` (see :func:`bending_adhesive_capacity`)."""

    gamma: float
    bending: float
    adhesion: float
    force: float
    hinf: float
    attained: bool
    where: str
    r_m: float
    h_m: float
    c: float

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def bending_adhesive_capacity(gamma, *, bending, adhesion=0.0, edge=so.CLAMPED, poisson_ratio=0.5) -> BendingCapacity:
    """``sup F`` over the stable equilibria at ``gamma`` and all ``H_inf``.

    Each stable piece is sampled at :data:`CAPACITY_SAMPLES` parameters (ends included); an
    interior maximum is refined by golden section.  ``where`` is ``"flood"`` (the limit
    ``R_M -> 1``, not attained), ``"fold"`` or ``"interior"``.
    """
    st = bending_structure(gamma, bending=bending, adhesion=adhesion, edge=edge, poisson_ratio=poisson_ratio)
    model = model_of(st.gamma, st.beta, st.adhesion, st.edge, st.nu)

    def state(branch, p):
        return bending_state(
            branch, p, st.gamma, st.beta, adhesion=st.adhesion, edge=st.edge, poisson_ratio=st.nu, model=model
        )

    best = None
    for piece in st.pieces:
        if not piece.stable:
            continue
        lo = 0.01 * piece.p_hi if math.isinf(piece.h_lo) else piece.p_lo
        x = 0.5 - 0.5 * np.cos(np.pi * np.linspace(0.0, 1.0, CAPACITY_SAMPLES))
        ps = lo + (piece.p_hi - lo) * x
        ps[0], ps[-1] = lo, piece.p_hi
        fs = np.array([state(piece.branch, float(p)).force for p in ps])
        k = int(np.argmax(fs))
        if 0 < k < len(ps) - 1:
            p_best, where = _golden_max(lambda p, b=piece.branch: state(b, p).force, ps[k - 1], ps[k + 1]), "interior"
        elif k == len(ps) - 1:
            p_best, where = float(ps[-1]), ("flood" if piece.p_hi_open else "fold")
        else:
            p_best, where = float(ps[0]), ("flood" if piece.p_lo_open else "fold")
        e = state(piece.branch, p_best)
        if best is None or e.force > best[0].force:
            best = (e, where)
    e, where = best
    return BendingCapacity(
        st.gamma,
        st.beta,
        st.adhesion,
        float(e.force),
        float(e.hinf),
        where != "flood",
        where,
        float(e.r_m),
        float(e.h_m),
        float(e.c),
    )


def _golden_max(f, a, b, iters=60):
    r = 0.5 * (math.sqrt(5.0) - 1.0)
    c, d = b - r * (b - a), a + r * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(iters):
        if fc > fd:
            b, d, fd = d, c, fc
            c = b - r * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + r * (b - a)
            fd = f(d)
    return c if fc > fd else d
