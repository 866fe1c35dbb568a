"""The figures of the paper: one declarative entry per figure, the one table everything reads.

Each :class:`FigureEntry` says everything about one figure: its name on the command line
(``elastocap figure NAME``), its LaTeX label and caption in the paper, where its numbers come
from (``data``: ``"topic:suffix"``, the functions ``data_<suffix>`` and, where it needs costly
runs, ``units_<suffix>`` of :mod:`elastocap.paperdata.<topic>`), the function that draws it
(``draw``: ``"module:function"`` in this package), the keyword arguments of its quicker, coarser
version (``quick``; the same arguments go to the data, the units and the drawing) and the
estimated seconds to draw it once its runs are done (``draw_cost``, for the scheduler of
:mod:`elastocap.paper`).  ``elastocap figure --help``, ``elastocap paper`` and the claims tied
to a figure's runs (:mod:`elastocap.paperdata.claims`) all read :data:`FIGURES`.

Functions are named by strings and imported on demand, so that reading the table (``elastocap
--help``) imports neither matplotlib nor a solver.  A new parameter of a figure's runs (a
physics option, say) is one more keyword of its data and draw functions and, if the quick
version sets it, one more item of ``quick``: the table needs no new column.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from types import MappingProxyType

__all__ = ["FigureEntry", "FIGURES", "figure_entry", "DRAW_COST"]

#: estimated seconds to draw a figure once its runs are done (matplotlib and a 160-dpi PNG)
DRAW_COST = 0.5


@dataclass(frozen=True, eq=False)
class FigureEntry:
    """One figure of the paper (module docstring)."""

    name: str
    label: str
    caption: str
    data: str
    draw: str
    quick: MappingProxyType = field(default_factory=dict)
    draw_cost: float = DRAW_COST

    def __post_init__(self):
        object.__setattr__(self, "quick", MappingProxyType(dict(self.quick)))

    def parameters(self, quick: bool = False) -> dict:
        """Keyword arguments of the figure's data, units and drawing in this mode."""
        return dict(self.quick) if quick else {}

    def _paperdata(self, kind: str):
        topic, suffix = self.data.split(":")
        module = importlib.import_module(f"elastocap.paperdata.{topic}")
        return getattr(module, f"{kind}_{suffix}", None)

    def data_function(self):
        """``data_<suffix>(**params)``: everything the figure draws (a small frozen dataclass)."""
        return self._paperdata("data")

    def units(self, quick: bool = False) -> list:
        """The :class:`~elastocap._cache.Spec` of every costly run the figure needs in this mode."""
        units = self._paperdata("units")
        return [] if units is None else list(units(**self.parameters(quick)).values())

    def draw_function(self):
        """The function that draws the figure from its data (keyword arguments as the data's)."""
        module, func = self.draw.split(":")
        return getattr(importlib.import_module(f"elastocap.figures.{module}"), func)

    def build(self, quick: bool = False):
        """The :class:`matplotlib.figure.Figure` in this mode (its runs through the active memo)."""
        return self.draw_function()(**self.parameters(quick))


