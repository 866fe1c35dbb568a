"""Static equilibria of the elasto-capillary adhesive (section 'Equilibrium Solutions').

Public API: :func:`equilibria`, :class:`Equilibrium`, :func:`flooded`,
:func:`flood_reason`, :func:`flooding_height`, :func:`rigid_force`,
:func:`fold_points`, branch tables (:func:`branch_table`,
:func:`branch_table_gamma`), the regime map (:func:`regime_map`) and its
boundary curves (:func:`fold_curves`, :func:`onset_curve`, :func:`flood_curve`).

Names are imported on first use, so that ``equilibria`` does not load pandas and
xarray (needed by the tables and the regime map only).
"""

from .._lazy import lazy_exports

_LAZY = {
    "Equilibrium": "solve",
    "Fold": "solve",
    "equilibria": "solve",
    "flood_reason": "solve",
    "flooded": "solve",
    "flooding_height": "solve",
    "fold_of": "solve",
    "fold_points": "solve",
    "rigid_force": "solve",
    "branch_table": "continuation",
    "branch_table_gamma": "continuation",
    "fold_curves": "regime",
    "flood_curve": "regime",
    "onset_curve": "regime",
    "regime_map": "regime",
    "classify": "regime",
}

__all__ = list(_LAZY)

__getattr__, __dir__ = lazy_exports(__name__, globals(), _LAZY)
