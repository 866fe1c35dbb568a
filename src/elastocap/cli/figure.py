"""``elastocap figure NAME -o FILE``: one of the paper's theoretical figures."""

from __future__ import annotations

import os


def register(sub) -> None:
    from ..figures import FIGURES

    p = sub.add_parser("figure", help="draw one of the paper's figures (NAME: see 'elastocap figure --help')")
    p.add_argument("name", help="figure name: " + ", ".join(FIGURES))
    p.add_argument("-o", "--output", default=None, help="output file (.png, .pdf or .svg); default fig<NAME>.png")
    p.add_argument("--quick", action="store_true", help="coarser, faster rendering")
    p.add_argument("--dpi", type=int, default=200, help="resolution for PNG output (default: %(default)s)")
    p.set_defaults(func=run)


def run(args) -> int:
    from . import UsageError
    from ._common import check_writable
    from ..figures import FIGURES, save_figure

    if args.name not in FIGURES:
        raise UsageError(f"unknown figure {args.name!r}; allowed: {', '.join(FIGURES)}")
    out = args.output or f"fig{args.name}.png"
    ext = os.path.splitext(out)[1].lower()
    if ext not in (".png", ".pdf", ".svg"):
        raise UsageError(f"-o/--output must end in .png, .pdf or .svg, got {out!r}")
    check_writable(out)
    save_figure(args.name, out, quick=args.quick, dpi=args.dpi)
    print(out)
    return 0
