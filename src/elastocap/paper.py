"""Reproduce the paper: every theoretical figure plus a table of its quantitative claims.

:func:`reproduce` writes each figure of :data:`PAPER_FIGURES` as a PNG into an
output directory, evaluates every claim of :data:`CLAIMS` with the library, and
writes ``index.html`` showing each figure next to the paper's caption and the
claims table (paper's number against the number just computed).  A figure or
claim that fails is reported on the page with its error; the others go on.
"""

from __future__ import annotations

import html
import os
import time
import traceback
from dataclasses import dataclass, field

#: (figure name, LaTeX label in the paper, caption quoted or condensed from the paper)
PAPER_FIGURES = [
    ("2a", "fig:EqlForce", "The dimensionless adhesive force F(Γ, H∞) at fixed deformability Γ = 1, 10, 10², "
     "10³, 10⁴ and varying edge height H∞, compared to a perfectly rigid membrane Γ = 0 (dotted). Thick: "
     "contact; thin: no contact; dashed: unstable; solid circles: flooding R_M = 1."),
    ("2b", "fig:EqlForce", "The adhesive force at fixed edge height H∞ = 2, 5, 10, 20 and varying "
     "deformability Γ."),
    ("3a", "fig:Bifurcation", "The equilibrium meniscus radius R_M (blue) and contact point C (red) against "
     "H∞ at Γ = 100: stable non-contacting (thin), unstable (dashed) and stable contacting (thick) solutions. "
     "Inset: membrane profiles of the two stable solutions at H∞ = 8."),
    ("3b", "fig:Bifurcation", "The meniscus height H_M against H∞ at Γ = 100; dotted: H_M = H∞."),
    ("4", "fig:Multiple Solns", "The number and type of equilibria over (Γ, H∞)."),
    ("6", "fig:Experiment", "Theory for the three experiments in dimensional form: force and meniscus radius "
     "against the gap h∞ (T = 4.9, 5.1, 5.2 N/m; V = 7.8, 8.2, 9.9 µL; Γ = 1100, 970, 650)."),
    ("7", "fig:TensionChange", "Increasing the tension from 2.5 to 7.1 N/m at h∞ = 1.1 mm (V = 7.8 µL) "
     "switches strong adhesion off."),
    ("9a", "fig:DynamicForce", "Approach of F(t) to F∞ without contact: exponential, with the linear-stability "
     "decay rate dashed (H∞ = 5)."),
    ("9b", "fig:DynamicForce", "Approach of F(t) to F∞ in contact: a power law (H∞ = 5)."),
    ("9d", "fig:WaitExpt", "Predicted hold time t_hold against waiting time t_wait for the 2.7 g load test."),
    ("10", "fig:DimpleFormation", "Snapshots of the membrane and drop during the approach to contact "
     "(Γ = 100, H∞ = 5): fluid trapped in a dimple drains slowly."),
    ("11", "fig:ForceDynamics", "F∞ − F(t) from the numerics against the asymptotic dimple theory; inset: the "
     "error of the two-term expansion against t^(−1/2) (Γ = 10, H∞ = 2.5)."),
    ("12", "fig:WorkofAdhesion", "Work of separation: (a) yanking at fixed Γ, (b) peeling (decreasing Γ) then "
     "yanking."),
    ("13", "fig:DetachPaths", "Detachment paths in (Γ, H∞) from a contacting state: yanking (dashed), "
     "peel-then-yank (solid) and the optimum (dotted)."),
    ("14a", "fig:DynamicEnergy", "Force against H∞ when pulling at constant rates, with the quasi-static curve."),
    ("14b", "fig:DynamicEnergy", "Work of separation against the pulling rate (Γ = 100, H∞ = 5), with the "
     "quasi-static yank and the optimal quasi-static strategy."),
    ("jones-wilson", "Ap:SimSoln", "The Jones-Wilson neck similarity solution g(z): g³g‴ = 1, g′ → −1 "
     "(z → −∞), g″ → k (z → ∞)."),
]


