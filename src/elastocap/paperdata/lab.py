"""Data of the dimensional figures of the virtual laboratory: `fig:Experiment` (6),
`fig:TensionChange` (7), the predicted `fig:WaitExpt` (9d), and the loading protocol of
`sec:expts` run at the parameters of `fig:Experiment` (6d, beyond the paper).

The expensive runs (each protocol run, each adhesion test, each hold) are separate
cacheable computations (:mod:`elastocap._cache`) returning plain SI arrays.

The experiment figures (6d, 7, 9d) carry two models of the PVS sheet side by side: the paper's
membrane (``sheet_model="membrane"``, beta = 0, the runs the paper's theory describes) and the
sheet with its own bending stiffness (``sheet_model="bending"``: E = 200 kPa, tau = 100 um,
nu = 0.5 give beta = B/(T L^2) = 4.9e-5 in the load test, 2.0e-5 in experiment 1), a field of
the system (:attr:`elastocap.lab.PhysicalSystem.sheet_model`) passed to these functions as
``sheet_model``.  A membrane run's spec does not name the model, so it is the one the figures
drew before the sheet was added.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._cache import resolve, spec
from .adhesion_map import MAP_ADHESIONS, MAP_CELLS, MAP_FILMS_NM, MAP_VISCOSITIES, MAP_WAITS

#: the presets of fig:Experiment and the paper's colours (dark blue, blue-green, yellow)
EXPERIMENTS = (("experiment-1", "#1f3b73"), ("experiment-2", "#1b9e8f"), ("experiment-3", "#e3b505"))
#: largest clamp height plotted [m] (the measurements spanned 0.4-2 mm)
GAP_MAX = 2.0e-3

#: t_wait values [s] of the model's adhesion tests (fig:WaitExpt d), from the flat start at 0.3 mm
WAITS_9D = (1.0, 4.0, 10.0, 15.0, 100.0, 1000.0)
#: t_wait values [s] after the approach (the clamp lowered from APPROACH_GAP_9D at 5 um/s)
APPROACH_WAITS_9D = (1.0, 4.0, 15.0, 100.0, 1000.0)
#: starting gap [m] of the approach: on the non-contacting branch, just above its lower fold
#: (0.845 mm at the load test's Gamma = 1652)
APPROACH_GAP_9D = 0.9e-3
#: the load of the paper's adhesion test [kg]
LOAD_MASS_9D = 2.7e-3
#: output samples of the gap-controlled holds of 9d (b)
HOLD_SAMPLES = 120
#: the longest load step [s] of the tests (longer counts as held)
T_MAX_9D = 3600.0
#: protocol of fig:TensionChange (seconds): hold, ramp 2.5 -> 7.1 N/m, hold
HOLD_7, RAMP_7, FINAL_T_7 = 60.0, 10.0, 7.1
#: residual films (relative to H_M) of the strong-adhesion start; the first is the main curve
FILMS_7 = (1e-2, 3e-2)
#: the sheet models of the experiment figures (module docstring)
SHEET_MODELS = ("membrane", "bending")


def _model_kwargs(sheet_model: str) -> dict:
    """The keyword naming ``sheet_model`` in a run's spec: none for the membrane (module docstring)."""
    from ..lab.parameters import check_option

    model = check_option("sheet_model", sheet_model)
    return {} if model == "membrane" else {"sheet_model": model}


# ------------------------------------------------------------------------ fig:Experiment
def units_6(gap_max: float = GAP_MAX, n: int = 500) -> dict:
    from ..lab import preset

    return {
        name: spec(type(preset(name)).branch_table, preset(name), gap_max=float(gap_max), n=int(n))
        for name, _ in EXPERIMENTS
    }


def data_6(gap_max: float = GAP_MAX, n: int = 500) -> dict:
    """``{preset name: (system, SI branch table with gap_mm, force_mN, r_mm columns)}``."""
    from ..lab import preset

    out = {}
    for name, df in resolve(units_6(gap_max, n)).items():
        out[name] = (preset(name), df.assign(gap_mm=df.gap * 1e3, force_mN=df.force * 1e3, r_mm=df.r_m * 1e3))
    return out


