"""Every equilibrium on a grid of ``(Gamma, H_inf)`` points, arrays in and arrays out.

:func:`equilibria_grid` returns an :class:`xarray.Dataset` with, at each point, every static
equilibrium with ``R_M < 1`` (dimension ``branch``, sorted by ``R_M`` as in
:func:`~elastocap.statics.equilibria`) and the counts of the regime map (`fig:Multiple Solns`);
:func:`equilibria_batch` gives the same as a dict of flat arrays with a NaN-free encoding of
absence, for callers that stream points in chunks (sweeps).

Method
------
At each distinct ``Gamma`` the equilibrium curve is cut into monotone pieces between its exactly
located folds and flooding points: the pieces :func:`~elastocap.statics.equilibria` solves on
(:func:`~elastocap.statics.structure.structure`; without adhesion computed by its compiled twin
:func:`.grid_structure.sharp_tables`, bit for bit the same, 30 times faster).  The pieces of all
distinct ``Gamma`` go into one table, and a compiled kernel (:mod:`.grid_kernels`) finds, for every
point, the root of ``H_inf(p) = H_inf`` on each piece whose ``H_inf`` range holds the point by
the bracketed Newton iteration of :mod:`.solve` -- the same arithmetic, step for step -- with
the same rules for the contact-onset junction and for a root shared by two pieces at a fold.
So the grid and the single-point function agree to round-off (the tests: same number of
equilibria, same stability, ``R_M``, force and energy to 1e-12 relative, near folds, the cusp,
flooding and at the ends of the representable range).  Nothing is missed near a fold because
the folds bound the brackets.

Choice of the kernel (``benchmarks/statics.py``; CPU seconds, the quiet-machine estimate, on the
shared 2-core machine at load average ~10, wall in parentheses)
--------------------------------------------------------------------------------------------
All equilibria with forces, energies and stability, ``Gamma`` in ``[1e-2, 1e5]``, ``H_inf`` in
``[0.3, 300]`` (geometric), ``W = 0``:

========================================================  ================  ====================
kernel                                                    time              against equilibria
========================================================  ================  ====================
per point :func:`~elastocap.statics.equilibria`, cached   26 us per point   reference
numpy, vectorised Newton over (point, piece), 334 x 334   0.23 s (0.79 s)   R_M to 1.4e-13
numba, the same arithmetic as equilibria, 334 x 334       0.09 s (0.33 s)   identical
numba, 1000 x 1000 (W = 0.1: 1.2 s (1.4 s))               0.65 s (1.0 s)    identical
========================================================  ================  ====================

numpy pays a pass over memory per operation and iteration (~11 Newton iterations on average,
with bisection tails that a vectorised loop carries for every element), and a masked vectorised
iteration does not repeat the scalar one's stopping step by step (its roots differ in the last
digits).  A two-thread
``prange`` kernel was rejected: its first call in a process costs ~2 s more (threading layer),
its compilation takes twice as long, it gains nothing on a loaded machine and it would
oversubscribe the cores under a sweep's worker processes.  The kernels compile once per install
(~10 s CPU, cached by numba beside the sources); a fresh process then loads them in ~0.3 s CPU
after numba's ~0.5 s import.

Extension
---------
The solver is chosen per physics by :func:`_solver_for`: the membrane's compiled one
(:func:`_membrane`), and for a sheet with bending stiffness :func:`_pointwise`, which solves each
point with :func:`~elastocap.statics.equilibria` (the same results, at Python speed).
"""

from __future__ import annotations

import math

import numpy as np

from ..params import GAMMA_MAX, HINF_MAX, HINF_MIN, as_float, check_gamma, check_hinf
from ..physics import Physics
from . import branches as br
from . import grid_kernels as gk
from . import grid_structure as gs
from .solve import statics_physics
from .structure import BRANCH_NONCONTACT, structure

__all__ = ["equilibria_grid", "equilibria_batch", "MAX_BRANCHES"]

#: widths of :func:`equilibria_batch` by default: at most 3 equilibria coexist without adhesion
#: (the regime map), at most 5 with it (after an upper corner fold, :mod:`.structure`)
MAX_BRANCHES = {"sharp": 3, "adhesive": 5}
#: the per-point float outputs, and the boolean ones
FLOAT_FIELDS = ("r_m", "h_m", "c", "force", "energy")
BOOL_FIELDS = ("stable", "contact")

