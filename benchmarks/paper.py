"""The main job and its parts: ``elastocap paper`` full, ``--quick``, ``--only NAME``, the dynamic yank.

Each paper case runs ``python -m elastocap paper`` in a fresh interpreter (as a user meets it,
default ``--jobs`` = CPU count) into a temporary directory, and the table prints the median
wall time over ``--repeat`` runs with the accuracy beside it: how many claims agree with the
paper and how many figures were drawn.  The dynamic yank (Gamma = 100, H_inf^0 = 5, the nine
rates of `fig:DynamicEnergy` b) runs in one process (serial) and on ``--jobs`` processes; its
second table lists W for each rate beside the value before the coarse-mesh lift-off
(``elastocap.detachment.dynamic``), the gap to the quasi-static yank, H* and the solver steps.

Run: ``python benchmarks/paper.py [--repeat 3] [--cases full,quick,only,yank,explorer] [--jobs N]``
("full" and "quick" are the figures and claims, ``--no-explorer``; "explorer" the whole default
jobs with ``explorer.html``, one run each; "cold" the whole default job in a fresh copy of the
source, numba compiling its kernels, then warm; "stages" the task seconds of the whole job by
stage; "costs" the CPU seconds of every run, serially, behind ``elastocap.paper.RUN_COSTS``).

Measured 2026-12-18, 14:48-15:07, after the workers' preparation (``elastocap._paper_workers``),
the explorer's batched sheet profiles and its page parts as tasks, and the statics' cold-cache rule:
each version in a fresh copy of the source (``git archive``, so numba's cache starts empty: "cold"),
then twice again in that copy ("warm"), the two versions alternately, with ``python -m elastocap
paper -o DIR`` (default jobs, explorer.html); the 1-minute load rose from 3.7 to 12 while they ran
(other engineers' jobs), so the wall times say little and even the CPU of a run varies by ~10 %
with the load::

    case (CPU = all processes)          before (301b253): wall   CPU     after: wall   CPU     load
    paper -o DIR, fresh copy (cold)                156.2 s  152.8 s         229.5 s  114.5 s  3.7-6.0
    the same again (warm), run 1                   166.9 s   84.1 s         163.5 s   82.1 s  6.0-10.2
    the same again (warm), run 2                   147.2 s   85.2 s         154.3 s   94.4 s  10.2-12.4
    elastocap explore (3 runs)                     16.8-27.9 s 14.3-15.0 s  18.0-26.6 s 14.7-15.9 s  12-15
    again at 15:22, warm trees (before: its copy, which had compiled the statics kernels; after: this
    worktree), alternately:
    paper -o DIR (warm)                             41.9 s   79.9 s          43.3 s   79.1 s  2.9-3.5
    paper -o DIR (warm), load rising                136.4 s  97.4 s         101.5 s   88.7 s  2.4-7.2
    elastocap explore (3 runs, medians)             30.8 s   20.7 s          25.7 s   15.8 s  3.7-5.9

So the gain is the cold job's (~38 s of CPU); warm, the main job's CPU is the same within the noise
(the preparation before the fork saves what it costs the main process at best), the explorer's
~5 s of CPU less.

The 18 PNG files are byte for byte those of before, the claims table the same and the explorer's
JSON payload identical (cold and warm).  What changed, measured stage by stage (CPU, one process,
load 3-5):

* **cold**: both workers compiled the dynamics kernels side by side at their first run (~16 s of CPU
  each) and then, under the statics' ski-rental, the sheet's statics kernels (~17 s each; the
  account assumed their loading, 50 ms): now one task compiles the dynamics while the other worker
  computes the statics runs, and the statics stay in Python without cached kernels (their results
  are the same): 152.8 -> 114.5 s CPU.
* **warm, the same copy**: the statics kernels were never compiled there, so the explorer's sheet
  tables are built in Python (1.6 s each against 0.6 s compiled); in a tree whose cache holds them
  (any where the tests ran) ``elastocap explore`` went 14.2 -> 11.6-12.0 s CPU and 27.6 s (load 5.5) ->
  6.4-7.2 s wall (load 3): each sheet table 1.3 -> 0.6 s (its node profiles at once), Bokeh's plots and the
  presets (1.9 s) on a worker beside the tables instead of after them.
* **before the fork** the job imports what every worker imports (~2 s) and loads the dynamics
  kernels, compiling the two numba does not cache (``dynamics.bending_kernels.gap_boundary`` and
  ``load_boundary``, ~1.3 s in every process that runs the sheet): once instead of once per worker.
* figures: 11.4 s of CPU to draw the 18 PNGs (savefig; 9d 1.8 s, 6d 1.3 s), of which constrained
  layout ~45 % and mathtext parsing of tick labels ~25 %; 110 dpi instead of 160 saves 5 %,
  ``bbox_inches="tight"`` costs 22 %: left as they are (the images would change).

Measured 2026-12-18 on the shared 2-core machine under heavy load from other engineers' jobs
(1-minute load 10-13: wall times are 3-4 times the CPU and vary with the load, so compare the
CPU).  "before" is version 0.2 (e93d4a3), "after" this version (the explorer's W = 0 tables from
the statics' structure), the whole default job ``elastocap paper -o DIR`` with ``explorer.html``,
warm, the two versions run alternately, two runs each (mean)::

    case                                   before: wall   CPU       after: wall   CPU      load
    paper -o DIR (warm)                          454 s    128.0 s         359 s    93.3 s   11-13
    paper -o DIR, fresh copy (cold)              139 s    111.7 s (load 4.6)  376 s   113.4 s (load 10.6)
    the same again in that copy (warm)             --       --            274 s    90.6 s   10.6

    task seconds by stage (wall, in the workers)   before (load 11)      after (load 13)
    runs (solvers)                                 49-51 %               74 %
    figures (matplotlib, 160-dpi PNGs)             14 %                  18-19 %
    explorer (landscapes, runs, page)              34-36 %               7-8 %
      of which the W = 0 landscape, one task       246-287 s             3.3-3.4 s
    main process before the first task (imports and plan)                7.2 s (load 13)

Measured again 2026-12-18 (``--cases stages``, one run, load 3.6, after the sheet's adhesion-test
map joined the job): the whole default job ``elastocap paper -o DIR`` with ``explorer.html`` took
313.9 s wall and 271.9 s CPU (all processes), 13/15 claims agree, 18/18 figures, exit 0.  Task
seconds by stage (wall in the workers, so loaded by the other engineers' jobs; the per-stage CPU
is not recorded by the job's log): the adhesion-test map 450.0 s (73 %), the experiment
protocols 41.2 s, the load tests 35.3 s, figures 35.2 s, dynamic yanks 29.4 s, contacting
approaches 5.7 s, the explorer's landscapes 5.4 s and page 3.8 s (its runs 0.7 s), the rest
below 3 s each; the main process before the first task 3.0 s.  The job's CPU is now set by the
adhesion-test map, far from the target (<= 35 s).

CPU of the runs alone, one process after another (``--cases costs``, full job): 58 s, of which the
adhesion tests of 9d 16.4 s, the dynamic yanks 11.4 s, the protocols of 6d 8.5 s, the contacting
approaches 5.1 s; the explorer's four landscapes 2.6 s and its two runs 1.0 s.  The W = 0
landscape was the longest single task of the job (37 s quiet) and set its wall time under load;
now the runs do, and what is left of the CPU is the solvers' (three quarters) and matplotlib's
(a fifth).

Measured on the shared 2-core machine, 2026-12-15 (later the same day, after the film physics,
figure 6d, the adhesion test at its own Gamma and the explorer's adaptive W = 0 rows were
added: 18 figures and 14 claims instead of 17 and 13), with other engineers' jobs running (the
load column: 1-minute load average after the case; CPU is what the job itself used, all
processes, and does not depend on the load).  "before" is commit c87cd25 (one process, no
memo, one 320-cell run per yank rate), measured once: the full job at load 0.3, the others
at load ~4::

    case                            before: wall   CPU     now: wall   CPU     load  accuracy
    ---------------------------------------------------------------------------------------------------
    paper (full, no explorer)             357 s   343 s       43.6 s   48.6 s   2.7   14/14 claims, 18/18 figures
    paper (full) + explorer.html           --      --         80.7 s   87.6 s   3.5   14/14 claims, 18/18 figures
    paper --quick (no explorer)            85 s    82 s       27.4 s   30.6 s   3.2   14/14 claims, 18/18 figures
    paper --quick + explorer.html          --      --         92.9 s   69.7 s   3.7   14/14 claims, 18/18 figures
    dynamic yank, 9 rates (serial)        227 s     --         7.5 s    8.6 s   3.2   W: second table

    the same with nothing else running (load: the job's own two workers):
    paper (full, no explorer)                                 35.2 s   45.1 s   2.4   14/14 claims, 18/18 figures
    paper (full) + explorer.html                              52.1 s   66.8 s   2.9   14/14 claims, 18/18 figures
    paper --quick (no explorer)                               21.7 s   27.5 s   2.9   14/14 claims, 18/18 figures
      after the quick cost estimates were measured (median of 3): 20.5 s   26.2 s   2.6
    paper --quick + explorer.html                             37.2 s   47.6 s   2.7   14/14 claims, 18/18 figures

    (the quick job with the explorer waits for the W = 0 landscape, one 37 s task, under load;
    the first measurements of this file, before those additions: full 28 s wall / 50 s CPU,
    quick 23 s CPU; per figure, --only NAME: 2a 4.9/2.2, 2b 7.2/2.6, 3a 3.6/1.8, 3b 3.2/1.5,
    4 5.4/2.3, 6 5.9/2.6, 7 10.8/5.7, 9a 4.3/2.7, 9b 25.9/15.1, 9d 30.9/12.9, 10 3.1/2.0,
    11 10.1/5.4, 12 8.0/2.7, 13 8.3/3.3, 14a 26.6/9.6, 14b 50.5/21.4, jones-wilson 3.5/2.0
    wall/CPU s at load 6-8, each with ~1.3 s of start-up and imports.)

    rate    W now      W before   change    gap to yank  H*     steps (before)
    0.1     2.834049   2.834577   -1.9e-04  -0.333 %     25.00    620 (12510)
    0.3162  2.857473   2.858142   -2.3e-04   0.490 %     25.00    618 (10562)
    1       2.939605   2.940228   -2.1e-04   3.379 %     42.83    733 (15651)
    3.162   3.139092   3.138506   +1.9e-04  10.394 %     44.15    704 (13860)
    10      3.584837   3.584632   +5.7e-05  26.070 %     46.69    751 (15547)
    31.62   4.520726   4.520653   +1.6e-05  58.983 %     51.46    961 (8620)
    100     6.318660   6.318217   +7.0e-05  122.212 %    59.61   1114 (9471)
    316.2   9.611352   9.611367   -1.6e-06  238.008 %    72.32   1438 (22906)
    1000    15.569571  15.570147  -3.7e-05  447.544 %    90.82   1714 (21690)

W changes by at most 2.3e-4: the trapezoid across the snap, now on a 10x finer output grid
(converged: 10x and 100x agree to 1e-5 relative, see ``elastocap.detachment.dynamic``); the
lift-off onto 40 cells itself changes int F dH by < 1e-6 (the W column is the sharp model,
film = 0, since figure 14 uses it; the nine rates now take 620-1714 steps).  The explorer page
(``explorer.html``) is planned as one task per landscape and per animated run beside the other
runs; its W = 0 landscape (37 s under load with the adaptive rows) is the longest single task
of the job, each W > 0 landscape about 1 s (``benchmarks/explorer.py``).

Where the CPU goes: ``elastocap paper`` prints a line per finished run with its seconds (stderr);
in the quick job the three experiment protocols of figure 6d (4-7 s each), the dynamic yanks
(3-4 s) and the adhesion tests of figure 9d (2-4 s) were the longest.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from _timing import print_table  # noqa: E402

GAMMA, HINF0 = 100.0, 5.0
#: W of the nine rates before the lift-off (c87cd25: one 320-cell run per rate, uniform output grid)
W_BEFORE = {
    0.1: 2.834577,
    0.31623: 2.858142,
    1.0: 2.940228,
    3.1623: 3.138506,
    10.0: 3.584632,
    31.623: 4.520653,
    100.0: 6.318217,
    316.23: 9.611367,
    1000.0: 15.570147,
}

YANKS = r"""
import json, sys, time
from elastocap._cache import Memo
from elastocap._parallel import Task, compute_spec, run_tasks
from elastocap.paperdata.detachment import RATES_14B, dynamic_spec
jobs = int(sys.argv[1])
specs = [dynamic_spec(100.0, 5.0, r) for r in RATES_14B]
memo = Memo()
t0 = time.perf_counter()
out = run_tasks([Task(s, compute_spec, (s,), 1.0) for s in specs], jobs=jobs, memo=memo)
wall = time.perf_counter() - t0
rows = []
for r, s in zip(RATES_14B, specs):
    d = memo.get(s)
    rows.append({"rate": r, "work": d.work, "gap": d.gap_vs_quasi_static, "h_star": d.h_star,
                 "status": d.status, "steps": d.stats["nsteps"], "seconds": out[s].seconds})
