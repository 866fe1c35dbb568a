"""``elastocap explore -o explorer.html``: the interactive explorer as one self-contained HTML file."""

from __future__ import annotations

import sys

from ._common import CodeDefault, resolve


def register(sub) -> None:
    p = sub.add_parser("explore", help="write the interactive explorer (one offline HTML file)")
    p.add_argument("-o", "--output", default=CodeDefault("elastocap.explorer.page:DEFAULT_OUTPUT"),
                   help="output file (default: %(default)s)")
    p.add_argument("--rows-per-decade", type=int,
                   default=CodeDefault("elastocap.explorer.page:DEFAULT_ROWS_PER_DECADE"),
                   help="tabulated deformabilities per decade of Gamma (default: %(default)s)")
    p.add_argument("--cells", type=int, default=CodeDefault("elastocap.explorer.page:DEFAULT_CELLS"),
                   help="mesh cells of the precomputed dynamic runs (default: %(default)s)")
    p.set_defaults(func=run)


def run(args) -> int:
    import time

    from . import UsageError
    from ._common import check_writable
    from ..explorer import write_explorer

    args.output, args.rows_per_decade, args.cells = (resolve(v) for v in (args.output, args.rows_per_decade,
                                                                          args.cells))
    if not args.output.lower().endswith((".html", ".htm")):
        raise UsageError(f"-o/--output must end in .html, got {args.output!r}")
    if args.rows_per_decade < 2:
        raise UsageError("--rows-per-decade must be at least 2")
    if args.cells < 20:
        raise UsageError("--cells must be at least 20")
    check_writable(args.output)
    t0 = time.perf_counter()

    def progress(stage):
        print(f"[{time.perf_counter() - t0:6.1f} s] {stage}", file=sys.stderr, flush=True)

    report = write_explorer(args.output, rows_per_decade=args.rows_per_decade, cells=args.cells,
                            progress=progress)
    for w in report.skipped_adhesions:
        print(f"adhesion W = {w:g} skipped: elastocap.equilibria does not take `adhesion` in this version",
              file=sys.stderr)
    print(f"{report.path} ({report.bytes / 1e6:.2f} MB, {report.seconds['total']:.0f} s)")
    return 0
