"""The interactive explorer: one self-contained HTML page over the equilibrium landscape.

:func:`write_explorer` computes the tables (:mod:`.landscape`), the regime map, the SI presets
and a few dynamic runs (:mod:`.data`) and writes the page (:mod:`.page`); :mod:`.lookup` is the
page's lookup in Python, :mod:`.headless` drives headless Chromium for its tests and screenshot.
"""

from .landscape import build_landscape, supports_adhesion
from .lookup import equilibria_at
from .page import ExplorerReport, explorer_data, explorer_html, write_explorer

__all__ = ["write_explorer", "explorer_data", "explorer_html", "ExplorerReport", "build_landscape",
           "equilibria_at", "supports_adhesion"]
