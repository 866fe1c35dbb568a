"""Static equilibria of the elasto-capillary adhesive (section 'Equilibrium Solutions').

Public API: :func:`equilibria` (optionally with the solid-solid adhesion ``W``),
:class:`Equilibrium`, :func:`flooded`, :func:`flood_reason`, :func:`rigid_force`,
:func:`fold_points`, :func:`fold_of`, branch tables (:func:`branch_table`,
:func:`branch_table_gamma`), the regime map (:func:`regime_map`) and its boundary
curves (:func:`fold_curves`, :func:`onset_curve`, :func:`flood_curve`); the
thresholds (:func:`contact_onset_height`, :func:`flooding_height`,
:func:`contact_loss_gamma`, :func:`adhesive_capacity`); trapped-pocket equilibria
(:func:`trapped_pocket_equilibria`).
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
from .thresholds import (
    AdhesiveCapacity,
    ContactLoss,
    adhesive_capacity,
    contact_loss_gamma,
    contact_onset_height,
    flooding_gamma,
)
from .pocket import TrappedPocket, trapped_pocket_equilibria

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
    "contact_onset_height",
    "contact_loss_gamma",
    "ContactLoss",
    "adhesive_capacity",
    "AdhesiveCapacity",
    "flooding_gamma",
    "trapped_pocket_equilibria",
    "TrappedPocket",
]
