"""One function per paper figure, each returning a :class:`matplotlib.figure.Figure`.

``FIGURES`` maps the command-line name (``elastocap figure NAME``) to
``"module:function"`` inside this package; modules are imported on demand so
that asking for one figure does not import every solver.  Figures only plot: their
data come from :mod:`elastocap.paperdata`, whose expensive runs go through the memo of
:mod:`elastocap._cache` (shared between figures, computed in parallel by
``elastocap paper``).
"""

from __future__ import annotations

import importlib

FIGURES: dict[str, str] = {
    "2a": "statics_figs:figure_2a",
    "2b": "statics_figs:figure_2b",
    "3a": "statics_figs:figure_3a",
    "3b": "statics_figs:figure_3b",
    "4": "statics_figs:figure_4",
    "jones-wilson": "asymptotics_figs:figure_jones_wilson",
    "11": "asymptotics_figs:figure_11",
    "6": "lab_figs:figure_6",
    "7": "lab_figs:figure_7",
    "9d": "lab_figs:figure_9d",
    "12": "detachment_figs:figure_12",
    "13": "detachment_figs:figure_13",
    "14a": "detachment_figs:figure_14a",
    "14b": "detachment_figs:figure_14b",
    "9a": "dynamics_figs:figure_9a",
    "9b": "dynamics_figs:figure_9b",
    "10": "dynamics_figs:figure_10",
}

#: keyword arguments a figure accepts for a quicker, coarser rendering (14a/14b on 100 cells: measured
#: cheaper than sharing the claim's full-mesh rate 1, 5.8 s against 8.6 s for the quick job's yanks)
QUICK_OPTIONS: dict[str, dict] = {
    "6": {"n": 150}, "13": {"n": 80}, "11": {"t_end": 1e4, "cells": 120}, "9a": {"cells": 60},
    "9b": {"t_end": 1e3, "cells": 80}, "10": {"cells": 80},
    "14a": {"rates": (1.0, 3.0), "cells": 100}, "14b": {"rates": (0.3, 1.0, 3.0), "cells": 100},
    "7": {"films": (1e-2,), "cells": 120, "samples": 20, "n_static": 40},
    "9d": {"t_waits": (0.2, 0.8, 3.0, 15.0), "preset_waits": (0.1,), "cells": 80},
}


def make_figure(name: str, *, quick: bool = False):
    """Build figure ``name`` (see :data:`FIGURES`) and return it."""
    if name not in FIGURES:
        allowed = ", ".join(FIGURES)
        raise ValueError(f"unknown figure {name!r}; allowed: {allowed}.")
    module, func = FIGURES[name].split(":")
    fn = getattr(importlib.import_module(f"{__name__}.{module}"), func)
    kwargs = QUICK_OPTIONS.get(name, {}) if quick else {}
    return fn(**kwargs)


def save_figure(name: str, path: str, *, quick: bool = False, dpi: int = 200) -> str:
    """Build figure ``name`` and write it to ``path`` (format from the extension).

    The file is written to ``path + ".part"``, fsynced and renamed, so ``path`` is either
    the complete figure or absent.
    """
    import os

    fig = make_figure(name, quick=quick)
    fmt = os.path.splitext(path)[1].lstrip(".").lower() or "png"
    tmp = path + ".part"
    try:
        with open(tmp, "wb") as fh:
            fig.savefig(fh, format=fmt, dpi=dpi, bbox_inches="tight")
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path
