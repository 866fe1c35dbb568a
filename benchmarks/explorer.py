"""Explorer benchmarks: the tables of each solid-solid adhesion W, their accuracy, and the page.

1. For every W the page offers (``elastocap.explorer.page.ADHESIONS``): the median time to build
   its landscape over the page's Gamma window (``build_landscape``, statics caches cleared), its
   rows and the size of its JSON payload.
2. The accuracy of the page's lookup (its float32 tables) against ``elastocap.equilibria``: the
   largest relative error of F, R_M and H_M, and of C (relative where C >= R_M / 10, else in units
   of R_M), on random points of the window and at 1e-2, 1e-3 and 1e-4 relative distance in H_inf
   from every fold (corner folds at contact onset included).
3. ``elastocap explore`` as a user runs it: a fresh interpreter, wall and CPU time (all processes),
   median over ``--repeat`` runs, on one process (``--jobs 1``) and on the default CPU count; then
   ``write_explorer`` in a fresh process by stage (CPU seconds) and the size of the file.

Run: ``python benchmarks/explorer.py [--repeat 3] [--points 400]``.

Measured on the shared 2-core machine, 2026-12-18, with other engineers' jobs running (load 9-12;
wall times are then 3-4 times the CPU, so the CPU column is the one to compare).  "before" is
version 0.2 (main, e93d4a3: the W = 0 tables rediscovered from ``equilibria``, now the oracle
``tests/discovered_rows.py``), "after" the W = 0 tables from the statics' structure::

                                        before              after
    W = 0 tables (build, wall)          43.2 s              1.1 s (0.30 s CPU)
    W = 0 rows / payload                217 / 0.41 MB       210 / 0.39 MB
    W > 0 tables (build, wall)          1.4-2.2 s           2.8-2.9 s at load 11 (0.8-1.1 s CPU)
    W > 0 rows                          287, 316, 382       268, 300, 362 (segment origins: the first row)
    W = 0 largest error, random points  7.9e-05 (F)         1.9e-05 (F)
    W = 0 largest error at folds        7.3e-04 (C), 6.1e-04 (F)   8.0e-05 (F), 4.5e-05 (C)
    W > 0 errors                        (unchanged to every printed digit)
    elastocap explore, CPU (all procs)  42.0 s              9.9 s (--jobs 1), 10.4 s (2 jobs)
    elastocap explore, wall             154 s (load 9)      38 s (--jobs 1), 33 s (2 jobs), load 9

    write_explorer by stage after (CPU, one process): landscapes 0.30 + 0.79 + 0.91 + 1.12 s, the two
    dynamic runs 2.38 s (with the import of the dynamics), SI presets 0.66 s (pint), payloads and
    regime maps 0.95 s (since moved into the landscape tasks), Bokeh import 0.67 s, render 0.85 s:
    8.8 s.  With the default jobs the tables and runs (5.5 s of CPU) run on the worker processes and
    the rest (presets, Bokeh, render: 2.2 s) in the main process.

Measured again 2026-12-18 at load 4.4-4.8 after the regime map's boundary lines were followed
column to column and its legend moved beside the data (wall times under that load are not
meaningful; the CPU is), one run each: ``elastocap explore`` 8.5 s CPU (--jobs 1; 15.8 s wall),
9.2 s CPU with the default jobs (15.2 s wall).  ``write_explorer`` by stage (CPU, one process):
imports 0.16 s, landscapes W = 0 / 0.01 / 0.1 / 1 (tables, payload, regime map) 1.32 / 1.07 /
1.59 / 1.13 s, the two dynamic runs 1.20 s, SI presets 0.62 s, Bokeh import 0.68 s, render
1.18 s, write 0.02 s: 8.99 s; the page is 4.49 MB.  Against the target of ``elastocap explore``
(<= 8 s wall): it needs 8.5-9.2 s of CPU, of which the landscapes and runs (~6.3 s) can run on
the two job processes; whether it holds on free cores was not measured here.

Measured 2026-12-18 at load 3-4 after the sheet's node profiles were computed for all nodes of a row
at once (``bending_rows.node_profiles``, bit for bit the states' own profiles) and Bokeh's plots and
the SI presets became tasks of their own (``page.part_specs``): ``elastocap explore`` 11.6-12.0 s
CPU and 6.4-7.2 s wall with the default jobs at load 3 (301b253: 14.2 s CPU, 27.6 s wall at load
5.5; the batched profiles alone: 11.1-11.4 s CPU, 11.5-12.2 s wall at load 4; the JSON payload
identical); ``--jobs 1`` 9.7 s CPU. By stage (CPU, one process, warm): the membrane's tables W = 0 /
0.01 / 0.1 / 1 0.33 / 0.74 / 0.78 / 1.02 s, the sheet's beta = 1e-5 / 1e-4 / 1e-3 0.61 / 0.61 / 0.59
s (1.33 / 1.33 / 1.25 s before; 1.6 s each where numba's cache lacks the sheet's statics kernels and
the statics stay in Python), the two runs 0.7 s, Bokeh's plots 1.3 s (import 0.6 s), the presets
0.4-0.6 s (pint), JSON and file 0.1 s. Left: the W > 0 tables, whose time is the Python curve
structure of each new Gamma (``statics.structure._adhesive_structure``, ~1 ms, 866 rows sampled for
the 362 kept at W = 1).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _timing import print_table  # noqa: E402

from elastocap.explorer import data as payload  # noqa: E402
from elastocap.explorer.landscape import build_landscape  # noqa: E402
from elastocap.explorer.lookup import equilibria_at  # noqa: E402
from elastocap.explorer.page import ADHESIONS, DEFAULT_ROWS_PER_DECADE  # noqa: E402
from elastocap.statics import equilibria, fold_points  # noqa: E402
from elastocap.statics.structure import structure  # noqa: E402


def build(w, repeat):
    times, land = [], None
    for _ in range(repeat):
        structure.cache_clear()
        t0 = time.perf_counter()
        land = build_landscape(adhesion=w, rows_per_decade=DEFAULT_ROWS_PER_DECADE)
        times.append(time.perf_counter() - t0)
    return land, float(np.median(times))


def errors(land, points, w):
    """Largest errors of the lookup at ``points`` (None: a count or a label differs)."""
    worst = dict.fromkeys(("force", "r_m", "h_m", "c"), 0.0)
    for g, h in points:
        ref, got = equilibria(g, h, adhesion=w), equilibria_at(land, g, h)
        if len(ref) != len(got) or any((e.contact, e.stable) != (q["contact"], q["stable"]) for e, q in zip(ref, got)):
            return None
        for e, q in zip(ref, got):
            for k in ("force", "r_m", "h_m"):
                worst[k] = max(worst[k], abs(q[k] / getattr(e, k) - 1.0))
            worst["c"] = max(worst["c"], abs(q["c"] - e.c) / (e.c if e.c >= 0.1 * e.r_m else e.r_m))
    return worst


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="builds per W > 0 (W = 0 is built once)")
    ap.add_argument("--points", type=int, default=400, help="random points per W")
    args = ap.parse_args()
    builds, accuracy = [], []
    for w in ADHESIONS:
        land, seconds = build(w, 1 if w == 0.0 else args.repeat)
        pl = payload.landscape_payload(land)
        size = len(json.dumps(pl, separators=(",", ":")))
        builds.append([f"{w:g}", f"{seconds:.2f} s", land.rows, len(land.segments), f"{size / 1e6:.2f} MB"])
        land = payload.landscape_from_payload(pl)  # the page's float32 numbers
        rng = np.random.default_rng(1)
        g_lo, g_hi = land.gamma_range
        lg = rng.uniform(math.log(g_lo), math.log(g_hi), args.points)
        lh = rng.uniform(math.log(0.3), math.log(300.0), args.points)
        sets = {"random": list(zip(np.exp(lg), np.exp(lh)))}
        for eps in (1e-2, 1e-3, 1e-4):
            pts = []
            for g in np.exp(rng.uniform(math.log(g_lo), math.log(g_hi), args.points // 4)):
                for f in fold_points(g, adhesion=w):
                    pts += [(g, f.hinf * (1 + eps)), (g, f.hinf * (1 - eps))]
            sets[f"folds ±{eps:g}"] = pts
        for name, pts in sets.items():
            worst = errors(land, pts, w)
            keys = ("force", "r_m", "h_m", "c")
            cells = ["count differs"] * 4 if worst is None else [f"{worst[k]:.1e}" for k in keys]
            accuracy.append([f"{w:g}", name, len(pts), *cells])
    print_table(builds, ["W", "build (median)", "rows", "segments", "payload"])
    print()
    print_table(accuracy, ["W", "points", "n", "F", "R_M", "H_M", "C"])
    print()
    print_table(explore_runs(args.repeat), ["elastocap explore", "wall (median)", "CPU (median)", "load"])
    print()
    print_table(explore_stages(), ["write_explorer by stage (one process)", "CPU"])


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def explore_runs(repeat):
    """``elastocap explore -o FILE`` in fresh interpreters, one process and the default job count."""
    rows = []
    for label, extra in (("--jobs 1", ["--jobs", "1"]), ("default (CPU count)", [])):
        walls, cpus = [], []
        for _ in range(repeat):
            with tempfile.TemporaryDirectory() as tmp:
                t0, c0 = time.perf_counter(), _children_cpu()
                subprocess.run(
                    [sys.executable, "-m", "elastocap", "explore", "-o", os.path.join(tmp, "e.html"), *extra],
                    check=True,
                    capture_output=True,
                )
                walls.append(time.perf_counter() - t0)
                cpus.append(_children_cpu() - c0)
        rows.append(
            [
                label,
                f"{statistics.median(walls):.1f} s",
                f"{statistics.median(cpus):.1f} s",
                f"{os.getloadavg()[0]:.1f}",
            ]
        )
    return rows


STAGES = r"""
import json, os, sys, tempfile, time
c = time.process_time
t0 = c()
import elastocap.explorer.page as page
from elastocap.explorer import data as payload
from elastocap._cache import active
out = {"imports (explorer)": c() - t0}
for w in page.ADHESIONS:
    t = c(); active().get(page.landscape_spec(w)); out[f"landscape W = {w:g} (tables, payload, regime map)"] = c() - t
