"""The report of a fit (:class:`elastocap.lab.FitResult`): a table, a JSON dict, figures, files.

:func:`text` is what ``elastocap fit`` prints, :func:`as_dict` its ``--json`` (SI units, keys
named with their unit), :func:`figure_fit` the data with the fitted model and the residuals,
:func:`figure_pairs` the posterior's pairs (a corner plot) and :func:`write_report` a directory
of all of them: ``fit.json``, ``fit.csv`` (the record, the model and the residual at every
time), ``fit.png`` and, with a posterior, ``posterior.csv`` and ``corner.png``; every file is
written to a temporary name and renamed (:mod:`elastocap.safe_write`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .parameters import DISPLAY_UNITS, FIELDS
from .units import si_unit, ureg

__all__ = ["text", "as_dict", "figure_fit", "figure_pairs", "write_report", "DISPLAY_UNITS", "REPORT_FILES"]

#: files :func:`write_report` writes (the posterior's only with one)
REPORT_FILES = ("fit.json", "fit.csv", "fit.png", "posterior.csv", "corner.png")


def _unit(name: str) -> str:
    return DISPLAY_UNITS.get(name, si_unit(FIELDS[name][0]))


def _shown(name: str, value: float) -> float:
    """``value`` [SI] in the display unit of field ``name``."""
    if not math.isfinite(value):
        return value
    return float(ureg.Quantity(value, si_unit(FIELDS[name][0])).to(_unit(name)).magnitude)


def text(res) -> str:
    """The fit as a table for the terminal: estimates, intervals, correlations, residual, flags."""
    lines = [f"{'field':<18} {'start':>11} {'estimate':>11} {'std error':>11}  {'95 % interval':<25} unit"]
    lines.append("-" * len(lines[0]))
    for n in res.names:
        lo, hi = res.interval[n]
        lines.append(
            f"{n:<18} {_shown(n, res.start[n]):>11.5g} {_shown(n, res.estimate[n]):>11.5g} "
            f"{_shown(n, res.std_error[n]):>11.3g}  [{_shown(n, lo):.5g}, {_shown(n, hi):.5g}]".ljust(82)
            + f" {_unit(n)}"
        )
    if len(res.names) > 1:
        lines.append("\ncorrelation")
        lines.append(" " * 18 + "".join(f"{n[:10]:>11}" for n in res.names))
        for i, n in enumerate(res.names):
            lines.append(f"{n:<18}" + "".join(f"{_rho(res.correlation[i, j]):>11}" for j in range(len(res.names))))
    rms = float(np.sqrt(np.mean(res.residual**2)))
    given = "the record's sigma" if res.sigma_given else "estimated from the residual"
    lines.append(
        f"\nresidual: rms {rms * 1e3:.4g} mN over {len(res.record)} samples; noise {res.noise * 1e3:.4g} mN "
        f"({given}); chi2 = {res.chi2:.4g} for {res.dof} degrees of freedom"
    )
    lines.append(
        f"cost: {res.evaluations} forward-model runs ({res.failed_evaluations} failed), "
        f"{res.seconds_per_evaluation:.3g} s of CPU each, {res.seconds:.3g} s of CPU in this process"
    )
    if "resolution" in res.checks:
        c = res.checks["resolution"]
        lines.append(
            f"forward-model check: on {c['cells']} cells the force changes by up to "
            f"{c['max_change_N'] * 1e3:.3g} mN ({c['over_noise']:.2g} x the noise)"
        )
    for f in res.flags:
        lines.append(f"flag: {f}")
    if res.flags and "combinations" in res.checks:
        from .fitting import combination_text

        lines.append("combinations the record determines (best first; relative standard error):")
        for c in res.checks["combinations"]:
            rel = c["relative_std_error"]
            lines.append(f"  {combination_text(c)}: " + ("not constrained" if rel is None else f"{100 * rel:.3g} %"))
    for w in res.warnings:
        lines.append(f"warning: {w}")
    if res.posterior is not None:
        lines.append("\n" + res.posterior.text(_shown, _unit))
    lines.append(f"\nstatus: {'converged' if res.converged else 'not converged'} ({res.message})")
    return "\n".join(lines)


def _rho(x) -> str:
    return "-" if not np.isfinite(x) else f"{x:+.3f}"


def _finite(x):
    return float(x) if x is not None and math.isfinite(x) else None


def as_dict(res) -> dict:
    """The fit as a JSON-ready dict (SI; infinite standard errors are ``null``)."""
    fields = {}
    for n in res.names:
        lo, hi = res.interval[n]
        fields[n] = {
            "unit": si_unit(FIELDS[n][0]),
            "start": res.start[n],
            "estimate": res.estimate[n],
            "std_error": _finite(res.std_error[n]),
            "interval_95": [_finite(lo), _finite(hi)],
            "identifiable": res.identifiable[n],
        }
    corr = [[_finite(x) for x in row] for row in np.asarray(res.correlation)]
    out = {
        "converged": res.converged,
        "message": res.message,
        "fields": fields,
        "correlation": corr,
        "residual": {
            "rms_N": float(np.sqrt(np.mean(res.residual**2))),
            "noise_N": res.noise,
            "sigma_given": res.sigma_given,
            "chi2": res.chi2,
            "dof": res.dof,
            "samples": len(res.record),
        },
        "flags": list(res.flags),
        "warnings": list(res.warnings),
        "checks": _checks(res.checks),
        "cost": {
            "evaluations": res.evaluations,
            "failed_evaluations": res.failed_evaluations,
            "cpu_s_per_evaluation": res.seconds_per_evaluation,
            "cpu_s": res.seconds,
        },
        "record": res.record.source,
        "protocol": [s.text for s in res.model.protocol.steps] if res.model else [],
        "options": dict(res.model.options) if res.model else {},
        "system": res.system.summary() if res.system is not None else None,
        "posterior": res.posterior.as_dict() if res.posterior is not None else None,
    }
    return out


def _checks(checks: dict) -> dict:
    out = {}
    for k, v in checks.items():
        if k == "combinations":
            out[k] = [{"exponents": c["exponents"], "relative_std_error": _finite(c["relative_std_error"])} for c in v]
            continue
        out[k] = (
            {a: (_finite(b) if isinstance(b, float) else b) for a, b in v.items()}
            if isinstance(v, dict)
            else _finite(v)
        )
    return out


def figure_fit(res):
    """Data and fitted model against time, the residuals, and (if the gap moves) force against gap."""
    from ..figures.style import new_figure

    rec = res.record
    moving = np.ptp(rec.gap) > 1e-3 * rec.gap.max()
    fig, axes = new_figure(3 if moving else 2, 1, size=(6.4, 7.6 if moving else 5.6))
    ax = axes[0]
    if rec.sigma is not None:
        ax.errorbar(
            rec.time,
            rec.force * 1e3,
            yerr=rec.sigma * 1e3,
            fmt=".",
            ms=3,
            color="0.45",
            elinewidth=0.6,
            label="measured (with sigma)",
        )
    else:
        ax.plot(rec.time, rec.force * 1e3, ".", ms=3, color="0.45", label="measured")
    ax.plot(rec.time, res.model_force * 1e3, "-", color="C3", lw=1.4, label="fitted model")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("force [mN]")
    ax.set_title(", ".join(f"{n} = {_shown(n, res.estimate[n]):.4g} {_unit(n)}" for n in res.names), fontsize=9)
    ax.legend(loc="best")
    ax = axes[1]
    ax.axhline(0.0, color="k", lw=0.8)
    ax.fill_between(rec.time, -2e3 * res.noise, 2e3 * res.noise, color="C0", alpha=0.15, label="+- 2 x noise")
    ax.plot(rec.time, res.residual * 1e3, ".", ms=3, color="C0", label="measured - model")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("residual [mN]")
    ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=2, frameon=False)
    if moving:
        ax = axes[2]
        ax.plot(rec.gap * 1e3, rec.force * 1e3, ".", ms=3, color="0.45", label="measured")
        ax.plot(res.model_gap * 1e3, res.model_force * 1e3, "-", color="C3", lw=1.4, label="fitted model")
        ax.set_xlabel("gap [mm]")
        ax.set_ylabel("force [mN]")
        ax.legend(loc="best")
    return fig


def figure_pairs(res):
    """The posterior's pairs plot (a corner plot): histograms and joint scatter, in display units."""
    from ..figures.style import new_figure

    post = res.posterior
    names = res.names
    p = len(names)
    samples = np.column_stack([[_shown(n, v) for v in post.samples[:, i]] for i, n in enumerate(names)])
    fig, axes = new_figure(p, p, size=(2.2 * p + 1.0, 2.2 * p + 0.6), squeeze=False)
    for i in range(p):
        for j in range(p):
            ax = axes[i, j]
            if j > i:
                ax.set_visible(False)
                continue
            if i == j:
                ax.hist(samples[:, i], bins=40, color="C0", alpha=0.7, label="posterior")
                ax.axvline(_shown(names[i], res.estimate[names[i]]), color="C3", lw=1.2, label="least squares")
                ax.set_yticks([])
                if i == 0:
                    ax.legend(fontsize=7, loc="upper right")
            else:
                ax.plot(samples[:, j], samples[:, i], ".", ms=1.5, alpha=0.3, color="C0")
                ax.plot(
                    _shown(names[j], res.estimate[names[j]]),
                    _shown(names[i], res.estimate[names[i]]),
                    "+",
                    color="C3",
                    ms=10,
                    mew=1.5,
                )
            if i == p - 1:
                ax.set_xlabel(f"{names[j]} [{_unit(names[j])}]")
            if j == 0 and i > 0:
                ax.set_ylabel(f"{names[i]} [{_unit(names[i])}]")
    return fig


