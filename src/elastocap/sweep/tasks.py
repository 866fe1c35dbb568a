"""The task registry: what a sweep can compute at one parameter point.

A task is a function ``f(**params) -> dict`` returning a *flat* dict of scalars
(numbers, bools or short strings).  The registry maps a name to a
:class:`TaskSpec` holding a lazy ``"module:function"`` reference, so that the
driver never imports a solver it does not need and worker processes import it
by name.  Registering a task is one line::

    register_task("detachment", "elastocap.detachment:sweep_point", batch_size=1)

or one entry in :data:`TASKS` below.  A sweep may also name any importable
``"module:function"`` directly.

Built-in tasks
--------------
``equilibria``
    All static equilibria at ``(gamma, hinf)`` (``eq:RmTrans``, ``eq:AdhesForce``,
    ``eq:QSEnergy``), a whole batch at once on the compiled grid statics
    (:func:`equilibria_batched_task`, :func:`elastocap.statics.equilibria_batch`: the numbers of
    :func:`elastocap.statics.equilibria`).  :func:`equilibria_task` is its point-by-point twin.
``simulate``
    A summary of one dynamic run, :func:`elastocap.dynamics.simulate`.
``detachment``
    The optimal quasi-static detachment (``eq:Wadh``) from a contacting
    state, :func:`elastocap.detachment.optimal_detachment`.
``adhesion_map``
    One adhesion test of ``sec:AdhesionTest`` (hold the load-test gap ``t_wait`` s, lift 2.7 g) at a
    solid-solid adhesion ``W``, a film thickness [nm] and a viscosity [Pa s], with the sheet's own
    bending stiffness by default, :func:`elastocap.lab.adhesion_map.adhesion_map_point`.
``selftest``
    Cheap arithmetic that can sleep, fail on purpose and log its calls;
    used to check a cluster set-up and by the test-suite.
``selftest_batched``
    The same arithmetic on a whole batch at once (:attr:`TaskSpec.batched`): the shape of a
    vectorised task.
"""

from __future__ import annotations

import importlib
import inspect
import math
import os
import time
from dataclasses import dataclass, field

from ..params import GAMMA_MAX, HINF_MAX, HINF_MIN

__all__ = [
    "TaskSpec",
    "TASKS",
    "register_task",
    "get_task",
    "resolve",
    "check_trusted",
    "task_parameters",
    "check_arguments",
    "task_defaults",
    "equilibria_task",
    "equilibria_batched_task",
    "simulate_task",
    "detachment_task",
    "selftest_task",
    "selftest_batched_task",
    "MAX_BRANCHES",
    "ABSENT_NOTE",
]

#: the number of equilibria reported per point (at most 3 coexist, see the folds of ``eq:RmTrans``)
MAX_BRANCHES = 3
#: how padding is documented in every dataset
ABSENT_NOTE = "NaN = absent: fewer equilibria exist at this point than this branch index"
#: environment variable naming the file ``selftest`` appends one line per call to
SELFTEST_LOG_ENV = "ELASTOCAP_SELFTEST_LOG"
#: points per dask task of the ``equilibria`` sweep: each task costs the driver and the workers a
#: fixed ~10 ms (scheduling, the result's columns) beside ~1.5 us a point of arithmetic; a 1e6-point
#: sweep on 2 workers took 14.2 CPU-s with 20000 against 17-18 CPU-s with 5000
#: (``benchmarks/sweep_equilibria.py --batch``; a sweep of fewer points starts fewer workers)
EQUILIBRIA_BATCH = 20000


