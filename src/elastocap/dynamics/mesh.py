"""Finite-volume mesh on the fixed domain xi = R/R_M in [0, 1] (appendix ``Ap:Numerics``).

The mesh is *vertex centred* in a smooth computational coordinate ``s``: nodes sit at
``s_j = j ds`` (j = 0 .. n-1) and faces half-way between them, with the last face at
``s = (n - 1/2) ds = 1``, mapped to ``xi`` by a smooth monotone map ``xi = g(s)``.  Cell 0 is
the central disc ``0 <= xi <= xi_{1/2}`` with its node at the origin (as in the paper's
scheme); cells ``1 .. n-1`` are annuli and the last face is the meniscus ``xi = 1``.

The map is defined by a cell *density* ``rho(xi)`` (cells per unit xi, up to a constant):
``s(xi) = int_0^xi rho / int_0^1 rho``.  The default density clusters cells at the meniscus,
where the flat start has a stiff curvature layer (the flat start is inconsistent with the
meniscus curvature condition: Jacobian eigenvalues ~1e12 at n = 50), and an optional
Gaussian bump refines near an interior point such as a dimple neck, so that a remesh is a new
:class:`Mesh` built with :meth:`Mesh.graded` (``neck=...``), not a change of global arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..params import check_positive

__all__ = ["Mesh", "DEFAULT_CELLS", "MENISCUS_REFINEMENT", "MENISCUS_WIDTH"]

#: default number of cells
DEFAULT_CELLS = 320
#: ratio of cell density at the meniscus to that at the centre (default grading)
MENISCUS_REFINEMENT = 3.0
#: e-folding width (in xi) of the meniscus refinement
MENISCUS_WIDTH = 0.06
#: resolution of the tabulated map s(xi) used to invert it (at least _MAP_PER_CELL points per
#: cell, so that the piecewise-linear map stays smooth on fine meshes and narrow neck refinements)
_MAP_POINTS = 20001
_MAP_PER_CELL = 32


@dataclass(frozen=True, eq=False)
class Mesh:
    """A radial finite-volume mesh on ``xi`` in [0, 1].

    Attributes
    ----------
    nodes : ndarray, shape (n,)
        Node (cell-centre) positions; ``nodes[0] == 0`` (centre of the disc).
    faces : ndarray, shape (n + 1,)
        Cell faces; ``faces[0] == 0`` and ``faces[-1] == 1`` (the meniscus).
    """

    nodes: np.ndarray
    faces: np.ndarray
    spec: dict | None = None

    def __post_init__(self):
        x = np.asarray(self.nodes, dtype=float)
        f = np.asarray(self.faces, dtype=float)
        if x.ndim != 1 or f.shape != (x.size + 1,) or x.size < 3:
            raise ValueError("`faces` must have one more entry than `nodes` (n >= 3 cells).")
        if f[0] != 0.0 or f[-1] != 1.0 or x[0] != 0.0:
            raise ValueError("`faces` must run from 0 to 1 and `nodes[0]` must be 0.")
        if not (np.all(np.diff(f) > 0) and np.all(f[1:-1] > x[:-1]) and np.all(f[1:-1] < x[1:]) and x[-1] < 1.0):
            raise ValueError("`nodes` and `faces` must interleave strictly increasingly.")
        object.__setattr__(self, "nodes", x)
        object.__setattr__(self, "faces", f)

    # ----------------------------------------------------------------- factories
    @classmethod
    def graded(
        cls,
        n: int = DEFAULT_CELLS,
        *,
        refinement: float = MENISCUS_REFINEMENT,
        width: float = MENISCUS_WIDTH,
        neck=None,
        smooth: bool = False,
        edge=None,
    ) -> "Mesh":
        """Mesh with ``n`` cells graded towards the meniscus.

        Parameters
        ----------
        n : int
            Number of cells (>= 3).
        refinement : float
            Cell density at ``xi = 1`` relative to the centre (1 gives a uniform mesh).
        width : float
            Width in ``xi`` of the refined meniscus layer.
        neck : (xi0, width, factor) or sequence of them, optional
            Extra Gaussian refinement of relative density ``factor`` around ``xi0``.
        smooth : bool
            Place the nodes and faces on the exact map (Newton on the closed-form integral of the
            density) instead of the piecewise-linear tabulated one.  The tabulated map displaces
            them by ~(h/32)^2 without any smoothness, which the membrane's second-order operator
            does not notice but the bending scheme's fourth-order pressure does: on 320 and 640
            graded cells the pressure of an exact wet solution was off by 0.18 and 1.1 (relative)
            next to the meniscus, growing with n (4.4e-4 and 1.3e-4 on the smooth map).  Carried
            in ``spec``, so refined and remeshed meshes keep it.
        edge : (xi0, width, factor), optional
            One more Gaussian refinement like a ``neck`` one, kept apart in ``spec["edge"]``: the
            refinement that follows the edge of an adhered region (:func:`.remesh.edge_mesh`),
            which the neck refinements of :mod:`.remesh` leave in place and vice versa.  With it
            the nodes are placed on the exact map, as with ``smooth``: that refinement is only
            ~12 points of the tabulated map wide, whose kinks made the cell widths jump by 5-10 %
            between neighbours, a truncation error of the operator that every move of the
            refinement displaced (rates of ~250 after the transfer, against 1e-3, at Gamma = 1000,
            W = 1, eps = 2e-3 on 1280 cells).
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 3:
            raise ValueError(f"`n` (number of cells) must be an integer >= 3, got {n!r}.")
        refinement = check_positive("refinement", refinement)
        width = check_positive("width", width)
        xi = np.linspace(0.0, 1.0, max(_MAP_POINTS, _MAP_PER_CELL * n + 1))
        rho = 1.0 + (refinement - 1.0) * np.exp((xi - 1.0) / width)
        edges = _necks(edge)
        if len(edges) > 1:
            raise ValueError("`edge` must be one (xi0, width, factor) triple or None.")
        for x0, w0, fac in _necks(neck) + edges:
            if not (0.0 < x0 < 1.0 and w0 > 0.0 and fac >= 0.0):
                raise ValueError("`neck` must be (xi0 in (0,1), width > 0, factor >= 0) or a sequence of such triples.")
            rho = rho + fac * np.exp(-0.5 * ((xi - x0) / w0) ** 2)
        s = np.concatenate([[0.0], np.cumsum(0.5 * (rho[1:] + rho[:-1]) * np.diff(xi))])
        s /= s[-1]
        ds = 1.0 / (n - 0.5)
        s_nodes = ds * np.arange(n)
        s_faces = np.concatenate([[0.0], ds * (np.arange(n) + 0.5)])
        s_faces[-1] = 1.0
        nodes = np.interp(s_nodes, s, xi)
        faces = np.interp(s_faces, s, xi)
        necks = _necks(neck)
        if smooth or edges:  # (an edge refinement is narrow: its cells would jump at the table's points)
            nodes = _exact_map(nodes, s_nodes, refinement, width, necks + edges)
            faces = _exact_map(faces, s_faces, refinement, width, necks + edges)
        nodes[0], faces[0], faces[-1] = 0.0, 0.0, 1.0
        spec_neck = None if not necks else necks[0] if len(necks) == 1 else tuple(necks)
        spec = dict(refinement=refinement, width=width, neck=spec_neck)
        if edges:
            spec["edge"] = edges[0]
        if smooth:
            spec["smooth"] = True
        return cls(nodes, faces, spec)

    @classmethod
    def uniform(cls, n: int = DEFAULT_CELLS) -> "Mesh":
        """Uniform mesh (the paper's ``xi_j = j/n`` layout, last face at 1)."""
        return cls.graded(n, refinement=1.0)

    # ----------------------------------------------------------------- geometry
    @property
    def n(self) -> int:
        """Number of cells."""
        return self.nodes.size

    @property
    def areas(self) -> np.ndarray:
        """xi-areas over 2 pi, ``(f_{i+1}^2 - f_i^2)/2``, so volume = 2 pi sum(areas*alpha)."""
        return 0.5 * (self.faces[1:] ** 2 - self.faces[:-1] ** 2)

    @property
    def spacing(self) -> np.ndarray:
        """Node spacing across the interior faces 1 .. n-1, shape (n-1,)."""
        return np.diff(self.nodes)

    @property
    def face_weights(self) -> np.ndarray:
        """Linear-interpolation weight of the right node at interior faces, shape (n-1,)."""
        return (self.faces[1:-1] - self.nodes[:-1]) / self.spacing

    @property
    def last_gap(self) -> float:
        """Distance from the last node to the meniscus face, ``1 - nodes[-1]``."""
        return 1.0 - self.nodes[-1]

    def cell_average(self, func, *, order: int = 6) -> np.ndarray:
        """Area-weighted cell averages of ``func(xi)`` (Gauss-Legendre per cell, weight xi)."""
        g, w = np.polynomial.legendre.leggauss(order)
        a, b = self.faces[:-1, None], self.faces[1:, None]
        xq = 0.5 * (a + b) + 0.5 * (b - a) * g
        vals = np.asarray(func(xq), dtype=float)
        integral = (0.5 * (b - a) * w * xq * vals).sum(axis=1)
        return integral / self.areas

    def refined(self, factor: int = 2) -> "Mesh":
        """The same grading with ``factor`` times as many cells (meshes from :meth:`graded`)."""
        if self.spec is None:
            raise ValueError("`refined` needs a mesh built by Mesh.graded or Mesh.uniform.")
        return Mesh.graded(factor * self.n, **self.spec)

    def __repr__(self) -> str:
        h = np.diff(self.faces)
        return f"Mesh(n={self.n}, min width={h.min():.3g}, max width={h.max():.3g})"


