"""Time integration of the semi-discrete lubrication model: stepping, events, remeshing, output.

The method-of-lines system of :mod:`.discretization` is integrated by the variable-order BDF
of :mod:`.bdf` with the exact structured Jacobian (band + dense ``S`` column + rank-one
border, factorised in O(n)).  :func:`integrate` steps it by hand, which gives: output at
requested times through the dense output; restarts at the declared breakpoints of
time-dependent controls; events located on the interpolant (flooding, ``R_M = 1``; detachment,
``H_inf`` reaching a threshold under force control); a positivity guard (a step that makes any
gap ``H <= 0`` is rejected and retried from the previous state with a quarter of the step);
and remeshing at a closing neck (:mod:`.remesh`), a restart of the integrator on the new mesh.

Volume: ``R_M`` is eliminated by the volume constraint (:mod:`.discretization`), so every state
the integrator produces has volume 1 to round-off, whatever the step.

The flat start is inconsistent with the meniscus curvature condition, so the first step is
tiny (``FIRST_STEP``) and the mesh is fine at ``xi = 1``.

Measured behaviour (tables by ``benchmarks/dynamics.py``) is recorded in :data:`MEASURED` and,
for the compiled step (:mod:`.bdf_kernel`, used for the membrane under constant controls), in
:data:`MEASURED_COMPILED`; what the integrator's levers do to the touchdown's steps and accuracy in
:data:`MEASURED_TOUCHDOWN_LEVERS`.
"""

from __future__ import annotations

import dataclasses
import time as _time
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from .bdf import BDF
from .discretization import ControlValues, Discretization
from .remesh import MAX_REMESHES, remap

__all__ = [
    "integrate",
    "Problem",
    "SolverOptions",
    "Trajectory",
    "FIRST_STEP",
    "FLOOD_RADIUS",
    "DEFAULT_RTOL",
    "DEFAULT_ATOL",
    "FOLLOW_START",
    "FOLLOW_PER_DECADE",
]

#: refresh the Jacobian's border (the meniscus coupling) at every step that reuses an older
#: Jacobian (``BDF(refresh=...)``).  It pays when many iterations run on one Jacobian; with the
#: Jacobian policy of :mod:`.bdf` (3 iterations, then a fresh one) it does not: row b took
#: 1573 iterations, 193 Jacobians, 482 refreshes with it, 1984 / 338 / 0 without, and 9451 /
#: 1235 / 2338 against 9631 / 1351 / 0 on the touchdown row -- a refresh (~34 us) costs more than
#: the iterations and Jacobians it saves (``benchmarks/dynamics.py``)
REFRESH_BORDER = False
#: evaluate the Newton matrix at the predicted state but in the frame of the step's start: the
#: band and the ``S`` column of the Jacobian at the kinematic meniscus speed ``Sdot`` of the last
#: accepted state, not of the prediction (:func:`.newton_kernel.membrane_jacobian_at_frame`).
#: The kinematic ``Sdot`` is the meniscus curvature, and once the meniscus has sealed (cells
#: ``~eps/90`` wide at ``xi = 1``) a predictor error of ~1e-4 in their gaps moves it by orders of
#: magnitude (W = 1, eps = 2e-3 at t = 2000: 2e-5 at the step's start, -0.25 to -2.8 at the
#: predictions of steps of 0.3 to 1.3).  The exact Jacobian there carries a moving-frame
#: advection across the steep edge of the adhered annulus that the solution does not have --
#: eigenvalues up to +24 against <= -0.009 at the accepted state -- and the simplified Newton
#: iteration diverged at every step longer than ~0.3, though the error test allowed 30 times more
#: (t = 2000..2020: 45 convergence failures in 85 steps; 2 in 35 steps with the frame of the
#: step's start).  Measured before/after in ``benchmarks/dynamics_map.py``'s docstring.  (False:
#: the exact Jacobian at the prediction, in the Python step only, for measurements.)
FRAME_FROM_STEP_START = True
#: first trial step after a (re)start; the meniscus layer of the flat start is very stiff
FIRST_STEP = 1e-12
#: the drop floods the clamp when R_M reaches this radius
FLOOD_RADIUS = 1.0 - 1e-9
#: default relative tolerance of the BDF error control
DEFAULT_RTOL = 1e-6
#: default absolute tolerance on the deflection ``H_inf - H``, in units of its natural size
#: ``min(1, Gamma / (pi H_inf^2))`` (:class:`SolverOptions`)
DEFAULT_ATOL = 1e-7
#: neck-following remeshing (``adapt="follow"``): scheduled at FOLLOW_START * 10^(j / FOLLOW_PER_DECADE)
FOLLOW_START = 10.0
FOLLOW_PER_DECADE = 4
#: first trial step after a remesh onto or from a mesh with the refinement at the edge of an
#: adhered region (:mod:`.edge_remesh`), as a fraction of the last accepted step (and at least
#: 100 float spacings of t: ``FIRST_STEP`` is below ten of them once t > ~50, where the
#: integrator then fails at once).  Measured at Gamma = 1000, H_inf = 5, 320 cells (CPU s median
#: of 3 / steps / Newton failures) at W = 0.5, eps = 1e-3 and W = 1, eps = 2e-3: 0.01 gave
#: 1.73 / 13963 / 1111 and 1.91 / 16753 / 1269 (~20 failures after each move, halving the step
#: down to ~1e-8 of it), 1e-6 1.62 / 13971 / 477 and 1.79 / 16767 / 534, 1e-8 1.63 / 13951 /
#: 133 and 1.78 / 16749 / 138, 1e-10 1.61 / 14005 / 81 and 1.76 / 16763 / 38.  The moves alone
#: (the meniscus grading and necks unchanged) do not count towards ``MAX_REMESHES``.
EDGE_RESTART = 1e-8
#: consecutive positivity rejections (each cuts the step by 4) before the run is declared failed
MAX_REJECTIONS = 12
#: a run whose accepted steps stay below STALL_RATIO * t for STALL_STEPS steps in a row has met a
#: singularity (e.g. the sharp model's meniscus seal H_M -> 0): it stops with status "failed"
STALL_RATIO = 1e-11
STALL_STEPS = 200