@dataclass
class Claim:
    """One quantitative statement of the paper and how to compute it."""

    text: str
    paper: str
    compute: object  # callable() -> (value_text, ok: bool)
    value: str = ""
    ok: bool | None = None
    error: str = ""


def _claim_three_equilibria():
    from .statics import equilibria

    e8, e5 = equilibria(100, 8), equilibria(100, 5)
    ok = len(e8) == 3 and sum(e.contact for e in e8) == 1 and len(e5) == 1 and e5[0].contact
    return f"{len(e8)} at H∞=8 ({sum(e.contact for e in e8)} contacting); {len(e5)} at H∞=5", ok


def _claim_middle_unstable():
    from .statics import equilibria

    s = [e.stable for e in equilibria(100, 8)]
    return f"stability {s}", s == [True, False, True]


def _claim_force_gain():
    from .statics import branch_table

    df = branch_table(1e4, hinf_max=200.0)
    gain = float((df.force * df.hinf**2 / 2.0)[df.stable].max())
    return f"max F/F_rigid = {gain:.0f} (Γ = 10⁴)", gain >= 100.0


def _claim_k():
    from .asymptotics import jones_wilson

    jw = jones_wilson()
    return f"k = {jw.k:.6f}", abs(jw.k - 1.21) < 0.005


def _claim_a():
    from .asymptotics import jones_wilson

    jw = jones_wilson()
    return f"A = {jw.A:.5f}", abs(jw.A - 0.20) < 0.005


def _claim_experiment_gammas():
    from .lab.presets import PRESETS

    names = [n for n in PRESETS if n.startswith("experiment")]
    vals = [PRESETS[n].system.gamma for n in names]
    targets = [1100, 970, 650]
    ok = len(vals) == 3 and all(abs(v / t - 1) < 0.03 for v, t in zip(vals, targets))
    return ", ".join(f"{v:.0f}" for v in vals), ok


def _claim_load_test():
    from .lab.presets import PRESETS

    p = PRESETS["load-test"]
    eqs = [e for e in p.system.equilibria() if e.contact and e.stable]
    cap = max((e.force for e in eqs), default=0.0)
    need = p.load_force  # the 2.7 g load times the package's one STANDARD_GRAVITY
    return f"contacting capacity {cap * 1e3:.1f} mN vs load {need * 1e3:.1f} mN", cap > need


def _claim_peel_saving():
    from .detachment import optimal_detachment

    opt = optimal_detachment(100.0, 5.0)
    pct = 100.0 * opt.saving_vs_yank
    return f"{pct:.1f} %", 3.0 <= pct <= 12.0


def _claim_rate_ratio():
    from .detachment import dynamic_yank

    w1 = dynamic_yank(100.0, 5.0, 1.0).work
    w100 = dynamic_yank(100.0, 5.0, 100.0).work
    return f"W(100)/W(1) = {w100 / w1:.2f}", w100 / w1 > 2.0


def _claim_time_scale():
    from .lab.presets import PRESETS

    t = PRESETS["experiment-1"].system.time_scale
    return f"t* = {t:.0f} s", 300 < t < 500


def _claim_exponential_decay():
    import numpy as np

    from .dynamics import growth_rate, simulate
    from .statics import equilibria

    eq = [e for e in equilibria(10.0, 5.0) if e.stable][0]
    sigma = growth_rate(eq)
    # the window 6..12 e-folds: later modes have decayed, the error is still far above tolerance
    run = simulate(10.0, 5.0, 12.0 / abs(sigma), times=np.linspace(6.0, 12.0, 9) / abs(sigma), rtol=1e-9,
                   atol=1e-14)
    err = np.abs(np.asarray(run.force)[1:] - eq.force)
    rate = np.polyfit(np.asarray(run.t)[1:], np.log(err), 1)[0]
    return f"fitted rate {rate:.6g} vs sigma {sigma:.6g}", abs(rate / sigma - 1) < 0.01


