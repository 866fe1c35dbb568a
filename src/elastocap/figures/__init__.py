"""One function per paper figure, each returning a :class:`matplotlib.figure.Figure`.

``FIGURES`` maps the command-line name (``elastocap figure NAME``) to
``"module:function"`` inside this package; modules are imported on demand so
that asking for one figure does not import every solver.  Figures never solve
equations themselves: they call the library.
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
    "6d": "lab_figs:figure_6d",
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

#: keyword arguments a figure accepts for a quicker, coarser rendering
QUICK_OPTIONS: dict[str, dict] = {"6": {"n": 150}, "6d": {"n": 150}, "13": {"n": 80}, "11": {"t_end": 1e4, "cells": 120}, "9a": {"cells": 60}, "9b": {"t_end": 1e3, "cells": 80}, "10": {"cells": 80},
                                 "14a": {"rates": (1.0, 3.0), "cells": 100}, "14b": {"rates": (0.3, 1.0, 3.0), "cells": 100},
                                 "7": {"films": (1e-2,), "cells": 120, "samples": 20, "n_static": 40},
                                 "9d": {"t_waits": (1.0, 15.0, 100.0), "approach_waits": (15.0,), "cells": 80}}


def make_figure(name: str, *, quick: bool = False):
    """Build figure ``name`` (see :data:`FIGURES`) and return it."""
    if name not in FIGURES:
        allowed = ", ".join(FIGURES)
        raise ValueError(f"unknown figure {name!r}; allowed: {allowed}.")
    module, func = FIGURES[name].split(":")
    fn = getattr(importlib.import_module(f"{__name__}.{module}"), func)
    kwargs = QUICK_OPTIONS.get(name, {}) if quick else {}
    return fn(**kwargs)


#: file formats :func:`save_figure` writes (from the extension)
FORMATS = ("png", "pdf", "svg")
#: resolutions :func:`save_figure` accepts (1200 dpi, line-art print quality, makes the widest
#: figure, 10 x 4 inches, a 58-Mpixel PNG of about 230 MB in memory)
MIN_DPI, MAX_DPI = 10, 1200
#: metadata that would make two renderings of the same figure differ (dates)
NO_DATES = {"svg": {"Date": None}, "pdf": {"CreationDate": None, "ModDate": None}, "png": {}}


def save_figure(name: str, path: str, *, quick: bool = False, dpi: int = 200) -> str:
    """Build figure ``name`` and write it to ``path`` (format from the extension), atomically.

    The output is deterministic: no date in SVG or PDF metadata and fixed SVG element ids,
    so the same figure gives the same bytes.  The file is written under a temporary name
    and renamed when complete (:func:`elastocap.safe_write.atomic_path`).

    Raises
    ------
    ValueError
        Unknown ``name``, an extension other than .png/.pdf/.svg, ``dpi`` outside
        ``MIN_DPI..MAX_DPI``, or a path that cannot be written -- before the figure is built.
    """
    import os

    import matplotlib

    from ..safe_write import atomic_path, check_output_file

    fmt = os.path.splitext(str(path))[1].lower().lstrip(".")
    if fmt not in FORMATS:
        raise ValueError(f"`path` must end in {', '.join('.' + f for f in FORMATS)}, got {str(path)!r}.")
    if isinstance(dpi, bool) or not isinstance(dpi, int) or not MIN_DPI <= dpi <= MAX_DPI:
        raise ValueError(f"`dpi` must be an integer from {MIN_DPI} to {MAX_DPI}, got {dpi!r}.")
    if name not in FIGURES:
        raise ValueError(f"unknown figure {name!r}; allowed: {', '.join(FIGURES)}.")
    check_output_file(path, what="`path`")
    fig = make_figure(name, quick=quick)
    with matplotlib.rc_context({"svg.hashsalt": f"elastocap-{name}"}), atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=dpi, bbox_inches="tight", metadata=NO_DATES[fmt])
    return path
