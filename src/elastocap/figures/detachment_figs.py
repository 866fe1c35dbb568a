"""Detachment figures: `fig:WorkofAdhesion` (12), `fig:DetachPaths` (13), `fig:DynamicEnergy` (14a, 14b).

The data come from :mod:`elastocap.paperdata.detachment` (statics tables, quasi-static
detachment results, the cached dynamic yanks); these functions only plot.  The shaded
areas are the followed paths' ``int F dH_inf``.
"""

from __future__ import annotations

import math

import numpy as np

from ..paperdata import detachment as data
from ..paperdata.detachment import DELTA_GAMMA, GAMMA0, HINF0, HINF_MAP_MAX, HINF_PLOT_MAX, RATES_14A, RATES_14B  # noqa: F401
from .statics_figs import draw_regime_boundaries
from .style import new_figure, segments, style_for, style_legend

DARK = "0.45"
LIGHT = "0.82"


def _yank_panel(ax, panel, color, shade, label):
    """F(H_inf) branches of ``panel`` (a :class:`~elastocap.paperdata.detachment.YankPanel`) and its
    followed yank path shaded with ``shade``."""
    for contact, stable, seg in segments(panel.table):
        ax.plot(seg.hinf, seg.force, color=color, **style_for(contact, stable))
    a, b, h_snap = panel.before, panel.after, panel.h_snap
    if h_snap is not None:
        ax.fill_between(a.hinf, 0.0, a.force, color=shade, lw=0, zorder=0)
        ax.fill_between(b.hinf, 0.0, b.force, color=shade, lw=0, zorder=0)
        f_hi = float(np.interp(h_snap, a.hinf, a.force))
        f_lo = float(np.interp(h_snap, b.hinf, b.force))
        ax.annotate(
            "", xy=(h_snap, f_lo), xytext=(h_snap, f_hi), arrowprops={"arrowstyle": "->", "color": color, "lw": 1.2}
        )
    else:
        ax.fill_between(a.hinf, 0.0, a.force, color=shade, lw=0, zorder=0)
    ax.plot([], [], color=color, lw=1.6, label=label)


def figure_12(gamma: float = GAMMA0, hinf0: float = HINF0, delta_gamma: float = DELTA_GAMMA):
    """`fig:WorkofAdhesion`: (a) yanking work at fixed Gamma; (b) peel then yank, with the saved area."""
    d = data.data_12(gamma, hinf0, delta_gamma)
    y, p = d.yank.detachment, d.peeled.detachment
    g1 = gamma - delta_gamma
    fig, (ax_a, ax_b) = new_figure(1, 2, size=(9.6, 3.8), sharey=True)
    # (a)
    _yank_panel(ax_a, d.yank, "tab:blue", DARK, rf"$\Gamma = {gamma:g}$")
    h_snap = d.yank.h_snap
    f_start = float(d.yank.before.force.iloc[0])
    ax_a.plot([hinf0], [f_start], "ko", ms=4)
    ax_a.annotate("(i) start", (hinf0, f_start), xytext=(6, 4), textcoords="offset points", fontsize=8)
    if h_snap is not None:
        ax_a.annotate("(ii) snap", (h_snap, d.yank.snap_force), xytext=(5, 2), textcoords="offset points", fontsize=8)
    ax_a.text(
        0.97,
        0.95,
        f"yank: $W_{{\\mathrm{{sep}}}} = {y.work:.4f}$\n(lost in snap {y.parts['lost_in_snap']:.4f})",
        transform=ax_a.transAxes,
        ha="right",
        va="top",
        fontsize=8,
    )
    ax_a.set_title(r"(a) yanking at fixed $\Gamma$", fontsize=10, loc="left")
    # (b): the yank at the reduced Gamma; the light area is what it saves against (a)
    for contact, stable, seg in segments(d.reference.table):
        ax_b.plot(seg.hinf, seg.force, color="tab:blue", alpha=0.35, **style_for(contact, stable))
    _yank_panel(ax_b, d.peeled, "tab:green", DARK, rf"$\Gamma = {g1:g}$ after (i)")
    ax_b.fill_between(
        d.saved_h, d.saved_lower, d.saved_upper, where=d.saved_upper > d.saved_lower, color=LIGHT, lw=0, zorder=0
    )
    f_pull = float(d.peeled.before.force.iloc[0])
    ax_b.plot([hinf0], [f_pull], "ko", ms=4)
    ax_b.annotate("(ii) pull", (hinf0, f_pull), xytext=(6, -10), textcoords="offset points", fontsize=8)
    stretch = d.stretch_work
    ax_b.text(
        0.97,
        0.95,
        f"(i) $\\Gamma$: {gamma:g} $\\to$ {g1:g}: $\\Delta U$ = {stretch:.4f}\n"
        f"(ii) pull: {p.work - stretch:.4f}\n"
        f"total $W_{{\\mathrm{{sep}}}}$ = {p.work:.4f} ({100 * p.saving_vs_yank:.2f} % below yank)",
        transform=ax_b.transAxes,
        ha="right",
        va="top",
        fontsize=8,
    )
    ax_b.set_title(r"(b) decrease $\Gamma$, then pull", fontsize=10, loc="left")
    from matplotlib.patches import Patch

    for ax in (ax_a, ax_b):
        ax.set_xlim(hinf0 * 0.5, HINF_PLOT_MAX)
        ax.set_ylim(0.0, None)
        ax.set_xlabel(r"edge height $H_\infty$")
    ax_a.set_ylabel(r"adhesive force $F$")
    ax_a.legend(
        handles=ax_a.get_legend_handles_labels()[0]
        + style_legend(ax_a)
        + [Patch(color=DARK, label=r"$\int F\,\mathrm{d}H_\infty$ (to $\infty$)")],
        loc="center right",
        frameon=False,
        fontsize=7,
    )
    ax_b.legend(
        handles=ax_b.get_legend_handles_labels()[0]
        + [
            Patch(color=DARK, label="pull-off work at reduced $\\Gamma$"),
            Patch(color=LIGHT, label="saved against (a)"),
        ],
        loc="center right",
        frameon=False,
        fontsize=7,
    )
    return fig


