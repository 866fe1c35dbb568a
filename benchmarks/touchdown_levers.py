"""The touchdown's steps against its time-integration accuracy, for the integrator's levers.

Row ``t1000`` of ``dynamics.py`` (Gamma = 1000, H_inf = 5 to t = 1e4, default film and mesh) takes
~5x the CPU of the dimple (row ``b``) because it takes ~5x the steps at the same cost per step;
its target is 3x.  This script measures what each lever of the integrator -- the error weights,
the step-size controller, the restart after a remesh, the remeshes themselves -- does to the
steps and to the accuracy of the force, so that "at equal accuracy" is a number.

Accuracy: the largest ``|F/F_ref - 1|`` over 29 output times ``10^-3 .. 10^4`` (and its value at
``t = 1e4``) against a run at ``rtol = 1e-9, atol = 1e-10`` that remeshes at exactly the times
the measured run remeshed (and nowhere else).  A plain tight-tolerance reference remeshes at other
times (its steps differ), and the change of discretisation that moves with the remesh time shows
in the force at the 2e-6 level (the unseal remesh at t = 3147 instead of 3300 moves F(1e4) by
1.9e-6), above the time-integration error it is meant to measure; with the remesh times imposed
the references at rtol 1e-8 and 1e-9 agree to 1e-7 of that error.

Each lever is a change of the integrator's internals for the duration of one run (a patch
undone afterwards; not an option of the package): the patched rows run the Python step
(:meth:`elastocap.dynamics.bdf.BDF.step`, which takes the compiled step's steps to round-off:
row ``python step`` must equal row ``baseline``), so only the compiled rows have a CPU time.

Run: ``python benchmarks/touchdown_levers.py [--rows all|name,name] [--repeat 5] [--spatial]
[--gamma 1e4 --hinf 10]`` (the last: row ``t1e4``).
"""

from __future__ import annotations

import argparse
import contextlib
import inspect
import statistics
import textwrap
import time

import numpy as np

import elastocap.dynamics.bdf as bdf_module
import elastocap.dynamics.remesh as remesh_module
import elastocap.dynamics.solver as solver_module
from elastocap.dynamics import SolverOptions, simulate

GAMMA, HINF, T_END, FILM = 1000.0, 5.0, 1e4, 1e-3
TIMES = np.geomspace(1e-3, T_END, 29)
REFERENCE = {"rtol": 1e-9, "atol": 1e-10}


# ------------------------------------------------------------------ runs and the reference
def run(options=None, remesh_at=None):
    """The touchdown with ``options``; ``remesh_at``: remesh exactly at these times and nowhere
    else.  Returns ``(result, remesh times)``."""
    times, integration = [], solver_module._Integration
    remesh, follow = integration.remesh, solver_module._follow_times

    def recorded(self, **where):
        if remesh_at is not None:
            if "H" in where:  # a remesh decided at an accepted step
                return False
            where = {}  # at an imposed time: the closure's rules, not the neck-following ones
        done = remesh(self, **where)
        if done:
            times.append(self.t)
        return done

    integration.remesh = recorded
    if remesh_at is not None:
        solver_module._follow_times = lambda t0, t_end, adapt: set(remesh_at)
    try:
        res = simulate(GAMMA, HINF, T_END, times=TIMES, options=SolverOptions(**(options or {})))
    finally:
        integration.remesh, solver_module._follow_times = remesh, follow
    return res, times


def accuracy(res, remesh_times):
    """``(max error over the output times, error at T_END)`` against the imposed-remesh reference."""
    ref, ref_times = run(REFERENCE, remesh_at=remesh_times)
    if ref.status != "completed" or len(ref_times) != len(remesh_times):
        raise RuntimeError(f"reference: {ref.status} {ref.message}, remeshed at {ref_times}")
    n = min(len(res.force), len(ref.force))
    err = np.abs(res.force[1:n] / ref.force[1:n] - 1.0)
    return float(np.max(err)), float(err[-1]) if n == len(ref.force) else float("nan")


