"""Jupyter rendering: compact HTML tables and small inline profile plots.

:func:`repr_html` is the ``_repr_html_`` of the classes a user looks at in a notebook:
:class:`~elastocap.statics.Equilibrium`, :class:`~elastocap.dynamics.Result`,
:class:`~elastocap.lab.PhysicalSystem` and the detachment results
(:class:`~elastocap.detachment.strategies.Detachment`, ``OptimalDetachment``,
:class:`~elastocap.detachment.dynamic.DynamicDetachment`).  Each class binds it with one
line in its body (``from .._html import repr_html as _repr_html_``), so this module
imports nothing heavy at import time: no matplotlib, the plots are hand-written SVG
(labelled axes, a few ticks) embedded as a base64 ``data:`` URI, which notebook
sanitisers keep.

Plots: the membrane ``H(R)`` over the clamp ``0 <= R <= 1`` with the drop ``R < R_M``
shaded and the contact disc ``R < C`` marked (``eq:EqlEqn``); a dynamic run adds
``F(t)`` on a logarithmic time axis; a dynamic yank its ``F`` against ``H_inf``.

Why not matplotlib's SVG
------------------------
Measured on the shared 2-core machine (median of 3 fresh interpreters, load about 6), for the
``_repr_html_`` of ``equilibria(100, 8)[-1]``: this module takes 1-2 ms per repr (table and
plot, 7 kB of HTML); the same profile drawn by matplotlib (``Figure``, ``savefig(format="svg")``,
base64) takes 1.6 s for the first repr of a session (the import) and 140 ms for each one after,
22 kB for the plot alone.  A notebook lists many results at once, and the reprs must not import
a plotting library into a session that never plots, so the plots stay hand-written here.
"""

from __future__ import annotations

import base64
import html
import math

__all__ = ["repr_html", "svg_plot", "table"]

#: plot size in CSS pixels and the margins left for tick labels and axis labels
PLOT_WIDTH, PLOT_HEIGHT = 300, 170
_MARGIN = {"left": 50, "right": 10, "top": 10, "bottom": 34}
#: extra width of a plot with a legend (drawn right of the axes)
LEGEND_WIDTH = 90
#: colours: membrane, drop, contact disc, plate, second series
MEMBRANE, DROP, CONTACT, PLATE, OTHER = "#1f4e9c", "#9ec9ee", "#c0392b", "#555555", "#e67e22"
_STYLE = "border-collapse:collapse;font-size:90%;margin:0 1em 0.5em 0"
_CELL = "padding:1px 8px;text-align:left"


# --------------------------------------------------------------------- building blocks
def _fmt(value) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float) or hasattr(value, "dtype"):
        value = float(value)
        return "-" if math.isnan(value) else f"{value:.6g}"
    return html.escape(str(value))


def table(rows, header=None, caption=None) -> str:
    """An HTML table of ``rows`` (sequences of cells); numbers shown with 6 significant digits."""
    out = [f'<table style="{_STYLE}">']
    if caption:
        out.append(f'<caption style="text-align:left;font-weight:bold">{html.escape(caption)}</caption>')
    if header:
        out.append("<tr>" + "".join(f'<th style="{_CELL}">{html.escape(str(h))}</th>' for h in header) + "</tr>")
    for row in rows:
        out.append("<tr>" + "".join(f'<td style="{_CELL}">{_fmt(c)}</td>' for c in row) + "</tr>")
    out.append("</table>")
    return "".join(out)


def _ticks(lo: float, hi: float, log: bool) -> list[float]:
    if log:
        a, b = math.floor(math.log10(lo)), math.ceil(math.log10(hi))
        step = max(1, math.ceil((b - a) / 4))
        return [10.0**k for k in range(a, b + 1, step) if lo * (1 - 1e-9) <= 10.0**k <= hi * (1 + 1e-9)]
    span = hi - lo
    raw = span / 4
    mag = 10.0 ** math.floor(math.log10(raw))
    step = min((m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw), default=10 * mag)
    first = math.ceil(lo / step - 1e-9) * step
    return [first + k * step for k in range(int((hi - first) / step + 1e-9) + 1)]


def _tick_label(v: float, log: bool) -> str:
    if log:
        return f"1e{round(math.log10(v))}"
    return f"{v:.4g}" if abs(v) > 1e-12 else "0"


