"""The paper's quantitative claims, each tied to the figures whose data it is about.

A :class:`Claim` computes its number with the library; its ``units`` (costly runs, the
same :class:`~elastocap._cache.Spec` a figure uses, e.g. the dynamic yanks of
`fig:DynamicEnergy`) go through the run's memo, so a claim never repeats a figure's run.
``elastocap paper --only NAME`` evaluates only the claims tied to the selected figures.
"""

from __future__ import annotations

from dataclasses import dataclass

from .._cache import resolve
from .detachment import dynamic_spec

__all__ = ["Claim", "CLAIMS"]


@dataclass(frozen=True)
class Claim:
    """One quantitative statement of the paper and how to compute it.

    ``compute() -> (value_text, ok)``; ``figures``: names of the figures it belongs to;
    ``units() -> list of Spec``: the costly computations it needs (default none).  A claim with
    ``follows_quick`` takes ``quick=`` in both and, in ``elastocap paper --quick``, reads the
    quick runs of its figure (coarser meshes, fewer points) instead of the full ones.
    """

    text: str
    paper: str
    compute: object
    figures: tuple
    units: object = None
    follows_quick: bool = False

    def specs(self, quick: bool = False) -> list:
        if self.units is None:
            return []
        return list(self.units(quick=quick) if self.follows_quick else self.units())

    def evaluate(self, quick: bool = False):
        """``(value_text, ok)`` in this mode."""
        return self.compute(quick=quick) if self.follows_quick else self.compute()


def _claim_three_equilibria():
    from ..statics import equilibria

    e8, e5 = equilibria(100, 8), equilibria(100, 5)
    ok = len(e8) == 3 and sum(e.contact for e in e8) == 1 and len(e5) == 1 and e5[0].contact
    return f"{len(e8)} at H∞=8 ({sum(e.contact for e in e8)} contacting); {len(e5)} at H∞=5", ok


def _claim_middle_unstable():
    from ..statics import equilibria

    s = [e.stable for e in equilibria(100, 8)]
    return f"stability {s}", s == [True, False, True]


def _claim_force_gain():
    from ..statics import branch_table

    df = branch_table(1e4, hinf_max=200.0)
    gain = float((df.force * df.hinf**2 / 2.0)[df.stable].max())
    return f"max F/F_rigid = {gain:.0f} (Γ = 10⁴)", gain >= 100.0


def _claim_k():
    from ..asymptotics import jones_wilson

    jw = jones_wilson()
    return f"k = {jw.k:.6f}", abs(jw.k - 1.21) < 0.005


def _claim_a():
    from ..asymptotics import jones_wilson

    jw = jones_wilson()
    return f"A = {jw.A:.5f}", abs(jw.A - 0.20) < 0.005


def _claim_experiment_gammas():
    from ..lab import preset
    from ..lab.presets import PRESETS

    names = [n for n in PRESETS if n.startswith("experiment")]
    vals = [preset(n).gamma for n in names]
    targets = [1100, 970, 650]
    ok = len(vals) == 3 and all(abs(v / t - 1) < 0.03 for v, t in zip(vals, targets))
    return ", ".join(f"{v:.0f}" for v in vals), ok


def _claim_load_test():
    from ..lab.presets import PRESETS

    p = PRESETS["load-test"]
    eqs = [e for e in p.system.equilibria() if e.contact and e.stable]
    cap = max((e.force for e in eqs), default=0.0)
    need = p.load_force  # the 2.7 g load times the package's one STANDARD_GRAVITY
    return f"contacting capacity {cap * 1e3:.1f} mN vs load {need * 1e3:.1f} mN", cap > need


def _quick_9d(quick: bool) -> dict:
    from ..figures import QUICK_OPTIONS

    return dict(QUICK_OPTIONS["9d"]) if quick else {}


def _wait_units(quick: bool = False):
    from .lab import units_9d

    return list(units_9d(**_quick_9d(quick)).values())


def _claim_wait_test(quick: bool = False):
    """The adhesion test at its own Gamma (fig:WaitExpt): the model's t_hold(t_wait) from the 9d runs."""
    from .lab import data_9d

    d = data_9d(**_quick_9d(quick))
    tests = [("flat", r) for r in d.tests_flat] + [("approach", r) for r in d.tests_approach]
    short_drop = all(r.outcome == "detached" for _, r in tests if r.t_wait <= 4.0)
    held = sorted(r.t_wait for _, r in tests if r.outcome in ("held", "attached"))
    f15 = {k: r.force_at_lift for k, r in tests if r.t_wait == 15.0}
    first = f"first held: t_wait = {held[0]:g} s" if held else \
        f"none held up to t_wait = {max(r.t_wait for _, r in tests):g} s"  # the waits that ran
    text = (f"drops for t_wait ≤ 4 s: {'yes' if short_drop else 'no'}; {first} (experiment: ~10 s); "
            f"force at lift after 15 s {f15.get('flat', float('nan')) * 1e3:.1f} (flat start), "
            f"{f15.get('approach', float('nan')) * 1e3:.1f} (approach) mN < load {d.load * 1e3:.1f} mN")
    return text, short_drop


