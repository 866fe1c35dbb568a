"""The Newton matrix ``I - c J`` of the integrator for ``J = B + U V^T``, in one compiled call.

The Jacobian of :mod:`.discretization` is banded (half-width ``m = band.shape[0] // 2``: 2 for
the membrane, wider for a bending sheet) plus a low-rank border ``U V^T`` (the meniscus
coupling), :class:`~.discretization.BorderedJacobian`.  With ``A0 = I - c B`` (banded LU with
partial pivoting, LAPACK's ``dgbtf2`` as :func:`.kernels.band_lu`), ``Z = A0^-1 U`` and the
capacitance ``K = c (I - c V^T Z)^-1``, the Woodbury formula gives

    (I - c J)^-1 r = x + Z K V^T x,      x = A0^-1 r.

:class:`~.discretization.BorderedFactor` computes the same in numpy around the compiled banded
kernels; on a few hundred unknowns its dozen numpy calls per solve cost more than the O(n)
arithmetic, so :class:`StructuredFactor` does the factorisation (``band_matrix``, ``band_lu``,
``Z``, ``K``) and each solve (banded substitution plus the rank-``k`` correction) in one compiled
call each.  The tests check it against a dense solve, for band half-widths 2 and 3.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from .kernels import band_lu, band_matrix, band_solve

if TYPE_CHECKING:
    from .discretization import BorderedJacobian

__all__ = ["StructuredFactor", "structured_factor", "BandFactor", "BorderedFactor"]


@njit(cache=True, error_model="numpy")
def _band_substitute(ab, kl, ku, piv, b):
    """Solve ``A0 x = b`` in place for one vector (``dgbtrs``, as :func:`.kernels.band_solve`)."""
    n = ab.shape[1]
    kv = ku + kl
    for j in range(n - 1):
        p = piv[j]
        if p != j:
            tmp = b[p]
            b[p] = b[j]
            b[j] = tmp
        bj = b[j]
        for r in range(1, min(kl, n - 1 - j) + 1):
            b[j + r] -= ab[kv + r, j] * bj
    for i in range(n - 1, -1, -1):
        s = b[i]
        for c in range(i + 1, min(i + kv, n - 1) + 1):
            s -= ab[kv + i - c, c] * b[c]
        b[i] = s / ab[kv, i]


@njit(cache=True, error_model="numpy")
def _pentadiagonal_substitute(ab, piv, dinv, b):
    """:func:`_band_substitute` for ``kl = ku = 2`` (the membrane), the inner loops unrolled and
    the diagonal's reciprocals ``dinv`` precomputed: 2x faster on 320 cells (5 us instead of 10,
    measured), the cost of every Newton iteration and of a factorisation's border."""
    n = ab.shape[1]
    for j in range(n - 2):
        p = piv[j]
        bj = b[p]
        b[p] = b[j]
        b[j] = bj
        b[j + 1] -= ab[5, j] * bj
        b[j + 2] -= ab[6, j] * bj
    j = n - 2
    p = piv[j]
    bj = b[p]
    b[p] = b[j]
    b[j] = bj
    b[j + 1] -= ab[5, j] * bj
    for i in range(n - 1, max(n - 5, -1), -1):
        s = b[i]
        for c in range(i + 1, n):
            s -= ab[4 + i - c, c] * b[c]
        b[i] = s * dinv[i]
    for i in range(n - 5, -1, -1):
        s = b[i] - ab[3, i + 1] * b[i + 1] - ab[2, i + 2] * b[i + 2]
        b[i] = (s - ab[1, i + 3] * b[i + 3] - ab[0, i + 4] * b[i + 4]) * dinv[i]


@njit(cache=True, error_model="numpy")
def _pentadiagonal_lu(ab, piv):
    """:func:`.kernels.band_lu` for ``kl = ku = 2`` with the row loops unrolled (6 us instead of
    11 on 320 cells, measured; the same pivots and factors): ``0``, or ``j + 1`` if ``U[j, j]``
    is exactly zero (at the first such ``j``; the factor is unusable either way)."""
    n = ab.shape[1]
    ju = 0
    for j in range(n):
        km = min(2, n - 1 - j)
        jp = 0
        best = abs(ab[4, j])
        if km >= 1:
            v = abs(ab[5, j])
            if v > best:
                best, jp = v, 1
            if km == 2:
                v = abs(ab[6, j])
                if v > best:
                    best, jp = v, 2
        piv[j] = j + jp
        if ab[4 + jp, j] == 0.0:
            return j + 1
        ju = max(ju, min(j + 2 + jp, n - 1))
        if jp != 0:
            for c in range(j, ju + 1):
                r0 = 4 + j - c
                tmp = ab[r0 + jp, c]
                ab[r0 + jp, c] = ab[r0, c]
                ab[r0, c] = tmp
        if km > 0:
            inv = 1.0 / ab[4, j]
            l1 = ab[5, j] * inv
            ab[5, j] = l1
            if km == 2:
                l2 = ab[6, j] * inv
                ab[6, j] = l2
                for c in range(j + 1, ju + 1):
                    r0 = 4 + j - c
                    a = ab[r0, c]
                    ab[r0 + 1, c] -= l1 * a
                    ab[r0 + 2, c] -= l2 * a
            else:
                for c in range(j + 1, ju + 1):
                    r0 = 4 + j - c
                    ab[r0 + 1, c] -= l1 * ab[r0, c]
    return 0