def svg_plot(
    series,
    *,
    xlabel: str,
    ylabel: str,
    xlog: bool = False,
    xlim=None,
    ylim=None,
    width: int = PLOT_WIDTH,
    height: int = PLOT_HEIGHT,
    alt: str = "plot",
) -> str:
    """A small line plot as an ``<img>`` with an SVG ``data:`` URI.

    ``series`` is a list of dicts with ``x``, ``y`` (sequences), optional ``color``,
    ``width``, ``dash`` (SVG dash array), ``fill`` (fill the area down to ``y = 0``)
    and ``label`` (drawn as a legend entry).  Non-finite points (and ``x <= 0`` on a
    log axis) are dropped.
    """
    pts = []
    for s in series:
        xy = [
            (float(x), float(y))
            for x, y in zip(s["x"], s["y"])
            if math.isfinite(x) and math.isfinite(y) and (x > 0 or not xlog)
        ]
        pts.append(xy)
    xs = [p[0] for xy in pts for p in xy]
    ys = [p[1] for xy in pts for p in xy]
    if not xs:
        return ""
    x0, x1 = xlim or (min(xs), max(xs))
    y0, y1 = ylim or (min(0.0, min(ys)), max(ys))
    if x1 <= x0:
        x1 = x0 * 10 if xlog else x0 + 1.0
    if y1 <= y0:
        y1 = y0 + 1.0
    legend = [s for s in series if s.get("label")]
    m = dict(_MARGIN)
    if legend:  # a legend column right of the axes, never over the curves
        m["right"] += LEGEND_WIDTH
        width += LEGEND_WIDTH
    pw, ph = width - m["left"] - m["right"], height - m["top"] - m["bottom"]
    lx0, lx1 = (math.log10(x0), math.log10(x1)) if xlog else (x0, x1)

    def px(x):
        v = math.log10(x) if xlog else x
        return m["left"] + pw * (v - lx0) / (lx1 - lx0)

    def py(y):
        return m["top"] + ph * (1.0 - (y - y0) / (y1 - y0))

    el = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
        f'font-family="sans-serif" font-size="10">',
        f'<rect x="{m["left"]}" y="{m["top"]}" width="{pw}" height="{ph}" fill="none" stroke="#999"/>',
    ]
    for xy, s in zip(pts, series):
        if not xy:
            continue
        path = " ".join(f"{px(x):.2f},{py(min(max(y, y0), y1)):.2f}" for x, y in xy)
        color = s.get("color", MEMBRANE)
        if s.get("fill"):
            base = py(max(y0, 0.0))
            el.append(
                f'<polygon points="{px(xy[0][0]):.2f},{base:.2f} {path} {px(xy[-1][0]):.2f},{base:.2f}" '
                f'fill="{color}" stroke="none" opacity="0.8"/>'
            )
        else:
            dash = f' stroke-dasharray="{s["dash"]}"' if s.get("dash") else ""
            el.append(
                f'<polyline points="{path}" fill="none" stroke="{color}" stroke-width="{s.get("width", 1.5)}"{dash}/>'
            )
    for t in _ticks(x0, x1, xlog):
        el.append(f'<text x="{px(t):.1f}" y="{m["top"] + ph + 12}" text-anchor="middle">{_tick_label(t, xlog)}</text>')
    for t in _ticks(y0, y1, False):
        el.append(f'<text x="{m["left"] - 4}" y="{py(t) + 3:.1f}" text-anchor="end">{_tick_label(t, False)}</text>')
    el.append(
        f'<text x="{m["left"] + pw / 2}" y="{height - 4}" text-anchor="middle" font-style="italic">'
        f"{html.escape(xlabel)}</text>"
    )
    el.append(
        f'<text x="12" y="{m["top"] + ph / 2}" text-anchor="middle" font-style="italic" '
        f'transform="rotate(-90 12 {m["top"] + ph / 2})">{html.escape(ylabel)}</text>'
    )
    for k, s in enumerate(legend):
        y, x = m["top"] + 8 + 13 * k, m["left"] + pw + 8
        dash = f' stroke-dasharray="{s["dash"]}"' if s.get("dash") else ""
        el.append(
            f'<line x1="{x}" y1="{y - 3}" x2="{x + 14}" y2="{y - 3}" stroke="{s.get("color", MEMBRANE)}" '
            f'stroke-width="{4 if s.get("fill") else 1.5}"{dash}/>'
        )
        el.append(f'<text x="{x + 18}" y="{y}">{html.escape(s["label"])}</text>')
    el.append("</svg>")
    data = base64.b64encode("".join(el).encode()).decode()
    return f'<img alt="{html.escape(alt)}" src="data:image/svg+xml;base64,{data}"/>'


