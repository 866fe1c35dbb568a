"""Lazy public names for packages: import a submodule only when one of its names is used.

Keeps ``import elastocap`` and building the command-line parser cheap (no numpy,
scipy, xarray or dask until needed).
"""

from __future__ import annotations

import importlib
import importlib.util


def lazy_exports(package: str, namespace: dict, mapping: dict[str, str]):
    """Return ``(__getattr__, __dir__)`` for ``package`` exporting ``mapping``.

    ``mapping`` maps a public name to the module that defines it, either
    relative to ``package`` (``"engine"``) or absolute (``"elastocap.statics"``).
    A resolved name is cached in ``namespace`` (the package's ``globals()``).
    Submodules of ``package`` not yet imported are also resolved on attribute
    access (``elastocap.statics.regime`` works after ``import elastocap.statics``).
    """

    def __getattr__(name):
        if name in mapping:
            target = mapping[name]
            module = importlib.import_module(target if target.startswith("elastocap") else f"{package}.{target}")
            value = getattr(module, name)
            namespace[name] = value
            return value
        if not name.startswith("_") and importlib.util.find_spec(f"{package}.{name}") is not None:
            return importlib.import_module(f"{package}.{name}")
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        return sorted(namespace.get("__all__", mapping))

    return __getattr__, __dir__
