"""The explorer page: one self-contained HTML file (Bokeh plots, inlined JavaScript and data).

Why Bokeh
---------
* **Offline, one file.**  ``bokeh.resources.Resources(mode="inline")`` inlines BokehJS; only the
  core bundle is needed (no widgets, tables or MathJax: the controls are plain HTML), about
  1.3 MB, against about 4.6 MB for plotly.js, which Plotly's ``include_plotlyjs=True`` inlines.
* **Interaction model.**  Bokeh reports taps *and drags* anywhere on a plot in data coordinates
  (``tap``/``pan`` UI events, on log axes too) to a ``CustomJS`` callback, and the page updates
  plots by assigning to the ``data`` of named ``ColumnDataSource`` s; Plotly's click events fire
  only on drawn points, so dragging a point across an empty map needs hand-written DOM code.
* **Maintenance.**  A NumFOCUS project with regular releases since 2013, a stable ``components``
  embedding API, and no dependencies beyond numpy, Jinja2, pillow, PyYAML, tornado and pandas
  (already ours).

Everything else is ours: the lookup (``explorer.js``, the algorithm of :mod:`.lookup`), the
HTML panel of equilibria and the playback of the dynamic runs.
"""

from __future__ import annotations

import html
import json
import os
import time
from dataclasses import dataclass, field
from importlib import resources as importlib_resources

from .landscape import build_landscape
from .plots import REGION_STYLE, figures
from .rows import GAMMA_RANGE, HINF_RANGE

__all__ = [
    "write_explorer",
    "explorer_html",
    "explorer_data",
    "explorer_specs",
    "part_specs",
    "page_parts",
    "landscape_tables",
    "landscape_label",
    "ExplorerReport",
    "ADHESIONS",
    "REGION_STYLE",
    "DEFAULT_ROWS_PER_DECADE",
    "DEFAULT_CELLS",
    "DEFAULT_OUTPUT",
]

#: the solid-solid adhesion values W offered by the page (0 is the paper's model)
ADHESIONS = (0.0, 0.01, 0.1, 1.0)
#: the sheet's bending stiffnesses beta > 0 offered by the page beside the membrane (at W = 0 only)
BENDINGS = (1e-5, 1e-4, 1e-3)
#: the tables of a sheet with bending: rows per decade and nodes per piece (coarser than the
#: membrane's, each node being a root solve in Python with its profile; ``benchmarks/explorer.py``)
BENDING_ROWS_PER_DECADE, BENDING_NODES = 6, 20
#: what the footer says of the sheet's tables (measured by ``tests/test_explorer_bending.py``)
BENDING_ACCURACY = "with bending, β &gt; 0, on coarser tables: to 2e-3, and 1e-2 within 1 % of a fold"
#: tabulated deformabilities per decade of Gamma (rows are added around each change of structure)
DEFAULT_ROWS_PER_DECADE = 16
#: mesh cells of the precomputed dynamic runs
DEFAULT_CELLS = 100
#: file written by ``elastocap explore`` unless told otherwise
DEFAULT_OUTPUT = "explorer.html"
#: the point shown when the page opens (three equilibria, as in fig:Bifurcation)
INITIAL_POINT = (100.0, 8.0)


@dataclass
class ExplorerReport:
    """What :func:`write_explorer` did: the file, its size and where the time went."""

    path: str
    bytes: int = 0
    adhesions: tuple = ()
    bendings: tuple = ()
    rows: int = 0
    seconds: dict = field(default_factory=dict)


