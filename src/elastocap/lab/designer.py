"""Design an adhesive for a load: the drop volume, tension and gap that hold it, how soon, at what cost.

:func:`design` answers "which settings hold a load of 26.5 mN within 30 s, and which of them is
cheapest to release?" for a base system (the liquid, the sheet, the clamp radius and whatever else
the user fixes), varying the three settings an experimenter chooses: the drop volume ``V``, the
sheet's tension ``T`` and the clamp height ``h_inf``.

Method
------
1. **Capacity scan (statics).**  Every setting of a grid ``V x T x h_inf`` (geometric in ``V`` and
   ``T``, linear in ``h_inf``) is mapped to ``(Gamma, H_inf)`` (``eq:DimlessVars``) and all its
   equilibria are found at once by :func:`elastocap.statics.equilibria_batch` (the same equilibria
   as :func:`elastocap.statics.equilibria`).  The setting's static force is that of its *weakest*
   stable state (``eq:AdhesForce`` times the force scale ``gamma_s cos(theta) L^4 / V``): in the
   bistable window the flat start settles in the non-contacting state, not in the contacting one
   (the snap to contact comes only below the lower fold, `fig:Experiment`), so a setting counts on
   the force it holds whichever state it reaches; it *holds with the margin* if that force is at
   least ``margin`` times the load.
2. **Candidates.**  Among the settings that hold, those on the Pareto front of three static
   proxies -- the force (larger), ``t* Gamma / H_inf^2 = 12 mu L^6 / (T V h_inf^2)`` (smaller: in
   runs of the paper's oil and sheet the load was reached within 30 s only where this is below
   about 10^3 s, where a stiff sheet over a thick drop does not seal the meniscus on the film) and
   the energy ``-U`` of the state times
   ``gamma_s cos(theta) L^2`` (smaller: a lower bound of the work to pull it off at fixed
   tension) -- at most ``candidates`` of them, spread evenly along the proxy of the wait.  The
   proxies only choose which settings the dynamics examine; no reported number comes from them.
3. **Dynamics and release, per candidate.**  The wait is the time at which the force of the
   dynamics from the flat start at the gap (:func:`elastocap.lab.assessment.approach`, run for
   ``max_wait``) first reaches the load (None: not within ``max_wait``; the flat start holds no
   state of the statics, so the run may also approach the weaker of two stable states and never
   hold the load).  The release work is the quasi-static work of separation ``eq:Wadh`` of the
   optimal strategy from the strongest stable state (the only one below the lower fold) (:func:`elastocap.detachment.optimal_detachment`;
   from a non-contacting state the pull at fixed tension), in joules
   (:func:`elastocap.lab.assessment.detachment_work`).
4. **Answer.**  A candidate is *feasible* if it holds the load with the margin, its wait is at
   most ``max_wait`` and its release work at most ``max_release_work`` (if given).  The Pareto set
   of the feasible candidates in (force larger, wait shorter, release work smaller) is the
   trade-off table; the *recommended* setting is the Pareto setting with the least release work.
   Without a feasible candidate the status is ``"infeasible"`` and :attr:`Design.binding` names
   the first constraint that no setting meets, in the order load (with margin), wait, release
   work, with the best value that was reached (what a relaxed request could ask for).

``elastocap lab`` at a recommended setting, with ``--t-end`` equal to ``max_wait`` and the same
``--cells``, runs exactly the dynamics of step 3: the lab's load time is the design's wait.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["design", "Design", "Setting", "DEFAULT_RANGES", "DEFAULT_MARGIN", "parse_range"]

#: the settings' ranges when none are given: the issue's request (SI units)
DEFAULT_RANGES = {"volume": (1e-9, 20e-9), "tension": (0.5, 10.0), "gap": (0.1e-3, 2e-3)}
#: static force over load that "holds with the margin" means
DEFAULT_MARGIN = 1.25
#: the kind of quantity of each setting (:func:`elastocap.lab.units.to_si`)
KINDS = {"volume": "volume", "tension": "tension", "gap": "length"}
#: grid points of the capacity scan per setting (a fixed setting has one)
DEFAULT_POINTS = {"volume": 12, "tension": 12, "gap": 40}


def parse_range(name: str, value) -> tuple[float, float]:
    """A setting's range ``(lo, hi)`` in SI from ``"1uL..20uL"``, ``"0.5..10N/m"`` (the unit of the
    upper end applies to a bare lower end), one quantity (a fixed setting) or a pair.

    Raises
    ------
    ValueError
        Naming ``name``: not a quantity of its kind, not positive, or ``lo > hi``.
    """
    from .units import is_bare_number, to_si

    kind = KINDS[name]
    if isinstance(value, str) and ".." in value:
        lo_text, hi_text = (p.strip() for p in value.split("..", 1))
        hi = to_si(name, hi_text, kind, positive=True)
        if is_bare_number(lo_text) and not is_bare_number(hi_text):  # "0.1..2mm": the upper end's unit
            lo_text = f"{lo_text} {hi_text.lstrip('0123456789.eE+- ')}"
        lo = to_si(name, lo_text, kind, positive=True)
    elif isinstance(value, (tuple, list)) and len(value) == 2:
        lo, hi = (to_si(name, v, kind, positive=True) for v in value)
    else:
        lo = hi = to_si(name, value, kind, positive=True)
    if not (isinstance(lo, float) and isinstance(hi, float)):
        raise ValueError(f"`{name}` must be a quantity or a range LO..HI, got {value!r}.")
    if lo > hi:
        raise ValueError(f"`{name}`: the range {value!r} runs backwards (lower end above the upper).")
    return float(lo), float(hi)


@dataclass(frozen=True)
class Setting:
    """One examined setting (module docstring, step 3): SI units.

    ``volume`` [m^3], ``tension`` [N/m], ``gap`` [m]; ``gamma``, ``hinf`` its groups; ``force`` [N]
    of the weakest stable state (``state`` "contact" or "non-contact"; step 1); ``wait`` [s] (None: the
    load not reached within ``max_wait``), ``dynamics_status`` and ``dynamics_note`` of the run;
    ``release_work`` [J] and ``release_strategy``; ``feasible`` and ``pareto``; ``fails``: the
    constraints it misses; ``warnings``: the model assumptions the setting violates
    (:meth:`~elastocap.lab.PhysicalSystem.validity`; reported, not a constraint).
    """

    volume: float
    tension: float
    gap: float
    gamma: float
    hinf: float
    force: float
    state: str
    margin: float
    wait: float | None = None
    dynamics_status: str = ""
    dynamics_note: str = ""
    release_work: float | None = None
    release_strategy: str = ""
    feasible: bool = False
    pareto: bool = False
    fails: tuple = ()
    warnings: tuple = ()

    def options(self) -> str:
        """The ``elastocap lab`` options of this setting."""
        return f"--volume {self.volume * 1e9:.10g}uL --tension {self.tension:.10g}N/m --gap {self.gap * 1e3:.10g}mm"

    def as_dict(self) -> dict:
        return dict(self.__dict__, fails=list(self.fails), warnings=list(self.warnings))


@dataclass(frozen=True)
class Design:
    """The answer of :func:`design` (module docstring)."""

    load: float
    margin: float
    max_wait: float
    max_release_work: float | None
    ranges: dict
    base: object
    scanned: int
    held: int
    best_static: float
    settings: list
    status: str
    binding: str = ""
    cells: int | None = None
    scan: dict = field(default_factory=dict, repr=False)

    @property
    def pareto(self) -> list:
        """The feasible Pareto settings, by release work (module docstring, step 4)."""
        return sorted((s for s in self.settings if s.pareto), key=lambda s: s.release_work)

    @property
    def recommended(self) -> Setting | None:
        """The Pareto setting with the least release work (None if infeasible)."""
        p = self.pareto
        return p[0] if p else None

    def system(self, setting: Setting | None = None):
        """The :class:`~elastocap.lab.PhysicalSystem` of ``setting`` (default: the recommended one)."""
        s = self.recommended if setting is None else setting
        if s is None:
            raise ValueError("the design is infeasible: no setting to build a system of.")
        return _at(self.base, s.volume, s.tension, s.gap)

    def table(self):
        """Every examined setting as a :class:`pandas.DataFrame` in readable units (mN, mm, uL, s, J)."""
        import pandas as pd

        rows = [
            {
                "volume_uL": s.volume * 1e9,
                "tension_N_per_m": s.tension,
                "gap_mm": s.gap * 1e3,
                "Gamma": s.gamma,
                "H_inf": s.hinf,
                "force_mN": s.force * 1e3,
                "force_over_load": s.margin,
                "state": s.state,
                "wait_s": s.wait,
                "release_work_J": s.release_work,
                "strategy": s.release_strategy,
                "feasible": s.feasible,
                "pareto": s.pareto,
                "fails": ", ".join(s.fails),
                "warnings": "; ".join(s.warnings),
            }
            for s in self.settings
        ]
        return pd.DataFrame(rows)

    def as_dict(self) -> dict:
        rec = self.recommended
        return {
            "status": self.status,
            "binding": self.binding,
            "load_N": self.load,
            "margin": self.margin,
            "max_wait_s": self.max_wait,
            "max_release_work_J": self.max_release_work,
            "ranges_SI": {k: list(v) for k, v in self.ranges.items()},
            "scanned": self.scanned,
            "held_with_margin": self.held,
            "best_static_force_N": self.best_static,
            "recommended": None if rec is None else rec.as_dict(),
            "lab_command": None if rec is None else self.lab_command(),
            "settings": [s.as_dict() for s in self.settings],
            "base": self.base.summary(),
        }

    def lab_command(self, setting: Setting | None = None) -> str:
        """The ``elastocap lab`` options that rerun ``setting``'s dynamics exactly (module docstring)."""
        s = self.recommended if setting is None else setting
        cells = f" --cells {self.cells}" if self.cells else ""
        return f"{s.options()} --load {self.load * 1e3:.10g}mN --t-end {self.max_wait:.10g}s{cells}"