def _claim_tension_switch():
    from .lab.presets import PRESETS

    p = PRESETS["tension-change"]
    before = [e for e in p.system.equilibria() if e.stable]
    after = [e for e in p.system.with_(tension=7.1).equilibria() if e.stable]
    ok = any(e.contact for e in before) and not any(e.contact for e in after)
    f_b = max(e.force for e in before) * 1e3
    f_a = max(e.force for e in after) * 1e3
    return f"contact at 2.5 N/m ({f_b:.1f} mN); none at 7.1 N/m ({f_a:.2f} mN)", ok


def _claim_bistable_experiments():
    from .lab.presets import PRESETS

    counts = []
    for name in ("experiment-1", "experiment-2", "experiment-3"):
        stable = [e for e in PRESETS[name].system.equilibria() if e.stable]
        counts.append(sum(1 for e in stable if e.contact) * 10 + sum(1 for e in stable if not e.contact))
    ok = all(c == 11 for c in counts)
    return "one contacting + one non-contacting stable state at h∞ = 0.75 mm in all three" if ok else str(counts), ok


CLAIMS = [
    Claim("Γ = 100: three equilibria at H∞ = 8 (one contacting), one contacting at H∞ = 5", "3 / 1",
          _claim_three_equilibria),
    Claim("With three equilibria the middle one is unstable (Maddocks)", "stable, unstable, stable",
          _claim_middle_unstable),
    Claim("Soft adhesion can be two orders of magnitude above the rigid force", "~100×", _claim_force_gain),
    Claim("Jones-Wilson constant k", "1.21", _claim_k),
    Claim("Similarity constant A = (2⁹k)^(−1/4)", "0.20", _claim_a),
    Claim("Deformability of the three experiments", "1100, 970, 650", _claim_experiment_gammas),
    Claim("Load test: a contacting equilibrium holds 2.7 g at h∞ = 0.3 mm", "yes", _claim_load_test),
    Claim("Experimental time scale t* = 12µL⁴/(γV cos θ)", "≈ 400 s", _claim_time_scale),
    Claim("Two stable states (bistability) for the experiments' parameters", "yes", _claim_bistable_experiments),
    Claim("Raising the tension 2.5 → 7.1 N/m at h∞ = 1.1 mm switches contact off", "yes", _claim_tension_switch),
    Claim("Non-contacting approach: exponential at the linear-stability rate (Γ = 10, H∞ = 5)", "slope σ",
          _claim_exponential_decay),
    Claim("Peeling before yanking saves work of separation", "5-10 %", _claim_peel_saving),
    Claim("Dynamic yanking: work more than doubles between rate 1 and rate 100", "> 2", _claim_rate_ratio),
]


@dataclass
class FigureRecord:
    name: str
    label: str
    caption: str
    file: str = ""
    seconds: float = 0.0
    error: str = ""


@dataclass
class Report:
    outdir: str
    figures: list = field(default_factory=list)
    claims: list = field(default_factory=list)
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
        """Every figure was produced and every claim computed and reproduced."""
        return not self.failed and all(not c.error and c.ok for c in self.claims)


