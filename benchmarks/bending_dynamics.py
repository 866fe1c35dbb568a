"""Measurements of the bending dynamics (``docs/bending.md`` quotes these tables).

Sections (``python benchmarks/bending_dynamics.py [order limit seal peeling]``, all by default):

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
"""

from __future__ import annotations

import sys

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


def main(argv=None):
    sections = (argv if argv is not None else sys.argv[1:]) or ["order", "limit", "seal", "peeling"]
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
