"""Dynamic detachment: yanking at a constant rate (section 'Detachment', appendix ``Ap:Dynamic Work Calc``).

Protocol (as in the paper): evolve the flat start ``H = H_inf`` at ``(Gamma, H_inf^0)``
for ``t = 1e3`` (the membrane is then close to its contacting equilibrium, with a
slowly draining dimple), then raise the clamp at the constant rate
``H_inf(t) = H_inf^0 + rate (t - 1e3)`` with :func:`elastocap.dynamics.simulate`.
The work of separation ``eq:Wadh`` (no stretching term, ``Delta U_elast = 0``) is

    ``W_sep = int_{H_inf^0}^{H*} F dH_inf + (quasi-static work from H* to infinity)``,

where ``H*`` is the smallest sampled clamp height satisfying the paper's two 1 %
criteria: (i) ``|F(H*) - F_eq(H*)| <= 1 % F_eq(H*)`` and (ii) the dynamic work
from ``H*/5`` to ``H*`` is within 1 % of the quasi-static work over the same
interval (the quasi-static state followed from the contacting start, see
:mod:`.quasistatic`, with the same adhesion ``W`` as the run: the dynamics carry it through
the film's attraction, the statics are the film's ``eps -> 0`` limit).  The tail is the quasi-static work from ``H*`` to infinity, ``-U_eq(H*)``
exactly once out of contact (``U -> 0``).  The integral is the trapezoidal rule on a dense output grid that
is uniform in ``H_inf``.

The run is advanced in stages (:data:`STAGES`), each continuing the previous
:class:`~elastocap.dynamics.Result`, and stops as soon as the criteria hold.  A
failed solver stage (status "failed", or an exception from the linear algebra)
ends the run with status "failed"; the work up to the last height reached plus
the quasi-static tail from there is still reported, with the criteria marked
unmet.

Cost.  Between the quasi-static snap height and the first stage the run also pauses
every :data:`LIFT_WATCH_RATIO` in ``H_inf``; at the first pause where the membrane has
left the plate (smallest gap above :data:`LIFT_GAP` ``H_inf``) the state is remapped
conservatively onto a coarse mesh of :data:`LIFTED_CELLS` cells and the pull goes on
there.  The fine meniscus and neck cells that the contacting phase needs make the
lifted membrane extremely stiff (fastest rate ~ ``H^3 / (Gamma (R_M dxi)^4)``: -1.5e17 at
``Gamma = 100``, ``H_inf = 12`` on the 320-cell start mesh), and under the rising clamp the
BDF Newton iterations stall there (two solves in three fail, the largest increment always
in ``R_M``): 1217 steps per unit ``H_inf`` at rate 1 from the equilibrium at ``H_inf = 12``,
against 30 on 40 cells and 25 at fixed ``H_inf``.  The discrete equilibrium force on 40
cells is within 2.5e-6 of the exact one from ``H_inf = 10`` up.
The snap itself falls between two samples of the uniform grid, so the trapezoid across it is
off by up to ``Delta F dH / 2``; from the quasi-static snap height until the membrane has
lifted the output grid is :data:`SNAP_REFINE` times finer. Measured at ``Gamma = 100``,
``H_inf^0 = 5`` (lifted on 40 cells): W_sep with the grid refined 1, 10 and 100 times is
2.834577, 2.834051, 2.834027 at rate 0.1; 3.585130, 3.584849, 3.584849 at rate 10;
15.569767, 15.569608, 15.569608 at rate 1000 -- the refinement removes an error of up to
2e-4 relative that the single fine-mesh run with the uniform grid had (its W_sep: 2.834577,
3.584632, 15.570147). At the nine rates of `fig:DynamicEnergy` b, W_sep moves by at most 2.3e-4
relative and H* by at most 0.05 against that run; rate 1 takes 949 solver steps instead of
15651 (``benchmarks/paper.py``).

With adhesion (default film ``eps = 1e-3``, 100 cells, ``Gamma = 100``, ``H_inf^0 = 5``): ``W = 0.01``
gives W_sep 1.84 % above the adhesive quasi-static yank at rate 1 and 0.54 % below it at rate 0.1
(``W = 0``: 3.38 %, -0.32 %).  ``W = 0.1`` does not approach it at these rates: the sheet stays on
the film until ``H_inf = 18`` to 20 (the quasi-static snap is at 8.45) and W_sep is 3.5 (rate 1)
to 3.9 (rate 0.1) times the quasi-static 3.006.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ..params import check_positive
from ..physics import PAPER, Physics, physics_from
from .quasistatic import hinf_to, start_state, trace_path
from .runs import run_of, state_on_run
from .strategies import _yank

__all__ = ["DynamicDetachment", "dynamic_yank", "settled_state"]

#: settling time of the flat start before the pull (Ap:Dynamic Work Calc)
T_SETTLE = 1e3
#: tolerances of the two H* criteria (Ap:Dynamic Work Calc)
FORCE_RTOL = 0.01
WORK_RTOL = 0.01
#: ratio H* / (start of the work window) of criterion (ii)
WINDOW_RATIO = 5.0
#: clamp heights at which the staged run pauses to test the criteria (multiples of H_inf^0 from 5)
STAGES = (5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 12.0, 14.0, 17.0, 20.0, 25.0, 30.0, 40.0)
#: output spacing in H_inf (relative to H_inf^0) for the trapezoidal rule
DH_REL = 2e-3
#: candidate H* values tested per stage (a stride through the new samples)
CHECKS_PER_STAGE = 200
#: meshes tried in turn until a run does not fail (at Gamma=100, H_inf=5, int F dH to H_inf=12
#: changes by 1e-4 (rate 10) to 6e-4 (rate 1000) relative between 320 and 640/1280 cells)
CELL_LADDER = (320, 640, 1280)
#: BDF relative tolerance of the runs
RTOL = 1e-6
#: cells of the coarse mesh the pull continues on once the membrane has left the plate
LIFTED_CELLS = 40
#: the membrane counts as lifted when its smallest gap exceeds this fraction of H_inf
LIFT_GAP = 0.5
#: ratio of successive lift-watch pauses from the quasi-static snap height
LIFT_WATCH_RATIO = 1.08
#: output refinement (relative to DH_REL) from the quasi-static snap height until the membrane
#: has lifted (up to the first stage at most): the dynamic snap falls there
SNAP_REFINE = 10

#: solver counters summed over the stages of a pull
COUNTERS = ("nsteps", "nfev", "njev", "nlu", "wall_time")

STATUS_DETACHED = "detached"
STATUS_UNCONVERGED = "unconverged"
STATUS_FAILED = "failed"


@dataclass(frozen=True)
class DynamicDetachment:
    """Work of separation of a constant-rate yank (``eq:Wadh``, ``Ap:Dynamic Work Calc``).

    Attributes
    ----------
    work : float
        ``work_dynamic + work_tail``.
    work_dynamic, work_tail : float
        ``int_{H_inf^0}^{H*} F dH_inf`` from the simulation; the quasi-static work from ``H*`` to infinity.
    h_star : float
        Cut-off height (the last height reached when the criteria were not met).
    force_error, work_error : float
        Relative errors of criteria (i) and (ii) at ``h_star``.
    peak_force, peak_hinf : float
        Largest force during the pull and the clamp height where it occurs.
    quasi_static_work : float
        Quasi-static yank work from the equilibrium at ``(gamma, hinf0)``.
    status : str
        "detached" (criteria met), "unconverged" (last stage reached without
        meeting them) or "failed" (solver failure; partial results).
    pull_hinf, pull_force : ndarray
        The sampled pull, ``F`` against ``H_inf`` from ``hinf0`` to ``h_star``, for plots
        (`fig:DynamicEnergy` a).  (``hinf`` and ``force`` are deprecated names of these arrays:
        ``hinf`` read as the start height, which is ``hinf0``.)
    physics : Physics
        The physics of the runs (film and adhesion).
    """

    from .._html import repr_html as _repr_html_  # Jupyter: table and profile plot

    gamma: float
    hinf0: float
    rate: float
    work_dynamic: float
    work_tail: float
    h_star: float
    force_error: float
    work_error: float
    peak_force: float
    peak_hinf: float
    quasi_static_work: float
    status: str
    message: str = ""
    pull_hinf: np.ndarray = field(default=None, repr=False, compare=False)
    pull_force: np.ndarray = field(default=None, repr=False, compare=False)
    stats: dict = field(default_factory=dict, repr=False, compare=False)
    physics: Physics = field(default_factory=Physics, compare=False)

    strategy = "dynamic"

    @property
    def work(self) -> float:
        return self.work_dynamic + self.work_tail

    @property
    def hinf(self) -> np.ndarray:
        """Deprecated name of :attr:`pull_hinf` (the start height is :attr:`hinf0`)."""
        warnings.warn(
            "DynamicDetachment.hinf is deprecated: use pull_hinf (the start height is hinf0)",
            DeprecationWarning,
            stacklevel=2,
        )
        return self.pull_hinf

    @property
    def force(self) -> np.ndarray:
        """Deprecated name of :attr:`pull_force`."""
        warnings.warn("DynamicDetachment.force is deprecated: use pull_force", DeprecationWarning, stacklevel=2)
        return self.pull_force

    @property
    def parts(self) -> dict:
        return {"dynamic_to_h_star": self.work_dynamic, "quasi_static_tail": self.work_tail}

    @property
    def gap_vs_quasi_static(self) -> float:
        """``(W_sep - W_qs) / W_qs`` against the quasi-static yank."""
        return (self.work - self.quasi_static_work) / self.quasi_static_work

    @property
    def saving_vs_yank(self) -> float:
        return -self.gap_vs_quasi_static

    def as_dict(self) -> dict:
        return {
            "strategy": "dynamic",
            "gamma": self.gamma,
            "hinf": self.hinf0,
            "rate": self.rate,
            "work": self.work,
            "parts": self.parts,
            "saving_vs_yank": self.saving_vs_yank,
            "yank_work": self.quasi_static_work,
            "h_star": self.h_star,
            "force_error": self.force_error,
            "work_error": self.work_error,
            "peak_force": self.peak_force,
            "peak_hinf": self.peak_hinf,
            "status": self.status,
            "message": self.message,
            "physics": self.physics.as_dict(),
            "stats": dict(self.stats),
        }


@lru_cache(maxsize=8)
def settled_state(
    gamma: float, hinf0: float, t_settle: float = T_SETTLE, cells: int = CELL_LADDER[0], options=None, physics=None
):
    """The flat start evolved for ``t_settle`` at fixed ``(gamma, hinf0)`` (cached ``Result``);
    ``options`` and ``physics`` as in :func:`elastocap.simulate` (the pull continues with them)."""
    from ..dynamics import simulate

    res = simulate(gamma, hinf0, t_settle, initial="flat", mesh=cells, options=options, physics=physics)
    if res.status != "completed":
        raise ValueError(
            f"`hinf` = {hinf0:g}: the settling run at gamma = {gamma:g} ended with status "
            f"{res.status!r} ({res.message})."
        )
    return res


class _YankPath:
    """The quasi-static yank from the contacting start at ``(gamma, hinf0)``, height by height.

    Pulling up, the followed state stays on one stable run of the curve at ``gamma``
    (:mod:`.runs`) between two snaps (``snaps``: the yank's snaps, in order; ``snap``: the
    first, if any), so the state at ``h`` and the work between two heights need one
    equilibrium each -- the same numbers as :func:`.quasistatic.follow_path` to ``h`` (which
    also solves the start and the folds again on every call; tested against it).
    """

    def __init__(self, gamma, qs):
        self.gamma = gamma
        self.physics = qs.path.physics
        self.snaps = qs.path.snaps
        self.snap = self.snaps[0] if self.snaps else None
        self._runs = [run_of(gamma, self.physics, start_state(gamma, qs.path.hinf0, "contact", self.physics))]
        self._runs += [run_of(gamma, self.physics, s.state_after) for s in self.snaps]

    def _leg(self, h) -> int:
        """How many snaps the pull has passed at height ``h`` (reaching a fold is passing it)."""
        return sum(1 for s in self.snaps if h >= s.hinf)

    def state(self, h):
        """The followed equilibrium at clamp height ``h``."""
        return state_on_run(self.gamma, h, self.physics, self._runs[self._leg(h)])

    def work(self, a, b, state_b=None):
        """``int_a^b F dH_inf`` on the followed state (``hinf0 <= a < b < inf``), snap losses excluded."""
        u_b = (state_b or self.state(b)).energy
        u_a = self.state(a).energy
        i, j = self._leg(a), self._leg(b)
        passed = self.snaps[i:j]
        return u_b - u_a + sum(s.u_before - s.u_after for s in passed)


def _qs_work(gamma, hinf0, a, b, physics=PAPER):
    """Quasi-static work from ``a`` to ``b`` (``b`` may be inf) on the state followed from the start."""
    pw = trace_path(gamma, hinf0, (hinf_to(a), hinf_to(b)), "contact", physics)
    return float(sum(p.work for p in pw.pieces if p.segment == 1))


def _criteria(path, h, f, cum, k):
    """Relative errors of criteria (i) and (ii) at sample ``k`` (``h[k]`` is the candidate H*)."""
    hs = float(h[k])
    eq = path.state(hs)
    a = hs / WINDOW_RATIO
    w_dyn = float(cum[k] - np.interp(a, h, cum))
    w_qs = path.work(a, hs, eq)
    return abs(f[k] - eq.force) / eq.force, abs(w_dyn - w_qs) / abs(w_qs)


def _cumulative(hs, fs):
    h, f = np.asarray(hs), np.asarray(fs)
    return h, f, np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(h))])


def dynamic_yank(
    gamma,
    hinf0,
    rate,
    *,
    t_settle: float = T_SETTLE,
    cells=None,
    options=None,
    rtol: float | None = None,
    stages=STAGES,
    lifted_cells=LIFTED_CELLS,
    physics=None,
    film=None,
    adhesion=None,
    bending=None,
) -> DynamicDetachment:
    """Constant-rate pull-off from the settled contacting start (``Ap:Dynamic Work Calc``).

    Parameters
    ----------
    gamma, hinf0 : float
        Deformability and initial clamp height; the quasi-static state there must be in contact.
    rate : float
        Pulling rate ``dH_inf/dt > 0``, at least ``(max(stages) - 1) hinf0 / MAX_TIME`` (the
        pull must fit in :data:`~elastocap.dynamics.simulate.MAX_TIME`; 3.9e-12 at ``hinf0 = 10``).
    t_settle : float
        Settling time of the flat start.
    cells : int, optional
        Mesh cells.  Default: the first of :data:`CELL_LADDER` on which the
        film does not close (a fast pull thins it at the neck).
    options : SolverOptions, optional
        Integrator settings of every run (default: ``SolverOptions(rtol=RTOL)``).
    rtol : float, optional
        Shorthand for ``options.rtol``.
    stages : sequence of float
        Pause heights (multiples of ``hinf0``) at which the H* criteria are tested.
    lifted_cells : int or None
        Cells of the mesh the pull continues on once the membrane has left the plate;
        None keeps the start mesh throughout.
    physics : Physics, optional
        The physics of the runs (:func:`elastocap.simulate`): default the film
        :data:`~elastocap.contact.DEFAULT_FILM`; ``Physics(film=0)`` is the paper's sharp model
        (``Ap:Dynamic Work Calc``, figure 14).  With adhesion ``W > 0`` (which the dynamics carry
        through the film, so a film is needed) the H* criteria and the tail compare with the
        adhesive quasi-static yank (:func:`.strategies.yank` with the same physics).  With bending
        ``beta > 0`` the runs are the sheet's lubrication dynamics (:mod:`elastocap.dynamics.bending`)
        and the criteria and the tail compare with the sheet's quasi-static yank.
    film, adhesion, bending : float, optional
        Shorthands for ``physics.film``, ``physics.adhesion`` and ``physics.bending``.

    Returns
    -------
    DynamicDetachment
    """
    gamma = check_positive("gamma", gamma)
    hinf0 = check_positive("hinf", hinf0)
    rate = check_positive("rate", rate)
    from ..dynamics.simulate import MAX_TIME

    slowest = (max(stages, default=1.0) - 1.0) * hinf0 / MAX_TIME  # the pull must fit in MAX_TIME
    if rate < slowest:
        raise ValueError(
            f"`rate` must be at least {slowest:.3g} at H_inf = {hinf0:g} (the pull to "
            f"{max(stages):g} H_inf must last at most {MAX_TIME:g}), got {rate!r}."
        )
    from ..dynamics.simulate import run_physics, solver_options
    from ..dynamics.solver import SolverOptions

    options = solver_options(SolverOptions(rtol=RTOL) if options is None else options, rtol=rtol)
    sheet = physics_from(physics, film=film, adhesion=adhesion, bending=bending)
    physics = run_physics(None, sheet)  # a bad film (or adhesion without one) is refused before the runs
    t_settle = check_positive("t_settle", t_settle)
    ladder = CELL_LADDER if cells is None else (int(cells),)
    if any(c < 10 for c in ladder):
        raise ValueError("`cells` must be at least 10.")
    if lifted_cells is not None and (
        isinstance(lifted_cells, bool) or int(lifted_cells) != lifted_cells or lifted_cells < 10
    ):
        raise ValueError(f"`lifted_cells` must be None or an integer >= 10, got {lifted_cells!r}.")
    from .strategies import _check_start

    qs = _yank(*_check_start(gamma, hinf0, physics))  # also rejects a start that is not in contact
    for n in ladder:
        out = _pull(gamma, hinf0, rate, n, options, tuple(stages), t_settle, qs, lifted_cells, physics)
        if out.status != STATUS_FAILED or "gap closed" not in out.message:
            break  # a finer mesh only helps when the film closed at an under-resolved neck
    return out


def _lifted_mesh(cells):
    """The coarse :meth:`Mesh.graded` mesh of ``cells`` cells the pull continues on once lifted.

    Once the membrane has left the plate the gap is ``O(H_inf)`` everywhere and the profile is
    smooth, so the fine meniscus and neck cells of the contacting phase only add stiffness
    (the thin-film operator's fastest rate grows like ``H^3 / (Gamma (R_M dxi)^4)``).
    ``simulate(initial=result, mesh=...)`` transfers the state by the conservative remap of the
    adaptive solver (:func:`elastocap.dynamics.start.transfer`).
    """
    from ..dynamics import Mesh

    return Mesh.graded(int(cells))


def _pause_heights(hinf0, h_snap, stages):
    """Clamp heights at which the pull pauses, on the output grid of spacing ``DH_REL hinf0``.

    The stages of the H* test, and before them the lift watch: from the quasi-static snap
    height geometrically (ratio :data:`LIFT_WATCH_RATIO`) to the first stage, so the run can
    move to the coarse mesh soon after the membrane has left the plate.
    """
    dh = DH_REL * hinf0
    stage_h = sorted(float(m) * hinf0 for m in stages)
    watch = []
    if h_snap is not None and stage_h:
        h = h_snap
        while h < stage_h[0]:
            watch.append(h)
            h *= LIFT_WATCH_RATIO
    grid = sorted({hinf0 + round((h - hinf0) / dh) * dh for h in watch if h > hinf0 + dh})
    return [(h, False) for h in grid if h < stage_h[0] - 0.5 * dh] + [(h, True) for h in stage_h]


def _pull(gamma, hinf0, rate, cells, options, stages, t_settle, qs, lifted_cells, physics) -> DynamicDetachment:
    from ..dynamics import Ramp, simulate

    settled = settled_state(gamma, hinf0, float(t_settle), int(cells), options, physics)
    # restart the clock at the start of the pull: near t = 1e3 the float spacing (1.1e-13) is
    # above the smallest BDF steps a fast pull needs, and the run would stop as 'failed'
    prev = dataclasses.replace(settled, t=settled.t - settled.t[-1])
    t0 = 0.0
    ramp = Ramp(hinf0, rate, t_start=t0)
    hs, fs = [hinf0], [float(prev.force[-1])]
    status, message, h_reached = STATUS_UNCONVERGED, "criteria not met by the last stage", hinf0
    stats = dict.fromkeys(COUNTERS, 0)
    k_star = None
    h_checked = hinf0
    path = _YankPath(gamma, qs)
    lifted = lifted_cells is None
    mesh = None  # the mesh of the next stage: None continues on the previous one
    for h_end, is_stage in _pause_heights(hinf0, path.snap.hinf if path.snap else None, stages):
        if h_end <= h_reached + 0.5 * DH_REL * hinf0:
            continue
        if not is_stage and lifted:
            continue
        # the snap falls between the quasi-static snap height and the lift-off
        refine = SNAP_REFINE if not is_stage and path.snap is not None and h_end > path.snap.hinf else 1
        n_out = max(2, int(math.ceil((h_end - h_reached) / (DH_REL * hinf0)))) * refine
        grid = np.linspace(h_reached, h_end, n_out + 1)[1:]
        times = t0 + (grid - hinf0) / rate
        span = float(times[-1] - prev.t[-1])
        times[-1] = float(prev.t[-1]) + span  # simulate stops at t_start + span: the same float
        try:
            res = simulate(gamma, ramp, span, initial=prev, times=times, mesh=mesh, stop_hinf=h_end, options=options)
        except (RuntimeError, ArithmeticError, np.linalg.LinAlgError) as exc:
            status, message = STATUS_FAILED, f"solver raised {type(exc).__name__}: {exc}"
            break
        for key in COUNTERS:
            stats[key] += res.stats.get(key, 0)
        keep = res.hinf > h_reached
        hs.extend(res.hinf[keep].tolist())
        fs.extend(res.force[keep].tolist())
        h_reached = float(res.hinf[-1])
        if res.status not in ("detached", "completed"):
            status, message = STATUS_FAILED, f"stage to H_inf = {h_end:g}: {res.status}: {res.message}"
            break
        prev, mesh = res, None
        if not lifted and res.h_min[-1] >= LIFT_GAP * h_reached:
            mesh, lifted = _lifted_mesh(lifted_cells), True
            stats["lifted_at"] = h_reached
        if not is_stage:
            continue
        k_star = _first_converged(path, hs, fs, hinf0, h_checked)
        h_checked = h_reached
        if k_star is not None:
            status, message = STATUS_DETACHED, "both 1 % criteria met"
            break
    stats["cells"] = int(cells)
    return _detachment(gamma, hinf0, rate, qs, path, hs, fs, k_star, status, message, stats, physics)


def _first_converged(path, hs, fs, hinf0: float, h_checked: float):
    """The first sample above ``h_checked`` (among :data:`CHECKS_PER_STAGE` of the stage) where both
    1 % criteria hold, or None."""
    h, f, cum = _cumulative(hs, fs)
    cand = np.nonzero((h >= WINDOW_RATIO * hinf0) & (h > h_checked))[0]
    for k in cand[:: max(1, len(cand) // CHECKS_PER_STAGE)]:
        e_f, e_w = _criteria(path, h, f, cum, int(k))
        if e_f <= FORCE_RTOL and e_w <= WORK_RTOL:
            return int(k)
    return None


def _detachment(gamma, hinf0, rate, qs, path, hs, fs, k_star, status, message, stats, physics) -> DynamicDetachment:
    """The :class:`DynamicDetachment` of a pull sampled at ``(hs, fs)``, cut at ``k_star`` (or at
    its last sample), with the quasi-static tail from there."""
    h, f, cum = _cumulative(hs, fs)
    k = k_star if k_star is not None else len(h) - 1
    if h[k] >= WINDOW_RATIO * hinf0:
        e_f, e_w = _criteria(path, h, f, cum, k)
    else:
        e_f = e_w = math.nan
    tail = _qs_work(gamma, hinf0, float(h[k]), math.inf, qs.path.physics)
    i_peak = int(np.argmax(f[: k + 1]))
    return DynamicDetachment(
        gamma,
        hinf0,
        rate,
        float(cum[k]),
        tail,
        float(h[k]),
        float(e_f),
        float(e_w),
        float(f[i_peak]),
        float(h[i_peak]),
        qs.work,
        status,
        message,
        h[: k + 1],
        f[: k + 1],
        stats,
        physics,
    )
