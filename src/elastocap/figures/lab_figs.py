"""Dimensional figures of the virtual laboratory: `fig:Experiment` (6, 6d), `fig:TensionChange` (7), `fig:WaitExpt` (9d).

``figure_6``: the equilibrium theory of ``fig:Experiment`` in SI units for the
paper's three experiments (presets ``experiment-1..3``): adhesion force (mN)
and meniscus radius (mm) against the clamp height h_inf (mm), styled as
``fig:EqlForce`` (thick solid: contact, thin solid: no contact, dashed:
unstable).  The curves come from :meth:`elastocap.lab.PhysicalSystem.branch_table`.

The data (tables, protocol runs, adhesion tests) come from :mod:`elastocap.paperdata.lab`;
these functions only plot.
"""

from __future__ import annotations

import numpy as np

from ..paperdata import lab as data
from ..paperdata.adhesion_map import MAP_ADHESIONS, MAP_CELLS, MAP_FILMS_NM, MAP_VISCOSITIES, MAP_WAITS
from ..paperdata.lab import (  # noqa: F401
    APPROACH_GAP_9D,
    APPROACH_WAITS_9D,
    EXPERIMENTS,
    FILMS_7,
    FINAL_T_7,
    GAP_MAX,
    HOLD_7,
    RAMP_7,
    T_MAX_9D,
    WAITS_9D,
)
from .style import new_figure, segments, style_for, style_legend


def figure_6(gap_max: float = GAP_MAX, n: int = 500):
    """Force and meniscus radius against h_inf for the three experiments of `fig:Experiment`."""
    tables = data.data_6(gap_max, n)
    fig, (ax_f, ax_r) = new_figure(1, 2, size=(9.0, 3.8))
    for name, color in EXPERIMENTS:
        s, df = tables[name]
        label = (
            rf"$T = {s.tension:g}$ N/m, $V = {s.volume * 1e9:.2g}\,\mu$L "
            rf"($\Gamma = {s.gamma:.0f}$)"
        )
        first = True
        for contact, stable, seg in segments(df):
            kw = style_for(contact, stable)
            ax_f.plot(seg.gap_mm, seg.force_mN, color=color, label=label if first else None, **kw)
            ax_r.plot(seg.gap_mm, seg.r_mm, color=color, **kw)
            first = False
        end = df.iloc[-1]  # flooding, r_M -> L
        ax_f.plot(end.gap_mm, end.force_mN, "o", color=color, ms=4)
        ax_r.plot(end.gap_mm, end.r_mm, "o", color=color, ms=4)
    for ax in (ax_f, ax_r):
        ax.set_xlabel(r"clamp height $h_\infty$ (mm)")
        ax.set_xlim(0.0, gap_max * 1e3)
    ax_f.set_yscale("log")
    ax_f.set_ylabel(r"adhesive force $f$ (mN)")
    ax_r.set_ylabel(r"meniscus radius $r_M$ (mm)")
    ax_r.set_ylim(0.0, None)
    leg = ax_f.legend(loc="upper right", frameon=False, fontsize=7)
    ax_f.add_artist(leg)
    ax_r.legend(handles=style_legend(ax_r), loc="upper right", frameon=False, fontsize=7)
    ax_f.set_title("(a) force, equilibrium theory", fontsize=10)
    ax_r.set_title("(b) meniscus radius", fontsize=10)
    return fig


# ---------------------------------------------------------------------------- figure 9d
#: the paper's observations (sec:AdhesionTest): dropped at once up to 4 s, held for hours from
#: ~10 s, overnight (> 12 h) at 15 s
PAPER_DROP, PAPER_HOLD, PAPER_OVERNIGHT = 4.0, 10.0, (15.0, 12 * 3600.0)


