"""Late-time asymptotics of dimple drainage (section 'Trapped liquid slows contact').

- :mod:`.jones_wilson`: the neck similarity solution (appendix ``Ap:SimSoln``);
- :mod:`.dimple`: the dimple volume, the first-order corrections and the
  ``t^{-1/4}`` force law (appendix ``Ap:Force Evolution``), and power-law fits;
- :mod:`.compare`: the lubrication numerics on two meshes, extrapolated, for
  comparison with the theory (``fig:ForceDynamics``).
"""

from __future__ import annotations

from .compare import ForceApproach, force_approach
from .dimple import (
    DimplePrediction,
    PowerLawFit,
    contact_jacobian,
    contact_residuals,
    dimple_prediction,
    fit_power_law,
    paper_matrix,
)
from .jones_wilson import JonesWilson, jones_wilson, left_asymptote, similarity_constants

__all__ = [
    "JonesWilson",
    "jones_wilson",
    "left_asymptote",
    "similarity_constants",
    "DimplePrediction",
    "PowerLawFit",
    "dimple_prediction",
    "fit_power_law",
    "contact_residuals",
    "contact_jacobian",
    "paper_matrix",
    "ForceApproach",
    "force_approach",
]
