"""A refinement that follows the edge of the adhered region (solid-solid adhesion with a film).

With adhesion ``W > 0`` the membrane leaves the film at the slope ``sqrt(2 Gamma W)``
(Young-Dupre, :attr:`~elastocap.contact.ContactModel.contact_slope_squared_over_gamma`), so the
edge of the region lying on the film is a layer about ``eps / sqrt(2 Gamma W)`` wide in ``R``
(3e-5 at Gamma = 1000, W = 0.5, eps = 1e-3).  After a touchdown reopens, the outer edge of that
region -- the last point where the gap leaves the film before the meniscus -- recedes from
the meniscus slowly (Gamma = 1000, H_inf = 5, W = 0.5: ``1 - xi`` from 1.4e-4 at t = 40 to
4.7e-3 at t = 1e4), out of the sealed meniscus grading (:func:`.remesh.seal_mesh`) into cells
up to 70 times the layer; there it advances by snapping a cell at a time and the force at
t = 1e4 depends on the mesh by 10-20 % (``docs/film.md``).

:func:`edge_mesh` finds that edge (:func:`adhered_edge`) and puts a Gaussian refinement on it
(``Mesh.graded(edge=...)``): ``EDGE_SPREAD`` layer widths wide, with ``EDGE_FRACTION n`` cells
across one layer width (a fixed fraction of the cells, so that meshes of ``n``, ``2n``, ``4n``
cells are one family and the error shrinks with ``n``); it is re-centred when the edge has
moved by ``EDGE_RECENTRE`` of its width, and dropped when the edge is gone (the film reaches
the meniscus again: the sealed grading takes over).  Without adhesion it never acts.
"""

from __future__ import annotations

import math

import numpy as np

from .mesh import Mesh, _necks, bump_factor

__all__ = [
    "adhered_edge",
    "edge_layer_width",
    "edge_mesh",
    "EDGE_LEVEL",
    "EDGE_SPREAD",
    "EDGE_FRACTION",
    "EDGE_RECENTRE",
]

#: the edge is where the gap rises through this many film thicknesses (the film under adhesion
#: lies at 1.0-1.7 eps, the seal criterion :data:`.remesh.SEAL_LEVEL` is the same level)
EDGE_LEVEL = 3.0
#: Gaussian width (standard deviation) of the refinement, in layer widths ``eps/sqrt(2 Gamma W)``
EDGE_SPREAD = 6.0
#: cells across one layer width at the edge, as a fraction of the number of cells
EDGE_FRACTION = 1.0 / 100.0
#: re-centre once the edge is this fraction of the Gaussian width away from its centre
EDGE_RECENTRE = 0.5
#: ... or the layer width (which moves with R_M and Gamma) differs from the one it was sized for
#: by more than this factor
EDGE_RESIZE = 1.25
#: an edge in cells at most this factor wider than wanted needs no refinement (the sealed
#: meniscus grading resolves an edge just inside the meniscus)
EDGE_SLACK = 1.5


def edge_layer_width(film: float, adhesion: float, gamma: float, r_m: float) -> float:
    """Width in ``xi`` of the edge layer, ``eps / (sqrt(2 Gamma W) R_M)``."""
    return film / (math.sqrt(2.0 * gamma * adhesion) * r_m)


def adhered_edge(mesh: Mesh, heights, film: float) -> float | None:
    """``xi`` of the outer edge of the adhered region, or ``None``.

    The edge is the last crossing of ``EDGE_LEVEL eps`` going out from the last node below it,
    located by linear interpolation between the nodes (continuous in the state).  ``None`` when
    no gap is below that level or when the last node is (the film reaches the meniscus: the
    drop is sealed, not reopened).
    """
    heights = np.asarray(heights, dtype=float)
    level = EDGE_LEVEL * film
    below = np.flatnonzero(heights < level)
    if below.size == 0 or below[-1] == heights.size - 1:
        return None
    j = int(below[-1])
    x, h0, h1 = mesh.nodes, heights[j], heights[j + 1]
    return float(x[j] + (level - h0) / (h1 - h0) * (x[j + 1] - x[j]))