_ATTRS = {
    "r_m": "meniscus radius R_M",
    "h_m": "meniscus height H_M",
    "c": "contact radius C (0 if not touching)",
    "force": "adhesion force F (eq:AdhesForce, with the contact-line pull when W > 0)",
    "energy": "energy U (eq:QSEnergy, with -pi W C^2 when W > 0)",
    "stable": "linearly stable at fixed (Gamma, H_inf)",
    "contact": "touches the plate (C > 0)",
}
ABSENT = "NaN (floats) and False (flags) where branch >= n_total: fewer equilibria exist at this point"


# --------------------------------------------------------------------------- inputs
def _real_array(name: str, value) -> np.ndarray:
    """``value`` as a float array, every element converted like :func:`~elastocap.params.as_float`."""
    arr = np.asarray(value)
    kind = arr.dtype.kind
    if kind in "iuf":
        return arr.astype(float)
    if kind == "O":
        flat = [as_float(name, v) for v in arr.ravel()]
        return np.array(flat, dtype=float).reshape(arr.shape)
    raise ValueError(f"`{name}` must be real numbers, got an array of dtype {arr.dtype}.")


def _check_range(name: str, arr: np.ndarray, lo: float, hi: float, check) -> None:
    """Refuse the first element outside ``[lo, hi]`` (or not positive) with the scalar check's message."""
    with np.errstate(invalid="ignore"):
        bad = ~(np.isfinite(arr) & (arr > 0.0) & (arr >= lo) & (arr <= hi))
    if bad.any():
        check(float(arr[bad][0]))  # raises, naming the parameter and its range
        raise ValueError(f"`{name}` must lie in [{lo:g}, {hi:g}], got {arr[bad][0]!r}.")  # pragma: no cover


def _inputs(gamma, hinf):
    g = _real_array("gamma", gamma)
    h = _real_array("hinf", hinf)
    _check_range("gamma", g, 0.0, GAMMA_MAX, check_gamma)
    _check_range("hinf", h, HINF_MIN, HINF_MAX, check_hinf)
    try:
        shape = np.broadcast_shapes(g.shape, h.shape)
    except ValueError:
        raise ValueError(
            f"`gamma` (shape {g.shape}) and `hinf` (shape {h.shape}) must broadcast against "
            "each other (e.g. gamma[:, None] and hinf[None, :] for a grid)."
        ) from None
    return g, h, shape


# --------------------------------------------------------------------------- the membrane's solver
def _piece_tables(gammas: np.ndarray, adhesion: float):
    """The pieces of ``structure(gamma, adhesion)`` for each distinct gamma, as padded arrays."""
    pieces = [structure(float(g), adhesion).pieces for g in gammas]
    n_pieces = np.array([len(p) for p in pieces], dtype=np.int64)
    width = int(n_pieces.max()) if len(pieces) else 1
    contact_code = gk.ADHESIVE if adhesion else gk.SHARP
    rows = [
        [
            (
                gk.NONCONTACT if p.branch == BRANCH_NONCONTACT else contact_code,
                p.p_lo,
                p.p_hi,
                p.h_lo,
                p.h_hi,
                p.p_lo_open,
                p.p_hi_open,
                p.stable,
            )
            for p in row
        ]
        + [(0, 0.0, 0.0, 0.0, 0.0, False, False, False)] * (width - len(row))
        for row in pieces
    ]
    table = np.array(rows, dtype=float).reshape(len(pieces), width, 8)
    code = table[..., 0].astype(np.int64)
    flags = table[..., 5:].astype(np.bool_)
    floats = [np.ascontiguousarray(table[..., i]) for i in range(1, 5)]
    return code, *floats, *(np.ascontiguousarray(flags[..., i]) for i in range(3)), n_pieces


def _sharp_tables(gammas: np.ndarray):
    """:func:`_piece_tables` at ``W = 0``, compiled (:func:`.grid_structure.sharp_tables`)."""
    n, width = gammas.size, gs.WIDTH
    code = np.zeros((n, width), dtype=np.int64)
    floats = [np.zeros((n, width)) for _ in range(4)]
    flags = [np.zeros((n, width), dtype=np.bool_) for _ in range(3)]
    n_pieces, status = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int8)
    gs.sharp_tables(np.ascontiguousarray(gammas), code, *floats, *flags, n_pieces, status)
    if status.any():  # pragma: no cover - never observed; the Python structure raises the error
        for g in gammas[status != 0]:
            structure(float(g), 0.0)
        raise RuntimeError("the compiled fold location failed where the Python one did not.")
    return code, *floats, *flags, n_pieces