def _density_integral(xi, refinement, width, necks):
    """``int_0^xi rho`` of the grading density (closed form) and ``rho(xi)``."""
    from scipy.special import erf

    grow = np.exp((xi - 1.0) / width)
    total = xi + (refinement - 1.0) * width * (grow - np.exp(-1.0 / width))
    rho = 1.0 + (refinement - 1.0) * grow
    for x0, w0, fac in necks:
        z = np.sqrt(2.0) * w0
        total = total + fac * w0 * np.sqrt(0.5 * np.pi) * (erf((xi - x0) / z) + erf(x0 / z))
        rho = rho + fac * np.exp(-0.5 * ((xi - x0) / w0) ** 2)
    return total, rho


def _exact_map(guess, s_target, refinement, width, necks):
    """The ``xi`` with ``s(xi) = s_target`` on the exact map, by Newton from ``guess``."""
    scale, _ = _density_integral(np.array(1.0), refinement, width, necks)
    xi = np.array(guess, dtype=float)
    for _ in range(20):
        total, rho = _density_integral(xi, refinement, width, necks)
        step = (total - s_target * scale) / rho
        xi = np.clip(xi - step, 0.0, 1.0)
        if np.max(np.abs(step)) < 1e-16:
            break
    return xi


def bump_factor(n: int, refinement: float, width: float, bumps, x0: float, w0: float, target: float):
    """Factor of a Gaussian refinement ``(x0, w0)`` that puts ``target`` cells per unit ``xi`` at ``x0``
    on an ``n``-cell grading with meniscus ``(refinement, width)`` and the Gaussian ``bumps`` (triples
    ``(x, w, factor)``, kept); the meniscus grading's own density at ``x0`` is not counted (the
    Gaussian sits away from it), each Gaussian is taken whole (untruncated).  ``None`` when the new
    Gaussian alone would take all ``n`` cells.  Used by the neck refinements and the adhered edge's."""
    spent = target * w0 * math.sqrt(2.0 * math.pi)  # cells the new Gaussian takes
    if n - spent <= 0:
        return None
    base = 1.0 + (refinement - 1.0) * width * (1.0 - math.exp(-1.0 / width))
    base += sum(f * w * math.sqrt(2.0 * math.pi) for _, w, f in bumps)
    there = sum(f * math.exp(-0.5 * ((x0 - xb) / w) ** 2) for xb, w, f in bumps)
    return max((target * base - n * (1.0 + there)) / (n - spent), 0.0)


def _necks(neck) -> list[tuple[float, float, float]]:
    """Normalise ``neck`` (None, one triple or a sequence of triples) to a list of triples."""
    if neck is None:
        return []
    try:
        items = list(neck)
    except TypeError:
        raise ValueError("`neck` must be a (xi0, width, factor) triple or a sequence of them.") from None
    if len(items) == 3 and all(np.ndim(v) == 0 for v in items):
        items = [items]
    out = []
    for item in items:
        vals = tuple(float(v) for v in item)
        if len(vals) != 3:
            raise ValueError("`neck` must be a (xi0, width, factor) triple or a sequence of them.")
        out.append(vals)
    return out
