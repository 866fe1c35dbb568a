"""Thin-film (regularised) dynamics: convergence in eps, touchdown, the seal, contact and drainage.

Prints Markdown tables (docs/film.md quotes them).  Sections (all by default):

* ``limit``    -- runs without touchdown: max |F/F_sharp - 1| against eps and the observed rate
                  (Pi = 2 eps^8/H^9: rate 8 while the gaps stay >> eps);
* ``steady``   -- the regularised steady state (t -> infinity) on 160/320/640 cells, Richardson
                  extrapolated, against the matched asymptotics and the sharp statics
                  (rate 8/9 without adhesion, 1 with);
* ``touchdown``-- Gamma = 1000 at H_inf = 5 and Gamma = 1e4 at H_inf = 10 to t = 1e4: F(t) for
                  eps, eps/2, eps/4 on the default 160- and 320-cell meshes, event times;
* ``seal``     -- the sealed stage on meshes resolving the meniscus edge layer: H_M against the
                  sealed-meniscus law, the ring law, the reopening time against eps;
* ``dimple``   -- Gamma = 10, H_inf = 2.5 and Gamma = 100, H_inf = 5: contact time of the neck
                  (against the sharp run and eq:DimpleScaling) and drain time of the dimple;
* ``adhesion`` -- Gamma = 100, H_inf = 5, W = 0.01 and 0.1: contact and drain times, end state
                  against the statics with the same W;
* ``timing``   -- median wall time (``--repeat``) of the touchdown runs beside Gamma = 100.

Single-run wall times are printed for orientation only: the machine is shared (2 cores) and
they vary by 2x with load; only the ``timing`` section takes medians.

Run: ``PYTHONPATH=src python benchmarks/film.py [section ...] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

from elastocap import equilibria, simulate
from elastocap.asymptotics import film as af
from elastocap.asymptotics import film_study as fs
from elastocap.dynamics import Mesh, default_mesh
from elastocap.physics import Physics

EPS = (1e-3, 5e-4, 2.5e-4)
REPORT_TIMES = (1e-3, 1.0, 10.0, 100.0, 1e3, 1e4)


def table(headers, rows):
    print("| " + " | ".join(headers) + " |")
    print("|" + "|".join("---" for _ in headers) + "|")
    for r in rows:
        print("| " + " | ".join(str(c) for c in r) + " |")
    print()


def g(x, digits=4):
    return "nan" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}g}"


def statics(gamma, hinf, adhesion=0.0):
    return [e for e in equilibria(gamma, hinf, adhesion=adhesion) if e.contact and e.stable][-1]


def meniscus_mesh(gamma, hinf, eps, n=320, refinement=None, width=None):
    """Mesh whose last cells (~eps/90 wide in xi by default) resolve the sealed meniscus layer
    H_M/|H'(R_M)| (about eps/15 at Gamma = 1000 just after the seal, eps/60 before it reopens)."""
    return Mesh.graded(
        n,
        refinement=1350.0 * 1e-3 / eps if refinement is None else refinement,
        width=2.0 * eps if width is None else width,
        neck=default_mesh(gamma, hinf).spec["neck"],
    )


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def at_times(r, quantity, times):
    y = getattr(r, quantity)
    return [
        float(np.interp(math.log(t), np.log(r.t[1:]), y[1:])) if t <= r.t[-1] * (1 + 1e-12) else math.nan for t in times
    ]


# ----------------------------------------------------------------------------- sections
def section_limit():
    print("## Runs without touchdown: F(t) -> the sharp model\n")
    cases = [(1.0, 5.0, 1e2), (10.0, 5.0, 1e2), (100.0, 5.0, 300.0), (10.0, 2.5, 10.0)]
    epss = (4e-3, 2e-3, 1e-3, 5e-4)
    rows = []
    for gamma, hinf, t_end in cases:
        sharp = simulate(gamma, hinf, t_end, film=0, mesh=160)
        devs = [fs.max_relative_deviation(simulate(gamma, hinf, t_end, film=e, mesh=160), sharp) for e in epss]
        rates = [math.log2(a / b) if a > 0 and b > 0 else math.nan for a, b in zip(devs, devs[1:])]
        rows.append(
            [f"{gamma:g}", f"{hinf:g}", f"{t_end:g}", g(float(sharp.h_min.min()), 3)]
            + [g(d, 3) for d in devs]
            + [", ".join(g(x, 3) for x in rates)]
        )
    table(["Gamma", "H_inf", "t_end", "min H_min (sharp)"] + [f"eps={e:g}" for e in epss] + ["rate log2(ratio)"], rows)