def _membrane(g: np.ndarray, h: np.ndarray, shape, physics: Physics, fill: float, width: int | None):
    """Flat outputs of :func:`.grid_kernels.solve_points` over the broadcast points (``W >= 0``)."""
    adhesion = physics.adhesion
    gammas, inverse = np.unique(g, return_inverse=True)
    gidx = np.ascontiguousarray(np.broadcast_to(inverse.reshape(g.shape), shape).ravel(), dtype=np.int64)
    hflat = np.ascontiguousarray(np.broadcast_to(h, shape).ravel())
    tables = _piece_tables(gammas, adhesion) if adhesion else _sharp_tables(gammas)
    sigmas = np.array([br.contact_slope(float(x), adhesion) for x in gammas]) if adhesion else np.zeros(gammas.size)
    most = int(tables[-1].max()) if gammas.size else 1
    out = gk.empty_outputs(hflat.size, max(most, width or 0, 1), fill)
    gk.solve_points(
        gidx,
        hflat,
        gammas,
        sigmas,
        *tables,
        *(out[k] for k in FLOAT_FIELDS),
        out["stable"],
        out["contact"],
        out["n_total"],
        out["n_contact"],
        out["n_stable"],
        out["status"],
    )
    if np.any(out["status"] != gk.OK):  # pragma: no cover - never observed
        i = int(np.flatnonzero(out["status"])[0])
        raise RuntimeError(f"no convergence of the root iteration at gamma = {gammas[gidx[i]]!r}, hinf = {hflat[i]!r}.")
    return out


def _pointwise(g: np.ndarray, h: np.ndarray, shape, physics: Physics, fill: float, width: int | None):
    """The outputs of :func:`_membrane`, point by point with :func:`.solve.find_equilibria` (the
    sheet with bending: its curve is solved per ``Gamma`` in Python, ~10 ms a new ``Gamma``)."""
    from .solve import find_equilibria

    gflat = np.broadcast_to(g, shape).ravel()
    hflat = np.broadcast_to(h, shape).ravel()
    found = [find_equilibria(float(gi), float(hi), physics) for gi, hi in zip(gflat, hflat)]
    most = max((len(eqs) for eqs in found), default=1)
    out = gk.empty_outputs(hflat.size, max(most, width or 0, 1), fill)
    for i, eqs in enumerate(found):
        for j, e in enumerate(eqs):
            for key in FLOAT_FIELDS:
                out[key][i, j] = getattr(e, key)
            out["stable"][i, j], out["contact"][i, j] = e.stable, e.contact
        out["n_total"][i] = len(eqs)
        out["n_contact"][i] = sum(e.contact for e in eqs)
        out["n_stable"][i] = sum(e.stable for e in eqs)
    return out


def _bending(g: np.ndarray, h: np.ndarray, shape, physics: Physics, fill: float, width: int | None):
    """The outputs of :func:`_pointwise` for a sheet with bending, compiled: the curve of each
    distinct ``Gamma`` (:func:`.bending.compiled.structure_arrays`) and the points on it
    (:func:`.bending.kernels.solve_points`), bit for bit those of :func:`.solve.find_equilibria`.
    Where a kernel reports a failure the whole grid is solved point by point."""
    from .bending import compiled as bc
    from .bending.solve import ONSET_TIE

    beta, adhesion, edge, nu = physics.bending, physics.adhesion, physics.edge, physics.poisson_ratio
    gammas, inverse = np.unique(g, return_inverse=True)
    gidx = np.broadcast_to(inverse.reshape(g.shape), shape).ravel()
    hflat = np.ascontiguousarray(np.broadcast_to(h, shape).ravel())
    curves = [bc.structure_arrays(float(x), beta, adhesion, edge, nu) for x in gammas]
    if any(a is None for a in curves):
        return _pointwise(g, h, shape, physics, fill, width)
    most = max((int(a[5][3]) for a in curves), default=1)  # at most one equilibrium per piece
    out = gk.empty_outputs(hflat.size, max(most, width or 0, 1), fill)
    kernels = bc._kernels()
    order = np.argsort(gidx, kind="stable")
    bounds = np.searchsorted(gidx[order], np.arange(gammas.size + 1))
    for j, (pieces, node_p, node_h, node_w, _, info, ctx) in enumerate(curves):
        points = order[bounds[j] : bounds[j + 1]]
        if kernels.solve_points(
            points,
            hflat,
            ctx,
            pieces,
            int(info[3]),
            node_p,
            node_h,
            node_w,
            ONSET_TIE,
            *(out[k] for k in FLOAT_FIELDS),
            out["stable"],
            out["contact"],
            out["n_total"],
            out["n_contact"],
            out["n_stable"],
        ):
            return _pointwise(g, h, shape, physics, fill, width)
    return out


