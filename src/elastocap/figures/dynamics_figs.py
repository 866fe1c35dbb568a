"""Figures of the section 'Dynamics': ``fig:DynamicForce`` (9a, 9b) and ``fig:DimpleFormation`` (10).

Each function runs :func:`elastocap.dynamics.simulate` and the statics / linear-stability
library and only plots; keyword arguments make quicker, coarser versions (``QUICK_OPTIONS``).
"""

from __future__ import annotations

import numpy as np

from .style import new_figure

__all__ = ["figure_9a", "figure_9b", "figure_10"]

HINF = 5.0
GAMMAS_9A = (0.5, 1.0, 2.0, 5.0)
GAMMAS_9B = (20.0, 50.0, 100.0, 150.0, 1000.0)  # 20 is non-contacting at H_inf = 5: skipped
T_END_9B = 1e5
TIMES_10 = (0.0, 1e-3, 1e-2, 0.1, 1.0, 100.0)
#: |F - F_inf|/F_inf below this is mesh error, not dynamics: not plotted in 9a
FLOOR_9A = 1e-7


def figure_9a(gammas=GAMMAS_9A, hinf: float = HINF, cells: int | None = None):
    """``fig:DynamicForce`` (a): exponential approach F - F_inf, non-contacting, with sigma slopes."""
    from ..dynamics import simulate
    from ..statics import equilibria

    try:
        from ..dynamics import growth_rate
    except (ImportError, AttributeError):
        growth_rate = None
    fig, ax = new_figure(size=(5.0, 3.8))
    t_max = 0.0
    for k, g in enumerate(gammas):
        eq = [e for e in equilibria(g, hinf) if e.stable and not e.contact]
        if not eq:
            continue
        eq = eq[0]
        sigma = growth_rate(eq) if growth_rate is not None else None
        t_end = 12.0 / abs(sigma) if sigma else 1e-3
        t_max = max(t_max, t_end)
        times = np.linspace(t_end / 400, t_end, 400)
        res = simulate(g, hinf, t_end, times=times, mesh=cells, rtol=1e-10, atol=1e-14)
        dF = (eq.force - res.force) / eq.force
        keep = np.abs(dF) > FLOOR_9A
        color = f"C{k}"
        ax.semilogy(res.t[keep], np.abs(dF[keep]), color=color, lw=1.4, label=rf"$\Gamma = {g:g}$")
        if sigma:
            mid = np.flatnonzero(keep)[len(np.flatnonzero(keep)) // 2]
            tt = np.array([res.t[mid] - 0.25 * t_end, res.t[mid] + 0.25 * t_end])
            ax.semilogy(tt, 3 * abs(dF[mid]) * np.exp(sigma * (tt - res.t[mid])), "--",
                        color=color, lw=1.0)
    ax.set_xlabel(r"time $t$")
    ax.set_ylabel(r"$|F - F_\infty| / F_\infty$")
    ax.set_xlim(0, t_max)
    ax.set_title(rf"(a) non-contacting, $H_\infty = {hinf:g}$ (dashed: slope $\sigma$ of Ap:LinStab)",
                 fontsize=9)
    ax.legend(frameon=False)
    return fig


def figure_9b(gammas=GAMMAS_9B, hinf: float = HINF, t_end: float = T_END_9B, cells: int | None = None):
    """``fig:DynamicForce`` (b): power-law approach F_inf - F in the contacting regime."""
    from ..dynamics import simulate
    from ..statics import equilibria

    fig, ax = new_figure(size=(5.0, 3.8))
    for k, g in enumerate(gammas):
        eq = [e for e in equilibria(g, hinf) if e.stable]
        if not eq or not eq[-1].contact:
            continue  # only contacting equilibria belong in this panel
        eq = eq[-1]
        res = simulate(g, hinf, t_end, mesh=cells)
        dF = (eq.force - res.force) / eq.force
        keep = (res.t > 1e-4) & (dF > 0)
        ax.loglog(res.t[keep], dF[keep], color=f"C{k}", lw=1.4,
                  label=rf"$\Gamma = {g:g}$" + ("" if res.status == "completed"
                                                 else f" ({res.status} at t = {res.t[-1]:.2g})"))
    tt = np.array([1e2, t_end])
    ax.loglog(tt, 0.3 * (tt / tt[0]) ** -0.25 * 1e-1, "k:", lw=1.0, label=r"$\propto t^{-1/4}$")
    ax.set_xlabel(r"time $t$")
    ax.set_ylabel(r"$(F_\infty - F) / F_\infty$")
    ax.set_title(rf"(b) contacting, $H_\infty = {hinf:g}$", fontsize=10)
    ax.legend(frameon=False)
    return fig


def figure_10(gamma: float = 100.0, hinf: float = HINF, times=TIMES_10, cells: int | None = None):
    """``fig:DimpleFormation``: membrane and drop cross-sections at six times (dimple trapping)."""
    from ..dynamics import simulate

    out = np.asarray([t for t in times if t > 0], dtype=float)
    res = simulate(gamma, hinf, float(out.max()), times=out, mesh=cells)
    fig, axes = new_figure(2, 3, size=(8.4, 4.4), sharex=True, sharey=True)
    for ax, t in zip(axes.ravel(), times):
        k = int(np.argmin(np.abs(res.t - t)))
        r, h = res.profile(k)
        R = np.concatenate([-r[::-1], r])
        H = np.concatenate([h[::-1], h])
        rm = res.r_m[k]
        wet = np.abs(R) <= rm
        ax.fill_between(R[wet], 0.0, H[wet], color="tab:blue", alpha=0.35, lw=0, label="liquid")
        ax.plot(R, H, color="k", lw=1.6, label="membrane")
        ax.axhspan(-0.6, 0.0, color="0.6")  # the rigid plate
        ax.plot([-1, -1], [hinf, hinf + 0.6], color="0.3", lw=4)
        ax.plot([1, 1], [hinf, hinf + 0.6], color="0.3", lw=4)
        ax.set_title(rf"$t = {res.t[k]:.3g}$", fontsize=9)
        ax.set_xlim(-1.05, 1.05)
        ax.set_ylim(-0.6, hinf + 0.8)
    for ax in axes[-1]:
        ax.set_xlabel(r"$R$")
    for ax in axes[:, 0]:
        ax.set_ylabel(r"$H$")
    axes[0, 0].legend(frameon=False, fontsize=7, loc="upper center")
    fig.suptitle(rf"$\Gamma = {gamma:g}$, $H_\infty = {hinf:g}$ (vertical scale exaggerated)",
                 fontsize=10)
    return fig
