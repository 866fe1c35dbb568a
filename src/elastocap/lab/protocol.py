"""Experiment protocols: a system and its steps, run through the dynamics step by step.

A :class:`Protocol` joins a :class:`~elastocap.lab.system.PhysicalSystem` and a
list of steps (strings, see :mod:`elastocap.lab.steps`, or :class:`Step`).  It

* compiles the gap and tension steps into piecewise-linear controls
  ``hinf(t)`` (``H_inf = L^2 h_inf / V``) and ``gamma(t)`` (``eq:DimlessVars``
  with ``T(t)``) of the dimensionless time ``t = time / t*`` (section
  'Dynamics'), which declare their ``breakpoints`` for the integrator
  (:meth:`Protocol.compile`, :mod:`elastocap.lab.compilation`);
* runs them through :func:`elastocap.dynamics.simulate` step by step,
  continuing each run from the previous one's last state (:mod:`elastocap.lab.handoff`),
  and records which step produced every output time (:meth:`Protocol.run`, a
  :class:`~elastocap.lab.result.ProtocolResult`).

The stop conditions ``until detached`` and ``until the force rises sharply`` are described in
:mod:`elastocap.lab.conditions`; open-ended steps without ``or TIME`` are capped at
``DEFAULT_MAX_DURATION`` and gap changes run at the stage speed (:mod:`elastocap.lab.compilation`).

Thin film, adhesion and sheet
    The runs carry the system's :attr:`~elastocap.lab.PhysicalSystem.physics`, passed to
    ``simulate(physics=...)``: its thin film (``film_thickness`` in units of ``V/L^2``, by default
    :data:`elastocap.contact.DEFAULT_FILM`), its adhesion ``W`` (``adhesion_energy``) and, with
    ``sheet_model="bending"``, the sheet's bending stiffness ``beta = B/(T L^2)`` (the sixth-order
    dynamics of :mod:`elastocap.dynamics.bending`; the paper's PVS sheet has ``beta ~ 5e-5``, and the
    hand-off between steps carries a bending Result over by the dynamics' conservative transfer,
    :mod:`elastocap.lab.handoff`).  With the film the meniscus seal and the touchdown of the
    sheet at the paper's deformabilities (Gamma ~ 650-1650) are events of the run, not failures
    (``docs/film.md``).

Load steps ("lift a 2.7 g load until detached or 1 hour") run under force
control (``simulate(controls={"load": L})``, :mod:`elastocap.dynamics.force_control`):
the load (a mass times ``STANDARD_GRAVITY``, or a force) is made dimensionless with
the system's force scale, the clamp height becomes an output and the step ends
with status ``"detached"`` when it reaches the detach gap.  In :meth:`Protocol.compile`
the gap of a load step is nominal (held at its start value).  :func:`.adhesion.adhesion_test`
is the test of ``sec:AdhesionTest`` (hold for ``t_wait``, lift the load, return
``t_hold``, ``fig:WaitExpt``).
"""

from __future__ import annotations

import math

import numpy as np

from .compilation import (  # noqa: F401
    DEFAULT_MAX_DURATION,
    MAX_STAIRS,
    SET_TIME,
    STAGE_SPEED,
    CompiledProtocol,
    PiecewiseLinear,
    StepError,
    controls,
    most_stairs,
    program,
    simplify,
    split_move,
)
from .conditions import (  # noqa: F401
    DETACH_ASPECT,
    DETACHED_FRACTION,
    SAMPLES_PER_STAIR,
    SHARP_RISE,
    above_capacity,
    detachment,
    sharp_rise,
    stair_times,
    static_flooding,
)
from .handoff import MOVE_CHUNKS, fresh_mesh_start, next_segment  # noqa: F401
from .result import ProtocolResult
from .steps import Step, parse_step
from .system import PhysicalSystem

__all__ = [
    "Protocol",
    "CompiledProtocol",
    "PiecewiseLinear",
    "ProtocolResult",
    "sharp_rise",
    "fresh_mesh_start",
    "DETACH_ASPECT",
    "SHARP_RISE",
    "DEFAULT_MAX_DURATION",
    "MAX_STAIRS",
    "MAX_SAMPLES",
]