#: ``benchmarks/dynamics.py --base`` on the project's 2-core machine, shared and loaded (load
#: average ~12; wall and CPU seconds, median of 3; "before" is the previous integrator -- 14
#: iterations on one Jacobian with its border refreshed every step, the retry after a Newton
#: failure on the failed step's Jacobian -- in the same invocation, alternating case by case).
#: On the quiet machine row b took 0.21 s before.  Earlier still (before the deflection
#: unknowns, the volume elimination of R_M, the compiled kernels and the own BDF) row b took
#: 0.57-0.9 s (477 steps, 372 Jacobians), row d640 7-9 s, row d1280 78 s.
MEASURED = """
case                                 wall [s]  cpu [s]  steps  nfev   newton/step  njev  newton fail  accuracy
before:
b  dimple Gamma=100, H=5, 1e4        1.849     0.432    593    4109   6.9          137   0            |dF/F| vs Richardson: 1.0e-06
t  touchdown Gamma=1000, H=5, 1e4    12.121    3.504    3189   26363  8.3          781   180          F/F_stat-1 = -9.59e-03; cpu 8.1x row b
t  touchdown Gamma=10000, H=10, 1e4  12.363    3.195    4205   34084  8.1          629   246          F/F_stat-1 = -1.12e-02; cpu 7.4x row b
a  Gamma=1, H=5, t<=1e-2             0.540     0.136    286    743    2.6          1     0            max |dF/F|, t>=1e-6: 1.1e-06
after:
b  dimple Gamma=100, H=5, 1e4        0.742     0.223    562    1980   3.52         339   0            |dF/F| vs Richardson: 7.6e-07
t  touchdown Gamma=1000, H=5, 1e4    3.169     0.912    2804   9581   3.42         1340  8            F/F_stat-1 = -9.60e-03; cpu 4.1x row b
t  touchdown Gamma=10000, H=10, 1e4  4.517     1.165    3602   12708  3.53         1637  33           F/F_stat-1 = -1.12e-02; cpu 5.2x row b
a  Gamma=1, H=5, t<=1e-2             0.207     0.055    286    592    2.07         2     0            max |dF/F|, t>=1e-6: 1.3e-06
"""
#: The compiled step (:mod:`.newton_kernel`: the simplified-Newton iteration, the right-hand side
#: and the tangent Jacobian each one call; :mod:`.bdf_kernel`: the whole BDF step of the membrane
#: under constant controls one call), ``benchmarks/dynamics.py --base`` against the Python step
#: in the same invocation, alternating case by case: CPU seconds (``time.process_time``), median
#: of 3 runs, 2-core machine shared by other jobs (load average 3-6).  Row ``bd`` is
#: ``simulate(100, 5, 1e4)`` with every default (the film, 283 output times).  Steps, iterations
#: and Jacobians are those of the Python step to a few (round-off of reordered sums); no accuracy
#: figure changed beyond its last digit.  The touchdown stays ~5x row b: its steps (2806 against
#: 562) are not bought by the tolerance (rtol 1e-8 takes 3090) but by the contact front crossing
#: cells (h/t ~ 3e-3 for 1 < t < 1e3 at rtol 1e-6 and 1e-8 alike); the step's cost is now the same.
#: Rows bb, tb: the sheet's compiled step (:mod:`.bending_step`) against its Python step, later
#: (load average 2-3).
MEASURED_COMPILED = """
case                                 cpu before [s]  cpu after [s]  steps before/after  accuracy before/after
b  dimple Gamma=100, H=5, 1e4        0.147           0.049          562 / 562           |dF/F| vs Richardson 7.6e-07 / 7.7e-07
bd dimple, defaults (film, outputs)  0.201           0.066          567 / 568           |dF/F| vs Richardson 6.7e-07 / 6.7e-07
a  Gamma=1, H=5, t<=1e-2             0.042           0.018          286 / 286           max |dF/F| 1.3e-06 / 1.3e-06
t  touchdown Gamma=1000, H=5, 1e4    0.755           0.252          2804 / 2806         F/F_stat-1 -9.60e-03 / -9.60e-03 (5.1x / 5.2x row b)
t  touchdown Gamma=10000, H=10, 1e4  0.973           0.334          3602 / 3613         F/F_stat-1 -1.12e-02 / -1.12e-02
bb dimple, beta=1e-4 (sheet's step)  0.202           0.098          587 / 586           |dF/F| vs Richardson 4.0e-06 / 4.0e-06
tb touchdown, beta=1e-4 (sheet's)    1.031           0.572          2336 / 2306         |dF/F| vs 2x cells 1.5e-05 / 1.3e-05
"""
#: Where the touchdown's steps go (Gamma = 1000, H_inf = 5, 320 cells, after): ~600 of the 2800
#: climb back from ``FIRST_STEP`` after the four remeshes (seal at t = 1e-3, unseal at 117, seal
#: and unseal at 188 and 3300; ~150 steps each, error-limited: the remapped state's transient is
#: resolved, not a step-size cap), and most of the rest follow the contact front, the edge of
#: the region lying on the film, which is 2-4 cells wide and crosses ~100 cells inward between
#: t = 0.01 and 10 (the error norm's largest entry sits on it; ~15 steps per cell crossed).
#: Newton failures on the film's H^-9 pressure were 180 before, almost all of them one failure
#: repeated: the retry after a failure kept the Jacobian of the failed, too long step and halved
#: the step ~10 times (a fresh Jacobian at every retry, :mod:`.bdf`).
#: Measured again (per-step log, 2772 steps): after each remesh 95, 85, 127 and 97 steps lie
#: within 1e-3 t_remesh of it, the error norm's largest entry on the meniscus layer that the new
#: mesh resolves differently; restarting from the step before the remesh (or 0.1, 0.01 of it)
#: instead of ``FIRST_STEP`` took 2785, 2785, 2778 steps against 2802 and 96, 82, 69 Newton
#: failures against 8 -- the transient is resolved either way, so the restart stays at
#: ``FIRST_STEP``.  On the front the largest entry is one cell at H = 1.5-3.6 eps (median share
#: of the norm 0.35), weighted by ``atol`` (1e-7 on the gap).  With adhesion the front is the
#: edge of the adhered region, leaving the film at the slope sqrt(2 Gamma W) ~ 30: ~eps / 30 ~
#: 3e-5 wide in R against cells of ~6e-4, so it advances by snapping a cell at a time -- each
#: cell collapses onto the film in ~5e-4 at t ~ 0.6 (the step falling to ~2e-7, an error-test
#: rejection at most steps, a Newton failure at the bottom), then its neighbours relax over three
#: decades of time scale (~60 steps growing 1.5x every order + 1 steps, error-limited): ~100
#: steps per cell crossed, ~240 cells at W = 0.5 (16146 steps against 2802 without adhesion).
#: That is the discretisation's front, not the physics: the final force of W = 0.5, eps = 1e-3
#: (W = 1, eps = 2e-3) moves by 9 % (20 %) from 320 to 640 cells, against 2e-5 (1.4e-5) from rtol
#: 1e-6 to 1e-8.  What remains is a resolved or sub-cell contact line (cells
#: ~eps / sqrt(2 Gamma W) at the front), not the integrator.  Since then the outer edge (next to
#: the meniscus, which sets the force after the reopening) is followed by a refinement
#: (:mod:`.edge_remesh`): F(1e4) agrees on 320/640/1280 cells to 5e-4 (W = 0.5) and 4e-4 (W = 1);
#: the inner front of the sealed stage still snaps (6764 of 13951 steps at W = 0.5, 320 cells).
#:
#: SUNDIALS' CVODE (scikit-sundae 1.2, ``benchmarks/dynamics.py --cases cvode``) on row b with
#: the same residual and the same structured factor as GMRES preconditioner (exact Jacobian-vector
#: products, one Krylov iteration) lost: its error weights ``rtol |y_i| + atol`` cannot express the
#: problem's magnitude (:meth:`~.discretization.Discretization.error_magnitude`), so it takes
#: 2000-4400 steps where the own BDF takes 562, for the same force accuracy: measured (loaded
#: machine, CPU s / steps / |dF/F| against rtol = 1e-10) rtol 1e-6, atol 1e-7: 0.59 / 2733 /
#: 4.4e-6; rtol 1e-6, atol 1e-6: 0.49 / 2162 / 5.5e-7; rtol 1e-8, atol 1e-9: 0.82 / 4437 / 5e-9;
#: the own BDF 0.15-0.22 / 562 / 2.3e-8; with atol 1e-4 CVODE fails (convergence failures at
#: t = 3957).  CVODE's own C stepping is cheaper per step than this Python loop, but not 4x.
#: The integrator's levers on the touchdown (Gamma = 1000, H_inf = 5 to 1e4, default film; the
#: target is 3x the dimple's CPU, ~1700 steps at its cost per step), measured by
#: ``benchmarks/touchdown_levers.py`` (table below): steps, and the force's time-integration error,
#: the largest ``|dF/F|`` over 29 output times 1e-3..1e4 against rtol = 1e-9 with the remesh times
#: imposed (a tight run that remeshes where its own steps land moves F(1e4) by 1.9e-6 through the
#: remesh time alone).  The error tolerances, the film cells' weights, an error on log H and the
#: controller's constants all move the run along one curve to within 2 % of the steps, error ~
#: steps^-2.1 (each 10 % of steps saved costs ~25 % of accuracy): the error sits on the contact
#: front at t = 3-18, whose cells at H = 2-100 eps (all weighted by ``atol``) all count, so no
#: weighting of the film alone buys steps; nor is the error the Newton iteration's (a tolerance
#: 100 times tighter: 1.06e-5, at 45 % more iterations).  Off that curve only a backward-Euler
#: step over 1e-6..1e-4 t after each remesh (jumping the remapped layer's transient instead of
#: resolving it): 4-9 % fewer steps at the same largest error, but an uncontrolled step (at 1e-6 t without
#: an admissibility check it landed on a state with H < 0), not adopted.  The remeshes are needed
#: (never unsealing fails at t = 2121).  No lever reaches the target at equal accuracy;
#: ``atol = 1e-6`` reaches 3.1x at 2.6 times the error.  For scale, the force's discretisation
#: error on the default 320 cells is 7.5e-2 at t = 1 (against 2560 cells; 3.9e-2 on 640, 1.5e-2
#: on 1280), ~6000 times the time integration's; the steps are the front's, hardly the mesh's
#: (2772, 2676, 2631, 2581, 2456 on 320, 400, 480, 640, 1280 cells).  The touchdown Gamma = 1e4, H_inf = 10 alike
#: (``--gamma 1e4 --hinf 10``): 3583 steps at 7.2e-6; atol 3e-7 2988 at 1.0e-5, atol 1e-6 2397 at
#: 3.5e-5, weights x10 on cells H < 0.1 2767 at 1.8e-5, the step change between order changes
#: (>= 1.5x) 3533 at 7.1e-6, the backward-Euler restart (1e-6 t) 3562 at 7.1e-6.
MEASURED_TOUCHDOWN_LEVERS = """
row           lever                                         cpu [s] (x dimple)  steps (x dimple)  rejected  newton fail  max |dF/F|  at 1e4
baseline      defaults (rtol 1e-6, atol 1e-7)               0.243 (4.6x)        2772 (4.9x)       201       2            1.19e-05    4.8e-10
rtol 1e-8     rtol 1e-8 (atol 1e-7)                         0.259 (4.9x)        3068 (5.5x)       181       0            8.72e-06    5.4e-10
atol 3e-7     atol 3e-7                                     0.202 (3.8x)        2261 (4.0x)       159       2            1.54e-05    6.1e-09
atol 1e-6     atol 1e-6                                     0.165 (3.1x)        1748 (3.1x)       87        14           3.10e-05    1.5e-08
film x0.3     weights x0.3 on cells H < 5 eps               (Python step)       3159 (5.6x)       270       1            8.41e-06    5.1e-10
film x3       weights x3 on cells H < 5 eps                 (Python step)       2590 (4.6x)       177       3            1.54e-05    1.3e-09
film x10      weights x10 on cells H < 5 eps                (Python step)       2528 (4.5x)       200       7            1.33e-05    1.7e-09
thin x10      weights x10 on cells H < 0.1                  (Python step)       2042 (3.6x)       152       5            1.82e-05    2.6e-09
log H 2.5e-5  weights >= 2.5e-5 H (error on log H)          (Python step)       2315 (4.1x)       225       4            2.05e-05    1.2e-10
log H 5e-5    weights >= 5e-5 H (error on log H)            (Python step)       2129 (3.8x)       204       7            2.11e-05    4.6e-09
safety 0.8    controller safety 0.8 (0.9)                   (Python step)       3016 (5.4x)       117       0            7.56e-06    6.7e-10
safety 1.0    controller safety 1.0 (0.9)                   (Python step)       2604 (4.6x)       434       6            1.54e-05    5.4e-10
cap 2         growth cap 2 (10)                             (Python step)       2843 (5.1x)       195       1            1.17e-05    5.9e-10
cap 4         growth cap 4 (10)                             (Python step)       2790 (5.0x)       192       3            1.19e-05    9.3e-10
between 1.2   step change between order changes, >= 1.2x    (Python step)       2651 (4.7x)       229       1            1.43e-05    7.2e-10
between 1.5   step change between order changes, >= 1.5x    (Python step)       2718 (4.8x)       199       0            1.17e-05    1.8e-11
newton 3e-5   Newton tolerance 3e-5 of the error bound      (Python step)       2797 (5.0x)       175       3            1.06e-05    1.7e-10
BE 1e-4       backward Euler over 1e-4 t after each remesh  (Python step)       2510 (4.5x)       199       1            1.16e-05    2.9e-09
BE 1e-5       backward Euler over 1e-5 t after each remesh  (Python step)       2569 (4.6x)       190       2            1.19e-05    9.5e-10
BE 1e-6       backward Euler over 1e-6 t after each remesh  (Python step)       2608 (4.6x)       193       2            1.19e-05    4.0e-10
no unseal     never back to the default grading             (Python step)       21450 (38.2x)     173       10176        failed at t = 2121
"""


