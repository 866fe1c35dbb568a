"""The virtual laboratory: SI units, the paper's experimental presets, protocols.

Users think in millinewtons, millimetres, microlitres and seconds; this package
translates (section 'Experiments' of the paper and ``eq:DimlessVars``):

* :class:`PhysicalSystem` -- SI parameters -> Gamma, H_inf, scales, validity;
* :data:`PRESETS`, :func:`preset` -- the paper's experiments;
* :class:`Protocol`, :class:`Step` -- readable experiment steps compiled to
  controls ``hinf(t), gamma(t)`` for :func:`elastocap.dynamics.simulate`;
* :func:`read_protocol`, :func:`run_protocol_file` -- protocol files (TOML), below;
* :func:`example_names`, :func:`example_text`, :func:`example_path` -- the example
  protocols shipped with the package (the paper's experiments);
* :func:`fit`, :func:`read_record` -- fields of a system estimated from a measured force record
  (:mod:`elastocap.lab.fitting`, records in :mod:`elastocap.lab.records`);
* :func:`design`, :class:`Design` -- the volume, tension and gap that hold a load within a wait
  (:mod:`elastocap.lab.designer`);
* :data:`ureg` -- the package's pint unit registry.

Protocol files
--------------
A protocol file is TOML with three tables; quantities are strings with units (``"4.9 N/m"``,
``"0.62 mm"``, ``"10 minutes"``), read as a number and a unit, never evaluated
(:func:`elastocap.lab.units.parse_quantity`), or bare numbers in SI units:

``[system]``
    ``preset = "NAME"`` (optional, see :func:`preset`) and any :class:`PhysicalSystem`
    field, which overrides the preset's: ``surface_tension``, ``contact_angle``,
    ``tension``, ``volume``, ``radius``, ``gap`` (the starting clamp height),
    ``viscosity``, ``youngs_modulus``, ``thickness``.  Without a preset the five
    required fields must be given.
``[protocol]``
    ``steps = [...]``: the experiment as sentences (:mod:`elastocap.lab.steps` grammar,
    e.g. ``"lower 5 um every 100 s until the force rises sharply"``, ``"hold for 10
    minutes"``, ``"retract at 5 um/s until detached"``, ``"ramp tension to 7.1 N/m over
    10 s"``, ``"lift a 2.7 g load until detached or 1 hour"``).  ``steps`` may also be a
    top-level key; without it the preset's own protocol is used.
``[run]`` (optional)
    ``initial`` (``"flat"``, ``"contact"`` or ``"noncontact"``: the stable equilibrium of
    that kind at the starting gap), ``cells`` (mesh cells of the dynamics), ``samples``
    (output samples per step), ``detach_gap`` (the gap limit, default 0.15 L), ``rtol``, ``atol``.

``elastocap lab run FILE.toml`` (or ``run_protocol_file``) runs it and writes the record
(SI, times in seconds) to NetCDF; its status (``completed``, ``detached``, ``gap_limit``,
``flooded``, ``failed``) is defined in :mod:`elastocap.lab.conditions`; ``elastocap lab examples`` lists the shipped examples
and ``elastocap lab run --example NAME`` runs one.  The complete example
``experiment-1`` (the loading protocol of section 'Experiments')::

    # Loading protocol of section 'Experiments' for experiment 1 of fig:Experiment (T = 4.9 N/m, V = 7.8 uL).
    #
    # The paper quotes Gamma = 1100 for this system.  Lower in small steps until the membrane
    # starts to move by itself, hold about 10 minutes, retract at 5 um/s until the bridge breaks.
    #
    # Run it with   elastocap lab run --example experiment-1
    # or copy it    elastocap lab examples experiment-1 -o my-protocol.toml

    [system]
    preset = "experiment-1"      # the paper's materials, tension and drop volume
    gap = "0.62 mm"              # just above the lower fold of the bistable window (0.57 mm)
    film_thickness = "35 nm"     # liquid film the sheet keeps on the plate (dynamics; default 1e-3 V/L^2 = 34.7 nm)

    [protocol]
    steps = [
        # (i) lowered in steps of a few um, settling ~100 s between steps, until the force
        #     evolves by itself (the approach to contact, fig:Experiment)
        "lower 5 um every 100 s until the force rises sharply or 1 hour",
        # (ii) separation kept constant for approximately 10 minutes
        "hold for 10 minutes",
        # (iii) retract at constant speed until the droplet bridge ruptures
        "retract at 5 um/s until detached",
    ]

    [run]
    initial = "noncontact"       # the stable non-contacting state at the starting gap (the bridged drop)
    cells = 320                  # mesh cells of the dynamics
    samples = 40                 # output samples per step
"""

from __future__ import annotations

from .._lazy import lazy_exports

_LAZY = {
    "ureg": "units",
    "Q_": "units",
    "to_si": "units",
    "PhysicalSystem": "system",
    "ValidityReport": "system",
    "ValidityWarning": "system",
    "EquilibriumSI": "system",
    "UnitsWarning": "system",
    "AdhesiveCapacitySI": "system",
    "PRESETS": "presets",
    "Preset": "presets",
    "preset": "presets",
    "preset_names": "presets",
    "Step": "steps",
    "Protocol": "protocol",
    "parse_step": "steps",
    "ProtocolResult": "result",
    "CompiledProtocol": "compilation",
    "sharp_rise": "conditions",
    "adhesion_test": "adhesion",
    "AdhesionTest": "adhesion",
    "contact_start": "adhesion",
    "read_protocol": "files",
    "run_protocol_file": "files",
    "example_names": "examples",
    "example_text": "examples",
    "example_path": "examples",
    "fit": "fitting",
    "FitResult": "fitting",
    "synthetic_record": "fitting",
    "ForceRecord": "records",
    "read_record": "records",
    "write_record": "records",
    "design": "designer",
    "Design": "designer",
}

__all__ = list(_LAZY)

__getattr__, __dir__ = lazy_exports(__name__, globals(), _LAZY)
