"""The numba cache's source stamp covers every file compiled into a kernel.

numba keys a cached kernel on its own file only, while a kernel inlines the jitted functions it
calls and freezes the module constants it reads (``bdf_kernel.bdf_step`` carries code of
``newton_kernel`` and ``bending_step``): an edit of a callee alone left the stale compiled step in
the cache, and tests passed on the old code.  :data:`elastocap._numba_cache.KERNEL_SOURCES` must be
the modules that define jitted functions and every package module they import from (transitively,
module level): this test derives that set from the source tree, so a new kernel module, or a new
import of one, fails here until the list names it.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import numba
import pytest
from numba import njit

import elastocap
from elastocap import _numba_cache
from elastocap._numba_cache import KERNEL_SOURCES, kernel_sources_stamp, recover_damaged_entries

PACKAGE = Path(elastocap.__file__).parent
JITTED = re.compile(r"\b(njit|jit|overload|generated_jit)\s*\(|@(njit|jit)\b")


def _module_file(directory: Path, level: int, module: str | None, name: str) -> Path | None:
    base = directory
    for _ in range(level - 1):
        base = base.parent
    path = base.joinpath(*module.split(".")) if module else base
    for candidate in (path / f"{name}.py", path / name / "__init__.py", path.with_suffix(".py"), path / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _imports(path: Path) -> set[Path]:
    found = set()
    for node in ast.parse(path.read_text()).body:  # module level: what a kernel can reach at compile time
        if isinstance(node, ast.ImportFrom) and node.level > 0:
            for alias in node.names:
                target = _module_file(path.parent, node.level, node.module, alias.name)
                if target is not None:
                    found.add(target.resolve())
    return found


def _compiled_sources() -> set[str]:
    kernels = {p.resolve() for p in PACKAGE.rglob("*.py") if JITTED.search(p.read_text())}
    seen, todo = set(kernels), list(kernels)
    while todo:
        for target in _imports(todo.pop()):
            if target not in seen:
                seen.add(target)
                todo.append(target)
    return {p.relative_to(PACKAGE.resolve()).as_posix() for p in seen}


def _sources_copy(tmp_path, monkeypatch) -> Path:
    """A copy of the kernel sources that :func:`kernel_sources_stamp` reads instead of the package's."""
    copy = tmp_path / "package"
    for name in KERNEL_SOURCES:
        (copy / name).parent.mkdir(parents=True, exist_ok=True)
        (copy / name).write_bytes((PACKAGE / name).read_bytes())
    monkeypatch.setattr(_numba_cache, "_PACKAGE", str(copy))
    return copy


def test_the_stamp_covers_every_module_compiled_into_a_kernel():
    assert set(KERNEL_SOURCES) == _compiled_sources()
    assert {"dynamics/bdf_kernel.py", "dynamics/newton_kernel.py", "dynamics/bending_step.py"} <= set(KERNEL_SOURCES)


def test_an_edit_of_another_kernel_module_makes_a_cached_kernel_stale(tmp_path, monkeypatch):
    """A kernel cached under one stamp of the package's kernel sources is compiled again, not loaded,
    once any of those sources changes (here: a copy of the sources, one file edited)."""
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path / "cache"))
    copy = _sources_copy(tmp_path, monkeypatch)

    def fresh():
        ns = {"kernel": njit(cache=True)(_twice)}
        assert recover_damaged_entries(ns) == 1
        return ns["kernel"]

    first = fresh()
    assert first(2.0) == 4.0 and sum(first.stats.cache_misses.values()) == 1
    again = fresh()
    assert again(2.0) == 4.0 and sum(again.stats.cache_hits.values()) == 1  # same sources: loaded
    before = kernel_sources_stamp()
    callee = copy / "dynamics" / "newton_kernel.py"
    callee.write_text(callee.read_text() + "\n# an edit of a callee only\n")
    assert kernel_sources_stamp() != before
    stale = fresh()
    assert stale(2.0) == 4.0
    assert sum(stale.stats.cache_hits.values()) == 0 and sum(stale.stats.cache_misses.values()) == 1


def _twice(x):
    return 2.0 * x


@pytest.mark.parametrize("name", ["dynamics.bdf_kernel", "dynamics.newton_kernel", "statics.point_kernels"])
def test_the_package_kernels_are_keyed_on_the_kernel_sources(name):
    import importlib

    from numba.core.dispatcher import Dispatcher

    module = importlib.import_module(f"elastocap.{name}")
    dispatchers = [
        obj
        for obj in vars(module).values()
        if isinstance(obj, Dispatcher) and obj._cache.__class__.__name__ != "NullCache"
    ]
    assert dispatchers
    for d in dispatchers:
        assert isinstance(d._cache, _numba_cache.RecoveringCache), d.py_func.__qualname__
        assert d._cache._cache_file._source_stamp[1] == kernel_sources_stamp()