#: most output samples per step :meth:`Protocol.run` accepts
MAX_SAMPLES = 100_000
#: output samples per step (per stair for stepwise moves), linearly spaced
SAMPLES_PER_STEP = 40
#: load steps sample log-spaced from this fraction of their duration (detachment can be fast)
LOAD_FIRST_SAMPLE = 1e-7


def _check_dynamics_contact(system: PhysicalSystem) -> None:
    """Refuse a film, adhesion or sheet the dynamics cannot run (:meth:`elastocap.physics.Physics.
    check_dynamics`, :func:`elastocap.dynamics.simulate.run_physics`), in the system's units,
    before anything runs."""
    from ..contact import ADHESION_MAX, ATTRACTION_MAX, FILM_RANGE

    physics = system.physics
    try:
        physics.check_dynamics()
    except ValueError:
        lo, hi = (system.vertical_scale * x for x in FILM_RANGE)
        eps = system.film
        if eps != 0.0 and not FILM_RANGE[0] <= eps <= FILM_RANGE[1]:
            raise ValueError(
                f"`system.film_thickness` = {system.film_thickness_used:.4g} m is eps = {eps:.4g} "
                f"in units of V/L^2; the dynamics take 0 (sharp contact) or eps from "
                f"{FILM_RANGE[0]:g} to {FILM_RANGE[1]:g}, i.e. {lo:.3g} m to {hi:.3g} m "
                "for this system."
            ) from None
        w_max = min(ADHESION_MAX, ATTRACTION_MAX / eps**2) * system.wetting_tension
        raise ValueError(
            f"`system.adhesion_energy` = {system.adhesion_energy:.4g} J/m^2 is too strong for "
            f"the film eps = {eps:.4g}: the dynamics take W <= {ADHESION_MAX:g} and W eps^2 <= "
            f"{ATTRACTION_MAX:g}, i.e. adhesion_energy <= {w_max:.3g} J/m^2 with this film."
        ) from None
    dynamics_refusal(physics, "`system.sheet_model` = 'bending'")


def dynamics_refusal(physics, what: str) -> None:
    """Raise ``ValueError`` starting with ``what`` if the dynamics refuse ``physics``'s sheet
    (:func:`elastocap.dynamics.simulate.run_physics` says why; a bending sheet within
    :data:`elastocap.physics.BENDING_RANGE` runs)."""
    if physics.membrane:
        return
    from ..dynamics.simulate import run_physics

    try:
        run_physics(physics=physics)
    except ValueError as exc:
        raise ValueError(f"{what}: {str(exc)[0].lower()}{str(exc)[1:]}") from None


def run_physics_of(system: PhysicalSystem, kwargs: dict):
    """The :class:`~elastocap.physics.Physics` of a run of ``system``: :attr:`PhysicalSystem.physics`,
    or ``kwargs["physics"]``, changed by the shorthands ``film=``, ``adhesion=``, ``bending=`` of
    ``kwargs`` (which are removed from it)."""
    from ..physics import physics_from

    shorthands = {k: kwargs.pop(k) for k in ("film", "adhesion", "bending") if k in kwargs}
    return physics_from(kwargs.pop("physics", None) or system.physics, **shorthands)