print(json.dumps({"wall": wall, "rows": rows}))
"""


def _paper(args, jobs, src=None, keep_stderr=False):
    """One ``elastocap paper`` in a fresh interpreter: ``(wall, cpu, accuracy, exit status[, stderr])``;
    ``src``: the source tree to run (PYTHONPATH), default the installed package."""
    env = dict(os.environ, **({"PYTHONPATH": src} if src else {}))
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "elastocap", "paper", "-o", os.path.join(tmp, "p"), *args]
        if jobs is not None:
            cmd += ["--jobs", str(jobs)]
        t0, cpu0 = time.perf_counter(), _children_cpu()
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
        wall, cpu = time.perf_counter() - t0, _children_cpu() - cpu0
        index = os.path.join(tmp, "p", "index.html")
        page = open(index, encoding="utf-8").read() if os.path.exists(index) else ""
    agree = page.count('<span class="ok">yes</span>')
    claims = len(re.findall(r"<tr><td>", page))
    drawn = page.count("<img ")
    figures = page.count('<div class="fig">')
    out = (wall, cpu, f"{agree}/{claims} claims agree, {drawn}/{figures} figures", proc.returncode)
    return (*out, proc.stderr) if keep_stderr else out


#: a finished task on stderr: "[  12.3 s] run dynamic_yank(...) done (4.5 s)"
_STAGE = re.compile(r"^\[\s*[\d.]+ s\] (.*) (?:done|FAILED) \(([\d.]+) s\)$")


def _stage_of(label: str) -> str:
    if label.startswith("explorer"):
        return "explorer: " + label.split()[1]
    if label.startswith("run "):
        return "run " + label[4:].split("(")[0]
    return label.split()[0] + "s"


def stages(stderr: str) -> dict:
    """Task seconds (wall, in the workers) summed by stage: each kind of run, figures, claims, the
    explorer's landscapes, runs and page."""
    out = {}
    for line in stderr.splitlines():
        m = _STAGE.match(line)
        if m:
            key = _stage_of(m.group(1))
            out[key] = out.get(key, 0.0) + float(m.group(2))
    return out