def test_a_stale_entry_is_not_a_fresh_one(tmp_path, monkeypatch):
    """The main job's cold-cache checks (:func:`elastocap._paper_workers.dynamics_uncached`) count an
    entry compiled from other kernel source as missing: its kernels are compiled again anyway."""
    from elastocap._numba_cache import has_fresh_entry

    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path / "cache"))
    ns = {"kernel": njit(cache=True)(_twice)}
    recover_damaged_entries(ns)
    assert not has_fresh_entry(ns["kernel"])
    ns["kernel"](1.0)
    assert has_fresh_entry(ns["kernel"])
    monkeypatch.setattr(_numba_cache, "kernel_sources_stamp", lambda: "other source")
    ns = {"kernel": njit(cache=True)(_twice)}
    recover_damaged_entries(ns)
    assert not has_fresh_entry(ns["kernel"])


def test_a_missing_or_unreadable_source_changes_the_stamp_and_raises_nothing(tmp_path, monkeypatch):
    copy = _sources_copy(tmp_path, monkeypatch)
    whole = kernel_sources_stamp()
    (copy / "dynamics" / "mesh.py").unlink()
    missing = kernel_sources_stamp()
    assert missing != whole
    (copy / "dynamics" / "mesh.py").mkdir()  # stat works, open fails
    assert kernel_sources_stamp() != whole


def test_a_kernel_compiled_after_an_edit_in_a_running_process_is_not_saved(tmp_path, monkeypatch):
    """A process that has kernel modules in memory, then (after a ``git pull``) imports another: its
    kernel inlines the old callees in memory but was saved under the new sources' stamp, and the next
    process loaded that mix as fresh.  It is compiled and run, but not written to the cache."""
    from elastocap._numba_cache import has_fresh_entry

    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path / "cache"))
    copy = _sources_copy(tmp_path, monkeypatch)

    def fresh():
        ns = {"kernel": njit(cache=True)(_twice)}
        recover_damaged_entries(ns)
        return ns["kernel"]

    before = fresh()  # the process's modules, as imported (the copy has the package's sources)
    assert before(2.0) == 4.0 and has_fresh_entry(before)
    callee = copy / "dynamics" / "newton_kernel.py"
    callee.write_text(callee.read_text() + "\n# a git pull while the process runs\n")
    after = fresh()  # a module imported after the edit
    assert after(2.0) == 4.0 and sum(after.stats.cache_misses.values()) == 1
    assert not has_fresh_entry(after)  # nothing saved under the new stamp
    monkeypatch.setattr(_numba_cache, "_PROCESS", {})  # a new process: stamps the edited sources first
    new_process = fresh()
    assert new_process(2.0) == 4.0 and has_fresh_entry(new_process)


STALE_MODULE = """
from numba import njit

from elastocap._numba_cache import recover_damaged_entries


@njit(cache=True)
def kernel(x):
    return {factor} * x


recover_damaged_entries(globals())
"""


def test_a_writer_stopped_between_index_and_data_leaves_no_stale_code(tmp_path, monkeypatch):
    """numba writes a new entry's index before its data and reuses a stale index's data file names:
    a process stopped between the two (killed, or another one loading in between) left the fresh index
    naming the old compiled code, and every later process ran the old kernel.  The stale data files
    are removed first, so the index names nothing or the new code."""
    import importlib.util
    import os

    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path / "cache"))
    source = tmp_path / "stale_kernel_module.py"

    def load(factor, mtime):
        source.write_text(STALE_MODULE.format(factor=factor))
        os.utime(source, ns=(mtime, mtime))
        spec = importlib.util.spec_from_file_location("stale_kernel_module", source)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module.kernel

    assert load("2.0", 10**18)(1.0) == 2.0  # compiled and saved
    edited = load("3.0", 2 * 10**18)  # the edit (a new process); its data file is never written:
    monkeypatch.setattr(type(edited._cache._cache_file), "_save_data", lambda self, name, data: None)
    assert edited(1.0) == 3.0
    monkeypatch.undo()
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path / "cache"))
    later = load("3.0", 2 * 10**18)
    assert later(1.0) == 3.0  # the old kernel (2.0) was loaded here
