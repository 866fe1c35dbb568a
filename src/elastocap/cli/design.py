"""``elastocap design``: the drop volume, tension and gap that hold a load within a wait, and their cost.

Exit status 0 also for an infeasible request: the answer is complete and says which constraint
binds ("status: infeasible"; ``"status"`` in ``--json``).
"""

from __future__ import annotations

from ._common import bounded_int, check_writable, print_json

EPILOG = """\
The system: the paper's load test (--preset load-test: the light mineral oil, the PVS sheet, L = 15 mm)
unless a preset, materials (--liquid, --sheet) or fields (--radius, --surface-tension, ...) are given.
The settings vary over the ranges --volume, --tension, --gap (LO..HI, e.g. 1uL..20uL, or one value to
fix it).  A setting holds the load if the weakest stable state at its gap pulls with at least
--margin times the load (statics, scanned on a grid); for the candidates on the front of the static
trade-off the dynamics from the flat start give the wait until the force reaches the load (run for
--max-wait), and the detachment gives the release work of the optimal strategy in J.  The table is
every examined setting; '*' marks the Pareto set (force, wait, release work) of the feasible ones,
and the recommended setting is the Pareto one with the least release work, with the 'elastocap lab'
command that confirms it.  An infeasible request is a complete answer (exit status 0): it names the
constraint that binds and the best value reached.  The method: the docstring of elastocap.lab.designer
and the guide chapter docs/design.md.
"""


