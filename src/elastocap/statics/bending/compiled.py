"""The compiled path of the sheet with bending: its curve structures and points from :mod:`.kernels`.

:func:`structure_arrays` runs :func:`.kernels.structure_arrays` (the sample positions computed
here, from the sample counts of :mod:`.structure` as they are at the call) and caches the arrays
per curve; :func:`structure_object` turns them into the :class:`.structure.Structure` the Python
path builds, and :func:`point` into the equilibria of :func:`.solve.find_bending_equilibria`,
field for field and bit for bit.  :mod:`elastocap.statics.compiled` decides when they are used.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from . import solution as so
from . import structure as st

__all__ = ["structure_arrays", "structure_object", "point", "clear"]

#: cached kernel outputs per (gamma, beta, W, edge, nu); emptied when full
_ARRAYS: dict = {}
ARRAYS_MAX = 1024


def _kernels():
    """:mod:`.kernels` (numba: imported at the first use of the compiled path)."""
    global _KERNELS
    if _KERNELS is None:
        from . import kernels as _KERNELS
    return _KERNELS


_KERNELS = None


@lru_cache(maxsize=64)
def _samples(ell: float, counts: tuple) -> tuple:
    """The sample positions of both branches (:func:`.structure.nc_fractions`, :func:`.structure.contact_grid`)."""
    return st.nc_fractions(), np.ascontiguousarray(st.contact_grid(ell), dtype=float)


def _params() -> np.ndarray:
    from .solve import ONSET_TIE

    return np.array([st.ROUNDOFF, st.MODE_PROBE, st.FD_STEP, st.FOLD_XTOL, ONSET_TIE])


def clear() -> None:
    """Empty the cached kernel outputs."""
    _ARRAYS.clear()


def structure_arrays(gamma: float, beta: float, adhesion: float, edge: str, nu: float):
    """The outputs of :func:`.kernels.structure_arrays` for one curve (cached), or None when the
    kernel reports a step where the Python path raises (it then answers)."""
    counts = (st.NC_SAMPLES, st.NC_SAMPLE_MIN, st.CONTACT_SAMPLES_LOG, st.CONTACT_SAMPLES, st.JUNCTION_SAMPLES)
    key = (gamma, beta, adhesion, edge, nu, counts)
    arrays = _ARRAYS.get(key)
    if arrays is None:
        fractions, grid = _samples(so.layer_length(beta), counts)
        arrays = _kernels().structure_arrays(gamma, beta, adhesion, edge == so.PINNED, nu, fractions, grid, _params())
        if arrays[5][6] != 0.0:
            return None
        if len(_ARRAYS) >= ARRAYS_MAX:
            _ARRAYS.clear()
        _ARRAYS[key] = arrays
    return arrays


def structure_object(gamma: float, beta: float, adhesion: float, edge: str, nu: float):
    """The :class:`.structure.Structure` of the curve from :func:`structure_arrays`, or None."""
    arrays = structure_arrays(gamma, beta, adhesion, edge, nu)
    if arrays is None:
        return None
    table, node_p, node_h, node_w, fold_table, info, _ = arrays
    r_on, h_on, flood, n_pieces, _, n_folds, _ = info.tolist()
    pieces = []
    for row in table[: int(n_pieces)].tolist():
        contact = row[0] != 0.0
        first, count = int(row[8]), int(row[9])
        ps, hs = node_p[first : first + count].tolist(), node_h[first : first + count].tolist()
        widths = tuple(node_w[first : first + count].tolist()) if contact else ()
        pieces.append(
            st.Piece(
                st.BRANCH_CONTACT if contact else st.BRANCH_NONCONTACT,
                row[1],
                row[2],
                row[3],
                row[4],
                int(row[5]),
                row[6] != 0.0,
                row[7] != 0.0,
                tuple(zip(ps[1:-1], hs[1:-1])),
                widths,
            )
        )
    folds = tuple(
        st.Fold(
            gamma,
            f[4],
            f[5],
            f[6],
            f[7],
            st.BRANCH_CONTACT if f[0] else st.BRANCH_NONCONTACT,
            f[1],
            st.UPPER if f[2] else st.LOWER,
            f[3] != 0.0,
        )
        for f in fold_table[: int(n_folds)].tolist()
    )
    onset = None if math.isnan(r_on) else r_on
    return st.Structure(
        gamma, beta, adhesion, edge, nu, tuple(pieces), folds, onset, None if onset is None else h_on, flood
    )


def point(gamma: float, hinf: float, physics):
    """The equilibria of :func:`.solve.find_bending_equilibria` at ``(gamma, hinf)``, or None when
    a kernel reports a step where the Python path raises."""
    beta, adhesion, edge, nu = physics.bending, physics.adhesion, physics.edge, physics.poisson_ratio
    arrays = structure_arrays(gamma, beta, adhesion, edge, nu)
    if arrays is None:
        return None
    table, node_p, node_h, node_w, _, info, ctx = arrays
    kernels, (onset_tie, make, sheet_physics) = _kernels(), _solve_names()
    rows, status = kernels.solve_point(hinf, ctx, table, int(info[3]), node_p, node_h, node_w, onset_tie)
    if status:
        return None
    sheet = sheet_physics(adhesion, beta, edge, nu)
    out = []
    for branch, p, h, r_m, h_m, c, force, modes, energy, q, a, b, cc, dd, lx, line, _ in rows.tolist():
        m = int(modes)
        if branch == 0.0:
            out.append(
                make(
                    gamma,
                    h,
                    r_m,
                    h_m,
                    c,
                    False,
                    force,
                    m == 0,
                    energy,
                    p,
                    sheet,
                    pressure=q,
                    coefficients=(a, b, cc, dd),
                    unstable_modes=m,
                )
            )
        else:
            out.append(
                make(
                    gamma,
                    h,
                    r_m,
                    h_m,
                    c,
                    True,
                    force,
                    m == 0,
                    energy,
                    p,
                    sheet,
                    log_contact_ratio=lx,
                    pressure=q,
                    coefficients=(a, b, cc, dd),
                    contact_line_force=line,
                    unstable_modes=m,
                )
            )
    return out


@lru_cache(maxsize=1)
def _solve_names():
    """``(ONSET_TIE, BendingEquilibrium, _sheet_physics)`` of :mod:`.solve` (which imports this module)."""
    from .solve import ONSET_TIE, BendingEquilibrium, _sheet_physics

    return ONSET_TIE, BendingEquilibrium, _sheet_physics
