"""Reproduce the paper: every theoretical figure plus a table of its quantitative claims.

:func:`reproduce` writes each figure of :data:`elastocap.figures.FIGURES` (the registry: name,
label, caption, data, drawing, quick options) as a PNG into an output directory, evaluates the
claims of :data:`CLAIMS` tied to those figures, and
writes ``index.html`` showing each figure next to the paper's caption and the
claims table (paper's number against the number just computed).  A figure or
claim that fails is reported on the page with its error; the others go on.

How the work is done: :func:`plan` lists the expensive runs each figure needs
(:mod:`elastocap.paperdata`); each distinct run is computed once on local worker
processes, longest first (:mod:`elastocap._parallel`), into one memo
(:mod:`elastocap._cache`); each figure is drawn, and each claim evaluated, as a task of its own
once the runs it reads are stored.  The workers are prepared by :mod:`elastocap._paper_workers`
(imports and kernels loaded before they are forked; with a cold numba cache the dynamics compiled
once, by a first task).  Measured times: ``benchmarks/paper.py``.
"""

from __future__ import annotations

import html
import os
import time
from dataclasses import dataclass, field

from ._paper_workers import (
    STATICS_WARM_UP,
    WARM_UP,
    after_compiling_dynamics,
    dynamics_uncached,
    prepare_workers,
    with_statics_compile,
)
from .figures.registry import FIGURES
from .paperdata.claims import CLAIMS, Claim

__all__ = [
    "reproduce",
    "plan",
    "claims_for",
    "claim_parameters",
    "render_html",
    "Report",
    "FigureRecord",
    "ClaimResult",
    "Claim",
    "CLAIMS",
]

#: estimated seconds of each kind of run: the longest run of that kind, CPU seconds measured one
#: after another in one process on the shared 2-core machine (``benchmarks/paper.py --cases costs``);
#: the longest start first, and only the order in which runs start depends on these numbers
RUN_COSTS = {  # adhesion_map_point: the longest test of the map's sweep on 2 workers (docs/bending.md)
    "adhesion_map_point": 23.5,
    "experiment_protocol_run": 13.7,
    "contact_approach": 2.8,
    "load_test": 2.5,
    "dynamic_yank": 2.4,
    "hold_force": 2.3,
    "tension_change_run": 1.6,
    "force_approach": 1.4,
    "noncontact_approach": 0.7,
    "optimal_detachment": 0.55,
    "decay_fit": 0.5,
    "dimple_snapshots": 0.3,
    "branch_table_gamma": 0.3,
    "regime_map": 0.2,
    "fold_curves": 0.06,
    "branch_table": 0.01,
    "PhysicalSystem.branch_table": 0.01,
}
#: the same in quick mode (coarser meshes where they help; the protocols of 6d are not coarsened)
QUICK_RUN_COSTS = {
    **RUN_COSTS,
    "adhesion_map_point": 3.0,
    "experiment_protocol_run": 8.9,
    "load_test": 1.7,
    "dynamic_yank": 1.5,
    "hold_force": 1.5,
    "contact_approach": 1.2,
    "tension_change_run": 0.9,
    "force_approach": 0.9,
    "noncontact_approach": 0.5,
    "dimple_snapshots": 0.2,
    "branch_table_gamma": 0.2,
    "regime_map": 0.05,
}
#: estimate for a run not listed, and for evaluating one claim once its runs are done
DEFAULT_RUN_COST = 0.3
CLAIM_COST = 0.2
#: estimated seconds of the explorer's membrane landscapes by adhesion W (CPU, measured as above)
LANDSCAPE_COSTS = {0.0: 0.3, 0.01: 0.8, 0.1: 0.85, 1.0: 1.0}
#: ... of one of its landscapes of a sheet with bending (beta > 0, at W = 0; 0.6 s measured, 1.6 s
#: where the statics stay in Python: numba's cache without their kernels)
BENDING_LANDSCAPE_COST = 0.6
#: ... of one of its animated dynamic runs (0.5-0.7 s measured)
EXPLORER_RUN_COST = 0.7
#: estimated seconds of the explorer page once its landscapes, runs and parts (Bokeh's plots, the
#: presets: tasks of their own) are built: the JSON payload and the file
EXPLORER_COST = 0.3