_ENTRIES = (
    FigureEntry(
        "2a",
        "fig:EqlForce",
        "The dimensionless adhesive force F(Γ, H∞) at fixed deformability Γ = 1, 10, 10², 10³, 10⁴ and varying "
        "edge height H∞, compared to a perfectly rigid membrane Γ = 0 (dotted). Thick: contact; thin: no contact; "
        "dashed: unstable; solid circles: flooding R_M = 1.",
        "statics:2a",
        "statics_figs:figure_2a",
        draw_cost=0.8,
    ),
    FigureEntry(
        "2b",
        "fig:EqlForce",
        "The adhesive force at fixed edge height H∞ = 2, 5, 10, 20 and varying deformability Γ.",
        "statics:2b",
        "statics_figs:figure_2b",
        draw_cost=0.7,
    ),
    FigureEntry(
        "3a",
        "fig:Bifurcation",
        "The equilibrium meniscus radius R_M (blue) and contact point C (red) against H∞ at Γ = 100: stable "
        "non-contacting (thin), unstable (dashed) and stable contacting (thick) solutions. Inset: membrane "
        "profiles of the two stable solutions at H∞ = 8.",
        "statics:3a",
        "statics_figs:figure_3a",
        draw_cost=0.4,
    ),
    FigureEntry(
        "3b",
        "fig:Bifurcation",
        "The meniscus height H_M against H∞ at Γ = 100; dotted: H_M = H∞.",
        "statics:3b",
        "statics_figs:figure_3b",
        draw_cost=0.3,
    ),
    FigureEntry(
        "4",
        "fig:Multiple Solns",
        "The number and type of equilibria over (Γ, H∞).",
        "statics:4",
        "statics_figs:figure_4",
        draw_cost=0.7,
    ),
    FigureEntry(
        "6",
        "fig:Experiment",
        "Theory for the three experiments in dimensional form: force and meniscus radius against the gap h∞ "
        "(T = 4.9, 5.1, 5.2 N/m; V = 7.8, 8.2, 9.9 µL; Γ = 1100, 970, 650).",
        "lab:6",
        "lab_figs:figure_6",
        {"n": 150},
        draw_cost=0.7,
    ),
    FigureEntry(
        "6d",
        "fig:Experiment",
        "Beyond the paper: the loading protocol of the experiments (lower 5 µm every 100 s until the force rises "
        "sharply, hold 10 min, retract at 5 µm/s until the bridge ruptures) run at the three experiments' own "
        "parameters with the default 35 nm film, over the static curves of figure 6: force and meniscus radius "
        "against the gap (the snap to contact, the hold below the static force and the hysteretic retraction), "
        "and force against time; dashed, the same protocol for the PVS sheet with its own bending stiffness "
        "(β = 2.0e-5 in experiment 1; quick mode: experiment 1 only).",
        "lab:6d",
        "lab_figs:figure_6d",
        {"n": 150, "sheet_runs": ("experiment-1",)},
        draw_cost=1.2,
    ),
    FigureEntry(
        "7",
        "fig:TensionChange",
        "Increasing the tension from 2.5 to 7.1 N/m at h∞ = 1.1 mm (V = 7.8 µL) switches strong adhesion off: the "
        "membrane and (dashed) the PVS sheet with its own bending stiffness.",
        "lab:7",
        "lab_figs:figure_7",
        {"films": (1e-2,), "cells": 120, "samples": 20, "n_static": 40},
    ),
    FigureEntry(
        "9a",
        "fig:DynamicForce",
        "Approach of F(t) to F∞ without contact: exponential, with the linear-stability decay rate dashed (H∞ = 5).",
        "dynamics:9a",
        "dynamics_figs:figure_9a",
        {"cells": 60},
    ),
    FigureEntry(
        "9b",
        "fig:DynamicForce",
        "Approach of F(t) to F∞ in contact: a power law (H∞ = 5).",
        "dynamics:9b",
        "dynamics_figs:figure_9b",
        {"t_end": 1e3, "cells": 80},
    ),
    FigureEntry(
        "9d",
        "fig:WaitExpt",
        "Predicted hold time t_hold against waiting time t_wait for the 2.7 g load test, for the paper's membrane "
        "and for the PVS sheet with its own bending stiffness (β = 4.9e-5), the force during the wait, and the map "
        "of the test over solid-solid adhesion W, film thickness and viscosity at the sheet's β.",
        "lab:9d",
        "lab_figs:figure_9d",
        {
            "t_waits": (1.0, 15.0, 100.0),
            "approach_waits": (15.0,),
            "cells": 80,
            "map_adhesions": (0.0, 2.0),
            "map_films": (5.0, 200.0),
            "map_waits": (4.0, 10.0),
            "map_viscosities": (0.03,),
        },
        draw_cost=1.0,
    ),
    FigureEntry(
        "10",
        "fig:DimpleFormation",
        "Snapshots of the membrane and drop during the approach to contact (Γ = 100, H∞ = 5): fluid trapped in a "
        "dimple drains slowly.",
        "dynamics:10",
        "dynamics_figs:figure_10",
        {"cells": 80},
    ),
    FigureEntry(
        "11",
        "fig:ForceDynamics",
        "F∞ − F(t) from the numerics against the asymptotic dimple theory; inset: the error of the two-term "
        "expansion against t^(−1/2) (Γ = 10, H∞ = 2.5).",
        "asymptotics:11",
        "asymptotics_figs:figure_11",
        {"t_end": 1e4, "cells": 120},
    ),
    FigureEntry(
        "12",
        "fig:WorkofAdhesion",
        "Work of separation: (a) yanking at fixed Γ, (b) peeling (decreasing Γ) then yanking.",
        "detachment:12",
        "detachment_figs:figure_12",
        draw_cost=0.7,
    ),
    FigureEntry(
        "13",
        "fig:DetachPaths",
        "Detachment paths in (Γ, H∞) from a contacting state: yanking (dashed), peel-then-yank (solid) and the "
        "optimum (dotted).",
        "detachment:13",
        "detachment_figs:figure_13",
        {"n": 80},
        draw_cost=0.7,
    ),
    FigureEntry(
        "14a",
        "fig:DynamicEnergy",
        "Force against H∞ when pulling at constant rates, with the quasi-static curve.",
        "detachment:14a",
        "detachment_figs:figure_14a",
        {"rates": (1.0, 3.0), "cells": 100},
    ),
    FigureEntry(
        "14b",
        "fig:DynamicEnergy",
        "Work of separation against the pulling rate (Γ = 100, H∞ = 5), with the quasi-static yank and the "
        "optimal quasi-static strategy.",
        "detachment:14b",
        "detachment_figs:figure_14b",
        {"rates": (0.3, 1.0, 3.0), "cells": 100},
    ),
    FigureEntry(
        "jones-wilson",
        "Ap:SimSoln",
        "The Jones-Wilson neck similarity solution g(z): g³g‴ = 1, g′ → −1 (z → −∞), g″ → k (z → ∞).",
        "asymptotics:jones_wilson",
        "asymptotics_figs:figure_jones_wilson",
        draw_cost=0.7,
    ),
)

#: every figure of the paper by name, in the paper's order
FIGURES: dict[str, FigureEntry] = {e.name: e for e in _ENTRIES}


def figure_entry(name: str) -> FigureEntry:
    """The entry of figure ``name``; ``ValueError`` naming the allowed names if there is none."""
    if name not in FIGURES:
        raise ValueError(f"unknown figure {name!r}; allowed: {', '.join(FIGURES)}.")
    return FIGURES[name]
