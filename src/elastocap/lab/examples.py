"""Example protocol files shipped with the package: the paper's experiments as TOML.

Each file in ``elastocap/lab/protocols/`` is a complete protocol for
:func:`elastocap.lab.files.run_protocol_file` (format in :mod:`elastocap.lab.files`):

``experiment-1``, ``experiment-2``, ``experiment-3``
    The loading protocol of section 'Experiments' for the three systems of
    ``fig:Experiment``: lower 5 um every 100 s until the force rises sharply, hold
    10 minutes, retract at 5 um/s until detached.
``tension-change``
    ``fig:TensionChange``: from the contacting state at h_inf = 1.1 mm, raise the
    tension from 2.5 to 7.1 N/m over 10 s.
``adhesion-test``
    ``sec:AdhesionTest`` / ``fig:WaitExpt``: wait 15 s at 0.3 mm, lift a 2.7 g load.

The description of an example is the first paragraph of its leading comment.
This module imports nothing heavy, so the command line can list the examples cheaply.
"""

from __future__ import annotations

import contextlib
from importlib import resources

__all__ = ["example_names", "example_text", "example_description", "example_path", "EXAMPLES_PACKAGE"]

#: the package holding the ``*.toml`` example protocols
EXAMPLES_PACKAGE = "elastocap.lab.protocols"
_SUFFIX = ".toml"


def _files():
    return resources.files(EXAMPLES_PACKAGE)


def example_names() -> list[str]:
    """Names of the shipped example protocols, sorted (``NAME.toml`` without the suffix)."""
    return sorted(f.name[: -len(_SUFFIX)] for f in _files().iterdir() if f.name.endswith(_SUFFIX))


def _resource(name: str):
    names = example_names()
    if not isinstance(name, str) or name not in names:
        raise ValueError(f"unknown example protocol {name!r}; allowed: {', '.join(names)}.")
    return _files() / f"{name}{_SUFFIX}"


def example_text(name: str) -> str:
    """The TOML text of example ``name``.

    Raises
    ------
    ValueError
        If ``name`` is not one of :func:`example_names` (the message lists them).
    """
    return _resource(name).read_text(encoding="utf-8")


def example_description(name: str) -> str:
    """The first paragraph of the example's leading comment, joined into one line."""
    words = []
    for line in example_text(name).splitlines():
        if not line.startswith("#"):
            break
        text = line.lstrip("#").strip()
        if not text:
            break
        words.append(text)
    return " ".join(words)


@contextlib.contextmanager
def example_path(name: str):
    """Context manager yielding a filesystem path of example ``name`` (for ``read_protocol``)."""
    with resources.as_file(_resource(name)) as path:
        yield path
