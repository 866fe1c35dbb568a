"""How the main job (:mod:`elastocap.paper`) prepares its worker processes.

* **A cold numba cache** (a fresh clone): the dynamics kernels are compiled once, by a first task
  (:func:`compile_dynamics`, ~16 s of CPU), while the other workers compute the runs that call no
  dynamics (:data:`STATICS_RUNS`: the statics, the explorer's tables and page parts) and the
  figures drawn from them only; every other run waits for it (:func:`after_compiling_dynamics`).
  Before, each worker compiled the same kernels at its first run, side by side.
* **The statics kernels, cold** (the membrane's point and the sheet's curve and point, ~28 s of CPU
  to compile): the statics' own rule (:mod:`.statics.compiled`) keeps each process in Python until
  it has spent their compile cost, which no process of the main job does, so a fresh clone stayed in
  Python for good (the sheet's experiment runs ~3.5x slower on every later job).  A last task
  (:func:`compile_statics`, :func:`with_statics_compile`) compiles them on a worker that has nothing
  else ready -- beside the dynamics' compilation, whose runs it would otherwise wait for.
* **Before the workers are forked** (:func:`prepare_workers`) the job imports what every worker
  imports and, with the kernels cached, loads them: the workers inherit both.

Measured times: ``benchmarks/paper.py``.
"""

from __future__ import annotations

from ._cache import spec

__all__ = [
    "STATICS_RUNS",
    "WARM_UP",
    "PRELOAD",
    "COMPILE_COST",
    "COLD_RUN_COSTS",
    "compile_dynamics",
    "compile_statics",
    "with_statics_compile",
    "STATICS_WARM_UP",
    "dynamics_uncached",
    "prepare_workers",
    "after_compiling_dynamics",
]

#: spec names of the runs that call no dynamics solver (statics, tables, the explorer's landscapes and
#: page parts): with the dynamics kernels not yet compiled they run while one worker compiles them
STATICS_RUNS = frozenset(
    {
        "regime_map",
        "fold_curves",
        "onset_curve",
        "flood_curve",
        "branch_table",
        "branch_table_gamma",
        "PhysicalSystem.branch_table",
        "quasi_static_tension_force",
        "optimal_detachment",
        "yank",
        "peel_then_yank",
        "landscape_tables",
        "page_parts",
        "preset_payload",
    }
)
#: estimated seconds of the statics runs that compile kernels of their own with a cold cache (the
#: grid statics of the regime map, ~7 s of CPU, against 0.2 s warm): started first beside the warm-up
COLD_RUN_COSTS = {"regime_map": 7.0}
#: estimated seconds of :func:`compile_dynamics` (CPU, 16 s measured on the shared 2-core machine):
#: the costliest of the tasks ready at the start, so it starts first
COMPILE_COST = 16.0


def compile_dynamics() -> bool:
    """Task: compile numba's dynamics kernels into its disk cache, once, on one worker (short runs of
    the membrane and of the sheet with bending, each under gap and force control, compile every
    kernel the paper's runs use, ~16 s of CPU); without it every worker compiles them at once at
    its first run.  Returns True."""
    from .dynamics import simulate
    from .dynamics.force_control import simulate_load
    from .physics import Physics

    simulate(100.0, 5.0, 1.0, mesh=20)
    simulate(100.0, 5.0, 1.0, mesh=20, bending=1e-4)
    simulate_load(100.0, 1.0, 1.0, hinf=5.0, mesh=20)  # the membrane's force control: the Python step
    simulate_load(100.0, 1.0, 1.0, hinf=5.0, mesh=20, physics=Physics(bending=1e-4))
    return True


#: the spec of :func:`compile_dynamics` (a task of its own, no run of the count)
WARM_UP = spec(compile_dynamics)


def compile_statics() -> bool:
    """Task: compile the statics' point and sheet kernels into numba's disk cache
    (:func:`.statics.compiled.compile_kernels`, ~28 s of CPU with an empty cache).  Returns True."""
    from .statics.compiled import compile_kernels

    compile_kernels()
    return True


#: the spec of :func:`compile_statics` (a task of its own, no run of the count)
STATICS_WARM_UP = spec(compile_statics)
#: its task's cost: below every other task's, so that a worker takes it only when nothing else is ready
STATICS_WARM_UP_COST = -1.0


