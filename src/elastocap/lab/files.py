"""Protocol files: a system and its steps in TOML, run to a NetCDF record.

Format (quantities are strings with units, read by :func:`elastocap.lab.units.parse_quantity`:
a number and a unit, never evaluated; a bare number, or a string holding only one, is in SI
units)::

    steps = ["hold for 60 s", "ramp tension to 7.1 N/m over 10 s", "hold for 60 s"]

    [system]
    preset = "tension-change"      # optional: start from a preset of elastocap.lab.presets
    liquid = "mineral-oil"         # optional: a named liquid and sheet (elastocap.lab.materials)
    sheet = "pvs"
    tension = "2.5 N/m"            # any PhysicalSystem field overrides them
    gap = "1.1 mm"
    surface_tension = "32.1 +- 0.2 mN/m"   # a value may carry its standard uncertainty
    sheet_model = "membrane"       # or "bending" (the sheet's bending stiffness); edge, poisson_ratio

    [run]                          # optional
    initial = "flat"               # or "contact", "noncontact"
    cells = 240                    # mesh cells for the dynamics (an integer, 10 to 20000)
    samples = 40                   # output samples per step (an integer, 1 to 10000)
    detach_gap = "2.25 mm"
    rtol = 1e-6                    # integrator tolerances (1e-13 to 0.1; atol up to 0.1)
    atol = 1e-10

``steps`` may also be given inside a ``[protocol]`` table.  With no ``steps``
the preset's own protocol is used.  The file is UTF-8 text (as TOML requires).

Every mistake is a ``ValueError`` whose one-line message starts with the file
name and names the table, key or step and what is allowed, e.g.
``protocol file 'p.toml': [run] samples must be an integer from 1 to 10000, got 2.7.``
"""

from __future__ import annotations

import math
import os
import tomllib
from pathlib import Path

from ..params import ATOL_RANGE, RTOL_RANGE
from .parameters import SYSTEM_KEYS
from .presets import PRESETS
from .protocol import Protocol

__all__ = ["read_protocol", "run_protocol", "run_protocol_file", "RUN_KEYS"]

RUN_KEYS = ("initial", "cells", "samples", "detach_gap", "rtol", "atol")
#: allowed values of ``[run] initial``
INITIAL_STATES = ("flat", "contact", "noncontact")
#: ranges of the integer options of ``[run]``
INTEGER_RANGES = {"cells": (10, 20_000), "samples": (1, 10_000)}
TOP_LEVEL_KEYS = ("system", "steps", "protocol", "run")


class _FileError(ValueError):
    pass


def _read_toml(path: Path, fail) -> dict:
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise fail("does not exist") from None
    except IsADirectoryError:
        raise fail("is a directory, not a TOML file") from None
    except OSError as exc:
        raise fail(f"cannot be read ({exc.strerror or exc})") from None
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise fail("is UTF-16 text; TOML files must be UTF-8 (save it as UTF-8)")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise fail(f"is not UTF-8 text (byte {exc.start}); TOML files must be UTF-8") from None
    try:
        return tomllib.loads(text.removeprefix("\ufeff"))
    except tomllib.TOMLDecodeError as exc:
        raise fail(f"is not valid TOML: {exc}") from None


def _table(doc: dict, key: str, fail) -> dict:
    value = doc.get(key, {})
    if not isinstance(value, dict):
        raise fail(f"`{key}` must be a table ([{key}] with key = value lines), got {value!r}")
    return dict(value)


def _run_options(run: dict, fail) -> dict:
    """Validated ``[run]`` options (types checked, nothing truncated or coerced)."""
    bad = set(run) - set(RUN_KEYS)
    if bad:
        raise fail(f"[run]: unknown key(s) {sorted(bad)}; allowed: {', '.join(RUN_KEYS)}")
    out = {}
    for key, value in run.items():
        if key == "initial":
            if value not in INITIAL_STATES:
                raise fail(f"[run] initial must be one of {', '.join(map(repr, INITIAL_STATES))}, got {value!r}")
        elif key in INTEGER_RANGES:
            lo, hi = INTEGER_RANGES[key]
            if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
                raise fail(f"[run] {key} must be an integer from {lo} to {hi}, got {value!r}")
        elif key in ("rtol", "atol"):
            lo, hi = RTOL_RANGE if key == "rtol" else ATOL_RANGE
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not math.isfinite(value)
                or not lo <= value <= hi
            ):
                raise fail(f"[run] {key} must be a number from {lo:g} to {hi:g} (e.g. 1e-6), got {value!r}")
            value = float(value)
        elif key == "detach_gap":
            from .steps import STEP_RANGES
            from .units import check_range, to_si

            try:
                gap = to_si("detach_gap", value, "length", positive=True)
                if not isinstance(gap, float):
                    raise ValueError(f'`detach_gap` must be a single length such as "5 mm", got {value!r}.')
                check_range("detach_gap", gap, *STEP_RANGES["gap"][:2], "length", value, STEP_RANGES["gap"][2])
            except ValueError as exc:
                raise fail(f"[run] {str(exc).rstrip('.')}") from None
        out[key] = value
    return out


