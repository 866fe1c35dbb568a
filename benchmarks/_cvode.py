"""Row ``cvode`` of ``benchmarks/dynamics.py``: SUNDIALS' CVODE (scikit-sundae) on row b's system.

Same residual (:meth:`Discretization.rhs`), mesh (``default_mesh``), start and end as
``simulate(100, 5, 1e4, film=0)``.  CVODE's direct solvers are dense, banded (which would drop
the dense meniscus border of the Jacobian) or sparse (the border fills the matrix), so the
structured Newton matrix enters as the preconditioner of GMRES: ``psetup`` factorises
``I - gamma J`` with :class:`elastocap.dynamics.linsolve.StructuredFactor` (Jacobian re-used
when CVODE says ``jok``), ``psolve`` applies it, and the Jacobian-vector product is exact
(band + border), so GMRES converges in one iteration.  CVODE's error weights are
``rtol |y_i| + atol``; the tolerances are scanned and the accuracy (force at t = 1e4 against a
``simulate`` run at rtol = 1e-10 on the same mesh) printed beside each time.
"""

from __future__ import annotations

import statistics
import time

import numpy as np
from numba import njit

from elastocap.dynamics import simulate
from elastocap.dynamics.discretization import ControlValues, Discretization
from elastocap.dynamics.linsolve import StructuredFactor
from elastocap.dynamics.start import default_mesh
from elastocap.physics import Physics

#: (rtol, atol) pairs scanned; atol in units of the deflection's natural size, as SolverOptions
TOLERANCES = ((1e-6, 1e-7), (1e-6, 1e-6), (1e-7, 1e-6), (1e-8, 1e-9))


@njit(cache=True)
def _jac_times(band, U, V, v, out):
    n, half = v.shape[0], band.shape[0] // 2
    for i in range(n):
        s = 0.0
        for k in range(-half, half + 1):
            if 0 <= i + k < n:
                s += band[half + k, i] * v[i + k]
        out[i] = s
    for a in range(U.shape[1]):
        t = 0.0
        for j in range(n):
            t += V[j, a] * v[j]
        for i in range(n):
            out[i] += U[i, a] * t


def run_cvode(rtol, atol):
    """One CVODE run of row b; returns (force, steps, nfev, njev, status message)."""
    from sksundae.cvode import CVODE, CVODEJacTimes, CVODEPrecond

    physics = Physics(film=0)
    disc = Discretization(default_mesh(100.0, 5.0, physics=physics), 100.0, physics)
    at = ControlValues(100.0, 5.0)
    state = {"J": None, "F": None, "njev": 0}
    work = np.empty(disc.n)

    def rhs(t, y, yp):
        with np.errstate(all="ignore"):
            yp[:] = disc.rhs(np.asarray(y), at)

    def psetup(t, y, yp, jok, jnew, gamma):
        if not (jok and state["J"] is not None):
            with np.errstate(all="ignore"):
                state["J"] = disc.jacobian(np.array(y), at)
            state["njev"] += 1
        jnew[0] = 1
        state["F"] = StructuredFactor(state["J"], gamma)

    def psolve(t, y, yp, r, z, gamma, delta, lr):
        z[:] = state["F"].solve(r)

    def jtimes(t, y, yp, v, jv):
        J = state["J"]
        _jac_times(J.band, J.U, J.V, np.asarray(v), work)
        jv[:] = work

    scale = atol * min(1.0 / 100.0, 1.0 / (np.pi * 25.0))  # as SolverOptions.atol
    solver = CVODE(
        rhs,
        rtol=rtol,
        atol=scale,
        linsolver="gmres",
        krylov_dim=5,
        precond=CVODEPrecond(psetup, psolve),
        jactimes=CVODEJacTimes(None, jtimes),
        first_step=1e-12,
        max_num_steps=100000,
    )
    sol = solver.solve(np.array([0.0, 1e4]), disc.flat_state(at))
    force = disc.diagnostics(sol.y[-1], at)["force"] if sol.success else float("nan")
    return force, len(sol.t) - 1, sol.nfev, state["njev"], sol.message


def cvode_table(repeat):
    """Print CVODE beside the own BDF on row b (medians of ``repeat`` runs, accuracy beside)."""
    from _timing import print_table

    try:
        import sksundae  # noqa: F401
    except ImportError:
        print("cvode: scikit-sundae is not installed (pip install scikit-sundae)")
        return
    ref = simulate(100.0, 5.0, 1e4, times=[1e4], film=0, rtol=1e-10).force[-1]
    rows = []

    def timed(fn):
        walls, cpus, out = [], [], None
        for _ in range(repeat):
            w0, c0 = time.perf_counter(), time.process_time()
            out = fn()
            walls.append(time.perf_counter() - w0)
            cpus.append(time.process_time() - c0)
        return out, statistics.median(walls), statistics.median(cpus)

    run_cvode(1e-6, 1e-7)  # compile and import outside the timings
    res, wall, cpu = timed(lambda: simulate(100.0, 5.0, 1e4, times=[1e4], film=0))
    st = res.stats
    rows.append(
        (
            "own BDF, rtol 1e-6, atol 1e-7",
            f"{wall:.3f}",
            f"{cpu:.3f}",
            st["nsteps"],
            st["nfev"],
            st["njev"],
            res.status,
            f"{abs(res.force[-1] / ref - 1):.1e}",
        )
    )
    for rtol, atol in TOLERANCES:
        (force, steps, nfev, njev, msg), wall, cpu = timed(lambda: run_cvode(rtol, atol))
        rows.append(
            (
                f"CVODE gmres+structured precond, rtol {rtol:g}, atol {atol:g}",
                f"{wall:.3f}",
                f"{cpu:.3f}",
                steps,
                nfev,
                njev,
                msg[:24],
                f"{abs(force / ref - 1):.1e}",
            )
        )
    print("row b: own BDF and SUNDIALS CVODE on the same residual and Newton-matrix solver")
    print_table(rows, ["integrator", "wall [s]", "cpu [s]", "steps", "nfev", "njev", "status", "|dF/F| vs rtol=1e-10"])