@dataclass
class ClaimResult:
    """A claim of :data:`CLAIMS` as evaluated: ``value`` text and agreement ``ok``, or ``error``;
    ``finding``: a comparison with the experiments (:attr:`Claim.finding`), whose disagreement is
    reported but does not make the reproduction incomplete."""

    text: str
    paper: str
    figures: tuple
    value: str = ""
    ok: bool | None = None
    error: str = ""
    finding: bool = False


@dataclass
class FigureRecord:
    """A figure of :data:`elastocap.figures.FIGURES` as produced: its PNG ``file`` or the ``error``; ``seconds``
    of drawing plus its runs."""

    name: str
    label: str
    caption: str
    file: str = ""
    seconds: float = 0.0
    error: str = ""


@dataclass
class Report:
    """What :func:`reproduce` did: figures, claims, every run (``runs``: label, seconds, error)."""

    outdir: str
    figures: list = field(default_factory=list)
    claims: list = field(default_factory=list)
    runs: list = field(default_factory=list)
    jobs: int = 1
    elapsed: float = 0.0
    explorer: str = ""  # file name of the interactive explorer, when written
    explorer_error: str = ""

    @property
    def index(self) -> str:
        return os.path.join(self.outdir, "index.html")

    @property
    def failed(self) -> list:
        """Names of the figures that were not produced."""
        return [f.name for f in self.figures if f.error]

    @property
    def complete(self) -> bool:
        """Every figure was produced, every claim computed and reproduced (a finding, a comparison
        with the experiments, only computed), and the explorer written when it was asked for."""
        return (
            not self.failed
            and all(not c.error and (c.ok or c.finding) for c in self.claims)
            and not self.explorer_error
        )


def claims_for(figures) -> list:
    """The claims tied to any of ``figures`` (all claims when ``figures`` is None)."""
    return [c for c in CLAIMS if figures is None or set(c.figures) & set(figures)]


def claim_parameters(claim: Claim, quick: bool) -> dict:
    """The keyword arguments of ``claim``'s numbers and units in this mode: those of the figure it
    follows (:attr:`Claim.follows`), so that it reads that figure's runs, or none."""
    return FIGURES[claim.follows].parameters(quick) if claim.follows else {}


def plan(figures=None, *, quick: bool = False) -> tuple[dict, list]:
    """``({figure: [specs of its runs]}, claims)`` of a reproduction of ``figures``.

    Runs shared between figures (and with the claims) appear under each figure that needs
    them; :func:`reproduce` computes each distinct spec once.
    """
    names = [n for n in FIGURES if figures is None or n in figures]
    return {n: FIGURES[n].units(quick) for n in names}, claims_for(None if figures is None else names)


def draw_figure(name: str, quick: bool, outdir: str, dpi: int) -> str:
    """Task: draw figure ``name`` to ``outdir/fig<name>.png`` (written atomically)."""
    from .figures import save_figure

    return os.path.basename(save_figure(name, os.path.join(outdir, f"fig{name}.png"), quick=quick, dpi=dpi))


def _count(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}{'es' if word.endswith('s') else 's'}"


#: explorer options in quick mode: coarse dynamic runs and the landscape without solid-solid
#: adhesion only (a smaller page; each W > 0 landscape costs about 1 s, ``benchmarks/explorer.py``)
QUICK_EXPLORER = {"cells": 60, "adhesions": (0.0,)}


def explorer_options(quick: bool) -> dict:
    """``explorer_data`` options of the page in this mode (:data:`QUICK_EXPLORER` or the defaults)."""
    from .explorer.page import ADHESIONS, DEFAULT_CELLS

    return dict(QUICK_EXPLORER) if quick else {"cells": DEFAULT_CELLS, "adhesions": ADHESIONS}


def write_explorer_page(outdir: str, quick: bool) -> str:
    """Task: the interactive explorer ``outdir/explorer.html`` (:mod:`elastocap.explorer`)."""
    from .explorer import write_explorer
    from .explorer.page import DEFAULT_OUTPUT

    write_explorer(os.path.join(outdir, DEFAULT_OUTPUT), **explorer_options(quick))
    return DEFAULT_OUTPUT


def evaluate_claim(index: int, quick: bool = False) -> ClaimResult:
    """Task: evaluate ``CLAIMS[index]`` (its runs are in the memo) in this mode."""
    claim = CLAIMS[index]
    c = ClaimResult(claim.text, claim.paper, tuple(claim.figures), finding=claim.finding)
    try:
        c.value, c.ok = claim.evaluate(claim_parameters(claim, quick))
    except Exception as exc:  # noqa: BLE001 - reported in the table, the others go on
        c.error = f"{type(exc).__name__}: {exc}"
    return c