@dataclass(frozen=True)
class TaskSpec:
    """One registered task.

    Parameters
    ----------
    target : str or callable
        ``"module:function"`` (imported lazily, on the worker) or the function.
    batch_size : int
        Default number of points per dask task (cheap tasks are batched).
    outputs : dict of str to str
        Description of each output key, copied into the dataset's attrs.
    doc : str
        One-line description shown by ``elastocap sweep --help``.
    wraps : str
        ``"module:function"`` that the target's ``**kwargs`` are passed to: its keyword
        parameters are the task's optional parameters too (:func:`task_parameters`).
    consumes : tuple of str
        Parameters of ``wraps`` the target fills itself (e.g. ``gamma``, ``hinf0``).
    exclude : tuple of str
        Parameters of ``wraps`` a sweep cannot set (arrays, objects, callbacks).
    batched : bool
        The target takes a whole batch at once: each point parameter as a 1-d array (one
        entry per point), the fixed arguments as scalars, and returns a dict of arrays of the
        batch's length (see :func:`elastocap.sweep.engine.run_batch`).
    """

    target: object
    batch_size: int = 1
    outputs: dict = field(default_factory=dict)
    doc: str = ""
    wraps: str = ""
    consumes: tuple = ()
    exclude: tuple = ()
    batched: bool = False


def _branch_outputs():
    out = {
        "n_equilibria": "number of equilibria at (gamma, hinf)",
        "flooded": "1 if the clamp floods (no equilibrium meniscus), else 0",
    }
    for k in range(MAX_BRANCHES):
        out |= {
            f"r_m_{k}": f"meniscus radius R_M of equilibrium {k} (sorted by R_M); {ABSENT_NOTE}",
            f"h_m_{k}": f"meniscus height H_M of equilibrium {k}; {ABSENT_NOTE}",
            f"c_{k}": f"contact radius C of equilibrium {k} (0 if not touching); {ABSENT_NOTE}",
            f"force_{k}": f"adhesion force F (eq:AdhesForce) of equilibrium {k}; {ABSENT_NOTE}",
            f"stable_{k}": f"1 if equilibrium {k} is stable, 0 if unstable; {ABSENT_NOTE}",
            f"contact_{k}": f"1 if equilibrium {k} touches the plate (C > 0), else 0; {ABSENT_NOTE}",
            f"energy_{k}": f"energy U (eq:QSEnergy) of equilibrium {k}; {ABSENT_NOTE}",
        }
    return out


def _map_outputs():
    from elastocap.lab.adhesion_map import MAP_OUTPUTS  # numbers only: no solver imported

    return dict(MAP_OUTPUTS)


TASKS: dict[str, TaskSpec] = {
    "equilibria": TaskSpec(
        "elastocap.sweep.tasks:equilibria_batched_task",
        batch_size=EQUILIBRIA_BATCH,
        outputs=_branch_outputs(),
        batched=True,
        doc="all static equilibria at (gamma, hinf), whole batches on the grid statics",
    ),
    "simulate": TaskSpec(
        "elastocap.sweep.tasks:simulate_task",
        batch_size=1,
        outputs={
            "force": "final adhesion force F (eq:AdhesForce)",
            "r_m": "final meniscus radius R_M",
            "h_m": "final meniscus height H_M",
            "h_min": "final minimum film thickness",
            "h_center": "final H(0)",
            "t_final": "time the run stopped",
            "volume_error": "max |volume error|",
            "run_status": "completed, flooded, detached or failed",
            "message": "why the run stopped",
            "success": "1 unless the integrator failed",
            "nsteps": "BDF steps",
            "nfev": "residual evaluations",
            "njev": "Jacobian evaluations",
            "nlu": "LU factorisations",
            "wall_time": "run time on the worker [s]",
        },
        doc="one dynamic run (gamma, hinf, t_end, ...), summarised",
        wraps="elastocap.dynamics:simulate",
        consumes=("gamma", "hinf", "t_end"),
        exclude=("initial", "times", "controls", "progress", "options", "physics"),
    ),
    "detachment": TaskSpec(
        "elastocap.sweep.tasks:detachment_task",
        batch_size=4,
        outputs={
            "work": "work of separation W (eq:Wadh) of the optimal peel-then-yank",
            "yank_work": "work of separation of a straight yank",
            "saving_vs_yank": "(W_yank - W) / W_yank",
            "delta_gamma": "optimal decrease of Gamma before the pull",
            "contact_loss_gamma": "Gamma at which contact is lost at fixed H_inf",
            "contact_loss_kind": "fold (snap off) or onset (C -> 0 continuously)",
            "plateau": "1 if W is flat beyond the contact-loss point",
            "path_status": "status of the optimal quasi-static path",
        },
        doc="optimal quasi-static detachment from a contacting state (gamma, hinf)",
        wraps="elastocap.detachment:optimal_detachment",
        consumes=("gamma", "hinf0"),
    ),
    "adhesion_map": TaskSpec(
        "elastocap.lab.adhesion_map:adhesion_map_point",
        batch_size=1,
        outputs=_map_outputs(),
        doc="one adhesion test of sec:AdhesionTest (adhesion, film_nm, t_wait, viscosity)",
    ),
    "selftest": TaskSpec(
        "elastocap.sweep.tasks:selftest_task",
        batch_size=1,
        outputs={"sum": "x + y", "product": "x * y", "sin_x": "sin(x)"},
        doc="cheap arithmetic for checking a cluster (fails for x < 0)",
    ),
    "selftest_batched": TaskSpec(
        "elastocap.sweep.tasks:selftest_batched_task",
        batch_size=1000,
        batched=True,
        outputs={"sum": "x + y", "product": "x * y", "sin_x": "sin(x)"},
        doc="selftest on whole batches of arrays (fails for x < 0)",
    ),
}