# ------------------------------------------------------------------ the levers (patches)
@contextlib.contextmanager
def patched(owner, name, value):
    old = getattr(owner, name)
    setattr(owner, name, value)
    try:
        yield
    finally:
        setattr(owner, name, old)


@contextlib.contextmanager
def python_step():
    with patched(bdf_module.BDF, "_compile_state", lambda self, compiled: None):
        yield


@contextlib.contextmanager
def weights(rule):
    """Error weights ``rule(scale, H)`` (``scale``: the integrator's ``atol + rtol * magnitude``
    on the deflection unknowns, ``H``: the cell gaps of the prediction)."""
    scale = bdf_module.BDF._scale

    def new(self, y):
        return rule(scale(self, y), HINF - GAMMA * y)  # (the state is d = (H_inf - H) / Gamma)

    with python_step(), patched(bdf_module.BDF, "_scale", new):
        yield


def _step_source(**changes):
    """:meth:`BDF.step` with text replacements (each must occur), compiled in the module's names."""
    src = textwrap.dedent(inspect.getsource(bdf_module.BDF.step))
    for old, new in changes.values():
        if old not in src:
            raise RuntimeError(f"BDF.step has changed: {old!r} not found")
        src = src.replace(old, new)
    names = dict(vars(bdf_module))
    exec(compile(src, "<patched BDF.step>", "exec"), names)  # noqa: S102 (our own source)
    return names["step"]


@contextlib.contextmanager
def controller(safety=None, growth_cap=None, change_between=None):
    """The step-size controller: ``safety`` (0.9), the growth cap (``MAX_FACTOR`` = 10) and a
    step-size change between order changes when it would grow the step at least ``change_between``."""
    changes = {}
    if safety is not None:
        changes["safety"] = ("safety = 0.9 *", f"safety = {safety!r} *")
    if change_between is not None:
        changes["between"] = (
            "    if self.n_equal_steps < order + 1:\n        return True, None",
            "    if self.n_equal_steps < order + 1:\n"
            "        f = min(self.growth_cap, safety * max(error_norm, 1e-10) ** (-1.0 / (order + 1)))\n"
            f"        if f >= {change_between!r}:\n"
            "            self.growth_cap = MAX_FACTOR\n"
            "            _change_D(D, order, f)\n"
            "            self.h_abs *= f\n"
            "            self.n_equal_steps, self.LU = 0, None\n"
            "        return True, None",
        )
    step = _step_source(**changes)
    with contextlib.ExitStack() as stack:
        stack.enter_context(python_step())
        stack.enter_context(patched(bdf_module.BDF, "step", step))
        if growth_cap is not None:
            stack.enter_context(patched(bdf_module, "MAX_FACTOR", growth_cap))
        yield


@contextlib.contextmanager
def projected_restart(relative):
    """After each remesh one backward-Euler step over ``relative * t`` (Newton with a fresh
    Jacobian per iteration, no error test), kept if its state is admissible, then the restart."""
    integration = solver_module._Integration
    remesh, accept = integration.remesh, integration.accept

    def backward_euler(disc, at, t, y0, dt):
        y = y0.copy()
        for _ in range(30):
            r = y - y0 - dt * disc.rhs(y, at(t + dt))
            try:
                dy = disc.newton_factor(disc.jacobian(y, at(t + dt)), dt).solve(-r)
            except (ArithmeticError, np.linalg.LinAlgError):
                return None
            y = y + dy
            if np.max(np.abs(dy)) <= 1e-14 * np.max(np.abs(y)):
                return y if solver_module._admissible(disc, y, at(t + dt)) else None
        return None  # (not converged: the ordinary restart)

    def new_remesh(self, **where):
        done = remesh(self, **where)
        if done:
            dt = relative * self.t
            with np.errstate(all="ignore"):
                y = backward_euler(self.stepper.disc, self.at, self.t, self.y, dt)
            if y is not None:
                self.t, self.y, self._projected = self.t + dt, y, 1e-2 * dt
        return done

    def new_accept(self, *args):
        accept(self, *args)
        if getattr(self, "_projected", None):
            self.step0, self._projected = self._projected, None

    with patched(integration, "remesh", new_remesh), patched(integration, "accept", new_accept):
        yield


