"""Parameter sweeps on local worker processes or a Dask cluster.

>>> from elastocap.sweep import run_sweep, load_sweep          # doctest: +SKIP
>>> run_sweep("equilibria", grid={"gamma": [1, 10, 100], "hinf": [2, 5, 8]},
...           store="eq.sweep", workers=2)                     # doctest: +SKIP
>>> ds = load_sweep("eq.sweep")                                # doctest: +SKIP

* :mod:`~elastocap.sweep.spec` -- grid / list of points, task ids, ``--param`` syntax;
* :mod:`~elastocap.sweep.tasks` -- the task registry (``equilibria``, ``simulate``, ...), each
  task's parameters, which functions a resumed store may run;
* :mod:`~elastocap.sweep.store` -- crash-safe NetCDF shards plus a JSONL manifest, damage detected;
* :mod:`~elastocap.sweep.records` -- reading what a store holds without trusting it;
* :mod:`~elastocap.sweep.fs` -- file operations that never follow a link out of the store;
* :mod:`~elastocap.sweep.engine` -- streamed execution with dask.distributed;
* :mod:`~elastocap.sweep.worker` -- what runs on a worker (point by point, or a batch as arrays);
* :mod:`~elastocap.sweep.cluster` -- the local cluster or a scheduler, and Ctrl-C;
* :mod:`~elastocap.sweep.load` -- the store as one :class:`xarray.Dataset`.
"""

from __future__ import annotations

from .._lazy import lazy_exports

_LAZY = {
    "run_sweep": "engine",
    "SweepReport": "engine",
    "load_sweep": "load",
    "SweepSpec": "spec",
    "parse_param": "spec",
    "point_id": "spec",
    "TASKS": "tasks",
    "TaskSpec": "tasks",
    "register_task": "tasks",
}

__all__ = list(_LAZY)

__getattr__, __dir__ = lazy_exports(__name__, globals(), _LAZY)