def register_task(
    name: str, target, *, batch_size: int = 1, outputs: dict | None = None, doc: str = "", batched: bool = False
) -> TaskSpec:
    """Register (or replace) task ``name``; returns its :class:`TaskSpec`.

    ``target`` is ``"module:function"`` or a callable.  Callables registered
    at run time reach the workers by pickling, so prefer the string form.
    ``batched=True``: the target takes a whole batch as arrays (see :class:`TaskSpec`).
    """
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"task `name` must be an identifier, got {name!r}.")
    if not (callable(target) or (isinstance(target, str) and ":" in target)):
        raise ValueError(f"task `target` must be 'module:function' or a callable, got {target!r}.")
    if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
        raise ValueError(f"`batch_size` must be a positive integer, got {batch_size!r}.")
    spec = TaskSpec(target, batch_size, dict(outputs or {}), doc, batched=bool(batched))
    TASKS[name] = spec
    return spec


def get_task(function: str) -> TaskSpec:
    """The :class:`TaskSpec` for a registered name or a ``"module:function"`` string."""
    if function in TASKS:
        return TASKS[function]
    if isinstance(function, str) and ":" in function:
        return TaskSpec(function)
    raise ValueError(
        f"unknown sweep function {function!r}; registered: {', '.join(sorted(TASKS))} (or give 'module:function')."
    )


def resolve(target):
    """Import a ``"module:function"`` reference (callables pass through)."""
    if callable(target):
        return target
    module, _, name = target.partition(":")
    try:
        return getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"sweep task {target!r} is not available: {exc}") from exc


def check_trusted(stored: str, named: str | None) -> None:
    """Refuse to run a store's function that the caller did not name (``ValueError``).

    A store is untrusted input: its ``sweep.json`` may name any ``"module:function"``
    (``"os:system"``).  Only a task registered in :data:`TASKS` (the package's own, or one
    the calling program registered) runs by the store's word; any other function runs only
    if the caller names it again (``named``), identical to the store's.
    """
    if stored in TASKS or (named is not None and named == stored):
        return
    shown = repr(stored)[:100]
    raise ValueError(
        f"the sweep store names function {shown}, which is not a registered sweep task "
        f"({', '.join(sorted(TASKS))}); it is not run on the store's word. If you trust it, "
        f"name it yourself: `elastocap sweep {shown} --resume -o STORE` "
        f"(run_sweep({shown}, store=..., resume=True))."
    )


