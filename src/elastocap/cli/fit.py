"""``elastocap fit``: estimate fields of a protocol's system from a measured force record."""

from __future__ import annotations

import argparse

from ._common import CodeDefault, bounded_int, print_json, resolve

EXIT_1 = (
    "the fit did not converge (the optimiser reached --max-evaluations); the partial report is still "
    "printed and written with -o"
)

EPILOG = """\
DATA.csv: the measured record, UTF-8, with units in the header, e.g.
  time [s], gap [mm], force [mN]          (optional 4th column: sigma [mN], the force's uncertainty)
  0, 0.55, 0.0
Units are read by the package's quantity grammar, never evaluated; lines starting with '#' are comments.
The protocol file (TOML, as for 'elastocap lab run') describes the experiment; its [system] holds the
starting values and every field that is not fitted.  --fit names PhysicalSystem fields, each optionally
with a starting value: --fit adhesion_energy=0.5mJ/m^2,film_thickness.

The report gives each estimate, its standard error (from J^T J at the optimum, scaled by the residual
variance unless the record gives sigma), the 95 % interval, the correlations and the residual; fields the
record cannot separate (|correlation| > 0.95, or no effect on the force) are flagged.  With -o DIR the
directory receives fit.json, fit.csv, fit.png (data, model, residuals) and, with --mcmc, posterior.csv
and corner.png.  --mcmc needs emcee (pip install 'elastocap[fit]').
"""


def register(sub) -> None:
    p = sub.add_parser(
        "fit",
        help="fit system fields (adhesion energy, film, tension ...) to a force record",
        description="Estimate fields of a protocol's PhysicalSystem from a measured force "
        "record by weighted least squares (and optionally MCMC).",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("data", help="the measured record: CSV with 'time [s], gap [mm], force [mN]' header")
    p.add_argument("--protocol", required=True, metavar="P.toml", help="protocol file of the experiment")
    p.add_argument(
        "--fit",
        required=True,
        dest="fields",
        metavar="NAME[=START],...",
        help="fields to fit, e.g. adhesion_energy,film_thickness or tension=5N/m",
    )
    p.add_argument(
        "--cells",
        type=bounded_int("cells", 10, 20_000),
        help="mesh cells of the forward model (default: the protocol's [run] cells, else "
        "elastocap.lab.fitting.FIT_CELLS)",
    )
    p.add_argument(
        "--max-evaluations",
        type=bounded_int("max-evaluations", 1, 100_000),
        default=CodeDefault("elastocap.lab.fitting:MAX_EVALUATIONS"),
        help="limit of the optimiser's evaluations, Jacobian runs not counted (default %(default)s)",
    )
    p.add_argument(
        "--jobs",
        type=bounded_int("jobs", 1, 256),
        default=1,
        help="processes for the Jacobian's runs and the MCMC (default %(default)s)",
    )
    p.add_argument(
        "--mcmc",
        type=bounded_int("mcmc", 1, 1_000_000),
        metavar="N",
        help="also sample the posterior: N steps of each walker (emcee)",
    )
    p.add_argument(
        "--walkers",
        type=bounded_int("walkers", 2, 10_000),
        help="MCMC walkers, an even number (default: four per fitted field, at least eight)",
    )
    p.add_argument("--seed", type=bounded_int("seed", 0, 2**32 - 1), help="seed of the MCMC")
    p.add_argument("-o", "--output", metavar="DIR", help="write the report files into this directory")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.set_defaults(func=run)


def _fields(text: str):
    """``NAME[=START],...`` -> (names, starts), refused with a message naming --fit."""
    from ..lab.parameters import FIELDS, check_parameter
    from . import UsageError

    names, starts = [], {}
    for item in text.split(","):
        name, _, value = item.partition("=")
        name = name.strip()
        if name not in FIELDS:
            raise UsageError(f"--fit: unknown field {name!r}; allowed: {', '.join(FIELDS)}")
        if name in names:
            raise UsageError(f"--fit: field {name!r} is given twice")
        names.append(name)
        if value.strip():
            try:
                import warnings

                with warnings.catch_warnings():
                    warnings.simplefilter("error")
                    check_parameter(name, value.strip())
            except (ValueError, Warning) as exc:
                raise UsageError(f"--fit: {str(exc).rstrip('.')}") from None
            starts[name] = value.strip()
    return names, starts


def run(args) -> int:
    from ..lab.files import read_protocol
    from ..lab.fitting import fit
    from ..lab.records import read_record
    from . import UsageError

    names, starts = _fields(args.fields)
    read_record(args.data)  # bad input is reported (exit 2) before the output is checked
    read_protocol(args.protocol)
    if args.output is not None:
        from ..safe_write import check_output_dir

        check_output_dir(args.output, what="-o/--output")
    if args.mcmc:
        try:
            import emcee  # noqa: F401
        except ImportError:
            raise UsageError("--mcmc needs emcee: pip install 'elastocap[fit]'") from None
    res = fit(
        args.data,
        args.protocol,
        names,
        start=starts,
        cells=args.cells,
        jobs=args.jobs,
        max_evaluations=resolve(args.max_evaluations),
        mcmc=args.mcmc or 0,
        walkers=args.walkers,
        seed=args.seed,
    )
    written = []
    if args.output is not None:
        from ..lab.fit_report import write_report

        written = write_report(res, args.output)
    if args.json:
        print_json({**res.to_dict(), "report_files": written})
    else:
        print(res)
        if written:
            print(f"wrote {', '.join(written)}")
    return 0 if res.converged else 1
