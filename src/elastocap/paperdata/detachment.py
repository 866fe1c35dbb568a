"""Data of the detachment figures: `fig:WorkofAdhesion` (12), `fig:DetachPaths` (13), `fig:DynamicEnergy` (14a, 14b).

Quasi-static curves come from :mod:`elastocap.statics` tables and
:mod:`elastocap.detachment` results; the dynamic yanks
(:func:`elastocap.detachment.dynamic.dynamic_yank`, the costly part) are one cached
computation per rate, shared by 14a, 14b and the claim on the rate dependence of the work.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .._cache import compute, resolve, spec
from .statics import regime_boundaries, regime_spec, units_boundaries

GAMMA0 = 100.0
HINF0 = 5.0
#: the peel of panel 12b and the solid path of figure 13 (keeps contact: Gamma 100 -> 70)
DELTA_GAMMA = 30.0
#: H_inf range drawn in figure 12 (the pull continues to infinity)
HINF_PLOT_MAX = 20.0
#: top of the H_inf axis of figure 13 (paths to H_inf = inf are drawn up to it)
HINF_MAP_MAX = 300.0
#: rows of the branch tables the yank paths are drawn from
BRANCH_ROWS = 700
#: rates of figure 14a and of the sweep in 14b
RATES_14A = (0.1, 1.0, 10.0, 100.0)
RATES_14B = tuple(float(r) for r in np.geomspace(0.1, 1e3, 9))


def dynamic_spec(gamma, hinf0, rate, cells=None):
    """The cached run of ``dynamic_yank(gamma, hinf0, rate, cells=cells, film=0)``: the paper's
    sharp model (``Ap:Dynamic Work Calc``)."""
    from ..detachment.dynamic import dynamic_yank

    return spec(dynamic_yank, float(gamma), float(hinf0), float(rate), cells=cells, film=0.0)


def yank_spec(gamma, hinf0):
    """The cached quasi-static yank from the stable contacting state at ``(gamma, hinf0)``."""
    from ..detachment import yank

    return spec(yank, float(gamma), float(hinf0))


def optimal_spec(gamma, hinf0):
    """The cached optimal quasi-static detachment (peel to contact loss, then yank) from ``(gamma, hinf0)``."""
    from ..detachment import optimal_detachment

    return spec(optimal_detachment, float(gamma), float(hinf0))


def _yank(gamma, hinf0):
    return resolve([yank_spec(gamma, hinf0)])[0]


def _table(gamma, hinf_max):
    from ..statics.continuation import branch_table

    return compute(branch_table, float(gamma), hinf_max=float(hinf_max), n=BRANCH_ROWS)


def force_at(gamma, hinf, which="large"):
    """Force of the stable state with the largest (``"large"``) or smallest ``R_M`` at ``(gamma, hinf)``."""
    from ..statics import equilibria

    st = [e for e in equilibria(gamma, hinf) if e.stable]
    return (st[-1] if which == "large" else st[0]).force


def followed(df, hinf0, h_snap, hinf_end=HINF_PLOT_MAX):
    """Rows of a branch table on the yank path from ``hinf0``: ``(before_snap, after_snap)``.

    The table is ordered along the curve (by ``R_M``); the small-``R_M`` stable piece
    precedes the first unstable row and the large one follows the last.  With no
    snap (``h_snap`` None) the whole path is one piece.  Both pieces are closed exactly at
    the snap (the fold and the state it jumps to) and at ``hinf_end``.
    """
    gamma = float(df.gamma.iloc[0])
    unstable = np.flatnonzero(~df.stable.to_numpy())
    start = pd.DataFrame({"hinf": [hinf0], "force": [force_at(gamma, hinf0, "large")]})
    end = pd.DataFrame({"hinf": [hinf_end], "force": [force_at(gamma, hinf_end, "small")]})
    if h_snap is None or unstable.size == 0:
        part = df[df.stable & (df.hinf > hinf0) & (df.hinf < hinf_end)].sort_values("hinf")
        return pd.concat([start, part[["hinf", "force"]], end], ignore_index=True), start.iloc[:0]
    small = df.iloc[: unstable[0]]
    large = df.iloc[unstable[-1] + 1 :]
    a = large[(large.hinf > hinf0) & (large.hinf < h_snap)].sort_values("hinf")
    b = small[(small.hinf > h_snap) & (small.hinf < hinf_end)].sort_values("hinf")
    fold = pd.DataFrame({"hinf": [h_snap], "force": [float(large.sort_values("hinf").force.iloc[-1])]})
    after = pd.DataFrame({"hinf": [h_snap], "force": [force_at(gamma, h_snap, "small")]})
    a = pd.concat([start, a[["hinf", "force"]], fold], ignore_index=True)
    b = pd.concat([after, b[["hinf", "force"]], end], ignore_index=True)
    return a, b


@dataclass(frozen=True)
class YankPanel:
    """Branches at ``gamma`` and the followed yank path (``before``/``after`` the snap at ``h_snap``).

    ``snap_force``: force of the large-``R_M`` stable state at the snap (None without snap).
    """

    gamma: float
    table: object
    before: object
    after: object
    h_snap: float | None
    detachment: object
    snap_force: float | None = None

    @property
    def path(self):
        """``(H_inf, F)`` of the whole followed path (both pieces)."""
        return (
            np.concatenate([self.before.hinf, self.after.hinf]),
            np.concatenate([self.before.force, self.after.force]),
        )


def yank_panel(gamma, hinf0, det, *, last_snap_only=True) -> YankPanel:
    """The yank path of ``det`` (a quasi-static detachment ending with a yank) at ``gamma``.

    With ``last_snap_only`` the snap is the one of the final (yank) segment of ``det``'s
    path, else the path's first snap.
    """
    df = _table(gamma, HINF_PLOT_MAX * 1.05)
    snaps = det.path.snaps
    if last_snap_only:
        h_snap = snaps[-1].hinf if snaps and snaps[-1].segment == len(det.path.segments) - 1 else None
    else:
        h_snap = snaps[0].hinf if snaps else None
    a, b = followed(df, hinf0, h_snap)
    f_snap = None if h_snap is None else force_at(gamma, h_snap, "large")
    return YankPanel(float(gamma), df, a, b, h_snap, det, f_snap)


# --------------------------------------------------------------------- fig:WorkofAdhesion
@dataclass(frozen=True)
class WorkOfAdhesion:
    """Panel (a): the yank at ``gamma``; panel (b): peel by ``delta_gamma``, then yank."""

    gamma: float
    hinf0: float
    delta_gamma: float
    yank: YankPanel
    reference: YankPanel
    peeled: YankPanel
    saved_h: np.ndarray
    saved_lower: np.ndarray
    saved_upper: np.ndarray
    stretch_work: float


def data_12(gamma: float = GAMMA0, hinf0: float = HINF0, delta_gamma: float = DELTA_GAMMA) -> WorkOfAdhesion:
    """`fig:WorkofAdhesion`: the yank's work and the work a peel before the yank saves."""
    from ..detachment import peel_then_yank

    y = _yank(gamma, hinf0)
    p = compute(peel_then_yank, float(gamma), float(hinf0), float(delta_gamma), yank_work=y.work)
    g1 = gamma - delta_gamma
    panel_a = yank_panel(gamma, hinf0, y)
    reference = yank_panel(gamma, hinf0, y, last_snap_only=False)
    panel_b = yank_panel(g1, hinf0, p)
    hh = np.linspace(hinf0, HINF_PLOT_MAX, 1500)
    f0 = np.interp(hh, *reference.path)
    f1 = np.interp(hh, *panel_b.path)
    stretch = p.path.pieces[0].work if p.path.pieces[0].variable == "gamma" else 0.0
    return WorkOfAdhesion(
        float(gamma), float(hinf0), float(delta_gamma), panel_a, reference, panel_b, hh, f1, f0, float(stretch)
    )