# --------------------------------------------------------------------- fig:WaitExpt (d)
def load_test_system(sheet_model: str = "membrane"):
    """The load-test preset (Gamma = 1652, film eps = 1e-3 = 44 nm by default) with ``sheet_model``."""
    from ..lab import preset

    base = preset("load-test")
    return base if sheet_model == base.sheet_model else base.with_(sheet_model=sheet_model)


def load_of_test() -> float:
    from ..lab.presets import STANDARD_GRAVITY

    return LOAD_MASS_9D * STANDARD_GRAVITY


def _start_kwargs(start: str) -> dict:
    if start == "flat":
        return {"initial": "flat"}
    if start == "approach":
        return {"initial": "noncontact", "approach_from": APPROACH_GAP_9D}
    raise ValueError(f"`start` must be 'flat' or 'approach', got {start!r}.")


@dataclass(frozen=True)
class TestOutcome:
    """``outcome``, ``t_hold`` [s] and the force at lift [N] of one
    :func:`elastocap.lab.adhesion.adhesion_test`."""

    t_wait: float
    outcome: str
    t_hold: float
    force_at_lift: float = float("nan")
    h_m_at_lift: float = float("nan")
    r_m_at_lift: float = float("nan")


def load_test(start, t_wait, t_max, cells=None, sheet_model: str = "membrane") -> TestOutcome:
    """The 2.7 g adhesion test at the preset's own Gamma after a wait of ``t_wait`` seconds,
    from the flat start at 0.3 mm (``start="flat"``) or after lowering the clamp from
    :data:`APPROACH_GAP_9D` at 5 um/s (``"approach"``); the dynamics carry the default film and
    the sheet of ``sheet_model`` (module docstring)."""
    from ..lab.adhesion import adhesion_test
    from ..lab.adhesion_map import lift_meniscus

    kw = {} if cells is None else {"mesh": cells}
    r = adhesion_test(load_test_system(sheet_model), load_of_test(), t_wait, t_max, **_start_kwargs(start), **kw)
    h_m, r_m = lift_meniscus(r)
    return TestOutcome(float(t_wait), r.outcome, float(r.t_hold), float(r.force_at_lift), h_m, r_m)


@dataclass(frozen=True)
class Hold:
    """Force [N] against the time since the clamp reached 0.3 mm [s], and the static force."""

    t: np.ndarray
    force: np.ndarray
    status: str
    static_force: float
    static_contact: bool
    r_m: np.ndarray = None


def hold_force(start, t_end_s, cells=None, sheet_model: str = "membrane") -> Hold:
    """The wait of the load test (no load) for ``t_end_s`` s after ``start`` (see :func:`load_test`),
    sampled log-spaced from 1 ms after the arrival, with the largest stable static force at 0.3 mm
    (of the same sheet model)."""
    from ..dynamics import simulate
    from ..lab import Protocol
    from ..lab.protocol import STAGE_SPEED
    from ..statics import equilibria

    system = load_test_system(sheet_model)
    ts = system.time_scale
    start_kw = _start_kwargs(start)
    kw = {"physics": system.physics}
    if "approach_from" in start_kw:
        begin = system.with_(gap=start_kw["approach_from"])
        run = Protocol([f"lower to {system.gap!r} m at {STAGE_SPEED!r} m/s"], begin).run(
            initial=start_kw["initial"], **({} if cells is None else {"mesh": cells})
        )
        initial, t0, hinf = run.segments[-1], float(run.segments[-1].t[-1]), None
    else:
        initial, t0, hinf = "flat", 0.0, system.hinf
        if cells is not None:
            kw["mesh"] = cells
    res = simulate(
        system.gamma,
        system.hinf if hinf is None else hinf,
        t_end_s / ts,
        initial=initial,
        times=t0 + np.geomspace(1e-3, t_end_s, HOLD_SAMPLES) / ts,
        **kw,
    )
    keep = res.t > t0
    eqs = [e for e in equilibria(system.gamma, system.hinf, physics=system.physics.statics) if e.stable]
    return Hold(
        (res.t[keep] - t0) * ts,
        system.force_to_si(res.force[keep]),
        res.status,
        float(system.force_to_si(eqs[-1].force)),
        bool(eqs[-1].contact),
        res.r_m[keep],
    )