class Protocol:
    """A list of experiment steps applied to a :class:`PhysicalSystem`.

    Parameters
    ----------
    steps : sequence of str or Step
        Parsed once with :func:`~elastocap.lab.steps.parse_step`.
    system : PhysicalSystem
        Needs ``gap`` (the starting clamp height) and ``viscosity`` (for ``t*``).

    Examples
    --------
    >>> from elastocap.lab import Protocol, preset
    >>> p = Protocol(["hold for 60 s", "ramp tension to 7.1 N/m over 10 s",
    ...               "hold for 60 s"], preset("tension-change"))
    >>> c = p.compile()
    >>> round(c.t_end * p.system.time_scale, 6)
    130.0
    """

    def __init__(self, steps, system: PhysicalSystem):
        if isinstance(steps, (str, Step)):
            steps = [steps]
        self.steps = tuple(parse_step(s) for s in steps)
        if not self.steps:
            raise ValueError("`steps` must contain at least one step.")
        for i, step in enumerate(self.steps):  # refused before anything runs (each stair is a run of its own)
            n = most_stairs(step)
            if n > MAX_STAIRS:
                raise ValueError(
                    f"steps[{i}] {step.text!r}: up to {n:.4g} stairs, at most {MAX_STAIRS} are "
                    "allowed (use a longer period, a larger step or fewer times)."
                )
        if not isinstance(system, PhysicalSystem):
            raise ValueError(f"`system` must be a PhysicalSystem, got {type(system).__name__}.")
        if system.gap is None:
            raise ValueError("`system.gap` (the starting clamp height) must be set for a protocol.")
        if system.viscosity is None:
            raise ValueError("`system.viscosity` must be set: it fixes the time scale t*.")
        if system.film == 0.0 and system.adhesion > 0.0:
            raise ValueError(
                "`system.film_thickness` = 0 (the sharp model) cannot carry "
                "`adhesion_energy` > 0 in the dynamics: give a film thickness > 0."
            )
        _check_dynamics_contact(system)
        system.model_gamma(what="`system.tension`")
        for i, step in enumerate(self.steps):
            if step.kind == "tension":
                system.model_gamma(step.si("tension"), what=f"steps[{i}] {step.text!r}: the tension")
        self.system = system
        self._check_programmes()

    def _check_programmes(self) -> None:
        """Compile the steps whose starting gap is certain (up to the first step whose length
        or end gap only the run decides), so that their mistakes are refused before any run."""
        gap, tension = self.system.gap, self.system.tension
        limit = max(DETACH_ASPECT * self.system.radius, gap)  # run() checks the gap limit it is given
        for i, step in enumerate(self.steps):
            try:
                prog = program(step, gap, tension, self.system, detach_gap=limit)
            except StepError as exc:
                raise exc.at(i) from None
            if step.until == "sharp_rise" or step.kind == "load":
                return
            gap, tension = prog.gap_end, prog.tension_end

    def __repr__(self) -> str:
        return f"Protocol({[s.text for s in self.steps]!r})"

    def _detach_gap(self, detach_gap):
        """The gap limit [m]: ``detach_gap``, by default ``DETACH_ASPECT * L``, above the start."""
        from .steps import STEP_RANGES
        from .units import check_range, to_si

        if detach_gap is None:
            gap = DETACH_ASPECT * self.system.radius
        else:
            gap = to_si("detach_gap", detach_gap, "length", positive=True)
            if not isinstance(gap, float):  # an array reached float() in run() as a TypeError
                raise ValueError(f"`detach_gap` must be a single length, got {detach_gap!r}.")
            lo, hi, why = STEP_RANGES["gap"]
            check_range("detach_gap", gap, lo, hi, "length", detach_gap, why)
        if not gap > self.system.gap:
            given = "" if detach_gap is None else f" = {detach_gap!r}"
            raise ValueError(
                f"`detach_gap`{given} (the gap limit, {gap * 1e3:.4g} mm; default {DETACH_ASPECT:g} L, "
                f"where the thin-gap model ends) must be above the starting gap "
                f"{self.system.gap * 1e3:.4g} mm."
            )
        return gap

    def compile(self, *, stairs: dict | None = None, detach_gap=None) -> CompiledProtocol:
        """Piecewise controls of the whole protocol with nominal step lengths.

        Open-ended steps take their limits (module docstring); ``stairs`` maps a
        step index to the number of stairs to use for it.
        """
        dg = self._detach_gap(detach_gap)
        gap, tension, start = self.system.gap, self.system.tension, 0.0
        programs, starts = [], []
        for i, step in enumerate(self.steps):
            try:
                prog = program(step, gap, tension, self.system, detach_gap=dg, stairs=(stairs or {}).get(i))
            except StepError as exc:
                raise exc.at(i) from None
            programs.append(prog)
            starts.append(start)
            start += prog.duration
            gap, tension = prog.gap_end, prog.tension_end
        hinf, gamma = controls(programs, starts, self.system)
        b = np.array([*starts, start]) / self.system.time_scale
        return CompiledProtocol(hinf, gamma, b, self.steps)

    def run(
        self, *, initial="flat", detach_gap=None, samples: int = SAMPLES_PER_STEP, **simulate_kwargs
    ) -> ProtocolResult:
        """Run the protocol with :func:`elastocap.dynamics.simulate`, step by step.

        Parameters
        ----------
        initial : "flat", "contact", "noncontact", Equilibrium or Result
            Starting state; "contact"/"noncontact" pick the stable equilibrium
            of that kind at the starting gap and tension.
        detach_gap : quantity, optional
            The gap limit (default ``DETACH_ASPECT * L``): a run under gap control stops there
            with status ``gap_limit``, one under a load with ``detached``
            (:mod:`elastocap.lab.conditions`).
        samples : int
            Output samples per step (``SAMPLES_PER_STAIR`` per stair).
        **simulate_kwargs
            Passed on (``mesh``, ``rtol``, ``atol``, ``progress``); ``physics`` defaults to the
            system's :attr:`~PhysicalSystem.physics` (its film ``film_thickness`` in units of
            ``V/L^2``, adhesion and sheet), and the shorthands ``film``, ``adhesion``, ``bending``
            change it.
        """
        if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or not 1 <= samples <= MAX_SAMPLES:
            raise ValueError(f"`samples` must be an integer from 1 to {MAX_SAMPLES}, got {samples!r}.")
        return _Run(self, initial, self._detach_gap(detach_gap), samples, simulate_kwargs).run()

    def _initial(self, initial):
        if isinstance(initial, str) and initial == "flat" and not math.pi * self.system.hinf > 1.0:
            s = self.system
            raise ValueError(
                f"`initial` = 'flat' (H = H_inf everywhere, R_M = 1/sqrt(pi H_inf)) needs pi H_inf > 1, "
                f"i.e. a starting gap above V/(pi L^2) = {s.volume / (math.pi * s.radius**2) * 1e3:.4g} mm, "
                f"got {s.gap * 1e3:.4g} mm: the flat drop would flood the clamp."
            )
        if isinstance(initial, str) and initial in ("contact", "noncontact"):
            from elastocap.statics import equilibria

            want = initial == "contact"
            eqs = [
                e
                for e in equilibria(self.system.gamma, self.system.hinf, physics=self.system.physics)
                if e.stable and bool(e.contact) == want
            ]
            if not eqs:
                raise ValueError(
                    f"`initial`: no stable {initial} equilibrium at the starting "
                    f"gap and tension (Gamma = {self.system.gamma:.4g}, "
                    f"H_inf = {self.system.hinf:.4g})."
                )
            return eqs[0]
        return initial