def landscape_tables(
    *,
    adhesion: float,
    gamma_range=GAMMA_RANGE,
    rows_per_decade: int = DEFAULT_ROWS_PER_DECADE,
    nodes: int = 24,
    bending: float = 0.0,
) -> dict:
    """The page's part of one landscape (:func:`build_landscape`): ``landscape``, its JSON payload
    (float32 tables, :func:`.data.landscape_payload`), ``regime``, the regime map drawn from
    exactly those float32 numbers, and ``rows``.  ``bending`` > 0 (at ``adhesion`` = 0): the sheet's
    tables, without adaptive rows (:func:`build_landscape`)."""
    from . import data as payload

    pl = payload.landscape_payload(
        build_landscape(
            adhesion=adhesion,
            gamma_range=gamma_range,
            rows_per_decade=rows_per_decade,
            nodes=nodes,
            bending=bending,
            refine=not bending,
        )
    )
    land = payload.landscape_from_payload(pl)  # the page and everything drawn from it use these numbers
    reg = payload.regime_payload(land)
    return {"landscape": pl, "regime": {"regions": _regions(reg.pop("quads")), **reg}, "rows": land.rows}


def landscape_spec(
    adhesion: float,
    gamma_range=GAMMA_RANGE,
    rows_per_decade: int = DEFAULT_ROWS_PER_DECADE,
    nodes: int = 24,
    bending: float = 0.0,
):
    """The :class:`~elastocap._cache.Spec` of one landscape of the page (:func:`landscape_tables`):
    :func:`explorer_data` reads it through the active memo, so ``elastocap paper`` and
    ``elastocap explore`` can build the landscapes (tables and regime maps) as separate tasks on
    worker processes and the page finds them."""
    from .._cache import spec

    extra = {"bending": float(bending)} if bending else {}  # the membrane's specs keep their keys
    return spec(
        landscape_tables,
        adhesion=float(adhesion),
        gamma_range=tuple(float(g) for g in gamma_range),
        rows_per_decade=int(rows_per_decade),
        nodes=int(nodes),
        **extra,
    )


def explorer_specs(
    *,
    adhesions=ADHESIONS,
    gamma_range=GAMMA_RANGE,
    rows_per_decade: int = DEFAULT_ROWS_PER_DECADE,
    nodes: int = 24,
    cells: int = DEFAULT_CELLS,
    runs=None,
    bendings=BENDINGS,
) -> tuple[list, list]:
    """``(landscapes, runs)``: the specs of the expensive parts of the page that
    :func:`explorer_data` with these options reads through the active memo (the membrane's
    landscapes, one per W, then the sheet's, one per beta)."""
    from .data import DEFAULT_RUNS, run_spec

    return (
        _landscape_specs(adhesions, gamma_range, rows_per_decade, nodes, bendings),
        [run_spec(r, cells=cells) for r in (DEFAULT_RUNS if runs is None else runs)],
    )


def _landscape_specs(adhesions, gamma_range, rows_per_decade, nodes, bendings) -> list:
    """The specs of the page's landscapes: one per W, then one per beta > 0 (at W = 0, on the
    coarser :data:`BENDING_ROWS_PER_DECADE` x :data:`BENDING_NODES` tables)."""
    specs = [landscape_spec(w, gamma_range, rows_per_decade, nodes) for w in adhesions]
    for b in bendings:
        if not float(b) > 0.0:
            raise ValueError(f"`bendings` must be positive numbers (beta = 0 is the membrane), got {b!r}.")
        specs.append(landscape_spec(0.0, gamma_range, BENDING_ROWS_PER_DECADE, BENDING_NODES, bending=b))
    return specs


