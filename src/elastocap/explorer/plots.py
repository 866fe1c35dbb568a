"""The Bokeh models of the explorer page: the regime map, the force curve, the profiles and the run.

Every model the page's script touches is named (``ColumnDataSource`` s, axes, the legend), and its
data are empty here: ``explorer.js`` fills them from the page's JSON when a point is picked.
:func:`figures` is what :func:`.page.page_parts` embeds with Bokeh's ``components``.
"""

from __future__ import annotations

from .rows import GAMMA_RANGE, HINF_RANGE

__all__ = ["figures", "REGION_STYLE", "OTHER_REGION"]

#: label -> (fill colour, hatch) of the regions of the map (after `fig:Multiple Solns`)
REGION_STYLE = {
    "flooded": ("#d4d4d4", " "),
    "1 NC": ("#e3edf8", " "),
    "1 C": ("#f7e1dc", " "),
    "3 NC": ("#cfe0f1", "/"),
    "3 (1 C + 2 NC)": ("#dccfe8", "x"),
    "3 (2 C + 1 NC)": ("#efd3e3", "+"),
    # with adhesion: an island of contact beside the flooding small drop, and five equilibria
    # after an upper corner fold (or with both non-contacting folds before a lower one)
    "2 (1 C + 1 NC)": ("#f3e6c8", "."),
    "2 C": ("#f0d2b4", "."),
    "5 (3 C + 2 NC)": ("#c9b3dc", "*"),
    "5 (2 C + 3 NC)": ("#b9c9e6", "*"),
}
#: colour of a region whose label has no style above
OTHER_REGION = ("#ffffff", " ")


def figures():
    """The Bokeh models of the page, every one the script touches named."""
    return {"map": _map_figure(), "curve": _curve_figure(), **_profile_figures()}


def _src(name, **cols):
    from bokeh.models import ColumnDataSource

    return ColumnDataSource({k: v for k, v in cols.items()}, name=name)


def _fig(name, **kw):
    from bokeh.plotting import figure

    p = figure(name=name, tools="", toolbar_location=None, sizing_mode="stretch_width", **kw)
    p.xaxis[0].name, p.yaxis[0].name = f"{name}_x", f"{name}_y"
    p.title.text_font_size = "11pt"
    return p


def _map_figure():
    """The regime map (regions, folds, onset, flooding, presets, the picked point)."""
    from bokeh import events
    from bokeh.models import CustomJS

    pick = CustomJS(code="window.elastocapExplorer && window.elastocapExplorer.select(cb_obj.x, cb_obj.y);")
    m = _fig(
        "map",
        x_axis_type="log",
        y_axis_type="log",
        height=430,
        x_range=GAMMA_RANGE,
        y_range=HINF_RANGE,
        title="Equilibria over (Γ, H∞): click or drag",
    )
    for k, (label, (color, hatch)) in enumerate([*REGION_STYLE.items(), (None, OTHER_REGION)]):
        extra = {"legend_label": label} if label else {}
        m.quad(
            left="left",
            right="right",
            bottom="bottom",
            top="top",
            fill_color=color,
            hatch_pattern=hatch,
            hatch_color="#8a8a8a",
            hatch_alpha=0.5,
            hatch_scale=8,
            line_color=None,
            source=_src(f"map_region_{k}", left=[], right=[], bottom=[], top=[]),
            **extra,
        )
    m.line("x", "y", source=_src("map_fold", x=[], y=[]), color="black", line_width=1.8, legend_label="folds")
    m.line(
        "x",
        "y",
        source=_src("map_onset", x=[], y=[]),
        color="#c0392b",
        line_dash="dashed",
        line_width=1.4,
        legend_label="contact onset H(0) = 0",
    )
    m.line(
        "x", "y", source=_src("map_flood", x=[], y=[]), color="#1f5fa8", line_width=1.6, legend_label="flooding R_M = 1"
    )
    m.scatter(
        "x",
        "y",
        source=_src("map_preset", x=[], y=[]),
        marker="diamond",
        size=13,
        fill_color="#f1c40f",
        line_color="black",
    )
    m.scatter(
        "x",
        "y",
        source=_src("map_point", x=[], y=[]),
        marker="circle_cross",
        size=15,
        fill_alpha=0.0,
        line_color="black",
        line_width=2,
    )
    m.legend[0].name = "map_legend"  # its first items are the regions, shown where they occur
    m.add_layout(m.legend[0], "right")  # beside the data, never over a region (the corner it covered)
    m.legend.location = "top_left"
    m.legend.label_text_font_size = "8pt"
    m.legend.spacing, m.legend.padding = 0, 4
    m.xaxis.axis_label, m.yaxis.axis_label = "deformability Γ", "clamp height H∞"
    for ev in (events.Tap, events.PanStart, events.Pan):
        m.js_on_event(ev, pick)
    return m


