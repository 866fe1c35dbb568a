"""Detachment: the work of separation ``eq:Wadh``, yanking versus peeling (section 'Detachment').

Quasi-static paths in the (Gamma, H_inf) plane (:mod:`.quasistatic`), the
detachment strategies of `fig:DetachPaths` (:mod:`.strategies`) and constant-rate
dynamic yanking with the lubrication solver (:mod:`.dynamic`, appendix
``Ap:Dynamic Work Calc``; :mod:`elastocap.dynamics` is imported on first use).

Work is ``Delta U`` of ``eq:QSEnergy`` in units of ``gamma cos(theta) L^2``, which do
not depend on the tension (see :mod:`.quasistatic` for why not ``Gamma U``).  Every function
takes the physics beyond ``(Gamma, H_inf)`` as ``physics=`` (:class:`elastocap.physics.Physics`)
or the shorthands ``adhesion=``, ``bending=``: the paper's membrane, with adhesion ``W``, or a
sheet with bending stiffness ``beta`` (the states follow the stable runs of
:func:`elastocap.statics.solve.curve`, :mod:`.runs`; peels, :mod:`.peeling`).
"""

from .dynamic import DynamicDetachment, dynamic_yank
from .quasistatic import PathWork, Piece, Segment, Snap, follow_path, gamma_to, hinf_to, limit_energy
from .strategies import (
    Detachment,
    OptimalDetachment,
    optimal_detachment,
    peel_contact_loss,
    peel_then_yank,
    yank,
)

__all__ = [
    "PathWork",
    "Piece",
    "Segment",
    "Snap",
    "follow_path",
    "gamma_to",
    "hinf_to",
    "limit_energy",
    "Detachment",
    "OptimalDetachment",
    "peel_contact_loss",
    "optimal_detachment",
    "peel_then_yank",
    "yank",
    "DynamicDetachment",
    "dynamic_yank",
]


def __getattr__(name):
    if name == "contact_loss_gamma":  # version 0.2's name, which the statics' threshold also bears
        import warnings

        warnings.warn(
            "elastocap.detachment.contact_loss_gamma(gamma, hinf0) is deprecated; use "
            "elastocap.detachment.peel_contact_loss",
            DeprecationWarning,
            stacklevel=2,
        )
        return peel_contact_loss
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
