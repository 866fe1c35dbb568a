"""``elastocap explore -o explorer.html``: the interactive explorer as one self-contained HTML file."""

from __future__ import annotations

import sys

from ._common import CodeDefault, resolve

#: accepted --rows-per-decade and --cells (the page's cost grows with both)
ROWS_RANGE, CELLS_RANGE = (2, 200), (20, 2000)
#: most worker processes accepted (the page has six expensive parts)
JOBS_MAX = 64


def register(sub) -> None:
    from ._common import bounded_int

    p = sub.add_parser("explore", help="write the interactive explorer (one offline HTML file)")
    p.add_argument(
        "-o",
        "--output",
        default=CodeDefault("elastocap.explorer.page:DEFAULT_OUTPUT"),
        help="output file (default: %(default)s)",
    )
    p.add_argument(
        "--rows-per-decade",
        type=bounded_int("rows-per-decade", *ROWS_RANGE),
        default=CodeDefault("elastocap.explorer.page:DEFAULT_ROWS_PER_DECADE"),
        help="tabulated deformabilities per decade of Gamma, %d..%d (default: %%(default)s)" % ROWS_RANGE,
    )
    p.add_argument(
        "--cells",
        type=bounded_int("cells", *CELLS_RANGE),
        default=CodeDefault("elastocap.explorer.page:DEFAULT_CELLS"),
        help="mesh cells of the precomputed dynamic runs, %d..%d (default: %%(default)s)" % CELLS_RANGE,
    )
    p.add_argument(
        "--jobs",
        type=bounded_int("jobs", 1, JOBS_MAX),
        default=None,
        metavar="N",
        help="worker processes for the tables and runs; with one, everything runs in this process (default: CPU count)",
    )
    p.set_defaults(func=run)


def run(args) -> int:
    import time

    from ..explorer import write_explorer
    from . import UsageError
    from ._common import check_writable

    args.output, args.rows_per_decade, args.cells = (
        resolve(v) for v in (args.output, args.rows_per_decade, args.cells)
    )
    if not args.output.lower().endswith((".html", ".htm")):
        raise UsageError(f"-o/--output must end in .html, got {args.output!r}")
    check_writable(args.output)
    t0 = time.perf_counter()

    def progress(stage):
        print(f"[{time.perf_counter() - t0:6.1f} s] {stage}", file=sys.stderr, flush=True)

    report = write_explorer(
        args.output, rows_per_decade=args.rows_per_decade, cells=args.cells, progress=progress, jobs=args.jobs
    )
    print(f"{report.path} ({report.bytes / 1e6:.2f} MB, {report.seconds['total']:.0f} s)")
    return 0
