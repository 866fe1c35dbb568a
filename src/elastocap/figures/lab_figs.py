"""Dimensional figures of the virtual laboratory (issue 6).

``figure_6``: the equilibrium theory of ``fig:Experiment`` in SI units for the
paper's three experiments (presets ``experiment-1..3``): adhesion force (mN)
and meniscus radius (mm) against the clamp height h_inf (mm), styled as
``fig:EqlForce`` (thick solid: contact, thin solid: no contact, dashed:
unstable).  The curves come from :meth:`elastocap.lab.PhysicalSystem.branch_table`.
"""

from __future__ import annotations

from .style import new_figure, segments, style_for, style_legend

#: the presets of fig:Experiment and the paper's colours (dark blue, blue-green, yellow)
EXPERIMENTS = (("experiment-1", "#1f3b73"), ("experiment-2", "#1b9e8f"), ("experiment-3", "#e3b505"))
#: largest clamp height plotted [m] (the measurements spanned 0.4-2 mm)
GAP_MAX = 2.0e-3


def figure_6(gap_max: float = GAP_MAX, n: int = 500):
    """Force and meniscus radius against h_inf for the three experiments of `fig:Experiment`."""
    from ..lab import PRESETS

    fig, (ax_f, ax_r) = new_figure(1, 2, size=(9.0, 3.8))
    for name, color in EXPERIMENTS:
        p = PRESETS[name]
        s = p.system
        df = s.branch_table(gap_max=gap_max, n=n)
        df = df.assign(gap_mm=df.gap * 1e3, force_mN=df.force * 1e3, r_mm=df.r_m * 1e3)
        label = (rf"$T = {s.tension:g}$ N/m, $V = {s.volume * 1e9:.2g}\,\mu$L "
                 rf"($\Gamma = {s.gamma:.0f}$)")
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
