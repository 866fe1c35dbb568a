"""One function per paper figure, each returning a :class:`matplotlib.figure.Figure`.

:data:`FIGURES` (:mod:`.registry`) is the one table of the paper's figures: name, label,
caption, data and draw functions, quick options, drawing cost.  :func:`make_figure` and
:func:`save_figure` (:mod:`.render`) build one and write it to a file.  The modules that draw
(``statics_figs``, ``lab_figs``, ...) are imported on demand, so that asking for one figure does
not import every solver; they never solve equations themselves: their numbers come from
:mod:`elastocap.paperdata`.
"""

from .registry import DRAW_COST, FIGURES, FigureEntry, figure_entry
from .render import FORMATS, MAX_DPI, MIN_DPI, NO_DATES, make_figure, save_figure

__all__ = [
    "FIGURES",
    "FigureEntry",
    "figure_entry",
    "DRAW_COST",
    "make_figure",
    "save_figure",
    "FORMATS",
    "MIN_DPI",
    "MAX_DPI",
    "NO_DATES",
]
