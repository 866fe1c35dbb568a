"""Figures 2-4 of the paper: `fig:EqlForce` (a, b), `fig:Bifurcation` (a, b), `fig:Multiple Solns`.

The data come from :mod:`elastocap.paperdata.statics`; these functions only plot.
"""

from __future__ import annotations

import numpy as np

from ..paperdata import statics as data
from ..paperdata.statics import GAMMA_3, GAMMAS_2A, HINF_INSET, HINFS_2B  # noqa: F401 (figure defaults)
from .style import RIGID, new_figure, segments, style_for, style_legend

COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")


def _plot_branches(ax, df, x, y, color, label=None):
    first = True
    for contact, stable, seg in segments(df):
        ax.plot(seg[x], seg[y], color=color, label=label if first else None, **style_for(contact, stable))
        first = False


def figure_2a(hinf_max: float = 300.0, n: int = 600):
    """`fig:EqlForce` (a): F against H_inf at fixed Gamma, with the rigid result 2/H_inf^2."""
    d = data.data_2a(hinf_max, n)
    fig, ax = new_figure(size=(5.0, 3.8))
    for (g, df), color in zip(d.tables.items(), COLORS):
        _plot_branches(ax, df, "hinf", "force", color, label=rf"$\Gamma = 10^{{{int(np.log10(g))}}}$")
        ax.plot(df.hinf.iloc[-1], df.force.iloc[-1], "o", color=color, ms=5)  # flooding, R_M -> 1
    ax.plot(*d.rigid, label=r"rigid, $\Gamma = 0$", **RIGID)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(0.3, hinf_max)
    ax.set_xlabel(r"edge height $H_\infty$")
    ax.set_ylabel(r"adhesive force $F$")
    leg1 = ax.legend(loc="lower left", frameon=False)
    ax.add_artist(leg1)
    ax.legend(handles=style_legend(ax), loc="upper right", frameon=False)
    ax.set_title(r"(a) $F(\Gamma, H_\infty)$ at fixed $\Gamma$", fontsize=10)
    return fig


def figure_2b(gamma_min: float = 1e-2, gamma_max: float = 1e5, n: int = 500):
    """`fig:EqlForce` (b): F against Gamma at fixed H_inf."""
    d = data.data_2b(gamma_min, gamma_max, n)
    fig, ax = new_figure(size=(5.0, 3.8))
    for (hinf, df), color in zip(d.tables.items(), COLORS):
        _plot_branches(ax, df, "gamma", "force", color, label=rf"$H_\infty = {hinf:g}$")
        last = df.iloc[-1]
        if last.r_m > 0.99:
            ax.plot(last.gamma, last.force, "o", color=color, ms=5)  # flooding, R_M -> 1
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(gamma_min, gamma_max)
    ax.set_xlabel(r"deformability $\Gamma$")
    ax.set_ylabel(r"adhesive force $F$")
    leg1 = ax.legend(loc="upper left", frameon=False)
    ax.add_artist(leg1)
    ax.legend(handles=style_legend(ax), loc="lower right", frameon=False)
    ax.set_title(r"(b) $F(\Gamma, H_\infty)$ at fixed $H_\infty$", fontsize=10)
    return fig


def figure_3a(gamma: float = GAMMA_3, hinf_inset: float = HINF_INSET):
    """`fig:Bifurcation` (a): R_M (blue) and C (red) against H_inf at Gamma = 100, inset profiles."""
    d = data.data_3a(gamma, hinf_inset)
    df = d.table
    fig, ax = new_figure(size=(5.0, 3.8))
    _plot_branches(ax, df, "hinf", "r_m", "tab:blue", label=r"$R_M$")
    _plot_branches(ax, df[df.contact], "hinf", "c", "tab:red", label=r"$C$")
    for e in d.inset_states:
        ax.plot(hinf_inset, e.r_m, "o", mfc="none", mec="tab:blue", ms=7)
    ax.set_xlabel(r"edge height $H_\infty$")
    ax.set_ylabel(r"$R_M$, $C$")
    ax.set_xlim(df.hinf.min() * 0.9, 20.0)
    ax.set_ylim(0.0, 1.0)
    ax.legend(
        handles=ax.get_legend_handles_labels()[0][:2] + style_legend(ax), loc="lower left", frameon=False, fontsize=7
    )
    ax.set_title(rf"(a) $\Gamma = {gamma:g}$", fontsize=10)
    ins = ax.inset_axes([0.55, 0.52, 0.42, 0.36])
    r = d.inset_r
    for e, h in zip(d.inset_states, d.inset_profiles):
        lab = "contact" if e.contact else "no contact"
        ins.plot(r, h, color="tab:red", **style_for(e.contact, True), label=lab)
        wet = r <= e.r_m
        ins.fill_between(r[wet], 0.0, h[wet], color="tab:blue", alpha=0.25, lw=0)
    ins.axhline(0.0, color="0.3", lw=2.0)
    ins.set_xlim(0, 1)
    ins.set_ylim(-0.3, hinf_inset * 1.05)
    ins.set_xlabel(r"$R$", fontsize=7, labelpad=0)
    ins.set_ylabel(r"$H$", fontsize=7, labelpad=0)
    ins.tick_params(labelsize=6)
    ins.set_title(rf"$H_\infty = {hinf_inset:g}$", fontsize=7, pad=2)
    return fig