START = "import time; t = time.perf_counter(); from elastocap.paper import plan; plan(); print(time.perf_counter() - t)"


def bench_stages(jobs):
    """The full job once, its task seconds by stage, and the start-up of its main process (the
    imports and the plan before the first task starts), measured apart in a fresh interpreter."""
    wall, cpu, acc, rc, err = _paper([], jobs, keep_stderr=True)
    start = float(subprocess.run([sys.executable, "-c", START], capture_output=True, text=True, check=True).stdout)
    by_stage = sorted(stages(err).items(), key=lambda kv: -kv[1])
    total = sum(v for _, v in by_stage)
    rows = [(name, f"{sec:.1f} s", f"{100 * sec / total:.0f} %") for name, sec in by_stage]
    rows.append(("(main process: imports and plan)", f"{start:.1f} s", "serial"))
    rows.append(("(the job: wall / CPU of all processes)", f"{wall:.1f} / {cpu:.1f} s", f"load {_load()}"))
    return rows, acc, rc


def _fresh_copy(tmp: str) -> str:
    """The package's source tree copied without its ``__pycache__`` (no compiled numba kernels): a
    fresh clone as a user meets it."""
    src = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src")
    dst = os.path.join(tmp, "src")
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    return dst


def bench_cold(repeat, jobs):
    """``elastocap paper -o DIR`` in a fresh copy of the source (numba compiles its kernels, cold),
    then again in the same copy (warm); medians over ``repeat`` fresh copies."""
    cold, warm = [], []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as tmp:
            src = _fresh_copy(tmp)
            cold.append(_paper([], jobs, src=src))
            warm.append(_paper([], jobs, src=src))
            print(f"  fresh copy: cold {cold[-1][0]:.1f} s, warm {warm[-1][0]:.1f} s", file=sys.stderr, flush=True)
    rows = []
    for label, runs in (("paper -o DIR, fresh copy (cold: numba compiles)", cold), ("the same again (warm)", warm)):
        rows.append(
            (
                label,
                f"{_median([r[0] for r in runs]):.1f} s",
                f"{_median([r[1] for r in runs]):.1f} s",
                _load(),
                runs[-1][2] + ("" if runs[-1][3] == 0 else f" (exit {runs[-1][3]})"),
            )
        )
    return rows