def section_steady():
    print("## Regularised steady state against the statics\n")
    cases = [
        (1000.0, 5.0, 0.0),
        (1e4, 10.0, 0.0),
        (100.0, 5.0, 0.0),
        (10.0, 2.5, 0.0),
        (100.0, 5.0, 0.01),
        (100.0, 5.0, 0.1),
    ]
    for gamma, hinf, w in cases:
        st = statics(gamma, hinf, w)
        rows, dfs, epss = [], [], (1e-3, 5e-4, 2.5e-4, 1.25e-4)
        for eps in epss:
            model = Physics(film=eps, adhesion=w)
            f = []
            for n in (160, 320, 640):
                try:
                    f.append(fs.regularised_steady_state(gamma, hinf, model, n).force)
                except RuntimeError:
                    f.append(math.nan)
            rich = fs.richardson(f[1], f[2])
            asym = af.regularised_equilibrium_asymptotic(gamma, hinf, model)
            dfs.append(asym.force - st.force)
            rows.append(
                [
                    f"{eps:g}",
                    f"{f[0]:.8f}",
                    f"{f[1]:.8f}",
                    f"{f[2]:.8f}",
                    f"{rich:.8f}",
                    f"{asym.force:.8f}",
                    g(rich / asym.force - 1, 2),
                    g(asym.force / st.force - 1, 4),
                ]
            )
        rates = fs.local_exponents(epss, dfs)
        print(
            f"Gamma = {gamma:g}, H_inf = {hinf:g}, W = {w:g}: statics F = {st.force:.8f}; "
            f"observed rate of F - F_statics: {', '.join(f'{x:.4f}' for x in rates)} "
            f"(predicted {af.STEADY_STATE_EXPONENT[w > 0]:.4f})\n"
        )
        table(
            ["eps", "160", "320", "640", "Richardson(320,640)", "asymptotic", "disc/asym - 1", "asym/statics - 1"], rows
        )


def section_touchdown():
    print("## Touchdown runs to t = 1e4 (default meshes)\n")
    for gamma, hinf in ((1000.0, 5.0), (1e4, 10.0)):
        st = statics(gamma, hinf)
        r_open, f_open = af.reopening_radius(gamma, hinf)
        print(
            f"Gamma = {gamma:g}, H_inf = {hinf:g}: statics F = {st.force:.6f}, R_M = {st.r_m:.4f};"
            f" reopening radius R_open = {r_open:.4f}, F_open = {f_open:.4f}\n"
        )
        rows = []
        for n in (160, 320):
            for eps in EPS:
                r, wall = timed(lambda: simulate(gamma, hinf, 1e4, film=eps, mesh=n))
                ends = fs.regularised_steady_state(gamma, hinf, Physics(film=eps), start=r)
                rows.append(
                    [n, f"{eps:g}", r.status]
                    + [f"{x:.5f}" for x in at_times(r, "force", REPORT_TIMES)]
                    + [
                        f"{ends.force:.6f}",
                        g(fs.seal_time(r), 3),
                        g(fs.reopen_time(r), 3),
                        g(min(r.h.min(), r.h_min.min()) / eps, 4),
                        g(float(np.max(np.abs(r.volume_error))), 2),
                        r.stats["nsteps"],
                        f"{wall:.1f}",
                    ]
                )
        table(
            ["cells", "eps", "status"]
            + [f"F(t={t:g})" for t in REPORT_TIMES]
            + ["steady F (run's mesh)", "t_seal", "t_reopen", "min H/eps", "max abs(dV)", "steps", "wall s"],
            rows,
        )