@njit(cache=True, error_model="numpy")
def _substitute(ab, kl, ku, piv, dinv, b):
    """``A0 x = b`` in place: the unrolled pentadiagonal form when ``kl = ku = 2``."""
    if kl == 2 and ku == 2 and ab.shape[1] >= 5:
        _pentadiagonal_substitute(ab, piv, dinv, b)
    else:
        _band_substitute(ab, kl, ku, piv, b)


@njit(cache=True, error_model="numpy")
def _border(ab, kl, ku, piv, dinv, c, U, V, Z, K):
    """``Z = A0^-1 U`` and ``K = c (I - c V^T Z)^-1``; False if singular or not finite."""
    n, k = U.shape
    col = np.empty(n)
    for j in range(k):
        for i in range(n):
            col[i] = U[i, j]
        _substitute(ab, kl, ku, piv, dinv, col)
        for i in range(n):
            Z[i, j] = col[i]
    cap = np.eye(k)
    for a in range(k):
        for b in range(k):
            s = 0.0
            for i in range(n):
                s += V[i, a] * Z[i, b]
            cap[a, b] -= c * s
    if k == 2:
        det = cap[0, 0] * cap[1, 1] - cap[0, 1] * cap[1, 0]
        if not (det != 0.0 and abs(det) < np.inf):
            return False
        K[0, 0], K[0, 1] = cap[1, 1] * c / det, -cap[0, 1] * c / det
        K[1, 0], K[1, 1] = -cap[1, 0] * c / det, cap[0, 0] * c / det
        return True
    return _scaled_inverse(cap, c, K)


@njit(cache=True, error_model="numpy")
def _scaled_inverse(A, c, K):
    """``K = c A^-1`` by Gauss-Jordan with partial pivoting (the capacitance is k x k, k a few;
    LAPACK's ``inv`` through numba compiled for seconds, at every cold start); False if ``A`` is
    singular or an entry is not finite.  ``A`` is overwritten."""
    k = A.shape[0]
    for a in range(k):
        for b in range(k):
            K[a, b] = c if a == b else 0.0
    for j in range(k):
        p = j
        for r in range(j + 1, k):
            if abs(A[r, j]) > abs(A[p, j]):
                p = r
        if not (A[p, j] != 0.0 and abs(A[p, j]) < np.inf):
            return False
        for col in range(k):
            A[j, col], A[p, col] = A[p, col], A[j, col]
            K[j, col], K[p, col] = K[p, col], K[j, col]
        inv = 1.0 / A[j, j]
        for col in range(k):
            A[j, col] *= inv
            K[j, col] *= inv
        for r in range(k):
            if r != j:
                f = A[r, j]
                for col in range(k):
                    A[r, col] -= f * A[j, col]
                    K[r, col] -= f * K[j, col]
    for a in range(k):
        for b in range(k):
            if not abs(K[a, b]) < np.inf:
                return False
    return True


@njit(cache=True, error_model="numpy")
def _factor(band, c, kl, ku, U, V, ab, piv, dinv, Z, K):
    """Banded LU of ``I - c B`` into ``ab``/``piv`` (``dinv``: the reciprocals of ``U``'s
    diagonal) and the border into ``Z``/``K``."""
    if not band_matrix(band, c, kl, ku, ab):
        return False
    penta = kl == 2 and ku == 2 and ab.shape[1] >= 5
    if (_pentadiagonal_lu(ab, piv) if penta else band_lu(ab, kl, ku, piv)) != 0:
        return False
    for j in range(ab.shape[1]):
        dinv[j] = 1.0 / ab[kl + ku, j]
    return _border(ab, kl, ku, piv, dinv, c, U, V, Z, K)


@njit(cache=True, error_model="numpy")
def _solve(ab, kl, ku, piv, dinv, Z, K, V, b, x):
    """``x = (I - c J)^-1 b`` (Woodbury, module docstring)."""
    n, k = Z.shape
    for i in range(n):
        x[i] = b[i]
    _substitute(ab, kl, ku, piv, dinv, x)
    t = np.zeros(k)
    for a in range(k):
        s = 0.0
        for i in range(n):
            s += V[i, a] * x[i]
        t[a] = s
    u = np.zeros(k)
    for a in range(k):
        for b_ in range(k):
            u[a] += K[a, b_] * t[b_]
    for i in range(n):
        s = x[i]
        for a in range(k):
            s += Z[i, a] * u[a]
        x[i] = s