def explorer_data(
    *,
    adhesions=ADHESIONS,
    gamma_range=GAMMA_RANGE,
    rows_per_decade: int = DEFAULT_ROWS_PER_DECADE,
    nodes: int = 24,
    cells: int = DEFAULT_CELLS,
    runs=None,
    bendings=BENDINGS,
    progress=None,
) -> tuple[dict, ExplorerReport]:
    """Compute everything the page shows; returns ``(data, report)``.

    One landscape (and its regime map) per solid-solid adhesion ``W`` in ``adhesions``, read
    through the active memo (:func:`landscape_spec`), then one per bending stiffness ``beta`` in
    ``bendings`` (at W = 0: the page offers beta > 0 with W = 0 only), and the dynamic runs
    ``runs`` (default :data:`.data.DEFAULT_RUNS`, membranes).
    """
    from .._cache import active
    from . import data as payload

    report = ExplorerReport("")
    lands, regimes = [], []
    t0 = time.perf_counter()
    for s in _landscape_specs(adhesions, gamma_range, rows_per_decade, nodes, bendings):
        tables = active().get(s)
        lands.append(tables["landscape"])
        regimes.append(tables["regime"])
        report.rows += tables["rows"]
        if progress is not None:
            progress(f"landscape {landscape_label(s)}: {tables['rows']} rows")
    report.seconds["landscapes"] = time.perf_counter() - t0
    t1 = time.perf_counter()
    dyn = (
        payload.dynamic_runs(cells=cells, progress=progress)
        if runs is None
        else payload.dynamic_runs(runs, cells=cells, progress=progress)
    )
    report.seconds["dynamics"] = time.perf_counter() - t1
    report.adhesions = tuple(float(w) for w in adhesions)
    report.bendings = tuple(float(b) for b in bendings)
    data = {
        "landscapes": lands,
        "regimes": regimes,
        "presets": active().get(part_specs()[1]),
        "runs": dyn,
        "hinf_range": list(HINF_RANGE),
        "gamma_range": [float(g) for g in gamma_range],
        "initial": {"gamma": INITIAL_POINT[0], "hinf": INITIAL_POINT[1]},
    }
    return data, report


def landscape_label(s) -> str:
    """``W = ...`` or ``beta = ...`` of a landscape spec."""
    kw = dict(s.kwargs)
    return f"beta = {kw['bending']:g}" if kw.get("bending") else f"W = {kw['adhesion']:g}"


def _regions(quads: dict) -> list[dict]:
    """The quads of the map grouped by region: one ``{left, right, bottom, top}`` per label of
    :data:`REGION_STYLE`, in its order, and a last one for any other label (drawn in
    :data:`.plots.OTHER_REGION`).  Each group is one Bokeh renderer with one fill and one hatch: a
    hatch given per quad makes BokehJS build a pattern canvas for every quad at every repaint
    (seconds for the ~1500 quads of a map)."""
    index = {label: k for k, label in enumerate(REGION_STYLE)}
    out = [{"left": [], "right": [], "bottom": [], "top": []} for _ in range(len(REGION_STYLE) + 1)]
    for i, label in enumerate(quads["label"]):
        group = out[index.get(label, len(REGION_STYLE))]
        for key in group:
            group[key].append(quads[key][i])
    return out


def _script() -> str:
    return importlib_resources.files(__package__).joinpath("explorer.js").read_text(encoding="utf-8")


def page_parts() -> dict:
    """The parts of the page that do not depend on its data: ``bokeh_js`` (BokehJS, inlined),
    and the ``script`` and ``divs`` of the plots (:func:`.plots.figures`, Bokeh's ``components``)."""
    from bokeh.embed import components
    from bokeh.resources import Resources

    script, divs = components(figures())
    return {"bokeh_js": Resources(mode="inline", components=["bokeh"]).render_js(), "script": script, "divs": divs}


def part_specs() -> list:
    """The specs of :func:`page_parts` and of the SI presets (:func:`.data.preset_payload`): read
    through the active memo by :func:`explorer_html` and :func:`explorer_data`, so that
    :func:`write_explorer` and ``elastocap paper`` build them (Bokeh's and pint's imports, ~1.3 s
    and ~0.6 s of CPU) on a worker beside the tables instead of after them."""
    from .._cache import spec
    from .data import preset_payload

    return [spec(page_parts), spec(preset_payload)]