def _side_by_side(*parts) -> str:
    cells = "".join(f'<div style="margin-right:1em">{p}</div>' for p in parts if p)
    return f'<div style="display:flex;flex-wrap:wrap;align-items:flex-start">{cells}</div>'


def _profile_series(r, h, r_m, c):
    """Membrane line, drop fill (R < R_M) and contact disc (R < C) for :func:`svg_plot`."""
    wet = [(x, y) for x, y in zip(r, h) if x <= r_m]
    out = [
        {"x": [p[0] for p in wet], "y": [p[1] for p in wet], "color": DROP, "fill": True, "label": "drop"},
        {"x": [0.0, 1.0], "y": [0.0, 0.0], "color": PLATE, "width": 1},
        {"x": list(r), "y": list(h), "color": MEMBRANE, "label": "membrane H"},
    ]
    if c > 0:
        out.append({"x": [0.0, c], "y": [0.0, 0.0], "color": CONTACT, "width": 4, "label": "contact"})
    return out


# --------------------------------------------------------------------- renderers
def _equilibrium(eq) -> str:
    rigid = 2.0 / eq.hinf**2  # eq:RigidForce
    rows = [
        ("Gamma, H_inf", f"{eq.gamma:.6g}, {eq.hinf:.6g}"),
        ("state", ("contact" if eq.contact else "no contact") + ", " + ("stable" if eq.stable else "unstable")),
        ("R_M (meniscus radius)", eq.r_m),
        ("H_M (meniscus height)", eq.h_m),
        ("C (contact radius)", eq.c),
        ("H(0)", eq.h_center),
        ("F (eq:AdhesForce)", eq.force),
        ("F / F_rigid", eq.force / rigid),
        ("U (eq:QSEnergy)", eq.energy),
    ]
    n = 121
    r = [k / (n - 1) for k in range(n)]
    r = sorted(set(r) | {eq.r_m, eq.c})
    h = [float(v) for v in eq.profile(r)]
    plot = svg_plot(
        _profile_series(r, h, eq.r_m, eq.c), xlabel="R", ylabel="H", xlim=(0.0, 1.0), alt="membrane profile H(R)"
    )
    return _side_by_side(table(rows, caption="Equilibrium"), plot)


def _result(res) -> str:
    stats = res.stats or {}
    rows = [
        ("status", f"{res.status}" + (f" ({res.message})" if res.message else "")),
        ("t (last output)", float(res.t[-1])),
        ("F", float(res.force[-1])),
        ("R_M", float(res.r_m[-1])),
        ("H_M", float(res.h_m[-1])),
        ("H_min", float(res.h_min[-1])),
        ("H(0)", float(res.h_center[-1])),
        ("Gamma, H_inf", f"{float(res.gamma[-1]):.6g}, {float(res.hinf[-1]):.6g}"),
        ("max |volume error|", float(max(abs(float(v)) for v in res.volume_error))),
        ("cells, outputs", f"{res.mesh.n}, {len(res.t)}"),
        ("solver steps", stats.get("nsteps", "-")),
        ("wall time, solver loop [s]", stats.get("wall_time", math.nan)),
    ]
    if "wall_time_total" in stats:
        rows.append(("wall time, whole call [s]", stats["wall_time_total"]))
    r, h = res.profile(-1)
    prof = svg_plot(
        _profile_series([float(x) for x in r], [float(y) for y in h], float(res.r_m[-1]), 0.0),
        xlabel="R",
        ylabel=f"H at t = {float(res.t[-1]):.3g}",
        xlim=(0.0, 1.0),
        alt="membrane profile at the last output",
    )
    force = svg_plot(
        [{"x": list(res.t), "y": list(res.force), "color": MEMBRANE}],
        xlabel="t (log)",
        ylabel="F",
        xlog=True,
        alt="force against time",
    )
    return _side_by_side(table(rows, caption="Dynamic run (Result)"), prof, force)


