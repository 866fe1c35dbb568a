"""numba's on-disk cache of the compiled kernels, made to survive damaged files.

The kernels of :mod:`elastocap.dynamics.kernels` are compiled with ``cache=True``: numba keeps an
index (``.nbi``) and one data file (``.nbc``) per kernel and signature in ``__pycache__`` next to
the source, or under ``NUMBA_CACHE_DIR``.  A truncated or corrupted file (a full disk, a killed
process, a copied tree) makes numba's loader raise -- ``UnpicklingError: pickle data was
truncated`` -- on every call, so every ``simulate`` failed until the file was deleted by hand.

:func:`recover_damaged_entries` gives each cached kernel of a module a cache that, when loading
raises, removes that kernel's cache files, warns once (:class:`CacheRecoveryWarning`, naming the
directory) and lets numba compile the kernel again, which writes a fresh entry.  If the files
cannot be removed, caching is switched off for the kernel in this process and the warning says
which directory to delete.
"""

from __future__ import annotations

import glob
import os
import warnings

from numba.core.caching import FunctionCache
from numba.core.dispatcher import Dispatcher

__all__ = ["CacheRecoveryWarning", "RecoveringCache", "recover_damaged_entries"]


class CacheRecoveryWarning(UserWarning):
    """A damaged numba cache entry was dropped (the kernel is compiled again), or could not be."""


class RecoveringCache(FunctionCache):
    """numba's cache of one kernel: a damaged entry is dropped and the kernel recompiled."""

    def load_overload(self, sig, target_context):
        try:
            return super().load_overload(sig, target_context)
        except Exception as exc:  # noqa: BLE001 - whatever a damaged file makes the loader raise
            self._drop(exc)
            return None

    def save_overload(self, sig, data):
        try:
            super().save_overload(sig, data)
        except Exception as exc:  # noqa: BLE001 - e.g. an index damaged again meanwhile
            self.disable()
            warnings.warn(
                f"could not write numba's cache of {self._py_func.__qualname__} in {self.cache_path!r} "
                f"({type(exc).__name__}: {exc}); it is compiled in every process until "
                "that directory is deleted",
                CacheRecoveryWarning,
                stacklevel=2,
            )

    def _files(self):
        base = os.path.join(self.cache_path, self._impl.filename_base)
        return [base + ".nbi", *glob.glob(glob.escape(base) + ".*.nbc")]

    def _drop(self, exc):
        problem = f"{type(exc).__name__}: {exc}"
        try:
            for path in self._files():
                if os.path.lexists(path):
                    os.unlink(path)
        except OSError as err:
            self.disable()
            warnings.warn(
                f"numba's cache of {self._py_func.__qualname__} in {self.cache_path!r} is damaged ({problem}) "
                f"and could not be removed ({err.strerror}); compiling it again in this "
                "process: delete that directory",
                CacheRecoveryWarning,
                stacklevel=3,
            )
            return
        warnings.warn(
            f"numba's cache of {self._py_func.__qualname__} in {self.cache_path!r} was damaged ({problem}); "
            "removed it and compiling the kernel again",
            CacheRecoveryWarning,
            stacklevel=3,
        )


def recover_damaged_entries(namespace: dict) -> int:
    """Give every disk-cached numba dispatcher in ``namespace`` (a module's ``globals()``) a
    :class:`RecoveringCache`; returns how many."""
    count = 0
    for obj in list(namespace.values()):
        cache = getattr(obj, "_cache", None)
        if isinstance(obj, Dispatcher) and isinstance(cache, FunctionCache) and not isinstance(cache, RecoveringCache):
            obj._cache = RecoveringCache(obj.py_func)
            count += 1
    return count