@dataclass(frozen=True)
class SolverOptions:
    """Integrator settings shared by every driver (``simulate``, force control, protocols).

    Attributes
    ----------
    rtol : float
        Relative tolerance of the local error (on the deflection, or on the gap where that is
        smaller: :meth:`~.discretization.Discretization.error_magnitude`).
    atol : float
        Absolute tolerance on the deflection ``H_inf - H`` in units of its natural size
        ``min(1, Gamma / (pi H_inf^2))``: an absolute tolerance on the gap for a soft membrane,
        and on the deflection ``~ Gamma / (pi H_inf^2)`` of a stiff one (the rigid limit, where
        the deflection is all there is of the force's departure from ``2/H_inf^2``).
    first_step : float
        First trial step after every (re)start.
    adapt : bool or "follow"
        Refine the mesh at an under-resolved closing neck (:mod:`.remesh`); ``"follow"`` also
        re-centres the refinement on the neck at ``FOLLOW_START 10^(j/FOLLOW_PER_DECADE)``.
    """

    rtol: float = DEFAULT_RTOL
    atol: float = DEFAULT_ATOL
    first_step: float = FIRST_STEP
    adapt: object = True

    def __post_init__(self):
        from ..params import check, check_positive

        object.__setattr__(self, "rtol", check("rtol", self.rtol))
        object.__setattr__(self, "atol", check("atol", self.atol))
        object.__setattr__(self, "first_step", check_positive("first_step", self.first_step))
        if self.adapt not in (True, False, "follow"):
            raise ValueError(f"`adapt` must be True, False or 'follow', got {self.adapt!r}.")

    def replace(self, **changes) -> "SolverOptions":
        """A copy with some settings changed (validated like the constructor)."""
        return dataclasses.replace(self, **changes)

    def as_params(self) -> dict:
        """The settings as entries of a Result's ``params``."""
        return dataclasses.asdict(self)