def _at(base, volume, tension, gap):
    from .units import Q_

    return base.with_(volume=Q_(volume, "m**3"), tension=Q_(tension, "N/m"), gap=Q_(gap, "m"))


def _grid(ranges: dict, points: dict) -> dict:
    axes = {}
    for name, (lo, hi) in ranges.items():
        n = 1 if lo == hi else int(points[name])
        axes[name] = np.linspace(lo, hi, n) if name == "gap" else np.geomspace(lo, hi, n)
    v, t, h = np.meshgrid(axes["volume"], axes["tension"], axes["gap"], indexing="ij")
    return {"volume": v.ravel(), "tension": t.ravel(), "gap": h.ravel()}


def _scan(base, grid: dict) -> dict:
    """Step 1: the weakest stable state of every setting of ``grid`` (NaN force: none)."""
    from elastocap.statics import equilibria_batch

    v, t, h = grid["volume"], grid["tension"], grid["gap"]
    w, L = base.wetting_tension, base.radius
    gamma, hinf = w * L**6 / (t * v**2), L**2 * h / v
    force = np.full(v.shape, np.nan)
    energy, contact = np.full(v.shape, np.nan), np.zeros(v.shape, bool)
    groups = [np.ones(v.shape, bool)] if base.sheet_model != "bending" else [t == x for x in np.unique(t)]
    for sel in groups:
        try:  # a bending sheet's beta depends on the tension: one physics per tension
            physics = _at(base, float(v[sel][0]), float(t[sel][0]), float(h[sel][0])).physics.statics
        except ValueError:
            continue  # a beta the statics do not answer: no state there
        out = equilibria_batch(gamma[sel], hinf[sel], physics=physics)
        best_f = np.full(sel.sum(), np.inf)  # the weakest stable state (module docstring, step 1)
        best_u, best_c = np.full(sel.sum(), np.nan), np.zeros(sel.sum(), bool)
        k = 0
        while f"present_{k}" in out:
            ok = out[f"present_{k}"] & out[f"stable_{k}"] & (out[f"force_{k}"] < best_f)
            best_f = np.where(ok, out[f"force_{k}"], best_f)
            best_u = np.where(ok, out[f"energy_{k}"], best_u)
            best_c = np.where(ok, out[f"contact_{k}"], best_c)
            k += 1
        force[sel] = np.where(np.isfinite(best_f), best_f * w * L**4 / v[sel], np.nan)
        energy[sel], contact[sel] = best_u, best_c
    return {
        **grid,
        "gamma": gamma,
        "hinf": hinf,
        "force": force,
        "release_proxy": -energy * w * L**2,
        "contact": contact,
    }