def units_9d(
    t_waits=WAITS_9D,
    approach_waits=APPROACH_WAITS_9D,
    t_max: float = T_MAX_9D,
    cells: int | None = None,
    map_adhesions=MAP_ADHESIONS,
    map_films=MAP_FILMS_NM,
    map_waits=MAP_WAITS,
    map_viscosities=MAP_VISCOSITIES,
    map_cells: int | None = MAP_CELLS,
) -> dict:
    """The runs of 9d: the membrane's tests from both starts and its holds, the sheet's tests from the
    flat start and its hold, and the adhesion-test map (the ``map_*`` axes, :mod:`.adhesion_map`)."""
    from .adhesion_map import units_map

    map_grid = dict(
        map_adhesions=map_adhesions,
        map_films=map_films,
        map_waits=map_waits,
        map_viscosities=map_viscosities,
        map_cells=map_cells,
    )
    units = {("flat", tw): spec(load_test, "flat", float(tw), float(t_max), cells) for tw in t_waits}
    units.update(
        {("approach", tw): spec(load_test, "approach", float(tw), float(t_max), cells) for tw in approach_waits}
    )
    units["hold flat"] = spec(hold_force, "flat", float(max(t_waits)), cells)
    units["hold approach"] = spec(hold_force, "approach", float(max(approach_waits)), cells)
    sheet = _model_kwargs("bending")
    units.update({("sheet", tw): spec(load_test, "flat", float(tw), float(t_max), cells, **sheet) for tw in t_waits})
    units["hold sheet"] = spec(hold_force, "flat", float(max(t_waits)), cells, **sheet)
    units.update({("map", key): s for key, s in units_map(**map_grid).items()})
    return units


@dataclass(frozen=True)
class WaitTests:
    """Adhesion tests of `fig:WaitExpt` (d) at the preset's own Gamma, from both starts."""

    system: object
    load: float
    t_max: float
    tests_flat: tuple
    tests_approach: tuple
    hold_flat: Hold
    hold_approach: Hold
    tests_sheet: tuple = ()
    hold_sheet: Hold | None = None
    sheet: object = None
    map: object = None


def data_9d(
    t_waits=WAITS_9D,
    approach_waits=APPROACH_WAITS_9D,
    t_max: float = T_MAX_9D,
    cells: int | None = None,
    map_adhesions=MAP_ADHESIONS,
    map_films=MAP_FILMS_NM,
    map_waits=MAP_WAITS,
    map_viscosities=MAP_VISCOSITIES,
    map_cells: int | None = MAP_CELLS,
) -> WaitTests:
    """Hold time against wait for the 2.7 g load test (membrane from both starts, the sheet with its
    own beta from the flat start), the force during the wait, and the map (:mod:`.adhesion_map`)."""
    from .adhesion_map import AdhesionMap

    r = resolve(
        units_9d(t_waits, approach_waits, t_max, cells, map_adhesions, map_films, map_waits, map_viscosities, map_cells)
    )
    points = {k[1]: v for k, v in r.items() if isinstance(k, tuple) and k[0] == "map"}
    return WaitTests(
        load_test_system(),
        load_of_test(),
        t_max,
        tuple(r[("flat", tw)] for tw in t_waits),
        tuple(r[("approach", tw)] for tw in approach_waits),
        r["hold flat"],
        r["hold approach"],
        tuple(r[("sheet", tw)] for tw in t_waits),
        r["hold sheet"],
        load_test_system("bending"),
        AdhesionMap.from_points(points, map_waits),
    )


# --------------------------------------------------------------------- fig:TensionChange
@dataclass(frozen=True)
class ProtocolRun:
    """Force [N] against time [s] of the tension-change protocol from a residual ``film``."""

    film: float
    film_um: float
    time_s: np.ndarray
    force_N: np.ndarray
    status: str


