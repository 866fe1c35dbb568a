"""Parameter sweeps on local worker processes or a Dask cluster (issue 7).

>>> from elastocap.sweep import run_sweep, load_sweep          # doctest: +SKIP
>>> run_sweep("equilibria", grid={"gamma": [1, 10, 100], "hinf": [2, 5, 8]},
...           store="eq.sweep", workers=2)                     # doctest: +SKIP
>>> ds = load_sweep("eq.sweep")                                # doctest: +SKIP

* :mod:`~elastocap.sweep.spec` -- grid / list of points, task ids, ``--param`` syntax;
* :mod:`~elastocap.sweep.tasks` -- the task registry (``equilibria``, ``simulate``, ...);
* :mod:`~elastocap.sweep.store` -- crash-safe NetCDF shards plus a JSONL manifest;
* :mod:`~elastocap.sweep.engine` -- execution with dask.distributed (``as_completed``);
* :mod:`~elastocap.sweep.load` -- the store as one :class:`xarray.Dataset`.
"""

from __future__ import annotations

from .engine import SweepReport, run_sweep
from .load import load_sweep
from .spec import SweepSpec, parse_param, point_id
from .tasks import TASKS, TaskSpec, register_task

__all__ = ["run_sweep", "load_sweep", "SweepReport", "SweepSpec", "parse_param", "point_id",
           "TASKS", "TaskSpec", "register_task"]