def edge_mesh(mesh: Mesh, heights, film: float, adhesion: float, gamma: float, r_m: float, onto=None):
    """The mesh to move to with the edge refinement where the adhered edge of ``heights`` is.

    ``mesh`` is the mesh of ``heights`` (cell gaps), ``onto`` the mesh the run would otherwise
    move to (a new meniscus grading from :func:`.remesh.seal_mesh`; ``None``: stay on ``mesh``).
    Returns that mesh with its edge refinement added, moved, resized or removed, or ``onto`` when
    it needs none of that (``None``: keep ``mesh``).  Without a film and adhesion it returns
    ``onto``.  (While an edge is followed the closure keeps the sealed meniscus grading:
    ``seal_mesh(keep_sealed=True)``.)
    """
    if not (film > 0.0 and adhesion > 0.0):
        return onto
    changed = _edge_change(mesh, heights, film, adhesion, gamma, r_m, mesh if onto is None else onto)
    return onto if changed is None else changed


def _edge_change(mesh, heights, film, adhesion, gamma, r_m, onto):
    """``onto`` with its edge refinement placed for ``heights`` (on ``mesh``), or ``None``."""
    spec = dict(onto.spec or {})
    old = spec.get("edge")
    edge = adhered_edge(mesh, heights, film)
    if edge is None:
        return _with_edge(onto, None) if old is not None else None
    layer = edge_layer_width(film, adhesion, gamma, r_m)
    width = EDGE_SPREAD * layer
    cell = layer / max(EDGE_FRACTION * onto.n, 1.0)  # the cell width wanted at the edge
    if old is not None:
        x0, w0, f0 = old
        if 1.0 / EDGE_RESIZE < w0 / width < EDGE_RESIZE:
            if abs(edge - x0) < EDGE_RECENTRE * w0:
                return None
            # the same Gaussian moved: the cells away from it stay where they are (the density's
            # integral is unchanged), so the transfer disturbs only the cells it crosses
            moved = _with_edge(onto, (edge, w0, f0))
            if _cell_width_at(moved, edge) <= EDGE_SLACK * cell:
                return moved
    elif _cell_width_at(onto, edge) <= EDGE_SLACK * cell:
        return None
    fac = _bump_factor(onto, edge, width, 1.0 / cell)
    if fac is None:
        return None
    return _with_edge(onto, (edge, width, fac))


def _cell_width_at(mesh: Mesh, xi: float) -> float:
    k = int(np.clip(np.searchsorted(mesh.faces, xi) - 1, 0, mesh.n - 1))
    return float(mesh.faces[k + 1] - mesh.faces[k])


def _bump_factor(mesh: Mesh, x0: float, w0: float, target: float) -> float | None:
    """Factor of a Gaussian ``(x0, w0)`` that gives ``target`` cells per unit ``xi`` at ``x0``
    on the grading of ``mesh`` (its meniscus grading and neck refinements kept; the meniscus
    grading's density at ``x0`` not counted), or ``None`` if the refinement would need more than
    half of the cells."""
    spec = mesh.spec or {}
    ref, width = float(spec.get("refinement", 3.0)), float(spec.get("width", 0.06))
    if target * w0 * math.sqrt(2.0 * math.pi) > 0.5 * mesh.n:  # cells the Gaussian takes, whole
        return None
    # the meniscus grading's density is left out: the edge recedes from the meniscus, out of it
    return bump_factor(mesh.n, ref, width, _necks(spec.get("neck")), x0, w0, target)


def _with_edge(mesh: Mesh, edge) -> Mesh:
    spec = dict(mesh.spec or {})
    spec.pop("edge", None)
    return Mesh.graded(mesh.n, **spec, edge=edge)