def explorer_html(data: dict) -> str:
    """The page for ``data`` (from :func:`explorer_data`): one self-contained HTML document."""
    from .._cache import active
    from .._version import __version__

    parts = active().get(part_specs()[0])
    script, divs, bokeh_js = parts["script"], parts["divs"], parts["bokeh_js"]
    payload = json.dumps(data, allow_nan=False, separators=(",", ":")).replace("</", "<\\/")
    esc = html.escape
    w_options = "".join(
        f'<option value="{k}">W = {land["adhesion"]:g}</option>'
        for k, land in enumerate(data["landscapes"])
        if not land.get("bending")
    )
    b_options = '<option value="0">β = 0 (membrane)</option>' + "".join(
        f'<option value="{k}">β = {land["bending"]:g}</option>'
        for k, land in enumerate(data["landscapes"])
        if land.get("bending")
    )
    u_options = '<option value="-1">dimensionless</option>' + "".join(
        f'<option value="{k}">{esc(p["name"])} (SI)</option>' for k, p in enumerate(data["presets"])
    )
    r_options = "".join(f'<option value="{k}">{esc(r["label"])}</option>' for k, r in enumerate(data["runs"]))
    return TEMPLATE.format(
        version=esc(__version__),
        bokeh_js=bokeh_js,
        bokeh_script=script,
        payload=payload,
        js=_script(),
        bending_accuracy=BENDING_ACCURACY,
        w_options=w_options,
        b_options=b_options,
        u_options=u_options,
        r_options=r_options,
        **divs,
    )


def write_explorer(path: str, *, progress=None, jobs: int | None = 1, **options) -> ExplorerReport:
    """Compute the data, render the page and write it to ``path`` atomically.

    ``options`` go to :func:`explorer_data`.  With ``jobs`` > 1 (None: the CPU count) the
    landscapes and dynamic runs not yet in the active memo are computed first on that many
    worker processes, largest first (:mod:`elastocap._parallel`); the page is the same.  The file
    is written to a temporary name in the same directory, flushed to disk and renamed.
    """
    from .._cache import active
    from ..safe_write import check_output_file, write_text

    check_output_file(path, what="`path`")  # before the computation
    jobs = (os.cpu_count() or 1) if jobs is None else int(jobs)
    if jobs < 1:
        raise ValueError(f"`jobs` must be at least 1, got {jobs}.")
    t0 = time.perf_counter()
    lands, runs = explorer_specs(**options)
    todo = [s for s in lands + runs + part_specs() if s not in active()]
    if jobs > 1 and len(todo) > 1:
        _compute_in_parallel(todo, jobs, progress)
    data, report = explorer_data(progress=progress, **options)
    t1 = time.perf_counter()
    text = explorer_html(data)
    report.seconds["render"] = time.perf_counter() - t1
    write_text(path, text)  # temporary file in the same directory, fsync, rename
    report.path = path
    report.bytes = os.path.getsize(path)
    report.seconds["total"] = time.perf_counter() - t0
    return report


#: estimated seconds of a landscape (W > 0: about 1 s, W = 0 0.3 s; ``benchmarks/explorer.py``),
#: of an animated run (about 1 s) and of the page's parts (:func:`part_specs`: Bokeh's 1.3 s, the
#: presets' 0.6 s): only the order in which they start depends on them
LANDSCAPE_COST, RUN_COST = 1.0, 1.0
PART_COSTS = {"page_parts": 1.3, "preset_payload": 0.6}


def _compute_in_parallel(specs, jobs: int, progress) -> None:
    """Compute ``specs`` into the active memo on ``jobs`` processes (a failure stays in the memo
    and is raised where the page reads it)."""
    from .._cache import active
    from .._parallel import Task, compute_spec, run_tasks

    def done(task, outcome):
        if progress is not None:
            progress(f"{task.label} ({outcome.seconds:.1f} s)")

    tasks = [
        Task(
            s,
            compute_spec,
            (s,),
            LANDSCAPE_COST if s.name == "landscape_tables" else PART_COSTS.get(s.name, RUN_COST),
            label=s.label if s.name != "landscape_tables" else f"landscape {landscape_label(s)}",
        )
        for s in specs
    ]
    run_tasks(tasks, jobs=jobs, on_done=done, memo=active())