def _csv(res) -> str:
    rec = res.record
    head = "time [s], gap [mm], force [mN], model_force [mN], model_gap [mm], residual [mN]"
    cols = [rec.time, rec.gap * 1e3, rec.force * 1e3, res.model_force * 1e3, res.model_gap * 1e3, res.residual * 1e3]
    return head + "\n" + "\n".join(", ".join(f"{v:.10g}" for v in row) for row in zip(*cols)) + "\n"


def write_report(res, directory) -> list[str]:
    """Write the report files (module docstring) into ``directory`` (created if needed); their paths."""
    import json

    from ..cli._common import strict_json
    from ..safe_write import atomic_path, check_output_dir, write_text

    d = check_output_dir(directory, what="the report directory")
    d.mkdir(exist_ok=True)
    written = []

    def put(name, content):
        write_text(d / name, content)
        written.append(str(Path(d) / name))

    put("fit.json", json.dumps(strict_json(as_dict(res)), indent=1, allow_nan=False) + "\n")
    put("fit.csv", _csv(res))
    figs = [("fit.png", figure_fit(res))]
    if res.posterior is not None:
        put("posterior.csv", res.posterior.csv(_shown, _unit))
        figs.append(("corner.png", figure_pairs(res)))
    for name, fig in figs:
        with atomic_path(d / name) as tmp:
            fig.savefig(tmp, format="png", dpi=150)
        written.append(str(Path(d) / name))
    return written
