"""``elastocap paper -o OUTDIR [--quick] [--only NAMES] [--jobs N] [--no-explorer]``: every figure and claim."""

from __future__ import annotations

import argparse
import sys

EXIT_1 = "a figure was not produced or a claim not reproduced (listed on stderr and in index.html)"


def register(sub) -> None:
    from ..sweep.limits import MAX_LOCAL_WORKERS as MAX_JOBS  # that of _parallel, read cheaply
    from ._common import bounded_int

    p = sub.add_parser("paper", help="regenerate every figure of the paper and an index.html")
    p.add_argument("-o", "--output", default="paper", help="output directory (default: %(default)s)")
    p.add_argument("--quick", action="store_true", help="coarser meshes and fewer points")
    p.add_argument(
        "--only", default=None, help="comma-separated subset of figure names: only their runs and claims are computed"
    )
    p.add_argument(
        "--jobs",
        type=bounded_int("jobs", 1, MAX_JOBS),
        default=None,
        metavar="N",
        help=f"worker processes, 1 to {MAX_JOBS} and never more than tasks; with one, everything "
        "runs in this process (default: CPU count)",
    )
    p.add_argument(
        "--explorer",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="also write the interactive explorer.html (default: when every figure is drawn)",
    )
    p.set_defaults(func=run)


def run(args) -> int:
    from ..figures.registry import FIGURES
    from ..paper import reproduce
    from ..safe_write import check_output_dir
    from . import UsageError

    check_output_dir(args.output, what="-o/--output")
    only = [s.strip() for s in args.only.split(",") if s.strip()] if args.only else None
    names = list(FIGURES)
    if args.only is not None and not only:
        raise UsageError("--only: give at least one figure name")
    unknown = [n for n in only or () if n not in names]
    if unknown:
        raise UsageError(f"--only: unknown figure {unknown[0]!r}; allowed: {', '.join(names)}")
    report = reproduce(args.output, quick=args.quick, figures=only, jobs=args.jobs, explorer=args.explorer)
    print(report.index)
    for name in report.failed:
        print(f"figure {name}: not produced (see index.html)", file=sys.stderr)
    for c in report.claims:
        if c.error:
            print(f"claim not computed: {c.text}", file=sys.stderr)
        elif c.ok is False and c.finding:
            print(f"finding, disagreement with the experiment (not an exit status): {c.text}", file=sys.stderr)
        elif c.ok is False:
            print(f"claim not reproduced: {c.text}", file=sys.stderr)
    if report.explorer_error:
        print(f"explorer not written: {report.explorer_error}", file=sys.stderr)
    return 0 if report.complete else 1