def _pareto_mask(objectives: np.ndarray) -> np.ndarray:
    """Rows of ``objectives`` (to minimise, one column each) that no other row dominates."""
    n = len(objectives)
    keep = np.ones(n, bool)
    for i in range(n):
        if not keep[i]:
            continue
        dominated = np.all(objectives <= objectives[i], axis=1) & np.any(objectives < objectives[i], axis=1)
        if dominated.any():
            keep[i] = False
    return keep


def _candidates(scan: dict, held: np.ndarray, base, count: int) -> np.ndarray:
    """Step 2: indices of at most ``count`` settings that hold, on the front of the static proxies."""
    idx = np.flatnonzero(held & (math.pi * scan["hinf"] > 1.0))  # the flat start must not flood
    if not idx.size:
        return idx
    v, t, h = scan["volume"][idx], scan["tension"][idx], scan["gap"][idx]
    wait_proxy = 12.0 * base.viscosity * base.radius**6 / (t * v * h**2)  # t* Gamma / H_inf^2
    obj = np.column_stack([-scan["force"][idx], wait_proxy, scan["release_proxy"][idx]])
    front = idx[_pareto_mask(obj)]
    order = front[np.argsort(wait_proxy[np.searchsorted(idx, front)], kind="stable")]
    if order.size <= count:
        return order
    return order[np.unique(np.round(np.linspace(0, order.size - 1, count)).astype(int))]


