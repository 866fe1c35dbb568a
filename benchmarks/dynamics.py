"""Benchmark of the lubrication-dynamics solver (issue 3), printing a table of medians.

nfev counts every right-hand-side call (for the naive variant that includes the dense
finite-difference Jacobians).  Wall times on the shared 2-core machine vary with load.

Cases: (a) Gamma = 1, H_inf = 5 to t = 100; (b) Gamma = 100, H_inf = 5 to t = 1e4 (the dimple);
(c) Gamma = 10, H_inf = 2.5 to t = 1e6.  For each: median wall time over ``--repeat`` runs,
steps, Jacobian evaluations, final force error against the statics package (F_inf; for the
contacting cases this includes the physical t^(-1/4) lag of eq:algFdecay) and against a run on a
mesh twice as fine.  Case (d): Gamma = 10, H_inf = 2.5 to t = 1e7 (the late dimple, issue 4):
the default mesh with the plain adaptive refinement against the dimple mesh of
``elastocap.asymptotics.compare`` (ungraded meniscus, neck-following ``adapt="follow"``), with
F_inf - F(1e7) and its error against the Richardson reference of the dimple mesh on 2x, 4x cells.
Extra rows: our solver on the paper's uniform 800-cell mesh (case b, the
accuracy reference of the issue), and a straightforward method-of-lines version -- uniform mesh,
``solve_ivp(method="BDF")`` with a finite-difference Jacobian (no ``jac``) -- under a wall-time cap.

Run: ``/work/venv/bin/python benchmarks/dynamics.py [--repeat 3] [--cap 30]``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from elastocap.dynamics import Mesh, simulate
from elastocap.dynamics.discretization import Discretization
from elastocap.dynamics.solver import FIRST_STEP
from elastocap.statics import equilibria

CASES = {"a": (1.0, 5.0, 100.0), "b": (100.0, 5.0, 1e4), "c": (10.0, 2.5, 1e6)}
NAIVE_CELLS = 200
PAPER_CELLS = 800


class _Cap(Exception):
    pass


def static_force(g, h):
    return [e for e in equilibria(g, h) if e.stable][-1].force


def run_ours(g, h, t_end, repeat, mesh=None, cap=None):
    walls, res = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        progress = None
        if cap is not None:
            def progress(t, t0=t0):
                if time.perf_counter() - t0 > cap:
                    raise _Cap(t)
        try:
            res = simulate(g, h, t_end, mesh=mesh, times=[t_end], progress=progress)
        except _Cap as exc:
            return None, time.perf_counter() - t0, float(exc.args[0])
        walls.append(time.perf_counter() - t0)
    return res, statistics.median(walls), t_end


def run_naive(g, h, t_end, cap):
    """Uniform mesh, scipy BDF with its own finite-difference Jacobian, wall-time cap."""
    from scipy.integrate import solve_ivp

    disc = Discretization(Mesh.uniform(NAIVE_CELLS))
    y0 = disc.flat_state(h)
    state = {"t": 0.0, "nfev": 0}
    t0 = time.perf_counter()

    def fun(t, y):
        state["nfev"] += 1
        if time.perf_counter() - t0 > cap:
            raise _Cap
        state["t"] = max(state["t"], t)
        return disc.rhs(y, g, h)

    try:
        sol = solve_ivp(fun, (0.0, t_end), y0, method="BDF", rtol=1e-6, atol=1e-10,
                        first_step=FIRST_STEP)
        force = disc.diagnostics(sol.y[:, -1], g, h)["force"]
        return dict(wall=time.perf_counter() - t0, t=t_end, nfev=state["nfev"], njev=sol.njev,
                    steps=len(sol.t) - 1, force=force)
    except _Cap:
        return dict(wall=time.perf_counter() - t0, t=state["t"], nfev=state["nfev"],
                    njev=None, steps=None, force=None)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--cap", type=float, default=30.0, help="wall-time cap [s] of slow variants")
    ap.add_argument("--cases", default="abcd")
    args = ap.parse_args(argv)

    head = (f"{'case':<5}{'variant':<24}{'cells':>6}{'wall [s]':>10}{'steps':>7}{'njev':>6}"
            f"{'nfev':>8}{'t reached':>11}{'F(t_end)':>13}{'|dF|/F stat':>12}{'|dF|/F 2x':>11}")
    print(head)
    print("-" * len(head))
    for key in args.cases:
        if key == "d":
            dimple_rows(args.repeat)
            continue
        g, h, t_end = CASES[key]
        f_stat = static_force(g, h)
        res, wall, _ = run_ours(g, h, t_end, args.repeat)
        fine, _, _ = run_ours(g, h, t_end, 1, mesh=res.mesh.refined(2))
        F = res.force[-1]
        st = res.stats
        print(f"{key:<5}{'graded, exact jac':<24}{res.mesh.n:>6}{wall:>10.3f}{st['nsteps']:>7}"
              f"{st['njev']:>6}{st['nfev']:>8}{t_end:>11.3g}{F:>13.8f}"
              f"{abs(F / f_stat - 1):>12.2e}{abs(F / fine.force[-1] - 1):>11.2e}")
        if key == "b":
            fine4, _, _ = run_ours(g, h, t_end, 1, mesh=res.mesh.refined(4))
            f_ref = fine4.force[-1] + (fine4.force[-1] - fine.force[-1]) / 3.0  # Richardson, p = 2
            print(f"{'':<5}Richardson reference F({res.mesh.n * 2}, {res.mesh.n * 4} cells) = "
                  f"{f_ref:.10f}; error of the row above: {abs(F / f_ref - 1):.2e}")
            up, wall_u, t_u = run_ours(g, h, t_end, 1, mesh=Mesh.uniform(PAPER_CELLS), cap=args.cap)
            if up is None:
                print(f"{key:<5}{'uniform, exact jac':<24}{PAPER_CELLS:>6}{wall_u:>10.1f}"
                      f"{'':>7}{'':>6}{'':>8}{t_u:>11.3g}   (capped)")
            else:
                Fu = up.force[-1]
                print(f"{key:<5}{'uniform, exact jac':<24}{PAPER_CELLS:>6}{wall_u:>10.3f}"
                      f"{up.stats['nsteps']:>7}{up.stats['njev']:>6}{up.stats['nfev']:>8}"
                      f"{t_end:>11.3g}{Fu:>13.8f}{abs(Fu / f_stat - 1):>12.2e}"
                      f"{abs(Fu / fine.force[-1] - 1):>11.2e}")
                print(f"{'':<5}error of the paper's uniform {PAPER_CELLS}-cell mesh vs the "
                      f"Richardson reference: {abs(Fu / f_ref - 1):.2e}")
        nv = run_naive(g, h, t_end, args.cap)
        extra = (f"{nv['force']:>13.8f}{abs(nv['force'] / f_stat - 1):>12.2e}"
                 if nv["force"] is not None else "   (capped)")
        print(f"{key:<5}{'uniform, FD jac (naive)':<24}{NAIVE_CELLS:>6}{nv['wall']:>10.1f}"
              f"{nv['steps'] if nv['steps'] is not None else '':>7}"
              f"{nv['njev'] if nv['njev'] is not None else '':>6}{nv['nfev']:>8}"
              f"{nv['t']:>11.3g}{extra}")


def dimple_rows(repeat, cells=160):
    """Case (d): the late dimple to t = 1e7, default vs neck-following dimple mesh."""
    from elastocap.asymptotics import compare, dimple_prediction
    from elastocap.dynamics import NECK_REFINEMENT, NECK_WIDTH, default_mesh

    g, h, t_end = 10.0, 2.5, 1e7
    p = dimple_prediction(g, h)

    def dimple_mesh(n):
        return Mesh.graded(n, refinement=compare.MENISCUS_REFINEMENT,
                           neck=(p.c / p.r_m, NECK_WIDTH, NECK_REFINEMENT))

    def one(mesh, adapt):
        walls = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            r = simulate(g, h, t_end, mesh=mesh, times=[t_end], adapt=adapt)
            walls.append(time.perf_counter() - t0)
        return r, statistics.median(walls)

    r2, _ = one(dimple_mesh(2 * cells), "follow")
    r4, _ = one(dimple_mesh(4 * cells), "follow")
    d2, d4 = p.force_inf - r2.force[-1], p.force_inf - r4.force[-1]
    ref = d4 + (d4 - d2) / 3.0
    for label, mesh, adapt in [("default mesh, adaptive", default_mesh(g, h, cells), True),
                               ("dimple mesh, follow", dimple_mesh(cells), "follow")]:
        r, wall = one(mesh, adapt)
        st, d = r.stats, p.force_inf - r.force[-1]
        print(f"{'d':<5}{label:<24}{cells:>6}{wall:>10.3f}{st['nsteps']:>7}{st['njev']:>6}"
              f"{st['nfev']:>8}{t_end:>11.3g}{r.force[-1]:>13.8f}   F_inf-F = {d:.5e}, "
              f"rel. error {abs(d / ref - 1):.2e}, {st['nremesh']} remeshes")
    print(f"{'':<5}reference F_inf - F(1e7) = {ref:.6e} (dimple mesh, {2 * cells} and "
          f"{4 * cells} cells, Richardson)")


if __name__ == "__main__":
    main()
