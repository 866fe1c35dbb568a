"""``elastocap detach``: the work of separation ``eq:Wadh`` of one detachment strategy, optionally
with adhesion W and bending stiffness beta."""

from __future__ import annotations

import math

from ._common import CodeDefault, finite_float, nonnegative_float, positive_float, print_json, resolve
from ._physics import add_sheet_options, sheet_shorthands

EXIT_1 = "the membrane did not detach (the path ended attached or flooded; the dynamic pull failed or did not converge)"
STRATEGIES = ("yank", "peel", "optimal", "dynamic")
#: path pieces whose varied parameter changes by less than this (relative) are not printed:
#: e.g. the optimal peel ends a hair past the contact-loss fold (``PLATEAU_STEP``), leaving a
#: piece of ~1e-8 relative after the snap
PIECE_PRINT_RTOL = 1e-6
PART_LABELS = {
    "before_snap": "before the snap",
    "lost_in_snap": "lost in the snap (not work)",
    "after_snap": "after the snap",
    "dynamic_to_h_star": "dynamic, H_inf0 to H*",
    "quasi_static_tail": "quasi-static, H* to inf",
}


def register(sub) -> None:
    p = sub.add_parser("detach", help="work of separation: yank, peel-then-yank, optimal or dynamic yank")
    p.add_argument("--gamma", type=positive_float("gamma"), required=True, help="deformability Gamma > 0")
    p.add_argument(
        "--hinf",
        type=positive_float("hinf"),
        required=True,
        help="initial clamp height H_inf (a stable contacting state)",
    )
    p.add_argument("--strategy", choices=STRATEGIES, default="yank", help="detachment strategy (default: %(default)s)")
    p.add_argument(
        "--delta-gamma",
        type=finite_float("delta-gamma"),
        default=None,
        help="peel: decrease of Gamma before the pull, 0 <= D < Gamma",
    )
    p.add_argument(
        "--rate",
        type=positive_float("rate"),
        default=None,
        help="dynamic: pulling rate dH_inf/dt > 0 (at least 39 H_inf / 1e+14: the pull must fit in t <= 1e+14)",
    )
    p.add_argument(
        "--adhesion",
        type=nonnegative_float("adhesion"),
        default=CodeDefault("elastocap.params:PAPER_ADHESION"),
        help="solid-solid work of adhesion W = w/(gamma cos theta) >= 0; 0 is the paper's model (default: %(default)s)",
    )
    add_sheet_options(p)
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=run)


def _compute(args):
    from . import UsageError

    if args.strategy != "peel" and args.delta_gamma is not None:
        raise UsageError("--delta-gamma is only used with --strategy peel")
    if args.strategy != "dynamic" and args.rate is not None:
        raise UsageError("--rate is only used with --strategy dynamic")
    from ..physics import Physics, physics_from

    physics = physics_from(None, adhesion=resolve(args.adhesion), **sheet_shorthands(args))
    kw = {} if physics == Physics() else {"physics": physics}  # the paper's calls as they were
    if args.strategy == "yank":
        from ..detachment import yank

        return yank(args.gamma, args.hinf, **kw)
    if args.strategy == "peel":
        from ..detachment import peel_then_yank

        if args.delta_gamma is None:
            raise UsageError("--strategy peel needs --delta-gamma D with 0 <= D < Gamma")
        return peel_then_yank(args.gamma, args.hinf, args.delta_gamma, **kw)
    if args.strategy == "optimal":
        from ..detachment import optimal_detachment

        return optimal_detachment(args.gamma, args.hinf, **kw)
    if args.rate is None:
        raise UsageError("--strategy dynamic needs --rate R > 0")
    try:
        from ..detachment.dynamic import dynamic_yank
    except ImportError as exc:  # pragma: no cover - the dynamics package is missing
        raise UsageError(f"--strategy dynamic is unavailable: {exc}") from None
    return dynamic_yank(args.gamma, args.hinf, args.rate, **kw)