@dataclass
class Problem:
    """What to integrate: the closure (with its mesh) and the controls as functions of ``t``."""

    disc: Discretization
    gamma: object
    control: object
    rate: object
    breakpoints: tuple = ()
    stop_hinf: float | None = None

    def at(self, t) -> ControlValues:
        """The controls at ``t``.  The last two are kept: a step asks for its start (the error
        weights) and its end (Newton, the Jacobian, the checks) many times, alternately."""
        cache = self.__dict__.setdefault("_last", [])
        for s, value in cache:
            if s == t:
                return value
        value = ControlValues(self.gamma(t), self.control(t), self.rate(t))
        cache.insert(0, (t, value))
        del cache[2:]
        return value


@dataclass
class Trajectory:
    """Output of :func:`integrate`: states at the output times, each with its discretisation."""

    t: list = field(default_factory=list)
    y: list = field(default_factory=list)
    discs: list = field(default_factory=list)
    status: str = "completed"
    message: str = ""
    stats: dict = field(default_factory=dict)

    def add(self, t, y, disc):
        if self.t and t <= self.t[-1]:
            return
        self.t.append(float(t))
        self.y.append(np.array(y, dtype=float))
        self.discs.append(disc)

    def truncate(self, t):
        keep = sum(1 for s in self.t if s <= t)
        del self.t[keep:], self.y[keep:], self.discs[keep:]


