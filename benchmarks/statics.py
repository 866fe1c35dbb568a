"""Statics benchmarks: medians (wall and CPU) with the accuracy beside every time.

Rows: all equilibria at one point (a new Gamma each call, and cached), without and with adhesion;
every equilibrium on a 1000 x 1000 (Gamma, H_inf) grid (equilibria_grid, W = 0 and W = 0.1) and
over a million points of distinct Gamma (equilibria_batch, what a sweep task calls); the regime
map before (piece-range counts per row, the method of version 0.2) and after (equilibria_grid);
the fold curves; the first grid call in a fresh process (numba cache loaded, and compiled from
scratch); the kernel alternatives (numpy vectorised Newton against the compiled kernel).

Run: ``python benchmarks/statics.py [--quick] [--before SRC]``.  ``--before /path/to/src`` runs
the single-point rows with the elastocap found there too (e.g. a checkout of the previous
version), in a subprocess, for a before/after table in one run.  The machine is shared: the
load average is printed, and CPU times (``time.process_time``) are the quiet-machine estimate.

``--bending`` prints only the rows of the sheet with bending stiffness (beta = 1e-4): one point
with a new Gamma each call and with a cached Gamma beside the membrane's, and the accuracy against
the independent solve_bvp oracle of the tests.

Targets: one point, cold, fresh Gamma <= 20 us;
all equilibria with forces and stability on 1000 x 1000 <= 2 s; a sweep over 1e6 points <= 10 s;
with bending, within 2x of the membrane per point.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _timing import median_time, print_table  # noqa: E402

import elastocap  # noqa: E402
from elastocap.statics import equilibria, fold_curves, regime_map  # noqa: E402
from elastocap.statics.solve import structure  # noqa: E402


def timed(fn, repeats=5):
    """Median wall and CPU seconds of ``fn()`` over ``repeats`` runs, and its last result."""
    walls, cpus = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return statistics.median(walls), statistics.median(cpus), out


def lab_points(n=400, seed=1):
    rng = np.random.default_rng(seed)
    return [(float(g), float(h)) for g, h in zip(10 ** rng.uniform(-2, 5, n), 10 ** rng.uniform(-0.4, 2.5, n))]


def _compiled_module():
    """:mod:`elastocap.statics.compiled`, or None in a version without it (the --before run)."""
    try:
        from elastocap.statics import compiled
    except ImportError:
        return None
    return compiled


def clear_caches():
    """Empty the cached curve structures (of both paths where there are two)."""
    compiled = _compiled_module()
    if compiled is None:
        structure.cache_clear()
    else:
        compiled.clear_caches()


def point_results() -> dict:
    """The equilibria at the benchmark's points, as plain numbers (to compare with the --before run),
    per path where there are two."""
    compiled = _compiled_module()
    out = {}
    for path in ("python", "compiled") if compiled else ("",):
        previous = compiled.set_mode(path) if compiled else None
        for w in (0.0, 0.01, 1.0):
            clear_caches()
            out[f"{w!r}{path}"] = [
                [
                    [e.r_m, e.h_m, e.c, e.force, e.energy, e.stable, e.branch_parameter]
                    for e in (equilibria(g, h, w) if w else equilibria(g, h))
                ]
                for g, h in lab_points()
            ]
        if compiled:
            compiled.set_mode(previous)
    return out


def point_rows(repeats=5) -> list:
    """One point at a time (runs with whichever elastocap is importable: also the --before one).

    Rows ``[name, wall us, CPU us]``; with two paths (elastocap.statics.compiled) the rows of the
    compiled path carry the plain names (the path of a process that has loaded its kernels) and
    those of the Python path (a process's first calls) a suffix."""
    compiled = _compiled_module()
    pts = lab_points()
    rows = []
    for path, suffix in (("compiled", ""), ("python", ", Python path")) if compiled else (("", ""),):
        previous = compiled.set_mode(path) if compiled else None
        for w in (0.0, 0.01, 1.0):

            def cold():
                clear_caches()
                for g, h in pts:
                    equilibria(g, h, w) if w else equilibria(g, h)

            def warm():
                for h in np.geomspace(0.5, 300, 400):
                    equilibria(100.0, float(h), w) if w else equilibria(100.0, float(h))

            for name, fn in (("new Gamma each call", cold), ("same Gamma, cached", warm)):
                wall, cpu, _ = timed(fn, repeats)
                rows.append([f"equilibria, one point, W = {w:g} ({name}){suffix}", wall / 400 * 1e6, cpu / 400 * 1e6])
        if compiled:
            compiled.set_mode(previous)
    g, h = np.geomspace(1e-2, 1e5, 300), np.geomspace(0.3, 300.0, 300)
    for w in (0.0, 0.1):
        wall, cpu, _ = timed(lambda w=w: (clear_caches(), regime_map(g, h, w)), repeats)
        rows.append(
            [
                f"regime_map 300 x 300, W = {w:g} (cold), per point",
                wall / g.size / h.size * 1e6,
                cpu / g.size / h.size * 1e6,
            ]
        )
    return rows


def naive_point(gamma, hinf, starts=np.linspace(0.02, 0.98, 25)):
    """A new user's approach: multi-start fsolve on eq:RmTrans (non-contacting roots only)."""
    from scipy.optimize import fsolve

    def f(r):
        r = np.clip(r, 1e-6, 1 - 1e-9)
        x = np.pi * hinf * r * r - 1
        lg = 1 - 4 * np.log(r)
        return x * x + lg * x - np.pi**2 / 4 * gamma * lg * lg * r**6

    roots = set()
    for r0 in starts:
        r, info, ier, _ = fsolve(f, r0, full_output=True)
        if ier == 1 and 0 < r[0] < 1:
            roots.add(round(float(r[0]), 10))
    return sorted(roots)


# --------------------------------------------------------------------------- accuracy of a grid
def grid_accuracy(ds_rows, gammas, hinfs, adhesion, n=1500, seed=0):
    """Largest relative difference of R_M, force, energy against equilibria on ``n`` sampled points,
    and the number of points whose count or stability differs."""
    rng = np.random.default_rng(seed)
    idx = rng.choice(len(gammas), size=min(n, len(gammas)), replace=False)
    worst, wrong = 0.0, 0
    for i in idx:
        ref = equilibria(float(gammas[i]), float(hinfs[i]), adhesion=adhesion)
        got = ds_rows(i)
        if len(got) != len(ref) or any(r["stable"] != e.stable for r, e in zip(got, ref)):
            wrong += 1
            continue
        for r, e in zip(got, ref):
            for key in ("r_m", "force", "energy"):
                worst = max(worst, abs(r[key] - getattr(e, key)) / abs(getattr(e, key)))
    return worst, wrong, len(idx)


def batch_rows(out):
    def row(i):
        return [
            {k: out[f"{k}_{j}"][i] for k in ("r_m", "force", "energy", "stable")}
            for j in range(int(out["n_equilibria"][i]))
        ]

    return row


def grid_rows(ds):
    flat = {k: ds[k].values.reshape(-1, ds.sizes["branch"]) for k in ("r_m", "force", "energy", "stable")}
    n = ds.n_total.values.ravel()
    return lambda i: [{k: flat[k][i, j] for k in flat} for j in range(int(n[i]))]


# --------------------------------------------------------------------------- the numpy alternative
def numpy_grid(gam, hin):
    """Every equilibrium count and R_M by Newton's method vectorised in numpy over all (point, piece)
    pairs (W = 0, the same pieces and brackets as the kernel): the alternative the compiled kernel
    was chosen against.  Returns the counts and the sorted R_M (NaN-padded) per point."""
    from elastocap.statics import branches as br
    from elastocap.statics.structure import BRANCH_NONCONTACT

    G, H = np.meshgrid(gam, hin, indexing="ij")
    G, H = G.ravel(), H.ravel()
    roots = []
    for j, g in enumerate(gam):
        for p in structure(float(g), 0.0).pieces:
            sl = slice(j * hin.size, (j + 1) * hin.size)
            lo, hi = min(p.h_lo, p.h_hi), max(p.h_lo, p.h_hi)
            sel = np.flatnonzero((H[sl] >= lo) & (H[sl] <= hi)) + j * hin.size
            roots.append((p.branch == BRANCH_NONCONTACT, sel, p))
    found = []
    for nc in (True, False):
        sel = np.concatenate([s for flag, s, _ in roots if flag == nc])
        a = np.concatenate([np.full(s.size, p.p_lo) for flag, s, p in roots if flag == nc])
        b = np.concatenate([np.full(s.size, p.p_hi) for flag, s, p in roots if flag == nc])
        g, h = G[sel], H[sel]
        if nc:
            small = a == 0.0
            a = np.where(small, np.minimum(0.5 / np.sqrt(np.pi * h), 0.5 * b), a)

            def fdf(x, g=g, h=h):
                return br.noncontact_state(x, g)[1] - h, br.noncontact_dhinf(x, g)
        else:
            a = a + 1e-300

            def fdf(x, g=g, h=h):
                return br.contact_state(x, g)[3] - h, br.contact_dhinf(x, g)

        with np.errstate(divide="ignore", invalid="ignore"):  # the slope at s = 1e-300 is not used
            fa, _ = fdf(a)
            fb, _ = fdf(b)
        ok = fa * fb <= 0.0
        sel, a, b, fa, fb, g, h = (v[ok] for v in (sel, a, b, fa, fb, g, h))
        swap = fa > 0.0
        a, b = np.where(swap, b, a), np.where(swap, a, b)
        x = 0.5 * (a + b)
        active = np.ones(x.size, dtype=bool)
        for _ in range(60):
            idx = np.flatnonzero(active)
            if not idx.size:
                break
            fx, d = fdf(x[idx], g[idx], h[idx])
            neg = fx < 0.0
            a[idx] = np.where(neg, x[idx], a[idx])
            b[idx] = np.where(neg, b[idx], x[idx])
            xn = x[idx] - fx / d
            inside = (xn > np.minimum(a[idx], b[idx])) & (xn < np.maximum(a[idx], b[idx]))
            xn = np.where(inside, xn, 0.5 * (a[idx] + b[idx]))
            done = np.abs(xn - x[idx]) <= 4e-16 * np.abs(xn) + 5e-16
            x[idx] = xn
            active[idx[done]] = False
        found.append((sel, x if nc else br.contact_state(x, g)[0]))
    sel = np.concatenate([f[0] for f in found])
    r = np.concatenate([f[1] for f in found])
    order = np.lexsort((r, sel))
    sel, r = sel[order], r[order]
    count = np.bincount(sel, minlength=G.size)
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    out_r = np.full((G.size, max(1, int(count.max()))), np.nan)
    out_r[sel, np.arange(sel.size) - start[sel]] = r
    return count, out_r


# --------------------------------------------------------------------------- fresh processes
FRESH = r"""
import json, time, numpy as np
t0 = time.perf_counter(); c0 = time.process_time()
from elastocap.statics import equilibria_grid
for w in ADHESIONS:
    ds = equilibria_grid(np.array([[1.0], [100.0]]), np.array([[2.0, 8.0]]), adhesion=w)
print(json.dumps({"wall": time.perf_counter() - t0, "cpu": time.process_time() - c0}))
"""


def fresh_process(adhesions, cache_dir=None):
    env = dict(os.environ)
    if cache_dir:
        env["NUMBA_CACHE_DIR"] = cache_dir
    out = subprocess.run(
        [sys.executable, "-c", FRESH.replace("ADHESIONS", repr(adhesions))],
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def fmt_us(x):
    return f"{x:.1f} us"


def fmt_s(x):
    return f"{x:.3f} s"


def before_run(src, quick):
    """The point-by-point rows and results of the elastocap in ``src`` (a subprocess)."""
    env = {**os.environ, "PYTHONPATH": os.path.abspath(src)}
    res = subprocess.run(
        [sys.executable, __file__, "--points-json"] + (["--quick"] if quick else []),
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    res = json.loads(res.stdout.strip().splitlines()[-1])
    print(f"before: elastocap from {res['path']}")
    now = json.loads(json.dumps(point_results()))
    old = res["results"]
    # the old results carry the path ''; compare each path of the new version with them
    same = {}
    for key, value in now.items():
        w = key.removesuffix("python").removesuffix("compiled")
        base = old.get(w) or old.get(key)
        same[key] = base is not None and [[row[:6] for row in pt] for pt in value] == [
            [row[:6] for row in pt] for pt in base
        ]
    return {r[0]: r for r in res["rows"]}, same


def point_table(args, repeats):
    from elastocap.statics import equilibria_batch

    # after and before alternate, and each row is the median over the rounds: the machine's load
    # drifts over a run, and rows measured minutes apart would compare the load, not the code
    rounds = 1 if args.quick else 3
    afters, befores = [], []
    for _ in range(rounds):
        afters.append(point_rows(repeats))
        if args.before:
            befores.append(before_run(args.before, args.quick))
    after = [[r[0][0], statistics.median(x[1] for x in r), statistics.median(x[2] for x in r)] for r in zip(*afters)]
    before, same = {}, {}
    if befores:
        same = befores[0][1]
        before = {
            name: [
                name,
                statistics.median(b[0][name][1] for b in befores),
                statistics.median(b[0][name][2] for b in befores),
            ]
            for name in befores[0][0]
        }
    own = point_results()  # the two paths of this version against each other
    rows = []
    for name, wall, cpu in after:
        b = before.get(name.replace(", Python path", ""))
        w = name.split("W = ")[1].split(" ")[0]
        path = "python" if "Python path" in name else "compiled"
        notes = ["counts = before (tests)"] if "regime" in name else []
        if "regime" not in name:
            twin = own[f"{float(w)!r}python"] == own[f"{float(w)!r}compiled"]
            notes.append("= Python path, bit for bit" if twin else "DIFFERS from the Python path")
            if same:
                notes.append("= before" if same[f"{float(w)!r}{path}"] else "DIFFERS from before")
        rows.append(
            [
                name,
                fmt_us(b[1]) if b else "",
                fmt_us(b[2]) if b else "",
                fmt_us(wall),
                fmt_us(cpu),
                "; ".join(notes),
                "<= 20 us" if "W = 0 (new" in name and path == "compiled" else "",
            ]
        )
    pts = lab_points()
    gs_, hs_ = np.array([p[0] for p in pts]), np.array([p[1] for p in pts])
    for w in (0.0, 0.1):

        def one_by_one(w=w):
            clear_caches()
            for g, h in zip(gs_, hs_):
                equilibria_batch(g, h, adhesion=w)

        wall, cpu, _ = timed(one_by_one, repeats)
        rows.append(
            [
                f"equilibria_batch, one point per call, W = {w:g}, new Gamma",
                "",
                "",
                fmt_us(wall / 400 * 1e6),
                fmt_us(cpu / 400 * 1e6),
                "= equilibria",
                "",
            ]
        )
    wall, cpu, _ = timed(lambda: naive_point(100.0, 8.0), repeats)
    rows.append(
        [
            "naive multi-start fsolve on eq:RmTrans (misses the contact branch)",
            "",
            "",
            fmt_us(wall * 1e6),
            fmt_us(cpu * 1e6),
            "baseline",
            "",
        ]
    )
    print()
    print_table(rows, ["point by point", "before wall", "before CPU", "wall", "CPU", "accuracy", "target"])
    print()
    print_table(
        policy_rows(args.before),
        ["fresh process (policy of elastocap.statics.compiled)", "before CPU", "CPU", "numba imported", "note"],
    )


POLICY = r"""
import json, sys, time
c0 = time.process_time()
import numpy as np
import elastocap
from elastocap.statics import equilibria
mode = MODE
if mode:
    from elastocap.statics import compiled
    compiled.set_mode(mode)
rng = np.random.default_rng(2)
g = 10 ** rng.uniform(-2, 5, NPOINTS)
h = 10 ** rng.uniform(-0.4, 2.5, NPOINTS)
c1 = time.process_time()
for i in range(NPOINTS):
    equilibria(float(g[i]), float(h[i]))
print(json.dumps({"import": c1 - c0, "calls": time.process_time() - c1, "numba": "numba" in sys.modules}))
"""


def fresh_policy(n, mode, src=None):
    """CPU seconds of a fresh process making ``n`` calls at new Gamma values (imports apart)."""
    env = dict(os.environ)
    if src:
        env["PYTHONPATH"] = os.path.abspath(src)
    code = POLICY.replace("MODE", repr(mode)).replace("NPOINTS", str(n))
    out = subprocess.run([sys.executable, "-c", code], env=env, check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def policy_rows(before_src):
    """One-off calls stay in Python (no numba import); long runs of new Gamma switch to compiled."""
    rows = []
    for n in (1, 100, 2000, 20000):
        runs = {m: [fresh_policy(n, m) for _ in range(3 if n <= 100 else 1)] for m in ("auto", "python", "compiled")}
        old = [fresh_policy(n, "", before_src) for _ in range(3 if n <= 100 else 1)] if before_src else None

        def med(rs):
            return statistics.median(r["calls"] for r in rs)

        note = f"python {med(runs['python']):.3f} s, compiled {med(runs['compiled']):.3f} s"
        rows.append(
            [
                f"{n} new Gamma, W = 0 (calls, imports apart)",
                fmt_s(med(old)) if old else "",
                fmt_s(med(runs["auto"])),
                str(runs["auto"][0]["numba"]),
                note,
            ]
        )
    return rows


def grid_table(args, repeats):
    from elastocap.statics import equilibria_batch, equilibria_grid

    n = 300 if args.quick else 1000
    m = 100_000 if args.quick else 1_000_000
    g, h = np.geomspace(1e-2, 1e5, n), np.geomspace(0.3, 300.0, n)
    rows = []
    for w in (0.0, 0.1):
        wall, cpu, ds = timed(lambda w=w: (clear_caches(), equilibria_grid(g[:, None], h, adhesion=w))[1], repeats)
        gg, hh = np.meshgrid(g, h, indexing="ij")
        worst, wrong, k = grid_accuracy(grid_rows(ds), gg.ravel(), hh.ravel(), w)
        rows.append(
            [
                f"equilibria_grid {n} x {n}, W = {w:g} (cold structures)",
                fmt_s(wall),
                fmt_s(cpu),
                f"max rel {worst:.1e}, {wrong}/{k} points differ",
                "<= 2 s",
            ]
        )
    rng = np.random.default_rng(4)
    bg, bh = 10 ** rng.uniform(-2, 5, m), 10 ** rng.uniform(-0.5, 2.5, m)
    for w, size, reps, note in ((0.0, m, 3, "sweep <= 10 s"), (0.1, m // 100, 1, "(Python structure per Gamma)")):
        wall, cpu, out = timed(
            lambda w=w, size=size: (clear_caches(), equilibria_batch(bg[:size], bh[:size], adhesion=w))[1], reps
        )
        worst, wrong, k = grid_accuracy(batch_rows(out), bg[:size], bh[:size], w, n=1500 if w == 0 else 300)
        rows.append(
            [
                f"equilibria_batch, {size:.0e} random points (all Gamma distinct), W = {w:g}",
                fmt_s(wall),
                fmt_s(cpu),
                f"max rel {worst:.1e}, {wrong}/{k} points differ",
                note,
            ]
        )
    rows += regime_rows(g, h, repeats) + kernel_rows(g, h, n, repeats) + fresh_rows()
    print()
    print_table(rows, ["grids", "wall", "CPU", "accuracy (against equilibria)", "target"])


def regime_rows(g, h, repeats):
    """The regime map before (piece-range counting row by row, version 0.2) and after; fold curves."""
    gr, hr = np.geomspace(1e-2, 1e5, 300), np.geomspace(0.3, 300.0, 300)
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), os.pardir, "tests"))
    from test_statics_grid import piece_range_counts

    def old_map():
        structure.cache_clear()
        return np.array([np.add(*piece_range_counts(float(x), hr, 0.0)[:2]) for x in gr])

    wall_b, cpu_b, old = timed(old_map, repeats)
    wall, cpu, new = timed(lambda: (structure.cache_clear(), regime_map(gr, hr))[1], repeats)
    rows = [
        ["regime map 300 x 300, counts: before (piece ranges per row)", fmt_s(wall_b), fmt_s(cpu_b), "reference", ""],
        [
            "regime map 300 x 300, counts: after (equilibria_grid)",
            fmt_s(wall),
            fmt_s(cpu),
            f"{int(np.sum(old != new.n_total.values))} cells differ from before",
            "",
        ],
    ]
    wall, cpu, _ = timed(lambda: (structure.cache_clear(), regime_map(g[::5], h[::5]), fold_curves(1e5, 200)), 3)
    rows.append(
        [f"regime map {g[::5].size} x {h[::5].size} + fold curves (cold)", fmt_s(wall), fmt_s(cpu), "", "< 5 s"]
    )
    wall, cpu, _ = timed(lambda: (structure.cache_clear(), fold_curves(1e4, 200)), 3)
    rows.append(["fold curves, 200 Gamma in [cusp, 1e4]", fmt_s(wall), fmt_s(cpu), "folds exact (tests)", ""])
    return rows


def kernel_rows(g, h, n, repeats):
    """The compiled kernel against the numpy alternative on the same (sub)grid."""
    from elastocap.statics import equilibria_grid

    gq, hq = g[:: max(1, n // 300)], h[:: max(1, n // 300)]
    wall_k, cpu_k, ds = timed(lambda: equilibria_grid(gq[:, None], hq[None, :]), repeats)
    wall_n, cpu_n, (cnt, rm) = timed(lambda: numpy_grid(gq, hq), 3)
    ref = np.sort(ds.r_m.values.reshape(-1, ds.sizes["branch"]), axis=1)
    same = cnt == ds.n_total.values.ravel()
    rel = np.nanmax(np.abs(rm[same, : ds.sizes["branch"]] - ref[same]) / ref[same])
    return [
        [f"kernel choice, {gq.size} x {hq.size}, W = 0: numba (used)", fmt_s(wall_k), fmt_s(cpu_k), "= equilibria", ""],
        [
            f"kernel choice, {gq.size} x {hq.size}, W = 0: numpy vectorised Newton",
            fmt_s(wall_n),
            fmt_s(cpu_n),
            f"R_M max rel {rel:.1e}, {int((~same).sum())} counts differ",
            "",
        ],
    ]


def fresh_rows():
    cached = [fresh_process((0.0,)) for _ in range(3)]
    rows = [
        [
            "first equilibria_grid call in a fresh process (imports, cached kernels)",
            fmt_s(statistics.median(c["wall"] for c in cached)),
            fmt_s(statistics.median(c["cpu"] for c in cached)),
            "",
            "",
        ]
    ]
    with tempfile.TemporaryDirectory() as tmp:
        cold = fresh_process((0.0, 0.1), cache_dir=tmp)
    rows.append(
        [
            "first calls W = 0 and W > 0, kernels compiled from scratch (once per install)",
            fmt_s(cold["wall"]),
            fmt_s(cold["cpu"]),
            "",
            "",
        ]
    )
    return rows


def bending_rows(pts, membrane_cold, membrane_warm):
    """Per-point times of ``bending_equilibria`` (new Gamma each call / same Gamma) and the largest
    relative deviation of every equilibrium from the solve_bvp oracle at a few points."""
    from elastocap.statics.bending import bending_equilibria
    from elastocap.statics.bending.structure import model_of
    from elastocap.statics.bending.structure import structure as bending_structure

    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
    from bending_bvp import solve_bending_bvp

    rows = []
    for w in (0.0, 0.01):

        def cold(w=w):
            bending_structure.cache_clear()
            model_of.cache_clear()
            for g, h in pts:
                bending_equilibria(float(g), float(h), bending=1e-4, adhesion=w)

        def warm(w=w):
            for h in np.geomspace(0.5, 300, 100):
                bending_equilibria(100.0, float(h), bending=1e-4, adhesion=w)

        t = median_time(cold, repeats=3) / len(pts)
        rows.append(
            [
                f"bending beta = 1e-4, W = {w:g}, one point (new Gamma each call)",
                f"{t * 1e6:.0f} us",
                f"<= 2x membrane ({2 * membrane_cold * 1e6:.0f} us): {t / membrane_cold:.0f}x",
            ]
        )
        t = median_time(warm, repeats=3) / 100
        rows.append(
            [
                f"bending beta = 1e-4, W = {w:g}, one point (same Gamma, cached)",
                f"{t * 1e6:.0f} us",
                f"<= 2x membrane ({2 * membrane_warm * 1e6:.0f} us): {t / membrane_warm:.0f}x",
            ]
        )
    worst = 0.0
    for g, h, b, w in ((100.0, 7.0, 1e-4, 0.0), (1000.0, 20.0, 1e-3, 0.1), (10.0, 2.0, 1e-2, 0.5)):
        for e in bending_equilibria(g, h, bending=b, adhesion=w):
            r = solve_bending_bvp(
                g,
                h,
                b,
                r_m=e.r_m * (1 + 1e-3),
                q=e.pressure * (1 + 1e-3),
                c=(e.c * (1 - 1e-3) if e.contact else None),
                adhesion=w,
            )
            worst = max(worst, abs(r["r_m"] / e.r_m - 1), abs(r["h_m"] / e.h_m - 1), abs(r["force"] / e.force - 1))
    rows.append(["  accuracy: max relative deviation from solve_bvp (8 equilibria)", f"{worst:.1e}", "<= 1e-7"])
    return rows


def bending_table():
    """The ``--bending`` rows: the sheet with bending beside the membrane, one point at a time."""
    rng = np.random.default_rng(1)
    pts = list(zip(10 ** rng.uniform(-2, 5, 40), 10 ** rng.uniform(-0.4, 2.5, 40)))

    def cold():
        structure.cache_clear()
        for g, h in pts:
            equilibria(float(g), float(h))

    def warm_row():
        for h in np.geomspace(0.5, 300, 100):
            equilibria(100.0, float(h))

    t_cold = median_time(cold, repeats=5) / len(pts)
    t_warm = median_time(warm_row, repeats=5) / 100
    rows = [
        ["membrane, one point (new Gamma each call)", f"{t_cold * 1e6:.0f} us", ""],
        ["membrane, one point (same Gamma, cached)", f"{t_warm * 1e6:.0f} us", ""],
    ]
    print_table(rows + bending_rows(pts, t_cold, t_warm), ["case", "median", "target"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="300 x 300 grids and 1e5 batch points, 3 repeats")
    ap.add_argument("--before", metavar="SRC", help="also time the single-point rows with the elastocap in SRC")
    ap.add_argument("--points-json", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--bending", action="store_true", help="only the rows of the sheet with bending")
    ap.add_argument("--points", action="store_true", help="only the point-by-point and fresh-process rows")
    args = ap.parse_args()
    if args.bending:
        bending_table()
        return
    repeats = 3 if args.quick else 5
    if args.points_json:
        print(
            json.dumps(
                {"path": os.path.dirname(elastocap.__file__), "rows": point_rows(repeats), "results": point_results()}
            )
        )
        return
    from elastocap.statics import equilibria_grid

    print(
        f"elastocap {elastocap.__version__} from {os.path.dirname(elastocap.__file__)}; "
        f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
    )
    equilibria_grid([1.0, 100.0], [2.0, 8.0])  # load the compiled kernels
    equilibria_grid([1.0, 100.0], [2.0, 8.0], adhesion=0.1)
    point_table(args, repeats)
    if not args.points:
        grid_table(args, repeats)
    print(f"\nload average at the end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