_NAMED_KINDS = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)


def task_parameters(task: TaskSpec) -> tuple[list[str], list[str] | None]:
    """``(required, optional)`` parameter names of ``task``; ``optional`` is None if anything goes.

    Read from the signature of the target and, for a target that passes ``**kwargs`` on,
    of the function it wraps (:attr:`TaskSpec.wraps`, less ``consumes`` and ``exclude``).
    """
    sig = inspect.signature(resolve(task.target))
    params = list(sig.parameters.values())
    required = [p.name for p in params if p.kind in _NAMED_KINDS and p.default is inspect.Parameter.empty]
    optional = [p.name for p in params if p.kind in _NAMED_KINDS and p.default is not inspect.Parameter.empty]
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params):
        if not task.wraps:
            return required, None
        skip = set(task.consumes) | set(task.exclude) | set(required) | set(optional)
        optional += [
            p.name
            for p in inspect.signature(resolve(task.wraps)).parameters.values()
            if p.kind in _NAMED_KINDS and p.name not in skip
        ]
    return required, optional


def task_defaults(task: TaskSpec) -> dict:
    """The default value of each optional parameter of ``task``'s target (for batched tasks:
    what a point of a list that does not give the parameter gets)."""
    return {
        p.name: p.default
        for p in inspect.signature(resolve(task.target)).parameters.values()
        if p.kind in _NAMED_KINDS and p.default is not inspect.Parameter.empty
    }


def check_arguments(function: str, names, task: TaskSpec | None = None) -> None:
    """Refuse (``ValueError``) argument ``names`` that ``function``'s task does not take, or lack.

    Called before a store is created, so that a typo does not fail every point.
    """
    task = get_task(function) if task is None else task
    required, optional = task_parameters(task)
    names = list(names)
    allowed = required + (optional or [])
    unknown = [n for n in names if optional is not None and n not in allowed]
    if unknown:
        raise ValueError(f"sweep {function}: unknown parameter `{unknown[0]}`; allowed: {', '.join(allowed)}.")
    missing = [n for n in required if n not in names]
    if missing:
        raise ValueError(
            f"sweep {function}: parameter `{missing[0]}` is missing (give it with --param, "
            f"--points or --set); allowed: {', '.join(allowed if optional is not None else required)}."
        )


def _accepted(func, kwargs: dict) -> dict:
    """The entries of ``kwargs`` that ``func`` takes as keywords."""
    names = {p.name for p in inspect.signature(func).parameters.values() if p.kind in _NAMED_KINDS}
    return {k: v for k, v in kwargs.items() if k in names}


# --------------------------------------------------------------------------- built-in tasks


def equilibria_task(gamma, hinf, **kwargs) -> dict:
    """All equilibria at ``(gamma, hinf)`` as a flat dict, padded with NaN ('absent').

    ``kwargs`` (e.g. ``adhesion``, ``bending``) go to :func:`elastocap.statics.equilibria`;
    ``flooded`` is 1 where it finds no equilibrium (:func:`elastocap.statics.flooded` of the same
    physics).  The ``equilibria`` sweep runs :func:`equilibria_batched_task`, its batched twin.

    Keys are ``n_equilibria``, ``flooded`` and, for ``k < MAX_BRANCHES`` in
    order of increasing R_M, ``r_m_k, h_m_k, c_k, force_k, stable_k, contact_k, energy_k``
    (``eq:RmTrans``, ``eq:AdhesForce``, ``eq:QSEnergy``).  NaN means the
    equilibrium is absent, never that a computation failed (failures are
    recorded as the point's status and error).
    """
    from elastocap import statics

    eqs = statics.equilibria(gamma, hinf, **kwargs)
    if len(eqs) > MAX_BRANCHES:
        raise RuntimeError(f"{len(eqs)} equilibria at gamma={gamma}, hinf={hinf}; at most {MAX_BRANCHES} expected")
    out = {"n_equilibria": len(eqs), "flooded": float(not eqs)}  # statics.flooded, of the full physics
    nan = math.nan
    for k in range(MAX_BRANCHES):
        e = eqs[k] if k < len(eqs) else None
        out[f"r_m_{k}"] = float(e.r_m) if e else nan
        out[f"h_m_{k}"] = float(e.h_m) if e else nan
        out[f"c_{k}"] = float(e.c) if e else nan
        out[f"force_{k}"] = float(e.force) if e else nan
        out[f"stable_{k}"] = float(bool(e.stable)) if e else nan
        out[f"contact_{k}"] = float(bool(e.contact)) if e else nan
        out[f"energy_{k}"] = float(e.energy) if e else nan
    return out


