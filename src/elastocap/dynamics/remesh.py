"""Adaptive refinement at a closing neck, with a conservative, positive remap.

A gap that closes (the dimple neck of ``eq:DimpleScaling``, or a transient neck next to the
meniscus at large Gamma) narrows like ``X_* ~ t^(-1/4)``; on a fixed mesh it ends up a couple of
cells wide and then closes spuriously in finite time.  :func:`neck_mesh` detects an
under-resolved neck in a state and returns a new :class:`~.mesh.Mesh` (same number of cells,
same meniscus grading) with a Gaussian refinement centred on it; :func:`remap` transfers the
node values by monotone (PCHIP) interpolation and rescales them so that the volume is unchanged
to round-off; the values stay positive.

:func:`follow_mesh` is the neck-*following* variant used at scheduled times by the solver
(``adapt="follow"``, :mod:`.solver`): it re-centres a narrow Gaussian refinement on the
current neck and sizes it from the measured neck half-width, so the neck keeps about
:data:`FOLLOW_CELLS` cells across it however narrow it gets (``X_* ~ t^(-1/4)``), while broad
refinements of the mesh (the default mesh's neck band) are kept as a background.

:func:`seal_mesh` handles the other thin region of a run with a film
(:class:`~elastocap.contact.ContactModel`): when the meniscus comes down onto the film at large
Gamma (the seal, ``docs/film.md``), the membrane bends from the film to the dry slope in an edge
layer ``~H_M/|H'|``, a few hundredths of the film thickness wide in ``xi``.  On the default
meniscus grading the last cell is far wider, the ghost-node meniscus height comes out 7-55 times
too large, the meniscus suction too weak and the sealed stage several times too long
(reopening at t = 96 instead of 28 at Gamma = 1000, H_inf = 5, eps = 1e-3).  Once a gap next
to the meniscus reaches the film, the meniscus grading is replaced by one whose last cells are
about ``eps/90`` wide (:data:`SEAL_REFINEMENT`, :data:`SEAL_WIDTH`); the neck refinements stay.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from scipy.interpolate import PchipInterpolator

from .mesh import MENISCUS_REFINEMENT, MENISCUS_WIDTH, Mesh, _necks, bump_factor

__all__ = [
    "neck_mesh",
    "follow_mesh",
    "seal_mesh",
    "neck_half_width",
    "remap",
    "NECK_CELLS",
    "NECK_DEPTH",
    "MAX_REMESHES",
    "FOLLOW_CELLS",
    "SEAL_LEVEL",
    "SEAL_REFINEMENT",
    "SEAL_WIDTH",
]

#: a neck is resolved when the region where H < 2 H_min spans at least this many cells
NECK_CELLS = 6
#: ... and after refinement it should span this many
NECK_TARGET_CELLS = 24
#: only minima deeper than this fraction of the meniscus height count as necks
NECK_DEPTH = 0.1
#: Gaussian width of the refinement in units of the neck half-width
NECK_SPREAD = 4.0
#: refined necks kept at once (older, distant ones are dropped first)
MAX_NECKS = 3
#: cap on remeshings per run
MAX_REMESHES = 60
#: neck-following refinement: cells wanted across the neck (the region where H < 2 H_min), as
#: a fraction of the number of cells (a fixed fraction keeps meshes n, 2n, 4n one family)
FOLLOW_FRACTION = 1.0 / 16.0
#: ... but at least this many
FOLLOW_CELLS = 8
#: Gaussian width of the following refinement in units of the neck half-width
FOLLOW_SPREAD = 2.0
#: existing refinements at least this wide (in xi) are kept as background (the default mesh's
#: neck band, which also resolves the shoulders of the neck: with it the force error stays a
#: clean O(h^2); without it the error ratio between n and 2n cells is 3.6 instead of 4)
FOLLOW_BACKGROUND = 0.02


#: the meniscus has sealed when a gap within the meniscus layer is below this many film thicknesses
SEAL_LEVEL = 3.0
#: meniscus grading of a sealed run: cell density at ``xi = 1`` relative to the centre, times
#: ``1e-3 / eps`` (last cells ~eps/90 wide), over a layer ``SEAL_WIDTH eps`` wide in ``xi``;
#: with it the reopening time at Gamma = 1000, H_inf = 5 is 27.8, 28.0, 28.4 on three such
#: meshes (``benchmarks/film.py``, section seal)
SEAL_REFINEMENT = 1350.0
SEAL_WIDTH = 2.0
#: ... and has reopened when the meniscus height and every gap in that layer exceed this many
#: film thicknesses: the grading goes back to the default (its cells serve the dimple neck)
UNSEAL_LEVEL = 30.0


def seal_mesh(mesh: Mesh, heights, h_m: float, film: float, keep_sealed: bool = False) -> Mesh | None:
    """Mesh (same ``n``, same neck refinements) for a meniscus that has sealed or reopened.

    ``heights`` are the cell gaps and ``h_m`` the meniscus height of the current state,
    ``film`` the film thickness ``eps`` (0: the sharp model, never).  A mesh with the default
    meniscus grading gets the sealed grading once ``h_m`` is below ``UNSEAL_LEVEL eps`` and
    ``h_m`` or a gap within ``SEAL_WIDTH eps`` of ``xi = 1`` (at least the last cell) is below
    ``SEAL_LEVEL eps``; a mesh with the sealed grading gets the default grading back once ``h_m``
    and every gap within ``SEAL_WIDTH eps`` of ``xi = 1`` exceed ``UNSEAL_LEVEL eps``.  The
    hysteresis in ``h_m`` keeps the film ring that the reopened meniscus leaves behind (next to
    the meniscus, slowly moving inward) from sealing the run again.  ``None``: keep the mesh.

    ``keep_sealed``: never go back to the default grading.  The closure asks for it while the
    edge of an adhered region is followed (:mod:`.edge_remesh`): that edge recedes from the
    meniscus only slowly (1 - xi = 4.7e-3 at t = 1e4, Gamma = 1000, W = 0.5), and the transfer
    onto the default grading at t ~ 1e3 was a transient the step could not follow at rtol = 1e-8
    (W = 1, eps = 2e-3: failed at t = 2421).
    """
    if not film > 0.0:
        return None
    spec = mesh.spec or {}
    refinement = SEAL_REFINEMENT * 1e-3 / film
    sealed = spec.get("refinement", 0.0) >= refinement
    if sealed and keep_sealed:
        return None
    # h_m alone decides most steps: lowest <= h_m (asked at every accepted step)
    if (h_m >= UNSEAL_LEVEL * film) if not sealed else not (h_m > UNSEAL_LEVEL * film):
        return None
    width = SEAL_WIDTH * film
    heights = np.asarray(heights, dtype=float)
    first = np.searchsorted(mesh.nodes, 1.0 - max(width, 1.0 - mesh.nodes[-1]))  # nodes ascend
    lowest = min(float(h_m), float(heights[first:].min()) if first < heights.size else np.inf)
    smooth = bool(spec.get("smooth", False))  # the bending scheme's exact map (Mesh.graded)
    if not sealed and lowest < SEAL_LEVEL * film:
        return Mesh.graded(
            mesh.n, refinement=refinement, width=width, neck=spec.get("neck"), smooth=smooth, edge=spec.get("edge")
        )
    if sealed and lowest > UNSEAL_LEVEL * film:
        return Mesh.graded(
            mesh.n,
            refinement=MENISCUS_REFINEMENT,
            width=MENISCUS_WIDTH,
            neck=spec.get("neck"),
            smooth=smooth,
            edge=spec.get("edge"),
        )
    return None


@njit(cache=True)
def _neck_bounds(alpha, a_m, depth):
    """``(k, lo, hi)`` of :func:`_neck`, ``k = -1`` for no neck (compiled: the solver asks at
    every accepted step, and the walk over a wide neck was ~20 us in Python)."""
    k = 0
    for i in range(1, alpha.shape[0]):
        if alpha[i] < alpha[k]:
            k = i
    a_min = alpha[k]
    if a_min > depth * a_m or k == 0:
        return -1, 0, 0
    lo = k
    while lo > 0 and alpha[lo - 1] < 2 * a_min:
        lo -= 1
    hi = k
    while hi < alpha.shape[0] - 1 and alpha[hi + 1] < 2 * a_min:
        hi += 1
    return k, lo, hi


def _neck(alpha, a_m):
    """Index and half-width (in cells, and as xi-interval bounds) of the deepest minimum."""
    k, lo, hi = _neck_bounds(np.ascontiguousarray(alpha, dtype=float), float(a_m), NECK_DEPTH)
    return None if k < 0 else (int(k), int(lo), int(hi))


def neck_mesh(mesh: Mesh, alpha, a_m) -> Mesh | None:
    """A refined mesh if the state ``alpha`` (cell values, meniscus value ``a_m``) has an
    under-resolved neck, else ``None``."""
    found = _neck(np.asarray(alpha), a_m)
    if found is None:
        return None
    k, lo, hi = found
    if hi - lo + 1 >= NECK_CELLS:
        return None
    return _refine_at(mesh, found, NECK_TARGET_CELLS, keep_broad=False)


def neck_half_width(mesh: Mesh, alpha, found=None) -> float:
    """Half-width in xi of the region where ``alpha < 2 alpha_min`` around the deepest minimum.

    The two crossings of ``2 alpha_min`` are located by linear interpolation between nodes,
    so the width varies continuously with the state and the mesh (unlike a cell count).
    """
    alpha = np.asarray(alpha, dtype=float)
    if found is None:
        found = _neck(alpha, np.inf)
    k, lo, hi = found
    x, level = mesh.nodes, 2.0 * alpha[k]
    if lo > 0:
        a0, a1 = alpha[lo - 1], alpha[lo]
        left = x[lo - 1] + (a0 - level) / (a0 - a1) * (x[lo] - x[lo - 1])
    else:
        left = 0.0
    if hi < mesh.n - 1:
        a0, a1 = alpha[hi], alpha[hi + 1]
        right = x[hi] + (level - a0) / (a1 - a0) * (x[hi + 1] - x[hi])
    else:
        right = 1.0
    return max(0.5 * (right - left), 1e-7)


def follow_mesh(mesh: Mesh, alpha, a_m, cells: int | None = None) -> Mesh | None:
    """Mesh (same ``n``) whose refinement follows the current neck, or ``None`` if no neck.

    A Gaussian of width ``FOLLOW_SPREAD`` times the neck half-width (:func:`neck_half_width`) is
    centred on the neck node and scaled so that about ``cells`` cells (default
    ``max(FOLLOW_CELLS, FOLLOW_FRACTION n)``) span the neck; narrower
    refinements from earlier calls are dropped, broad refinements
    (width >= ``FOLLOW_BACKGROUND``) stay.  Called at fixed times, the resulting meshes of runs with
    ``n`` and ``2 n`` cells are the same smooth family, which keeps the error a smooth function
    of the cell size (Richardson extrapolation stays valid, :mod:`elastocap.asymptotics.compare`).
    """
    found = _neck(np.asarray(alpha), a_m)
    if found is None:
        return None
    if cells is None:
        cells = max(FOLLOW_CELLS, int(round(FOLLOW_FRACTION * mesh.n)))
    return _refine_at(mesh, found, cells, keep_broad=True, alpha=alpha, spread=FOLLOW_SPREAD)


def _refine_at(mesh, found, target_cells, *, keep_broad, alpha=None, spread=NECK_SPREAD):
    """Mesh with a Gaussian refinement at the neck ``found`` = (k, lo, hi)."""
    k, lo, hi = found
    x = mesh.nodes
    if alpha is not None:
        half = neck_half_width(mesh, alpha, found)
    else:
        # half-width: from the neck node to where H reaches 2 H_min (one cell further)
        left = x[max(lo - 1, 0)]
        right = x[min(hi + 1, mesh.n - 1)] if hi + 1 < mesh.n else 1.0
        half = max(0.5 * (right - left), 1e-6)
    spec = dict(mesh.spec or {})
    ref, width = spec.get("refinement", 3.0), spec.get("width", 0.06)
    w0 = spread * half
    target = target_cells / (2.0 * half)  # cells per unit xi wanted at the neck
    n = mesh.n
    old = _necks(spec.get("neck"))
    if keep_broad:
        others = [nk for nk in old if abs(nk[0] - x[k]) > 2.0 * max(nk[1], w0) or nk[1] >= FOLLOW_BACKGROUND][
            -(MAX_NECKS - 1) :
        ]
    else:
        others = [nk for nk in old if abs(nk[0] - x[k]) > 2.0 * max(nk[1], w0)][-(MAX_NECKS - 1) :]
    # the density of the other refinements at the neck adds to what the new Gaussian must supply
    fac = bump_factor(n, ref, width, others, float(x[k]), w0, target)
    if fac is None:
        return None  # the neck is too narrow for this number of cells
    return Mesh.graded(
        n,
        refinement=ref,
        width=width,
        neck=[*others, (float(x[k]), w0, fac)],
        smooth=bool(spec.get("smooth", False)),
        edge=spec.get("edge"),
    )


def remap(old: Mesh, alpha, new: Mesh, a_m: float | None = None, soft: bool = False) -> np.ndarray:
    """Conservative, positivity-preserving transfer of the state from ``old`` to ``new``.

    The scheme reads cell values as node values (to second order), so the node values are
    interpolated monotonically (PCHIP through the old nodes and, if given, the meniscus value
    ``a_m`` at xi = 1; onto a smooth mesh of the bending scheme, ``spec["smooth"]``, by a quintic
    spline of ``log alpha``) and then rescaled by the factor that restores the volume exactly.
    Transferring cell *averages* instead would shift the node values by O(h^2 H'') where the
    meniscus curvature 2 Gamma / H_M is large, a visible jump in the force.

    ``soft``: restore the volume by adding to the values in the widest cells (weights
    ``alpha (h/h_max)^4``) instead of rescaling every value, when that keeps them positive.  For
    a remesh that only moves a narrow refinement (:mod:`.edge_remesh`) the volume defect is a
    few 1e-6, and rescaling every gap by it disturbs the finest, stiffest cells: measured at
    Gamma = 1000, W = 1, eps = 2e-3 on 1280 cells, a relative change of 3e-6 in gaps of ~9 eps in
    cells 4e-6 wide gave rates of ~250 against 1e-3, a transient the step could not follow at
    t = 8760 (the step fell below the float spacing of t).
    """
    x = old.nodes
    y = np.asarray(alpha, dtype=float)
    if a_m is not None and a_m > 0:
        x, y = np.concatenate([x, [1.0]]), np.concatenate([y, [a_m]])
    if (new.spec or {}).get("smooth") and np.all(y > 0.0):
        out = _smooth_remap(x, y, new.nodes)
    else:
        out = PchipInterpolator(x, y, extrapolate=True)(new.nodes)
    out = np.maximum(out, np.min(y) * 0.5)
    volume = old.areas @ np.asarray(alpha)
    if soft:
        h = np.diff(new.faces)
        weights = out * (h / h.max()) ** 4
        corrected = out + (volume - new.areas @ out) / (new.areas @ weights) * weights
        if np.all(corrected > 0.0):
            return corrected
    return out * (volume / (new.areas @ out))


def _smooth_remap(x, y, at):
    """Quintic interpolating spline of ``log y`` (positive, C^4): the transfer onto the smooth
    meshes of the bending scheme, whose fourth-order pressure turns the kinks of a C^1 (PCHIP)
    transfer into a stiff layer at every node; measured at Gamma = 1000, H_inf = 5, beta = 1e-4,
    a remesh at t = 168 then needed first steps below the float spacing of t."""
    from scipy.interpolate import make_interp_spline

    return np.exp(make_interp_spline(x, np.log(y), k=5)(at))


# a damaged cache entry is recompiled, and an entry compiled from other kernel source is stale
from .._numba_cache import recover_damaged_entries  # noqa: E402

recover_damaged_entries(globals())