# ------------------------------------------------------------------------ fig:DetachPaths
@dataclass(frozen=True)
class DetachPaths:
    """Regime codes (0 flooded, 1 no contact, 2 contact possible), boundaries and three paths."""

    gamma: np.ndarray
    hinf: np.ndarray
    code: np.ndarray
    boundaries: object
    yank: object
    peel: object
    optimal: object
    limits: tuple


def _map_grid(n):
    return np.geomspace(1.0, 1e4, n), np.geomspace(0.5, HINF_MAP_MAX, n)


def units_13(gamma: float = GAMMA0, hinf0: float = HINF0, delta_gamma: float = DELTA_GAMMA, n: int = 220) -> dict:
    g, h = _map_grid(n)
    return {"map": regime_spec(g, h), **units_boundaries(1.0, 1e4, 200), "optimal": optimal_spec(gamma, hinf0)}


def data_13(gamma: float = GAMMA0, hinf0: float = HINF0, delta_gamma: float = DELTA_GAMMA, n: int = 220) -> DetachPaths:
    """`fig:DetachPaths`: yank, peel-then-yank and the optimum over the regime map."""
    from ..detachment import peel_then_yank

    g, h = _map_grid(n)
    units = resolve(units_13(gamma, hinf0, delta_gamma, n))
    ds = units["map"]
    code = np.where(ds.n_total.values == 0, 0.0, np.where(ds.n_contact.values > 0, 2.0, 1.0))
    y = _yank(gamma, hinf0)
    p = compute(peel_then_yank, float(gamma), float(hinf0), float(delta_gamma), yank_work=y.work)
    o = units["optimal"]
    return DetachPaths(g, h, code, regime_boundaries(1.0, 1e4, 200), y, p, o, (1.0, 1e4, 0.5, HINF_MAP_MAX))