#: the physics a point of the ``equilibria`` sweep may set (fields of :class:`elastocap.physics.Physics`)
EQUILIBRIA_PHYSICS = ("adhesion", "bending", "edge", "poisson_ratio")


def equilibria_batched_task(gamma, hinf, adhesion=None, bending=None, edge=None, poisson_ratio=None) -> dict:
    """:func:`equilibria_task` for a whole batch: arrays in (one entry per point), arrays out.

    Parameters
    ----------
    gamma, hinf : array_like
        The points' ``(Gamma, H_inf)`` (``eq:DimlessVars``).
    adhesion, bending, edge, poisson_ratio : optional
        The plain-number (and, for ``edge``, string) fields of :class:`elastocap.physics.Physics`,
        each a scalar for the whole batch or an array with one entry per point; None: the default.

    Returns
    -------
    dict of str to numpy.ndarray
        The columns of :func:`equilibria_task` (NaN = absent) and ``error``: ``""``, or why the
        point failed -- an input outside its range (the message of
        :func:`elastocap.statics.equilibria`), or more than :data:`MAX_BRANCHES` equilibria.

    Notes
    -----
    The points of each distinct physics go through :func:`elastocap.statics.equilibria_batch`
    (compiled; per point the arithmetic of :func:`elastocap.statics.equilibria`), ~1 us a point
    on a grid.  Inputs are checked per point, so that a bad point fails alone.
    """
    import numpy as np

    g, g_err = _checked_points("gamma", gamma)
    n = g.size
    h, h_err = _checked_points("hinf", hinf, n)
    error = np.where(g_err != "", g_err, h_err).astype(object)
    out = {"n_equilibria": np.full(n, math.nan), "flooded": np.full(n, math.nan)}
    for k in range(MAX_BRANCHES):
        for key in ("r_m", "h_m", "c", "force", "stable", "contact", "energy"):
            out[f"{key}_{k}"] = np.full(n, math.nan)
    given = {
        name: value
        for name, value in zip(EQUILIBRIA_PHYSICS, (adhesion, bending, edge, poisson_ratio))
        if value is not None
    }
    for shorthands, idx in _physics_groups(given, n):
        _equilibria_group(g, h, shorthands, idx[error[idx] == ""], out, error)
    out["error"] = error
    return out


def _checked_points(name: str, values, n: int | None = None):
    """``(floats, errors)``: ``values`` as a float array of ``n`` points, and per point ``""`` or the
    error :func:`elastocap.statics.equilibria` raises for it (checked per element only if needed)."""
    import numpy as np

    from elastocap.params import check_gamma, check_hinf

    check = {"gamma": check_gamma, "hinf": check_hinf}[name]
    arr = np.atleast_1d(np.asarray(values))
    if n is not None:
        arr = np.broadcast_to(arr, (n,))
    if arr.dtype.kind in "iuf":
        floats = arr.astype(float)
        lo, hi = (0.0, GAMMA_MAX) if name == "gamma" else (HINF_MIN, HINF_MAX)
        with np.errstate(invalid="ignore"):
            bad = ~(np.isfinite(floats) & (floats > 0.0) & (floats >= lo) & (floats <= hi))
    else:
        floats, bad = np.zeros(arr.shape), np.ones(arr.shape, dtype=bool)
    errors = np.full(arr.shape, "", dtype=object)
    for i in np.flatnonzero(bad):
        try:
            floats[i] = check(arr[i].item() if isinstance(arr[i], np.generic) else arr[i])
        except (ValueError, TypeError) as exc:
            floats[i], errors[i] = 1.0, f"{type(exc).__name__}: {exc}"
    return floats, errors