def figure_9d(
    t_waits=WAITS_9D,
    approach_waits=APPROACH_WAITS_9D,
    t_max: float = T_MAX_9D,
    cells: int | None = None,
    map_adhesions=MAP_ADHESIONS,
    map_films=MAP_FILMS_NM,
    map_waits=MAP_WAITS,
    map_viscosities=MAP_VISCOSITIES,
    map_cells: int | None = MAP_CELLS,
):
    """``fig:WaitExpt`` (d) at the test's own parameters: hold time against wait time, 2.7 g.

    The load-test preset (Gamma = 1652, h_inf = 0.3 mm) with the dynamics' default thin film
    (eps = 1e-3, 44 nm): (a) ``t_hold(t_wait)`` from :func:`elastocap.lab.adhesion.adhesion_test`
    (hold the gap, then force control with the load) for the membrane from the flat start at
    0.3 mm and after lowering the clamp from 0.9 mm at 5 um/s, and for the sheet with its own
    bending stiffness (beta = 4.9e-5) from the flat start; (b) the force during the wait against
    the load and the static contacting force; (c) the map of :mod:`elastocap.paperdata.adhesion_map`
    (the ``map_*`` axes): the force at lift over the load against the film, per adhesion W and viscosity,
    after the longest wait (filled: the load held).  The paper's observations are shaded.  In the
    model the meniscus seals on the film within a second and the sealed drop keeps the force near
    that of a dry membrane (4-7 mN) for far longer than the waits of the experiment.
    """
    d = data.data_9d(
        t_waits, approach_waits, t_max, cells, map_adhesions, map_films, map_waits, map_viscosities, map_cells
    )
    base, load_n = d.system, d.load
    fig, (ax, axf, axm) = new_figure(1, 3, size=(15.0, 4.0))
    for a in (ax, axf):
        a.axvspan(1e-3, PAPER_DROP, color="#d62728", alpha=0.08, lw=0)
        a.axvspan(PAPER_HOLD, 1e5, color="#2ca02c", alpha=0.10, lw=0)
    y_top, y_bot = 3e5, 1e-3
    ax.text(0.6, 1.5e4, "experiment:\nload dropped\nat once\n($t_{wait}\\leq 4$ s)", fontsize=7, color="#a01010")
    ax.text(120.0, 1.5e4, "experiment:\nheld for hours\n($t_{wait}\\gtrsim 10$ s)", fontsize=7, color="#1a6e1a")
    ax.plot(*PAPER_OVERNIGHT, "*", color="#1a6e1a", ms=11, label="experiment: 15 s, held overnight")
    eps_nm = base.film_thickness_used * 1e9
    for tests, color, marker, lab in (
        (d.tests_flat, "#1f3b73", "o", "flat start at 0.3 mm"),
        (d.tests_approach, "#e3a505", "s", f"lowered from {APPROACH_GAP_9D * 1e3:g} mm at 5 $\\mu$m/s"),
        (d.tests_sheet, "#8c2d9c", "D", f"sheet $\\beta$ = {d.sheet.bending:.1e}, flat start"),
    ):
        det = [(r.t_wait, max(r.t_hold, y_bot)) for r in tests if r.outcome == "detached"]
        held = [r.t_wait for r in tests if r.outcome in ("attached", "held")]
        if det:
            ax.plot(*zip(*det), marker + "-", color=color, ms=4, label=f"model, {lab}: detaches")
        if held:
            ax.plot(held, [t_max] * len(held), "^", color=color, ms=7, label=f"model, {lab}: held for $t_{{max}}$")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(0.5, 2e3)
    ax.set_ylim(y_bot, y_top)
    ax.axhline(t_max, color="0.5", lw=0.8, ls=":")
    ax.text(0.55, t_max * 1.3, r"$t_{max}$ = 1 h", fontsize=7, color="0.4")
    ax.set_xlabel(r"wait at fixed gap $t_{wait}$ (s)")
    ax.set_ylabel(r"hold time $t_{hold}$ (s)")
    ax.legend(loc="center right", fontsize=6.5, frameon=False)
    ax.set_title(
        rf"(a) 2.7 g at $h_\infty$ = 0.3 mm, $\Gamma = {base.gamma:.0f}$: $t_{{hold}}$ against $t_{{wait}}$",
        fontsize=10,
    )
    ax.text(
        0.99,
        0.01,
        f"axisymmetric model with a {eps_nm:.0f} nm film ($\\epsilon$ = {base.film:.0e}), "
        "quasi-static plate;\npaper, sec:concl: in practice the adhesion fails by peeling from one edge,\n"
        "which this model cannot represent",
        transform=ax.transAxes,
        ha="right",
        va="bottom",
        fontsize=6,
        color="0.35",
    )
    _wait_force_panel(axf, d, load_n)
    _map_panel(axm, d)
    return fig