class _Stepper:
    """The BDF integrator on the current mesh, rebuilt at restarts and remeshes."""

    def __init__(self, problem: Problem, options: SolverOptions, stats: dict):
        self.problem, self.options, self.stats = problem, options, stats
        self.disc = problem.disc
        self.bdf = None

    def start(self, t, y, t_bound, first_step):
        disc, at = self.disc, self.problem.at

        # (the floating-point warnings of a bad Newton iterate are silenced around each step)
        def fun(s, v):
            return disc.rhs(v, at(s))

        # the membrane's Newton matrix in the frame of the step's start (FRAME_FROM_STEP_START);
        # a closure with its own Jacobian (the sheet) keeps it
        framed = FRAME_FROM_STEP_START and type(disc).jacobian is Discretization.jacobian

        def jac(s, v):
            b = self.bdf
            if not framed or b is None:  # (the first Jacobian of a start is at the start itself)
                return disc.jacobian(v, at(s))
            return disc.jacobian(v, at(s), frame=disc.meniscus_speed(b.D[0], at(b.t))[1])

        def magnitude(v):
            return disc.error_magnitude(v, at(self.bdf.t if self.bdf else t))

        def refresh(J, s, v):
            return disc.border(v, at(s), J)

        def newton(s, *args):
            return disc.newton_iteration(at(s), *args)

        href, _ = disc.reference(at(t))
        # constant controls: every attempt's right-hand side is known, the whole step compiles
        constant = all(getattr(f, "constant", False) for f in (self.problem.gamma, self.problem.control))
        # (the compiled step always takes the Newton matrix in the frame of the step's start)
        compiled = (
            disc.compiled_step_arguments(at(t)) if constant and not REFRESH_BORDER and FRAME_FROM_STEP_START else None
        )
        # on d = (H_ref - H)/Gamma_ref, whose natural size is min(1/Gamma_ref, 1/(pi H_ref^2))
        atol = self.options.atol * min(1.0 / disc.gamma_ref, 1.0 / (np.pi * href * href))
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            self.bdf = BDF(
                fun,
                jac,
                t,
                y,
                t_bound,
                rtol=self.options.rtol,
                atol=atol,
                magnitude=magnitude,
                first_step=min(first_step, t_bound - t),
                refresh=refresh if REFRESH_BORDER else None,
                factor=disc.newton_factor,
                newton=newton,
                compiled=compiled,
            )

    def stop(self):
        if self.bdf is not None:
            for key in ("nfev", "njev", "nlu", "nrefresh", "nniter"):
                self.stats[key] += getattr(self.bdf, key)
            self.stats["nrejected_error"] += self.bdf.nrejected
            self.stats["nnewton_failures"] += self.bdf.nnewton_fail
            self.bdf = None