class _Run:
    """One run of a :class:`Protocol`: the state handed from segment to segment, and the record.

    Besides the segments it keeps the peak force of the record so far and, once a status other
    than the last segment's is decided (``detached`` by the force, :mod:`.conditions`), that
    status in ``stop``.
    """

    def __init__(self, protocol: Protocol, initial, detach_gap: float, samples: int, simulate_kwargs: dict):
        s = protocol.system
        self.protocol, self.system, self.samples = protocol, s, samples
        self.detach_gap = detach_gap
        self.stop_hinf = float(s.gap_to_hinf(detach_gap))
        self.state = protocol._initial(initial)
        kwargs = dict(simulate_kwargs)
        self.physics = run_physics_of(s, kwargs)  # the system's film, adhesion, sheet (module docstring)
        kwargs["physics"] = self.physics
        self.simulate_kwargs = kwargs
        self.gap, self.tension = s.gap, s.tension
        self.segments, self.steps_of, self.ends, self.events = [], [], [], []
        self.peak, self.stop, self.detachment = -np.inf, None, None

    def advance(self, prog, idx: int, n: int, stair: bool = False):
        """Run programme ``prog`` of step ``idx`` from the current state with ``n`` outputs."""
        s = self.system
        state = self.state
        # continue from the previous run's last time exactly (simulate counts from it)
        t0 = float(state.t[-1]) if hasattr(state, "t") else 0.0
        dur = prog.duration / s.time_scale
        if prog.load is not None:  # sampled log-spaced: detachment under a load can be fast
            times = t0 + dur * np.geomspace(LOAD_FIRST_SAMPLE, 1.0, n)
        elif stair:  # sampled where the gap stops and log-spaced after (sharp_rise)
            times = t0 + stair_times(prog.duration, prog.pieces[0][1], n) / s.time_scale
        else:
            times = t0 + dur * np.linspace(0.0, 1.0, n + 1)[1:]
        times[-1] = t0 + dur
        if not np.all(np.diff(np.concatenate([[t0], times])) > 0.0):
            raise StepError(
                self.protocol.steps[idx],
                f"its {prog.duration:.4g} s cannot be resolved after "
                f"{t0 * s.time_scale:.6g} s of protocol (floating point)",
            )

        def controls_from(origin):
            return simplify(*controls([prog], [origin * s.time_scale], s, f"[{idx}]"), s)

        load = None if prog.load is None else float(s.force_from_si(prog.load))
        res, note = next_segment(
            state,
            controls_from,
            dur,
            times,
            fresh=prog.chunked,
            stop_hinf=self.stop_hinf,
            load=load,
            **self.simulate_kwargs,
        )
        if note:
            self.events.append(f"step {idx}: {note} at t = {t0 * s.time_scale:.6g} s (no contact)")
        self.segments.append(res)
        self.steps_of.append(idx)
        self.ends.append(len(res.t))
        self.state = res
        if prog.load is None and self.protocol.steps[idx].until == "detached":
            self.stop = self._detached(res, idx)
        self.peak = max(self.peak, float(np.max(res.force[: self.ends[-1]], initial=-np.inf)))
        return res

    def _detached(self, res, idx: int):
        """``("detached", message)`` if the force of ``res`` fell below ``DETACHED_FRACTION`` of
        the peak (the record then ends at the first sample below), else None."""
        j = detachment(res.force, self.peak)
        if j is None:
            return None
        self.ends[-1] = j + 1
        s, force = self.system, np.asarray(res.force, float)
        peak = max(self.peak, float(force[: j + 1].max()))
        threshold = DETACHED_FRACTION * peak
        t, h = float(res.t[j]), float(res.hinf[j])
        if j > 0 and force[j - 1] >= threshold:  # interpolate the crossing between the two samples
            w = (force[j - 1] - threshold) / (force[j - 1] - force[j])
            t, h = res.t[j - 1] + w * (res.t[j] - res.t[j - 1]), res.hinf[j - 1] + w * (res.hinf[j] - res.hinf[j - 1])
        self.detachment = {
            "time_s": float(s.time_to_si(t)),
            "gap_m": float(s.hinf_to_gap(h)),
            "force_N": float(s.force_to_si(threshold)),
            "peak_force_N": float(s.force_to_si(peak)),
        }
        message = (
            f"the force fell below {100 * DETACHED_FRACTION:g} % of its peak {s.force_to_si(peak) * 1e3:.4g} mN "
            f"at t = {s.time_to_si(t):.6g} s, gap {s.hinf_to_gap(h) * 1e3:.4g} mm: the bridge let go"
        )
        self.events.append(
            f"step {idx}: detached at t = {s.time_to_si(t):.6g} s (gap {s.hinf_to_gap(h) * 1e3:.4g} mm,"
            f" force {s.force_to_si(force[j]) * 1e3:.4g} mN)"
        )
        return "detached", message

    def _gap_limit(self, res):
        """``("gap_limit", message)`` for a gap-controlled segment stopped at the gap limit."""
        s = self.system
        f = float(res.force[-1])
        share = (
            f"{100 * f / self.peak:.3g} % of its peak {s.force_to_si(self.peak) * 1e3:.4g} mN"
            if self.peak > 0
            else "no adhesive force before"
        )
        return "gap_limit", (
            f"the clamp reached the gap limit {self.detach_gap * 1e3:.4g} mm "
            f"({self.detach_gap / s.radius:.3g} L, where the thin-gap model ends; [run] detach_gap) "
            f"at t = {s.time_to_si(res.t[-1]):.6g} s with the force still {s.force_to_si(f) * 1e3:.4g} "
            f"mN, {share}: the bridge still holds (detached means a force below "
            f"{100 * DETACHED_FRACTION:g} % of the peak)"
        )

    def stairs_until_rise(self, i: int, step: Step):
        """Stepwise lowering stair by stair until :func:`sharp_rise` (or the step's limit)."""
        s, dg = self.system, self.detach_gap
        cap = program(step, self.gap, self.tension, s, detach_gap=dg)
        one = program(step, self.gap, self.tension, s, detach_gap=dg, stairs=1)
        rose = False
        for k in range(cap.stairs):
            res = self.advance(one, i, SAMPLES_PER_STAIR, stair=True)
            self.gap = one.gap_end
            if res.status != "completed":
                f0, f1 = s.force_to_si(res.force[0]), s.force_to_si(res.force[-1])
                if f1 > (1.0 + SHARP_RISE) * f0:
                    self.events.append(
                        f"step {i}: force rose from {f0 * 1e3:.4g} to {f1 * 1e3:.4g} mN "
                        f"during stair {k + 1} (gap {self.gap * 1e3:.6g} mm) before the run "
                        f"stopped ({res.status})"
                    )
                break
            stopped = res.t[0] + one.pieces[0][1] / s.time_scale  # the gap stops here
            if sharp_rise(res.t, res.force, stopped * (1 - 1e-12), res.t[-1]):
                rose = True
                self.events.append(
                    f"step {i}: force rose sharply after stair {k + 1} "
                    f"at t = {s.time_to_si(res.t[-1]):.6g} s, gap {self.gap * 1e3:.6g} mm"
                )
                break
            one = program(step, self.gap, self.tension, s, detach_gap=dg, stairs=1)
        if not rose and res.status == "completed":
            self.events.append(f"step {i}: no sharp force rise within {cap.stairs} stairs")
        return res

    def whole_step(self, i: int, step: Step):
        """Any other step: one run (a move in ``MOVE_CHUNKS`` pieces); None if it takes no time."""
        s = self.system
        prog = program(step, self.gap, self.tension, s, detach_gap=self.detach_gap)
        self.gap, self.tension = prog.gap_end, prog.tension_end
        if prog.duration <= 0:
            return None
        if step.kind == "move":  # in pieces, each may start on a fresh mesh
            for piece in split_move(prog, MOVE_CHUNKS):
                res = self.advance(piece, i, max(1, -(-self.samples // MOVE_CHUNKS)))
                if res.status != "completed" or self.stop:
                    break
        else:
            res = self.advance(prog, i, self.samples)
        if prog.load is not None:
            self.gap = float(s.hinf_to_gap(res.hinf[-1]))
        return res

    def status_of(self, res) -> tuple[str, str]:
        """The run's status after a step whose last segment is ``res`` (module docstring of
        :mod:`.conditions`): a decided ``stop``, or the segment's own status, its gap-controlled
        "detached" (``stop_hinf``) being the gap limit."""
        if self.stop:
            return self.stop
        if res.status == "detached" and res.params.get("control") != "load":
            return self._gap_limit(res)
        if res.status == "detached":
            s = self.system
            return "detached", (
                f"the load pulled the plate away: the gap passed the gap limit "
                f"{self.detach_gap * 1e3:.4g} mm at t = {s.time_to_si(res.t[-1]):.6g} s"
            )
        return res.status, res.message

    def run(self) -> ProtocolResult:
        status, message = "completed", ""
        steps = self.protocol.steps
        for i, step in enumerate(steps):
            try:
                res = self.stairs_until_rise(i, step) if step.until == "sharp_rise" else self.whole_step(i, step)
            except StepError as exc:  # found only now: the gap at this step was decided by the run
                raise exc.at(i) from None
            if res is None:
                continue
            status, message = self.status_of(res)
            if status != "completed":
                if status == "detached" and not self.stop:  # under a load: the plate fell away
                    self.events.append(
                        f"step {i}: detached at t = {self.system.time_to_si(res.t[-1]):.6g} s "
                        "(the load pulled the plate away)"
                    )
                break
            flood = self._no_static_state(i, res)
            if flood and i == len(steps) - 1:
                status, message = "flooded", flood
        return self.collect(status, message)

    def _no_static_state(self, i: int, res) -> str | None:
        """A sentence (and an event) if step ``i`` ended where the statics have no equilibrium."""
        s = self.system
        k = self.ends[-1] - 1
        gamma, hinf = float(res.gamma[k]), float(res.hinf[k])
        h_flood = static_flooding(gamma, hinf, self.physics)
        if h_flood is None:
            return None
        text = (
            f"the run ended at a gap of {s.hinf_to_gap(hinf) * 1e3:.4g} mm, below the flooding gap "
            f"{s.hinf_to_gap(h_flood) * 1e3:.4g} mm of the statics at T = {s.tension_from_gamma(gamma):.4g} N/m: "
            f"no equilibrium holds the drop inside the clamp, and its meniscus (r_M = {res.r_m[k]:.3g} L "
            f"at t = {s.time_to_si(res.t[k]):.6g} s) is spreading towards it"
        )
        self.events.append(
            f"step {i}: ended below the flooding gap ({s.hinf_to_gap(hinf) * 1e3:.4g} mm < "
            f"{s.hinf_to_gap(h_flood) * 1e3:.4g} mm): no static state, the drop floods"
        )
        return text

    def collect(self, status: str, message: str) -> ProtocolResult:
        """One record from the segments (each sample once, in time order, up to a detachment)."""
        names = ("t", "force", "r_m", "h_m", "hinf", "gamma")
        cols = {k: [] for k in names}
        idx = []
        last = -np.inf
        for res, i, end in zip(self.segments, self.steps_of, self.ends):
            keep = res.t[:end] > last
            for k in names:
                cols[k].append(np.asarray(getattr(res, k))[:end][keep])
            idx.append(np.full(int(keep.sum()), i))
            if keep.any():
                last = res.t[:end][keep][-1]
        arr = {k: np.concatenate(v) if v else np.empty(0) for k, v in cols.items()}
        out = ProtocolResult(
            self.protocol,
            step=np.concatenate(idx) if idx else np.empty(0, int),
            status=status,
            message=message,
            segments=self.segments,
            events=self.events,
            detachment=self.detachment if status == "detached" else None,
            **arr,
        )
        out.notes.extend(self._capacity_notes(out))
        return out

    def _capacity_notes(self, out: ProtocolResult) -> list[str]:
        """Explain a force above the static capacity at its tension (a transient)."""
        if not out.t.size:
            return []
        s = self.system
        k = int(np.argmax(out.force))
        cap = above_capacity(float(out.force[k]), float(out.gamma[k]), self.physics)
        if cap is None:
            return []
        moving = any(
            abs(out.hinf[j] - out.hinf[k]) > 1e-9 * out.hinf[k]
            for j in (k - 1, k + 1)
            if 0 <= j < out.t.size and out.step[j] == out.step[k]
        )
        if static_flooding(float(out.gamma[k]), float(out.hinf[k]), self.physics) is not None:
            why = (
                "there is no equilibrium at this gap: the force is that of a drop spreading towards the "
                "clamp (flooding), not of a state"
            )
        elif moving:
            why = "viscous (Stefan) adhesion while the clamp moves, which a static state does not have"
        else:
            why = "the membrane is still relaxing towards an equilibrium"
        where = "as the drop floods" if not cap.attained else f"at {cap.where}"
        return [
            f"the largest force, {s.force_to_si(out.force[k]) * 1e3:.4g} mN at t = {s.time_to_si(out.t[k]):.6g} s "
            f"(step {int(out.step[k])}, gap {s.hinf_to_gap(out.hinf[k]) * 1e3:.4g} mm), exceeds the static capacity "
            f"{s.force_to_si(cap.force) * 1e3:.4g} mN at T = {s.tension_from_gamma(out.gamma[k]):.4g} N/m (the "
            f"largest force of any stable equilibrium, approached at gap {s.hinf_to_gap(cap.hinf) * 1e3:.4g} mm "
            f"{where}): a transient, {why}"
        ]