def tension_change_run(film, cells=None, samples=60, sheet_model: str = "membrane") -> ProtocolRun:
    """`fig:TensionChange`: hold 60 s, ramp the tension 2.5 -> 7.1 N/m over 10 s, hold 60 s, from the
    strong adhesion of ``sheet_model`` (its contacting equilibrium with a residual ``film``)."""
    from ..lab import Protocol, preset
    from ..lab.adhesion import contact_start

    s = preset("tension-change")
    s = s if sheet_model == s.sheet_model else s.with_(sheet_model=sheet_model)
    steps = [f"hold for {HOLD_7:g} s", f"ramp tension to {FINAL_T_7:g} N/m over {RAMP_7:g} s", f"hold for {HOLD_7:g} s"]
    kw = {} if cells is None else {"mesh": cells}
    start = contact_start(s, film)
    res = Protocol(steps, s).run(initial=start, samples=samples, **kw)
    return ProtocolRun(
        float(film), float(film * start.h_m * s.vertical_scale * 1e6), res.time_s, res.force_N, res.status
    )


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
    """The membrane's runs (one per film), the sheet's run from the first film, the quasi-static path."""
    units = {film: spec(tension_change_run, float(film), cells, int(samples)) for film in films}
    units["sheet"] = spec(tension_change_run, float(films[0]), cells, int(samples), **_model_kwargs("bending"))
    units["static"] = spec(quasi_static_tension_force, _ramp_tensions(n_static)[1])
    return units


@dataclass(frozen=True)
class TensionChange:
    """The protocol runs (one per film) and the quasi-static path ``(t [s], f [N])`` of `fig:TensionChange`."""

    system: object
    runs: tuple
    static_t: np.ndarray
    static_force: np.ndarray
    final_gamma: float = float("nan")
    run_sheet: ProtocolRun | None = None
    sheet: object = None


def data_7(films=FILMS_7, cells: int | None = None, samples: int = 60, n_static: int = 120) -> TensionChange:
    """Force against time while T rises 2.5 -> 7.1 N/m in 10 s, with the quasi-static path."""
    from ..lab import preset

    r = resolve(units_7(films, cells, samples, n_static))
    t_ramp, _ = _ramp_tensions(n_static)
    f_qs = r["static"]
    tq = np.concatenate([[0.0], HOLD_7 + t_ramp, [2 * HOLD_7 + RAMP_7]])
    fq = np.concatenate([[f_qs[0]], f_qs, [f_qs[-1]]])
    system = preset("tension-change")
    return TensionChange(
        system,
        tuple(r[f] for f in films),
        tq,
        fq,
        float(system.gamma_from_tension(FINAL_T_7)),
        r["sheet"],
        system.with_(sheet_model="bending"),
    )


# ----------------------------------------------------------- fig:Experiment, dynamic (6d)
@dataclass(frozen=True)
class ExperimentRun:
    """One loading protocol of `sec:expts` (the shipped example ``experiment-N``), in SI units.

    ``step`` is the protocol step of each sample (0: lowering in stairs, 1: hold, 2: retraction);
    ``snap_gap`` [m] is the gap of the stair after which the force rose sharply (NaN if it did not).
    """

    name: str
    time_s: np.ndarray
    gap_m: np.ndarray
    force_N: np.ndarray
    radius_m: np.ndarray
    step: np.ndarray
    status: str
    events: tuple
    snap_gap: float
    stair_m: float


#: protocol steps of an experiment run (indices of :attr:`ExperimentRun.step`)
LOWER, HOLD, RETRACT = 0, 1, 2


