"""Figures of the section 'Dynamics': ``fig:DynamicForce`` (9a, 9b) and ``fig:DimpleFormation`` (10).

The runs come from :mod:`elastocap.paperdata.dynamics` (cached, one per curve); these
functions only plot.  Keyword arguments make quicker, coarser versions (``FIGURES[name].quick``).
"""

from __future__ import annotations

import numpy as np

from ..paperdata import dynamics as data
from ..paperdata.dynamics import FLOOR_9A, GAMMAS_9A, GAMMAS_9B, HINF, T_END_9B, T_MIN_9B, TIMES_10
from .style import new_figure

__all__ = ["figure_9a", "figure_9b", "figure_10"]


def figure_9a(gammas=GAMMAS_9A, hinf: float = HINF, cells: int | None = None):
    """``fig:DynamicForce`` (a): exponential approach F - F_inf, non-contacting, with sigma slopes."""
    runs = data.data_9a(gammas, hinf, cells)
    fig, ax = new_figure(size=(5.0, 3.8))
    t_max = 0.0
    for k, g in enumerate(gammas):
        if g not in runs:
            continue
        a = runs[g]
        sigma, t_end = a.sigma, a.t_end
        t_max = max(t_max, t_end)
        dF = a.deficit
        keep = np.abs(dF) > FLOOR_9A
        color = f"C{k}"
        ax.semilogy(a.t[keep], np.abs(dF[keep]), color=color, lw=1.4, label=rf"$\Gamma = {g:g}$")
        mid = np.flatnonzero(keep)[len(np.flatnonzero(keep)) // 2]
        tt = np.array([a.t[mid] - 0.25 * t_end, a.t[mid] + 0.25 * t_end])
        ax.semilogy(tt, 3 * abs(dF[mid]) * np.exp(sigma * (tt - a.t[mid])), "--", color=color, lw=1.0)
    ax.set_xlabel(r"time $t$")
    ax.set_ylabel(r"$|F - F_\infty| / F_\infty$")
    ax.set_xlim(0, t_max)
    ax.set_title(rf"(a) non-contacting, $H_\infty = {hinf:g}$ (dashed: slope $\sigma$ of Ap:LinStab)", fontsize=9)
    ax.legend(frameon=False)
    return fig


def figure_9b(gammas=GAMMAS_9B, hinf: float = HINF, t_end: float = T_END_9B, cells: int | None = None):
    """``fig:DynamicForce`` (b): power-law approach F_inf - F in the contacting regime."""
    d = data.data_9b(gammas, hinf, t_end, cells)
    runs = d.runs
    fig, ax = new_figure(size=(5.0, 3.8))
    for k, g in enumerate(gammas):
        if g not in runs:
            continue  # only contacting equilibria belong in this panel
        a = runs[g]
        dF = a.deficit
        keep = (a.t > T_MIN_9B) & (dF > 0)
        film = getattr(a, "film", 0.0)
        ax.loglog(
            a.t[keep],
            dF[keep],
            color=f"C{k}",
            lw=1.4,
            ls="-" if film == 0 else "--",
            label=rf"$\Gamma = {g:g}$"
            + ("" if film == 0 else rf", thin film $\epsilon = {film:g}$")
            + ("" if a.status == "completed" else f" ({a.status} at t = {a.t_stop:.2g})"),
        )
    tt = np.array([1e2, t_end])
    ax.loglog(tt, 0.3 * (tt / tt[0]) ** -0.25 * 1e-1, "k:", lw=1.0, label=r"$\propto t^{-1/4}$")
    ax.set_xlabel(r"time $t$")
    ax.set_ylabel(r"$(F_\infty - F) / F_\infty$")
    ax.set_title(rf"(b) contacting, $H_\infty = {hinf:g}$", fontsize=10)
    ax.legend(frameon=False, fontsize=7)
    if d.flood_hinf > hinf:  # no equilibrium below the flooding height
        ax.text(
            0.98,
            0.02,
            rf"$\Gamma = 10^{{{np.log10(d.floods_gamma):.0f}}}$ floods at $H_\infty = {hinf:g}$ "
            rf"(flooding below $H_\infty$ = {d.flood_hinf:.3g})",
            transform=ax.transAxes,
            fontsize=7,
            color="0.3",
            ha="right",
        )
    ax.text(
        0.98,
        0.07,
        "solid: the paper's sharp model; dashed: with a thin film",
        transform=ax.transAxes,
        fontsize=7,
        color="0.3",
        ha="right",
    )
    ax.set_ylim(1e-5, 2.0)
    return fig


def figure_10(gamma: float = 100.0, hinf: float = HINF, times=TIMES_10, cells: int | None = None):
    """``fig:DimpleFormation``: membrane and drop cross-sections at six times (dimple trapping)."""
    snaps = data.data_10(gamma, hinf, times, cells)
    fig, axes = new_figure(2, 3, size=(8.4, 4.4), sharex=True, sharey=True)
    for ax, snap in zip(axes.ravel(), snaps):
        R, H, rm = snap.r, snap.h, snap.r_m
        wet = np.abs(R) <= rm
        ax.fill_between(R[wet], 0.0, H[wet], color="tab:blue", alpha=0.35, lw=0, label="liquid")
        ax.plot(R, H, color="k", lw=1.6, label="membrane")
        ax.axhspan(-0.6, 0.0, color="0.6")  # the rigid plate
        ax.plot([-1, -1], [hinf, hinf + 0.6], color="0.3", lw=4)
        ax.plot([1, 1], [hinf, hinf + 0.6], color="0.3", lw=4)
        ax.set_title(rf"$t = {snap.t:.3g}$", fontsize=9)
        ax.set_xlim(-1.05, 1.05)
        ax.set_ylim(-0.6, hinf + 0.8)
    for ax in axes[-1]:
        ax.set_xlabel(r"$R$")
    for ax in axes[:, 0]:
        ax.set_ylabel(r"$H$")
    axes[0, 0].legend(frameon=False, fontsize=7, loc="upper center")
    fig.suptitle(rf"$\Gamma = {gamma:g}$, $H_\infty = {hinf:g}$ (vertical scale exaggerated)", fontsize=10)
    return fig