def run(args) -> int:
    res = _compute(args)
    d = res.as_dict()
    rc = 0 if d.get("status") == "detached" else 1
    if args.json:
        print_json(d)
        return rc
    print(f"strategy {d['strategy']}: Gamma = {args.gamma:g}, H_inf = {args.hinf:g}{_sheet(d.get('physics'))}")
    print(f"  work of separation W_sep    {d['work']:.8g}   (units of gamma cos(theta) L^2)")
    for key, value in d.get("parts", {}).items():
        print(f"  {PART_LABELS.get(key, key):<28}{value:.8g}")
    if d.get("saving_vs_yank") is not None and d["strategy"] != "yank":
        print(f"  saving vs yank              {100 * d['saving_vs_yank']:.4g} %  (yank W_sep = {d['yank_work']:.8g})")
    if "delta_gamma" in d and d["strategy"] in ("peel", "optimal"):
        print(f"  delta Gamma                 {d['delta_gamma']:.8g}")
    if "contact_loss" in d:
        cl = d["contact_loss"]
        print(f"  contact lost at Gamma       {cl['gamma']:.8g} ({cl['kind']})")
    for key in ("rate", "h_star", "force_error", "work_error", "peak_force", "peak_hinf", "status", "message"):
        if key in d and d[key] not in ("", None) and not isinstance(d[key], (dict, list)):
            val = f"{d[key]:.8g}" if isinstance(d[key], float) else d[key]
            print(f"  {key:<28}{val}")
    path = d.get("path")
    if isinstance(path, dict) and path.get("pieces") is not None:
        print("  path (continuous pieces, then snaps):")
        print(
            f"    {'seg':>3} {'vary':<5} {'Gamma':>10} {'H_inf':>10} -> {'Gamma':>10} {'H_inf':>10} {'dU':>12} contact"
        )
        shown = [p for p in path["pieces"] if _span(p) > PIECE_PRINT_RTOL]
        for p in shown:
            c = f"{'yes' if p['contact_start'] else 'no'}->{'yes' if p['contact_end'] else 'no'}"
            print(
                f"    {p['segment']:>3} {p['variable']:<5} {p['gamma_start']:>10.6g} {p['hinf_start']:>10.6g} -> "
                f"{p['gamma_end']:>10.6g} {p['hinf_end']:>10.6g} {p['work']:>12.6g} {c}"
            )
        for s in path["snaps"]:
            print(
                f"    snap at Gamma = {s['gamma']:.6g}, H_inf = {s['hinf']:.6g} ({s['fold']} fold): "
                f"U {s['u_before']:.6g} -> {s['u_after']:.6g}, lost {s['loss']:.6g}"
            )
        hidden = len(path["pieces"]) - len(shown)
        if hidden:
            print(
                f"    ({hidden} piece{'s' if hidden > 1 else ''} shorter than {PIECE_PRINT_RTOL:g} "
                "relative not shown; --json lists every piece)"
            )
    return rc


def _sheet(physics) -> str:
    """``"; adhesion W, bending B (edge)"`` for a result's physics dict beyond the membrane without adhesion."""
    if not physics:
        return ""
    parts = [f"adhesion {physics['adhesion']:g}"] if physics["adhesion"] else []
    if physics["bending"]:
        pinned = physics["edge"] == "pinned"
        parts.append(
            f"bending {physics['bending']:g} ({physics['edge']}"
            + (f", nu = {physics['poisson_ratio']:g})" if pinned else ")")
        )
    return "; " + ", ".join(parts) if parts else ""


def _span(piece) -> float:
    """Relative change of the varied parameter along a path piece (inf for H_inf -> inf)."""
    key = piece["variable"]
    a, b = piece[f"{key}_start"], piece[f"{key}_end"]
    if a == b:
        return 0.0
    return abs(b - a) / max(abs(a), abs(b)) if math.isfinite(b) and math.isfinite(a) else math.inf
