"""``elastocap sweep``: run a task over a parameter grid into a crash-safe store."""

from __future__ import annotations

import json
import math

from . import UsageError
from ._common import bounded_int, print_json

HELP = "run a function over a parameter grid (local processes or a Dask cluster)"

EPILOG = """\
parameter syntax (--param NAME=SPEC, repeat for each grid axis; the grid is their product):
  gamma=logspace:0:4:50    50 values 10^0 .. 10^4         hinf=linspace:1:20:40  40 values 1 .. 20
  gamma=1,10,100           explicit values                n=arange:0:10:2        0, 2, 4, 6, 8
--set NAME=VALUE passes a fixed argument to every call (e.g. --set t_end=1000).
--points FILE.json runs an explicit list of parameter dicts instead of a grid.

examples:
  elastocap sweep equilibria --param gamma=logspace:0:4:50 --param hinf=linspace:1:20:40 -o eq.sweep
  elastocap sweep equilibria --param gamma=1,10 --param hinf=5 --set adhesion=0.1 -o w.sweep
  elastocap sweep --resume -o eq.sweep                      # continue after a crash or kill
  elastocap sweep mymodule:f --resume -o my.sweep           # a store of a module:function runs only if named
  elastocap sweep simulate --param gamma=1,10 --param hinf=5 --set t_end=100 -o dyn.sweep \\
      --scheduler tcp://10.0.0.1:8786                       # on a running dask cluster
A task takes the parameters of the function it runs (refused before the store is created
otherwise). --resume runs a registered task, or a module:function only when named again here.
A store holding a symbolic link (or a device, a mount point) is refused, nothing touched.
Load the result with elastocap.sweep.load_sweep(STORE) (an xarray.Dataset).
"""

EXIT_1 = "the store holds failed or pending points (also those kept from earlier runs)"


def register(subparsers) -> None:
    import argparse

    from ..sweep.limits import MAX_LOCAL_WORKERS, MAX_POINTS
    from ..sweep.tasks import TASKS

    names = ", ".join(f"{k} ({v.doc})" if v.doc else k for k, v in TASKS.items())
    p = subparsers.add_parser(
        "sweep", help=HELP, description=HELP, epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument(
        "function",
        nargs="?",
        help=f"task: {names}; or module:function (optional with --resume, required there to resume a module:function)",
    )
    p.add_argument("--param", action="append", default=[], metavar="NAME=SPEC", help="a grid axis (see below)")
    p.add_argument(
        "--set", action="append", default=[], metavar="NAME=VALUE", dest="fixed", help="fixed argument for every call"
    )
    p.add_argument("--points", metavar="FILE", help="JSON file with a list of parameter dicts")
    p.add_argument("-o", "--output", required=True, metavar="STORE", help="store directory")
    p.add_argument(
        "--workers",
        type=bounded_int("workers", 1, MAX_LOCAL_WORKERS),
        help="local worker processes (default: CPU count)",
    )
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="address of a running dask scheduler")
    p.add_argument(
        "--batch-size", type=bounded_int("batch-size", 1, MAX_POINTS), help="points per dask task (default: the task's)"
    )
    p.add_argument("--resume", action="store_true", help="continue the sweep in STORE; finished points are kept")
    p.add_argument("--retry-failed", action="store_true", help="with --resume, rerun failed points")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.set_defaults(func=run)


def _parse(args):
    from ..sweep.spec import parse_param, parse_value

    grid = None
    if args.param:
        grid = {}
        for text in args.param:
            name, values = parse_param(text)
            if name in grid:
                raise UsageError(f"`--param {name}` is given twice; give each grid axis once.")
            grid[name] = values
    fixed = {}
    for text in args.fixed:
        name, sep, value = text.partition("=")
        if not sep or not name.strip().isidentifier():
            raise UsageError(f"`--set` must look like NAME=VALUE, got {text!r}.")
        if name.strip() in fixed:
            raise UsageError(f"`--set {name.strip()}` is given twice; give each fixed argument once.")
        fixed[name.strip()] = parse_value(value)
    points = _read_points(args.points) if args.points else None
    if grid is not None and points is not None:
        raise UsageError("give either --param axes or --points, not both.")
    if args.function and grid is None and points is None and not args.resume:
        raise UsageError("give the grid with --param NAME=SPEC (or --points FILE).")
    if not args.function and not args.resume:
        raise UsageError("FUNCTION is required unless --resume is given.")
    if args.retry_failed and not args.resume:
        raise UsageError("--retry-failed needs --resume.")
    return grid, points, fixed


def _no_constant(name):
    raise ValueError(f"{name} is not a JSON number")


def _read_points(file: str) -> list:
    """The parameter dicts of a ``--points`` JSON file (``UsageError`` naming ``--points`` otherwise)."""
    what = f"`--points` {file!r}"
    try:
        with open(file, encoding="utf-8") as fh:
            points = json.load(fh, parse_constant=_no_constant)
    except OSError as exc:
        raise UsageError(f"{what}: {exc.strerror or exc}") from None
    except RecursionError:
        raise UsageError(f"{what} is nested too deeply; it must be a JSON list of parameter dicts.") from None
    except ValueError as exc:  # UnicodeDecodeError included
        raise UsageError(f"{what} is not a JSON list of parameter dicts: {exc}") from None
    if not isinstance(points, list) or not points or not all(isinstance(p, dict) for p in points):
        raise UsageError(f"{what} must hold a non-empty JSON list of parameter dicts, got {type(points).__name__}.")
    for p in points:
        bad = [v for v in p.values() if isinstance(v, (list, dict)) or v is None]
        if bad:
            raise UsageError(f"{what}: parameter values must be numbers, booleans or strings, got {bad[0]!r:.60}.")
    return points


def run(args) -> int:
    grid, points, fixed = _parse(args)
    from ..sweep import run_sweep

    report = run_sweep(
        args.function,
        grid=grid,
        points=points,
        fixed=fixed or None,
        store=args.output,
        workers=args.workers,
        scheduler=args.scheduler,
        resume=args.resume,
        retry_failed=args.retry_failed,
        batch_size=args.batch_size,
        progress=False if args.no_progress else None,
    )
    d = report.to_dict()
    if not d["n_run"] or not math.isfinite(d["rate"]):  # nothing ran (--resume on a finished store)
        d["rate"] = None
    if args.json:
        print_json(d, indent=1)
    else:
        rows = [
            ("store", d["store"]),
            ("function", d["function"]),
            ("scheduler", d["scheduler"]),
            ("workers", d["workers"]),
            ("points", d["n_total"]),
            ("run now", d["n_run"]),
            ("failed", d["n_failed"]),
            ("already done", d["n_skipped"]),
            ("failed in store", d["n_failed_total"]),
            ("damaged", d["n_damaged"]),
            ("pending", d["n_pending"]),
            ("batches", d["n_batches"]),
            ("elapsed [s]", f"{d['elapsed']:.3f}"),
            ("start-up [s]", f"{d['startup']:.3f}"),
            ("tasks/s", "- (nothing to run)" if d["rate"] is None else f"{d['rate']:.1f}"),
        ]
        width = max(len(k) for k, _ in rows)
        for k, v in rows:
            print(f"{k:<{width}}  {v}")
    return 0 if report.complete else 1
