"""Helpers shared by the subcommands: argument types and output."""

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


def print_json(obj) -> None:
    """Write ``obj`` as JSON on stdout (numpy scalars converted)."""

    def default(o):
        try:
            return o.item()
        except AttributeError:
            raise TypeError(f"not JSON serialisable: {type(o).__name__}") from None

    json.dump(obj, sys.stdout, default=default)
    sys.stdout.write("\n")


def check_writable(path: str) -> None:
    """Raise a usage error if ``path`` cannot be created."""
    import os

    from . import UsageError

    directory = os.path.dirname(os.path.abspath(path)) or "."
    if not os.path.isdir(directory):
        raise UsageError(f"-o/--output: directory {directory!r} does not exist")
    if not os.access(directory, os.W_OK) or (os.path.exists(path) and not os.access(path, os.W_OK)):
        raise UsageError(f"-o/--output: cannot write {path!r}")