def _physics_groups(given: dict, n: int):
    """Yield ``(shorthands, indices)``: the points of each distinct combination of physics values."""
    import numpy as np

    per_point = {k: np.asarray(v) for k, v in given.items() if np.ndim(v) > 0}
    fixed = {k: v for k, v in given.items() if k not in per_point}
    if not per_point:
        yield fixed, np.arange(n)
        return
    code = np.zeros(n, dtype=np.int64)
    for v in per_point.values():
        v = np.broadcast_to(v, (n,))
        if v.dtype == object:  # tell 0.1 from "0.1": keys with the type
            v = np.array([f"{type(x).__name__}:{x!r}" for x in v])
        values, inverse = np.unique(v, return_inverse=True)
        code = code * len(values) + inverse.ravel()
    _, first, inverse = np.unique(code, return_index=True, return_inverse=True)
    for j, i in enumerate(first):
        point = {k: np.broadcast_to(v, (n,))[i] for k, v in per_point.items()}
        yield (
            fixed | {k: v.item() if isinstance(v, np.generic) else v for k, v in point.items()},
            np.flatnonzero(inverse.ravel() == j),
        )


def _equilibria_group(g, h, shorthands: dict, idx, out: dict, error) -> None:
    """Fill ``out`` at the points ``idx`` that share the physics ``shorthands`` (or their ``error``)."""
    import numpy as np

    from elastocap.statics.grid import equilibria_batch
    from elastocap.statics.solve import statics_physics

    if not idx.size:
        return
    try:
        physics = statics_physics(**shorthands)
    except (ValueError, TypeError) as exc:
        error[idx] = f"{type(exc).__name__}: {exc}"
        return
    res = equilibria_batch(g[idx], h[idx], physics=physics)
    count = res["n_equilibria"].astype(int)
    for i in np.flatnonzero(count > MAX_BRANCHES):
        gamma, hinf = float(g[idx[i]]), float(h[idx[i]])
        error[idx[i]] = (
            f"RuntimeError: {count[i]} equilibria at gamma={gamma!r}, hinf={hinf!r}; at most {MAX_BRANCHES} expected"
        )
    out["n_equilibria"][idx] = count
    out["flooded"][idx] = res["flooded"]
    for k in range(MAX_BRANCHES):
        absent = ~res[f"present_{k}"]
        for key in ("r_m", "h_m", "c", "force", "stable", "contact", "energy"):
            column = res[f"{key}_{k}"].astype(float)
            column[absent] = math.nan
            out[f"{key}_{k}"][idx] = column


#: time series of :class:`elastocap.dynamics.Result` summarised by their last value
SIMULATE_FINAL = ("force", "r_m", "h_m", "h_min", "h_center")
#: solver counters copied from ``Result.stats``
SIMULATE_STATS = ("nsteps", "nfev", "njev", "nlu")


