"""``elastocap equilibria``: all static equilibria at one (Gamma, H_inf), optionally with adhesion W
and bending stiffness beta."""

from __future__ import annotations

from ._common import CodeDefault, nonnegative_float, positive_float, print_json, resolve
from ._physics import add_sheet_options, sheet_shorthands


def register(sub) -> None:
    p = sub.add_parser("equilibria", help="all static equilibria at (Gamma, H_inf)")
    p.add_argument("--gamma", type=positive_float("gamma"), required=True, help="deformability Gamma > 0")
    p.add_argument("--hinf", type=positive_float("hinf"), required=True, help="clamp height H_inf > 0")
    p.add_argument(
        "--adhesion",
        type=nonnegative_float("adhesion"),
        default=CodeDefault("elastocap.params:PAPER_ADHESION"),
        help="solid-solid work of adhesion W = w/(gamma cos theta) >= 0; 0 is the paper's model (default: %(default)s)",
    )
    add_sheet_options(p)
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..physics import physics_from
    from ..statics import equilibria, flood_reason, rigid_force

    args.adhesion = resolve(args.adhesion)
    physics = physics_from(None, adhesion=args.adhesion, **sheet_shorthands(args)).statics
    eqs = equilibria(args.gamma, args.hinf, physics=physics)
    if args.json:
        print_json(
            {
                "gamma": args.gamma,
                "hinf": args.hinf,
                "adhesion": args.adhesion,
                "bending": physics.bending,
                "edge": physics.edge,
                "rigid_force": rigid_force(args.hinf),
                "flooded": not eqs,
                "equilibria": [e.as_dict() for e in eqs],
            }
        )
        return 0
    extra = (f", W = {args.adhesion:g}" if args.adhesion else "") + (
        f", beta = {physics.bending:g} ({physics.edge})" if physics.bending else ""
    )
    print(
        f"Gamma = {args.gamma:g}, H_inf = {args.hinf:g}{extra}; rigid-plate force 2/H_inf^2 = "
        f"{rigid_force(args.hinf):.6g}"
    )
    if not eqs:
        print(f"flooded: {flood_reason(args.gamma, args.hinf, physics=physics)}")
        return 0
    head = f"{'#':>2} {'state':<12} {'stability':<9} {'R_M':>10} {'H_M':>10} {'C':>10} {'F':>12} {'F/F_rigid':>10} {'U':>12}"
    print(head)
    print("-" * len(head))
    for i, e in enumerate(eqs, 1):
        state = "contact" if e.contact else "non-contact"
        stab = "stable" if e.stable else "unstable"
        ratio = e.force / rigid_force(args.hinf)
        print(
            f"{i:>2} {state:<12} {stab:<9} {e.r_m:>10.6g} {e.h_m:>10.6g} {e.c:>10.6g} {e.force:>12.6g} {ratio:>10.4g} {e.energy:>12.6g}"
        )
    return 0