def with_statics_compile(tasks: list) -> list:
    """``tasks`` and, when numba's cache lacks the statics kernels, :func:`compile_statics` as the task
    a worker takes last (no task waits for it)."""
    from ._parallel import Task, compute_spec
    from .statics.compiled import kernels_uncached

    if not kernels_uncached():
        return tasks
    label = "compile the statics kernels (numba)"
    return [*tasks, Task(STATICS_WARM_UP, compute_spec, (STATICS_WARM_UP,), STATICS_WARM_UP_COST, label=label)]


#: the dynamics kernel modules (their numba disk cache is looked at by :func:`dynamics_uncached`)
DYNAMICS_KERNELS = (
    "elastocap.dynamics.kernels",
    "elastocap.dynamics.bending_kernels",
    "elastocap.dynamics.bdf",
    "elastocap.dynamics.linsolve",
    "elastocap.dynamics.bdf_kernel",
    "elastocap.dynamics.newton_kernel",
    "elastocap.dynamics.tangent_kernel",
    "elastocap.dynamics.remesh",
)


def dynamics_uncached() -> bool:
    """Whether numba's disk cache lacks the dynamics kernels (a fresh clone, or kernel source edited
    since they were compiled: then the first run in each process compiles them): at most half of the disk-cached kernels of :data:`DYNAMICS_KERNELS`
    have an entry (a few are never called by the paper's runs).  Imports the kernel modules (and
    numba; compiling nothing) before the workers are forked, which inherit them; False when the
    cache cannot be inspected."""
    import importlib

    try:
        from numba.core.caching import FunctionCache
        from numba.core.dispatcher import Dispatcher

        from ._numba_cache import has_fresh_entry

        found = []
        for name in DYNAMICS_KERNELS:
            for obj in vars(importlib.import_module(name)).values():
                cache = getattr(obj, "_cache", None)
                if isinstance(obj, Dispatcher) and isinstance(cache, FunctionCache):
                    found.append(has_fresh_entry(obj))
    except Exception:  # noqa: BLE001 - another numba's internals: assume the cache works
        return False
    return bool(found) and 2 * sum(found) <= len(found)


#: modules that every worker of the main job imports (~2 s of CPU: scipy 0.4, matplotlib 0.4, pint
#: 0.4, numba 0.2, ...): :func:`prepare_workers` imports them once, before the workers are forked
PRELOAD = (
    "scipy.special",
    "scipy.optimize",
    "scipy.integrate",
    "pandas",
    "xarray",
    "numba",
    "elastocap.figures.style",
    "elastocap.statics",
    "elastocap.dynamics",
    "elastocap.lab",
    "elastocap.lab.presets",
    "elastocap.detachment",
    "elastocap.asymptotics",
)


def prepare_workers(*, load_dynamics: bool) -> None:
    """In this process, before the workers are forked (they inherit its modules and compiled
    kernels instead of each repeating the work): import :data:`PRELOAD` and, with ``load_dynamics``
    (the kernels in numba's cache), run :func:`compile_dynamics`, which then loads the cached kernels
    (every dynamics kernel is cached).  Saves that CPU once per worker but one; on free cores the wall time is the same (the workers did it side by side)."""
    import importlib

    for name in PRELOAD:
        importlib.import_module(name)
    if load_dynamics:
        compile_dynamics()


def after_compiling_dynamics(tasks: list) -> list:
    """``tasks`` with :func:`compile_dynamics` first and every run outside :data:`STATICS_RUNS`
    waiting for it (the statics runs, and the figures drawn from them only, fill the other workers);
    ``tasks`` unchanged when every run is a statics run."""
    from dataclasses import replace

    from ._parallel import Task, compute_spec

    if all(isinstance(t.key, tuple) or t.key.name in STATICS_RUNS for t in tasks):
        return tasks  # nothing calls the dynamics (``--only`` of a statics figure): nothing to compile
    out = [Task(WARM_UP, compute_spec, (WARM_UP,), COMPILE_COST, label="compile the dynamics kernels (numba)")]
    for task in tasks:
        if isinstance(task.key, tuple) or task.key.name in STATICS_RUNS:
            cold = None if isinstance(task.key, tuple) else COLD_RUN_COSTS.get(task.key.name)
            out.append(task if cold is None else replace(task, cost=max(task.cost, cold)))
        else:
            out.append(replace(task, needs=(*task.needs, WARM_UP)))
    return out
