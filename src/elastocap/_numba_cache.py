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

The same cache also **keys every entry on the source of all the kernel modules**, not only on the
kernel's own file (numba's stamp).  A kernel inlines the jitted functions it calls and freezes the
module constants it reads: ``bdf_kernel.bdf_step`` carries code of ``newton_kernel``, ``bending_step``
and constants of ``bdf``, so after an edit of a callee alone (a ``git pull`` into an editable install)
numba loaded the *stale* compiled step -- tests passed on the old code.  :func:`kernel_sources_stamp`
hashes :data:`KERNEL_SOURCES` (every module that imports numba and the package modules those import
from; a test checks the list against the source tree), and a change to any of them makes every
cached kernel of the package compile again (~75 s of CPU for all of them, measured cold).  A process
writes an entry only while the sources are still those it first stamped: a kernel module imported after
an edit (lazily, by a process that has run since before a ``git pull``) compiles the new file against
the old callees already in memory, and that mix saved under the new stamp was loaded as fresh.
"""

from __future__ import annotations

import functools
import glob
import hashlib
import os
import warnings

from numba.core.caching import FunctionCache
from numba.core.dispatcher import Dispatcher

__all__ = [
    "CacheRecoveryWarning",
    "RecoveringCache",
    "recover_damaged_entries",
    "KERNEL_SOURCES",
    "kernel_sources_stamp",
]

#: the package's files (relative to it) whose source is compiled into its numba kernels: the modules that
#: import numba and the package modules they import from (constants and functions frozen at compile time)
KERNEL_SOURCES = (
    "_numba_cache.py",
    "_version.py",
    "contact.py",
    "dynamics/bdf.py",
    "dynamics/bdf_kernel.py",
    "dynamics/bending_kernels.py",
    "dynamics/bending_remesh.py",
    "dynamics/bending_step.py",
    "dynamics/compiled_closure.py",
    "dynamics/discretization.py",
    "dynamics/kernels.py",
    "dynamics/linsolve.py",
    "dynamics/mesh.py",
    "dynamics/newton_kernel.py",
    "dynamics/remesh.py",
    "dynamics/result.py",
    "dynamics/start.py",
    "dynamics/tangent_kernel.py",
    "params.py",
    "physics.py",
    "statics/_roots.py",
    "statics/bending/branches.py",
    "statics/bending/kernel_forms.py",
    "statics/bending/kernels.py",
    "statics/bending/solution.py",
    "statics/branches.py",
    "statics/grid_kernels.py",
    "statics/grid_structure.py",
    "statics/point_kernels.py",
    "statics/structure.py",
)
_PACKAGE = os.path.dirname(os.path.abspath(__file__))
#: ``{"stamp": ...}``: the kernel sources' stamp when this process first keyed a kernel on them
_PROCESS: dict = {}


@functools.lru_cache(maxsize=4)
def _hash_sources(stats: tuple) -> str:
    digest = hashlib.sha256()
    for name, _mtime, _size in stats:
        digest.update(name.encode())
        try:
            with open(os.path.join(_PACKAGE, name), "rb") as f:
                digest.update(f.read())
        except OSError:  # unreadable since the stat: a stamp of its own, never an import error
            digest.update(b"\0unreadable")
    return digest.hexdigest()


def kernel_sources_stamp() -> str:
    """A digest of the source of :data:`KERNEL_SOURCES` (re-read when a file's mtime or size changes)."""
    stats = []
    for name in KERNEL_SOURCES:
        try:
            st = os.stat(os.path.join(_PACKAGE, name))
        except OSError:  # a file missing from an unusual install: stamped as missing, not an import error
            stats.append((name, -1, -1))
            continue
        stats.append((name, st.st_mtime_ns, st.st_size))
    return _hash_sources(tuple(stats))


class CacheRecoveryWarning(UserWarning):
    """A damaged numba cache entry was dropped (the kernel is compiled again), or could not be."""


class RecoveringCache(FunctionCache):
    """numba's cache of one kernel: a damaged entry is dropped and the kernel recompiled; an entry
    compiled from other source of the kernel modules (:func:`kernel_sources_stamp`) is stale."""

    def __init__(self, py_func):
        super().__init__(py_func)
        own = self._cache_file._source_stamp  # numba's: the hash of the kernel's own file
        stamp = kernel_sources_stamp()
        _PROCESS.setdefault("stamp", stamp)
        self._cache_file._source_stamp = (own, stamp)

    def load_overload(self, sig, target_context):
        try:
            return super().load_overload(sig, target_context)
        except Exception as exc:  # noqa: BLE001 - whatever a damaged file makes the loader raise
            self._drop(exc)
            return None

    def save_overload(self, sig, data):
        if not self._sources_unchanged():
            return  # compiled from sources of two moments (module docstring): kept in this process only
        try:
            self._drop_stale_data()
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

    def _sources_unchanged(self) -> bool:
        """Whether this kernel's stamp is the one this process first took, and still the sources'."""
        stamp = self._cache_file._source_stamp[1]
        return stamp == _PROCESS.get("stamp") == kernel_sources_stamp()

    def _drop_stale_data(self) -> None:
        """Remove the data files of a stale index before the new entry is written.  numba writes the
        index first and reuses the data file names of a stale index (``.1.nbc`` ...): a process stopped
        between the two writes (or one loading in between) left the fresh index naming the *old*
        compiled code, loaded as fresh by every later process."""
        if os.path.exists(self._files()[0]) and not has_fresh_entry_of(self):
            for path in self._files()[1:]:
                try:
                    os.unlink(path)
                except OSError:  # gone already (another process), or read-only: numba overwrites it
                    pass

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


def has_fresh_entry(dispatcher) -> bool:
    """Whether numba's disk cache holds an entry of ``dispatcher`` compiled from the present source
    (its index exists, is readable and carries the present stamp); False for a stale, damaged or
    missing index."""
    return has_fresh_entry_of(dispatcher._cache)


def has_fresh_entry_of(cache) -> bool:
    """:func:`has_fresh_entry` of a dispatcher's ``cache``."""
    try:
        return bool(cache._cache_file._load_index())
    except Exception:  # noqa: BLE001 - a damaged index: no fresh entry
        return False
