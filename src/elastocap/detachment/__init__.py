"""Detachment: the work of separation ``eq:Wadh``, yanking versus peeling (section 'Detachment').

Quasi-static paths in the (Gamma, H_inf) plane (:mod:`.quasistatic`), the
detachment strategies of `fig:DetachPaths` (:mod:`.strategies`) and, when the
lubrication solver is available, constant-rate dynamic yanking
(:mod:`.dynamic`, appendix ``Ap:Dynamic Work Calc``).
"""

from .quasistatic import PathWork, Piece, Segment, Snap, follow_path, gamma_to, hinf_to, limit_energy
from .strategies import (
    Detachment,
    OptimalDetachment,
    contact_loss_gamma,
    optimal_detachment,
    peel_then_yank,
    yank,
)

__all__ = [
    "PathWork", "Piece", "Segment", "Snap", "follow_path", "gamma_to", "hinf_to", "limit_energy",
    "Detachment", "OptimalDetachment", "contact_loss_gamma", "optimal_detachment", "peel_then_yank", "yank",
]
