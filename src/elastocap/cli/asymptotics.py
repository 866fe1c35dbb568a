"""``elastocap asymptotics``: Jones-Wilson constants and the late-time dimple law at a point."""

from __future__ import annotations

from ._common import positive_float, print_json

POINT_KEYS = (
    "gamma",
    "hinf",
    "r_m",
    "h_m",
    "c",
    "force_inf",
    "suction",
    "v_coef",
    "h0_coef",
    "hmin_coef",
    "width_coef",
    "d_r_m",
    "d_h_m",
    "d_c",
    "f1",
)


def register(sub) -> None:
    p = sub.add_parser(
        "asymptotics",
        help="Jones-Wilson constants k, A, alpha, beta; with --gamma/--hinf the t^(-1/4) dimple law",
    )
    p.add_argument(
        "--gamma",
        type=positive_float("gamma"),
        default=None,
        help="deformability Gamma > 0 (with --hinf: a contacting point)",
    )
    p.add_argument("--hinf", type=positive_float("hinf"), default=None, help="clamp height H_inf > 0")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=run)


def run(args) -> int:
    from . import UsageError

    if (args.gamma is None) != (args.hinf is None):
        raise UsageError("--gamma and --hinf must be given together (or neither)")
    from ..asymptotics import dimple_prediction, jones_wilson

    jw = jones_wilson()
    consts = {
        "k": jw.k,
        "A": jw.A,
        "alpha": jw.alpha,
        "beta": jw.beta,
        "g_min": jw.g_min,
        "c_left": jw.c_left,
        "b_right": jw.b_right,
        "d_right": jw.d_right,
    }
    point = None
    if args.gamma is not None:
        p = dimple_prediction(args.gamma, args.hinf)
        point = {k: getattr(p, k) for k in POINT_KEYS}
    if args.json:
        print_json({"jones_wilson": consts, **({"dimple": point} if point else {})})
        return 0
    print("Jones-Wilson neck solution g^3 g''' = 1, g' -> -1 (z -> -inf), g'' -> k (z -> +inf)")
    for name, desc in [
        ("k", "far-right curvature"),
        ("A", "(2^9 k)^(-1/4)"),
        ("alpha", "1/(2^7 A^2)"),
        ("beta", "1/(2^8 A^3)"),
        ("g_min", "minimum of g (at z = 0)"),
        ("c_left", "g ~ -z + c - log(-z)/2 as z -> -inf"),
    ]:
        print(f"  {name:<8} {consts[name]:>16.10f}   {desc}")
    if point:
        print(f"\nDimple drainage at Gamma = {args.gamma:g}, H_inf = {args.hinf:g} (stable contacting equilibrium)")
        rows = [
            ("R_M, H_M, C", f"{p.r_m:.8g}, {p.h_m:.8g}, {p.c:.8g}"),
            ("F_inf", f"{p.force_inf:.10g}"),
            ("Pi = 2/H_M", f"{p.suction:.10g}"),
            ("V_dimple", f"{p.v_coef:.6e} t^(-1/4)"),
            ("H(0,t)", f"{p.h0_coef:.6e} t^(-1/4)"),
            ("H_min", f"{p.hmin_coef:.6e} t^(-1/2)"),
            ("neck width", f"{p.width_coef:.6e} t^(-1/4)"),
            ("delta R_M", f"{p.d_r_m:+.6e} t^(-1/4)"),
            ("delta H_M", f"{p.d_h_m:+.6e} t^(-1/4)"),
            ("delta C", f"{p.d_c:+.6e} t^(-1/4)"),
            ("F", f"F_inf - {p.f1:.6e} t^(-1/4)"),
        ]
        for name, val in rows:
            print(f"  {name:<12} {val}")
    return 0