def simulate_task(gamma, hinf, t_end, **kwargs) -> dict:
    """Run :func:`elastocap.dynamics.simulate` (``eq:PDE``) and summarise the final state.

    All arguments are passed to ``simulate``.  Returns the last values of
    ``force, r_m, h_m, h_min, h_center``, ``t_final`` (where the run stopped),
    ``volume_error`` (largest absolute value over the run), ``run_status`` and
    ``message`` (strings), ``success`` (1/0), the solver counters and
    ``wall_time``.  An integrator failure or flooding is a status, not an error.
    """
    from elastocap import dynamics

    t0 = time.perf_counter()
    res = dynamics.simulate(gamma, hinf, t_end, **kwargs)
    wall = time.perf_counter() - t0
    out = {k: float(getattr(res, k)[-1]) for k in SIMULATE_FINAL}
    out["t_final"] = float(res.t[-1])
    vol = [abs(float(v)) for v in res.volume_error if math.isfinite(v)]
    out["volume_error"] = max(vol) if vol else math.nan
    out["run_status"] = str(res.status)
    out["message"] = str(res.message)
    out["success"] = float(bool(res.success))
    for k in SIMULATE_STATS:
        out[k] = float(res.stats.get(k, math.nan))
    out["wall_time"] = wall
    return out


def detachment_task(gamma, hinf, **kwargs) -> dict:
    """Optimal quasi-static detachment from the contacting state at ``(gamma, hinf)``.

    Calls :func:`elastocap.detachment.optimal_detachment` (with ``kwargs``, e.g. ``n_scan``) and returns the work
    of separation ``eq:Wadh`` of the optimal peel-then-yank path and of a
    straight yank, the relative saving, the optimal ``delta_gamma`` and where
    contact is lost.  A start without a stable contacting equilibrium raises
    (recorded as the point's error).
    """
    from elastocap import detachment

    opt = detachment.optimal_detachment(gamma, hinf, **kwargs)
    return {
        "work": float(opt.work),
        "yank_work": float(opt.yank_work),
        "saving_vs_yank": float(opt.saving_vs_yank),
        "delta_gamma": float(opt.delta_gamma),
        "contact_loss_gamma": float(opt.contact_loss.gamma),
        "contact_loss_kind": str(opt.contact_loss.kind),
        "plateau": float(bool(opt.plateau)),
        "path_status": str(opt.path.status),
    }


def selftest_task(x, y=0.0, sleep=0.0, crash=False) -> dict:
    """``x + y``, ``x * y`` and ``sin(x)``; raises ``ValueError`` for ``x < 0``.

    Sleeps ``sleep`` seconds first.  ``crash=True`` kills the worker process
    (``os._exit``) to check that a lost batch is recorded and the sweep goes on.  If the environment variable
    ``ELASTOCAP_SELFTEST_LOG`` names a file, one line ``x y pid`` is appended
    per finished call (used to count executions across a kill and resume).
    """
    if sleep:
        time.sleep(float(sleep))
    if crash:
        os._exit(3)
    if x < 0:
        raise ValueError(f"selftest fails on purpose for x < 0 (x={x!r})")
    log = os.environ.get(SELFTEST_LOG_ENV)
    if log:
        fd = os.open(log, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, f"{x!r} {y!r} {os.getpid()}\n".encode())
        finally:
            os.close(fd)
    return {"sum": x + y, "product": x * y, "sin_x": math.sin(x)}


def selftest_batched_task(x, y=0.0, sleep=0.0, fail_batch=False) -> dict:
    """:func:`selftest_task` on arrays: ``x``, ``y`` hold one entry per point of the batch.

    Returns arrays ``sum, product, sin_x`` and ``error`` (``""``, or why the point failed:
    ``x < 0``).  Sleeps ``sleep`` seconds per call.  ``fail_batch=True`` makes a call with more
    than one point raise, as a vectorised solver might on one bad point: the engine then runs
    each point alone.
    """
    import numpy as np

    x = np.asarray(x, dtype=float)
    y = np.broadcast_to(np.asarray(y, dtype=float), x.shape)
    if sleep:
        time.sleep(float(sleep))
    if fail_batch and x.size > 1:
        raise RuntimeError("selftest_batched fails on purpose for batches of more than one point")
    error = np.where(x < 0, "ValueError: selftest fails on purpose for x < 0", "")
    return {"sum": x + y, "product": x * y, "sin_x": np.sin(x), "error": error}
