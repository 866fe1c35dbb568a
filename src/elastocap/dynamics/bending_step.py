"""The sheet's integrator step in compiled calls: residual, Jacobian, factor and simplified Newton.

The bending closure (:class:`.bending.BendingDiscretization`) computed its right-hand side, its
complex-step Jacobian and the factor of ``I - c J`` (:class:`.bending.BendingFactor`) around
compiled kernels (:mod:`.bending_kernels`) in Python, and each step of :class:`.bdf.BDF` ran its
Newton iteration in Python: ~340 us per step on 320 cells, against ~90 us for the membrane's
whole compiled step.  Here the same arithmetic, in the same order, is compiled:

* :func:`sheet_rates`: the volume constraint for ``S``, the meniscus data of the dry annulus
  (:func:`.bending_kernels.gap_boundary` under gap control, ``load_boundary`` under force
  control) and :func:`.bending_kernels.bending_rates_kernel` (``BendingDiscretization._rhs_real``);
* :func:`sheet_jacobian`: the seven colours, the ``S`` and the ``Sdot`` columns by complex step
  (``BendingDiscretization.jacobian`` is this call), into the pieces of
  :class:`.bending.BendingJacobian`;
* :func:`sheet_factor` / :func:`sheet_solve`: the arrow LU of ``I - c (B + u t^T)`` and the
  Sherman-Morrison correction of ``(g + dks u) w^T`` (:class:`.bending.BendingFactor`);
* :func:`sheet_newton`: the simplified Newton iteration of :meth:`.bdf.BDF._newton` (CVODE's
  test) on them: :func:`.newton_kernel.newton_iterate`, the membrane's loop, which takes the
  sheet's residual and solve by the types of its arguments (numba overloads; kernels passed as
  arguments are never found in numba's cache, see :mod:`.bdf_kernel`).

:mod:`.bdf_kernel` runs whole steps on them for the sheet under constant controls, gap or force
control; under time-dependent controls (the lab's protocols) the Python step calls them
(:func:`sheet_newton`, the Jacobian and the factor).  Only the sums differ from the Python path
(a loop here, numpy's pairwise ``@`` there), and the meniscus data of the six Jacobian columns
that do not move them are the real ones: the tests check the iterations, iterates and forces
against the Python path.

Measured (``benchmarks/dynamics.py --cases b,bb,tb1000 --base``, the Python step of the commit
before; CPU s, medians of 3, 2-core machine shared, load 2-3; 320 cells)::

    case                                       cpu before  cpu after  steps before/after  accuracy before / after
    bb dimple Gamma=100, H=5, beta=1e-4        0.202       0.098      587 / 586           |dF/F| vs Richardson 4.0e-06 / 4.0e-06
    tb touchdown Gamma=1000, H=5, beta=1e-4    1.031       0.572      2336 / 2306         |dF/F| vs 2x cells 1.5e-05 / 1.3e-05

i.e. ~170 us per step of the dimple (Jacobian 51 us, factor 37 us, a Newton iteration 12 us on
320 cells, measured one by one); the main job's sheet runs, 16.4 -> 9.6 s CPU
(``benchmarks/bending_dynamics.py speed``).  What is left of a step is arithmetic (the complex
columns of the Jacobian, the arrow LU's general band loops) and the solver's per-step Python
(the admissibility, events and remeshing checks, ~60 us).

Arguments: ``problem = (par, geom, dry)`` with ``par = [mode, load, H_ref, dH_ref/dt, Gamma_ref,
Gamma, beta, last_gap, a_eps, b_eps, film]`` (``mode`` 0 gap control, 1 force control with
``load = Gamma L / (2 pi)``), the mesh rows ``geom = [areas, grad, grad2, 1/areas, face weights,
faces, flux factors]`` (face rows padded to ``n``) and the dry annulus' constants ``dry`` (the
arguments of ``gap_boundary`` after ``S``); the Jacobian ``jac = (band, border, small)`` with
``border = [g, u, w]`` and ``small = [dks, t_{n-3}, t_{n-2}, t_{n-1}]``; the factor ``lu = (ab,
cd, piv, z, w, fl)`` with ``fl = [c / capacitance]``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .bending_kernels import (
    arrow_lu,
    arrow_solve,
    band_from_columns,
    bending_columns,
    bending_rates_kernel,
    gap_boundary,
    load_boundary,
)
from .newton_kernel import newton_iterate

__all__ = [
    "GAP",
    "LOAD",
    "sheet_rates",
    "sheet_jacobian",
    "sheet_factor",
    "sheet_solve",
    "sheet_newton",
    "sheet_weights",
]

#: gap control and force control (``par[0]``)
GAP, LOAD = 0, 1
#: slots of ``par``
_MODE, _LOAD, _HREF, _HRATE, _G, _GAMMA, _BETA, _LAST, _AEPS, _BEPS, _FILM = range(11)
#: the band's colours (half-width 3) and its half-width
_NCOLOURS, _HALF = 7, 3

_jit = njit(cache=True, error_model="numpy")


@_jit
def _area(d, href, g, areas):
    """``S = 1 / (pi (H_ref - 2 Gamma_ref sum(A_i d_i)))``, the volume constraint."""
    s = 0.0
    for i in range(d.shape[0]):
        s += areas[i] * d[i]
    return 1.0 / (np.pi * (href - 2.0 * g * s))


@_jit
def _boundary(d2, d1, S, par, dry):
    """``(d_M, s_d, s_k)`` of the closure's meniscus (real, or complex for the complex step)."""
    ell, big, di1, i0x, k0x, k1x, e, beta, a_last, h, q_grad = (
        dry[0], dry[1], dry[2], dry[3], dry[4], dry[5], dry[6], dry[7], dry[8], dry[9], dry[10],
    )  # fmt: skip
    if par[_MODE] == LOAD:
        return load_boundary(d2, d1, S, ell, big, di1, i0x, k0x, k1x, e, beta, a_last, h, q_grad, par[_LOAD], par[_G])
    return gap_boundary(d2, d1, S, ell, big, di1, i0x, k0x, k1x, e, beta, a_last, h, q_grad)