def reproduce(
    outdir: str,
    *,
    quick: bool = False,
    figures=None,
    progress=None,
    jobs: int | None = None,
    explorer: bool | None = None,
) -> Report:
    """Regenerate the paper's figures and claims into ``outdir`` (created if needed).

    Every expensive run (a :class:`~elastocap._cache.Spec` from :mod:`elastocap.paperdata`)
    is computed once, even when several figures and claims use it, on ``jobs`` local
    processes (longest runs first); then each figure is drawn from the stored runs, and
    the claims tied to the drawn figures are evaluated.  A run or figure that fails is
    reported on the page with its error; the others go on.

    Every file is written atomically (:mod:`elastocap.safe_write`); ``outdir`` is checked
    before anything is computed (``ValueError`` if it is a file or cannot be created).

    Parameters
    ----------
    outdir : str
        Output directory; receives ``fig<NAME>.png`` files and ``index.html``.
    quick : bool
        Coarser meshes and fewer points (each figure's ``quick`` options in
        :data:`elastocap.figures.FIGURES`).
    figures : list of str, optional
        Subset of figure names (default: all of :data:`elastocap.figures.FIGURES`); only the
        runs these figures need are computed and only the claims tied to them evaluated.
    progress : bool or str, optional
        ``None`` (default): a bar if stderr is a terminal, else a line per finished stage
        with the elapsed time; ``True``/``False``: that, or nothing; or a
        :class:`~elastocap._progress.StageProgress` mode ("bar", "lines", "off").
    jobs : int, optional
        Worker processes, 1 to ``MAX_JOBS`` (256; default ``os.cpu_count()``), never more than
        there are tasks; 1 computes everything in this process.
    explorer : bool, optional
        Also write the interactive explorer ``explorer.html`` (:mod:`elastocap.explorer`, one
        task beside the runs) and link it from the page; default: when all figures are reproduced.
    """
    from ._cache import Memo
    from ._parallel import MAX_JOBS, check_jobs, run_tasks
    from ._progress import StageProgress
    from .safe_write import check_output_dir, write_text

    if figures is not None:
        unknown = sorted(set(figures) - set(FIGURES))
        if unknown:
            raise ValueError(f"`figures`: unknown names {unknown}; allowed: {list(FIGURES)}.")
    jobs = check_jobs(min(os.cpu_count() or 1, MAX_JOBS) if jobs is None else jobs)
    check_output_dir(outdir, what="`outdir`")
    os.makedirs(outdir, exist_ok=True)
    t_start = time.perf_counter()
    units, claims = plan(figures, quick=quick)
    with_explorer = explorer if explorer is not None else figures is None
    warm_up = jobs > 1 and dynamics_uncached()
    tasks, n_runs = _tasks(units, claims, quick, outdir, with_explorer, warm_up=warm_up, compile_statics=jobs > 1)
    memo = Memo()
    jobs = max(1, min(jobs, len(tasks)))  # never more worker processes than tasks (run_tasks starts no more)
    report = Report(outdir, jobs=jobs)
    collect = _Collector(report, memo, units)
    bar = StageProgress(len(tasks), mode=_progress_mode(progress))
    bar.note(
        f"{_count(n_runs, 'run')}, {_count(len(units), 'figure')}, {_count(len(claims), 'claim')} "
        f"on {_count(jobs, 'process')}"
    )

    def done(task, outcome):
        bar.stage(task.label, outcome.seconds, failed=outcome.error is not None)
        collect(task, outcome)

    if jobs > 1:
        prepare_workers(load_dynamics=not warm_up)
    try:
        run_tasks(tasks, jobs=jobs, on_done=done, memo=memo)
    finally:
        bar.close()
    report.claims = [collect.claims[CLAIMS.index(c)] for c in claims]
    report.figures = [collect.figures[name] for name in units]
    report.elapsed = time.perf_counter() - t_start
    write_text(report.index, render_html(report, quick=quick, subset=figures is not None))
    return report


def _progress_mode(progress) -> str:
    if progress is None or progress is True:
        return "auto"
    return "off" if progress is False else progress