COSTS = r"""
import json, sys, time
from elastocap._cache import Memo, using
from elastocap.paper import claim_parameters, explorer_options, plan
from elastocap.explorer.page import explorer_specs
out = []
for quick in (False, True):
    units, claims = plan(quick=quick)
    specs = list(dict.fromkeys(s for ss in units.values() for s in ss))
    specs += [s for c in claims for s in c.specs(claim_parameters(c, quick)) if s not in specs]
    lands, runs = explorer_specs(**explorer_options(quick))
    memo = Memo()
    with using(memo):
        for s in specs + lands + runs:
            t = time.process_time()
            memo.get(s)
            out.append({"quick": quick, "name": s.name, "label": s.label, "cpu": time.process_time() - t})
print(json.dumps(out))
"""


def bench_costs():
    """CPU seconds of every run of the full and the quick job, one process, serial (the numbers
    behind ``RUN_COSTS`` and ``QUICK_RUN_COSTS`` of :mod:`elastocap.paper`): by kind of run."""
    rows = json.loads(
        subprocess.run([sys.executable, "-c", COSTS], capture_output=True, text=True, check=True)
        .stdout.strip()
        .splitlines()[-1]
    )
    table = []
    for quick in (False, True):
        kinds = {}
        for r in rows:
            if r["quick"] == quick:
                kinds.setdefault(r["name"], []).append(r["cpu"])
        for name, cpus in sorted(kinds.items(), key=lambda kv: -sum(kv[1])):
            table.append(
                (
                    "quick" if quick else "full",
                    name,
                    len(cpus),
                    f"{_median(cpus):.2f}",
                    f"{max(cpus):.2f}",
                    f"{sum(cpus):.1f}",
                )
            )
    return table