@_jit
def _rates(d, S, d_m, s_d, s_k, sdot, par, geom, out):
    """:func:`.bending_kernels.bending_rates_kernel` with the arguments from ``par``, ``geom``."""
    return bending_rates_kernel(
        d, S, d_m, s_d, s_k, sdot, par[_HREF], par[_HRATE], par[_G], par[_GAMMA], par[_BETA], geom[1], geom[2],
        geom[3], geom[4], geom[5], geom[6], par[_LAST], par[_AEPS], par[_BEPS], par[_FILM], out,
    )  # fmt: skip


@_jit
def sheet_rates(d, problem, out):
    """Rates ``dd/dt`` of a real state into ``out``; returns ``(S, dS/dt)`` (``_rhs_real``)."""
    par, geom, dry = problem
    n = d.shape[0]
    S = _area(d, par[_HREF], par[_G], geom[0])
    d_m, s_d, s_k = _boundary(d[n - 2], d[n - 1], S, par, dry)
    return S, _rates(d, S, d_m, s_d, s_k, np.nan, par, geom, out)


@_jit
def sheet_weights(y, problem, out):
    """``out_i = min(max_j |d_j|, |H_ref - g d_i| / g)`` (the membrane's ``error_magnitude``,
    which the sheet keeps)."""
    par = problem[0]
    href, g = par[_HREF], par[_G]
    big = 0.0
    for i in range(y.shape[0]):
        a = abs(y[i])
        if a > big or a != a:
            big = a
    for i in range(y.shape[0]):
        h = abs(href - g * y[i]) / g
        out[i] = h if h < big or h != h else big


