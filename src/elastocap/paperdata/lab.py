"""Data of the dimensional figures of the virtual laboratory: `fig:Experiment` (6),
`fig:TensionChange` (7) and the predicted `fig:WaitExpt` (9d).

The expensive runs (each protocol run, each adhesion test, each hold) are separate
cacheable computations (:mod:`elastocap._cache`) returning plain SI arrays.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._cache import resolve, spec

#: the presets of fig:Experiment and the paper's colours (dark blue, blue-green, yellow)
EXPERIMENTS = (("experiment-1", "#1f3b73"), ("experiment-2", "#1b9e8f"), ("experiment-3", "#e3b505"))
#: largest clamp height plotted [m] (the measurements spanned 0.4-2 mm)
GAP_MAX = 2.0e-3

#: t_wait values [s] of the model's adhesion tests (fig:WaitExpt d)
WAITS_9D = (0.1, 0.2, 0.5, 0.8, 1.0, 1.1, 1.15, 1.2, 1.5, 3.0, 10.0, 15.0, 30.0)
#: waits [s] tried at the preset's own Gamma (the hold ends at the meniscus touchdown ~0.26 s)
WAITS_9D_PRESET = (0.05, 0.1, 0.2, 0.4)
#: deformability of the stiffer variant of the load test the dynamics can follow to contact
GAMMA_9D = 150.0
#: the load of the paper's adhesion test [kg]
LOAD_MASS_9D = 2.7e-3
#: output samples of the gap-controlled holds of 9d (b)
HOLD_SAMPLES = 120

#: protocol of fig:TensionChange (seconds): hold, ramp 2.5 -> 7.1 N/m, hold
HOLD_7, RAMP_7, FINAL_T_7 = 60.0, 10.0, 7.1
#: residual films (relative to H_M) of the strong-adhesion start; the first is the main curve
FILMS_7 = (1e-2, 3e-2)


# ------------------------------------------------------------------------ fig:Experiment
def units_6(gap_max: float = GAP_MAX, n: int = 500) -> dict:
    from ..lab import preset

    return {name: spec(type(preset(name)).branch_table, preset(name), gap_max=float(gap_max), n=int(n))
            for name, _ in EXPERIMENTS}


def data_6(gap_max: float = GAP_MAX, n: int = 500) -> dict:
    """``{preset name: (system, SI branch table with gap_mm, force_mN, r_mm columns)}``."""
    from ..lab import preset

    out = {}
    for name, df in resolve(units_6(gap_max, n)).items():
        out[name] = (preset(name), df.assign(gap_mm=df.gap * 1e3, force_mN=df.force * 1e3, r_mm=df.r_m * 1e3))
    return out


# --------------------------------------------------------------------- fig:WaitExpt (d)
def load_test_system(gamma=None):
    """The load-test preset, or the same sheet at deformability ``gamma`` (tension scaled)."""
    from ..lab import preset

    base = preset("load-test")
    return base if gamma is None else base.with_(tension=base.tension * base.gamma / gamma)


def load_of_test() -> float:
    from ..lab.presets import STANDARD_GRAVITY

    return LOAD_MASS_9D * STANDARD_GRAVITY


@dataclass(frozen=True)
class TestOutcome:
    """``outcome`` and ``t_hold`` [s] of one :func:`elastocap.lab.adhesion.adhesion_test`."""

    t_wait: float
    outcome: str
    t_hold: float


def load_test(gamma, t_wait, t_max, cells=None) -> TestOutcome:
    """The 2.7 g adhesion test after a wait of ``t_wait`` seconds (:func:`load_test_system` ``gamma``)."""
    from ..lab.adhesion import adhesion_test

    kw = {} if cells is None else {"mesh": cells}
    r = adhesion_test(load_test_system(gamma), load_of_test(), t_wait, t_max, **kw)
    return TestOutcome(float(t_wait), r.outcome, float(r.t_hold))


@dataclass(frozen=True)
class Hold:
    """Force [N] against time [s] of a gap-controlled hold from the flat start, and its end."""

    t: np.ndarray
    force: np.ndarray
    status: str
    static_force: float
    static_contact: bool


def hold_force(gamma, t_end_s, cells=None) -> Hold:
    """Hold of :func:`load_test_system` ``gamma`` for ``t_end_s`` s, with its static (largest stable) force."""
    from ..dynamics import simulate
    from ..statics import equilibria

    system = load_test_system(gamma)
    ts = system.time_scale
    res = simulate(system.gamma, system.hinf, t_end_s / ts, mesh=cells,
                   times=np.geomspace(1e-3, t_end_s, HOLD_SAMPLES) / ts)
    keep = res.t > 0
    eqs = [e for e in equilibria(system.gamma, system.hinf) if e.stable]
    return Hold(res.t[keep] * ts, system.force_to_si(res.force[keep]), res.status,
                float(system.force_to_si(eqs[-1].force)), bool(eqs[-1].contact))


def units_9d(t_waits=WAITS_9D, preset_waits=WAITS_9D_PRESET, gamma: float = GAMMA_9D, t_max: float = 3600.0,
             cells: int | None = None) -> dict:
    units = {("stiff", tw): spec(load_test, float(gamma), float(tw), float(t_max), cells) for tw in t_waits}
    units.update({("preset", tw): spec(load_test, None, float(tw), float(t_max), cells) for tw in preset_waits})
    units["hold stiff"] = spec(hold_force, float(gamma), float(max(t_waits)), cells)
    units["hold preset"] = spec(hold_force, None, float(max(preset_waits) * 2), cells)
    return units


@dataclass(frozen=True)
class WaitTests:
    """Adhesion tests of `fig:WaitExpt` (d) at ``gamma`` (stiff) and at the preset's own Gamma."""

    gamma: float
    stiff: object
    base: object
    load: float
    t_max: float
    tests_stiff: tuple
    tests_preset: tuple
    hold_stiff: Hold
    hold_preset: Hold


