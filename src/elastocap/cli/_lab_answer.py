"""The text answer of ``elastocap lab`` for a system at a gap (:class:`elastocap.lab.assessment.Assessment`).

Forces in mN, lengths in mm (heights in um), times in s, work in J; a value with a propagated
uncertainty is printed ``value +- sigma``.
"""

from __future__ import annotations

import math

__all__ = ["print_answer", "with_sigma"]


def with_sigma(value: float, sigma: float | None, scale: float, unit: str, digits: int = 4) -> str:
    """``"42.35 +- 0.85 mN"`` (``value`` and ``sigma`` in SI times ``scale``); without a sigma
    ``"42.35 mN"``, with a NaN sigma ``"42.35 mN (+- ?: a fold within the uncertainty)"``."""
    text = f"{value * scale:.{digits}g}"
    if sigma is None:
        return f"{text} {unit}"
    if not math.isfinite(sigma):
        return f"{text} {unit} (+- ?: a fold within the uncertainty)"
    return f"{text} +- {sigma * scale:.2g} {unit}"


def _sigma(answer, name):
    prop = answer.uncertainty
    return None if prop is None else prop.sigmas.get(name)


def _equilibria(answer) -> None:
    s = answer.system
    print(f"\nequilibria at h_inf = {s.gap * 1e3:.4g} mm, T = {s.tension:.4g} N/m:")
    if not answer.equilibria:
        print("  none: the drop floods the clamp (R_M >= 1)")
        return
    head = f"  {'#':>2} {'state':<12} {'stability':<9} {'force [mN]':>20} {'r_m [mm]':>9} {'c [mm]':>8} {'h_m [um]':>9}"
    print(head + "\n  " + "-" * (len(head) - 2))
    for i, e in enumerate(answer.equilibria, 1):
        state = "contact" if e.contact else "non-contact"
        force = with_sigma(e.force, _sigma(answer, f"force[{i}]"), 1e3, "").strip()
        print(
            f"  {i:>2} {state:<12} {'stable' if e.stable else 'unstable':<9} {force:>20} "
            f"{e.r_m * 1e3:>9.4g} {e.c * 1e3:>8.4g} {e.h_m * 1e6:>9.4g}"
        )


def _verdict(answer) -> None:
    s = answer.system
    stable = [e for e in answer.equilibria if e.stable]
    load = answer.load
    if not stable:
        flood = answer.thresholds["flooding"]
        print(
            f"\nwill it hold? no: at {s.gap * 1e3:.4g} mm no equilibrium holds the drop inside the clamp "
            f"(the statics flood below {flood * 1e3:.4g} mm at this tension); above that gap a stable state "
            f"holds with at most {answer.capacity.force * 1e3:.4g} mN, the static capacity"
        )
        return
    e = stable[-1]
    state = "contacting" if e.contact else "non-contacting"
    k = next(i for i, x in enumerate(answer.equilibria, 1) if x is e)
    what = f"the stable {state} state pulls with {with_sigma(e.force, _sigma(answer, f'force[{k}]'), 1e3, 'mN')}"
    if load is None:
        print(f"\nwill it hold? yes: {what}")
    elif e.force >= load:
        print(f"\nwill it hold the load of {load * 1e3:.4g} mN? yes: {what} ({e.force / load:.3g} times the load)")
    else:
        print(f"\nwill it hold the load of {load * 1e3:.4g} mN? no: {what} ({e.force / load:.3g} times the load)")
    if len(stable) > 1:
        print(f"  (bistable: the other stable state pulls with {stable[0].force * 1e3:.4g} mN)")


def _thresholds(answer) -> None:
    s = answer.system
    th = answer.thresholds
    parts = [f"flooding below {with_sigma(th['flooding'], _sigma(answer, 'gap_flooding'), 1e3, 'mm')}"]
    if th.get("contact_onset") is not None:
        parts.append(
            f"contact onset at {with_sigma(th['contact_onset'], _sigma(answer, 'gap_contact_onset'), 1e3, 'mm')}"
        )
    for key, gap in th.items():
        if key.endswith("fold") or key.endswith("'"):
            name = "gap_" + key.replace("'", "")
            parts.append(f"{key.replace('_', ' ')} at {with_sigma(gap, _sigma(answer, name), 1e3, 'mm')}")
    print(f"\ngaps at T = {s.tension:.4g} N/m: " + ", ".join(parts))
    cap = answer.capacity
    where = (
        "approached as the gap closes to " if not cap.attained else "at "
    ) + f"{cap.gap * 1e3:.4g} mm ({cap.where})"
    print(
        f"static capacity (largest force of a stable state at this tension): "
        f"{with_sigma(cap.force, _sigma(answer, 'capacity'), 1e3, 'mN')}, {where}"
    )


def _approach(answer) -> None:
    a = answer.approach
    s = answer.system
    if a is None:
        return
    if a.reason:
        print(f"\napproach (dynamics): not run: {a.reason}")
        return
    print(
        f"\napproach (dynamics from the flat start at {s.gap * 1e3:.4g} mm; {a.physics}, {a.cells} cells, "
        f"run to {a.t_end:.4g} s, status {a.status}):"
    )
    if a.target_force is None:
        print(
            f"  no static state to approach: at {a.t_end:.4g} s the force is {a.final_force * 1e3:.4g} mN and "
            f"the meniscus at r_M = {a.final_radius * 1e3:.4g} mm of the clamp's {s.radius * 1e3:.4g} mm"
            + (f" ({a.message})" if a.status != "completed" else "")
        )
    else:
        parts = [
            f"{int(round(100 * f))} % at " + (f"{t:.4g} s" if t is not None else "- (not within the run)")
            for f, t in a.times.items()
        ]
        print(f"  the force reaches {a.target_force * 1e3:.4g} mN ({a.target_state}): " + "; ".join(parts))
        if any(t is None for t in a.times.values()):
            print(f"  (at the end of the run, {a.t_end:.4g} s, the force is {a.final_force * 1e3:.4g} mN)")
    if answer.load is not None:
        t = a.load_time
        print(
            f"  the load of {answer.load * 1e3:.4g} mN is reached "
            + (f"at {t:.4g} s" if t is not None else "not within the run")
        )


def _detachment(answer) -> None:
    d = answer.detachment
    if d is None:
        return
    scale = d["energy_scale_J"]
    print(f"\ndetachment (quasi-static work of separation eq:Wadh; gamma_s cos(theta) L^2 = {scale:.4g} J):")
    if not d["strategies"]:
        print(f"  {d['note']}")
        return
    for row in d["strategies"]:
        extra = ""
        if row["strategy"] == "optimal":
            extra = (
                f"  ({100 * row['saving_vs_yank']:.3g} % less than yank: raise the tension to "
                f"{row['peel_to_tension_N_per_m']:.4g} N/m, then pull)"
            )
        elif answer.detachment["start"] == "contact":
            extra = "  (pull off at fixed tension)"
        print(f"  {row['strategy']:<8} {row['work_J']:.4g} J{extra}")


def print_answer(answer) -> None:
    """Print everything of ``answer`` (module docstring)."""
    _equilibria(answer)
    _verdict(answer)
    _thresholds(answer)
    _approach(answer)
    _detachment(answer)