def reproduce(outdir: str, *, quick: bool = False, figures=None, progress: bool = False,
              explorer: bool | None = None) -> Report:
    """Regenerate the paper's figures and claims into ``outdir`` (created if needed).

    Every file is written atomically (:mod:`elastocap.safe_write`); ``outdir`` is checked
    before anything is computed (``ValueError`` if it is a file or cannot be created).

    Parameters
    ----------
    outdir : str
        Output directory; receives ``fig<NAME>.png`` files and ``index.html``.
    quick : bool
        Coarser meshes and fewer points (see ``elastocap.figures.QUICK_OPTIONS``).
    figures : list of str, optional
        Subset of figure names (default: all of :data:`PAPER_FIGURES`).
    progress : bool
        Show a progress bar on stderr.
    explorer : bool, optional
        Also write the interactive explorer ``explorer.html`` (:mod:`elastocap.explorer`) and
        link it from the page; default: when all figures are reproduced.
    """
    from .figures import FIGURES, save_figure
    from .safe_write import check_output_dir, write_text

    wanted = [f for f in PAPER_FIGURES if figures is None or f[0] in figures]
    if figures is not None:
        unknown = sorted(set(figures) - {f[0] for f in PAPER_FIGURES})
        if unknown:
            raise ValueError(f"`figures`: unknown names {unknown}; allowed: {[f[0] for f in PAPER_FIGURES]}.")
    check_output_dir(outdir, what="`outdir`")
    os.makedirs(outdir, exist_ok=True)
    report = Report(outdir)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(wanted) + len(CLAIMS), unit="item", leave=True)
    for name, label, caption in wanted:
        rec = FigureRecord(name, label, caption)
        if bar is not None:
            bar.set_description(f"figure {name}")
        t0 = time.perf_counter()
        if name not in FIGURES:
            rec.error = "not implemented yet in this version of elastocap"
        else:
            path = os.path.join(outdir, f"fig{name}.png")
            try:
                save_figure(name, path, quick=quick, dpi=110 if quick else 160)
                rec.file = os.path.basename(path)
            except Exception as exc:  # report and go on: one broken figure must not hide the rest
                rec.error = f"{type(exc).__name__}: {exc}"
                rec.error += "\n" + traceback.format_exc(limit=3)
        rec.seconds = time.perf_counter() - t0
        report.figures.append(rec)
        if bar is not None:
            bar.update(1)
    for claim in CLAIMS:
        c = Claim(claim.text, claim.paper, claim.compute)
        if bar is not None:
            bar.set_description("claims")
        try:
            c.value, c.ok = claim.compute()
        except Exception as exc:
            c.error = f"{type(exc).__name__}: {exc}"
        report.claims.append(c)
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    if explorer if explorer is not None else figures is None:
        from .explorer import write_explorer
        from .explorer.page import DEFAULT_CELLS, DEFAULT_OUTPUT

        try:
            write_explorer(os.path.join(outdir, DEFAULT_OUTPUT), cells=60 if quick else DEFAULT_CELLS)
            report.explorer = DEFAULT_OUTPUT
        except Exception as exc:  # the page still lists figures and claims
            report.explorer_error = f"{type(exc).__name__}: {exc}"
    write_text(report.index, render_html(report, quick=quick))
    return report


def render_html(report: Report, *, quick: bool = False) -> str:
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
        (f'<p><a href="{esc(report.explorer)}">Interactive explorer</a>: the regime map, every equilibrium '
         "at a clicked point, the force curve and dynamic runs (one offline page).</p>" if report.explorer else
         f'<p class="err">explorer not written: {esc(report.explorer_error)}</p>' if report.explorer_error else ""),
        "<h2>Quantitative claims</h2><table><tr><th>claim</th><th>paper</th><th>computed</th><th>agrees</th></tr>",
    ]
    for c in report.claims:
        if c.error:
            verdict, value = '<span class="bad">error</span>', f'<span class="err">{esc(c.error)}</span>'
        else:
            verdict = '<span class="ok">yes</span>' if c.ok else '<span class="bad">no</span>'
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
            parts.append(f"<p><small>computed in {f.seconds:.1f} s</small></p>")
        parts.append("</div></div>")
    # lets a headless browser report how many images actually decoded (tests/test_paper.py)
    parts.append("<script>window.addEventListener('load',function(){var im=document.images,n=0;"
                 "for(var i=0;i<im.length;i++){if(im[i].complete&&im[i].naturalWidth>0)n++;}"
                 "document.body.setAttribute('data-images-loaded',n+'/'+im.length);});</script>")
    parts.append("</body></html>")
    return "\n".join(parts)