def _wait_force_panel(axf, d, load_n: float) -> None:
    """Panel (b) of 9d: the force during the wait, against the load and the static force."""
    for hold, color, lab in (
        (d.hold_flat, "#1f3b73", "flat start"),
        (d.hold_approach, "#e3a505", "after the approach"),
        (d.hold_sheet, "#8c2d9c", "sheet, flat start"),
    ):
        axf.plot(
            hold.t,
            hold.force * 1e3,
            color=color,
            lw=1.5,
            label=f"wait, {lab}" + ("" if hold.status == "completed" else f" ({hold.status})"),
        )
    f_eq = d.hold_flat.static_force
    axf.axhline(
        f_eq * 1e3,
        color="0.3",
        ls="--",
        lw=1.0,
        label=f"static {'contact' if d.hold_flat.static_contact else 'equilibrium'}, {f_eq * 1e3:.3g} mN",
    )
    axf.axhline(load_n * 1e3, color="k", lw=1.2, label=f"load 2.7 g = {load_n * 1e3:.3g} mN")
    axf.set_xscale("log")
    axf.set_yscale("log")
    axf.set_xlim(1e-2, 2e3)
    axf.set_ylim(1.0, 100.0)
    axf.set_xlabel(r"time since the clamp reached 0.3 mm (s)")
    axf.set_ylabel(r"adhesive force $f$ (mN)")
    axf.legend(loc="lower right", fontsize=6.5, frameon=False)
    axf.set_title("(b) force during the wait (the force at lift)", fontsize=10)


#: line styles of the map's viscosities (panel c of 9d)
MAP_STYLES = ("-", "--", ":", "-.")


def _map_panel(ax, d) -> None:
    """Panel (c) of 9d: the map's force at lift over the load after its longest wait, against the
    film, one line per (W, viscosity); filled markers: the load held."""
    m = d.map
    wait = max(m.waits)
    adhesions = sorted({k[0] for k in m.points})
    viscosities = sorted({k[3] for k in m.points})
    colors = ("#1f3b73", "#1b9e8f", "#e3b505", "#d62728", "#8c2d9c")
    for i, w in enumerate(adhesions):
        for j, mu in enumerate(viscosities):
            pts = sorted((k[1], p) for k, p in m.points.items() if k[0] == w and k[3] == mu and k[2] == wait)
            if not pts:
                continue
            films = [f for f, _ in pts]
            ratio = [p["force_at_lift"] / p["load"] for _, p in pts]
            c = colors[i % len(colors)]
            ax.plot(
                films,
                ratio,
                MAP_STYLES[j % len(MAP_STYLES)],
                color=c,
                lw=1.0,
                label=rf"$W$ = {w:g}, $\mu$ = {mu:g} Pa s",
            )
            for f, (_, p) in zip(films, pts):
                ax.plot(f, p["force_at_lift"] / p["load"], "o", color=c, ms=4, mfc=c if p["held"] == 1.0 else "white")
    ax.axhline(1.0, color="k", lw=1.2)
    ax.text(0.02, 1.02, "load 2.7 g", fontsize=7, transform=ax.get_yaxis_transform())
    ax.set_xscale("log")
    ax.set_ylim(0.0, 1.2)
    ax.set_xlabel("film thickness (nm)")
    ax.set_ylabel("force at lift / load")
    n_repro = len(m.reproducing)
    ax.set_title(
        f"(c) map at the sheet's $\\beta$, $t_{{wait}}$ = {wait:g} s: "
        f"{n_repro} of {len(m.regions)} regions show the experiment",
        fontsize=9,
    )
    ax.legend(loc="center right", fontsize=6, frameon=False)


