"""Protocol files: a system and its steps in TOML, run to a NetCDF record.

Format (quantities are strings with units, parsed with the package registry)::

    steps = ["hold for 60 s", "ramp tension to 7.1 N/m over 10 s", "hold for 60 s"]

    [system]
    preset = "tension-change"      # optional: start from a preset of elastocap.lab.presets
    tension = "2.5 N/m"            # any PhysicalSystem field overrides it
    gap = "1.1 mm"

    [run]                          # optional
    initial = "flat"               # or "contact", "noncontact"
    cells = 240                    # mesh cells for the dynamics
    samples = 40                   # output samples per step
    detach_gap = "2.25 mm"

``steps`` may also be given inside a ``[protocol]`` table.  With no ``steps``
the preset's own protocol is used.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from .presets import PRESETS, preset
from .protocol import Protocol
from .system import _FIELDS, PhysicalSystem

__all__ = ["read_protocol", "run_protocol_file"]

RUN_KEYS = ("initial", "cells", "samples", "detach_gap", "rtol", "atol")


def read_protocol(path) -> tuple[Protocol, dict]:
    """Read a TOML protocol file; return the :class:`Protocol` and the run options.

    Raises
    ------
    ValueError
        Unreadable TOML, unknown keys or bad quantities (naming the key).
    """
    path = Path(path)
    try:
        with path.open("rb") as fh:
            doc = tomllib.load(fh)
    except FileNotFoundError:
        raise ValueError(f"protocol file {str(path)!r} does not exist.") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"protocol file {str(path)!r} is not valid TOML: {exc}.") from None
    unknown = set(doc) - {"system", "steps", "protocol", "run"}
    if unknown:
        raise ValueError(f"protocol file: unknown top-level key(s) {sorted(unknown)}; allowed: "
                         "system, steps, protocol, run.")
    sysdoc = dict(doc.get("system", {}))
    base = sysdoc.pop("preset", None)
    bad = set(sysdoc) - set(_FIELDS)
    if bad:
        raise ValueError(f"[system]: unknown key(s) {sorted(bad)}; allowed: preset, "
                         f"{', '.join(_FIELDS)}.")
    if base is not None:
        system = preset(base).with_(**sysdoc)
    else:
        try:
            system = PhysicalSystem(**sysdoc)
        except TypeError as exc:
            raise ValueError(f"[system]: {exc} (give a preset or all required quantities).") \
                from None
    steps = doc.get("steps", doc.get("protocol", {}).get("steps"))
    if steps is None:
        if base is None or not PRESETS[base].protocol:
            raise ValueError("protocol file: give `steps = [...]` (or a preset with a protocol).")
        steps = PRESETS[base].protocol
    if not isinstance(steps, (list, tuple)) or not all(isinstance(s, str) for s in steps):
        raise ValueError("`steps` must be a list of strings.")
    run = dict(doc.get("run", {}))
    bad = set(run) - set(RUN_KEYS)
    if bad:
        raise ValueError(f"[run]: unknown key(s) {sorted(bad)}; allowed: {', '.join(RUN_KEYS)}.")
    return Protocol(steps, system), run


def run_protocol_file(path, *, progress=None):
    """Read ``path`` (see the module docstring) and run it; return the ProtocolResult."""
    protocol, opts = read_protocol(path)
    kwargs = {}
    if "cells" in opts:
        kwargs["mesh"] = int(opts["cells"])
    for key in ("rtol", "atol"):
        if key in opts:
            kwargs[key] = float(opts[key])
    if progress is not None:
        kwargs["progress"] = progress
    return protocol.run(initial=opts.get("initial", "flat"), detach_gap=opts.get("detach_gap"),
                        samples=int(opts.get("samples", 40)), **kwargs)