def _follow_times(t0, t_end, adapt):
    if adapt != "follow" or t_end <= FOLLOW_START:
        return set()
    j = np.arange(int(np.floor(FOLLOW_PER_DECADE * np.log10(t_end / FOLLOW_START))) + 1)
    return {float(v) for v in FOLLOW_START * 10.0 ** (j / FOLLOW_PER_DECADE) if t0 < v < t_end}


def _remeshed(disc, y, at, follow=False, H=None, S=None):
    """``(new_disc, new_y)`` refined at a sealed meniscus or at a neck of state ``y``, or ``None``;
    ``H``, ``S``: the cell gaps and meniscus area of ``y`` when the caller has them."""
    H = disc.gaps(y, at) if H is None else H
    h_m = disc.meniscus_height(y, at)
    new = disc.adapted_mesh(y, at, H, h_m, follow)  # the closure's remeshing rules (.remesh)
    if new is None:
        return None
    S = float(disc.meniscus_area(y, at) if S is None else S)
    soft = _grading(new) == _grading(disc.mesh)  # only the edge refinement moved (.remesh.remap)
    heights = remap(disc.mesh, S * H, new, S * h_m, soft=soft) / S  # same volume with the same R_M
    nd = disc.rebuilt(new)
    return nd, nd.transferred_state(at, heights)  # the closure's state of the remapped gaps


def integrate(
    problem: Problem, y0, t_end: float, times, options: SolverOptions = SolverOptions(), progress=None
) -> Trajectory:
    """Integrate ``problem`` from ``times[0]`` to ``t_end``, recording states at ``times``.

    Parameters
    ----------
    problem : Problem
        Closure, mesh and controls; remeshing keeps the closure
        (:meth:`~.discretization.Discretization.rebuilt`).
    y0 : ndarray
        Initial state ``(d_0 .. d_{n-1})`` (:mod:`.discretization`).
    t_end : float
    times : ndarray
        Increasing output times, ``times[0]`` is the start time and ``times[-1] == t_end``.
    options : SolverOptions
    progress : callable(t), optional
        Called after every accepted step.

    Returns
    -------
    Trajectory
        Status ``"completed"``, ``"flooded"``, ``"detached"`` or ``"failed"``, with everything
        computed until the stop (the last state is always recorded).
    """
    run = _Integration(problem, y0, t_end, times, options, progress)
    follow = _follow_times(run.t, t_end, options.adapt)
    seg_ends = sorted({float(b) for b in problem.breakpoints if run.t < b < t_end} | follow) + [t_end]
    wall0 = _time.perf_counter()
    if problem.stop_hinf is not None:
        hinf = run.stepper.disc.hinf_of(run.y, problem.at(run.t))
        if hinf >= problem.stop_hinf:
            # e.g. a load so far above the state's force that the plate jumps past the threshold
            run.finish("detached", f"H_inf = {hinf:.6g} >= {problem.stop_hinf:g} already at t = {run.t:.6g}")
    for seg_end in seg_ends:
        if not run.running:
            break
        run.segment(seg_end, seg_end in follow)
    out = run.out
    if out.status in ("completed", "failed"):
        out.add(run.t, run.y, run.stepper.disc)
    out.stats["wall_time"] = _time.perf_counter() - wall0
    return out