def section_seal():
    print("## The sealed stage on meniscus-resolving meshes (320 cells, last cells ~eps/90)\n")
    for gamma, hinf, t_end, epss in (
        (1000.0, 5.0, 200.0, (1e-3, 5e-4, 2.5e-4, 1.25e-4)),
        (1e4, 10.0, 300.0, (1e-3, 5e-4)),
    ):
        rows, reopen = [], []
        for eps in epss:
            model = Physics(film=eps)
            r, wall = timed(lambda: simulate(gamma, hinf, t_end, physics=model, mesh=meniscus_mesh(gamma, hinf, eps)))
            ks = [k for k in range(2, len(r.t) - 1) if 4e-3 < r.t[k] < 0.1]
            hm = [r.h_m[k] / af.sealed_meniscus_height(gamma, hinf, r.r_m[k], model) - 1 for k in ks]
            ring = [fs.meniscus_ring(r, k) for k in ks]
            rl = [x.speed * x.width / (af.ring_flux(x.h_m, model) / x.h_m) for x in ring]
            t_open = fs.reopen_time(r)
            reopen.append(t_open)
            rows.append(
                [
                    f"{eps:g}",
                    r.status,
                    g(fs.seal_time(r), 4),
                    g(max(np.abs(hm)), 2),
                    f"{min(rl):.3f}-{max(rl):.3f}",
                    g(t_open, 4),
                    g(float(np.interp(t_open, r.t, r.r_m)), 4),
                    g(fs.crossing_time(r.t, r.r_m, 0.9), 4),
                    *[f"{x:.5f}" for x in at_times(r, "force", (1.0, 10.0, 100.0))],
                    r.stats["nsteps"],
                    f"{wall:.1f}",
                ]
            )
        ratios = [b / a for a, b in zip(reopen, reopen[1:])]
        print(
            f"Gamma = {gamma:g}, H_inf = {hinf:g}: R_open = {af.reopening_radius(gamma, hinf)[0]:.4f}; "
            f"reopening-time ratios per halving of eps: {', '.join(f'{x:.3f}' for x in ratios)}\n"
        )
        table(
            [
                "eps",
                "status",
                "t_seal",
                "max abs(H_M/law - 1), t<0.1",
                "U l / ring law, t<0.1",
                "t_reopen",
                "R_M at reopen",
                "t(R_M=0.9)",
                "F(1)",
                "F(10)",
                "F(100)",
                "steps",
                "wall s",
            ],
            rows,
        )
    print("Resolution of the sealed stage, eps = 1e-3 (meniscus grading: density ratio, width):\n")
    rows = []
    for gamma, hinf, t_end, meshes in (
        (
            1000.0,
            5.0,
            60.0,
            [
                (160, None, None),
                (320, None, None),
                (320, 3.0, 0.06),
                (320, 1000.0, 2e-3),
                (320, 1350.0, 2e-3),
                (640, 1350.0, 2e-3),
            ],
        ),
        (
            1e4,
            10.0,
            120.0,
            [
                (320, None, None),
                (320, 1350.0, 2e-3),
                (320, 4000.0, 2e-3),
                (640, 4000.0, 2e-3),
                (320, 8000.0, 2e-3),
                (320, 40000.0, 5e-4),
            ],
        ),
    ):
        for n, ref, wid in meshes:
            mesh = default_mesh(gamma, hinf, n) if ref is None else meniscus_mesh(gamma, hinf, 1e-3, n, ref, wid)
            r, wall = timed(lambda: simulate(gamma, hinf, t_end, film=1e-3, mesh=mesh))
            rows.append(
                [
                    f"{gamma:g}",
                    n,
                    "default" if ref is None else f"{ref:g}, {wid:g}",
                    g(float(np.diff(mesh.faces).min()), 2),
                    r.status,
                    g(float(np.interp(1.0, r.t, r.h_m)) / 1e-3, 4),
                    g(
                        af.sealed_meniscus_height(gamma, hinf, float(np.interp(1.0, r.t, r.r_m)), Physics(film=1e-3))
                        / 1e-3,
                        4,
                    ),
                    g(fs.reopen_time(r), 4),
                    f"{float(np.interp(10.0, r.t, r.force)):.5f}",
                    r.stats["nsteps"],
                    f"{wall:.1f}",
                ]
            )
    table(
        [
            "Gamma",
            "cells",
            "grading",
            "last cell",
            "status",
            "H_M/eps at t=1",
            "law at R_M(1)",
            "t_reopen",
            "F(10)",
            "steps",
            "wall s",
        ],
        rows,
    )


def section_dimple():
    print("## Contact time and drain time of the dimple\n")
    for gamma, hinf, t_end in ((10.0, 2.5, 1e6), (100.0, 5.0, 1e7)):
        sharp = simulate(gamma, hinf, t_end, film=0, mesh=320)
        rows, prev = [], None
        for eps in (2e-3, 1e-3, 5e-4, 2.5e-4):
            model = Physics(film=eps)
            r, wall = timed(lambda: simulate(gamma, hinf, t_end, film=eps, mesh=320))
            pred = af.contact_time_prediction(gamma, hinf, model)
            t_c, t_d = fs.contact_time(r), fs.drain_time(r)
            t_cs = fs.crossing_time(sharp.t, sharp.h_min, 2 * pred.film_thickness, falling=True)
            asym = af.regularised_equilibrium_asymptotic(gamma, hinf, model)
            rows.append(
                [
                    f"{eps:g}",
                    g(pred.film_thickness / eps, 4),
                    g(t_c, 4),
                    g(t_cs, 4),
                    g(pred.t_film, 4),
                    g(t_c / prev[0], 4) if prev else "",
                    g(t_d, 4),
                    g(t_d / prev[1], 4) if prev else "",
                    f"{r.force[-1]:.7f}",
                    f"{asym.force:.7f}",
                    g(r.h_min.min() / eps, 4),
                    f"{wall:.1f}",
                ]
            )
            prev = (t_c, t_d)
        print(
            f"Gamma = {gamma:g}, H_inf = {hinf:g} (320 cells, to t = {t_end:g}); sharp run: "
            f"H(0) = {sharp.h_center[-1]:.3g} at the end; predicted t_c ratio 2^(16/9) = "
            f"{2 ** (16 / 9):.3f}, drain-time models 2^(16/9) (pinned neck) .. 2^(20/9) = {2 ** (20 / 9):.3f} (film ring)\n"
        )
        table(
            [
                "eps",
                "h_f/eps",
                "t_c film",
                "t_c sharp run",
                "t_c law",
                "t_c ratio",
                "t_drain",
                "t_drain ratio",
                "F(end)",
                "F asymptotic",
                "min H/eps",
                "wall s",
            ],
            rows,
        )