def _evaluate(
    base, scan: dict, i: int, load: float, margin: float, max_wait: float, max_release_work: float | None, cells
) -> Setting:
    """Step 3 for the setting ``i`` of the scan."""
    from .assessment import approach, detachment_work, strategy_warnings

    system = _at(base, float(scan["volume"][i]), float(scan["tension"][i]), float(scan["gap"][i]))
    run = approach(system, t_end=max_wait, cells=cells, load=load)
    work = detachment_work(system)
    rows = {r["strategy"]: r for r in work["strategies"]}
    row = rows.get("optimal", rows.get("yank"))
    release = None if row is None else row["work_J"]
    fails = []
    if not scan["force"][i] >= margin * load:
        fails.append("load")
    if run.load_time is None or run.load_time > max_wait:
        fails.append("max_wait")
    if release is None or (max_release_work is not None and release > max_release_work):
        fails.append("max_release_work")
    note = run.reason or ("" if run.status == "completed" else run.message)
    return Setting(
        float(scan["volume"][i]),
        float(scan["tension"][i]),
        float(scan["gap"][i]),
        float(scan["gamma"][i]),
        float(scan["hinf"][i]),
        float(scan["force"][i]),
        "contact" if scan["contact"][i] else "non-contact",
        float(scan["force"][i] / load),
        run.load_time,
        run.status or "not run",
        note,
        release,
        "" if row is None else row["strategy"],
        not fails,
        False,
        tuple(fails),
        (*system.validity(warn=False).violations(), *strategy_warnings(system, work)),
    )


def _binding(
    settings: list,
    held: int,
    best_static: float,
    load: float,
    margin: float,
    max_wait: float,
    max_release_work: float | None,
) -> str:
    """Which constraint no setting meets, and the best value reached (module docstring, step 4)."""
    if not held:
        return (
            f"load: no setting holds {margin:g} x {load * 1e3:.4g} mN; the strongest static force of the "
            f"scan is {best_static * 1e3:.4g} mN (a lower load, a smaller margin or wider ranges)"
        )
    if not settings:
        return (
            "max_wait: every setting that holds has a flat start that floods the clamp (pi H_inf <= 1), "
            "so the dynamics cannot start there (larger gaps or smaller volumes)"
        )
    waits = [s.wait for s in settings if s.wait is not None]
    if not any("max_wait" not in s.fails for s in settings):
        best = (
            f"the shortest wait found is {min(waits):.4g} s"
            if waits
            else f"no examined setting reaches the load within {max_wait:.4g} s"
        )
        return f"max_wait: {best} (a longer --max-wait, a larger volume or gap)"
    works = [s.release_work for s in settings if s.release_work is not None and "max_wait" not in s.fails]
    return (
        f"max_release_work: the least release work of the settings that hold in time is "
        f"{min(works):.4g} J, above {max_release_work:.4g} J"
    )


def _base_system(base, fields: dict):
    from .materials import build_system
    from .units import Q_

    placeholder = {"volume": Q_(10.0, "uL"), "tension": Q_(1.0, "N/m"), "gap": Q_(1.0, "mm")}
    if base is None:
        base = build_system(preset=None if fields else "load-test", **{**placeholder, **fields})
    elif fields:
        base = base.with_(**fields)
    if base.viscosity is None:
        raise ValueError("`viscosity` is needed: the wait comes from the dynamics (their time scale t*).")
    return base.nominal()