class _Integration:
    """One :func:`integrate` call: the trajectory so far, the stepper, the current state ``(t, y)``
    and the counters of consecutive rejected and stalled steps."""

    def __init__(self, problem: Problem, y0, t_end: float, times, options: SolverOptions, progress):
        self.problem, self.options, self.progress, self.at = problem, options, progress, problem.at
        self.t, self.y = float(times[0]), np.asarray(y0, dtype=float)
        self.out = Trajectory()
        self.out.add(self.t, y0, problem.disc)
        self.out_times, self.k_out = [float(s) for s in times[1:]], 0
        self.stats = {
            "nfev": 0,
            "nniter": 0,
            "njev": 0,
            "nrefresh": 0,
            "nlu": 0,
            "nsteps": 0,
            "nrejected_error": 0,
            "nnewton_failures": 0,
            "nrejected_positivity": 0,
            "nremesh": 0,
        }
        self.out.stats = self.stats
        self.stepper = _Stepper(problem, options, self.stats)
        self.rejections = self.stalled = self.edge_moves = 0
        self.step0 = options.first_step
        self.finish("completed", f"reached t_end = {t_end:g}")

    @property
    def running(self) -> bool:
        return self.out.status == "completed"

    def finish(self, status: str, message: str) -> None:
        self.out.status, self.out.message = status, message

    def segment(self, seg_end: float, follow: bool) -> None:
        """Step to ``seg_end`` (a breakpoint of the controls, a scheduled remesh or ``t_end``)."""
        self.step0 = self.options.first_step
        while self.t < seg_end and self.running:
            self.step(seg_end)
        self.stepper.stop()
        if follow and self.running and self.t >= seg_end and self.stats["nremesh"] - self.edge_moves < MAX_REMESHES:
            self.remesh(follow=True)

    def step(self, seg_end: float) -> None:
        """One attempted step: rejected (non-positive gap, lost meniscus), failed, or accepted."""
        stepper, at = self.stepper, self.at
        if stepper.bdf is None:
            stepper.start(self.t, self.y, seg_end, self.step0)
        bdf = stepper.bdf
        t_old, y_old = self.t, self.y
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            ok, msg = bdf.step()
        if not ok:
            self.finish(
                "failed", f"integrator failed at t = {t_old:.6g}: {msg}{_gap_report(stepper.disc, y_old, at(t_old))}"
            )
            return
        disc = stepper.disc
        t_new, y_new = bdf.t, bdf.y
        H, h_min, s_new = disc.admissibility(y_new, at(t_new))
        if not (h_min > 0.0 and 0.0 < s_new < 4.0):  # False for a NaN; an infinite gap gives S = 0
            self.reject(t_old, t_new)
            return
        self.rejections = 0
        self.stats["nsteps"] += 1
        self.stalled = self.stalled + 1 if t_new - t_old < STALL_RATIO * t_new else 0
        if self.stalled >= STALL_STEPS:
            self.finish(
                "failed",
                f"step size collapsed to {t_new - t_old:.3g} near t = {t_new:.6g}: "
                f"the solution is singular there{_gap_report(disc, y_new, at(t_new))}",
            )
            self.out.add(t_new, y_new, disc)
            self.t, self.y = t_new, y_new
            return
        self.accept(disc, bdf, t_old, y_old, H, s_new)
        if self.progress is not None:
            self.progress(self.t)

    def reject(self, t_old: float, t_new: float) -> None:
        """A step whose state is not admissible: retried from ``t_old`` with a quarter of the step."""
        self.rejections += 1
        self.stats["nrejected_positivity"] += 1
        self.stepper.stop()
        if self.rejections > MAX_REJECTIONS:
            self.finish(
                "failed", f"gap closed (H <= 0) near t = {t_new:.6g}; {MAX_REJECTIONS} consecutive rejected steps"
            )
        self.step0 = 0.25 * (t_new - t_old)

    def accept(self, disc, bdf, t_old: float, y_old, H, s_new) -> None:
        """Record the outputs inside the step, then look for an event, the substrate, a remesh."""
        at, out = self.at, self.out
        t_new, y_new = bdf.t, bdf.y
        dense = _LazyDense(bdf)
        while self.k_out < len(self.out_times) and self.out_times[self.k_out] <= t_new:
            s = self.out_times[self.k_out]
            out.add(s, dense(s), disc)
            self.k_out += 1
        self.t, self.y = t_new, y_new
        event = _event(self.problem, disc, dense, t_old, y_old, t_new, y_new, s_new)
        if event is not None:
            te, status, message = event
            out.truncate(te)
            out.add(te, dense(te), disc)
            self.t, self.y = te, out.y[-1]
            self.finish(status, message)
        elif disc.hinf_of(self.y, at(self.t)) <= 0.0:
            self.finish("failed", f"the plate reached the substrate (H_inf <= 0) at t = {self.t:.6g}")
        elif self.options.adapt and self.stats["nremesh"] - self.edge_moves < MAX_REMESHES:
            old = disc.mesh
            if self.remesh(H=H, S=s_new):  # no event: y is the step's y_new
                self.step0 = self.options.first_step  # the remapped state has a stiff layer
                new = self.stepper.disc.mesh
                if _grading(new) == _grading(old):  # only the edge refinement moved
                    self.edge_moves += 1  # (they follow the edge as far as it goes: not capped)
                if "edge" in (old.spec or {}) or "edge" in (new.spec or {}):
                    floor = 100.0 * abs(np.spacing(t_new))  # (the integrator refuses < 10 spacings)
                    self.step0 = max(self.step0, EDGE_RESTART * (t_new - t_old), floor)

    def remesh(self, **where) -> bool:
        """Move to the mesh :func:`_remeshed` proposes, if any; True if it did.  A transfer that
        fails in its arithmetic (a singular Jacobian of the remapped state, a division by zero)
        ends the run with status "failed" on the mesh it had, keeping everything computed."""
        disc = self.stepper.disc
        try:
            new = _remeshed(disc, self.y, self.at(self.t), **where)
        except (ArithmeticError, np.linalg.LinAlgError) as exc:
            self.finish(
                "failed",
                f"remeshing failed at t = {self.t:.6g}: {type(exc).__name__}: {exc}"
                f"{_gap_report(disc, self.y, self.at(self.t))}",
            )
            return False
        if new is None:
            return False
        if not _admissible(*new, self.at(self.t)):  # (a sheet with beta = 1e-8 left R_M = 1.09, min H = -1880)
            self.finish(
                "failed",
                f"remeshing failed at t = {self.t:.6g}: the transferred state is not admissible (a gap "
                f"H <= 0 or the meniscus at the clamp){_gap_report(disc, self.y, self.at(self.t))}",
            )
            return False
        self.stepper.stop()
        self.stepper.disc, self.y = new
        self.stats["nremesh"] += 1
        return True