def section_adhesion():
    print("## Adhesion: Gamma = 100, H_inf = 5 to t = 1e7 (320 cells)\n")
    rows = []
    for w in (0.0, 0.01, 0.1):
        st = statics(100.0, 5.0, w)
        for eps in (2e-3, 1e-3):
            model = Physics(film=eps, adhesion=w)
            r, wall = timed(lambda: simulate(100.0, 5.0, 1e7, film=eps, adhesion=w, mesh=320))
            steady = fs.regularised_steady_state(100.0, 5.0, model, start=r)
            resolved = fs.regularised_steady_state(
                100.0, 5.0, model, Mesh.graded(640, neck=(st.c / st.r_m, 0.003, 300.0))
            )
            asym = af.regularised_equilibrium_asymptotic(100.0, 5.0, model)
            rows.append(
                [
                    f"{w:g}",
                    f"{eps:g}",
                    g(fs.contact_time(r), 4),
                    g(fs.drain_time(r), 4),
                    f"{r.force[-1]:.7f}",
                    steady.start,
                    f"{steady.force:.7f}",
                    f"{resolved.force:.7f}",
                    f"{asym.force:.7f}",
                    f"{st.force:.7f}",
                    g(steady.force / st.force - 1, 3),
                    g(asym.force / st.force - 1, 3),
                    f"{wall:.1f}",
                ]
            )
    table(
        [
            "W",
            "eps",
            "t_c",
            "t_drain",
            "F(1e7)",
            "steady from",
            "steady (run mesh)",
            "steady (640, edge-refined)",
            "asymptotic",
            "statics(W)",
            "run/statics - 1",
            "asym/statics - 1",
            "wall s",
        ],
        rows,
    )


def section_timing(repeat):
    print(f"## Wall time, median of {repeat} (default 320-cell mesh, film 1e-3)\n")
    rows = []
    for gamma, hinf in ((100.0, 5.0), (1000.0, 5.0), (1e4, 10.0)):
        walls, r = [], None
        for _ in range(repeat):
            r, wall = timed(lambda: simulate(gamma, hinf, 1e4, film=1e-3))
            walls.append(wall)
        rows.append(
            [
                f"{gamma:g}",
                f"{hinf:g}",
                r.status,
                r.stats["nsteps"],
                r.stats["njev"],
                f"{statistics.median(walls):.2f}",
                f"{min(walls):.2f}-{max(walls):.2f}",
            ]
        )
    table(["Gamma", "H_inf", "status", "steps", "Jacobians", "median wall s", "range"], rows)


SECTIONS = {
    "limit": section_limit,
    "steady": section_steady,
    "touchdown": section_touchdown,
    "seal": section_seal,
    "dimple": section_dimple,
    "adhesion": section_adhesion,
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    names = [*SECTIONS, "timing"]
    parser.add_argument("sections", nargs="*", help=f"sections to run, of {names} (default: all)")
    parser.add_argument("--repeat", type=int, default=3, help="repeats of the timing section")
    args = parser.parse_args()
    bad = [s for s in args.sections if s not in names]
    if bad or args.repeat < 1:
        parser.error(f"sections must be among {names} and --repeat >= 1, got {bad or args.repeat}")
    chosen = args.sections or names
    for name in chosen:
        t0 = time.perf_counter()
        if name == "timing":
            section_timing(args.repeat)
        else:
            SECTIONS[name]()
        print(f"_(section {name}: {time.perf_counter() - t0:.0f} s)_\n", flush=True)


if __name__ == "__main__":
    main()