TEMPLATE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>elastocap explorer: the equilibrium landscape</title>
<meta name="viewport" content="width=device-width, initial-scale=1">
<style>
body{{font-family:system-ui,sans-serif;margin:0 auto;max-width:1280px;padding:0 14px;color:#222}}
h1{{font-size:1.3em;margin:.6em 0 .2em}} p.lead{{margin:.2em 0 .6em;color:#444;font-size:.92em}}
.controls{{display:flex;flex-wrap:wrap;gap:14px;align-items:center;background:#f4f6f8;padding:6px 10px;border-radius:6px;font-size:.9em}}
.controls input{{width:6.5em}} .note{{color:#888;font-size:.85em}}
.grid{{display:grid;grid-template-columns:minmax(0,1.15fr) minmax(0,1fr);gap:14px;margin-top:10px}}
#equilibria{{font-size:.9em}} #equilibria table{{border-collapse:collapse;width:100%}}
#equilibria td,#equilibria th{{border-bottom:1px solid #ddd;padding:3px 6px;text-align:right}}
#equilibria td:nth-child(2),#equilibria th:nth-child(2){{text-align:left}}
.swatch{{display:inline-block;width:.8em;height:.8em;margin-right:4px;border-radius:2px}}
p.point{{font-size:1.05em;margin:.2em 0}} p.si{{margin:.2em 0;color:#555}} p.count{{margin:.3em 0 .5em;font-weight:600}}
h2{{font-size:1.05em;margin:1em 0 .3em}} footer{{color:#888;font-size:.8em;margin:1.5em 0}}
</style>
{bokeh_js}
</head><body>
<h1>Elasto-capillary adhesion: the equilibrium landscape</h1>
<p class="lead">A tense membrane clamped at height H∞ above a plate, pulled down by a drop (Butler, Box, Robert &amp;
Vella 2019). Click or drag on the map: every equilibrium at that (Γ, H∞) is listed with its force, meniscus radius
R<sub>M</sub>, contact radius C and meniscus height H<sub>M</sub>, drawn below, and marked on the force curve at that Γ
(thick: contact, thin: no contact, dashed: unstable; dotted: the jump to the other stable state at a fold).
With solid–solid adhesion W &gt; 0 the contact onset is a corner of the curve (a fold where H∞ turns back there),
up to five equilibria coexist, and below Γ = 8/π² contact exists as an island flooded at both ends.
The bending menu makes the membrane a sheet of dimensionless bending stiffness β = B/(T L²) (at W = 0): the sheet
leaves the plate and the clamp tangentially, over layers of width √β.</p>
<form class="controls" id="point-form">
<label>Γ <input id="gamma-input" type="text"></label>
<label>H∞ <input id="hinf-input" type="text"></label>
<button type="submit">go</button>
<label>solid–solid adhesion <select id="w-select">{w_options}</select></label>
<label>bending stiffness <select id="b-select">{b_options}</select></label>
<span class="note" id="b-note">a sheet with bending (β &gt; 0) is tabulated at W = 0 only</span>
<label>units <select id="units-select">{u_options}</select></label>
</form>
<div class="grid">
<div>{map}</div>
<div id="equilibria"></div>
<div>{curve}</div>
<div>{profile}</div>
</div>
<h2>Dynamics (lubrication model, precomputed)</h2>
<div class="controls">
<label>run <select id="run-select">{r_options}</select></label>
<button type="button" id="play">▶ play</button>
<input type="range" id="frame" min="0" max="0" value="0" style="width:260px">
<span id="run-status"></span>
</div>
<div class="grid">
<div>{dyn_profile}</div>
<div>{dyn_force}</div>
</div>
<footer>Generated by elastocap {version} (<code>elastocap explore</code>). Equilibria are read off tables of the
branch curves computed with <code>elastocap.equilibria</code>; forces, radii and heights agree with it to 1e-3, also
next to folds ({bending_accuracy}).</footer>
<script type="application/json" id="explorer-data">{payload}</script>
{bokeh_script}
<script>
{js}
</script>
</body></html>
"""
