"""The paper's quantitative claims, each tied to the figures whose data it is about.

A :class:`Claim` keeps three things apart: its **numbers** (a function computing them with the
library, returning a dict), its **phrasing** (a format string or function turning those numbers
into the text of the table of ``elastocap paper``) and its **verdict** (whether the numbers agree
with the paper).  The costly runs it needs (``units``: the same :class:`~elastocap._cache.Spec`
a figure uses, e.g. the dynamic yanks of `fig:DynamicEnergy`) go through the run's memo, so a
claim never repeats a figure's run.  A claim that ``follows`` a figure reads that figure's runs
in the mode being reproduced: its numbers and units take the figure's keyword arguments
(:meth:`elastocap.figures.FigureEntry.parameters`, which the caller passes in), so in
``elastocap paper --quick`` it reads the quick runs (coarser meshes, fewer points) instead of
the full ones.  ``elastocap paper --only NAME`` evaluates only the claims tied to the selected
figures.

A claim about the paper's *experiments* (``finding=True``) compares the model with a measurement:
its verdict is a finding, agreement or DISAGREEMENT, reported in the table but never the exit
status of ``elastocap paper`` (the claim is stated as the paper states it, never narrowed to what
the model reproduces).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._cache import compute, resolve, spec
from .detachment import dynamic_spec

__all__ = ["Claim", "CLAIMS"]


@dataclass(frozen=True)
class Claim:
    """One quantitative statement of the paper (module docstring).

    ``numbers(**params) -> dict``; ``phrase``: a format string over those numbers, or a
    function of them, giving the text shown; ``agrees(numbers) -> bool``: the verdict;
    ``figures``: names of the figures it belongs to; ``units(**params) -> list of Spec``: the
    costly computations it needs (default none); ``follows``: the figure whose keyword
    arguments ``params`` are (default none: ``params`` is empty).
    """

    text: str
    paper: str
    numbers: object
    figures: tuple
    phrase: object
    agrees: object
    units: object = None
    follows: str | None = None
    finding: bool = False

    def specs(self, params: dict | None = None) -> list:
        """The specs of the runs it reads with the keyword arguments ``params``."""
        return [] if self.units is None else list(self.units(**(params or {})))

    def phrased(self, numbers: dict) -> str:
        """The text of the table for ``numbers``."""
        return self.phrase.format(**numbers) if isinstance(self.phrase, str) else self.phrase(numbers)

    def evaluate(self, params: dict | None = None) -> tuple[str, bool]:
        """``(value_text, ok)``: its numbers computed with ``params``, phrased and judged."""
        numbers = self.numbers(**(params or {}))
        return self.phrased(numbers), bool(self.agrees(numbers))


# ------------------------------------------------------------------------ the numbers
def three_equilibria() -> dict:
    """Equilibria at Gamma = 100: how many at H_inf = 8 and 5, and how many of them in contact."""
    from ..statics import equilibria

    e8, e5 = equilibria(100, 8), equilibria(100, 5)
    return {
        "n8": len(e8),
        "contact8": sum(e.contact for e in e8),
        "n5": len(e5),
        "contact5": sum(e.contact for e in e5),
    }


def middle_unstable() -> dict:
    """The stability of the three equilibria at Gamma = 100, H_inf = 8."""
    from ..statics import equilibria

    return {"stable": [e.stable for e in equilibria(100, 8)]}


def force_gain() -> dict:
    """The largest stable ``F / F_rigid`` (``F_rigid = 2 / H_inf^2``) at Gamma = 1e4."""
    from ..statics import branch_table

    df = branch_table(1e4, hinf_max=200.0)
    return {"gain": float((df.force * df.hinf**2 / 2.0)[df.stable].max())}


def jones_wilson_constants() -> dict:
    """``k`` and ``A = (2^9 k)^(-1/4)`` of the Jones-Wilson neck solution (``Ap:SimSoln``)."""
    from ..asymptotics import jones_wilson

    jw = jones_wilson()
    return {"k": jw.k, "A": jw.A}


def experiment_gammas() -> dict:
    """The deformabilities of the presets ``experiment-1..3``."""
    from ..lab import preset
    from ..lab.presets import PRESETS

    return {"gammas": [preset(n).gamma for n in PRESETS if n.startswith("experiment")]}


def load_capacity() -> dict:
    """The largest stable contacting force of the load-test preset and its load [N]."""
    from ..lab.presets import PRESETS

    p = PRESETS["load-test"]
    eqs = [e for e in p.system.equilibria() if e.contact and e.stable]
    # the load: 2.7 g times the package's one STANDARD_GRAVITY
    return {"capacity": max((e.force for e in eqs), default=0.0), "load": p.load_force}


def wait_test(**params_9d) -> dict:
    """The adhesion tests of `fig:WaitExpt` (d) at their own Gamma, membrane (flat start and
    approach) and the sheet with its own beta (flat start): per model whether it shows the
    experiment (every wait <= 4 s drops the load, every wait >= 10 s holds it), the first wait that
    held, the force at lift and hold time after 15 s, and the load [N]."""
    from ..lab.adhesion_map import reproduces
    from .lab import data_9d

    d = data_9d(**params_9d)
    models = {"flat": d.tests_flat, "approach": d.tests_approach, "sheet": d.tests_sheet}
    out = {"load": d.load, "beta": d.sheet.bending, "longest_wait": max(r.t_wait for r in d.tests_flat)}
    for key, tests in models.items():
        held = [
            1.0 if r.outcome in ("held", "attached") else 0.0 if r.outcome == "detached" else float("nan")
            for r in tests
        ]
        first = sorted(r.t_wait for r, h in zip(tests, held) if h == 1.0)
        r15 = next((r for r in tests if r.t_wait == 15.0), None)
        out[f"{key}_shows"] = reproduces([r.t_wait for r in tests], held) is True
        out[f"{key}_first_held"] = first[0] if first else None
        out[f"{key}_f15"] = r15.force_at_lift if r15 else float("nan")
        out[f"{key}_hold15"] = r15.t_hold if r15 else float("nan")
    return out


def wait_map(**params_9d) -> dict:
    """The map of `fig:WaitExpt` over W, film and viscosity at the sheet's beta
    (:mod:`elastocap.paperdata.adhesion_map`): its axes, the regions that show the experiment, the
    outcomes, the force at lift and hold time ranges, and the sizes of the missing effects at the
    seal of the sheet's 15 s test (:func:`~elastocap.paperdata.adhesion_map.seal_estimates`)."""
    from .adhesion_map import seal_estimates
    from .lab import data_9d

    d = data_9d(**params_9d)
    m = d.map
    keys = sorted(m.points)
    axes = [sorted({k[i] for k in keys}) for i in range(4)]
    r15 = next((r for r in d.tests_sheet if r.t_wait == 15.0), d.tests_sheet[-1])
    forces, holds = m.values("force_at_lift"), m.values("t_hold")
    return {
        "adhesions": axes[0],
        "films": axes[1],
        "waits": axes[2],
        "viscosities": axes[3],
        "n": len(keys),
        "n_regions": len(m.regions),
        "reproducing": m.reproducing,
        "undecided": m.undecided,
        "outcomes": m.outcomes(),
        "f_min": min(forces, default=float("nan")),
        "f_max": max(forces, default=float("nan")),
        "hold_max": max(holds, default=float("nan")),
        "load": d.load,
        "beta": d.sheet.bending,
        "film_nm": d.sheet.film_thickness_used * 1e9,
        "h_m": r15.h_m_at_lift,
        "r_m": r15.r_m_at_lift,
        "seal_wait": r15.t_wait,
        **seal_estimates(d.sheet, r15.h_m_at_lift, r15.r_m_at_lift),
    }


