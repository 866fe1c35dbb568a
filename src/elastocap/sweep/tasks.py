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
    ``eq:QSEnergy``) via :func:`elastocap.statics.equilibria`.
``simulate``
    A summary of one dynamic run, :func:`elastocap.dynamics.simulate`.
``detachment``
    The optimal quasi-static detachment (``eq:Wadh``) from a contacting
    state, :func:`elastocap.detachment.optimal_detachment`.
``selftest``
    Cheap arithmetic that can sleep, fail on purpose and log its calls;
    used to check a cluster set-up and by the test-suite.
"""

from __future__ import annotations

import importlib
import math
import os
import time
from dataclasses import dataclass, field

__all__ = ["TaskSpec", "TASKS", "register_task", "get_task", "resolve", "equilibria_task",
           "simulate_task", "detachment_task", "selftest_task", "MAX_BRANCHES", "ABSENT_NOTE"]

#: the number of equilibria reported per point (at most 3 coexist, see the folds of ``eq:RmTrans``)
MAX_BRANCHES = 3
#: how padding is documented in every dataset
ABSENT_NOTE = "NaN = absent: fewer equilibria exist at this point than this branch index"
#: environment variable naming the file ``selftest`` appends one line per call to
SELFTEST_LOG_ENV = "ELASTOCAP_SELFTEST_LOG"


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
    """

    target: object
    batch_size: int = 1
    outputs: dict = field(default_factory=dict)
    doc: str = ""


def _branch_outputs():
    out = {"n_equilibria": "number of equilibria at (gamma, hinf)",
           "flooded": "1 if the clamp floods (no equilibrium meniscus), else 0"}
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


TASKS: dict[str, TaskSpec] = {
    "equilibria": TaskSpec("elastocap.sweep.tasks:equilibria_task", batch_size=200,
                           outputs=_branch_outputs(),
                           doc="all static equilibria at (gamma, hinf)"),
    "simulate": TaskSpec("elastocap.sweep.tasks:simulate_task", batch_size=1,
                         outputs={"force": "final adhesion force F (eq:AdhesForce)",
                                  "r_m": "final meniscus radius R_M", "h_m": "final meniscus height H_M",
                                  "h_min": "final minimum film thickness", "h_center": "final H(0)",
                                  "t_final": "time the run stopped", "volume_error": "max |volume error|",
                                  "run_status": "completed, flooded, detached or failed",
                                  "message": "why the run stopped", "success": "1 unless the integrator failed",
                                  "nsteps": "BDF steps", "nfev": "residual evaluations",
                                  "njev": "Jacobian evaluations", "nlu": "LU factorisations",
                                  "wall_time": "run time on the worker [s]"},
                         doc="one dynamic run (gamma, hinf, t_end, ...), summarised"),
    "detachment": TaskSpec("elastocap.sweep.tasks:detachment_task", batch_size=4,
                           outputs={"work": "work of separation W (eq:Wadh) of the optimal peel-then-yank",
                                    "yank_work": "work of separation of a straight yank",
                                    "saving_vs_yank": "(W_yank - W) / W_yank",
                                    "delta_gamma": "optimal decrease of Gamma before the pull",
                                    "contact_loss_gamma": "Gamma at which contact is lost at fixed H_inf",
                                    "contact_loss_kind": "fold (snap off) or onset (C -> 0 continuously)",
                                    "plateau": "1 if W is flat beyond the contact-loss point",
                                    "path_status": "status of the optimal quasi-static path"},
                           doc="optimal quasi-static detachment from a contacting state (gamma, hinf)"),
    "selftest": TaskSpec("elastocap.sweep.tasks:selftest_task", batch_size=1,
                         outputs={"sum": "x + y", "product": "x * y", "sin_x": "sin(x)"},
                         doc="cheap arithmetic for checking a cluster (fails for x < 0)"),
}


def register_task(name: str, target, *, batch_size: int = 1, outputs: dict | None = None,
                  doc: str = "") -> TaskSpec:
    """Register (or replace) task ``name``; returns its :class:`TaskSpec`.

    ``target`` is ``"module:function"`` or a callable.  Callables registered
    at run time reach the workers by pickling, so prefer the string form.
    """
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"task `name` must be an identifier, got {name!r}.")
    if not (callable(target) or (isinstance(target, str) and ":" in target)):
        raise ValueError(f"task `target` must be 'module:function' or a callable, got {target!r}.")
    if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
        raise ValueError(f"`batch_size` must be a positive integer, got {batch_size!r}.")
    spec = TaskSpec(target, batch_size, dict(outputs or {}), doc)
    TASKS[name] = spec
    return spec


def get_task(function: str) -> TaskSpec:
    """The :class:`TaskSpec` for a registered name or a ``"module:function"`` string."""
    if function in TASKS:
        return TASKS[function]
    if isinstance(function, str) and ":" in function:
        return TaskSpec(function)
    raise ValueError(f"unknown sweep function {function!r}; registered: {', '.join(sorted(TASKS))} "
                     "(or give 'module:function').")


def resolve(target):
    """Import a ``"module:function"`` reference (callables pass through)."""
    if callable(target):
        return target
    module, _, name = target.partition(":")
    try:
        return getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"sweep task {target!r} is not available: {exc}") from exc


# --------------------------------------------------------------------------- built-in tasks

def equilibria_task(gamma, hinf) -> dict:
    """All equilibria at ``(gamma, hinf)`` as a flat dict, padded with NaN ('absent').

    Keys are ``n_equilibria``, ``flooded`` and, for ``k < MAX_BRANCHES`` in
    order of increasing R_M, ``r_m_k, h_m_k, c_k, force_k, stable_k, contact_k, energy_k``
    (``eq:RmTrans``, ``eq:AdhesForce``, ``eq:QSEnergy``).  NaN means the
    equilibrium is absent, never that a computation failed (failures are
    recorded as the point's status and error).
    """
    from elastocap import statics

    eqs = statics.equilibria(gamma, hinf)
    if len(eqs) > MAX_BRANCHES:
        raise RuntimeError(f"{len(eqs)} equilibria at gamma={gamma}, hinf={hinf}; at most {MAX_BRANCHES} expected")
    out = {"n_equilibria": len(eqs), "flooded": float(bool(statics.flooded(gamma, hinf)))}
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


def detachment_task(gamma, hinf) -> dict:
    """Optimal quasi-static detachment from the contacting state at ``(gamma, hinf)``.

    Calls :func:`elastocap.detachment.optimal_detachment` and returns the work
    of separation ``eq:Wadh`` of the optimal peel-then-yank path and of a
    straight yank, the relative saving, the optimal ``delta_gamma`` and where
    contact is lost.  A start without a stable contacting equilibrium raises
    (recorded as the point's error).
    """
    from elastocap import detachment

    opt = detachment.optimal_detachment(gamma, hinf)
    return {"work": float(opt.work), "yank_work": float(opt.yank_work),
            "saving_vs_yank": float(opt.saving_vs_yank), "delta_gamma": float(opt.delta_gamma),
            "contact_loss_gamma": float(opt.contact_loss.gamma), "contact_loss_kind": str(opt.contact_loss.kind),
            "plateau": float(bool(opt.plateau)), "path_status": str(opt.path.status)}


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
