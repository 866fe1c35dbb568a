"""Late-time asymptotics of dimple drainage (section 'Trapped liquid slows contact').

- :mod:`.jones_wilson`: the neck similarity solution (appendix ``Ap:SimSoln``);
- :mod:`.dimple`: the dimple volume, the first-order corrections and the
  ``t^{-1/4}`` force law (appendix ``Ap:Force Evolution``), and power-law fits;
- :mod:`.compare`: the lubrication numerics on two meshes, extrapolated, for
  comparison with the theory (``fig:ForceDynamics``);
- :mod:`.film`: the thin film of :mod:`elastocap.contact` -- the regularised steady state to
  first order in the film thickness, the contact time of the dimple neck, the sealed meniscus,
  its reopening and the ring of film next to it;
- :mod:`.film_study`: measurements on runs with a film (discrete steady state, seal, reopening,
  contact and drain times, convergence in eps).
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
from .film import (
    ContactTimePrediction,
    RegularisedEquilibrium,
    contact_time_prediction,
    regularised_equilibrium_asymptotic,
    reopening_radius,
    ring_flux,
    sealed_meniscus_height,
)
from .film_study import (
    SteadyState,
    contact_time,
    drain_time,
    meniscus_ring,
    regularised_steady_state,
    reopen_time,
    seal_time,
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
    "RegularisedEquilibrium",
    "regularised_equilibrium_asymptotic",
    "ContactTimePrediction",
    "contact_time_prediction",
    "sealed_meniscus_height",
    "reopening_radius",
    "ring_flux",
    "SteadyState",
    "regularised_steady_state",
    "seal_time",
    "reopen_time",
    "contact_time",
    "drain_time",
    "meniscus_ring",
]