def _draw_path(ax, pw, top, **kw):
    g = [v[0] for v in pw.vertices]
    h = [min(v[1], top) for v in pw.vertices]
    (line,) = ax.plot(g, h, **kw)
    if math.isinf(pw.vertices[-1][1]):
        ax.annotate(
            "",
            xy=(g[-1], top),
            xytext=(g[-1], top * 0.7),
            arrowprops={"arrowstyle": "->", "color": line.get_color(), "lw": 1.2},
        )
    for s in pw.snaps:
        ax.plot([s.gamma], [s.hinf], "x", color=line.get_color(), ms=6, mew=1.5)
    return line


def figure_13(gamma: float = GAMMA0, hinf0: float = HINF0, delta_gamma: float = DELTA_GAMMA, n: int = 220):
    """`fig:DetachPaths`: yank (dashed), a peel-then-yank (solid) and the optimum (dotted) over the regime map."""
    from matplotlib.patches import Patch

    d = data.data_13(gamma, hinf0, delta_gamma, n)
    gmin, gmax, hmin, hmax = d.limits
    fig, ax = new_figure(size=(5.6, 4.4))
    ax.contourf(d.gamma, d.hinf, d.code.T, levels=[-0.5, 0.5, 1.5, 2.5], colors=["0.6", "white", "#dbe8f6"])
    draw_regime_boundaries(ax, d.boundaries, lw=1.2)
    y, p, o = d.yank, d.peel, d.optimal
    _draw_path(ax, y.path, hmax, color="k", ls="--", lw=1.6, label=rf"yank, $W_{{\mathrm{{sep}}}}$ = {y.work:.4f}")
    _draw_path(
        ax,
        p.path,
        hmax,
        color="tab:green",
        ls="-",
        lw=1.8,
        label=rf"$\Delta\Gamma$ = {delta_gamma:g} then yank, $W_{{\mathrm{{sep}}}}$ = {p.work:.4f}",
    )
    _draw_path(
        ax,
        o.path,
        hmax,
        color="tab:purple",
        ls=":",
        lw=2.4,
        label=rf"optimal $\Delta\Gamma$ = {o.delta_gamma:.2f}, $W_{{\mathrm{{sep}}}}$ = {o.work:.4f}",
    )
    ax.plot([gamma], [hinf0], "o", color="k", ms=6, zorder=5)
    ax.annotate(r"$(\Gamma_0, H_0)$", (gamma, hinf0), xytext=(6, -12), textcoords="offset points", fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(gmin, gmax)
    ax.set_ylim(hmin, hmax)
    ax.set_xlabel(r"deformability $\Gamma$")
    ax.set_ylabel(r"edge height $H_\infty$")
    leg = ax.legend(
        handles=[
            Patch(facecolor="#dbe8f6", edgecolor="0.5", label="contact possible"),
            Patch(facecolor="white", edgecolor="0.5", label="no contact"),
            Patch(facecolor="0.6", edgecolor="0.5", label="flooded"),
        ],
        loc="upper left",
        fontsize=7,
        framealpha=0.9,
    )
    ax.add_artist(leg)
    ax.legend(loc="lower right", fontsize=7, framealpha=0.9)
    return fig


# ---------------------------------------------------------------------------
# dynamic detachment (fig:DynamicEnergy)
# ---------------------------------------------------------------------------
def figure_14a(
    gamma: float = GAMMA0, hinf0: float = HINF0, rates=RATES_14A, cells=None, hinf_max: float = HINF_PLOT_MAX
):
    """`fig:DynamicEnergy` a: F against H_inf for several pulling rates, with the quasi-static curve."""
    d = data.data_14a(gamma, hinf0, rates, cells, hinf_max)
    fig, ax = new_figure(size=(5.4, 3.9))
    ax.plot(*d.quasi_static_path, "k--", lw=1.4, label="quasi-static (fixed $\\Gamma$)")
    cmap = _colors(len(d.rates))
    for i, (rate, run) in enumerate(zip(d.rates, d.runs)):
        keep = run.pull_hinf <= hinf_max
        lab = rf"$\dot H_\infty = {rate:g}$" + ("" if run.status == "detached" else f" ({run.status})")
        ax.plot(run.pull_hinf[keep], run.pull_force[keep], color=cmap[i], lw=1.5, label=lab)
    ax.set_xlim(hinf0 * 0.9, hinf_max)
    ax.set_ylim(0.0, None)
    ax.set_xlabel(r"edge height $H_\infty$")
    ax.set_ylabel(r"adhesive force $F$")
    ax.legend(frameon=False, fontsize=7, title=rf"$\Gamma = {gamma:g}$, $H_\infty(0) = {hinf0:g}$", title_fontsize=7)
    return fig


def _colors(n):
    from matplotlib import colormaps

    cm = colormaps["viridis"]
    return [cm(x) for x in np.linspace(0.0, 0.85, max(n, 1))]


def figure_14b(gamma: float = GAMMA0, hinf0: float = HINF0, rates=RATES_14B, cells=None):
    """`fig:DynamicEnergy` b: work of separation against pulling rate (log axis), with the quasi-static works."""
    d = data.data_14b(gamma, hinf0, rates, cells)
    fig, ax = new_figure(size=(5.4, 3.9))
    r = np.asarray(d.rates)
    w = np.asarray([run.work for run in d.runs])
    ok = np.asarray([run.status == "detached" for run in d.runs])
    ax.plot(r[ok], w[ok], "x", color="tab:blue", ms=7, mew=1.6, label="dynamic yank")
    if np.any(~ok):
        ax.plot(
            r[~ok],
            w[~ok],
            "o",
            mfc="none",
            color="tab:blue",
            ms=6,
            label="dynamic yank, solver stopped (work to where it stopped + tail)",
        )
    ax.axhline(d.yank_work, color="k", ls="--", lw=1.3, label="quasi-static yank")
    ax.axhline(d.optimal_work, color="tab:red", ls="-.", lw=1.3, label="optimal quasi-static (peel to contact loss)")
    ax.set_xscale("log")
    ax.set_xlabel(r"pulling rate $\dot H_\infty$")
    ax.set_ylabel(r"work of separation $W_{\mathrm{sep}}$")
    ax.legend(frameon=False, fontsize=7, loc="upper left")
    return fig
