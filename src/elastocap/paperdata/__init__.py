"""The numbers behind each figure of the paper, computed by the library for :mod:`elastocap.figures`.

For figure ``NAME`` (see :data:`FIGURE_DATA`) the module ``elastocap.paperdata.<topic>``
has ``data_NAME(**params)``, returning a small frozen dataclass with every array the
figure draws, and, where the figure needs expensive runs, ``units_NAME(**params)``: the
:class:`~elastocap._cache.Spec` of each run.  ``data_NAME`` obtains those runs through the
active memo (:mod:`elastocap._cache`), so runs shared between figures (and the claims of
:mod:`.claims`) are computed once, and ``elastocap paper`` can compute the units of all
figures in parallel before any figure is drawn.  The figure functions only plot.
"""

from __future__ import annotations

import importlib

__all__ = ["FIGURE_DATA", "figure_data", "figure_units"]

#: figure name -> (module of this package, suffix of its ``data_`` / ``units_`` functions)
FIGURE_DATA: dict[str, tuple[str, str]] = {
    "2a": ("statics", "2a"), "2b": ("statics", "2b"), "3a": ("statics", "3a"), "3b": ("statics", "3b"),
    "4": ("statics", "4"),
    "6": ("lab", "6"), "6d": ("lab", "6d"), "7": ("lab", "7"), "9d": ("lab", "9d"),
    "9a": ("dynamics", "9a"), "9b": ("dynamics", "9b"), "10": ("dynamics", "10"),
    "11": ("asymptotics", "11"), "jones-wilson": ("asymptotics", "jones_wilson"),
    "12": ("detachment", "12"), "13": ("detachment", "13"), "14a": ("detachment", "14a"),
    "14b": ("detachment", "14b"),
}


def _function(name: str, kind: str):
    if name not in FIGURE_DATA:
        raise ValueError(f"unknown figure {name!r}; allowed: {', '.join(FIGURE_DATA)}.")
    module, suffix = FIGURE_DATA[name]
    return getattr(importlib.import_module(f"{__name__}.{module}"), f"{kind}_{suffix}", None)


def figure_data(name: str, **params):
    """``data_NAME(**params)``: everything figure ``name`` draws."""
    return _function(name, "data")(**params)


def figure_units(name: str, **params) -> list:
    """The expensive computations (specs) figure ``name`` needs with ``params`` (may be empty)."""
    units = _function(name, "units")
    return [] if units is None else list(units(**params).values())