def figure_3b(gamma: float = GAMMA_3):
    """`fig:Bifurcation` (b): meniscus height H_M against H_inf at Gamma = 100; dotted H_M = H_inf."""
    df = data.data_3b(gamma).table
    fig, ax = new_figure(size=(5.0, 3.8))
    _plot_branches(ax, df, "hinf", "h_m", "tab:blue", label=r"$H_M$")
    h = np.linspace(0.0, 20.0, 10)
    ax.plot(h, h, label=r"$H_M = H_\infty$", **RIGID)
    ax.set_xlim(df.hinf.min() * 0.9, 20.0)
    ax.set_ylim(0.0, 20.0)
    ax.set_xlabel(r"edge height $H_\infty$")
    ax.set_ylabel(r"meniscus height $H_M$")
    leg1 = ax.legend(loc="upper left", frameon=False)
    ax.add_artist(leg1)
    ax.legend(handles=style_legend(ax), loc="lower right", frameon=False)
    ax.set_title(rf"(b) $\Gamma = {gamma:g}$", fontsize=10)
    return fig


def draw_regime_boundaries(ax, boundaries, *, lw=1.6):
    """The regime boundaries of `fig:Multiple Solns` (:class:`~elastocap.paperdata.statics.RegimeBoundaries`)."""
    for name, sub in boundaries.folds.groupby("fold"):
        ax.plot(sub.gamma, sub.hinf, "k-", lw=lw, label="folds" if name == "lower" else None)
    on = boundaries.onset
    ax.plot(on.gamma, on.hinf, color="tab:red", ls="--", lw=0.875 * lw, label=r"contact onset $H(0)=0$")
    fl = boundaries.flood
    ax.plot(fl.gamma, fl.hinf, color="tab:blue", lw=lw, label=r"flooding $R_M = 1$")


REGIONS = [  # (label, hatch, facecolor)
    ("flooded", "", "0.85"),
    ("1 NC", "///", "white"),
    ("1 C", "\\\\\\", "white"),
    ("3 (1 C + 2 NC)", "xx", "white"),
    ("3 (2 C + 1 NC)", "++", "white"),
]


def figure_4(
    gamma_min: float = 1e-2, gamma_max: float = 1e5, hinf_min: float = 0.3, hinf_max: float = 300.0, n: int = 300
):
    """`fig:Multiple Solns`: number and type of equilibria over (Gamma, H_inf), with computed boundaries."""
    from matplotlib.patches import Patch

    d = data.data_4(gamma_min, gamma_max, hinf_min, hinf_max, n)
    g, h, code = d.gamma, d.hinf, d.code
    fig, ax = new_figure(size=(5.4, 4.2))
    for i, (_name, hatch, face) in enumerate(REGIONS):
        mask = np.where(code == i, 1.0, np.nan)
        if np.all(np.isnan(mask)):
            continue
        cs = ax.contourf(g, h, mask.T, levels=[0.5, 1.5], colors=[face], hatches=[hatch])
        for coll in getattr(cs, "collections", [cs]):
            coll.set_edgecolor("0.45")
            coll.set_linewidth(0.0)
    draw_regime_boundaries(ax, d.boundaries, lw=1.6)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(gamma_min, gamma_max)
    ax.set_ylim(hinf_min, hinf_max)
    ax.set_xlabel(r"deformability $\Gamma$")
    ax.set_ylabel(r"edge height $H_\infty$")
    patches = [
        Patch(
            facecolor=face,
            edgecolor="0.45",
            hatch=hatch,
            label=name.replace("NC", "non-contact").replace(" C", " contact"),
        )
        for name, hatch, face in REGIONS
    ]
    leg = ax.legend(handles=patches, loc="upper left", fontsize=7, title="equilibria", title_fontsize=7, framealpha=0.9)
    ax.add_artist(leg)
    ax.legend(loc="lower right", fontsize=7, framealpha=0.9)
    return fig
