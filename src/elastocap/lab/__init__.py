"""The virtual laboratory: SI units, the paper's experimental presets, protocols.

Users think in millinewtons, millimetres, microlitres and seconds; this package
translates (section 'Experiments' of the paper and ``eq:DimlessVars``):

* :class:`PhysicalSystem` -- SI parameters -> Gamma, H_inf, scales, validity;
* :data:`PRESETS`, :func:`preset` -- the paper's experiments;
* :class:`Protocol`, :class:`Step` -- readable experiment steps compiled to
  controls ``hinf(t), gamma(t)`` for :func:`elastocap.dynamics.simulate`;
* :data:`ureg` -- the package's pint unit registry.
"""

from __future__ import annotations

from .._lazy import lazy_exports

_LAZY = {
    "ureg": "units", "Q_": "units", "to_si": "units",
    "PhysicalSystem": "system", "ValidityReport": "system", "ValidityWarning": "system",
    "EquilibriumSI": "system", "UnitsWarning": "system", "AdhesiveCapacitySI": "system",
    "PRESETS": "presets", "Preset": "presets", "preset": "presets", "preset_names": "presets",
    "Step": "protocol", "Protocol": "protocol", "parse_step": "protocol",
    "ProtocolResult": "protocol", "CompiledProtocol": "protocol", "sharp_rise": "protocol",
    "adhesion_test": "adhesion", "AdhesionTest": "adhesion", "contact_start": "adhesion",
    "read_protocol": "files", "run_protocol_file": "files",
}

__all__ = list(_LAZY)

__getattr__, __dir__ = lazy_exports(__name__, globals(), _LAZY)
