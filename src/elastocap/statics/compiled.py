"""When :func:`~elastocap.statics.equilibria` runs compiled, and the compiled path of one point.

The compiled kernels of one point (:mod:`.point_kernels`) repeat the arithmetic of the Python
path of :func:`~elastocap.statics.solve.find_equilibria` step for step, so the two give the same
equilibria bit for bit (every field, ``branch_parameter`` included; the tests check it on the
points of the grid tests: folds, the cusp, flooding, the ends of the range).  Which of the two
answers is therefore invisible in the results; only the time differs.  A compiled point costs
~10 us where the Python one costs ~130 us at a new ``Gamma``, but the first compiled call in a
process pays numba's import and the loading of the cached kernels, ~0.5 s of CPU (~0.1 s when
numba is already loaded, e.g. by the dynamics): a one-off ``elastocap equilibria`` would be
several times slower compiled.

Policy (the ski-rental rule)
----------------------------
Every Python call adds to a running account the time the compiled path would have saved on it
(:data:`SAVING_US`: more for a new ``Gamma``, whose curve structure is computed, than for a
cached one).  When the account reaches the cost of switching (:data:`SWITCH_COST_US`: that of
loading numba and the kernels, or only the kernels when numba is already imported, 0 when the
kernels are loaded), the process switches to the compiled path for good.  A process thus never
spends more than about twice the time of the better choice made in hindsight: a single call
stays in Python, a map of thousands of new ``Gamma`` values runs compiled after the first
~4000 (~0.5 s), and at once when the kernels were already in use.

Measured (``benchmarks/statics.py --points``; CPU time on the shared 2-core machine)
------------------------------------------------------------------------------------
=================================================  ==========  ==========
one point, ``W = 0``, 400 random points            Python      compiled
=================================================  ==========  ==========
a new ``Gamma`` each call                          131 us      9.2 us
the same ``Gamma`` (structure cached)              28 us       6.4 us
a fresh process, 2000 new ``Gamma`` (auto: Python)  0.28 s      0.84 s
a fresh process, 20000 new ``Gamma`` (auto 1.5 s)   2.8 s       1.0 s
=================================================  ==========  ==========

With adhesion the curve structure of a new ``Gamma`` stays in Python (~0.5 ms,
:func:`.structure._adhesive_structure`) and only the roots are compiled (cached ``Gamma``: 30 us
-> 7 us).

Those switch costs hold when numba's disk cache holds the kernels.  In a fresh clone it holds
none and the first compiled call compiles them, ~7 s of CPU for the membrane's point and ~17 s for
the sheet's (``NUMBA_CACHE_DIR`` set to an empty directory, 2-core machine): a process whose
account reaches the switch cost then looks at the cache once (:func:`kernels_uncached`) and, when
the kernels are not there, stays in Python until the account reaches :data:`COMPILE_COST_US` --
the same rule with the real price; e.g. ``elastocap paper`` in a fresh clone had both its workers
compile the sheet's kernels, ~50 s of wall time each under load, to save about a second.

The account is per process and is not shared by worker processes.  :func:`set_mode` fixes the
choice (tests, benchmarks); :func:`clear_caches` empties the caches of both paths.
"""

from __future__ import annotations

import sys

__all__ = [
    "mode",
    "set_mode",
    "clear_caches",
    "compiled_active",
    "kernels_uncached",
    "compile_kernels",
    "SWITCH_COST_US",
    "SAVING_US",
    "COMPILE_COST_US",
]

#: microseconds of CPU to start the compiled path: numba not yet imported; numba imported by
#: someone else (its compiler still to start); other kernels of the package in use (the grid,
#: the dynamics: only these kernels to load); these kernels loaded
SWITCH_COST_US = {"numba": 500_000.0, "numba imported": 300_000.0, "kernels": 50_000.0, "loaded": 0.0}
#: modules whose presence means that numba's compiler has started in this process
_KERNEL_MODULES = ("elastocap.statics.grid_kernels", "elastocap.dynamics.kernels", "elastocap.dynamics.linsolve")
#: microseconds of CPU the compiled path saves on one Python call: a new ``Gamma`` (its curve
#: structure computed) and a cached one, for the membrane and for the sheet with bending
SAVING_US = {"fresh": 120.0, "cached": 20.0, "bending fresh": 5000.0, "bending cached": 120.0}

#: microseconds of CPU to compile this path's kernels when numba's disk cache does not hold them
#: (module docstring: ~7 s for the membrane's point kernels, ~17 s for the sheet's)
COMPILE_COST_US = 20_000_000.0

_MODES = ("auto", "python", "compiled")
#: ``cold``: None until looked up, then whether the kernels were missing from numba's disk cache
_state = {"mode": "auto", "account": 0.0, "on": False, "kernels": None, "cold": None}
#: packed piece tables of the compiled path, per (gamma, adhesion); emptied when full
_TABLES: dict = {}
TABLES_MAX = 4096


def mode() -> str:
    """``"auto"`` (the policy of the module docstring), ``"python"`` or ``"compiled"``."""
    return _state["mode"]