class StructuredFactor:
    """Factorisation of ``I - c J`` for a :class:`~.discretization.BorderedJacobian` ``J``.

    Parameters
    ----------
    jac : BorderedJacobian
        ``band`` of shape ``(2 m + 1, n)`` (``band[m + k, i] = B[i, i + k]``), ``U``, ``V`` of
        shape ``(n, k)``.
    c : float
    Raises ``numpy.linalg.LinAlgError`` if the matrix is singular or not finite.
    """

    def __init__(self, jac, c: float, _lu=None):
        self.c = c
        band = jac.band
        n = band.shape[1]
        self.kl = self.ku = band.shape[0] // 2
        U = np.ascontiguousarray(jac.U, dtype=float)
        self.V = np.ascontiguousarray(jac.V, dtype=float)
        self.Z, self.K = np.empty_like(U), np.empty((U.shape[1], U.shape[1]))
        if _lu is None:
            self.ab = np.empty((2 * self.kl + self.ku + 1, n))
            self.piv = np.empty(n, dtype=np.int64)
            self.dinv = np.empty(n)
            ok = _factor(
                np.ascontiguousarray(band, dtype=float),
                c,
                self.kl,
                self.ku,
                U,
                self.V,
                self.ab,
                self.piv,
                self.dinv,
                self.Z,
                self.K,
            )
        else:
            self.ab, self.piv, self.dinv = _lu
            ok = _border(self.ab, self.kl, self.ku, self.piv, self.dinv, c, U, self.V, self.Z, self.K)
        if not ok:
            raise np.linalg.LinAlgError("Newton matrix I - c J is singular")
        #: the arrays of the factor, the ``lu`` argument of :func:`.newton_kernel.newton_iterate`
        self.arrays = (self.ab, self.kl, self.ku, self.piv, self.dinv, self.Z, self.K, self.V)

    def rebordered(self, jac) -> "StructuredFactor":
        """The factor of ``I - c J`` for ``jac`` with the same band (its banded LU reused)."""
        return StructuredFactor(jac, self.c, (self.ab, self.piv, self.dinv))

    def solve(self, b) -> np.ndarray:
        """``(I - c J)^-1 b`` for one vector ``b``."""
        x = np.empty(self.ab.shape[1])
        _solve(self.ab, self.kl, self.ku, self.piv, self.dinv, self.Z, self.K, self.V, np.asarray(b, dtype=float), x)
        return x


def structured_factor(jac, c: float) -> StructuredFactor:
    """``StructuredFactor(jac, c)``: the ``factor`` argument of :class:`.bdf.BDF`."""
    return StructuredFactor(jac, c)


class BandFactor:
    """Banded LU of ``I - c B`` with partial pivoting (:func:`.kernels.band_lu`, LAPACK's
    ``dgbtf2`` compiled: the LAPACK wrappers cost more in call overhead than the work at a few
    hundred cells); reused while ``c`` and ``B`` are unchanged."""

    def __init__(self, band, c: float):
        n = band.shape[1]
        self.n, self.c = n, c
        self.kl = self.ku = kl = ku = band.shape[0] // 2  # 2: the membrane's _KL = _KU
        ab = np.empty((2 * kl + ku + 1, n))
        self.piv = np.empty(n, dtype=np.int64)
        if not band_matrix(band, c, kl, ku, ab) or band_lu(ab, kl, ku, self.piv) != 0:
            raise np.linalg.LinAlgError("banded Newton matrix is singular")
        self.lu = ab

    def solve(self, b):
        x = np.array(b, dtype=float)  # a contiguous copy, solved in place
        band_solve(self.lu, self.kl, self.ku, self.piv, x)
        return x


class BorderedFactor:
    """Solver for ``(I - c J) x = r`` with ``J = B + U V^T`` (O(n) per solve).

    Woodbury: with ``A0 = I - c B`` (banded LU), ``Z = A0^-1 U`` and the 2x2 capacitance
    ``C = (I - c V^T Z)^-1``, ``x = A0^-1 r + c Z C V^T A0^-1 r``.  :meth:`rebordered` keeps the
    banded LU and takes a new border.  Raises ``numpy.linalg.LinAlgError`` if singular.
    """

    def __init__(self, jac: BorderedJacobian, c: float, band_factor: BandFactor | None = None):
        self.c = c
        self.band = BandFactor(jac.band, c) if band_factor is None else band_factor
        self.V = jac.V
        self.Z = self.band.solve(jac.U)
        cap = np.eye(2) - c * (jac.V.T @ self.Z)
        det = cap[0, 0] * cap[1, 1] - cap[0, 1] * cap[1, 0]
        if not np.isfinite(det) or det == 0.0:
            raise np.linalg.LinAlgError("bordered Newton matrix is singular")
        self.C = np.array([[cap[1, 1], -cap[0, 1]], [-cap[1, 0], cap[0, 0]]]) * (c / det)

    def rebordered(self, jac: BorderedJacobian) -> "BorderedFactor":
        """The factor of ``I - c J`` for ``jac`` with the same band (two banded solves)."""
        return BorderedFactor(jac, self.c, self.band)

    def solve(self, r) -> np.ndarray:
        x = self.band.solve(r)
        return x + self.Z @ (self.C @ (self.V.T @ x))


# a damaged cache entry is recompiled, and an entry compiled from other kernel source is stale
from .._numba_cache import recover_damaged_entries  # noqa: E402

recover_damaged_entries(globals())
