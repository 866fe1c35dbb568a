"""Measurements of the bending dynamics (``docs/bending.md`` quotes these tables).

Sections (``python benchmarks/bending_dynamics.py [order limit seal peeling speed]``, all but ``speed``
by default):

``order``    F(t) at t = 1e-4, 1e-3, 1e-2 on 40..320 smooth graded cells (Gamma = 100, H_inf = 5,
             beta = 1e-4 and Gamma = 10, beta = 1e-3; sharp model), and the observed orders.
``limit``    F_beta(t)/F_0(t) - 1 at t in [1e-5, 1e-2] for beta = 1e-4 .. 1e-7 (Gamma = 100,
             H_inf = 5, 320 cells), and its ratio per decade of beta (sqrt(10) = 3.16 expected).
``seal``     the touchdown at Gamma = 1000, H_inf = 5 for eps = 1e-3 .. 1.25e-4 and beta = 1e-5,
             1e-4: seal and reopening times (``elastocap.asymptotics.film_study``), R_M at the
             reopening, F(1), F(10), the smallest gap, and the same on 640 cells for two of them.
``peeling``  along those runs, the speed of the blister's peeling front against the laws of
             ``elastocap.asymptotics.peeling`` (Lister, Peng & Neufeld 2013): bending with the
             measured edge curvature, and pulling with the measured slope.
``speed``    CPU seconds of the sheet's dynamics, each in a fresh process (``speed --base DIR``:
             also with the code of the checkout ``DIR``, alternating, medians of 3): the first and
             the second ``simulate(100, 5, 1e-3, bending=1e-4)`` of a process (warm numba cache:
             the first loads the kernels), and the main job's sheet runs -- the 12 adhesion-map
             tests (``elastocap.paperdata.adhesion_map`` axes, 80 cells) and the three shipped
             experiment protocols with the sheet -- with the outcomes.  The steps of the
             dimple and touchdown rows are ``benchmarks/dynamics.py --cases bb,tb1000``.

Recorded, ``speed --base`` against the commit before the sheet's compiled step (2-core machine
shared with other jobs, load 2-3; CPU s, medians of 3)::

    run                            cpu before [s]  outcome before  cpu after [s]  outcome after
    -------------------------------------------------------------------------------------------
    first                          1.991                           0.377
    second                         0.084                           0.058
    map W=0 film=5 nm wait=4 s     1.116           detached        0.551          detached
    map W=0 film=5 nm wait=15 s    0.152           detached        0.076          detached
    map W=0 film=200 nm wait=4 s   0.276           detached        0.148          detached
    map W=0 film=200 nm wait=15 s  0.358           detached        0.171          detached
    map W=1 film=5 nm wait=4 s     0.163           held            0.096          held
    map W=1 film=5 nm wait=15 s    0.156           held            0.086          held
    map W=1 film=200 nm wait=4 s   0.975           detached        0.450          detached
    map W=1 film=200 nm wait=15 s  1.297           detached        0.582          detached
    map W=2 film=5 nm wait=4 s     1.311           failed          0.644          failed
    map W=2 film=5 nm wait=15 s    1.313           failed          0.636          failed
    map W=2 film=200 nm wait=4 s   1.565           detached        0.709          detached
    map W=2 film=200 nm wait=15 s  1.974           detached        0.878          detached
    experiment-1 (sheet)           2.276           detached        1.841          detached
    experiment-2 (sheet)           1.970           detached        1.774          detached
    experiment-3 (sheet)           1.473           failed          0.907          failed
    total of the main job's runs   16.37                           9.55

("first" includes loading the cached kernels, 1.9 s of compiling before: the dry annulus' kernels
were not cached; the first map test of a process also loads the lab's.)  The steps, iterations and
accuracies of the dimple and touchdown rows, ``benchmarks/dynamics.py --cases b,bb,tb1000 --base``
(the same machine, medians of 3)::

    case                                       cpu before [s]  cpu after [s]  steps before/after  accuracy before/after
    b  dimple Gamma=100, H=5, 1e4 (membrane)   0.052           0.051          562 / 562           |dF/F| vs Richardson 7.7e-07 / 7.7e-07
    bb dimple Gamma=100, H=5, beta=1e-4        0.202           0.098          587 / 586           |dF/F| vs Richardson 4.0e-06 / 4.0e-06
    tb touchdown Gamma=1000, H=5, beta=1e-4    1.031           0.572          2336 / 2306         |dF/F| vs 2x cells 1.5e-05 / 1.3e-05

The main job, ``python -m elastocap paper -o DIR`` (default jobs, the explorer; CPU of all its
processes), 17:33-17:45, before (``git archive`` of the commit before) and after alternately, load
1.3-2.5: warm (each tree run before), before 66.1 / 60.0 s CPU (34.5-53.5 s wall), after 48.2 /
50.3 / 49.5 s CPU (26.1, 42.1, 26.9 s wall); cold (fresh copies, numba compiling), before 100.4 s
CPU / 55.7 s wall, after 104.7 s / 65.1 s: the warm-up that compiles the dynamics kernels
(``elastocap._paper_workers.compile_dynamics``, alone in a fresh cache: 34.2 -> 56.0 s CPU, the
sheet's whole step ~15 s of it) is on the cold job's critical path.  The figures are those of
before (fig. 6d within 3/255 in 456 pixels), the claims page the same but for its times.

The outcomes are the same; the hold times of the map's detaching tests moved by up to 1.4 %
(W = 2, 200 nm, 15 s: 0.0848 -> 0.0860 s), inside their own integration error: the Python step at
rtol = 1e-6 is 1.2 % from itself at rtol = 1e-8 there, and the two steppers agree to 1.2e-4 at 1e-8.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

from elastocap.asymptotics import film_study as fs
from elastocap.asymptotics.peeling import (
    bending_peeling_speed,
    bending_tip_constant,
    peeling_front,
    pulling_peeling_speed,
)
from elastocap.dynamics import Mesh, simulate
from elastocap.physics import Physics

SEAL_EPS = (1e-3, 5e-4, 2.5e-4, 1.25e-4)
SEAL_BETAS = (1e-5, 1e-4)
#: the membrane's sealed stage (docs/film.md, meshes graded to the seal from the start)
MEMBRANE_REOPEN = {1e-3: 27.8, 5e-4: 43.6, 2.5e-4: 64.3, 1.25e-4: 87.1}


def section_order():
    print("## order: F(t) on smooth graded meshes (sharp model), rtol 1e-9")
    times = [1e-4, 1e-3, 1e-2]
    for g, h, beta in ((100.0, 5.0, 1e-4), (10.0, 5.0, 1e-3)):
        F = []
        for n in (40, 80, 160, 320):
            r = simulate(
                g, h, 1e-2, bending=beta, film=0, mesh=Mesh.graded(n, smooth=True), times=times, rtol=1e-9, atol=1e-13
            )
            F.append(r.force[1:])
            print(f"Gamma={g:g} H_inf={h:g} beta={beta:g} n={n}: " + " ".join(f"{f:.8f}" for f in F[-1]))
        d = np.abs(np.diff(np.array(F), axis=0))
        print(
            "  orders (40/80/160, 80/160/320) at t = 1e-4, 1e-3, 1e-2:", np.round(np.log2(d[:-1] / d[1:]), 3).tolist()
        )


def section_limit():
    print("## limit: F_beta/F_0 - 1 (Gamma = 100, H_inf = 5, 320 cells, sharp model)")
    times = np.geomspace(1e-5, 1e-2, 13)
    kw = dict(film=0, times=times, rtol=1e-9, atol=1e-13)
    f0 = simulate(100.0, 5.0, 1e-2, mesh=Mesh.graded(320), **kw).force[1:]
    dev = []
    for beta in (1e-4, 1e-5, 1e-6, 1e-7):
        dev.append(
            simulate(100.0, 5.0, 1e-2, bending=beta, mesh=Mesh.graded(320, smooth=True), **kw).force[1:] / f0 - 1
        )
        print(f"beta={beta:g}: " + " ".join(f"{v:.2e}" for v in dev[-1]))
    dev = np.array(dev)
    for a, b in zip((1e-4, 1e-5, 1e-6), (1e-5, 1e-6, 1e-7)):
        k = (1e-4, 1e-5, 1e-6).index(a)
        ratio = dev[k] / dev[k + 1]
        print(f"  ratio {a:g}/{b:g}: min {ratio.min():.3f} max {ratio.max():.3f}")


def seal_run(beta, eps, n=320):
    t_end = {1e-3: 60.0, 5e-4: 80.0, 2.5e-4: 120.0, 1.25e-4: 160.0}[eps]
    times = np.concatenate([np.geomspace(1e-5, 0.5, 40), np.arange(1.0, t_end + 1e-9, 1.0)])
    return simulate(1000.0, 5.0, t_end, physics=Physics(film=eps, bending=beta), times=times, mesh=n)


def section_seal(runs):
    print("## seal: Gamma = 1000, H_inf = 5 (membrane t_reopen from docs/film.md)")
    print(
        "| beta | eps | cells | t_seal | t_reopen | ratio | R_M at reopen | F(1) | F(10) | min H/eps "
        "| steps | membrane t_reopen |"
    )
    print("(ratio: t_reopen against eps twice as thick on the same mesh)")
    prev = {}
    for (beta, eps, n), r in runs.items():
        t_open = fs.reopen_time(r)
        k = min(int(np.searchsorted(r.t, t_open)), len(r.t) - 1)
        ratio = f"{t_open / prev[beta, n, 2 * eps]:.3f}" if (beta, n, 2 * eps) in prev else ""
        prev[beta, n, eps] = t_open
        print(
            f"| {beta:g} | {eps:g} | {n} | {fs.seal_time(r):.4g} | {t_open:.4g} | {ratio} | {r.r_m[k]:.4f} "
            f"| {np.interp(1.0, r.t, r.force):.5f} | {np.interp(10.0, r.t, r.force):.5f} "
            f"| {min(r.h.min(), r.h_min.min()) / eps:.3f} | {r.stats['nsteps']} | {MEMBRANE_REOPEN[eps]} |"
        )


def section_peeling(runs):
    print(
        f"## peeling: U against the laws (K = {bending_tip_constant():.5f}); quartiles over the "
        "sealed stage (t from 1 to the reopening)"
    )
    print("| beta | eps | outputs | U/U_bend (kappa) | U/U_pull (theta) | theta/(sqrt(beta) kappa) | l_p/sqrt(beta) |")
    for (beta, eps, n), r in runs.items():
        if n != 320:
            continue
        t_open = fs.reopen_time(r)
        ks = [k for k in range(len(r.t)) if 1.0 <= r.t[k] <= t_open]
        fronts = [(r.t[k], peeling_front(r, k)) for k in ks]
        fronts = [(t, p) for t, p in fronts if p is not None]
        t = np.array([t for t, _ in fronts])
        rf = np.array([p.radius for _, p in fronts])
        speed = np.gradient(rf, t)
        bend = np.array(
            [u / bending_peeling_speed(beta, 1000.0, p.film, p.curvature) for u, (_, p) in zip(speed, fronts)]
        )
        pull = np.array([u / pulling_peeling_speed(beta, 1000.0, p.film, p.slope) for u, (_, p) in zip(speed, fronts)])
        geo = np.array([p.slope / (np.sqrt(beta) * p.curvature) for _, p in fronts])
        tip = np.array([p.tip / np.sqrt(beta) for _, p in fronts])

        def q(a):
            return "{:.2f} / {:.2f} / {:.2f}".format(*np.percentile(a[1:-1], [25, 50, 75]))

        print(f"| {beta:g} | {eps:g} | {len(fronts)} | {q(bend)} | {q(pull)} | {q(geo)} | {q(tip)} |")


def _speed_child():
    """One repeat of ``speed`` in this (fresh) process: JSON on the last line of stdout."""
    out = {}
    for key in ("first", "second"):
        c = time.process_time()
        simulate(100.0, 5.0, 1e-3, bending=1e-4)
        out[key] = [time.process_time() - c, ""]
    from elastocap.lab.adhesion_map import adhesion_map_point
    from elastocap.paperdata import adhesion_map as am
    from elastocap.paperdata import lab

    for w in am.MAP_ADHESIONS:
        for f in am.MAP_FILMS_NM:
            for t in am.MAP_WAITS:
                c = time.process_time()
                r = adhesion_map_point(w, f, t, am.MAP_VISCOSITIES[0], cells=am.MAP_CELLS)
                out[f"map W={w:g} film={f:g} nm wait={t:g} s"] = [time.process_time() - c, r["outcome"]]
    for name in ("experiment-1", "experiment-2", "experiment-3"):
        c = time.process_time()
        r = lab.experiment_protocol_run(name, None, None, sheet_model="bending")
        out[f"{name} (sheet)"] = [time.process_time() - c, r.status]
    print(json.dumps(out))


def _speed_run(src):
    env = dict(os.environ, PYTHONPATH=src) if src else dict(os.environ)
    cmd = [sys.executable, os.path.abspath(__file__), "--speed-child"]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True, cwd=os.path.dirname(cmd[1]))
    return json.loads(done.stdout.strip().splitlines()[-1])


def section_speed(base=None, repeat=3):
    from _timing import print_table

    codes = {"after": None} if base is None else {"before": os.path.join(os.path.abspath(base), "src"), "after": None}
    got = {k: [] for k in codes}
    for _ in range(repeat):
        for k, src in codes.items():
            got[k].append(_speed_run(src))
    names = list(got["after"][0])
    rows, totals = [], {k: 0.0 for k in codes}
    for name in names:
        row = [name]
        for k in codes:
            cpu = statistics.median(r[name][0] for r in got[k])
            totals[k] += cpu if name not in ("first", "second") else 0.0
            row += [f"{cpu:.3f}", got[k][0][name][1]]
        rows.append(row)
    rows.append(["total of the main job's runs"] + sum(([f"{totals[k]:.2f}", ""] for k in codes), []))
    print_table(rows, ["run"] + sum(([f"cpu {k} [s]", f"outcome {k}"] for k in codes), []))


def main(argv=None):
    args = list(argv if argv is not None else sys.argv[1:])
    if args == ["--speed-child"]:
        return _speed_child()
    if "speed" in args:
        base = args[args.index("--base") + 1] if "--base" in args else None
        section_speed(base)
        return None
    sections = args or ["order", "limit", "seal", "peeling"]
    if "order" in sections:
        section_order()
    if "limit" in sections:
        section_limit()
    if "seal" in sections or "peeling" in sections:
        runs = {(b, e, 320): seal_run(b, e) for b in SEAL_BETAS for e in SEAL_EPS}
        if "seal" in sections:
            for e in (1e-3, 2.5e-4):
                runs[1e-4, e, 640] = seal_run(1e-4, e, 640)
            section_seal(runs)
        if "peeling" in sections:
            section_peeling(runs)


if __name__ == "__main__":
    main()
