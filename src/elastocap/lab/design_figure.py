"""The figure of a design (:func:`elastocap.lab.designer.design`): the capacity scan and the trade-off.

(a) The static force of the weakest stable state of every scanned setting against the gap, the
settings that hold the load with the margin in colour (by drop volume), the load and the margin
as lines, the examined candidates circled.  (b) The examined candidates: wait against release
work, coloured by their static force, the Pareto set starred, the limits ``max_wait`` and
``max_release_work`` as lines; candidates that did not reach the load within ``max_wait`` sit at
the top edge, marked "not within the wait".
"""

from __future__ import annotations

import numpy as np

__all__ = ["design_figure", "save_design_figure"]


def design_figure(answer):
    """The :class:`matplotlib.figure.Figure` of ``answer`` (a :class:`~elastocap.lab.designer.Design`)."""
    from elastocap.figures.style import new_figure

    fig, (ax, bx) = new_figure(1, 2, size=(10.0, 4.0))
    scan = answer.scan
    f = scan["force"]
    ok = np.isfinite(f)
    held = ok & (f >= answer.margin * answer.load)
    ax.plot(scan["gap"][ok & ~held] * 1e3, f[ok & ~held] * 1e3, ".", color="0.75", ms=2, label="does not hold")
    sc = ax.scatter(
        scan["gap"][held] * 1e3,
        f[held] * 1e3,
        c=scan["volume"][held] * 1e9,
        s=4,
        cmap="viridis",
        label="holds with the margin",
    )
    fig.colorbar(sc, ax=ax, label=r"drop volume ($\mu$L)")
    for s in answer.settings:
        ax.plot(s.gap * 1e3, s.force * 1e3, "o", mfc="none", mec="k", ms=6)
    ax.axhline(answer.load * 1e3, color="#d62728", lw=1, label="load")
    ax.axhline(answer.margin * answer.load * 1e3, color="#d62728", lw=1, ls="--", label=f"{answer.margin:g} x load")
    ax.set_yscale("log")
    ax.set_xlabel(r"clamp height $h_\infty$ (mm)")
    ax.set_ylabel("static force, weakest stable state (mN)")
    ax.set_title("(a) capacity scan (statics)", fontsize=10)
    ax.legend(loc="lower left", fontsize=7, frameon=False)
    _tradeoff(bx, answer)
    return fig


def _tradeoff(bx, answer) -> None:
    rows = [s for s in answer.settings if s.release_work is not None]
    if not rows:
        bx.text(0.5, 0.5, "no examined setting", ha="center", transform=bx.transAxes)
        return
    top = 1.3 * answer.max_wait
    waits = np.array([s.wait if s.wait is not None else top for s in rows])
    work = np.array([s.release_work for s in rows]) * 1e6
    force = np.array([s.force for s in rows]) * 1e3
    sc = bx.scatter(work, waits, c=force, cmap="plasma", s=30, zorder=3)
    bx.figure.colorbar(sc, ax=bx, label="static force (mN)")
    par = [i for i, s in enumerate(rows) if s.pareto]
    if par:
        bx.plot(work[par], waits[par], "*", ms=14, mfc="none", mec="k", label="Pareto set", zorder=4)
    bx.axhline(answer.max_wait, color="#d62728", lw=1, ls="--", label="max wait")
    bx.axhline(top, color="0.6", lw=0.8, ls=":")
    bx.text(work.min(), top, " not within the wait", fontsize=7, va="bottom")
    if answer.max_release_work is not None:
        bx.axvline(answer.max_release_work * 1e6, color="#d62728", lw=1, ls="-.", label="max release work")
    bx.set_yscale("log")
    bx.set_xlabel(r"release work, optimal strategy ($\mu$J)")
    bx.set_ylabel("wait until the load is held (s, dynamics)")
    bx.set_title(f"(b) trade-off of the examined settings ({answer.status})", fontsize=10)
    bx.legend(loc="lower right", fontsize=7, frameon=False)


def save_design_figure(answer, path, dpi: int = 160) -> str:
    """Write :func:`design_figure` to ``path`` (.png, .pdf or .svg) under a temporary name, renamed
    when complete (:func:`elastocap.safe_write.atomic_path`)."""
    import os

    from elastocap.safe_write import atomic_path

    fmt = os.path.splitext(str(path))[1].lower().lstrip(".")
    if fmt not in ("png", "pdf", "svg"):
        raise ValueError(f"`path` must end in .png, .pdf or .svg, got {str(path)!r}.")
    fig = design_figure(answer)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=dpi, bbox_inches="tight")
    return str(path)