def register(sub) -> None:
    import argparse

    from ..lab.parameters import FIELDS
    from ._system_options import add_system_options

    p = sub.add_parser(
        "design",
        help="settings (volume, tension, gap) that hold a load within a wait",
        description="Design an adhesive: the drop volume, tension and gap that hold a load "
        "with a margin within a wait, and the work to release it.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--load", required=True, help="the load to hold: a force or a mass, e.g. 26.5mN or 2.7g")
    p.add_argument(
        "--max-wait",
        required=True,
        metavar="TIME",
        help="the longest wait from the flat start until the load is held, e.g. 30s",
    )
    p.add_argument("--volume", metavar="RANGE", help="drop volume range, e.g. 1uL..20uL (default), or one value")
    p.add_argument("--tension", metavar="RANGE", help="tension range, e.g. 0.5..10N/m (default), or one value")
    p.add_argument("--gap", metavar="RANGE", help="clamp height range, e.g. 0.1..2mm (default), or one value")
    p.add_argument("--max-release-work", metavar="WORK", help="the largest acceptable release work, e.g. 20uJ")
    p.add_argument("--margin", default="1.25", help="static force over load required (default: %(default)s)")
    p.add_argument(
        "--candidates",
        type=bounded_int("candidates", 1, 200),
        default=12,
        help="settings examined by the dynamics and the detachment (default: %(default)s)",
    )
    p.add_argument(
        "--cells",
        type=bounded_int("cells", 10, 20_000),
        help="mesh cells of the dynamics runs (default: the dynamics' default mesh)",
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of tables")
    p.add_argument(
        "-o", "--output", metavar="FIG", help="write the figure of the scan and the trade-off (.png/.pdf/.svg)"
    )
    add_system_options(p, fields=tuple(k for k in FIELDS if k not in ("volume", "tension", "gap")))
    p.set_defaults(func=run)


def _check_figure_path(path: str, option: str) -> None:
    """A figure path with a known format that can be written, before any computation (exit 2)."""
    import os

    from . import UsageError

    if os.path.splitext(path)[1].lower() not in (".png", ".pdf", ".svg"):
        raise UsageError(f"{option} must end in .png, .pdf or .svg, got {path!r}")
    check_writable(path, option)


def _option_error(message: str):
    from . import UsageError
    from ._system_options import in_option_names

    text = in_option_names(message.rstrip("."))
    for key in ("max_wait", "max_release_work", "load", "margin", "volume", "tension", "gap"):
        text = text.replace(f"`{key}`", "--" + key.replace("_", "-"))
    return UsageError(f"design: {text}")


def _inputs(args) -> dict:
    """Every option read and checked before any computation (UsageError naming the option)."""
    from ..lab.adhesion import _load_newtons
    from ..lab.designer import parse_range
    from ..lab.units import to_si
    from ._system_options import system_changes

    try:
        out = {"load": _load_newtons(args.load), "max_wait": to_si("max_wait", args.max_wait, "time", positive=True)}
        if args.max_release_work is not None:
            out["max_release_work"] = to_si("max_release_work", args.max_release_work, "energy", positive=True)
        for key in ("volume", "tension", "gap"):
            if getattr(args, key) is not None:
                out[key] = parse_range(key, getattr(args, key))
        try:
            out["margin"] = float(args.margin)
        except ValueError:
            raise ValueError(f"`margin` must be a number >= 1, got {args.margin!r}.") from None
    except ValueError as exc:
        raise _option_error(str(exc)) from None
    out["fields"] = {k: v for k, v in system_changes(args).items() if k not in ("volume", "tension", "gap")}
    return out


def _base(args, fields):
    from ..lab.materials import build_system
    from ..lab.units import Q_

    if not (args.preset or args.liquid or args.sheet or fields):
        args.preset = "load-test"
    placeholder = {"volume": Q_(10.0, "uL"), "tension": Q_(1.0, "N/m"), "gap": Q_(1.0, "mm")}
    try:
        system = build_system(
            preset=args.preset,
            liquid=args.liquid,
            sheet=args.sheet,
            **{**({} if args.preset else placeholder), **fields},
        )
    except ValueError as exc:
        raise _option_error(str(exc)) from None
    from ._system_options import check_support

    return check_support(system, args, what="design")


def run(args) -> int:
    from ..lab.designer import design

    inputs = _inputs(args)
    if args.output is not None:
        _check_figure_path(args.output, "-o/--output")
    base = _base(args, inputs.pop("fields"))
    try:
        answer = design(inputs.pop("load"), base=base, candidates=args.candidates, cells=args.cells, **inputs)
    except ValueError as exc:
        raise _option_error(str(exc)) from None
    if args.output is not None:
        from ..lab.design_figure import save_design_figure

        save_design_figure(answer, args.output)
    if args.json:
        print_json(answer.as_dict())
        return 0
    _print(answer, args.output)
    return 0


def _print(answer, figure) -> None:
    b = answer.base
    r = answer.ranges
    print(
        f"design for a load of {answer.load * 1e3:.4g} mN (margin {answer.margin:g}: a static force of at least "
        f"{answer.margin * answer.load * 1e3:.4g} mN), held within {answer.max_wait:.4g} s"
        + (f", released with at most {answer.max_release_work:.4g} J" if answer.max_release_work else "")
    )
    print(
        f"system: gamma_s = {b.surface_tension * 1e3:.4g} mN/m, theta = {b.contact_angle * 57.29577951308232:.4g} deg, "
        f"L = {b.radius * 1e3:.4g} mm, mu = {b.viscosity:.4g} Pa s, {b.sheet_model}; V {r['volume'][0] * 1e9:.3g}.."
        f"{r['volume'][1] * 1e9:.3g} uL, T {r['tension'][0]:.3g}..{r['tension'][1]:.3g} N/m, h_inf "
        f"{r['gap'][0] * 1e3:.3g}..{r['gap'][1] * 1e3:.3g} mm"
    )
    print(
        f"capacity scan (statics): {answer.scanned} settings, {answer.held} hold the load with the margin; "
        f"{len(answer.settings)} examined by the dynamics (flat start, run for {answer.max_wait:.4g} s) and the "
        "detachment"
    )
    head = (
        f"   {'V [uL]':>7} {'T [N/m]':>8} {'h [mm]':>7} {'force [mN]':>10} {'x load':>6} {'state':<11} "
        f"{'wait [s]':>9} {'release [J]':>11}  fails, warnings"
    )
    print("\n" + head + "\n   " + "-" * (len(head) - 3))
    for s in sorted(answer.settings, key=lambda s: (not s.pareto, not s.feasible, s.release_work or 0.0)):
        wait = f"{s.wait:.4g}" if s.wait is not None else f">{answer.max_wait:.4g}"
        work = f"{s.release_work:.4g}" if s.release_work is not None else "-"
        print(
            f" {'*' if s.pareto else ' '} {s.volume * 1e9:>7.4g} {s.tension:>8.4g} {s.gap * 1e3:>7.4g} "
            f"{s.force * 1e3:>10.4g} {s.margin:>6.3g} {s.state:<11} {wait:>9} {work:>11}  "
            + ", ".join((*s.fails, *(["validity warning"] if s.warnings else [])))
        )
    print(f"\nstatus: {answer.status}")
    if answer.recommended is None:
        print(f"binding constraint: {answer.binding}")
    else:
        s = answer.recommended
        print(
            f"recommended (the Pareto setting with the least release work, {s.release_strategy} strategy): "
            f"V = {s.volume * 1e9:.4g} uL, T = {s.tension:.4g} N/m, h_inf = {s.gap * 1e3:.4g} mm: "
            f"{s.force * 1e3:.4g} mN static, the load held after {s.wait:.4g} s, released with {s.release_work:.4g} J"
        )
        for w in s.warnings:
            print(f"warning (recommended setting): {w}")
        print(f"confirm: elastocap lab {_base_options(answer)}{answer.lab_command()}")
    if figure:
        print(f"wrote {figure}")


def _base_options(answer) -> str:
    """``elastocap lab`` options of the base system's fixed fields (every field, SI units)."""
    b = answer.base
    parts = [
        f"--surface-tension {b.surface_tension:.10g}N/m",
        f"--contact-angle {b.contact_angle:.10g}rad",
        f"--radius {b.radius:.10g}m",
        f"--viscosity {b.viscosity:.10g}Pa.s",
    ]
    for key, unit in (
        ("youngs_modulus", "Pa"),
        ("thickness", "m"),
        ("adhesion_energy", "J/m^2"),
        ("film_thickness", "m"),
    ):
        if getattr(b, key) is not None:
            parts.append(f"--{key.replace('_', '-')} {getattr(b, key):.10g}{unit}")
    if b.youngs_modulus is not None:
        parts.append(f"--poisson-ratio {b.poisson_ratio:g}")
    if b.sheet_model != "membrane":
        parts.append(f"--sheet-model {b.sheet_model}")
    if b.edge != "clamped":
        parts.append(f"--edge {b.edge}")
    return " ".join(parts) + " "
