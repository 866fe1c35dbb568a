"""The interactive explorer: one self-contained HTML page over the equilibrium landscape.

:func:`write_explorer` computes the tables (:mod:`.rows` one ``Gamma`` at a time from the statics'
exact structure, :mod:`.landscape` across ``Gamma``), the regime map, the SI presets and a few
dynamic runs (:mod:`.data`) and writes the page (:mod:`.page`); :mod:`.lookup` is the page's
lookup in Python (interpolation formulas in :mod:`.interpolation`).
"""

from .landscape import build_landscape
from .lookup import equilibria_at
from .page import ExplorerReport, explorer_data, explorer_html, write_explorer

__all__ = ["write_explorer", "explorer_data", "explorer_html", "ExplorerReport", "build_landscape", "equilibria_at"]
