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


def nonnegative_float(name: str):
    """argparse type: a finite float >= 0, with an error naming ``name``."""

    def parse(text: str) -> float:
        try:
            x = float(text)
        except ValueError:
            x = math.nan
        if not math.isfinite(x) or x < 0.0:
            from . import UsageError

            raise UsageError(f"--{name} must be a finite number >= 0, got {text!r}")
        return x

    parse.__name__ = name
    return parse


def strict_json(obj):
    """``obj`` with numpy scalars made Python numbers and non-finite floats made ``None``.

    Standard JSON has no ``NaN`` or ``Infinity``; a value that is not a finite number is
    written as ``null`` so that every consumer can parse the output.
    """
    if isinstance(obj, dict):
        return {k: strict_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [strict_json(v) for v in obj]
    if hasattr(obj, "item") and not isinstance(obj, (str, bytes)):
        try:
            obj = obj.item()
        except (TypeError, ValueError):
            pass
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def print_json(obj) -> None:
    """Write ``obj`` as strict JSON on stdout (numpy scalars converted, non-finite values as null)."""

    def default(o):
        raise TypeError(f"not JSON serialisable: {type(o).__name__}")

    json.dump(strict_json(obj), sys.stdout, default=default, allow_nan=False)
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


class atomic_output:
    """Context manager: write to a temporary name beside ``path``, fsync and rename on success.

    ``with atomic_output("run.nc") as tmp: write(tmp)`` leaves either the complete new file
    at ``path`` or (on any error) the previous file untouched and no temporary behind.
    The temporary keeps the extension of ``path`` (writers that pick a format from it work).
    """

    def __init__(self, path: str):
        import os

        self.path = os.path.abspath(path)
        head, tail = os.path.split(self.path)
        stem, ext = os.path.splitext(tail)
        self.tmp = os.path.join(head, f".{stem}.{os.getpid()}.tmp{ext}")

    def __enter__(self) -> str:
        return self.tmp

    def __exit__(self, exc_type, exc, tb):
        import os

        if exc_type is not None:
            if os.path.exists(self.tmp):
                os.unlink(self.tmp)
            return False
        with open(self.tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(self.tmp, self.path)
        fd = os.open(os.path.dirname(self.path), os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        return False


class CodeDefault:
    """An option default that is a constant of a library module, imported only when needed.

    ``CodeDefault("elastocap.dynamics.mesh:DEFAULT_CELLS")`` as an argparse ``default``
    shows the library's value in ``--help`` through ``%(default)s`` (so the help cannot
    drift from the code) without importing the solvers when the parser is built.
    :func:`resolve` turns it into the value.
    """

    def __init__(self, target: str):
        self.target = target

    @property
    def value(self):
        import importlib

        module, name = self.target.split(":")
        return getattr(importlib.import_module(module), name)

    def __str__(self) -> str:
        return str(self.value)

    def __repr__(self) -> str:
        return f"CodeDefault({self.target!r})"


def resolve(value):
    """The value of an option: a :class:`CodeDefault` resolved, anything else unchanged."""
    return value.value if isinstance(value, CodeDefault) else value