def _grading(mesh):
    """The meniscus grading and neck refinements of a mesh: all of its spec but the edge's."""
    return {k: v for k, v in (mesh.spec or {}).items() if k != "edge"}


def _admissible(disc, y, at) -> bool:
    """Whether ``y`` is a state the run may continue from: every gap positive, the meniscus inside
    the clamp (the test of an accepted step, with flooding)."""
    try:
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            _, h_min, s = disc.admissibility(y, at)
    except (ArithmeticError, ValueError, np.linalg.LinAlgError):
        return False
    return bool(h_min > 0.0 and 0.0 < s < FLOOD_RADIUS**2)


class _LazyDense:
    """The step's dense output, built on first use (most steps need none)."""

    def __init__(self, bdf):
        self.bdf, self.interp = bdf, None

    def __call__(self, s):
        if self.interp is None:
            self.interp = self.bdf.dense_output()
        return self.interp(s)


def _gap_report(disc, y, at):
    """``"; min H = .., H_M = .."`` with a hint when the sharp model's gap is closing."""
    try:
        y = np.asarray(y, dtype=float)
        h_m = disc.meniscus_height(y, at)
        h_min = min(float(np.min(disc.gaps(y, at))), h_m)
    except (ValueError, FloatingPointError):
        return ""
    href, _ = disc.reference(at)
    hint = ""
    if disc.physics.sharp and h_min < 1e-3 * href:
        hint = (
            " (the sharp model's gap closes without bound -- at the meniscus seal, or in the "
            "dimple neck at late times; a film > 0 regularises it)"
        )
    return f"; min H = {h_min:.3g}, H_M = {h_m:.3g}{hint}"


def _event(problem, disc, dense, t_old, y_old, t, y, s_new):
    """``(t_event, status, message)`` if the step ``[t_old, t]`` (meniscus area ``s_new`` at its
    end) crossed a stopping event."""
    flood_s = FLOOD_RADIUS**2

    def area(s, v):
        return disc.meniscus_area(v, problem.at(s))

    if s_new >= flood_s:
        tf = brentq(lambda s: area(s, dense(s)) - flood_s, t_old, t) if area(t_old, y_old) < flood_s else t_old
        return tf, "flooded", f"meniscus reached the clamp (R_M = 1) at t = {tf:.6g}"
    stop = problem.stop_hinf
    if stop is not None:

        def excess(s):
            at = problem.at(s)
            return disc.hinf_of(dense(s), at) - stop

        if excess(t) >= 0.0:
            td = brentq(excess, t_old, t, xtol=1e-18) if excess(t_old) < 0 else t_old
            return td, "detached", f"H_inf reached {stop:g} at t = {td:.6g}"
    return None