def _claim_peel_saving():
    from .._cache import compute
    from ..detachment import optimal_detachment

    opt = compute(optimal_detachment, 100.0, 5.0)
    pct = 100.0 * opt.saving_vs_yank
    return f"{pct:.1f} %", 3.0 <= pct <= 12.0


def _rate_ratio_units(quick: bool = False):
    from ..figures import QUICK_OPTIONS

    # rate 1 from the quick 14b runs; rate 100 stays on the full mesh in both modes (on the
    # quick 100-cell mesh the sharp model's neck closes during the fast pull)
    cells = QUICK_OPTIONS["14b"]["cells"] if quick else None
    return [dynamic_spec(100.0, 5.0, 1.0, cells), dynamic_spec(100.0, 5.0, 100.0)]


def _claim_rate_ratio(quick: bool = False):
    w1, w100 = (d.work for d in resolve(_rate_ratio_units(quick)))
    return f"W(100)/W(1) = {w100 / w1:.2f}", w100 / w1 > 2.0


def _claim_time_scale():
    from ..lab import preset

    t = preset("experiment-1").time_scale
    return f"t* = {t:.0f} s", 300 < t < 500


def _claim_exponential_decay():
    import numpy as np

    from ..dynamics import growth_rate, simulate
    from ..statics import equilibria

    eq = [e for e in equilibria(10.0, 5.0) if e.stable][0]
    sigma = growth_rate(eq)
    # the window 6..12 e-folds: later modes have decayed, the error is still far above tolerance
    run = simulate(10.0, 5.0, 12.0 / abs(sigma), times=np.linspace(6.0, 12.0, 9) / abs(sigma), rtol=1e-9,
                   atol=1e-14, film=0.0)  # the paper's sharp model
    err = np.abs(np.asarray(run.force)[1:] - eq.force)
    rate = np.polyfit(np.asarray(run.t)[1:], np.log(err), 1)[0]
    return f"fitted rate {rate:.6g} vs sigma {sigma:.6g}", bool(abs(rate / sigma - 1) < 0.01)


def _claim_tension_switch():
    from ..lab import preset

    system = preset("tension-change")
    before = [e for e in system.equilibria() if e.stable]
    after = [e for e in system.with_(tension=7.1).equilibria() if e.stable]
    ok = any(e.contact for e in before) and not any(e.contact for e in after)
    f_b = max(e.force for e in before) * 1e3
    f_a = max(e.force for e in after) * 1e3
    return f"contact at 2.5 N/m ({f_b:.1f} mN); none at 7.1 N/m ({f_a:.2f} mN)", ok


def _claim_bistable_experiments():
    from ..lab import preset

    counts = []
    for name in ("experiment-1", "experiment-2", "experiment-3"):
        stable = [e for e in preset(name).equilibria() if e.stable]
        counts.append(sum(1 for e in stable if e.contact) * 10 + sum(1 for e in stable if not e.contact))
    ok = all(c == 11 for c in counts)
    return "one contacting + one non-contacting stable state at h∞ = 0.75 mm in all three" if ok else str(counts), ok


CLAIMS = [
    Claim("Γ = 100: three equilibria at H∞ = 8 (one contacting), one contacting at H∞ = 5", "3 / 1",
          _claim_three_equilibria, ("3a", "3b")),
    Claim("With three equilibria the middle one is unstable (Maddocks)", "stable, unstable, stable",
          _claim_middle_unstable, ("3a", "3b")),
    Claim("Soft adhesion can be two orders of magnitude above the rigid force", "~100×", _claim_force_gain,
          ("2a",)),
    Claim("Jones-Wilson constant k", "1.21", _claim_k, ("jones-wilson", "11")),
    Claim("Similarity constant A = (2⁹k)^(−1/4)", "0.20", _claim_a, ("jones-wilson", "11")),
    Claim("Deformability of the three experiments", "1100, 970, 650", _claim_experiment_gammas, ("6",)),
    Claim("Load test: a contacting equilibrium holds 2.7 g at h∞ = 0.3 mm", "yes", _claim_load_test, ("9d",)),
    Claim("Adhesion test at its own Γ ≈ 1652 (film 44 nm): no wait ≤ 4 s holds 2.7 g", "drops for t_wait ≤ 4 s",
          _claim_wait_test, ("9d",), _wait_units, follows_quick=True),
    Claim("Experimental time scale t* = 12µL⁴/(γV cos θ)", "≈ 400 s", _claim_time_scale, ("6", "7", "9d")),
    Claim("Two stable states (bistability) for the experiments' parameters", "yes", _claim_bistable_experiments,
          ("6",)),
    Claim("Raising the tension 2.5 → 7.1 N/m at h∞ = 1.1 mm switches contact off", "yes", _claim_tension_switch,
          ("7",)),
    Claim("Non-contacting approach: exponential at the linear-stability rate (Γ = 10, H∞ = 5)", "slope σ",
          _claim_exponential_decay, ("9a",)),
    Claim("Peeling before yanking saves work of separation", "5-10 %", _claim_peel_saving, ("12", "13")),
    Claim("Dynamic yanking: work more than doubles between rate 1 and rate 100", "> 2", _claim_rate_ratio,
          ("14b",), _rate_ratio_units, follows_quick=True),
]