def read_protocol(path) -> tuple[Protocol, dict]:
    """Read a TOML protocol file; return the :class:`Protocol` and the validated run options.

    Raises
    ------
    ValueError
        A missing, unreadable or non-UTF-8 file, invalid TOML, unknown keys, values of the
        wrong type or range, bad quantities or steps: one line naming the file and the key
        or step.
    """
    if not isinstance(path, (str, os.PathLike)) or not str(path).strip():
        raise _FileError(f"protocol file: give the name of a TOML file, got {path!r}.")
    path = Path(path)

    def fail(why):
        return _FileError(f"protocol file {str(path)!r}: {why}.")

    doc = _read_toml(path, fail)
    unknown = set(doc) - set(TOP_LEVEL_KEYS)
    if unknown:
        raise fail(f"unknown top-level key(s) {sorted(unknown)}; allowed: {', '.join(TOP_LEVEL_KEYS)}")
    sysdoc = _table(doc, "system", fail)
    base = sysdoc.pop("preset", None)
    sets = {key: sysdoc.pop(key) for key in ("liquid", "sheet") if key in sysdoc}
    bad = set(sysdoc) - set(SYSTEM_KEYS)
    if bad:
        raise fail(f"[system]: unknown key(s) {sorted(bad)}; allowed: preset, liquid, sheet, {', '.join(SYSTEM_KEYS)}")
    try:
        if base is not None and (not isinstance(base, str) or base not in PRESETS):
            raise ValueError(f"preset must be one of {', '.join(PRESETS)}, got {base!r}")
        from .materials import build_system

        system = build_system(preset=base, **sets, **sysdoc)
    except ValueError as exc:
        raise fail(f"[system] {str(exc).rstrip('.')}") from None

    protocol_table = _table(doc, "protocol", fail)
    bad = set(protocol_table) - {"steps"}
    if bad:
        raise fail(f"[protocol]: unknown key(s) {sorted(bad)}; allowed: steps")
    if "steps" in doc and "steps" in protocol_table:
        raise fail("give `steps` either at the top level or in [protocol], not both")
    steps = doc.get("steps", protocol_table.get("steps"))
    if steps is None:
        if base is None or not PRESETS[base].protocol:
            raise fail("give `steps = [...]` (or a preset with a protocol)")
        steps = list(PRESETS[base].protocol)
    if not isinstance(steps, list) or not steps or not all(isinstance(s, str) for s in steps):
        raise fail(f'`steps` must be a non-empty list of strings such as "hold for 60 s", got {steps!r}')
    from .steps import parse_step

    parsed = []
    for i, text in enumerate(steps):
        try:
            parsed.append(parse_step(text))
        except ValueError as exc:
            raise fail(f"steps[{i}]: {str(exc).rstrip('.')}") from None
    options = _run_options(_table(doc, "run", fail), fail)
    try:
        protocol = Protocol(parsed, system)
    except ValueError as exc:
        raise fail(str(exc).rstrip(".")) from None
    try:
        protocol._detach_gap(options.get("detach_gap"))
        protocol._initial(options.get("initial", "flat"))  # the starting state exists
    except ValueError as exc:
        raise fail(f"[run] {str(exc).rstrip('.')}") from None
    return protocol, options


def run_protocol(protocol: Protocol, options: dict, *, progress=None):
    """Run ``protocol`` with the ``[run]`` options of :func:`read_protocol`; the ProtocolResult."""
    kwargs = {}
    if "cells" in options:
        kwargs["mesh"] = options["cells"]
    for key in ("rtol", "atol"):
        if key in options:
            kwargs[key] = options[key]
    if progress is not None:
        kwargs["progress"] = progress
    return protocol.run(
        initial=options.get("initial", "flat"),
        detach_gap=options.get("detach_gap"),
        samples=options.get("samples", 40),
        **kwargs,
    )


def run_protocol_file(path, *, progress=None):
    """Read ``path`` (see the module docstring) and run it; return the ProtocolResult."""
    protocol, options = read_protocol(path)
    return run_protocol(protocol, options, progress=progress)