def wait_units(**params_9d) -> list:
    from .lab import units_9d

    return list(units_9d(**params_9d).values())


def time_scale() -> dict:
    """The time scale ``t* = 12 mu L^4 / (gamma V cos theta)`` of experiment 1 [s]."""
    from ..lab import preset

    return {"t_star": preset("experiment-1").time_scale}


def bistable_experiments() -> dict:
    """Per experiment: ``10 * (stable contacting states) + (stable non-contacting states)``."""
    from ..lab import preset

    counts = []
    for name in ("experiment-1", "experiment-2", "experiment-3"):
        stable = [e for e in preset(name).equilibria() if e.stable]
        counts.append(sum(1 for e in stable if e.contact) * 10 + sum(1 for e in stable if not e.contact))
    return {"counts": counts}


def tension_switch() -> dict:
    """Stable states of the tension-change preset at 2.5 and 7.1 N/m: contact, largest force [N]."""
    from ..lab import preset

    system = preset("tension-change")
    before = [e for e in system.equilibria() if e.stable]
    after = [e for e in system.with_(tension=7.1).equilibria() if e.stable]
    return {
        "contact_before": any(e.contact for e in before),
        "contact_after": any(e.contact for e in after),
        "force_before": max(e.force for e in before),
        "force_after": max(e.force for e in after),
    }