def design(
    load,
    *,
    max_wait,
    base=None,
    volume=None,
    tension=None,
    gap=None,
    max_release_work=None,
    margin: float = DEFAULT_MARGIN,
    points=None,
    candidates: int = 12,
    cells=None,
    **fields,
) -> Design:
    """The settings (volume, tension, gap) that hold ``load`` within ``max_wait`` (module docstring).

    Parameters
    ----------
    load : quantity or float
        A force (``"26.5 mN"``) or a mass weighed with standard gravity (``"2.7 g"``); newtons if a float.
    max_wait : quantity or float
        The longest acceptable wait from the flat start to holding the load (seconds if a float).
    base : PhysicalSystem, optional
        The fixed part of the system (liquid, sheet, radius, viscosity, ...); its volume, tension and
        gap are replaced.  Default: the ``load-test`` preset (the paper's oil, PVS sheet, L = 15 mm).
    volume, tension, gap : str, quantity or pair, optional
        Ranges ``"1uL..20uL"``, ``"0.5..10N/m"``, ``"0.1..2mm"`` or fixed values
        (:func:`parse_range`); default :data:`DEFAULT_RANGES`.
    max_release_work : quantity or float, optional
        The largest acceptable release work (joules if a float).
    margin : float
        Static force over load required (default :data:`DEFAULT_MARGIN`), at least 1.
    points : dict, optional
        Grid points per setting (default :data:`DEFAULT_POINTS`).
    candidates : int
        Settings examined by the dynamics and the detachment (step 2).
    cells : int, optional
        Mesh cells of the dynamics runs (default: the dynamics' default mesh).
    **fields
        Other :class:`~elastocap.lab.PhysicalSystem` fields replacing the base's.

    Returns
    -------
    Design
        ``status`` "feasible" or "infeasible" (then ``binding`` says why), the examined settings
        with their Pareto flags, :attr:`Design.recommended`, :meth:`Design.table`.
    """
    from .adhesion import _load_newtons
    from .units import to_si

    load_n = _load_newtons(load)
    wait = to_si("max_wait", max_wait, "time", positive=True)
    release_max = (
        None if max_release_work is None else to_si("max_release_work", max_release_work, "energy", positive=True)
    )
    if isinstance(margin, bool) or not isinstance(margin, (int, float)) or not 1.0 <= margin < math.inf:
        raise ValueError(f"`margin` must be a number >= 1 (static force over load), got {margin!r}.")
    if isinstance(candidates, bool) or not isinstance(candidates, int) or not 1 <= candidates <= 200:
        raise ValueError(f"`candidates` must be an integer from 1 to 200, got {candidates!r}.")
    pts = {**DEFAULT_POINTS, **(points or {})}
    for name, n in pts.items():
        if name not in DEFAULT_POINTS or isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= 400:
            raise ValueError(f"`points` must map volume, tension, gap to integers from 2 to 400, got {points!r}.")
    given = {"volume": volume, "tension": tension, "gap": gap}
    ranges = {k: DEFAULT_RANGES[k] if v is None else parse_range(k, v) for k, v in given.items()}
    base_system = _base_system(base, fields)
    scan = _scan(base_system, _grid(ranges, pts))
    held = np.isfinite(scan["force"]) & (scan["force"] >= margin * load_n)
    best_static = float(np.nanmax(scan["force"])) if np.isfinite(scan["force"]).any() else 0.0
    chosen = _candidates(scan, held, base_system, candidates)
    settings = [_evaluate(base_system, scan, int(i), load_n, margin, wait, release_max, cells) for i in chosen]
    feasible = [s for s in settings if s.feasible]
    if feasible:
        obj = np.array([[-s.force, s.wait, s.release_work] for s in feasible])
        front = {id(s) for s, keep in zip(feasible, _pareto_mask(obj)) if keep}
        settings = [Setting(**{**s.__dict__, "pareto": id(s) in front}) for s in settings]
    status = "feasible" if feasible else "infeasible"
    binding = "" if feasible else _binding(settings, int(held.sum()), best_static, load_n, margin, wait, release_max)
    return Design(
        load_n,
        float(margin),
        wait,
        release_max,
        ranges,
        base_system,
        int(scan["force"].size),
        int(held.sum()),
        best_static,
        settings,
        status,
        binding,
        cells,
        scan,
    )
