"""Helpers shared by the subcommands: argument types, strict JSON output, output paths."""

from __future__ import annotations

import json
import math
import sys


def positive_float(name: str):
    """argparse type: a finite positive float, with an error naming ``name``."""

    def parse(text: str) -> float:
        try:
            x = float(text)
        except ValueError:
            x = math.nan
        if not math.isfinite(x) or x <= 0.0:
            from . import UsageError

            raise UsageError(f"--{name} must be a finite positive number, got {text!r}")
        return x

    parse.__name__ = name
    return parse


def finite_float(name: str):
    """argparse type: a finite float (sign checked by the library), with an error naming ``name``."""

    def parse(text: str) -> float:
        try:
            x = float(text)
        except ValueError:
            x = math.nan
        if not math.isfinite(x):
            from . import UsageError

            raise UsageError(f"--{name} must be a finite number, got {text!r}")
        return x

    parse.__name__ = name
    return parse


def bounded_float(name: str, lo: float, hi: float):
    """argparse type: a float ``lo <= x <= hi``, with an error naming ``name`` and the range."""

    def parse(text: str) -> float:
        try:
            x = float(text)
        except ValueError:
            x = math.nan
        if not lo <= x <= hi:  # NaN fails too
            from . import UsageError

            raise UsageError(f"--{name} must be a number from {lo:g} to {hi:g}, got {text!r}")
        return x

    parse.__name__ = name
    return parse


def bounded_int(name: str, lo: int, hi: int):
    """argparse type: an integer ``lo <= n <= hi`` written as an integer (``2.7`` is refused)."""

    def parse(text: str) -> int:
        try:
            n = int(text.strip())
        except ValueError:
            n = None
        if n is None or not lo <= n <= hi:
            from . import UsageError

            raise UsageError(f"--{name} must be an integer from {lo} to {hi}, got {text!r}")
        return n

    parse.__name__ = name
    return parse


def json_safe(obj):
    """A copy of ``obj`` that strict JSON can hold.

    numpy scalars and arrays become Python numbers and lists; non-finite floats become the
    strings ``"inf"``, ``"-inf"`` and ``"nan"`` (JSON has no such numbers).
    """
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if hasattr(obj, "tolist") and not isinstance(obj, (str, bytes)):  # numpy arrays and scalars
        return json_safe(obj.tolist())
    if isinstance(obj, float) and not math.isfinite(obj):
        return "nan" if math.isnan(obj) else ("inf" if obj > 0 else "-inf")
    return obj


def print_json(obj, *, indent=None) -> None:
    """Write ``obj`` on stdout as strict JSON (see :func:`json_safe`)."""
    json.dump(json_safe(obj), sys.stdout, allow_nan=False, indent=indent, default=_not_serialisable)
    sys.stdout.write("\n")


def _not_serialisable(o):
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def check_writable(path: str, what: str = "-o/--output") -> None:
    """Fail with a one-line message (exit 2) if a file cannot be written at ``path``.

    Called before any computation (:func:`elastocap.safe_write.check_output_file`).
    """
    from ..safe_write import check_output_file

    check_output_file(path, what=what)