def decay_fit(gamma: float, hinf: float) -> dict:
    """The exponential rate of ``F(t) -> F_inf`` fitted to a run from the flat start, and the
    linear-stability rate sigma (``Ap:LinStab``) of the stable equilibrium."""
    from ..dynamics import growth_rate, simulate
    from ..statics import equilibria

    eq = [e for e in equilibria(gamma, hinf) if e.stable][0]
    sigma = growth_rate(eq)
    # the window 6..12 e-folds: later modes have decayed, the error is still far above tolerance
    run = simulate(
        gamma, hinf, 12.0 / abs(sigma), times=np.linspace(6.0, 12.0, 9) / abs(sigma), rtol=1e-9, atol=1e-14, film=0.0
    )  # the paper's sharp model
    err = np.abs(np.asarray(run.force)[1:] - eq.force)
    return {"rate": float(np.polyfit(np.asarray(run.t)[1:], np.log(err), 1)[0]), "sigma": float(sigma)}


#: the non-contacting approach of the decay claim (fig:DynamicForce a)
DECAY_CASE = (10.0, 5.0)


def decay_units() -> list:
    return [spec(decay_fit, *DECAY_CASE)]


def exponential_decay() -> dict:
    return compute(decay_fit, *DECAY_CASE)


def peel_saving() -> dict:
    """The work the optimal peel-then-yank saves against the yank at Gamma = 100, H_inf = 5 [%]."""
    from .detachment import optimal_spec

    return {"saving": 100.0 * resolve([optimal_spec(100.0, 5.0)])[0].saving_vs_yank}


def peel_units() -> list:
    from .detachment import optimal_spec

    return [optimal_spec(100.0, 5.0)]


def rate_units(*, cells=None, **_params_14b) -> list:
    """Rate 1 from the 14b runs of this mode; rate 100 stays on the full mesh in both modes (on
    the quick 100-cell mesh the sharp model's neck closes during the fast pull)."""
    return [dynamic_spec(100.0, 5.0, 1.0, cells), dynamic_spec(100.0, 5.0, 100.0)]


def rate_ratio(**params_14b) -> dict:
    """The work of the dynamic yank at rate 100 over that at rate 1 (Gamma = 100, H_inf = 5)."""
    w1, w100 = (d.work for d in resolve(rate_units(**params_14b)))
    return {"ratio": w100 / w1}


# ------------------------------------------------------------------------ the sentences
def _gammas_text(n: dict) -> str:
    return ", ".join(f"{v:.0f}" for v in n["gammas"])


def _gammas_agree(n: dict) -> bool:
    targets = [1100, 970, 650]
    return len(n["gammas"]) == 3 and all(abs(v / t - 1) < 0.03 for v, t in zip(n["gammas"], targets))


def _wait_text(n: dict) -> str:
    names = {"flat": "membrane, flat start", "approach": "membrane, approach", "sheet": f"sheet β = {n['beta']:.2g}"}
    parts = []
    for key, name in names.items():
        first = n[f"{key}_first_held"]
        held = (
            f"first held at t_wait = {first:g} s"
            if first is not None
            else f"none held up to t_wait = {n['longest_wait']:g} s"
        )
        parts.append(
            f"{name}: {held}, after 15 s force at lift {n[f'{key}_f15'] * 1e3:.2f} mN, "
            f"dropped in {n[f'{key}_hold15']:.3g} s"
        )
    verdict = "agreement" if _wait_agrees(n) else "DISAGREEMENT: no model holds 2.7 g after the waits that held it"
    return f"{verdict}; " + "; ".join(parts) + f" (load {n['load'] * 1e3:.1f} mN)"


