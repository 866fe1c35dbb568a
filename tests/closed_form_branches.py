"""Closed-form equilibrium branches on a dense grid: an independent reference for the lab tests.

Both branches are explicit in one curve parameter (see ``eq:RmTrans``,
``eq:ContactCondition``-``eq:ContactVol`` and ``eq:AdhesForce``):

* non-contacting, parameter ``R_M``:
  ``H_M = (1 + sqrt(1 + pi^2 Gamma R_M^6)) / (2 pi R_M^2)``,
  ``H_inf = H_M - Gamma R_M^2 log(R_M) / H_M``, valid while ``H(0) >= 0``, i.e.
  ``R_M^6 <= 8 / (pi^2 Gamma)``; force ``F = 2 pi R_M^2 / H_M``;
* contacting, parameter ``s = C/R_M``, ``u = s^2``: ``a = 1 - u + u log u``,
  ``b = (1 - u^2)/4 + (u/2) log u``, ``R_M = (a / (2 pi^2 Gamma b^2))^(1/6)``,
  ``H_M = pi Gamma R_M^4 b``, ``H_inf = H_M - Gamma R_M^2 (1 - u) log(R_M) / H_M``,
  force ``F = 2 pi (R_M^2 - C^2) / H_M``.

The two branches meet at touchdown (``s -> 0``); ``R_M -> 1`` is flooding.  Along
the joined curve (ordered from small ``R_M`` to flooding) stability changes at the
folds of ``H_inf`` (Maddocks); the large-``H_inf`` end is stable, so a point is
stable where ``H_inf`` decreases along the curve.  It samples densely instead of
bracketing exact folds, so it is a check on :mod:`elastocap.statics`, not a copy.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

__all__ = ["branch_curve", "equilibria_closed_form"]

#: points per branch in :func:`branch_curve`
N_POINTS = 4000
#: smallest contact parameter s = C/R_M tabulated (H_inf(s) is flat to round-off below)
S_MIN = 1e-4


def _noncontact(gamma, rm):
    hm = (1.0 + np.sqrt(1.0 + np.pi**2 * gamma * rm**6)) / (2.0 * np.pi * rm**2)
    hinf = hm - gamma * rm**2 * np.log(rm) / hm
    return hinf, hm, np.zeros_like(rm), 2.0 * np.pi * rm**2 / hm


def _contact(gamma, s):
    u = s * s
    a = 1.0 - u + u * np.log(u)
    b = (1.0 - u * u) / 4.0 + 0.5 * u * np.log(u)
    rm = (a / (2.0 * np.pi**2 * gamma * b * b)) ** (1.0 / 6.0)
    hm = np.pi * gamma * rm**4 * b
    hinf = hm - gamma * rm**2 * (1.0 - u) * np.log(rm) / hm
    c = s * rm
    return rm, hinf, hm, c, 2.0 * np.pi * (rm**2 - c**2) / hm


def branch_curve(gamma: float, n: int = N_POINTS) -> dict[str, np.ndarray]:
    """Tabulate the joined equilibrium curve at deformability ``gamma``.

    Returns a dict of equal-length arrays ``r_m, h_m, c, hinf, force, contact,
    stable`` (dimensionless, ``eq:NonDim``), ordered from the non-contacting
    large-``H_inf`` end to flooding (``R_M = 1``).
    """
    rm_touch = min((8.0 / (np.pi**2 * gamma)) ** (1.0 / 6.0), 1.0)
    rm1 = np.geomspace(1e-3, rm_touch, n, endpoint=rm_touch < 1.0)
    h1, hm1, c1, f1 = _noncontact(gamma, rm1)
    parts = [(rm1, hm1, c1, h1, f1, np.zeros(n, bool))]
    if rm_touch < 1.0:
        # flooding: R_M(s) = 1 (R_M increases monotonically with s)
        s_flood = brentq(lambda s: _contact(gamma, np.array(s))[0] - 1.0, S_MIN, 1.0 - 1e-12, xtol=1e-15)
        s = np.concatenate(
            [np.geomspace(S_MIN, 1e-2 * s_flood, n // 4, endpoint=False), np.linspace(1e-2 * s_flood, s_flood, n)]
        )
        rm2, h2, hm2, c2, f2 = _contact(gamma, s)
        parts.append((rm2, hm2, c2, h2, f2, np.ones(s.size, bool)))
    rm, hm, c, hinf, force, contact = (np.concatenate(x) for x in zip(*parts))
    dh = np.gradient(hinf)
    return {"r_m": rm, "h_m": hm, "c": c, "hinf": hinf, "force": force, "contact": contact, "stable": dh < 0}


def equilibria_closed_form(gamma: float, hinf: float) -> list[dict]:
    """All equilibria at ``(gamma, hinf)`` as dicts (``r_m, h_m, c, force, contact,
    stable``), sorted by ``r_m``; found by linear interpolation between the
    sign changes of ``H_inf(curve) - hinf`` on :func:`branch_curve`."""
    tab = branch_curve(gamma)
    g = tab["hinf"] - hinf
    idx = np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)[0]
    out = []
    for i in idx:
        w = g[i] / (g[i] - g[i + 1])
        rec = {k: float((1 - w) * tab[k][i] + w * tab[k][i + 1]) for k in ("r_m", "h_m", "c", "force")}
        rec["contact"] = bool(tab["contact"][i] and tab["contact"][i + 1])
        rec["stable"] = bool(tab["stable"][i] if w < 0.5 else tab["stable"][i + 1])
        out.append(rec)
    return sorted(out, key=lambda r: r["r_m"])