# ---------------------------------------------------------------------- fig:DynamicEnergy
@dataclass(frozen=True)
class DynamicYanks:
    """Dynamic yanks at each rate; the quasi-static path (14a) or works (14b)."""

    gamma: float
    hinf0: float
    rates: tuple
    runs: tuple
    quasi_static_path: tuple = ()
    yank_work: float = float("nan")
    optimal_work: float = float("nan")


def units_14a(
    gamma: float = GAMMA0, hinf0: float = HINF0, rates=RATES_14A, cells=None, hinf_max: float = HINF_PLOT_MAX
) -> dict:
    return {float(r): dynamic_spec(gamma, hinf0, r, cells) for r in rates}


def data_14a(
    gamma: float = GAMMA0, hinf0: float = HINF0, rates=RATES_14A, cells=None, hinf_max: float = HINF_PLOT_MAX
) -> DynamicYanks:
    """F against H_inf for several pulling rates, with the quasi-static yank path."""
    runs = resolve(units_14a(gamma, hinf0, rates, cells, hinf_max))
    y = _yank(gamma, hinf0)
    df = _table(gamma, hinf_max * 1.05)
    a, b = followed(df, hinf0, y.path.snaps[0].hinf if y.path.snaps else None)
    qs = (np.concatenate([a.hinf, b.hinf]), np.concatenate([a.force, b.force]))
    return DynamicYanks(float(gamma), float(hinf0), tuple(float(r) for r in rates), tuple(runs.values()), qs)


def units_14b(gamma: float = GAMMA0, hinf0: float = HINF0, rates=RATES_14B, cells=None) -> dict:
    return {**{float(r): dynamic_spec(gamma, hinf0, r, cells) for r in rates}, "optimal": optimal_spec(gamma, hinf0)}


def data_14b(gamma: float = GAMMA0, hinf0: float = HINF0, rates=RATES_14B, cells=None) -> DynamicYanks:
    """Work of separation against the pulling rate, with the quasi-static yank and optimal works."""
    units = resolve(units_14b(gamma, hinf0, rates, cells))
    return DynamicYanks(
        float(gamma),
        float(hinf0),
        tuple(float(r) for r in rates),
        tuple(units[float(r)] for r in rates),
        yank_work=_yank(gamma, hinf0).work,
        optimal_work=units["optimal"].work,
    )
