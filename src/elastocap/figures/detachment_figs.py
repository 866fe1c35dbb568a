"""Detachment figures: `fig:WorkofAdhesion` (12), `fig:DetachPaths` (13), `fig:DynamicEnergy` (14a, 14b).

All curves come from :mod:`elastocap.statics` tables and :mod:`elastocap.detachment`
results; the shaded areas are the followed paths' ``int F dH_inf``.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import pandas as pd

from .style import new_figure, segments, style_for, style_legend

GAMMA0 = 100.0
HINF0 = 5.0
#: the peel of panel 12b and the solid path of figure 13 (keeps contact: Gamma 100 -> 70)
DELTA_GAMMA = 30.0
#: H_inf range drawn in figure 12 (the pull continues to infinity)
HINF_PLOT_MAX = 20.0
#: top of the H_inf axis of figure 13 (paths to H_inf = inf are drawn up to it)
HINF_MAP_MAX = 300.0

DARK = "0.45"
LIGHT = "0.82"


def _followed(df, hinf0, h_snap):
    """Rows of a branch table on the yank path from ``hinf0``: ``(before_snap, after_snap)``.

    The table is ordered along the curve (by ``R_M``); the small-``R_M`` stable piece
    precedes the first unstable row and the large one follows the last.  With no
    snap (``h_snap`` None) the whole path is one piece.
    """
    gamma = float(df.gamma.iloc[0])
    unstable = np.flatnonzero(~df.stable.to_numpy())
    start = pd.DataFrame({"hinf": [hinf0], "force": [_force_at(gamma, hinf0, "large")]})
    end = pd.DataFrame({"hinf": [HINF_PLOT_MAX], "force": [_force_at(gamma, HINF_PLOT_MAX, "small")]})
    if h_snap is None or unstable.size == 0:
        part = df[df.stable & (df.hinf > hinf0) & (df.hinf < HINF_PLOT_MAX)].sort_values("hinf")
        return pd.concat([start, part[["hinf", "force"]], end], ignore_index=True), start.iloc[:0]
    small = df.iloc[: unstable[0]]
    large = df.iloc[unstable[-1] + 1:]
    a = large[(large.hinf > hinf0) & (large.hinf < h_snap)].sort_values("hinf")
    b = small[(small.hinf > h_snap) & (small.hinf < HINF_PLOT_MAX)].sort_values("hinf")
    # close both pieces exactly at the snap (the fold and the state it jumps to)
    fold = pd.DataFrame({"hinf": [h_snap], "force": [float(large.sort_values("hinf").force.iloc[-1])]})
    after = pd.DataFrame({"hinf": [h_snap], "force": [_force_at(gamma, h_snap, "small")]})
    a = pd.concat([start, a[["hinf", "force"]], fold], ignore_index=True)
    b = pd.concat([after, b[["hinf", "force"]], end], ignore_index=True)
    return a, b


def _yank_panel(ax, gamma, hinf0, color, shade, label, det):
    """F(H_inf) branches at ``gamma`` and the followed yank path shaded with ``shade``."""
    from ..statics import branch_table

    df = branch_table(gamma, hinf_max=HINF_PLOT_MAX * 1.05, n=700)
    for contact, stable, seg in segments(df):
        ax.plot(seg.hinf, seg.force, color=color, **style_for(contact, stable))
    snaps = det.path.snaps
    h_snap = snaps[-1].hinf if snaps and snaps[-1].segment == len(det.path.segments) - 1 else None
    a, b = _followed(df, hinf0, h_snap)
    h_start = det.path.pieces[-1].hinf_start
    if h_snap is not None:
        ax.fill_between(a.hinf, 0.0, a.force, color=shade, lw=0, zorder=0)
        ax.fill_between(b.hinf, 0.0, b.force, color=shade, lw=0, zorder=0)
        f_hi = float(np.interp(h_snap, a.hinf, a.force))
        f_lo = float(np.interp(h_snap, b.hinf, b.force))
        ax.annotate("", xy=(h_snap, f_lo), xytext=(h_snap, f_hi),
                    arrowprops={"arrowstyle": "->", "color": color, "lw": 1.2})
    else:
        ax.fill_between(a.hinf, 0.0, a.force, color=shade, lw=0, zorder=0)
    ax.plot([], [], color=color, lw=1.6, label=label)
    return h_start, h_snap


def figure_12(gamma: float = GAMMA0, hinf0: float = HINF0, delta_gamma: float = DELTA_GAMMA):
    """`fig:WorkofAdhesion`: (a) yanking work at fixed Gamma; (b) peel then yank, with the saved area."""
    from ..detachment import peel_then_yank, yank

    y = yank(gamma, hinf0)
    p = peel_then_yank(gamma, hinf0, delta_gamma, yank_work=y.work)
    g1 = gamma - delta_gamma
    fig, (ax_a, ax_b) = new_figure(1, 2, size=(9.6, 3.8), sharey=True)
    # (a)
    _, h_snap = _yank_panel(ax_a, gamma, hinf0, "tab:blue", DARK, rf"$\Gamma = {gamma:g}$", y)
    ax_a.plot([hinf0], [_force_at(gamma, hinf0)], "ko", ms=4)
    ax_a.annotate("(i) start", (hinf0, _force_at(gamma, hinf0)), xytext=(6, 4), textcoords="offset points",
                  fontsize=8)
    if h_snap is not None:
        ax_a.annotate("(ii) snap", (h_snap, _force_at(gamma, h_snap, "large")), xytext=(5, 2),
                      textcoords="offset points", fontsize=8)
    ax_a.text(0.97, 0.95, f"yank: $W = {y.work:.4f}$\n(lost in snap {y.parts['lost_in_snap']:.4f})",
              transform=ax_a.transAxes, ha="right", va="top", fontsize=8)
    ax_a.set_title(r"(a) yanking at fixed $\Gamma$", fontsize=10, loc="left")
    # (b): the yank at the reduced Gamma; the light area is what it saves against (a)
    from ..statics import branch_table

    df0 = branch_table(gamma, hinf_max=HINF_PLOT_MAX * 1.05, n=700)
    a0, b0 = _followed(df0, hinf0, y.path.snaps[0].hinf if y.path.snaps else None)
    path0_h = np.concatenate([a0.hinf, b0.hinf])
    path0_f = np.concatenate([a0.force, b0.force])
    for contact, stable, seg in segments(df0):
        ax_b.plot(seg.hinf, seg.force, color="tab:blue", alpha=0.35, **style_for(contact, stable))
    h1_start, h1_snap = _yank_panel(ax_b, g1, hinf0, "tab:green", DARK, rf"$\Gamma = {g1:g}$ after (i)", p)
    df1 = branch_table(g1, hinf_max=HINF_PLOT_MAX * 1.05, n=700)
    a1, b1 = _followed(df1, hinf0, h1_snap)
    path1_h = np.concatenate([a1.hinf, b1.hinf])
    path1_f = np.concatenate([a1.force, b1.force])
    hh = np.linspace(hinf0, HINF_PLOT_MAX, 1500)
    f0 = np.interp(hh, path0_h, path0_f)
    f1 = np.interp(hh, path1_h, path1_f)
    ax_b.fill_between(hh, f1, f0, where=f0 > f1, color=LIGHT, lw=0, zorder=0)
    ax_b.plot([hinf0], [_force_at(g1, hinf0)], "ko", ms=4)
    ax_b.annotate("(ii) pull", (hinf0, _force_at(g1, hinf0)), xytext=(6, -10), textcoords="offset points",
                  fontsize=8)
    stretch = p.path.pieces[0].work if p.path.pieces[0].variable == "gamma" else 0.0
    ax_b.text(0.97, 0.95,
              f"(i) $\\Gamma$: {gamma:g} $\\to$ {g1:g}: $\\Delta U$ = {stretch:.4f}\n"
              f"(ii) pull: {p.work - stretch:.4f}\n"
              f"total $W$ = {p.work:.4f} ({100 * p.saving_vs_yank:.2f} % below yank)",
              transform=ax_b.transAxes, ha="right", va="top", fontsize=8)
    ax_b.set_title(r"(b) decrease $\Gamma$, then pull", fontsize=10, loc="left")
    from matplotlib.patches import Patch

    for ax in (ax_a, ax_b):
        ax.set_xlim(hinf0 * 0.5, HINF_PLOT_MAX)
        ax.set_ylim(0.0, None)
        ax.set_xlabel(r"edge height $H_\infty$")
    ax_a.set_ylabel(r"adhesive force $F$")
    ax_a.legend(handles=ax_a.get_legend_handles_labels()[0] + style_legend(ax_a)
                + [Patch(color=DARK, label=r"$\int F\,\mathrm{d}H_\infty$ (to $\infty$)")],
                loc="center right", frameon=False, fontsize=7)
    ax_b.legend(handles=ax_b.get_legend_handles_labels()[0]
                + [Patch(color=DARK, label="pull-off work at reduced $\\Gamma$"),
                   Patch(color=LIGHT, label="saved against (a)")], loc="center right", frameon=False, fontsize=7)
    return fig


def _force_at(gamma, hinf, which="large"):
    from ..statics import equilibria

    st = [e for e in equilibria(gamma, hinf) if e.stable]
    return (st[-1] if which == "large" else st[0]).force


def _draw_path(ax, pw, top, **kw):
    g = [v[0] for v in pw.vertices]
    h = [min(v[1], top) for v in pw.vertices]
    line, = ax.plot(g, h, **kw)
    if math.isinf(pw.vertices[-1][1]):
        ax.annotate("", xy=(g[-1], top), xytext=(g[-1], top * 0.7),
                    arrowprops={"arrowstyle": "->", "color": line.get_color(), "lw": 1.2})
    for s in pw.snaps:
        ax.plot([s.gamma], [s.hinf], "x", color=line.get_color(), ms=6, mew=1.5)
    return line


def figure_13(gamma: float = GAMMA0, hinf0: float = HINF0, delta_gamma: float = DELTA_GAMMA,
              n: int = 220):
    """`fig:DetachPaths`: yank (dashed), a peel-then-yank (solid) and the optimum (dotted) over the regime map."""
    from matplotlib.patches import Patch

    from ..detachment import optimal_detachment, peel_then_yank, yank
    from ..statics import regime_map
    from .statics_figs import draw_regime_boundaries

    gmin, gmax, hmin, hmax = 1.0, 1e4, 0.5, HINF_MAP_MAX
    g = np.geomspace(gmin, gmax, n)
    h = np.geomspace(hmin, hmax, n)
    ds = regime_map(g, h)
    code = np.where(ds.n_total.values == 0, 0.0, np.where(ds.n_contact.values > 0, 2.0, 1.0))
    fig, ax = new_figure(size=(5.6, 4.4))
    ax.contourf(g, h, code.T, levels=[-0.5, 0.5, 1.5, 2.5], colors=["0.6", "white", "#dbe8f6"])
    draw_regime_boundaries(ax, gmin, gmax, n_folds=200, lw=1.2)
    y = yank(gamma, hinf0)
    p = peel_then_yank(gamma, hinf0, delta_gamma, yank_work=y.work)
    o = optimal_detachment(gamma, hinf0)
    _draw_path(ax, y.path, hmax, color="k", ls="--", lw=1.6, label=f"yank, $W$ = {y.work:.4f}")
    _draw_path(ax, p.path, hmax, color="tab:green", ls="-", lw=1.8,
               label=rf"$\Delta\Gamma$ = {delta_gamma:g} then yank, $W$ = {p.work:.4f}")
    _draw_path(ax, o.path, hmax, color="tab:purple", ls=":", lw=2.4,
               label=rf"optimal $\Delta\Gamma$ = {o.delta_gamma:.2f}, $W$ = {o.work:.4f}")
    ax.plot([gamma], [hinf0], "o", color="k", ms=6, zorder=5)
    ax.annotate(r"$(\Gamma_0, H_0)$", (gamma, hinf0), xytext=(6, -12), textcoords="offset points", fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(gmin, gmax)
    ax.set_ylim(hmin, hmax)
    ax.set_xlabel(r"deformability $\Gamma$")
    ax.set_ylabel(r"edge height $H_\infty$")
    leg = ax.legend(handles=[Patch(facecolor="#dbe8f6", edgecolor="0.5", label="contact possible"),
                             Patch(facecolor="white", edgecolor="0.5", label="no contact"),
                             Patch(facecolor="0.6", edgecolor="0.5", label="flooded")],
                    loc="upper left", fontsize=7, framealpha=0.9)
    ax.add_artist(leg)
    ax.legend(loc="lower right", fontsize=7, framealpha=0.9)
    return fig


# ---------------------------------------------------------------------------
# dynamic detachment (fig:DynamicEnergy)
# ---------------------------------------------------------------------------
#: rates of figure 14a and of the sweep in 14b
RATES_14A = (0.1, 1.0, 10.0, 100.0)
RATES_14B = tuple(float(r) for r in np.geomspace(0.1, 1e3, 9))


@lru_cache(maxsize=64)
def _dynamic(gamma, hinf0, rate, cells):
    """Cached :func:`elastocap.detachment.dynamic.dynamic_yank` (14a and 14b share runs)."""
    from ..detachment.dynamic import dynamic_yank

    return dynamic_yank(gamma, hinf0, rate, cells=cells)


def figure_14a(gamma: float = GAMMA0, hinf0: float = HINF0, rates=RATES_14A, cells=None,
               hinf_max: float = HINF_PLOT_MAX):
    """`fig:DynamicEnergy` a: F against H_inf for several pulling rates, with the quasi-static curve."""
    from ..detachment import yank
    from ..statics import branch_table

    fig, ax = new_figure(size=(5.4, 3.9))
    df = branch_table(gamma, hinf_max=hinf_max * 1.05, n=700)
    y = yank(gamma, hinf0)
    a, b = _followed(df, hinf0, y.path.snaps[0].hinf if y.path.snaps else None)
    ax.plot(np.concatenate([a.hinf, b.hinf]), np.concatenate([a.force, b.force]), "k--", lw=1.4,
            label="quasi-static (fixed $\\Gamma$)")
    cmap = _colors(len(rates))
    for i, rate in enumerate(rates):
        d = _dynamic(float(gamma), float(hinf0), float(rate), cells)
        keep = d.hinf <= hinf_max
        lab = rf"$\dot H_\infty = {rate:g}$" + ("" if d.status == "detached" else f" ({d.status})")
        ax.plot(d.hinf[keep], d.force[keep], color=cmap[i], lw=1.5, label=lab)
    ax.set_xlim(hinf0 * 0.9, hinf_max)
    ax.set_ylim(0.0, None)
    ax.set_xlabel(r"edge height $H_\infty$")
    ax.set_ylabel(r"adhesive force $F$")
    ax.legend(frameon=False, fontsize=7, title=rf"$\Gamma = {gamma:g}$, $H_\infty(0) = {hinf0:g}$",
              title_fontsize=7)
    return fig


def _colors(n):
    from matplotlib import colormaps

    cm = colormaps["viridis"]
    return [cm(x) for x in np.linspace(0.0, 0.85, max(n, 1))]


def figure_14b(gamma: float = GAMMA0, hinf0: float = HINF0, rates=RATES_14B, cells=None):
    """`fig:DynamicEnergy` b: work of separation against pulling rate (log axis), with the quasi-static works."""
    from ..detachment import optimal_detachment, yank

    fig, ax = new_figure(size=(5.4, 3.9))
    ws, ok = [], []
    for rate in rates:
        d = _dynamic(float(gamma), float(hinf0), float(rate), cells)
        ws.append(d.work)
        ok.append(d.status == "detached")
    r, w, ok = np.asarray(rates), np.asarray(ws), np.asarray(ok)
    ax.plot(r[ok], w[ok], "x", color="tab:blue", ms=7, mew=1.6, label="dynamic yank")
    if np.any(~ok):
        ax.plot(r[~ok], w[~ok], "o", mfc="none", color="tab:blue", ms=6,
                label="dynamic yank, solver stopped (work to where it stopped + tail)")
    ax.axhline(yank(gamma, hinf0).work, color="k", ls="--", lw=1.3, label="quasi-static yank")
    ax.axhline(optimal_detachment(gamma, hinf0).work, color="tab:red", ls="-.", lw=1.3,
               label="optimal quasi-static (peel to contact loss)")
    ax.set_xscale("log")
    ax.set_xlabel(r"pulling rate $\dot H_\infty$")
    ax.set_ylabel(r"work of separation $W_{\mathrm{adh}}$")
    ax.legend(frameon=False, fontsize=7, loc="upper left")
    return fig
