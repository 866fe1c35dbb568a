"""Adaptive refinement at a closing neck, with a conservative, positive remap.

A gap that closes (the dimple neck of ``eq:DimpleScaling``, or a transient neck next to the
meniscus at large Gamma) narrows like ``X_* ~ t^(-1/4)``; on a fixed mesh it ends up a couple of
cells wide and then closes spuriously in finite time.  :func:`neck_mesh` detects an
under-resolved neck in a state and returns a new :class:`~.mesh.Mesh` (same number of cells,
same meniscus grading) with a Gaussian refinement centred on it; :func:`remap` transfers the
node values by monotone (PCHIP) interpolation and rescales them so that the volume is unchanged
to round-off; the values stay positive.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import PchipInterpolator

from .mesh import Mesh, _necks

__all__ = ["neck_mesh", "remap", "NECK_CELLS", "NECK_DEPTH", "MAX_REMESHES"]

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


def _neck(alpha, a_m):
    """Index and half-width (in cells, and as xi-interval bounds) of the deepest minimum."""
    k = int(np.argmin(alpha))
    a_min = alpha[k]
    if a_min > NECK_DEPTH * a_m or k == 0:
        return None
    lo = k
    while lo > 0 and alpha[lo - 1] < 2 * a_min:
        lo -= 1
    hi = k
    while hi < alpha.size - 1 and alpha[hi + 1] < 2 * a_min:
        hi += 1
    return k, lo, hi


def neck_mesh(mesh: Mesh, alpha, a_m) -> Mesh | None:
    """A refined mesh if the state ``alpha`` (cell values, meniscus value ``a_m``) has an
    under-resolved neck, else ``None``."""
    found = _neck(np.asarray(alpha), a_m)
    if found is None:
        return None
    k, lo, hi = found
    if hi - lo + 1 >= NECK_CELLS:
        return None
    x = mesh.nodes
    # half-width: from the neck node to where H reaches 2 H_min (interpolated one cell further)
    left = x[max(lo - 1, 0)]
    right = x[min(hi + 1, mesh.n - 1)] if hi + 1 < mesh.n else 1.0
    half = max(0.5 * (right - left), 1e-6)
    spec = dict(mesh.spec or {})
    ref, width = spec.get("refinement", 3.0), spec.get("width", 0.06)
    base = 1.0 + (ref - 1.0) * width * (1.0 - math.exp(-1.0 / width))
    w0 = NECK_SPREAD * half
    target = NECK_TARGET_CELLS / (2.0 * half)  # cells per unit xi wanted at the neck
    n = mesh.n
    denom = n - target * w0 * math.sqrt(2.0 * math.pi)
    if denom <= 0:
        return None  # the neck is too narrow for this number of cells
    others = [nk for nk in _necks(spec.get("neck"))
              if abs(nk[0] - x[k]) > 2.0 * max(nk[1], w0)][-(MAX_NECKS - 1):]
    base += sum(f * w * math.sqrt(2.0 * math.pi) for _, w, f in others)
    fac = max((target * base - n) / denom, 0.0)
    return Mesh.graded(n, refinement=ref, width=width, neck=[*others, (float(x[k]), w0, fac)])


def remap(old: Mesh, alpha, new: Mesh, a_m: float | None = None) -> np.ndarray:
    """Conservative, positivity-preserving transfer of the state from ``old`` to ``new``.

    The scheme reads cell values as node values (to second order), so the node values are
    interpolated monotonically (PCHIP through the old nodes and, if given, the meniscus value
    ``a_m`` at xi = 1) and then rescaled by the factor that restores the volume exactly.
    Transferring cell *averages* instead would shift the node values by O(h^2 H'') where the
    meniscus curvature 2 Gamma / H_M is large, a visible jump in the force.
    """
    x = old.nodes
    y = np.asarray(alpha, dtype=float)
    if a_m is not None and a_m > 0:
        x, y = np.concatenate([x, [1.0]]), np.concatenate([y, [a_m]])
    out = PchipInterpolator(x, y, extrapolate=True)(new.nodes)
    out = np.maximum(out, np.min(y) * 0.5)
    return out * ((old.areas @ np.asarray(alpha)) / (new.areas @ out))