@_jit
def sheet_jacobian(y, eps, problem, jac):
    """``BendingDiscretization.jacobian`` at ``y`` into ``jac = (band, border, small)``: the band
    of the seven colours, ``g = dG/dS``, ``u = dG/dSdot``, ``w = dS/dd``, ``dks = dSdot/dS`` and
    the kinematic rate's three last-cell entries (complex steps of size ``eps``; the meniscus data
    by complex step only in the three columns that move ``d_{n-2}``, ``d_{n-1}`` or ``S``)."""
    par, geom, dry = problem
    band, border, small = jac
    n, nc = y.shape[0], _NCOLOURS
    ncol = nc + 2
    rate = np.empty(n)
    S0, sdot0 = sheet_rates(y, problem, rate)
    Z = np.empty((n, ncol), dtype=np.complex128)
    Sc = np.empty(ncol, dtype=np.complex128)
    sd = np.empty(ncol, dtype=np.complex128)
    d_m = np.empty(ncol, dtype=np.complex128)
    s_d = np.empty(ncol, dtype=np.complex128)
    s_k = np.empty(ncol, dtype=np.complex128)
    real = _boundary(y[n - 2], y[n - 1], S0, par, dry)  # the columns that leave d_{n-2}, d_{n-1}, S
    for k in range(ncol):
        for i in range(n):
            Z[i, k] = complex(y[i], eps) if (k < nc and i % nc == k) else complex(y[i])
        Sc[k] = complex(S0, eps) if k == nc else complex(S0)
        sd[k] = complex(sdot0, eps) if k == nc + 1 else complex(sdot0)
        if k == nc or (k < nc and (k == (n - 2) % nc or k == (n - 1) % nc)):
            d_m[k], s_d[k], s_k[k] = _boundary(Z[n - 2, k], Z[n - 1, k], Sc[k], par, dry)
        else:  # unperturbed: the real meniscus data (the complex step's real part, to round-off)
            d_m[k], s_d[k], s_k[k] = real[0], real[1], real[2]
    D, dK = np.empty((n, ncol)), np.empty(ncol)
    bending_columns(
        Z, Sc, sd, d_m, s_d, s_k, eps, par[_HREF], par[_HRATE], par[_G], par[_GAMMA], par[_BETA], geom[1], geom[2],
        geom[3], geom[4], geom[5], geom[6], par[_LAST], par[_AEPS], par[_BEPS], par[_FILM], D, dK,
    )  # fmt: skip
    band_from_columns(D, np.int64(nc), band)
    dS = 2.0 * np.pi * par[_G] * S0 * S0
    for i in range(n):
        border[0, i] = D[i, nc]
        border[1, i] = D[i, nc + 1]
        border[2, i] = dS * geom[0, i]
    small[0] = dK[nc]
    for k in range(3):
        small[1 + k] = dK[(n - 3 + k) % nc]


@_jit
def _dot(a, b):
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i] * b[i]
    return s


@_jit
def sheet_factor(jac, c, lu):
    """:class:`.bending.BendingFactor` of ``I - c J`` into ``lu``; False if singular or not finite."""
    band, border, small = jac
    ab, cd, piv, z, w, fl = lu
    if arrow_lu(band, border[1], small[1:4], c, ab, cd, piv) != 0:
        return False
    dks = small[0]
    for i in range(z.shape[0]):
        z[i] = border[0, i] + dks * border[1, i]
        w[i] = border[2, i]
    arrow_solve(ab, cd, piv, np.int64(_HALF), z)
    cap = 1.0 - c * _dot(w, z)
    if not abs(cap) < math.inf or cap == 0.0:
        return False
    fl[0] = c / cap
    return True


@_jit
def sheet_solve(lu, b, x):
    """``x = (I - c J)^-1 b`` with the factor of :func:`sheet_factor` (``BendingFactor.solve``)."""
    ab, cd, piv, z, w, fl = lu
    n = b.shape[0]
    for i in range(n):
        x[i] = b[i]
    arrow_solve(ab, cd, piv, np.int64(_HALF), x)
    s = fl[0] * _dot(w, x)
    for i in range(n):
        x[i] += s * z[i]


#: the simplified Newton iteration on the sheet's residual and factor: the membrane's loop, which
#: picks :func:`sheet_rates` and :func:`sheet_solve` by the types of ``problem`` and ``lu``
sheet_newton = newton_iterate


# a damaged cache entry is recompiled, and an entry compiled from other kernel source is stale
from .._numba_cache import recover_damaged_entries  # noqa: E402

recover_damaged_entries(globals())