@contextlib.contextmanager
def never_unseal():
    seal = remesh_module.seal_mesh

    def new(mesh, heights, h_m, film):
        sealed = (mesh.spec or {}).get("refinement", 0.0) >= remesh_module.SEAL_REFINEMENT * 1e-3 / film
        return None if sealed else seal(mesh, heights, h_m, film)

    with patched(remesh_module, "seal_mesh", new):
        yield


@contextlib.contextmanager
def newton_tolerance(fraction):
    """The Newton iteration's tolerance as a fraction of the error test's bound (0.003)."""
    with python_step(), patched(bdf_module, "NEWTON_TOL_FRACTION", fraction):
        yield


def _film_weights(factor, below):
    return weights(lambda s, H: np.where(H < below, factor * s, s))


def _log_gap(c):
    return weights(lambda s, H: np.maximum(s, c * np.abs(H) / GAMMA))


#: name: (description, SolverOptions changes, lever or None, compiled step)
ROWS = {
    "baseline": ("defaults (rtol 1e-6, atol 1e-7)", {}, None, True),
    "python step": ("defaults, the Python step", {}, python_step, False),
    "rtol 1e-8": ("rtol 1e-8 (atol 1e-7)", {"rtol": 1e-8}, None, True),
    "atol 3e-7": ("atol 3e-7", {"atol": 3e-7}, None, True),
    "atol 1e-6": ("atol 1e-6", {"atol": 1e-6}, None, True),
    "film x0.3": ("weights x0.3 on cells H < 5 eps", {}, lambda: _film_weights(0.3, 5 * FILM), False),
    "film x3": ("weights x3 on cells H < 5 eps", {}, lambda: _film_weights(3.0, 5 * FILM), False),
    "film x10": ("weights x10 on cells H < 5 eps", {}, lambda: _film_weights(10.0, 5 * FILM), False),
    "thin x10": ("weights x10 on cells H < 0.1", {}, lambda: _film_weights(10.0, 0.1), False),
    "log H 2.5e-5": ("weights >= 2.5e-5 H (error on log H)", {}, lambda: _log_gap(2.5e-5), False),
    "log H 5e-5": ("weights >= 5e-5 H (error on log H)", {}, lambda: _log_gap(5e-5), False),
    "safety 0.8": ("controller safety 0.8 (0.9)", {}, lambda: controller(safety=0.8), False),
    "safety 1.0": ("controller safety 1.0 (0.9)", {}, lambda: controller(safety=1.0), False),
    "cap 2": ("growth cap 2 (10)", {}, lambda: controller(growth_cap=2.0), False),
    "cap 4": ("growth cap 4 (10)", {}, lambda: controller(growth_cap=4.0), False),
    "between 1.2": ("step change between order changes, >= 1.2x", {}, lambda: controller(change_between=1.2), False),
    "between 1.5": ("step change between order changes, >= 1.5x", {}, lambda: controller(change_between=1.5), False),
    "newton 3e-5": ("Newton tolerance 3e-5 of the error bound (0.003)", {}, lambda: newton_tolerance(3e-5), False),
    "BE 1e-4": ("backward Euler over 1e-4 t after each remesh", {}, lambda: projected_restart(1e-4), False),
    "BE 1e-5": ("backward Euler over 1e-5 t after each remesh", {}, lambda: projected_restart(1e-5), False),
    "BE 1e-6": ("backward Euler over 1e-6 t after each remesh", {}, lambda: projected_restart(1e-6), False),
    "no unseal": ("never back to the default grading", {}, never_unseal, False),
}