# ---------------------------------------------------------------------------- figure 7
def figure_7(films=FILMS_7, cells: int | None = None, samples: int = 60, n_static: int = 120):
    """``fig:TensionChange``: force against time while T rises 2.5 -> 7.1 N/m in 10 s.

    Preset ``tension-change`` (h_inf = 1.1 mm, V = 7.8 uL), starting from strong adhesion: the
    contacting equilibrium with a residual film (:func:`elastocap.lab.adhesion.contact_start`);
    protocol "hold 60 s, ramp tension over 10 s, hold 60 s" run by
    :meth:`elastocap.lab.Protocol.run`, for the membrane and (purple) for the sheet with its own
    bending stiffness.  Dashed: static forces before and after; dotted: the quasi-static path of the
    membrane (contact branch until its fold, then the non-contacting branch).
    """
    d = data.data_7(films, cells, samples, n_static)
    s = d.system
    fig, ax = new_figure(size=(6.0, 4.0))
    ax.axvspan(
        HOLD_7,
        HOLD_7 + RAMP_7,
        color="#e3b505",
        alpha=0.25,
        lw=0,
        label=rf"tension ramp {s.tension:g} $\to$ {FINAL_T_7:g} N/m",
    )
    for k, res in enumerate(d.runs):
        film_um = res.film_um
        ax.plot(
            res.time_s,
            res.force_N * 1e3,
            color="#1f3b73",
            lw=2.0 if k == 0 else 1.0,
            ls="-" if k == 0 else "-.",
            label=f"dynamics, residual film {film_um:.2g} $\\mu$m"
            + ("" if res.status == "completed" else f" ({res.status})"),
        )
    if d.run_sheet is not None:
        rs = d.run_sheet
        ax.plot(
            rs.time_s,
            rs.force_N * 1e3,
            color="#8c2d9c",
            lw=1.2,
            ls="--",
            label=f"sheet $\\beta$ = {d.sheet.bending:.1e}, residual film {rs.film_um:.2g} $\\mu$m"
            + ("" if rs.status == "completed" else f" ({rs.status})"),
        )
    tq, fq = d.static_t, d.static_force
    f_qs = fq[1:-1]
    ax.plot(tq, fq * 1e3, ":", color="k", lw=1.2, label="quasi-static (equilibria)")
    for f, lab in ((f_qs[0], "before"), (f_qs[-1], "after")):
        ax.axhline(f * 1e3, color="0.4", ls="--", lw=0.9)
        ax.text(
            2 * HOLD_7 + RAMP_7,
            f * 1e3,
            f" static {lab}: {f * 1e3:.3g} mN",
            fontsize=7,
            va="bottom",
            ha="right",
            color="0.3",
        )
    ax.set_xlim(0.0, 2 * HOLD_7 + RAMP_7)
    ax.set_ylim(0.0, None)
    ax.set_xlabel(r"time (s)")
    ax.set_ylabel(r"adhesive force $f$ (mN)")
    ax.set_title(
        r"tension change at $h_\infty$ = 1.1 mm, $V = 7.8\,\mu$L "
        rf"($\Gamma$: {s.gamma:.0f} $\to$ "
        rf"{d.final_gamma:.0f})",
        fontsize=10,
    )
    ax.legend(loc="center right", fontsize=7, frameon=False, bbox_to_anchor=(1.0, 0.45))
    return fig


# ---------------------------------------------------------------------------- figure 6d
#: opacity of the static curves under the dynamic paths of figure 6d
STATIC_ALPHA = 0.4
#: phases of the protocol as labelled on 6d (c)
PHASE_NAMES = ("lowering", "hold", "retraction")


def _arrow(ax, x, y, i, color):
    """A small arrowhead from sample ``i`` to ``i + 1`` of the path (direction of travel)."""
    if 0 <= i < len(x) - 1:
        ax.annotate(
            "",
            xy=(x[i + 1], y[i + 1]),
            xytext=(x[i], y[i]),
            arrowprops=dict(arrowstyle="-|>", color=color, lw=0, mutation_scale=11),
        )