def _curve_figure():
    """F against H_inf at the picked Gamma."""
    from bokeh import events
    from bokeh.models import CustomJS, Span

    c = _fig("curve", x_axis_type="log", y_axis_type="log", height=330, title="F against H∞")
    styles = {
        "nc": (1.2, "solid", "stable, no contact"),
        "c": (3.0, "solid", "stable, contact"),
        "nc_unstable": (1.2, "dashed", "unstable"),
        "c_unstable": (3.0, "dashed", "unstable, contact"),
    }
    for key, (width, dash, label) in styles.items():
        c.multi_line(
            "xs",
            "ys",
            source=_src(f"curve_{key}", xs=[], ys=[]),
            line_width=width,
            line_dash=dash,
            color="black" if "unstable" not in key else "#555555",
            legend_label=label,
        )
    c.segment(
        "x0",
        "y0",
        "x1",
        "y1",
        source=_src("curve_jumps", x0=[], y0=[], x1=[], y1=[]),
        color="#8e44ad",
        line_dash="dotted",
        line_width=1.6,
        legend_label="jump at a fold",
    )
    c.scatter("x", "y", source=_src("curve_folds", x=[], y=[]), size=6, color="black", legend_label="fold")
    c.scatter(
        "x",
        "y",
        source=_src("curve_flood", x=[], y=[]),
        size=7,
        marker="circle",
        fill_color="white",
        line_color="black",
        legend_label="flooding",
    )
    c.add_layout(Span(name="curve_span", location=1.0, dimension="height", line_color="#999999", line_dash="dashed"))
    c.scatter("x", "y", source=_src("curve_point", x=[], y=[], color=[]), size=11, color="color", line_color="black")
    c.legend.location = "top_right"
    c.legend.label_text_font_size = "8pt"
    c.legend.background_fill_alpha = 0.85
    c.js_on_event(
        events.Tap, CustomJS(code="window.elastocapExplorer && window.elastocapExplorer.selectOnCurve(cb_obj.x);")
    )
    return c


def _profile_figures():
    """The profiles of the equilibria and the animated run (its profile and force)."""
    from bokeh.models import Span

    pr = _fig("profile", height=330, x_range=(-1.02, 1.02), title="Membrane H(R) and drop (shaded) of each equilibrium")
    pr.patches(
        "xs",
        "ys",
        source=_src("profile_drop", xs=[], ys=[], color=[]),
        fill_color="color",
        fill_alpha=0.22,
        line_color=None,
    )
    pr.multi_line(
        "xs",
        "ys",
        source=_src("profile_membrane", xs=[], ys=[], color=[], dash=[]),
        color="color",
        line_dash="dash",
        line_width=2,
    )
    pr.multi_line(
        "xs", "ys", source=_src("profile_disc", xs=[], ys=[], color=[]), color="color", line_width=6, line_alpha=0.8
    )
    pr.add_layout(Span(location=0.0, dimension="width", line_color="#444444", line_width=2))

    dp = _fig("dyn_profile", height=300, x_range=(-1.02, 1.02), title="Membrane and drop during the run")
    dp.patches(
        "xs", "ys", source=_src("dyn_drop", xs=[], ys=[]), fill_color="#5dade2", fill_alpha=0.35, line_color=None
    )
    dp.line("x", "y", source=_src("dyn_membrane", x=[], y=[]), color="black", line_width=2)
    dp.add_layout(Span(location=0.0, dimension="width", line_color="#444444", line_width=2))

    df = _fig("dyn_force", x_axis_type="log", height=300, title="Force F(t)")
    df.line("x", "y", source=_src("dyn_force_line", x=[], y=[]), color="black", line_width=1.6)
    df.scatter("x", "y", source=_src("dyn_force_point", x=[], y=[]), size=10, color="#c0392b")
    return {"profile": pr, "dyn_profile": dp, "dyn_force": df}
