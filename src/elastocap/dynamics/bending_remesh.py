"""Remeshing rules of the bending scheme: the sealed meniscus layer and the peeling front.

With a film (:class:`~elastocap.contact.ContactModel`) a sheet that seals the drop at its rim has
two thin regions that the membrane's rules (:mod:`.remesh`) size wrongly:

* **The sealed meniscus.**  The membrane bends from the film to the dry slope in a layer
  ``~H_M/|H'|`` (a few hundredths of ``eps``), which :func:`.remesh.seal_mesh` resolves with last
  cells ``~eps/90``.  A sheet cannot bend that sharply: it leaves the film over the length where
  bending balances the meniscus suction, ``(beta/Gamma) H/l^4 ~ 2/H_M``, i.e.

      l_seal = (beta H_M^2 / (2 Gamma))^(1/4)        (:func:`seal_layer`; 5e-4 at Gamma = 1000,
                                                      beta = 1e-4, H_M = 1.2e-3).

  Cells 50 times finer than that are not only wasted: the kinematic coupling of the meniscus
  grows like ``h^-5`` with the last cell ``h`` (the fourth-order pressure, then ``dP/dR`` over
  the last half cell), and its nonlinearity stalls the simplified Newton iteration: measured at
  Gamma = 1000, H_inf = 5, beta = 1e-4, continuing the sealed state at t = 22 for 0.3, 374 Newton
  failures in 346 steps with the membrane's seal grading (last cells 1.1e-5), none in 96 steps
  with last cells 1e-4, the force 4e-4 apart.  :func:`bending_seal_mesh` grades the meniscus to
  ``BENDING_SEAL_CELLS`` cells per ``l_seal`` over ``BENDING_SEAL_SPREAD l_seal`` instead, with
  the membrane's rules for when the meniscus has sealed and reopened.
* **The peeling front.**  The sealed liquid sits in a central blister whose edge advances over
  the film (the peeling of Lister, Peng & Neufeld, Phys. Rev. Lett. 2013); with bending the
  sheet meets the film there in a tip region of length ``l_p = sqrt(h_f/kappa)`` (``h_f`` the
  film ahead, ``kappa`` the sheet's curvature behind the tip), ~3e-3 here, which the default
  mesh leaves in cells of 4e-3 to 1e-2.  :func:`front_mesh` centres a Gaussian refinement on the
  front (``FRONT_CELLS`` cells per ``l_p``, width ``FRONT_SPREAD l_p``) and re-centres it when
  the front has moved ``FRONT_SHIFT`` widths.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .mesh import MENISCUS_REFINEMENT, MENISCUS_WIDTH, Mesh, _necks
from .remesh import UNSEAL_LEVEL
from .start import NECK_REFINEMENT, NECK_WIDTH

__all__ = [
    "seal_layer",
    "bending_seal_mesh",
    "peeling_front",
    "front_mesh",
    "BENDING_SEAL_CELLS",
    "BENDING_SEAL_LEVEL",
    "SEALED_HEIGHT",
    "BENDING_SEAL_SPREAD",
    "FRONT_LEVEL",
    "FRONT_CELLS",
    "FRONT_SPREAD",
    "FRONT_SHIFT",
]

#: cells per seal layer l_seal at the meniscus of a sealed sheet
BENDING_SEAL_CELLS = 10.0
#: the sealed meniscus height in film thicknesses that sizes the seal layer (measured 1.15-1.16
#: eps for the sheet, as for the membrane, at Gamma = 1000, H_inf = 5)
SEALED_HEIGHT = 1.15
#: the sheet comes down onto the film so fast that the grading must change before it arrives:
#: regrade once a gap at the meniscus is below this many film thicknesses (with the membrane's
#: 3, the gap at the meniscus dipped to 0.88 eps on the default grading before the regrade;
#: with 10, to 1.0 eps)
BENDING_SEAL_LEVEL = 10.0
#: e-folding width of the sealed meniscus grading, in seal layers
BENDING_SEAL_SPREAD = 4.0
#: the peeling front is where the gap, going out from the blister, first falls below this many
#: film thicknesses onto a film that continues for at least three cells
FRONT_LEVEL = 3.0
#: cells per tip length l_p at the peeling front
FRONT_CELLS = 8.0
#: Gaussian width of the front refinement, in tip lengths
FRONT_SPREAD = 6.0
#: re-centre the refinement when the front has moved this many Gaussian widths from its centre
FRONT_SHIFT = 0.75
#: at most this share of the cells goes to the front refinement
FRONT_SHARE = 0.3


def seal_layer(beta: float, gamma: float, film: float) -> float:
    """``l_seal = (beta H^2 / (2 Gamma))^(1/4)`` at the sealed height ``H = SEALED_HEIGHT eps``."""
    h = SEALED_HEIGHT * float(film)
    return (beta * h * h / (2.0 * gamma)) ** 0.25


def _grading(n, cell, width, bumps):
    """Meniscus refinement giving cells ``cell`` wide at ``xi = 1`` with e-folding ``width``."""
    w_eff = width * (1.0 - math.exp(-1.0 / width))
    extra = sum(f * w * math.sqrt(2.0 * math.pi) for _, w, f in bumps)
    denom = (n - 0.5) * cell - w_eff
    if denom <= 0.2 * (n - 0.5) * cell:  # too few cells for the layer: give it most of them
        denom = 0.2 * (n - 0.5) * cell
    return max((1.0 - w_eff + extra) / denom, MENISCUS_REFINEMENT)


def bending_seal_mesh(mesh: Mesh, heights, h_m: float, film: float, layer: float) -> Mesh | None:
    """Mesh for a sealed (or reopened) meniscus of a sheet, or ``None``: keep the mesh.

    ``layer`` is the seal layer ``l_seal / R_M`` in ``xi``.  Sealing when ``h_m < UNSEAL_LEVEL
    eps`` and ``h_m`` or a gap within the layer's grading width of ``xi = 1`` is below
    ``BENDING_SEAL_LEVEL eps`` (as :func:`.remesh.seal_mesh`, earlier); reopened when they all
    exceed ``UNSEAL_LEVEL eps`` within the sealed grading's width (the default grading returns).
    """
    if not film > 0.0:
        return None
    spec = dict(mesh.spec or {})
    sealed = spec.get("refinement", MENISCUS_REFINEMENT) > 1.5 * MENISCUS_REFINEMENT
    # a sealed grading is judged on its own layer (the seal layer grows with H_M once reopened)
    width = float(spec.get("width", MENISCUS_WIDTH)) if sealed else BENDING_SEAL_SPREAD * layer
    heights = np.asarray(heights, dtype=float)
    near = heights[mesh.nodes >= 1.0 - max(width, 1.0 - mesh.nodes[-1])]
    lowest = min(float(h_m), float(near.min()) if near.size else np.inf)
    if not sealed and lowest < BENDING_SEAL_LEVEL * film and h_m < UNSEAL_LEVEL * film:
        refinement = _grading(mesh.n, layer / BENDING_SEAL_CELLS, width, _necks(spec.get("neck")))
        return Mesh.graded(mesh.n, refinement=refinement, width=width, neck=spec.get("neck"), smooth=True)
    if sealed and lowest > UNSEAL_LEVEL * film:
        return Mesh.graded(
            mesh.n, refinement=MENISCUS_REFINEMENT, width=MENISCUS_WIDTH, neck=spec.get("neck"), smooth=True
        )
    return None


def peeling_front(mesh: Mesh, heights, film: float, r_m: float):
    """``(xi_f, l_p)`` of the blister's peeling front, or ``None`` if there is none.

    ``xi_f``: where the gap, going out from the centre, first falls below ``FRONT_LEVEL eps``
    (linear interpolation between nodes), the film continuing over the next three cells;
    ``l_p = sqrt(h_f/kappa)`` with ``h_f`` the thinnest gap of the next ten cells and ``kappa``
    the largest curvature ``H''`` of the sheet over the cells where it is below ``30 eps``.
    Looked for after every step: compiled (:func:`_front`; ~50 us in numpy on 80 cells, measured,
    a third of a map run's step).
    """
    if not film > 0.0:
        return None
    H = np.ascontiguousarray(heights, dtype=float)
    xf, l_p = _front(H, mesh.nodes, FRONT_LEVEL * float(film), float(film), float(r_m))
    return None if xf != xf else (float(xf), float(l_p))


@njit(cache=True, error_model="numpy")
def _front(H, x, level, film, r_m):
    """:func:`peeling_front`'s search (the arithmetic of its former numpy form, element by
    element): ``(xi_f, l_p)``, NaNs if there is no front."""
    n = H.shape[0]
    none = (math.nan, math.nan)
    if H[0] < 10.0 * level:
        return none
    i = -1
    for k in range(n):
        if H[k] < level:
            i = k
            break
    if i < 2 or i + 3 > n:
        return none
    for k in range(i, i + 3):
        if H[k] >= level:
            return none
    xf = x[i - 1] + (H[i - 1] - level) / (H[i - 1] - H[i]) * (x[i] - x[i - 1])
    lo = i - 1
    while lo > 1 and H[lo - 1] < 30.0 * film:
        lo -= 1
    kappa = -math.inf
    for j in range(max(lo, 1), min(i + 3, n - 1)):
        r0, r1, r2 = x[j - 1] * r_m, x[j] * r_m, x[j + 1] * r_m
        curvature = 2.0 * ((H[j + 1] - H[j]) / (r2 - r1) - (H[j] - H[j - 1]) / (r1 - r0)) / (r2 - r0)
        if curvature > kappa or curvature != curvature:
            kappa = curvature
    if kappa == -math.inf:
        kappa = 0.0
    h_f = math.inf
    for k in range(i, min(i + 10, n)):
        if H[k] < h_f or H[k] != H[k]:
            h_f = H[k]
    if not kappa > 0.0:
        return none
    return xf, math.sqrt(h_f / kappa)


def front_mesh(mesh: Mesh, heights, film: float, r_m: float) -> Mesh | None:
    """Mesh with the peeling front refined (module docstring), or ``None`` if it already is (or
    there is no front).  The default mesh's dimple-neck band is kept, refinements within three
    widths of the front are replaced."""
    found = peeling_front(mesh, heights, film, r_m)
    if found is None:
        return None
    xf, l_p = found
    w0 = FRONT_SPREAD * l_p / r_m
    spec = dict(mesh.spec or {})
    old = _necks(spec.get("neck"))
    background = [nk for nk in old if nk[1] == NECK_WIDTH and nk[2] == NECK_REFINEMENT]
    adaptive = [nk for nk in old if nk not in background]
    near = [nk for nk in adaptive if abs(nk[0] - xf) < 3.0 * max(nk[1], w0)]
    if any(abs(x0 - xf) < FRONT_SHIFT * w and 2.0 / 3.0 < w / w0 < 1.5 for x0, w, _ in near):
        return None
    keep = background + [nk for nk in adaptive if nk not in near]
    n = mesh.n
    ref, width = spec.get("refinement", MENISCUS_REFINEMENT), spec.get("width", MENISCUS_WIDTH)
    cell = l_p / (FRONT_CELLS * r_m)
    share = math.sqrt(2.0 * math.pi) * w0 / cell  # cells the bump would take
    if share > FRONT_SHARE * n:
        cell *= share / (FRONT_SHARE * n)
    base = (
        1.0
        + (ref - 1.0) * width * (1.0 - math.exp(-1.0 / width))
        + sum(f * w * math.sqrt(2.0 * math.pi) for _, w, f in keep)
    )
    there = (
        1.0
        + (ref - 1.0) * math.exp((xf - 1.0) / width)
        + sum(f * math.exp(-0.5 * ((xf - x0) / w) ** 2) for x0, w, f in keep)
    )
    denom = (n - 0.5) * cell - w0 * math.sqrt(2.0 * math.pi)
    fac = max((base - (n - 0.5) * cell * there) / denom, 0.0)
    return Mesh.graded(n, refinement=ref, width=width, neck=[*keep, (xf, w0, fac)], smooth=True)


# a damaged cache entry is recompiled, and an entry compiled from other kernel source is stale
from .._numba_cache import recover_damaged_entries  # noqa: E402

recover_damaged_entries(globals())