def _tasks(
    units: dict,
    claims: list,
    quick: bool,
    outdir: str,
    explorer: bool,
    *,
    warm_up: bool = False,
    compile_statics: bool = False,
) -> tuple[list, int]:
    """The tasks of a reproduction: every distinct run, each claim, each figure and, with
    ``explorer``, the explorer's landscapes, runs and page; and the number of run tasks.  With
    ``warm_up``, first a task that compiles the dynamics kernels, which every run but the statics
    runs waits for (:func:`._paper_workers.after_compiling_dynamics`; none if no run calls the
    dynamics); with ``compile_statics`` and that task, a last task that compiles the statics kernels
    if numba's cache lacks them (:func:`._paper_workers.with_statics_compile`)."""
    from ._parallel import Task, compute_spec

    specs = list(dict.fromkeys(s for n in units for s in units[n]))
    for claim in claims:
        specs.extend(s for s in claim.specs(claim_parameters(claim, quick)) if s not in specs)
    costs = QUICK_RUN_COSTS if quick else RUN_COSTS
    tasks = [Task(s, compute_spec, (s,), costs.get(s.name, DEFAULT_RUN_COST), label=f"run {s.label}") for s in specs]
    for claim in claims:
        i = CLAIMS.index(claim)
        tasks.append(
            Task(
                ("claim", i),
                evaluate_claim,
                (i, quick),
                CLAIM_COST,
                tuple(claim.specs(claim_parameters(claim, quick))),
                label=f"claim {i + 1} ({claim.text[:40]}...)",
            )
        )
    dpi = 110 if quick else 160
    for name in units:
        tasks.append(
            Task(
                ("figure", name),
                draw_figure,
                (name, quick, outdir, dpi),
                FIGURES[name].draw_cost,
                tuple(units[name]),
                label=f"figure {name}",
            )
        )
    if explorer:
        tasks.extend(_explorer_tasks(quick, outdir))
    if warm_up:
        tasks = after_compiling_dynamics(tasks)
    # only beside the dynamics' compilation, which leaves a worker idle: alone it would be a task
    # the job waits for (``--only`` of a statics figure: a worker started just to compile)
    if compile_statics and any(t.key == WARM_UP for t in tasks):
        tasks = with_statics_compile(tasks)
    # every task keyed by a spec is a run (the explorer's landscapes and runs too), as the index
    # counts them when they finish
    return tasks, sum(_is_run(task) for task in tasks)


def landscape_cost(s) -> float:
    """Estimated seconds of the explorer landscape ``s``: a sheet's (``bending`` > 0) or the
    membrane's at its adhesion (:data:`LANDSCAPE_COSTS`)."""
    kw = dict(s.kwargs)
    if kw.get("bending"):
        return BENDING_LANDSCAPE_COST
    return LANDSCAPE_COSTS.get(kw["adhesion"], 1.0)


def _explorer_tasks(quick: bool, outdir: str) -> list:
    """The explorer's tasks: each landscape (labelled ``W = ...`` or ``beta = ...``) and each animated
    run is its own task (they balance over the workers), then the page, which reads them from the memo."""
    from ._parallel import Task, compute_spec
    from .explorer import page as explorer_page

    lands, runs = explorer_page.explorer_specs(**explorer_options(quick))
    tasks = [
        Task(s, compute_spec, (s,), landscape_cost(s), label=f"explorer landscape {explorer_page.landscape_label(s)}")
        for s in lands
    ]
    tasks.extend(Task(s, compute_spec, (s,), EXPLORER_RUN_COST, label=f"explorer run {s.args[0]}") for s in runs)
    parts = explorer_page.part_specs()  # Bokeh's plots and the SI presets: no run, and need none
    tasks.extend(
        Task(s, compute_spec, (s,), explorer_page.PART_COSTS[s.name], label=f"explorer {s.name}") for s in parts
    )
    tasks.append(
        Task(
            ("explorer",),
            write_explorer_page,
            (outdir, quick),
            EXPLORER_COST,
            tuple(lands + runs + parts),
            label="explorer page",
        )
    )
    return tasks


def _is_run(task) -> bool:
    """Whether ``task`` computes a run (any spec but the explorer page's parts and the compilation of
    the dynamics and statics kernels), as the index counts them."""
    from .explorer.page import part_specs

    return not isinstance(task.key, tuple) and task.key not in (*part_specs(), WARM_UP, STATICS_WARM_UP)


