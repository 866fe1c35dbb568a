"""Static equilibria of the elasto-capillary adhesive (section 'Equilibrium Solutions').

Public API: :func:`equilibria`, :class:`Equilibrium`, :func:`flooded`,
:func:`flood_reason`, :func:`flooding_height`, :func:`rigid_force`,
:func:`fold_points`, branch tables (:func:`branch_table`,
:func:`branch_table_gamma`), the regime map (:func:`regime_map`) and its
boundary curves (:func:`fold_curves`, :func:`onset_curve`, :func:`flood_curve`).
"""

from .solve import (
    Equilibrium,
    Fold,
    equilibria,
    flood_reason,
    flooded,
    flooding_height,
    fold_of,
    fold_points,
    rigid_force,
)
from .continuation import branch_table, branch_table_gamma
from .regime import fold_curves, flood_curve, onset_curve, regime_map, classify

__all__ = [
    "Equilibrium",
    "Fold",
    "equilibria",
    "flood_reason",
    "flooded",
    "flooding_height",
    "fold_of",
    "fold_points",
    "rigid_force",
    "branch_table",
    "branch_table_gamma",
    "fold_curves",
    "flood_curve",
    "onset_curve",
    "regime_map",
    "classify",
]
