"""``elastocap paper -o OUTDIR [--quick]``: every theoretical figure and claim of the paper."""

from __future__ import annotations

import sys

EXIT_1 = "a figure was not produced or a claim not reproduced (listed on stderr and in index.html)"


def register(sub) -> None:
    p = sub.add_parser("paper", help="regenerate every figure of the paper and an index.html")
    p.add_argument("-o", "--output", default="paper", help="output directory (default: %(default)s)")
    p.add_argument("--quick", action="store_true", help="coarser meshes and fewer points")
    p.add_argument("--only", default=None, help="comma-separated subset of figure names")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..paper import reproduce
    from ..safe_write import check_output_dir

    check_output_dir(args.output, what="-o/--output")
    only = [s.strip() for s in args.only.split(",")] if args.only else None
    report = reproduce(args.output, quick=args.quick, figures=only, progress=sys.stderr.isatty())
    print(report.index)
    for name in report.failed:
        print(f"figure {name}: not produced (see index.html)", file=sys.stderr)
    for c in report.claims:
        if c.error:
            print(f"claim not computed: {c.text}", file=sys.stderr)
        elif c.ok is False:
            print(f"claim not reproduced: {c.text}", file=sys.stderr)
    return 0 if report.complete else 1