def set_mode(value: str) -> str:
    """Fix the path of :func:`~elastocap.statics.equilibria` (``"auto"``, ``"python"`` or
    ``"compiled"``); returns the previous mode.  The results are the same on every path."""
    if value not in _MODES:
        raise ValueError(f"`mode` must be one of {_MODES}, got {value!r}.")
    previous = _state["mode"]
    _state["mode"] = value
    if value != "compiled":
        _state["account"], _state["on"] = 0.0, False
    return previous


def clear_caches() -> None:
    """Empty the cached curve structures of both paths (the membrane's and the sheet's)."""
    from .structure import structure

    structure.cache_clear()
    _TABLES.clear()
    bending = sys.modules.get("elastocap.statics.bending.structure")
    if bending is not None:
        bending.structure.cache_clear()
        bending.model_of.cache_clear()
    bending = sys.modules.get("elastocap.statics.bending.compiled")
    if bending is not None:
        bending.clear()


#: the kernel modules of this path (the membrane's point, the sheet's curve and point)
_OWN_KERNELS = ("elastocap.statics.point_kernels", "elastocap.statics.bending.kernels")


def kernels_uncached() -> bool:
    """Whether numba's disk cache lacks this path's kernels (the membrane's point solve, the sheet's
    curve structure): then the first compiled call compiles them.  Imports the kernel modules (and
    numba), which compiles nothing; False when the cache cannot be inspected."""
    try:
        from .._numba_cache import has_fresh_entry
        from . import point_kernels
        from .bending import kernels as bending_kernels

        dispatchers = (point_kernels.solve_point, bending_kernels.structure_arrays, bending_kernels.solve_point)
        return not all(has_fresh_entry(d) for d in dispatchers)
    except Exception:  # noqa: BLE001 - another numba's internals: assume the cache works
        return False


def compile_kernels() -> None:
    """Compile this path's kernels now (or load them from numba's disk cache): one compiled call of
    the membrane's point, with and without adhesion, and of the sheet's.  With the cache empty that is
    the compile cost of the module docstring (~24 s of CPU); it is how ``elastocap paper`` fills the
    cache in a fresh clone on a worker with nothing else to do, so that later processes find the
    kernels.  Afterwards this process counts them as loaded (its account switches at once)."""
    from .solve import equilibria

    previous = set_mode("compiled")
    try:
        equilibria(3.0, 5.0)
        equilibria(100.0, 8.0, 0.1)
        equilibria(100.0, 8.0, bending=1e-4)
    finally:
        set_mode(previous)
    _state["cold"] = False


def _switch_cost() -> float:
    if _state["cold"]:
        return COMPILE_COST_US
    modules = sys.modules
    if any(name in modules for name in _OWN_KERNELS):
        return SWITCH_COST_US["loaded"]
    if any(name in modules for name in _KERNEL_MODULES):
        return SWITCH_COST_US["kernels"]
    return SWITCH_COST_US["numba imported" if "numba" in modules else "numba"]


def compiled_active() -> bool:
    """Whether the next call takes the compiled path (its kernels are loaded at their first use)."""
    mode = _state["mode"]
    if mode == "python":
        return False
    if _state["on"] or mode == "compiled":
        return True
    if _state["account"] < _switch_cost():
        return False
    if _state["cold"] is None:  # about to switch: are the kernels compiled already?
        _state["cold"] = kernels_uncached()
        if _state["cold"] and _state["account"] < COMPILE_COST_US:
            return False
    _state["on"] = True
    return True


def _point_kernels():
    kernels = _state["kernels"]
    if kernels is None:
        from . import point_kernels as kernels

        _state["kernels"] = kernels
    return kernels


def note_python_call(kind: str) -> None:
    """Add one Python call of ``kind`` (a key of :data:`SAVING_US`) to the account."""
    _state["account"] += SAVING_US[kind]


def _membrane_table(gamma: float, adhesion: float):
    """The packed pieces of ``structure(gamma, adhesion)`` (``W > 0``: from the Python structure)."""
    import numpy as np

    from .grid_kernels import ADHESIVE, NONCONTACT
    from .structure import BRANCH_NONCONTACT, structure

    pieces = structure(gamma, adhesion).pieces
    table = np.array(
        [
            (
                NONCONTACT if p.branch == BRANCH_NONCONTACT else ADHESIVE,
                p.p_lo,
                p.p_hi,
                p.h_lo,
                p.h_hi,
                p.p_lo_open,
                p.p_hi_open,
                p.stable,
            )
            for p in pieces
        ],
        dtype=float,
    ).reshape(-1, 8)
    return table, len(pieces)


def membrane_rows(gamma: float, hinf: float, adhesion: float, sigma: float):
    """The equilibrium rows of :func:`.point_kernels.solve_point` (a list of 8-lists), or None
    when a kernel reports a failure (then the Python path answers)."""
    kernels = _point_kernels()
    key = (gamma, adhesion)
    cached = _TABLES.get(key)
    if cached is None:
        if len(_TABLES) >= TABLES_MAX:
            _TABLES.clear()
        if adhesion == 0.0:
            rows, status, table, n = kernels.sharp_point(gamma, hinf)
            if status:
                return None
            _TABLES[key] = (table, n)
            return rows.tolist()
        cached = _TABLES[key] = _membrane_table(gamma, adhesion)
    rows, status = kernels.solve_point(gamma, hinf, sigma, *cached)
    return None if status else rows.tolist()