def figure_6d(
    cells: int | None = None,
    samples: int | None = None,
    gap_max: float = GAP_MAX,
    n: int = 500,
    sheet_runs=data.PROTOCOLS_6D,
):
    """The loading protocol of `sec:expts` at the parameters of the three experiments of `fig:Experiment`.

    Beyond the paper: each shipped protocol ``experiment-N`` (lower 5 um every 100 s until the
    force rises sharply, hold 10 minutes, retract at 5 um/s until the bridge ruptures), run with
    the dynamics' default thin film, drawn over the static curves of figure 6 (faint; thick:
    contact, thin: no contact, dashed: unstable): (a) force and (b) meniscus radius against the
    gap, (c) force against time.  Circles: ends of the stairs; star: the snap to contact; square:
    rupture; dotted horizontal lines in (c): the static contacting force at the hold gap.  Dashed:
    the same protocol for the sheet with its own bending stiffness (``sheet_runs``; the static
    curves are the membrane's).
    """
    d = data.data_6d(cells, samples, gap_max, n, sheet_runs)
    fig, (ax_f, ax_r, ax_t) = new_figure(1, 3, size=(13.5, 4.2))
    ax_z = ax_f.inset_axes([0.5, 0.4, 0.47, 0.42])  # zoom on the approach (a few stairs)
    gap_hi, zoom = 0.0, [np.inf, -np.inf]
    for name, color in EXPERIMENTS:
        s, df = d.tables[name]
        run = d.runs[name]
        for contact, stable, seg in segments(df):
            kw = style_for(contact, stable)
            ax_f.plot(seg.gap_mm, seg.force_mN, color=color, alpha=STATIC_ALPHA, **kw)
            ax_r.plot(seg.gap_mm, seg.r_mm, color=color, alpha=STATIC_ALPHA, **kw)
        g, f, r, t = run.gap_m * 1e3, run.force_N * 1e3, run.radius_m * 1e3, run.time_s
        gap_hi = max(gap_hi, float(g.max()))
        label = rf"$\Gamma = {s.gamma:.0f}$ ($T = {s.tension:g}$ N/m, $V = {s.volume * 1e9:.2g}\,\mu$L)" + (
            "" if run.status in ("completed", "detached") else f" ({run.status})"
        )
        lower = run.step == data.LOWER
        stair_ends = np.flatnonzero(lower[:-1] & (np.diff(g) != 0.0))
        zoom = [min(zoom[0], float(g[lower].min(initial=np.inf))), max(zoom[1], float(g[lower].max(initial=-np.inf)))]
        for contact, stable, seg in segments(df):
            ax_z.plot(seg.gap_mm, seg.force_mN, color=color, alpha=STATIC_ALPHA, **style_for(contact, stable))
        ax_z.plot(g, f, color=color, lw=1.3)
        ax_z.plot(g[stair_ends], f[stair_ends], "o", color=color, ms=2.5)
        for ax, y in ((ax_f, f), (ax_r, r)):
            ax.plot(g, y, color=color, lw=1.3, label=label if ax is ax_f else None)
            ax.plot(g[stair_ends], y[stair_ends], "o", color=color, ms=2.5)
            if lower.any():
                k = np.flatnonzero(lower)[-1]
                ax.plot(g[k], y[k], "*", color=color, ms=9, mec="k", mew=0.5)
            ax.plot(g[-1], y[-1], "s", color=color, ms=5, mec="k", mew=0.5)
            retract = np.flatnonzero(run.step == data.RETRACT)
            for frac in (0.15, 0.5):
                if retract.size > 2:
                    _arrow(ax, g, y, retract[int(frac * (retract.size - 1))], color)
        ax_t.plot(t, f, color=color, lw=1.3)
        ax_t.axhline(d.hold_static_force[name] * 1e3, color=color, ls=":", lw=1.0)
        for phase in range(3):
            m = np.flatnonzero(run.step == phase)
            if m.size and name == EXPERIMENTS[0][0]:
                ax_t.text(
                    t[m].mean(),
                    0.12 if phase else 0.12,
                    PHASE_NAMES[phase],
                    ha="center",
                    fontsize=7,
                    transform=ax_t.get_xaxis_transform(),
                    color="0.3",
                )
        ax_t.plot(t[-1], f[-1], "s", color=color, ms=5, mec="k", mew=0.5)
        sheet = (d.runs_sheet or {}).get(name)
        if sheet is not None:
            for ax, x, y in (
                (ax_f, sheet.gap_m * 1e3, sheet.force_N * 1e3),
                (ax_r, sheet.gap_m * 1e3, sheet.radius_m * 1e3),
                (ax_t, sheet.time_s, sheet.force_N * 1e3),
            ):
                ax.plot(x, y, color=color, lw=1.0, ls="--")
                ax.plot(x[-1], y[-1], "s", color=color, ms=4, mfc="white", mec="k", mew=0.5)
            gap_hi = max(gap_hi, float(sheet.gap_m.max()) * 1e3)
    _finish_6d(d, (ax_f, ax_r, ax_t, ax_z), gap_max, gap_hi, zoom)
    return fig


