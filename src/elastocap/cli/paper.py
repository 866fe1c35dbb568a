"""``elastocap paper -o OUTDIR [--quick]``: every theoretical figure and claim of the paper."""

from __future__ import annotations

import sys


def register(sub) -> None:
    p = sub.add_parser("paper", help="regenerate every figure of the paper and an index.html")
    p.add_argument("-o", "--output", default="paper", help="output directory (default: %(default)s)")
    p.add_argument("--quick", action="store_true", help="coarser meshes and fewer points")
    p.add_argument("--only", default=None, help="comma-separated subset of figure names")
    p.set_defaults(func=run)


def run(args) -> int:
    import os

    from . import UsageError
    from ..paper import reproduce

    parent = os.path.dirname(os.path.abspath(args.output)) or "."
    if not os.path.isdir(parent) or not os.access(parent, os.W_OK):
        raise UsageError(f"-o/--output: cannot create {args.output!r}")
    only = [s.strip() for s in args.only.split(",")] if args.only else None
    report = reproduce(args.output, quick=args.quick, figures=only, progress=sys.stderr.isatty())
    print(report.index)
    for name in report.failed:
        print(f"figure {name}: not produced (see index.html)", file=sys.stderr)
    bad = [c.text for c in report.claims if c.error or c.ok is False]
    for text in bad:
        print(f"claim not reproduced: {text}", file=sys.stderr)
    return 0