def _children_cpu() -> float:
    """User + system seconds of finished child processes (their worker processes included)."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _median(samples):
    return statistics.median(samples)


def _load() -> str:
    """The 1-minute load average after a case (other work on the shared machine)."""
    return f"{os.getloadavg()[0]:.1f}"


def bench_paper(cases, repeat, jobs):
    from elastocap.figures import FIGURES

    runs = []
    if "full" in cases:
        runs.append(("paper (full)", ["--no-explorer"]))
    if "explorer" in cases:
        runs.append(("paper --quick + explorer.html", ["--quick"]))
        runs.append(("paper (full) + explorer.html", []))
    if "quick" in cases:
        runs.append(("paper --quick", ["--quick", "--no-explorer"]))
    if "only" in cases:
        runs += [(f"paper --only {name}", ["--only", name]) for name in FIGURES]
    rows = []
    for label, args in runs:
        walls, cpus, acc, rc = [], [], "", 0
        for _ in range(repeat if label in ("paper (full)", "paper --quick") else 1):  # the others: 1 run
            wall, cpu, acc, rc = _paper(args, jobs)
            walls.append(wall)
            cpus.append(cpu)
        rows.append(
            (
                label,
                f"{_median(walls):.1f} s",
                f"{_median(cpus):.1f} s",
                _load(),
                acc + ("" if rc == 0 else f" (exit {rc})"),
            )
        )
        print(f"  {label}: {_median(walls):.1f} s", file=sys.stderr, flush=True)
    return rows


def bench_yanks(repeat, jobs):
    results = {}
    for j in (1, jobs):
        walls, cpus = [], []
        for _ in range(repeat):
            cpu0 = _children_cpu()
            proc = subprocess.run([sys.executable, "-c", YANKS, str(j)], capture_output=True, text=True, check=True)
            cpus.append(_children_cpu() - cpu0)
            data = json.loads(proc.stdout.strip().splitlines()[-1])
            walls.append(data["wall"])
        results[j] = (_median(walls), data["rows"], _median(cpus), _load())
        print(f"  dynamic yank, 9 rates, {j} process(es): {_median(walls):.1f} s", file=sys.stderr, flush=True)
    return results


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument(
        "--cases",
        default="full,quick,only,yank",
        help="comma-separated: full, quick, only, yank, explorer, cold, stages, costs",
    )
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    a = ap.parse_args(argv)
    cases = set(a.cases.split(","))
    rows = bench_paper(cases, a.repeat, a.jobs)
    if "yank" in cases:
        yanks = bench_yanks(a.repeat, a.jobs)
        rows.append(
            (
                "dynamic yank, 9 rates, 1 process",
                f"{yanks[1][0]:.1f} s",
                f"{yanks[1][2]:.1f} s",
                yanks[1][3],
                "W per rate below",
            )
        )
        if a.jobs != 1:
            rows.append(
                (
                    f"dynamic yank, 9 rates, {a.jobs} processes",
                    f"{yanks[a.jobs][0]:.1f} s",
                    f"{yanks[a.jobs][2]:.1f} s",
                    yanks[a.jobs][3],
                    "same W",
                )
            )
    if "cold" in cases:
        rows += bench_cold(a.repeat, a.jobs)
    if rows:
        print(
            f"medians over {a.repeat} runs (--only: 1 run each), --jobs {a.jobs}; CPU: user + system of all "
            "processes (with imports); load: 1-minute load average after the case"
        )
        print_table(rows, ["case", "wall", "CPU", "load", "accuracy"])
    if "stages" in cases:
        table, acc, rc = bench_stages(a.jobs)
        print()
        print(f"the full job by stage (task seconds in the workers; {acc}, exit {rc})")
        print_table(table, ["stage", "seconds", "share"])
    if "costs" in cases:
        print()
        print("CPU seconds per run, one process, serial")
        print_table(bench_costs(), ["mode", "run", "n", "median", "max", "sum"])
    if "yank" in cases:
        print()
        table = []
        for row in yanks[1][1]:
            before = next((w for r, w in W_BEFORE.items() if abs(r / row["rate"] - 1) < 1e-3), float("nan"))
            table.append(
                (
                    f"{row['rate']:.4g}",
                    f"{row['work']:.6f}",
                    f"{before:.6f}",
                    f"{(row['work'] - before) / before:+.1e}",
                    f"{100 * row['gap']:.3f} %",
                    f"{row['h_star']:.2f}",
                    row["steps"],
                    f"{row['seconds']:.1f}",
                    row["status"],
                )
            )
        print_table(table, ["rate", "W", "W before", "change", "gap to yank", "H*", "steps", "s", "status"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
