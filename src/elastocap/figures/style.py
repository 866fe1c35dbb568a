"""Shared line styles: the paper's thick / thin / dashed convention (`fig:EqlForce`)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg", force=False)

from matplotlib.figure import Figure  # noqa: E402

#: thick solid = stable contacting, thin solid = stable non-contacting, dashed = unstable
CONTACT = {"lw": 2.6, "ls": "-"}
NONCONTACT = {"lw": 1.1, "ls": "-"}
UNSTABLE = {"lw": 1.1, "ls": "--"}
RIGID = {"lw": 1.4, "ls": ":", "color": "k"}

PAPER_RC = {
    "font.size": 10,
    "axes.labelsize": 11,
    "legend.fontsize": 8,
    "axes.grid": False,
    "xtick.direction": "in",
    "ytick.direction": "in",
}


def new_figure(nrows=1, ncols=1, size=(4.8, 3.6), **kw):
    """A :class:`~matplotlib.figure.Figure` (no pyplot state) with the package style."""
    with matplotlib.rc_context(PAPER_RC):
        fig = Figure(figsize=size, layout="constrained")
        axes = fig.subplots(nrows, ncols, **kw)
    return fig, axes


def style_for(contact: bool, stable: bool) -> dict:
    if not stable:
        return dict(UNSTABLE)
    return dict(CONTACT if contact else NONCONTACT)


def segments(df):
    """Split a branch table into runs of constant (contact, stable), overlapping by one row."""
    if df.empty:
        return []
    key = (df["contact"].astype(int) * 2 + df["stable"].astype(int)).to_numpy()
    cuts = [0] + [i for i in range(1, len(key)) if key[i] != key[i - 1]] + [len(key)]
    out = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        seg = df.iloc[max(a - 1, 0) : b]
        out.append((bool(df["contact"].iloc[a]), bool(df["stable"].iloc[a]), seg))
    return out


def style_legend(ax, **kw):
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], color="0.2", **CONTACT, label="contact (stable)"),
        Line2D([], [], color="0.2", **NONCONTACT, label="no contact (stable)"),
        Line2D([], [], color="0.2", **UNSTABLE, label="unstable"),
    ]
    return handles