def _system(system) -> str:
    params = [line.split(None, 1) for line in system.describe().splitlines()]
    groups = [("Gamma (eq:DimlessVars)", system.gamma)]
    if system.gap is not None:
        groups.append(("H_inf", system.hinf))
    groups += [
        ("L (radial scale) [mm]", system.horizontal_scale * 1e3),
        ("V/L^2 (height scale) [um]", system.vertical_scale * 1e6),
        ("force scale [mN]", system.force_scale * 1e3),
    ]
    if system.viscosity is not None:
        groups.append(("t* [s]", system.time_scale))
    valid = [(a.name, a.condition, "-" if a.ratio is None else a.ratio, a.verdict) for a in system.validity(warn=False)]
    parts = [
        table(params, caption="PhysicalSystem"),
        table(groups, caption="dimensionless groups, scales"),
        table(valid, header=("assumption", "condition", "ratio", "verdict"), caption="validity"),
    ]
    if system.gap is not None:
        eqs = system.equilibria()
        if eqs:
            rows = [
                (
                    i,
                    "contact" if e.contact else "no contact",
                    "stable" if e.stable else "unstable",
                    e.force * 1e3,
                    e.r_m * 1e3,
                    e.c * 1e3,
                    e.h_m * 1e6,
                )
                for i, e in enumerate(eqs, 1)
            ]
            parts.append(
                table(
                    rows,
                    header=("#", "state", "stability", "F [mN]", "r_M [mm]", "c [mm]", "h_M [um]"),
                    caption="equilibria (SI)",
                )
            )
            n = 121
            series = [{"x": [0.0, system.radius * 1e3], "y": [0.0, 0.0], "color": PLATE, "width": 1}]
            colors = (MEMBRANE, OTHER, CONTACT)
            for i, e in enumerate(eqs):
                d = e.dimensionless
                r = [k / (n - 1) for k in range(n)]
                h = d.profile(r)
                series.append(
                    {
                        "x": [float(system.radius_to_si(x)) * 1e3 for x in r],
                        "y": [float(system.hinf_to_gap(y)) * 1e3 for y in h],
                        "color": colors[i % 3],
                        "dash": None if e.stable else "4 3",
                        "label": f"#{i + 1} {'contact' if e.contact else 'no contact'}",
                    }
                )
            parts.append(
                svg_plot(
                    series,
                    xlabel="r [mm]",
                    ylabel="h [mm]",
                    xlim=(0.0, system.radius * 1e3),
                    alt="membrane profiles of the equilibria",
                )
            )
        else:
            parts.append("<p>no equilibrium: the drop floods the clamp (R_M &gt;= 1)</p>")
    return _side_by_side(*parts)


def _detachment(d) -> str:
    info = d.as_dict()
    rows = [
        ("strategy", info["strategy"]),
        ("Gamma, H_inf (start)", f"{info['gamma']:.6g}, {info['hinf']:.6g}"),
        ("work of separation W (eq:Wadh)", info["work"]),
    ]
    rows += [(k.replace("_", " "), v) for k, v in info.get("parts", {}).items()]
    if info.get("strategy") != "yank":
        rows.append(("saving vs yank", f"{100 * info['saving_vs_yank']:.4g} %"))
    for key in ("delta_gamma", "rate", "h_star", "peak_force", "peak_hinf", "status", "message"):
        if info.get(key) not in (None, ""):
            rows.append((key.replace("_", " "), info[key]))
    parts = [table(rows, caption=type(d).__name__)]
    path = info.get("path")
    if isinstance(path, dict) and path.get("pieces"):
        pieces = [
            (
                p["variable"],
                p["gamma_start"],
                p["hinf_start"],
                p["gamma_end"],
                p["hinf_end"],
                p["work"],
                f"{'yes' if p['contact_start'] else 'no'} -> {'yes' if p['contact_end'] else 'no'}",
            )
            for p in path["pieces"]
        ]
        parts.append(
            table(
                pieces,
                header=("vary", "Gamma", "H_inf", "Gamma end", "H_inf end", "dU", "contact"),
                caption="path pieces",
            )
        )
        if path.get("snaps"):
            snaps = [(s["gamma"], s["hinf"], s["fold"], s["u_before"], s["u_after"], s["loss"]) for s in path["snaps"]]
            parts.append(
                table(snaps, header=("Gamma", "H_inf", "fold", "U before", "U after", "lost"), caption="snaps")
            )
    if getattr(d, "pull_hinf", None) is not None and getattr(d, "pull_force", None) is not None:
        parts.append(
            svg_plot(
                [{"x": list(d.pull_hinf), "y": list(d.pull_force), "color": MEMBRANE}],
                xlabel="H_inf",
                ylabel="F",
                alt="force during the pull",
            )
        )
    return _side_by_side(*parts)


_RENDERERS = {
    "Equilibrium": _equilibrium,
    "Result": _result,
    "PhysicalSystem": _system,
    "Detachment": _detachment,
    "OptimalDetachment": _detachment,
    "DynamicDetachment": _detachment,
}


def repr_html(self) -> str:
    """``_repr_html_`` of the classes listed in the module docstring (dispatch on the class)."""
    for cls in type(self).__mro__:
        render = _RENDERERS.get(cls.__name__)
        if render is not None:
            return render(self)
    return f"<pre>{html.escape(repr(self))}</pre>"
