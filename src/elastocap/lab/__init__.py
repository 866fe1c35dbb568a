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

import importlib

_LAZY = {
    "ureg": "units", "Q_": "units", "to_si": "units",
    "PhysicalSystem": "system", "ValidityReport": "system", "ValidityWarning": "system",
    "EquilibriumSI": "system",
    "PRESETS": "presets", "Preset": "presets", "preset": "presets", "preset_names": "presets",
    "Step": "protocol", "Protocol": "protocol", "parse_step": "protocol",
    "ProtocolResult": "protocol", "CompiledProtocol": "protocol", "sharp_rise": "protocol",
    "adhesion_test": "protocol", "AdhesionTest": "protocol", "contact_start": "protocol",
    "read_protocol": "files", "run_protocol_file": "files",
}

__all__ = list(_LAZY)


def __getattr__(name):
    if name in _LAZY:
        value = getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