def _wait_agrees(n: dict) -> bool:
    return any(n[f"{key}_shows"] for key in ("flat", "approach", "sheet"))


def _axis(values, unit="") -> str:
    return "{" + ", ".join(f"{v:g}" for v in values) + "}" + unit


def _map_text(n: dict) -> str:
    grid = (
        f"W ∈ {_axis(n['adhesions'])} × film {_axis(n['films'], ' nm')} × μ {_axis(n['viscosities'], ' Pa s')}"
        f" × t_wait {_axis(n['waits'], ' s')} at the sheet's β = {n['beta']:.2g} ({n['n']} tests)"
    )
    outcomes = ", ".join(f"{v} {k}" for k, v in sorted(n["outcomes"].items()))
    if n["reproducing"]:
        found = "agreement in " + "; ".join(f"W = {w:g}, film {f:g} nm, μ = {m:g} Pa s" for w, f, m in n["reproducing"])
    else:
        found = (
            f"DISAGREEMENT: no region of {grid} reproduces it ({outcomes}; force at lift "
            f"{n['f_min'] * 1e3:.2f}-{n['f_max'] * 1e3:.2f} mN < load {n['load'] * 1e3:.1f} mN, longest hold "
            f"{n['hold_max']:.3g} s)"
        )
    lacks = (
        f"The model lacks, sized at the seal of the sheet's {n['seal_wait']:g} s test "
        f"(h_M = {n['h_m'] * 1e9:.0f} nm, "
        f"r_M = {n['r_m'] * 1e3:.2f} mm): (1) the compliance of the ~100 µm PVS coating of the plate under the "
        f"meniscus suction 2γcosθ/h_M = {n['suction'] / 1e6:.2g} MPa ({n['suction_over_modulus']:.1f} E) acting "
        f"across the seal layer l = {n['seal_width'] * 1e6:.1f} µm: "
        f"~p l/E* = {n['coating_deflection'] * 1e6:.0f} µm, "
        f"{n['coating_over_film']:.0f}× the {n['film_nm']:.0f} nm film (linear estimate); (2) non-axisymmetric "
        f"peeling of the sealed state, whose perimeter holds {n['perimeter_bending_lengths']:.0f} bending lengths "
        f"(√(B/T) = {n['bending_length'] * 1e3:.3f} mm; sec:concl: in practice the adhesion fails by peeling "
        "from one edge), not sized by this model"
    )
    k = len(n["undecided"])
    undecided = (
        f"; {k} region{'s' if k > 1 else ''} undecided, a deciding run failed: "
        + "; ".join(f"W = {w:g}, film {f:g} nm, μ = {m:g} Pa s" for w, f, m in n["undecided"])
        if k
        else ""
    )
    return f"{found}{undecided}. {lacks}"


def _bistable_text(n: dict) -> str:
    return (
        "one contacting + one non-contacting stable state at h∞ = 0.75 mm in all three"
        if all(c == 11 for c in n["counts"])
        else str(n["counts"])
    )