def _solver_for(physics: Physics):
    """The grid solver of ``physics``: compiled for the membrane and for the sheet with bending."""
    return _membrane if physics.membrane else _bending


def solve(gamma, hinf, physics: Physics, *, fill: float = math.nan, width: int | None = None):
    """Validated broadcast inputs -> ``(outputs, shape)``: the flat arrays of every equilibrium.

    ``outputs`` has ``r_m, h_m, c, force, energy`` (``fill`` where absent), ``stable, contact``
    (False where absent), each of shape ``(points, branches)``, and ``n_total, n_contact,
    n_stable`` (int8); ``branches`` is at least ``width``.
    """
    g, h, shape = _inputs(gamma, hinf)
    return _solver_for(physics)(g, h, shape, physics, fill, width), shape


# --------------------------------------------------------------------------- public API
def equilibria_grid(gamma, hinf, *, adhesion=None, physics=None, dims=None):
    """All equilibria at every point of broadcast ``(gamma, hinf)`` arrays, as an xarray Dataset.

    Parameters
    ----------
    gamma, hinf : array_like
        Deformabilities ``Gamma`` in ``(0, GAMMA_MAX]`` and clamp heights ``H_inf`` in
        ``[HINF_MIN, HINF_MAX]`` (``eq:DimlessVars``), broadcast against each other: e.g.
        ``gamma[:, None]`` and ``hinf[None, :]`` for the grid of a regime map.
    adhesion : float, optional
        Shorthand for ``physics=Physics(adhesion=...)``: the work of adhesion ``W >= 0``.
    physics : Physics, optional
        The physics beyond ``(Gamma, H_inf)``; the film does not enter the statics.
    dims : sequence of str, optional
        Names of the point dimensions.  Default: ``("gamma", "hinf")`` when ``gamma`` is a column
        and ``hinf`` a row or 1-D (then both are index coordinates), else ``("point",)`` in 1-D and
        ``("dim_0", "dim_1", ...)`` otherwise (``gamma`` and ``hinf`` as coordinates on them).

    Returns
    -------
    xarray.Dataset
        ``r_m, h_m, c, force, energy, stable, contact`` on ``(*dims, "branch")``: the
        equilibria sorted by ``R_M`` (NaN and False beyond the count); ``n_total, n_contact,
        n_noncontact, n_stable`` (int8) on ``dims``; attrs: the statics' physics
        (:meth:`~elastocap.physics.Physics.as_dict`).  At every point the equilibria are those
        of :func:`~elastocap.statics.equilibria`.

    Examples
    --------
    >>> import numpy as np
    >>> ds = equilibria_grid(np.array([[1.0], [100.0]]), np.array([[2.0, 8.0]]))
    >>> ds.n_total.values.tolist()
    [[1, 1], [0, 3]]
    """
    import xarray as xr

    ph = statics_physics(physics, adhesion=adhesion)
    out, shape = solve(gamma, hinf, ph)
    g_in, h_in = np.asarray(gamma), np.asarray(hinf)
    width = max(1, int(out["n_total"].max())) if out["n_total"].size else 1
    if dims is None and len(shape) == 2 and g_in.shape == (shape[0], 1) and h_in.shape in ((1, shape[1]), (shape[1],)):
        dims = ("gamma", "hinf")
        coords = {
            "gamma": ("gamma", _real_array("gamma", g_in)[:, 0], {"long_name": "deformability Gamma"}),
            "hinf": ("hinf", _real_array("hinf", h_in).ravel(), {"long_name": "clamp height H_inf"}),
        }
    else:
        if dims is None:
            dims = ("point",) if len(shape) == 1 else tuple(f"dim_{k}" for k in range(len(shape)))
        dims = tuple(dims)
        if len(dims) != len(shape):
            raise ValueError(f"`dims` must name {len(shape)} dimension(s), got {dims!r}.")
        coords = {
            name: (dims, np.broadcast_to(_real_array(name, v), shape), {"long_name": text})
            for name, v, text in (("gamma", gamma, "deformability Gamma"), ("hinf", hinf, "clamp height H_inf"))
        }
    coords["branch"] = ("branch", np.arange(width), {"long_name": "equilibrium index, by increasing R_M"})
    full = (*dims, "branch")
    data = {
        key: (full, out[key][:, :width].reshape(*shape, width), {"long_name": _ATTRS[key], "absent": ABSENT})
        for key in (*FLOAT_FIELDS, *BOOL_FIELDS)
    }
    counts = {key: out[key].reshape(shape) for key in ("n_total", "n_contact", "n_stable")}
    counts["n_noncontact"] = (counts["n_total"] - counts["n_contact"]).astype(np.int8)
    for key, text in (
        ("n_total", "equilibria"),
        ("n_contact", "contacting equilibria"),
        ("n_noncontact", "non-contacting equilibria"),
        ("n_stable", "stable equilibria"),
    ):
        data[key] = (dims, counts[key], {"long_name": f"number of {text}"})
    attrs = {
        "description": "every static equilibrium with R_M < 1 (Butler et al. 2019, eq:RmTrans, "
        "eq:ContactCondition-eq:ContactVol)",
        **ph.as_dict(),
        "physics": str(ph),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def equilibria_batch(gamma, hinf, adhesion=None, *, physics=None, max_branches=None) -> dict:
    """All equilibria at the points ``(gamma[i], hinf[i])`` as a dict of flat arrays (for sweeps).

    Parameters
    ----------
    gamma, hinf : array_like
        Broadcast against each other and flattened (C order) into the points.
    adhesion, physics
        As for :func:`equilibria_grid`.
    max_branches : int, optional
        Number of equilibrium columns; default :data:`MAX_BRANCHES` (3 without adhesion, 5 with
        it), more only if a point has more equilibria.  A given value that a point exceeds is a
        ``ValueError``.

    Returns
    -------
    dict of str to numpy.ndarray
        One entry per point in each: ``n_equilibria``, ``n_contact``, ``n_noncontact``,
        ``n_stable`` (int8), ``flooded`` (bool: no equilibrium) and, for each column ``k``
        (equilibria sorted by ``R_M``), ``present_k`` (bool), ``r_m_k, h_m_k, c_k, force_k,
        energy_k`` (float, 0.0 where absent) and ``stable_k, contact_k`` (bool, False where
        absent).  No NaN: absence is ``present_k`` False (``k >= n_equilibria``).  The names are
        those of the ``equilibria`` sweep task's columns.

    Notes
    -----
    Imports numpy and numba only (no xarray).  Cost: ~3 us per point for points of distinct
    ``Gamma`` without adhesion, ~0.7 us per point on a grid (few distinct ``Gamma``); with
    adhesion each distinct ``Gamma`` adds its Python piece structure (~0.5 ms).  An invalid
    element refuses the whole call (``ValueError`` naming it).

    Examples
    --------
    >>> out = equilibria_batch([100.0, 1.0], [8.0, 2.0])
    >>> out["n_equilibria"].tolist(), out["present_2"].tolist(), out["stable_1"].tolist()
    ([3, 1], [True, False], [False, False])
    """
    ph = statics_physics(physics, adhesion=adhesion)
    default = MAX_BRANCHES["adhesive" if ph.adhesion else "sharp"]
    if max_branches is not None and (
        isinstance(max_branches, bool) or not isinstance(max_branches, int) or max_branches < 1
    ):
        raise ValueError(f"`max_branches` must be a positive integer, got {max_branches!r}.")
    out, _ = solve(gamma, hinf, ph, fill=0.0, width=max_branches or default)
    most = int(out["n_total"].max()) if out["n_total"].size else 0
    if max_branches is not None and most > max_branches:
        raise ValueError(f"a point has {most} equilibria, more than `max_branches` = {max_branches}.")
    width = max(max_branches or default, most)
    n = out["n_total"]
    res = {
        "n_equilibria": n,
        "n_contact": out["n_contact"],
        "n_noncontact": (n - out["n_contact"]).astype(np.int8),
        "n_stable": out["n_stable"],
        "flooded": n == 0,
    }
    for k in range(width):
        res[f"present_{k}"] = n > k
        for key in (*FLOAT_FIELDS, *BOOL_FIELDS):
            res[f"{key}_{k}"] = np.ascontiguousarray(out[key][:, k])
    return res
