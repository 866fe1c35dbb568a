"""Compiled kernels of one point: every equilibrium of the membrane at ``(Gamma, H_inf)``.

The arithmetic of :func:`~elastocap.statics.solve.find_equilibria`, step for step, from the
kernels of the grid (:func:`.grid_kernels.solve_piece`, :func:`.grid_kernels.state`,
:func:`.grid_structure.sharp_row`), for one point with its piece table packed in one array, so
that a call costs the arithmetic of its roots and one dispatch instead of the Python around
them.  :mod:`.compiled` decides when :func:`~elastocap.statics.equilibria` uses them; the tests
check them against the Python path bit for bit.

Packed piece table: rows ``(code, p_lo, p_hi, h_lo, h_hi, lo_open, hi_open, stable)`` (flags as
0.0 / 1.0).  Equilibria: rows ``(p, R_M, H_M, C, contact, F, stable, U)`` sorted by ``R_M``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .._numba_cache import recover_damaged_entries
from . import grid_kernels as gk
from . import grid_structure as gs

__all__ = ["sharp_table", "solve_point", "sharp_point", "COLUMNS"]

#: the columns of the equilibrium rows
COLUMNS = ("branch_parameter", "r_m", "h_m", "c", "contact", "force", "stable", "energy")
#: rows of a packed piece table: at most five pieces without adhesion (:data:`.grid_structure.WIDTH`)
WIDTH = gs.WIDTH

_jit = njit(cache=True, error_model="numpy")


@_jit
def sharp_table(gamma):
    """``(table, n, status)``: the packed pieces of :func:`.structure.structure` ``(gamma, 0)``."""
    table = np.zeros((WIDTH, 8))
    n, status = gs.sharp_row(gamma, table)
    return table, n, status


@_jit
def solve_point(gamma, hinf, sigma, table, n_pieces):
    """``(rows, status)``: every equilibrium at ``(gamma, hinf)`` on the packed pieces ``table``
    (:func:`.solve.find_equilibria` and :func:`.grid_kernels.solve_points`, step for step).

    ``status`` is :data:`.grid_kernels.NO_CONVERGENCE` if a root iteration did not converge.
    """
    out = np.empty((max(n_pieces, 1), 8))
    adhesive = sigma > 0.0
    n, status = 0, gk.OK
    for k in range(n_pieces):
        cd = int(table[k, 0])
        p, found, converged = gk.solve_piece(
            cd,
            table[k, 1],
            table[k, 2],
            table[k, 3],
            table[k, 4],
            table[k, 5] != 0.0,
            table[k, 6] != 0.0,
            gamma,
            hinf,
            sigma,
        )
        if not converged:
            status = gk.NO_CONVERGENCE
        if not found:
            continue
        junction = (p <= gk.Q_MIN) if adhesive else (p == 0.0)
        if cd != gk.NONCONTACT and junction and n > 0 and out[n - 1, 4] == 0.0:
            continue  # the onset point was already found on the non-contacting side
        rm, hm, cc, ct, f, e = gk.state(cd, p, gamma, sigma)
        contact = 1.0 if ct else 0.0
        if n > 0 and abs(rm - out[n - 1, 1]) <= gk.DUPLICATE_RTOL * rm and contact == out[n - 1, 4]:
            continue  # the same root at the shared end of two pieces (a fold)
        out[n, 0], out[n, 1], out[n, 2], out[n, 3], out[n, 4] = p, rm, hm, cc, contact
        out[n, 5], out[n, 6], out[n, 7] = f, table[k, 7], e
        n += 1
    for k in range(1, n):  # stable insertion sort by R_M (list.sort of find_equilibria)
        m = k
        while m > 0 and out[m, 1] < out[m - 1, 1]:
            for col in range(8):
                out[m, col], out[m - 1, col] = out[m - 1, col], out[m, col]
            m -= 1
    return out[:n], status


@_jit
def sharp_point(gamma, hinf):
    """``(rows, status, table, n)``: :func:`solve_point` on the freshly computed :func:`sharp_table`
    of ``gamma`` (``W = 0``), in one dispatch; the table is returned for reuse."""
    table, n, status = sharp_table(gamma)
    rows, solved = solve_point(gamma, hinf, 0.0, table, n)
    return rows, max(status, solved), table, n


recover_damaged_entries(globals())
