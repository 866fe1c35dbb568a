"""Command-line options of the sheet physics: ``--bending``, ``--edge``, ``--poisson-ratio``.

They are the plain-number shorthands of :class:`elastocap.physics.Physics` (converted and
checked by its one table of ranges, so the command line and the API accept the same values).
Only light modules are imported here: building the parser must not load numpy.
"""

from __future__ import annotations

from ..physics import BENDING_RANGE, EDGES, PHYSICS_RANGES
from ._common import _float, _usage

__all__ = ["add_sheet_options", "sheet_shorthands"]


def _rule(name: str, option: str):
    """argparse type: a number accepted by the range of ``Physics.<name>``, errors naming ``option``."""
    rule = PHYSICS_RANGES[name]

    def parse(text: str) -> float:
        x = _float(text)
        if not rule.contains(x) or x != x:
            raise _usage(f"{option} ({rule.what}) must be {rule.describe()}, got {text!r}")
        return x + 0.0

    parse.__name__ = name
    return parse


def add_sheet_options(parser) -> None:
    """Add ``--bending``, ``--edge`` and ``--poisson-ratio`` (defaults: the paper's membrane)."""
    lo, hi = BENDING_RANGE
    parser.add_argument(
        "--bending",
        type=_rule("bending", "--bending"),
        default=0.0,
        metavar="BETA",
        help=f"bending stiffness beta = B/(T L^2) of the sheet: 0 (the paper's membrane, default) or {lo:g}..{hi:g}",
    )
    parser.add_argument(
        "--edge",
        choices=EDGES,
        default=EDGES[0],
        help="support of a bending sheet at R = 1: clamped (H' = 0) or pinned (no moment) (default: %(default)s)",
    )
    parser.add_argument(
        "--poisson-ratio",
        type=_rule("poisson_ratio", "--poisson-ratio"),
        default=0.5,
        metavar="NU",
        help="Poisson ratio of a pinned bending sheet, in (-1, 0.5] (default: %(default)s)",
    )


def sheet_shorthands(args) -> dict:
    """The ``bending``, ``edge`` and ``poisson_ratio`` keywords of the library call.  A support or a
    Poisson ratio that would change nothing is refused (exit 2), not silently ignored: a membrane
    (``--bending 0``) carries no bending moment, so ``--edge pinned`` is its clamped edge, and the
    Poisson ratio enters only the moment-free condition of a pinned bending sheet."""
    if args.edge == "pinned" and args.bending == 0.0:
        raise _usage("--edge pinned needs --bending > 0: a membrane (--bending 0) has no bending moment to free")
    if args.poisson_ratio != 0.5 and not (args.edge == "pinned" and args.bending > 0.0):
        raise _usage("--poisson-ratio enters only a pinned bending sheet: give --edge pinned and --bending > 0")
    return {"bending": args.bending, "edge": args.edge, "poisson_ratio": args.poisson_ratio}
