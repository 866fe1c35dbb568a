"""A damaged numba cache file is dropped and the kernel compiled again, with one warning.

A truncated cache file made every ``simulate`` fail (``UnpicklingError: pickle data was
truncated``) until it was deleted by hand.  :mod:`elastocap._numba_cache` gives the kernels a cache
that removes the damaged entry, warns naming the cache directory and recompiles; the next process
finds a good entry again.  The mechanism is tested in-process on a tiny kernel in a temporary
``NUMBA_CACHE_DIR``; the slow test truncates the real kernels' cache under ``elastocap simulate``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import numba
import pytest
from numba import njit

from elastocap._numba_cache import CacheRecoveryWarning, RecoveringCache, recover_damaged_entries


def _tiny(x):
    return 2.0 * x + 1.0


def _dispatcher():
    """A fresh dispatcher of ``_tiny`` (nothing compiled in memory: it loads from the disk cache)."""
    ns = {"kernel": njit(cache=True)(_tiny)}
    assert recover_damaged_entries(ns) == 1
    return ns["kernel"]


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))
    return tmp_path


def _files(root, pattern):
    return sorted(Path(root).rglob(pattern))


def _call(kernel):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        value = kernel(3.0)
    return value, [w for w in caught if issubclass(w.category, CacheRecoveryWarning)]


@pytest.mark.parametrize("damaged", ["*.nbc", "*.nbi"])
def test_a_truncated_cache_file_is_dropped_and_recompiled_once(damaged, cache_dir):
    first = _dispatcher()
    assert _call(first) == (7.0, [])
    assert _files(cache_dir, "*.nbi") and _files(cache_dir, "*.nbc")
    second = _dispatcher()
    assert _call(second) == (7.0, []) and sum(second.stats.cache_hits.values()) == 1  # a good entry loads
    for path in _files(cache_dir, damaged):
        path.write_bytes(path.read_bytes()[:40])  # truncated
    third = _dispatcher()
    value, caught = _call(third)
    assert value == 7.0 and len(caught) == 1
    message = str(caught[0].message)
    assert "was damaged" in message and "_tiny" in message and str(cache_dir) in message
    fourth = _dispatcher()  # the recompiled entry was written again: a clean load, no warning
    assert _call(fourth) == (7.0, []) and sum(fourth.stats.cache_hits.values()) == 1


def test_a_damaged_entry_that_cannot_be_removed_names_the_directory(cache_dir, monkeypatch):
    _call(_dispatcher())
    for path in _files(cache_dir, "*.nbc"):
        path.write_bytes(b"\x80\x04junk")

    def refuse(path):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(os, "unlink", refuse)
    value, caught = _call(_dispatcher())
    assert value == 7.0 and len(caught) == 1
    assert "could not be removed" in str(caught[0].message) and "delete that directory" in str(caught[0].message)


def test_the_package_kernels_have_the_recovering_cache():
    from elastocap.dynamics import kernels

    cached = [obj for obj in vars(kernels).values() if isinstance(getattr(obj, "_cache", None), RecoveringCache)]
    assert {k.py_func.__name__ for k in cached} >= {
        "cell_rates_kernel",
        "jacobian_columns",
        "band_lu",
        "band_solve",
        "border_kernel",
        "band_matrix",
    }


@pytest.mark.slow
def test_simulate_recovers_from_a_truncated_kernel_cache(tmp_path):
    """Three fresh processes on one cache directory: fill it, truncate every data file (each run
    then warns once per kernel and recompiles), and run clean again."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    argv = [
        sys.executable,
        "-m",
        "elastocap",
        "simulate",
        "--gamma",
        "1",
        "--hinf",
        "5",
        "--t-end",
        "1e-3",
        "--cells",
        "20",
    ]

    def run():
        return subprocess.run(argv, env=env, capture_output=True, text=True, timeout=600)

    assert run().returncode == 0
    data = _files(tmp_path, "*.nbc")
    assert data
    for path in data:
        path.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])
    damaged = run()
    assert damaged.returncode == 0, damaged.stderr
    lines = damaged.stderr.strip().splitlines()
    assert lines and all(line.startswith("elastocap: warning: numba's cache of ") for line in lines), lines
    assert len(lines) == len({line.split(" in ")[0] for line in lines})  # once per kernel
    clean = run()
    assert clean.returncode == 0 and clean.stderr == ""