CLAIMS = [
    Claim(
        "Γ = 100: three equilibria at H∞ = 8 (one contacting), one contacting at H∞ = 5",
        "3 / 1",
        three_equilibria,
        ("3a", "3b"),
        "{n8} at H∞=8 ({contact8} contacting); {n5} at H∞=5",
        lambda n: n["n8"] == 3 and n["contact8"] == 1 and n["n5"] == 1 and n["contact5"] == 1,
    ),
    Claim(
        "With three equilibria the middle one is unstable (Maddocks)",
        "stable, unstable, stable",
        middle_unstable,
        ("3a", "3b"),
        "stability {stable}",
        lambda n: n["stable"] == [True, False, True],
    ),
    Claim(
        "Soft adhesion can be two orders of magnitude above the rigid force",
        "~100×",
        force_gain,
        ("2a",),
        "max F/F_rigid = {gain:.0f} (Γ = 10⁴)",
        lambda n: n["gain"] >= 100.0,
    ),
    Claim(
        "Jones-Wilson constant k",
        "1.21",
        jones_wilson_constants,
        ("jones-wilson", "11"),
        "k = {k:.6f}",
        lambda n: abs(n["k"] - 1.21) < 0.005,
    ),
    Claim(
        "Similarity constant A = (2⁹k)^(−1/4)",
        "0.20",
        jones_wilson_constants,
        ("jones-wilson", "11"),
        "A = {A:.5f}",
        lambda n: abs(n["A"] - 0.20) < 0.005,
    ),
    Claim(
        "Deformability of the three experiments",
        "1100, 970, 650",
        experiment_gammas,
        ("6",),
        _gammas_text,
        _gammas_agree,
    ),
    Claim(
        "Load test: a contacting equilibrium holds 2.7 g at h∞ = 0.3 mm",
        "yes",
        load_capacity,
        ("9d",),
        lambda n: f"contacting capacity {n['capacity'] * 1e3:.1f} mN vs load {n['load'] * 1e3:.1f} mN",
        lambda n: n["capacity"] > n["load"],
    ),
    Claim(
        "Adhesion test at its own Γ ≈ 1652 (film 44 nm), membrane and the sheet's own β: 2.7 g dropped for "
        "t_wait ≤ 4 s, held for t_wait ≳ 10 s",
        "dropped for t_wait ≤ 4 s, held for t_wait ≳ 10 s (overnight at 15 s)",
        wait_test,
        ("9d",),
        _wait_text,
        _wait_agrees,
        wait_units,
        follows="9d",
        finding=True,
    ),
    Claim(
        "Adhesion test mapped over solid-solid adhesion W, film thickness and viscosity at the sheet's β: "
        "which region drops 2.7 g for t_wait ≤ 4 s and holds it for t_wait ≳ 10 s?",
        "dropped for t_wait ≤ 4 s, held for t_wait ≳ 10 s",
        wait_map,
        ("9d",),
        _map_text,
        lambda n: bool(n["reproducing"]),
        wait_units,
        follows="9d",
        finding=True,
    ),
    Claim(
        "Experimental time scale t* = 12µL⁴/(γV cos θ)",
        "≈ 400 s",
        time_scale,
        ("6", "7", "9d"),
        "t* = {t_star:.0f} s",
        lambda n: 300 < n["t_star"] < 500,
    ),
    Claim(
        "Two stable states (bistability) for the experiments' parameters",
        "yes",
        bistable_experiments,
        ("6",),
        _bistable_text,
        lambda n: all(c == 11 for c in n["counts"]),
    ),
    Claim(
        "Raising the tension 2.5 → 7.1 N/m at h∞ = 1.1 mm switches contact off",
        "yes",
        tension_switch,
        ("7",),
        lambda n: (
            f"contact at 2.5 N/m ({n['force_before'] * 1e3:.1f} mN); none at 7.1 N/m ({n['force_after'] * 1e3:.2f} mN)"
        ),
        lambda n: n["contact_before"] and not n["contact_after"],
    ),
    Claim(
        "Non-contacting approach: exponential at the linear-stability rate (Γ = 10, H∞ = 5)",
        "slope σ",
        exponential_decay,
        ("9a",),
        "fitted rate {rate:.6g} vs sigma {sigma:.6g}",
        lambda n: abs(n["rate"] / n["sigma"] - 1) < 0.01,
        decay_units,
    ),
    Claim(
        "Peeling before yanking saves work of separation",
        "5-10 %",
        peel_saving,
        ("12", "13"),
        "{saving:.1f} %",
        lambda n: 3.0 <= n["saving"] <= 12.0,
        peel_units,
    ),
    Claim(
        "Dynamic yanking: work more than doubles between rate 1 and rate 100",
        "> 2",
        rate_ratio,
        ("14b",),
        "W(100)/W(1) = {ratio:.2f}",
        lambda n: n["ratio"] > 2.0,
        rate_units,
        follows="14b",
    ),
]