class _Collector:
    """Files what each finished task produced into the report: claim results, figure records, the
    explorer page, runs."""

    def __init__(self, report: Report, memo, units: dict):
        self.report, self.memo, self.units = report, memo, units
        self.claims: dict = {}
        self.figures = {name: FigureRecord(name, FIGURES[name].label, FIGURES[name].caption) for name in units}

    def __call__(self, task, outcome) -> None:
        key, error = task.key, outcome.error
        first_line = error.splitlines()[0] if error else ""
        if isinstance(key, tuple) and key[0] == "claim":
            claim = CLAIMS[key[1]]
            self.claims[key[1]] = (
                outcome.value
                if error is None
                else ClaimResult(claim.text, claim.paper, claim.figures, error=first_line, finding=claim.finding)
            )
        elif key == ("explorer",):
            self.report.explorer = outcome.value or ""
            self.report.explorer_error = first_line
        elif isinstance(key, tuple) and key[0] == "figure":
            rec = self.figures[key[1]]
            rec.seconds = outcome.seconds + sum(self.memo.seconds.get(s, 0.0) for s in self.units[rec.name])
            if error is None:
                rec.file = outcome.value
            else:
                rec.error = error
        elif _is_run(task):
            self.report.runs.append((key.label, outcome.seconds, error or ""))


def render_html(report: Report, *, quick: bool = False, subset: bool = False) -> str:
    """The index page: figures beside captions, then the claims table."""
    from ._version import __version__

    esc = html.escape
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        "<title>elastocap: reproduction of Butler et al. (2019)</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}"
        ".fig{display:flex;gap:1.5em;align-items:flex-start;border-top:1px solid #ccc;padding:1em 0}"
        ".fig img{max-width:560px;width:55%}.err{color:#a00;white-space:pre-wrap;font-size:small}"
        "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:4px 8px}"
        ".ok{color:#070}.bad{color:#a00}</style></head><body>",
        "<h1>Elasto-capillary adhesion: reproduction</h1>",
        f"<p>Butler, Box, Robert &amp; Vella, <i>Phys. Rev. Fluids</i> 4, 033601 (2019), regenerated by "
        f"elastocap {esc(__version__)}{' (quick mode)' if quick else ''}.</p>",
        f"<p><small>{_count(len(report.runs), 'run')} on {_count(report.jobs, 'process')}, "
        f"{report.elapsed:.0f} s in all.</small></p>",
        (
            f'<p><a href="{esc(report.explorer)}">Interactive explorer</a>: the regime map, every equilibrium '
            "at a clicked point, the force curve and dynamic runs (one offline page).</p>"
            if report.explorer
            else f'<p class="err">explorer not written: {esc(report.explorer_error)}</p>'
            if report.explorer_error
            else ""
        ),
        "<h2>Quantitative claims</h2>",
        "<p>The claims tied to the figures on this page.</p>" if subset else "",
        "<table><tr><th>claim</th><th>paper</th><th>computed</th><th>agrees</th></tr>",
    ]
    for c in report.claims:
        if c.error:
            verdict, value = '<span class="bad">error</span>', f'<span class="err">{esc(c.error)}</span>'
        else:
            verdict = '<span class="ok">yes</span>' if c.ok else '<span class="bad">no</span>'
            if c.finding:  # a comparison with the experiments: a finding either way
                verdict = (
                    '<span class="ok">agreement</span>' if c.ok else '<span class="bad">DISAGREEMENT</span>'
                ) + "<br><small>(experiment; a finding)</small>"
            value = esc(c.value)
        parts.append(f"<tr><td>{esc(c.text)}</td><td>{esc(c.paper)}</td><td>{value}</td><td>{verdict}</td></tr>")
    parts.append("</table><h2>Figures</h2>")
    for f in report.figures:
        parts.append('<div class="fig">')
        if f.file:
            parts.append(f'<img src="{esc(f.file)}" alt="figure {esc(f.name)}">')
        parts.append(f"<div><h3>Figure {esc(f.name)} <small>({esc(f.label)})</small></h3><p>{esc(f.caption)}</p>")
        if f.error:
            parts.append(f'<p class="err">{esc(f.error)}</p>')
        else:
            parts.append(f"<p><small>computed in {f.seconds:.1f} s (its runs and drawing)</small></p>")
        parts.append("</div></div>")
    # lets a headless browser report how many images actually decoded (tests/test_paper.py)
    parts.append(
        "<script>window.addEventListener('load',function(){var im=document.images,n=0;"
        "for(var i=0;i<im.length;i++){if(im[i].complete&&im[i].naturalWidth>0)n++;}"
        "document.body.setAttribute('data-images-loaded',n+'/'+im.length);});</script>"
    )
    parts.append("</body></html>")
    return "\n".join(parts)
