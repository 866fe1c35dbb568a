"""Compare the numbers every figure draws between two source trees (e.g. ``main`` and a branch).

    python tests/compare_figure_data.py OTHER_SRC [--quick] [--jobs N] [--only 2a,9b]

For each source tree (``OTHER_SRC``, e.g. a checkout's ``src`` directory, and this one) a fresh
interpreter computes every figure's runs (on ``--jobs`` processes) and then its data (the
``data_NAME`` of :mod:`elastocap.paperdata`, found through the figure registry where there is
one, else through the ``FIGURE_DATA`` table of earlier versions), flattens it into numeric leaves
(dataclass fields, dict items, DataFrame columns, arrays; strings and flags compared exactly),
and the two are compared leaf by leaf: the largest relative difference of each figure's numbers,
the leaves found on one side only (a field added or renamed), and the leaves that differ by
more than ``1e-12`` relative (the solvers' wall times, :data:`VOLATILE`, are left out).  Where a figure's data only changed shape (figure 9b's runs now sit
under ``runs``), :data:`MOVED` maps the old leaf path onto the new one.  Exit status 0 when every
common leaf agrees to 1e-12.
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
#: old leaf-path prefix -> new one, per figure (data that moved without changing)
MOVED = {"9b": ("", "runs/")}
#: relative tolerance of "equal" numbers
RTOL = 1e-12
#: leaves that differ between any two runs (the solver statistics' wall times), left out
VOLATILE = ("wall_time",)

COMPUTE = r"""
import dataclasses, json, pickle, sys
import numpy as np
names, quick, jobs, out = json.loads(sys.argv[1]), sys.argv[2] == "1", int(sys.argv[3]), sys.argv[4]
from elastocap._cache import Memo, using
from elastocap._parallel import Task, compute_spec, run_tasks
try:
    from elastocap.figures.registry import FIGURES
    def data_of(n): return FIGURES[n].data_function(), FIGURES[n].parameters(quick), FIGURES[n].units(quick)
except ImportError:  # before the registry
    from elastocap.figures import QUICK_OPTIONS
    from elastocap.paperdata import figure_units, _function
    def data_of(n):
        params = dict(QUICK_OPTIONS.get(n, {})) if quick else {}
        return _function(n, "data"), params, figure_units(n, **params)

def leaves(x, path=""):
    import pandas as pd
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        for f in dataclasses.fields(x):
            yield from leaves(getattr(x, f.name), f"{path}{f.name}/")
    elif isinstance(x, pd.DataFrame):
        for c in x.columns:
            yield from leaves(x[c].to_numpy(), f"{path}{c}/")
    elif isinstance(x, dict):
        for k, v in x.items():
            yield from leaves(v, f"{path}{k}/")
    elif isinstance(x, (list, tuple)) and not all(isinstance(v, (int, float, bool, np.number)) for v in x):
        for k, v in enumerate(x):
            yield from leaves(v, f"{path}{k}/")
    elif isinstance(x, (str, bool, type(None))):
        yield path, x
    elif isinstance(x, (int, float, np.number, list, tuple, np.ndarray)):
        a = np.asarray(x)
        yield path, (a.astype(float) if a.dtype.kind in "iufb" else a.astype(str))
    elif hasattr(x, "__dict__"):
        for k, v in vars(x).items():
            if not k.startswith("_"):
                yield from leaves(v, f"{path}{k}/")
    else:
        yield path, repr(x)

memo = Memo()
plan = {n: data_of(n) for n in names}
specs = list(dict.fromkeys(s for _, _, units in plan.values() for s in units))
run_tasks([Task(s, compute_spec, (s,)) for s in specs], jobs=jobs, memo=memo)
result = {}
with using(memo):
    for n, (fn, params, _) in plan.items():
        try:
            result[n] = dict(leaves(fn(**params)))
        except Exception as exc:
            result[n] = {"<error>": f"{type(exc).__name__}: {exc}"}
with open(out, "wb") as fh:
    pickle.dump(result, fh)
"""


def compute(src: str, names, quick: bool, jobs: int) -> dict:
    """``{figure: {leaf path: value}}`` of the figures ``names`` computed with the package in ``src``."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "data.pkl")
        env = {**os.environ, "PYTHONPATH": src}
        subprocess.run(
            [sys.executable, "-c", COMPUTE, json.dumps(list(names)), "1" if quick else "0", str(jobs), out],
            check=True,
            env=env,
            cwd=tmp,
        )
        with open(out, "rb") as fh:
            return pickle.load(fh)


def relative_difference(a, b) -> float:
    """Largest ``|a - b| / max(|a|, |b|)`` of two numeric arrays (inf if shapes differ; NaN = NaN)."""
    import numpy as np

    if isinstance(a, str) or isinstance(b, str) or a is None or b is None or isinstance(a, bool):
        return 0.0 if a == b else float("inf")
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        return float("inf")
    if a.dtype.kind not in "fc" or b.dtype.kind not in "fc":
        return 0.0 if np.array_equal(a, b) else float("inf")
    both_nan = np.isnan(a) & np.isnan(b)
    scale = np.maximum(np.abs(a), np.abs(b))
    with np.errstate(invalid="ignore", divide="ignore"):
        d = np.where(both_nan | (a == b), 0.0, np.abs(a - b) / np.where(scale > 0, scale, 1.0))
    return float(np.max(d, initial=0.0))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("other", help="the other source tree (a directory holding the elastocap package)")
    ap.add_argument("--quick", action="store_true", help="the quick versions of the figures")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--only", default=None, help="comma-separated figure names")
    args = ap.parse_args(argv)
    here = os.path.join(os.path.dirname(HERE), "src")
    sys.path.insert(0, here)
    from elastocap.figures.registry import FIGURES

    names = args.only.split(",") if args.only else list(FIGURES)
    old, new = compute(args.other, names, args.quick, args.jobs), compute(here, names, args.quick, args.jobs)
    failed = False
    print(f"{'figure':12s} {'leaves':>6s} {'max rel. diff':>14s}  only before / only now")
    for name in names:
        a, b = old.get(name, {}), new.get(name, {})
        before, after = MOVED.get(name, ("", ""))
        mapped = {after + p[len(before) :] if p.startswith(before) else p: v for p, v in a.items()}
        common = sorted(p for p in set(mapped) & set(b) if not any(v in p for v in VOLATILE))
        worst = max((relative_difference(mapped[p], b[p]) for p in common), default=0.0)
        only_old, only_new = sorted(set(mapped) - set(b)), sorted(set(b) - set(mapped))
        bad = [p for p in common if relative_difference(mapped[p], b[p]) > RTOL]
        failed |= bool(bad) or "<error>" in b or "<error>" in mapped
        print(f"{name:12s} {len(common):6d} {worst:14.1e}  {', '.join(only_old) or '-'} / {', '.join(only_new) or '-'}")
        for p in bad[:5]:
            print(f"    differs: {p}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
