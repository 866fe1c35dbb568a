"""``elastocap figure NAME -o FILE``: one of the paper's theoretical figures."""

from __future__ import annotations

import os

from ._common import bounded_int


def register(sub) -> None:
    from ..figures.registry import FIGURES
    from ..figures.render import MAX_DPI, MIN_DPI

    p = sub.add_parser("figure", help="draw one of the paper's figures (NAME: see 'elastocap figure --help')")
    p.add_argument("name", help="figure name: " + ", ".join(FIGURES))
    p.add_argument("-o", "--output", default=None, help="output file (.png, .pdf or .svg); default fig<NAME>.png")
    p.add_argument("--quick", action="store_true", help="coarser, faster rendering")
    p.add_argument(
        "--dpi",
        type=bounded_int("dpi", MIN_DPI, MAX_DPI),
        default=200,
        help=f"resolution for PNG output, {MIN_DPI}..{MAX_DPI} (default: %(default)s)",
    )
    p.set_defaults(func=run)


def run(args) -> int:
    from ..figures.registry import FIGURES
    from ..figures.render import FORMATS, save_figure
    from . import UsageError
    from ._common import check_writable

    if args.name not in FIGURES:
        raise UsageError(f"unknown figure {args.name!r}; allowed: {', '.join(FIGURES)}")
    out = args.output if args.output is not None else f"fig{args.name}.png"
    ext = os.path.splitext(out)[1].lower()
    if ext[1:] not in FORMATS:
        raise UsageError(f"-o/--output must end in {', '.join('.' + f for f in FORMATS)}, got {out!r}")
    check_writable(out)
    save_figure(args.name, out, quick=args.quick, dpi=args.dpi)
    print(out)
    return 0
