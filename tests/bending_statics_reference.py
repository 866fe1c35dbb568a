"""An independent static solution of the sheet with bending stiffness, for the dynamics' tests.

``scipy.integrate.solve_bvp`` on the static equations themselves -- no Bessel function, no
closed form, nothing shared with ``elastocap.dynamics.sheet``:

    lap H - beta lap^2 H = 2 Gamma / H_M  (wet: C < R < R_M),   = 0  (dry: R_M < R < 1),

with ``kappa = lap H`` carried as an unknown (first-order system ``H, H', kappa, kappa'``), the wet
and dry intervals mapped onto ``s`` in [0, 1] and solved together, ``H, H', kappa, kappa'``
continuous at ``R_M``, the support at ``R = 1`` (clamped ``H' = 0`` or pinned ``kappa + (nu - 1)
H' = 0``, i.e. ``H'' + nu H' = 0``), ``H(R_M) = H_M``, the volume ``2 pi int R H dR = 1``, and at the
centre symmetry (``H' = kappa' = 0``, the ``1/R`` terms through ``solve_bvp``'s singular term) or,
in contact, ``H(C) = H'(C) = 0`` and ``H''(C+) = sqrt(2 Gamma W / beta)``.  Unknown parameters:
``R_M, H_M`` (and ``C``).  The force is the clamp's, ``F = (2 pi/Gamma)(H'(1) - beta kappa'(1))``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_bvp

from elastocap.statics import equilibria


@dataclass
class StaticSheet:
    gamma: float
    hinf: float
    bending: float
    r_m: float
    h_m: float
    c: float
    force: float
    sol: object
    edge: str = "clamped"
    poisson_ratio: float = 0.5
    adhesion: float = 0.0

    @property
    def contact(self) -> bool:
        return self.c > 0.0

    def profile(self, r):
        """``H`` at radii ``r`` (0 on the contact disc)."""
        r = np.asarray(r, dtype=float)
        out = np.zeros_like(r)
        wet = (r >= self.c) & (r <= self.r_m)
        s = (r[wet] - self.c) / (self.r_m - self.c)
        out[wet] = self.sol.sol(s)[0]
        dry = r > self.r_m
        out[dry] = self.sol.sol((r[dry] - self.r_m) / (1.0 - self.r_m))[5]
        return out


def _system(gamma, beta, hinf, edge, nu, contact, kappa_c):
    def fun(s, y, p):
        r_m, h_m = p[0], p[1]
        c = p[2] if contact else 0.0
        q = 2.0 * gamma / h_m
        wl = r_m - c  # wet length
        dl = 1.0 - r_m  # dry length
        rw = c + wl * s
        rd = r_m + dl * s
        dy = np.empty_like(y)
        dy[0] = y[1]
        dy[2] = y[3]
        if contact:
            dy[1] = wl * wl * y[2] - wl * y[1] / rw
            dy[3] = wl * wl * (y[2] - q) / beta - wl * y[3] / rw
        else:  # the 1/s terms go to solve_bvp's singular term S
            dy[1] = wl * wl * y[2]
            dy[3] = wl * wl * (y[2] - q) / beta
        dy[4] = wl * rw * y[0]
        dy[5] = y[6]
        dy[6] = dl * dl * y[7] - dl * y[6] / rd
        dy[7] = y[8]
        dy[8] = dl * dl * y[7] / beta - dl * y[8] / rd
        return dy

    def bc(ya, yb, p):
        r_m, h_m = p[0], p[1]
        c = p[2] if contact else 0.0
        wl, dl = r_m - c, 1.0 - r_m
        edge_res = yb[6] if edge == "clamped" else yb[7] + (nu - 1.0) * yb[6] / dl
        res = [
            yb[0] - ya[5],
            yb[1] / wl - ya[6] / dl,
            yb[2] - ya[7],
            yb[3] / wl - ya[8] / dl,
            yb[5] - hinf,
            edge_res,
            yb[0] - h_m,
            2.0 * math.pi * yb[4] - 1.0,
            ya[4],
        ]
        if contact:
            # H(C) = 0, H'(C) = 0, H''(C+) = kappa_c (with H' = 0, lap H = H'')
            res += [ya[0], ya[1], ya[2] - kappa_c]
        else:
            res += [ya[1], ya[3]]
        return np.array(res)

    return fun, bc


def static_sheet(
    gamma,
    hinf,
    bending,
    *,
    guess=None,
    edge="clamped",
    poisson_ratio=0.5,
    adhesion=0.0,
    contact=None,
    tol=1e-10,
    nodes=400,
) -> StaticSheet:
    """The equilibrium nearest ``guess`` (an equilibrium with ``r_m, h_m, c, contact, profile``;
    default: the stable membrane equilibrium of the statics, the last one)."""
    if guess is None:
        guess = [e for e in equilibria(gamma, hinf) if e.stable][-1]
    contact = bool(guess.contact) if contact is None else contact
    c0 = float(getattr(guess, "c", 0.0) or 0.0) if contact else 0.0
    r_m, h_m = float(guess.r_m), float(guess.h_m)
    s = np.linspace(0.0, 1.0, nodes)
    s = 0.5 - 0.5 * np.cos(np.pi * s)  # clustered at both ends, where the layers sit
    rw, rd = c0 + (r_m - c0) * s, r_m + (1.0 - r_m) * s
    hw = np.asarray(guess.profile(rw), dtype=float)
    hd = np.asarray(guess.profile(rd), dtype=float)
    y = np.zeros((9, s.size))
    y[0], y[5] = hw, hd
    y[1] = np.gradient(hw, s)
    y[6] = np.gradient(hd, s)
    y[2] = 2.0 * gamma / h_m
    y[4] = np.concatenate(
        [[0.0], np.cumsum(0.5 * np.diff(s) * ((r_m - c0) * (rw * hw)[1:] + (r_m - c0) * (rw * hw)[:-1]))]
    )
    kappa_c = math.sqrt(2.0 * gamma * adhesion / bending)
    fun, bc = _system(gamma, bending, hinf, edge, poisson_ratio, contact, kappa_c)
    p0 = [r_m, h_m] + ([c0] if contact else [])
    S = None
    if not contact:
        S = np.zeros((9, 9))
        S[1, 1] = S[3, 3] = -1.0
    sol = solve_bvp(fun, bc, s, y, p=p0, S=S, tol=tol, max_nodes=200000)
    if not sol.success:
        raise RuntimeError(f"solve_bvp: {sol.message}")
    r_m, h_m = sol.p[0], sol.p[1]
    c = sol.p[2] if contact else 0.0
    yb = sol.sol(1.0)
    dl = 1.0 - r_m
    force = 2.0 * math.pi / gamma * (yb[6] / dl - bending * yb[8] / dl)
    return StaticSheet(
        gamma, hinf, bending, float(r_m), float(h_m), float(c), float(force), sol, edge, poisson_ratio, adhesion
    )
