"""Benchmark of the lubrication-dynamics solver: a table of medians, with the accuracy of each run.

Rows (``--cases``, all by default):

``b``   the dimple, Gamma = 100, H_inf = 5 to t = 1e4, default mesh, the paper's sharp model
        (film 0); force error against the Richardson extrapolation of the same run on 2x and 4x
        the cells.
``bd``  the same dimple as users call it, ``simulate(100, 5, 1e4)``: the default film and the
        default output times (283 states); force error against the Richardson extrapolation of
        the same run on 2x and 4x the cells.
``d640``, ``d1280``
        the late dimple, Gamma = 10, H_inf = 2.5 to t = 1e7 on the neck-following dimple mesh of
        ``elastocap.asymptotics.compare`` with 640 and 1280 cells (sharp model); error of
        F_inf - F(1e7) against the Richardson reference of the 640/1280 pair.
``t1000``, ``t1e4``
        touchdown: Gamma = 1000, H_inf = 5 and Gamma = 1e4, H_inf = 10 from the flat start to
        t = 1e4 with the default film (the sharp model seals the meniscus, status "failed"); the
        time is also given as a multiple of row ``b`` measured in the same run.
``a``   Gamma = 1, H_inf = 5 to t = 1e-2, default settings: the early transient, with the largest
        error of F(t >= 1e-6) against a run at rtol = 1e-10.
``tb1000``
        the touchdown of row ``t1000`` for a sheet with bending, beta = 1e-4 (default film): the
        time also as a multiple of ``t1000`` measured in the same run (target <= 3x), the force
        error against the same run on twice the cells.
``bb``  the dimple of row ``b`` for a sheet with bending, beta = 1e-4 (sharp model), with the
        error against the Richardson extrapolation of the same run on 2x and 4x the cells.
``naive``
        (not in the default set) a straightforward method-of-lines version -- uniform 200-cell
        mesh, ``scipy.integrate.solve_ivp(method="BDF")`` with a finite-difference Jacobian -- on
        row ``b`` under a wall-time cap.

``cvode``
        (not in the default set; needs ``scikit-sundae``) row ``b`` by SUNDIALS' CVODE on the same
        residual: GMRES preconditioned by the same structured factor of ``I - gamma J`` (exact in
        one Krylov iteration), exact Jacobian-vector products, at several tolerances (CVODE's
        error weights are ``rtol |y_i| + atol``; the problem's own magnitude cannot be passed).

Columns: median wall time and median CPU time (``time.process_time``, less sensitive to other
load on the machine) over ``--repeat`` runs, steps, right-hand sides, Newton iterations per
step, full Jacobians, border refreshes, Newton convergence failures, and the accuracy figure of
the row.  Wall times on a shared 2-core machine vary with load; ratios within one run are the
robust numbers.  ``--base DIR`` runs every row also with the code of another checkout
(``DIR/src``, e.g. a ``git worktree`` of the base commit) in a subprocess, alternating with this
code case by case, and prints the before/after table.

Run: ``python benchmarks/dynamics.py [--repeat 3] [--cases b,d640,t1000] [--base DIR]``.

Recorded: the compiled step (``elastocap.dynamics.newton_kernel``, ``bdf_kernel``) against the
Python step of the commit before it, ``--base`` (CPU s, median of 3, d640 of 1; 2-core machine
shared with other jobs, load average 3-6)::

    case                                 cpu before  cpu after  steps before/after  accuracy before / after
    b  dimple Gamma=100, H=5, 1e4        0.147       0.049      562 / 562           |dF/F| vs Richardson 7.6e-07 / 7.7e-07
    bd dimple, defaults (film, outputs)  0.201       0.066      567 / 568           |dF/F| vs Richardson 6.7e-07 / 6.7e-07
    a  Gamma=1, H=5, t<=1e-2             0.042       0.018      286 / 286           max |dF/F| 1.3e-06 / 1.3e-06
    d  late dimple to 1e7, 640 cells     0.411       0.199      1361 / 1361         F_inf-F vs Richardson 2.4e-02 / 2.5e-02 (*)
    t  touchdown Gamma=1000, H=5, 1e4    0.755       0.252      2804 / 2806         F/F_stat-1 -9.60e-03 / -9.60e-03; 5.1x / 5.2x row b
    t  touchdown Gamma=10000, H=10, 1e4  0.973       0.334      3602 / 3613         F/F_stat-1 -1.12e-02 / -1.12e-02
    bb dimple, beta=1e-4 (sheet's step)  0.202       0.098      587 / 586           |dF/F| vs Richardson 4.0e-06 / 4.0e-06
    tb touchdown, beta=1e-4 (sheet's)    1.031       0.572      2336 / 2306         |dF/F| vs 2x cells 1.5e-05 / 1.3e-05

(*) F(1e7) moved by 6e-10 (640 cells) and 8e-9 (1280 cells) relative, far inside the run's
rtol = 1e-6; the figure is the relative error of the 3e-5 difference F_inf - F, so 2e-8 of F
shows in its second digit.

Recorded: the Newton matrix in the frame of the step's start (``elastocap.dynamics.solver``,
``FRAME_FROM_STEP_START``) against the commit before it, ``--base``, ``--cases a,b,bd,t1000,t1e4``
(CPU s, median of 3, same invocation alternating; 2-core machine shared, load average 1.7-2.0)::

    case                                 cpu before  cpu after  steps before/after  newton fail  accuracy before / after
    b  dimple Gamma=100, H=5, 1e4        0.051       0.051      562 / 561           0 / 0        |dF/F| vs Richardson 7.7e-07 / 7.9e-07
    a  Gamma=1, H=5, t<=1e-2             0.018       0.018      286 / 286           0 / 0        max |dF/F| 1.3e-06 / 1.3e-06
    bd dimple, defaults (film, outputs)  0.067       0.066      567 / 562           1 / 0        |dF/F| vs Richardson 6.7e-07 / 6.5e-07
    t  touchdown Gamma=1000, H=5, 1e4    0.276       0.249      2802 / 2772         8 / 2        F/F_stat-1 -9.60e-03 / -9.60e-03; 5.4x / 4.9x row b
    t  touchdown Gamma=10000, H=10, 1e4  0.324       0.318      3612 / 3583         36 / 25      F/F_stat-1 -1.12e-02 / -1.12e-02

The touchdown row stays above its target (<= 3x row b): its steps go to the remesh transients
and the contact front (``elastocap.dynamics.solver``, the paragraph after ``MEASURED_COMPILED``);
row b's figure moved in its second digit (7.7e-7 -> 7.9e-7, both at the run's rtol = 1e-6).

Row ``t1000``'s accuracy column is the distance to the statics, not an error: its force's
time-integration error (the largest ``|dF/F|`` over 29 output times against rtol = 1e-9 with the
same remesh times) is 1.19e-5, measured with what each lever of the integrator does to it by
``benchmarks/touchdown_levers.py`` (recorded in ``elastocap.dynamics.solver``,
``MEASURED_TOUCHDOWN_LEVERS``: none reaches 3x row b at that error).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

from elastocap.dynamics import Mesh, SolverOptions, simulate
from elastocap.statics import equilibria

NAIVE_CELLS = 200
DEFAULT_CASES = ("a", "b", "bd", "d640", "d1280", "t1000", "t1e4", "tb1000", "bb")
#: bending stiffness of the bending rows
BENDING = 1e-4


def timed(repeat, fn):
    walls, cpus, res = [], [], None
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        res = fn()
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    return res, statistics.median(walls), statistics.median(cpus)


def row(name, res, wall, cpu, accuracy):
    st = res.stats
    per_step = f"{st['nniter'] / st['nsteps']:.2f}" if "nniter" in st and st["nsteps"] else ""
    return (
        name,
        res.mesh.n,
        f"{wall:.3f}",
        f"{cpu:.3f}",
        st["nsteps"],
        st["nfev"],
        per_step,
        st["njev"],
        st.get("nrefresh", ""),
        st.get("nnewton_failures", ""),
        res.status,
        accuracy,
    )


HEADERS = [
    "case",
    "cells",
    "wall [s]",
    "cpu [s]",
    "steps",
    "nfev",
    "newton/step",
    "njev",
    "nrefresh",
    "newton fail",
    "status",
    "accuracy",
]


def case_a(repeat):
    times = np.geomspace(1e-6, 1e-2, 13)
    ref = simulate(1.0, 5.0, 1e-2, times=times, rtol=1e-10, film=0)
    res, wall, cpu = timed(repeat, lambda: simulate(1.0, 5.0, 1e-2, times=times, film=0))
    err = np.max(np.abs(res.force[1:] / ref.force[1:] - 1))
    return row("a  Gamma=1, H=5, t<=1e-2", res, wall, cpu, f"max |dF/F|, t>=1e-6: {err:.1e}")


def case_b(repeat):
    res, wall, cpu = timed(repeat, lambda: simulate(100.0, 5.0, 1e4, times=[1e4], film=0))
    f2 = simulate(100.0, 5.0, 1e4, times=[1e4], mesh=res.mesh.refined(2), film=0).force[-1]
    f4 = simulate(100.0, 5.0, 1e4, times=[1e4], mesh=res.mesh.refined(4), film=0).force[-1]
    ref = f4 + (f4 - f2) / 3.0
    err = abs(res.force[-1] / ref - 1)
    return row("b  dimple Gamma=100, H=5, 1e4", res, wall, cpu, f"|dF/F| vs Richardson: {err:.1e}"), (wall, cpu)


def case_bd(repeat):
    """Row ``bd``: ``simulate(100, 5, 1e4)`` with every default (film, output times)."""
    res, wall, cpu = timed(repeat, lambda: simulate(100.0, 5.0, 1e4))
    f2 = simulate(100.0, 5.0, 1e4, times=[1e4], mesh=res.mesh.refined(2)).force[-1]
    f4 = simulate(100.0, 5.0, 1e4, times=[1e4], mesh=res.mesh.refined(4)).force[-1]
    ref = f4 + (f4 - f2) / 3.0
    err = abs(res.force[-1] / ref - 1)
    return row("bd dimple, defaults (film, outputs)", res, wall, cpu, f"|dF/F| vs Richardson: {err:.1e}")


def case_d(repeat, n):
    from elastocap.asymptotics import compare, dimple_prediction
    from elastocap.dynamics import NECK_REFINEMENT, NECK_WIDTH

    g, h, t_end = 10.0, 2.5, 1e7
    p = dimple_prediction(g, h)

    def mesh(m):
        return Mesh.graded(m, refinement=compare.MENISCUS_REFINEMENT, neck=(p.c / p.r_m, NECK_WIDTH, NECK_REFINEMENT))

    def run(m):
        return simulate(g, h, t_end, mesh=mesh(m), times=[t_end], options=SolverOptions(adapt="follow"), film=0)

    res, wall, cpu = timed(repeat, lambda: run(n))
    d1, d2 = p.force_inf - run(640).force[-1], p.force_inf - run(1280).force[-1]
    ref = d2 + (d2 - d1) / 3.0
    err = abs((p.force_inf - res.force[-1]) / ref - 1)
    return row(f"d  late dimple to 1e7, {n} cells", res, wall, cpu, f"F_inf-F vs Richardson: {err:.1e}")


def case_t(repeat, g, h, b_times):
    res, wall, cpu = timed(repeat, lambda: simulate(g, h, 1e4, times=[1e4]))
    f_stat = [e.force for e in equilibria(g, h) if e.stable][-1]
    ratio = f"{wall / b_times[0]:.1f}x (cpu {cpu / b_times[1]:.1f}x) row b" if b_times else ""
    return row(
        f"t  touchdown Gamma={g:g}, H={h:g}, 1e4",
        res,
        wall,
        cpu,
        f"F/F_stat-1 = {res.force[-1] / f_stat - 1:+.2e}; {ratio}",
    )


def case_tb(repeat, b_times):
    """Row ``tb1000``: the touchdown of ``t1000`` with bending; accuracy against 2x the cells."""
    res, wall, cpu = timed(repeat, lambda: simulate(1000.0, 5.0, 1e4, times=[1e4], bending=BENDING))
    fine = simulate(1000.0, 5.0, 1e4, times=[1e4], bending=BENDING, mesh=2 * res.mesh.n).force[-1]
    ratio = f"; {wall / b_times[0]:.1f}x row b" if b_times else ""
    return row(
        f"tb touchdown Gamma=1000, H=5, beta={BENDING:g}",
        res,
        wall,
        cpu,
        f"|dF/F| vs 2x cells: {abs(res.force[-1] / fine - 1):.1e}{ratio}",
    )


def case_bb(repeat, b_times):
    """Row ``bb``: the dimple of ``b`` with bending (sharp model); accuracy against Richardson."""

    def run(mesh=None):
        return simulate(100.0, 5.0, 1e4, times=[1e4], film=0, bending=BENDING, mesh=mesh)

    res, wall, cpu = timed(repeat, run)
    f2 = run(res.mesh.refined(2)).force[-1]
    f4 = run(res.mesh.refined(4)).force[-1]
    ref = f4 + (f4 - f2) / 3.0
    ratio = f"; {wall / b_times[0]:.1f}x row b" if b_times else ""
    return row(
        f"bb dimple Gamma=100, H=5, beta={BENDING:g}",
        res,
        wall,
        cpu,
        f"|dF/F| vs Richardson: {abs(res.force[-1] / ref - 1):.1e}{ratio}",
    )


def case_naive(cap):
    """Uniform mesh, scipy BDF with its own finite-difference Jacobian, wall-time cap (row b)."""
    from scipy.integrate import solve_ivp

    from elastocap.dynamics.discretization import ControlValues, Discretization

    class Cap(Exception):
        pass

    disc = Discretization(Mesh.uniform(NAIVE_CELLS), 100.0)
    at = ControlValues(100.0, 5.0)
    state = {"t": 0.0, "nfev": 0}
    t0 = time.perf_counter()

    def fun(t, y):
        state["nfev"] += 1
        if time.perf_counter() - t0 > cap:
            raise Cap
        state["t"] = max(state["t"], t)
        return disc.rhs(y, at)

    try:
        sol = solve_ivp(fun, (0.0, 1e4), disc.flat_state(at), method="BDF", rtol=1e-6, first_step=1e-12)
        return (
            f"naive: solve_ivp BDF, FD Jacobian, {NAIVE_CELLS} uniform cells: "
            f"{time.perf_counter() - t0:.1f} s, {len(sol.t) - 1} steps, {state['nfev']} rhs"
        )
    except Cap:
        return (
            f"naive: solve_ivp BDF, FD Jacobian, {NAIVE_CELLS} uniform cells: capped at "
            f"{cap:g} s, reached t = {state['t']:.3g} after {state['nfev']} rhs evaluations"
        )


def run_case(key, repeat, b_times=None):
    """The table row of one case (``b`` also returns its (wall, cpu) for the touchdown ratio)."""
    if key == "b":
        return case_b(repeat)
    if key == "a":
        return case_a(repeat), None
    if key == "bd":
        return case_bd(repeat), None
    if key in ("d640", "d1280"):
        return case_d(repeat, int(key[1:])), None
    if key == "t1000":
        return case_t(repeat, 1000.0, 5.0, b_times), None
    if key == "t1e4":
        return case_t(repeat, 1e4, 10.0, b_times), None
    if key == "tb1000":
        return case_tb(repeat, b_times), None
    if key == "bb":
        return case_bb(repeat, b_times), None
    raise ValueError(f"unknown case {key!r}")


def base_row(base, key, repeat, b_times):
    """``run_case`` with the code of the checkout ``base`` (its ``src`` first on the path)."""
    env = dict(os.environ, PYTHONPATH=os.path.join(os.path.abspath(base), "src"))
    cmd = [
        sys.executable,
        os.path.abspath(__file__),
        "--one",
        key,
        "--repeat",
        str(repeat),
        "--b-times",
        json.dumps(b_times),
    ]
    out = subprocess.run(
        cmd, env=env, cwd=os.path.dirname(os.path.abspath(__file__)), capture_output=True, text=True, check=True
    ).stdout
    got = json.loads(out.strip().splitlines()[-1])
    return tuple(got["row"]), got["b_times"]


def main(argv=None):
    from _timing import print_table

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--cap", type=float, default=30.0, help="wall-time cap [s] of the naive run")
    ap.add_argument("--cases", default=",".join(DEFAULT_CASES))
    ap.add_argument("--base", help="checkout of the code to compare with (its src/ is imported)")
    ap.add_argument("--one", help=argparse.SUPPRESS)
    ap.add_argument("--b-times", default="null", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    simulate(1.0, 5.0, 1e-3)  # imports and first-call costs outside the timings
    if args.one:  # a subprocess of --base: one row as JSON
        r, bt = run_case(args.one, args.repeat, json.loads(args.b_times))
        print(json.dumps({"row": [str(c) for c in r], "b_times": bt}))
        return
    cases = [k for k in args.cases.split(",") if k not in ("naive", "cvode")]
    cases = (["b"] if "b" in cases else []) + [k for k in cases if k != "b"]
    rows, before, b_new, b_old = [], [], None, None
    for key in cases:
        if args.base:
            r, bt = base_row(args.base, key, args.repeat, b_old)
            before.append(r)
            b_old = bt if key == "b" else b_old
        r, bt = run_case(key, args.repeat, b_new)
        rows.append(r)
        b_new = bt if key == "b" else b_new
    if args.base:
        print(f"before ({args.base}):")
        print_table(before, HEADERS)
        print("after:")
    print_table(rows, HEADERS)
    if "naive" in args.cases.split(","):
        print(case_naive(args.cap))
    if "cvode" in args.cases.split(","):
        from _cvode import cvode_table

        cvode_table(args.repeat)


if __name__ == "__main__":
    main()