def experiment_protocol_run(
    name: str, cells: int | None = None, samples: int | None = None, sheet_model: str = "membrane"
) -> ExperimentRun:
    """Run the shipped loading protocol ``name`` (``experiment-1..3``: lower 5 um every 100 s until
    the force rises sharply, hold 10 min, retract at 5 um/s until detached) with the system's default
    film and the sheet of ``sheet_model``; ``cells`` / ``samples`` override the file's ``[run]`` options."""
    from ..lab import Protocol
    from ..lab.examples import example_path
    from ..lab.files import read_protocol, run_protocol

    with example_path(name) as path:
        protocol, options = read_protocol(path)
    if sheet_model != protocol.system.sheet_model:
        protocol = Protocol(protocol.steps, protocol.system.with_(sheet_model=sheet_model))
    if cells is not None:
        options["cells"] = int(cells)
    if samples is not None:
        options["samples"] = int(samples)
    r = run_protocol(protocol, options)
    lowered = r.gap_m[r.step == LOWER]
    rose = any("force rose" in e for e in r.events)
    stair = float(protocol.steps[LOWER].distance.to("m").magnitude)
    return ExperimentRun(
        name,
        r.time_s,
        r.gap_m,
        r.force_N,
        r.radius_m,
        r.step,
        r.status,
        tuple(r.events),
        float(lowered[-1]) if rose and lowered.size else float("nan"),
        stair,
    )


def static_fold_gap(table) -> float:
    """The lower fold [m] of the stable non-contacting branch of an SI branch table (the smallest
    gap with a stable non-contacting equilibrium, where the drop must snap to contact)."""
    free = table[table.stable.astype(bool) & ~table.contact.astype(bool)]
    if free.empty:
        raise ValueError("`table` has no stable non-contacting equilibria, so no fold to snap from.")
    return float(free.gap.min())


#: the shipped protocol files drawn in 6d (one per experiment of fig:Experiment)
PROTOCOLS_6D = tuple(name for name, _ in EXPERIMENTS)


def units_6d(
    cells: int | None = None,
    samples: int | None = None,
    gap_max: float = GAP_MAX,
    n: int = 500,
    sheet_runs=PROTOCOLS_6D,
) -> dict:
    """The membrane's protocol runs, the sheet's runs of ``sheet_runs`` and the static tables."""
    units = {("run", name): spec(experiment_protocol_run, name, cells, samples) for name in PROTOCOLS_6D}
    units.update(
        {
            ("sheet", name): spec(experiment_protocol_run, name, cells, samples, **_model_kwargs("bending"))
            for name in sheet_runs
        }
    )
    units.update({("static", name): s for name, s in units_6(gap_max, n).items()})
    return units


@dataclass(frozen=True)
class ExperimentDynamics:
    """The protocol run, the static branch table (as :func:`data_6`), the static fold gap [m] and
    the stable contacting static force [N] at the hold gap of each experiment of `fig:Experiment`,
    keyed by preset name."""

    runs: dict
    tables: dict
    fold_gaps: dict
    hold_static_force: dict
    runs_sheet: dict = None


def hold_static_force(system, run: ExperimentRun) -> float:
    """The largest stable contacting static force [N] (:meth:`PhysicalSystem.equilibria`) at the gap
    the protocol held, NaN if there is none there."""
    held = run.gap_m[run.step == HOLD]
    if not held.size:
        return float("nan")
    eqs = [e for e in system.with_(gap=float(held[-1])).equilibria() if e.stable and e.contact]
    return max((float(e.force) for e in eqs), default=float("nan"))


def data_6d(
    cells: int | None = None,
    samples: int | None = None,
    gap_max: float = GAP_MAX,
    n: int = 500,
    sheet_runs=PROTOCOLS_6D,
) -> ExperimentDynamics:
    """The loading protocol of `sec:expts` at each experiment's own parameters, with its static curve
    (the membrane's), for the membrane and, for ``sheet_runs``, the sheet with its own beta."""
    r = resolve(units_6d(cells, samples, gap_max, n, sheet_runs))
    tables = data_6(gap_max, n)
    runs = {name: r[("run", name)] for name in PROTOCOLS_6D}
    return ExperimentDynamics(
        runs,
        tables,
        {name: static_fold_gap(tables[name][1]) for name in PROTOCOLS_6D},
        {name: hold_static_force(tables[name][0], runs[name]) for name in PROTOCOLS_6D},
        {name: r[("sheet", name)] for name in sheet_runs},
    )