def cpu_median(fn, repeat):
    cpus = []
    for _ in range(repeat):
        c0 = time.process_time()
        fn()
        cpus.append(time.process_time() - c0)
    return statistics.median(cpus) if cpus else None


def dimple(repeat):
    """``(CPU median, steps)`` of the dimple (row ``b`` of ``dynamics.py``), the target's unit."""
    res = simulate(100.0, 5.0, T_END, times=[T_END], film=0)
    return cpu_median(lambda: simulate(100.0, 5.0, T_END, times=[T_END], film=0), repeat), res.stats["nsteps"]


def spatial(cells=(320, 640, 1280), finest=2560):
    """The discretisation's share for comparison: ``max_t |F_n / F_finest - 1|`` over the output times."""
    ref = simulate(GAMMA, HINF, T_END, times=TIMES, mesh=finest).force[1:]
    for n in cells:
        err = np.abs(simulate(GAMMA, HINF, T_END, times=TIMES, mesh=n).force[1:] / ref - 1.0)
        k = int(np.argmax(err))
        print(f"{n} cells against {finest}: max |dF/F| {err[k]:.2e} at t = {TIMES[k]:.3g}, at 1e4 {err[-1]:.1e}")


def measure(name, repeat, unit):
    """One table row: the run (CPU median of ``repeat`` for a compiled row), steps, accuracy;
    ``unit``: the dimple's ``(CPU, steps)``."""
    description, options, lever, compiled = ROWS[name]
    with lever() if lever else contextlib.nullcontext():
        res, remesh_times = run(options)
        opts = SolverOptions(**options)
        cpu = cpu_median(lambda: simulate(GAMMA, HINF, T_END, times=[T_END], options=opts), repeat if compiled else 0)
    st = res.stats
    err_max, err_end = accuracy(res, remesh_times) if res.status == "completed" else (float("nan"),) * 2
    return (
        name,
        description,
        f"{cpu:.3f} ({cpu / unit[0]:.1f}x)" if cpu is not None else "(Python step)",
        f"{st['nsteps']} ({st['nsteps'] / unit[1]:.1f}x)",
        st["nrejected_error"],
        st["nnewton_failures"],
        len(remesh_times),
        f"{err_max:.2e}",
        f"{err_end:.1e}",
        res.status if res.status == "completed" else f"{res.status} at t = {res.t[-1]:.4g}",
    )


HEADERS = [
    "row",
    "lever",
    "cpu [s] (x dimple)",
    "steps (x dimple)",
    "rejected",
    "newton fail",
    "remeshes",
    "max |dF/F|",
    "at 1e4",
    "status",
]


def main(argv=None):
    global GAMMA, HINF
    from _timing import print_table

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", default="all", help="comma-separated row names, or all")
    ap.add_argument("--repeat", type=int, default=5, help="CPU timings of a compiled row (median)")
    ap.add_argument("--spatial", action="store_true", help="also the force's discretisation error (320-1280 cells)")
    ap.add_argument("--gamma", type=float, default=GAMMA, help="Gamma of the touchdown (row t1e4: 1e4)")
    ap.add_argument("--hinf", type=float, default=HINF, help="H_inf of the touchdown (row t1e4: 10)")
    args = ap.parse_args(argv)
    GAMMA, HINF = args.gamma, args.hinf
    names = list(ROWS) if args.rows == "all" else [r.strip() for r in args.rows.split(",")]
    unknown = [n for n in names if n not in ROWS]
    if unknown:
        ap.error(f"unknown rows {unknown}; known: {', '.join(ROWS)}")
    simulate(1.0, 5.0, 1e-3)  # imports and first-call costs outside the timings
    unit = dimple(args.repeat)
    print(f"dimple Gamma = 100, H_inf = 5 to 1e4 (film 0): {unit[0]:.3f} s CPU, {unit[1]} steps")
    print_table([measure(n, args.repeat, unit) for n in names], HEADERS)
    if args.spatial:
        spatial()


if __name__ == "__main__":
    main()