def data_9d(t_waits=WAITS_9D, preset_waits=WAITS_9D_PRESET, gamma: float = GAMMA_9D, t_max: float = 3600.0,
            cells: int | None = None) -> WaitTests:
    """Hold time against wait for the 2.7 g load test, and the force at lift."""
    r = resolve(units_9d(t_waits, preset_waits, gamma, t_max, cells))
    return WaitTests(gamma, load_test_system(gamma), load_test_system(None), load_of_test(), t_max,
                     tuple(r[("stiff", tw)] for tw in t_waits), tuple(r[("preset", tw)] for tw in preset_waits),
                     r["hold stiff"], r["hold preset"])


# --------------------------------------------------------------------- fig:TensionChange
@dataclass(frozen=True)
class ProtocolRun:
    """Force [N] against time [s] of the tension-change protocol from a residual ``film``."""

    film: float
    film_um: float
    time_s: np.ndarray
    force_N: np.ndarray
    status: str


def tension_change_run(film, cells=None, samples=60) -> ProtocolRun:
    """`fig:TensionChange`: hold 60 s, ramp the tension 2.5 -> 7.1 N/m over 10 s, hold 60 s."""
    from ..lab import Protocol, preset
    from ..lab.adhesion import contact_start

    s = preset("tension-change")
    steps = [f"hold for {HOLD_7:g} s", f"ramp tension to {FINAL_T_7:g} N/m over {RAMP_7:g} s",
             f"hold for {HOLD_7:g} s"]
    kw = {} if cells is None else {"mesh": cells}
    start = contact_start(s, film)
    res = Protocol(steps, s).run(initial=start, samples=samples, **kw)
    return ProtocolRun(float(film), float(film * start.h_m * s.vertical_scale * 1e6), res.time_s, res.force_N,
                       res.status)


def quasi_static_tension_force(tensions) -> np.ndarray:
    """Force (N) along the equilibria as T rises: the contacting branch while it exists
    (hysteresis), then the stable non-contacting one (preset ``tension-change``)."""
    from ..lab import preset
    from ..statics import equilibria

    system = preset("tension-change")
    out, on_contact = [], True
    for T in tensions:
        g = float(system.gamma_from_tension(T))
        eqs = [e for e in equilibria(g, system.hinf) if e.stable]
        pick = [e for e in eqs if e.contact] if on_contact else []
        if not pick:
            on_contact = False
            pick = [e for e in eqs if not e.contact] or eqs
        out.append(float(system.force_to_si(pick[-1].force)) if pick else np.nan)
    return np.array(out)


def _ramp_tensions(n_static):
    from ..lab import preset

    s = preset("tension-change")
    t_ramp = np.linspace(0.0, RAMP_7, n_static)
    return t_ramp, s.tension + (FINAL_T_7 - s.tension) * t_ramp / RAMP_7


def units_7(films=FILMS_7, cells: int | None = None, samples: int = 60, n_static: int = 120) -> dict:
    units = {film: spec(tension_change_run, float(film), cells, int(samples)) for film in films}
    units["static"] = spec(quasi_static_tension_force, _ramp_tensions(n_static)[1])
    return units


@dataclass(frozen=True)
class TensionChange:
    """The protocol runs (one per film) and the quasi-static path ``(t [s], f [N])`` of `fig:TensionChange`."""

    system: object
    runs: tuple
    static_t: np.ndarray
    static_force: np.ndarray


def data_7(films=FILMS_7, cells: int | None = None, samples: int = 60, n_static: int = 120) -> TensionChange:
    """Force against time while T rises 2.5 -> 7.1 N/m in 10 s, with the quasi-static path."""
    from ..lab import preset

    r = resolve(units_7(films, cells, samples, n_static))
    t_ramp, _ = _ramp_tensions(n_static)
    f_qs = r["static"]
    tq = np.concatenate([[0.0], HOLD_7 + t_ramp, [2 * HOLD_7 + RAMP_7]])
    fq = np.concatenate([[f_qs[0]], f_qs, [f_qs[-1]]])
    return TensionChange(preset("tension-change"), tuple(r[f] for f in films), tq, fq)