t = c(); payload.dynamic_runs(cells=page.DEFAULT_CELLS); out["dynamic runs (with their imports)"] = c() - t
t = c(); payload.preset_payload(); out["SI presets (with their imports)"] = c() - t
t = c(); data, report = page.explorer_data(); out["explorer_data from the memo"] = c() - t
t = c(); import bokeh.embed, bokeh.plotting; out["imports (bokeh)"] = c() - t
t = c(); text = page.explorer_html(data); out["render (Bokeh, JSON)"] = c() - t
t = c()
with tempfile.TemporaryDirectory() as tmp:
    from elastocap.safe_write import write_text
    write_text(os.path.join(tmp, "e.html"), text)
out["write"] = c() - t
out["file size"] = len(text.encode()) / 1e6
print(json.dumps(out))
"""


def explore_stages():
    """CPU seconds of each stage of ``write_explorer`` in one fresh process (statics caches empty)."""
    out = json.loads(
        subprocess.run([sys.executable, "-c", STAGES], check=True, capture_output=True, text=True)
        .stdout.strip()
        .splitlines()[-1]
    )
    size = out.pop("file size")
    rows = [[k, f"{v:.2f} s"] for k, v in out.items()]
    rows.append(["total", f"{sum(out.values()):.2f} s"])
    rows.append(["file size", f"{size:.2f} MB"])
    return rows


if __name__ == "__main__":
    main()