def _finish_6d(d, axes, gap_max: float, gap_hi: float, zoom) -> None:
    """Axes, legends and titles of figure 6d (``axes``: the three panels and the zoom)."""
    from matplotlib.lines import Line2D

    ax_f, ax_r, ax_t, ax_z = axes
    for ax in (ax_f, ax_r):
        ax.set_xlabel(r"clamp height $h_\infty$ (mm)")
        ax.set_xlim(0.4, max(gap_max * 1e3, gap_hi) + 0.05)
    if np.isfinite(zoom[0]):
        pad = 0.2 * (zoom[1] - zoom[0]) + 1e-3
        ax_z.set_xlim(zoom[0] - pad, zoom[1] + pad)
    ax_z.set_yscale("log")
    ax_z.set_ylim(1.0, 100.0)
    ax_z.tick_params(labelsize=6)
    ax_z.set_title("approach in 5 $\\mu$m stairs (mm, mN)", fontsize=7)
    for ax in (ax_f, ax_t):
        ax.set_yscale("log")
        ax.set_ylabel(r"adhesive force $f$ (mN)")
    ax_r.set_ylabel(r"meniscus radius $r_M$ (mm)")
    ax_r.set_ylim(0.0, None)
    ax_t.set_xlabel(r"time $t$ (s)")
    ax_t.set_xlim(0.0, None)
    leg = ax_f.legend(loc="lower left", frameon=False, fontsize=7)
    ax_f.add_artist(leg)
    path = [
        Line2D([], [], color="0.2", lw=1.3, label="dynamic protocol"),
        Line2D([], [], color="0.2", marker="o", ls="", ms=2.5, label="end of a 5 $\\mu$m stair"),
        Line2D([], [], color="0.2", marker="*", ls="", ms=9, mec="k", mew=0.5, label="snap to contact"),
        Line2D([], [], color="0.2", marker="s", ls="", ms=5, mec="k", mew=0.5, label="rupture"),
    ]
    if d.runs_sheet:
        path.append(Line2D([], [], color="0.2", lw=1.0, ls="--", label="sheet with its bending stiffness"))
    static = [
        Line2D(
            h.get_xdata(),
            h.get_ydata(),
            color=h.get_color(),
            lw=h.get_linewidth(),
            ls=h.get_linestyle(),
            alpha=STATIC_ALPHA,
            label="static: " + h.get_label(),
        )
        for h in style_legend(ax_r)
    ]
    ax_r.legend(handles=path + static, loc="upper right", frameon=False, fontsize=7)
    ax_t.legend(
        handles=[Line2D([], [], color="0.2", ls=":", lw=1.0, label="static contact force at the hold gap")],
        loc="lower left",
        frameon=False,
        fontsize=7,
    )
    film_nm = d.tables[EXPERIMENTS[0][0]][0].film_thickness_used * 1e9
    ax_f.set_title("(a) force against the gap", fontsize=10)
    ax_r.set_title("(b) meniscus radius against the gap", fontsize=10)
    ax_t.set_title(f"(c) force against time (film {film_nm:.0f} nm)", fontsize=10)
