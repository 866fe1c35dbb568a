"""``elastocap lab``: a physical system in SI units; ``lab run`` and ``lab examples`` for protocols."""

from __future__ import annotations

import math
import re
import sys
import warnings

from ._common import bounded_int, check_writable, print_json

EXIT_1 = (
    "`lab run`: the run did not end as the protocol asks (status failed, flooded or gap_limit, or "
    "detached outside an 'until detached' step; see `lab run --help`); its partial record is still written"
)

RUN_EPILOG = """\
protocol file format (TOML; quantities are strings with units, or bare numbers in SI units):
  [system]    preset = "NAME" and/or PhysicalSystem fields (tension = "4.9 N/m", gap = "0.62 mm", ...)
  [protocol]  steps = ["lower 5 um every 100 s until the force rises sharply", "hold for 10 minutes", ...]
  [run]       initial = "flat" | "contact" | "noncontact", cells, samples, detach_gap, rtol, atol
The format and the step grammar are described in the user guide (docs/guide.md, 'Protocol files')
and in the API reference (elastocap.lab.files, elastocap.lab.steps).  Complete examples, the
paper's experiments, ship with the package: 'elastocap lab examples' lists them,
'elastocap lab examples NAME' prints one, 'elastocap lab run --example NAME' runs it.
Times are reported in seconds, the unit of the protocol (the dynamics' own unit is t*).
Violated model assumptions of the system are warned on stderr (and listed in --json); a force
above the static capacity is explained in a note (a transient).

status of a run (elastocap.lab.conditions):
{statuses}
"""
#: statuses that end a protocol normally ("detached" only in an "until detached" step)
_DONE = ("completed",)


def _statuses() -> str:
    import textwrap

    from ..lab.statuses import DETACHED_FRACTION, STATUSES

    lines = []
    for name, meaning in STATUSES.items():
        meaning = meaning.replace("DETACHED_FRACTION", f"{100 * DETACHED_FRACTION:g} %")
        lines += textwrap.wrap(f"{name:<10} {meaning}", 98, initial_indent="  ", subsequent_indent=" " * 13)
    return "\n".join(lines)


LAB_EPILOG = """\
Any system in SI: start from a preset (--preset), named materials (--liquid, --sheet) or nothing, and
give every other field as an option, e.g.
  elastocap lab --tension 0.1N/m --radius 10mm --volume 20uL --surface-tension 72mN/m \\
                --contact-angle 30deg --viscosity 1mPa.s --gap 0.5mm
The answer: the equilibria at the gap (force in mN, radii in mm) and whether a stable one holds (the
load, with --load); the gaps of flooding, contact onset and the folds; the static capacity; the time
the force needs to reach 50/90/99 % of its static value, from a dynamics run from the flat start at
the gap; the quasi-static work of separation of each detachment strategy in J; every violated model
assumption as a warning (stderr).  With uncertainties ('32.1 +- 0.2 mN/m') the forces and gaps carry
their propagated standard deviations (linearised), and --uncertainty-figure FIG draws figure 6 of the
system with their bands.  For the settings that hold a given load within a wait, see 'elastocap design'.
"""


def register(sub) -> None:
    import argparse

    from ._system_options import add_system_options

    p = sub.add_parser(
        "lab",
        help="any physical system in SI: equilibria, approach time, release work; protocols",
        description="A physical system in SI units: will it hold, with what force, how soon, and "
        "what does it cost to release?",
        epilog=LAB_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_system_options(p)
    p.add_argument(
        "--load",
        type=_load_type,
        help="a load to hold: a force or a mass, e.g. 26.5mN or 2.7g (default: the preset's load, if it has one)",
    )
    p.add_argument("--no-dynamics", action="store_true", help="skip the dynamics run (the approach times)")
    p.add_argument("--no-detach", action="store_true", help="skip the detachment strategies")
    p.add_argument(
        "--t-end",
        type=_time_type,
        metavar="TIME",
        help="length of the dynamics run, a time with its unit: s, min or h "
        "(default: ten thousand times t*, the time scale)",
    )
    p.add_argument(
        "--cells",
        type=bounded_int("cells", 10, 20_000),
        help="mesh cells of the dynamics run (default: the dynamics' default mesh)",
    )
    p.add_argument("--list", action="store_true", help="list the presets and exit")
    p.add_argument("--materials", action="store_true", help="list the named liquids and sheets with their sources")
    p.add_argument("--json", action="store_true", help="print JSON instead of tables")
    p.add_argument(
        "--uncertainty-figure",
        metavar="FIG",
        help="write figure 6 of this system with the bands of its uncertainties (.png/.pdf/.svg)",
    )
    p.set_defaults(func=show, lab_command=None)
    lab_sub = p.add_subparsers(dest="lab_command", metavar="{run,examples}")

    r = lab_sub.add_parser(
        "run",
        help="run a TOML protocol file; results to NetCDF",
        description="Run a protocol file (a system and its experiment steps) "
        "through the dynamics; write the record to NetCDF.",
        epilog=RUN_EPILOG.format(statuses=_statuses()),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    r.add_argument("file", nargs="?", help="protocol file (TOML: [system], [protocol] steps, [run])")
    r.add_argument("--example", metavar="NAME", help="run a shipped example instead (see 'lab examples')")
    r.add_argument("-o", "--output", help="NetCDF output (default: FILE with suffix .nc, or NAME.nc)")
    r.add_argument("--json", action="store_true", help="print a JSON summary")
    r.set_defaults(func=run)
    e = lab_sub.add_parser("examples", help="list, print or copy the shipped example protocols")
    e.exit_1 = None  # nothing runs here: exit status 1 is only an internal error
    e.add_argument("name", nargs="?", help="print this example (omit to list them)")
    e.add_argument("-o", "--output", help="copy the example to this file instead of printing it")
    e.set_defaults(func=examples)


def _load_type(text: str) -> float:
    """argparse type: a load (force or mass) in newtons, errors naming ``--load``."""
    from ..lab.adhesion import _load_newtons

    try:
        return _load_newtons(text)
    except ValueError as exc:
        raise _usage_error(f"--load: {str(exc).rstrip('.')}") from None


def _time_type(text: str) -> str:
    """argparse type: a time such as '1 h' (kept as text), errors naming ``--t-end``."""
    from ..lab.units import to_si

    try:
        t = to_si("t_end", text, "time", positive=True)
        if not isinstance(t, float):
            raise ValueError("`t_end` must be a single time")
    except ValueError as exc:
        raise _usage_error(f"--t-end: {str(exc).rstrip('.')}") from None
    return text


def _usage_error(message: str):
    from . import UsageError

    return UsageError(message)


#: how the header names each field: (label, kind, unit)
LABELS = {
    "surface_tension": ("gamma_s", "surface_tension", "mN/m"),
    "contact_angle": ("theta", "angle", "deg"),
    "tension": ("T", "tension", "N/m"),
    "volume": ("V", "volume", "uL"),
    "radius": ("L", "length", "mm"),
    "gap": ("h_inf", "length", "mm"),
    "viscosity": ("mu", "viscosity", "Pa*s"),
    "youngs_modulus": ("E", "modulus", "kPa"),
    "thickness": ("tau", "length", "um"),
    "adhesion_energy": ("w", "energy_per_area", "mJ/m**2"),
    "film_thickness": ("h_film", "length", "nm"),
}


def _header(args, base, system, changes) -> str:
    """First line: the preset and materials, and what the options changed in the preset."""
    from ..lab.units import format_si

    sets = ", ".join(f"{k} {getattr(args, k)}" for k in ("liquid", "sheet") if getattr(args, k))
    if base is None:
        return "system" + (f" ({sets})" if sets else "") + ", in SI units:"
    head = f"preset {base.name} ({base.source})"
    if not changes and not sets:
        return f"{head}: {base.description}"
    parts = [sets] if sets else []
    for key in changes:
        if key not in LABELS:
            parts.append(f"{key} = {getattr(system, key)}")
            continue
        label, kind, unit = LABELS[key]
        was = getattr(base.system, key)
        parts.append(
            f"{label} = {format_si(getattr(system, key), kind, unit)} (preset: "
            f"{format_si(was, kind, unit) if was is not None else 'unset'})"
        )
    return f"{head} with " + ", ".join(parts)


def _list(args) -> int:
    from ..lab.materials import LIQUIDS, SHEETS
    from ..lab.presets import PRESETS

    if args.materials:
        if args.json:
            print_json(
                {
                    "liquids": {n: m.as_dict() for n, m in LIQUIDS.items()},
                    "sheets": {n: m.as_dict() for n, m in SHEETS.items()},
                }
            )
            return 0
        for m in (*LIQUIDS.values(), *SHEETS.values()):
            values = ", ".join(f"{k} = {v}" for k, v in m.values)
            needs = f"; give {', '.join('--' + k.replace('_', '-') for k in m.requires)}" if m.requires else ""
            print(f"--{m.kind} {m.name}: {m.description}: {values}{needs}\n    source: {m.source}")
        return 0
    if args.json:
        print_json(
            {
                n: {"description": p.description, "source": p.source, "protocol": list(p.protocol)}
                for n, p in PRESETS.items()
            }
        )
    else:
        for n, p in PRESETS.items():
            print(f"{n:<16} {p.source:<20} {p.description}")
    return 0


def show(args) -> int:
    from ..lab.presets import PRESETS
    from ._system_options import build_from_args, in_option_names, system_changes

    if args.list or args.materials:
        return _list(args)
    changes = system_changes(args)
    if not (args.preset or args.liquid or args.sheet or changes):
        raise _usage_error(
            "lab: give --preset NAME (see --list) or the system's fields (--tension 0.1N/m "
            "--radius 10mm ...; see --help), 'lab run FILE.toml' or 'lab examples'"
        )
    if args.preset is not None and args.preset not in PRESETS:
        raise _usage_error(f"lab: unknown preset {args.preset!r}; allowed: {', '.join(PRESETS)}")
    if args.uncertainty_figure is not None:
        from .design import _check_figure_path

        _check_figure_path(args.uncertainty_figure, "--uncertainty-figure")
    system = build_from_args(args, what="lab")
    try:
        system.model_gamma()
    except ValueError as exc:
        raise _usage_error(f"lab: {in_option_names(str(exc)).rstrip('.')}") from None
    base = PRESETS[args.preset] if args.preset else None
    load = args.load if args.load is not None else (base.load_force if base else None)
    system.validity(warn=True)  # every violated assumption: one warning line each (stderr)
    answer = None
    if system.gap is not None:
        from ..lab.assessment import assess

        answer = assess(
            system,
            load=load,
            dynamics=not args.no_dynamics,
            detachment=not args.no_detach,
            t_end=args.t_end,
            cells=args.cells,
        )
        from ..lab.assessment import strategy_warnings
        from ..lab.validity import ValidityWarning

        for text in strategy_warnings(system, answer.detachment):  # one warning line each, as above
            warnings.warn(text, ValidityWarning, stacklevel=2)
    # the paper's Gamma belongs to the preset's tension and materials (Gamma does not depend on the gap)
    same_gamma = base is not None and math.isclose(system.gamma, base.system.gamma, rel_tol=1e-12)
    paper_gamma = base.paper_gamma if same_gamma else None
    if args.uncertainty_figure is not None:
        from ..lab.uncertainty import save_uncertainty_figure

        save_uncertainty_figure(system, args.uncertainty_figure)
    if args.json:
        rep = system.report()
        rep.update(
            {
                "preset": args.preset,
                "liquid": args.liquid,
                "sheet": args.sheet,
                "paper_gamma": paper_gamma,
                "changed": sorted(changes),
            }
        )
        if answer is not None:
            rep.update({k: v for k, v in answer.as_dict().items() if k != "equilibria"})
        print_json(rep)
        return 0
    print(_header(args, base, system, changes))
    _print_system(system, paper_gamma)
    if answer is not None:
        from ._lab_answer import print_answer

        print_answer(answer)
    if base is not None and base.protocol:
        print("\nprotocol: " + "; ".join(base.protocol))
    return 0


def _print_system(system, paper_gamma) -> None:
    sm = system.summary()
    print(system.describe())
    paper = f"   (paper: {paper_gamma:g})" if paper_gamma else ""
    print(f"\nGamma = {sm['gamma']:.5g}{paper}")
    if sm["hinf"] is not None:
        print(f"H_inf = {sm['hinf']:.5g}")
    sc = sm["scales"]
    print(
        f"scales: L = {sc['horizontal_m'] * 1e3:.4g} mm, V/L^2 = {sc['vertical_m'] * 1e6:.4g} um, "
        f"force {sc['force_N'] * 1e3:.4g} mN, pressure {sc['pressure_Pa']:.4g} Pa"
        + (f", t* = {sc['time_s']:.4g} s" if sc["time_s"] else "")
    )
    print("\n" + str(system.validity(warn=False)))


#: a dimensionless time in a solver message: "t = 0.25", "t_end = 1e+04" (not already "... s")
_TIME = re.compile(r"\b(t|t_end) = ([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)(?![\d.eE+-]| s\b)")


def message_in_seconds(message: str, time_scale: float) -> str:
    """Rewrite the dimensionless times ``t = X`` / ``t_end = X`` of a solver message in seconds.

    The dynamics report times in units of ``t*`` (section 'Dynamics'); a protocol is
    written in seconds, so its messages are too: ``"reached t_end = 0.3276"`` with
    ``t* = 396.9 s`` becomes ``"reached t_end = 130 s"``.
    """
    return _TIME.sub(lambda m: f"{m.group(1)} = {float(m.group(2)) * time_scale:.6g} s", message)


def _completed(res) -> bool:
    """True if the protocol ran to its end (the last step's own stop condition included)."""
    if res.status in _DONE:
        return True
    if res.status == "detached" and res.step.size:
        return res.protocol.steps[int(res.step[-1])].until == "detached"
    return False


def run(args) -> int:
    from pathlib import Path

    from . import UsageError

    if (args.file is None) == (args.example is None):
        raise UsageError(
            "lab run: give a protocol FILE or --example NAME (not both); 'elastocap lab examples' lists the examples"
        )
    if args.example is not None:
        from ..lab.examples import example_path

        out = args.output if args.output is not None else f"{args.example}.nc"
        with example_path(args.example) as path:
            return _run_file(str(path), out, args)
    if not args.file.strip():
        raise UsageError("lab run: FILE must be the name of a protocol file, got ''")
    out = args.output if args.output is not None else str(Path(args.file).with_suffix(".nc"))
    if Path(out).resolve() == Path(args.file).resolve():
        raise UsageError(f"the output {out!r} would overwrite the protocol file; give -o OUTPUT.nc")
    return _run_file(args.file, out, args)


def _run_file(path, out, args) -> int:
    from ..lab.compilation import StepError
    from ..lab.files import read_protocol, run_protocol

    protocol, options = read_protocol(path)  # bad input is reported (exit 2) before any computation
    check_writable(out, "-o/--output" if args.output is not None else "the output (FILE with suffix .nc; give -o)")
    validity = protocol.system.validity(warn=True)  # violated assumptions: one warning line each
    progress = None
    bar = None
    if sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(desc="lab run", unit=" solver steps", file=sys.stderr)
        progress = lambda t: bar.update(1)  # noqa: E731
    try:
        res = run_protocol(protocol, options, progress=progress)
    except StepError as exc:  # a step that cannot run from the gap the run reached
        from . import UsageError

        raise UsageError(f"protocol file {path!r}: {str(exc).rstrip('.')}") from None
    finally:
        if bar is not None:
            bar.close()
    from ..safe_write import NoSpaceError
    from .outcome import one_line

    try:
        res.to_netcdf(out)  # atomic: a kill leaves no partial file at ``out``
        unsaved = None
    except NoSpaceError as exc:  # the run is not lost with its file: its summary is still printed
        unsaved = one_line(exc)
    done = _completed(res)
    if args.json:
        print_json(_summary(res, None if unsaved else out, done, validity) | {"output_error": unsaved})
    else:
        _print_table(res, out, done, unsaved)
    if unsaved:
        print(f"elastocap: error: {unsaved}", file=sys.stderr)
        return 1
    return 0 if done else 1


def _step_rows(res) -> list[dict]:
    rows = []
    for i, step in enumerate(res.protocol.steps):
        sel = res.step == i
        if not sel.any():
            continue
        rows.append(
            {
                "step": i,
                "text": step.text,
                "t_start_s": float(res.time_s[sel][0]),
                "t_end_s": float(res.time_s[sel][-1]),
                "gap_mm": float(res.gap_m[sel][-1] * 1e3),
                "force_mN": float(res.force_N[sel][-1] * 1e3),
                "radius_mm": float(res.radius_m[sel][-1] * 1e3),
            }
        )
    return rows


def _summary(res, out, done, validity) -> dict:
    """The ``--json`` summary of a run."""
    ts = res.system.time_scale
    solver = res.segments[-1].message if res.segments else ""
    return {
        "status": res.status,
        "completed": done,
        "message": message_in_seconds(res.message, ts),
        "solver_message": solver,
        "time_unit": "s",
        "time_scale_s": ts,
        "t_stop_s": float(res.time_s[-1]) if res.t.size else 0.0,
        "stopped_in_step": int(res.step[-1]) if res.step.size else 0,
        "events": res.events,
        "notes": res.notes,
        "warnings": validity.violations(),
        "validity": validity.to_dict(),
        "detachment": res.detachment,
        "peak_force_mN": float(res.force_N.max() * 1e3) if res.t.size else None,
        "film": res.contact_used[0],
        "adhesion": res.contact_used[1],
        "film_thickness_m": res.contact_used[0] * res.system.vertical_scale,
        "output": out,
        "steps": _step_rows(res),
    }


def _print_table(res, out, done, unsaved=None) -> None:
    head = f"{'#':>2} {'t_end [s]':>10} {'gap [mm]':>9} {'force [mN]':>11} {'r_m [mm]':>9}  step"
    print(head + "\n" + "-" * len(head))
    for r in _step_rows(res):
        print(
            f"{r['step']:>2} {r['t_end_s']:>10.5g} {r['gap_mm']:>9.5g} {r['force_mN']:>11.5g} "
            f"{r['radius_mm']:>9.4g}  {r['text']}"
        )
    for e in res.events:
        print(e)
    for note in res.notes:
        print(f"note: {note}")
    message = message_in_seconds(res.message, res.system.time_scale)
    t_stop = float(res.time_s[-1]) if res.t.size else 0.0
    if done:
        saved = f"NOT written to {out} (the disk is full)" if unsaved else f"wrote {out}"
        print(f"status: {res.status} at t = {t_stop:.6g} s ({message}); {saved}")
        return
    last = int(res.step[-1]) if res.step.size else 0
    step = res.protocol.steps[last].text
    saved = f"partial record NOT written to {out} (the disk is full)" if unsaved else f"partial record written to {out}"
    print(f"status: {res.status} at t = {t_stop:.6g} s in step {last} ({step!r}): {message}; {saved}")


def examples(args) -> int:
    from ..lab.examples import example_description, example_names, example_text

    if args.name is None:
        if args.output is not None:
            from . import UsageError

            raise UsageError("lab examples: -o/--output needs an example NAME")
        for name in example_names():
            print(f"{name:<16} {example_description(name)}")
        return 0
    text = example_text(args.name)
    if args.output is None:
        sys.stdout.write(text)
        return 0
    check_writable(args.output)
    from ..safe_write import write_text

    write_text(args.output, text)
    print(args.output)
    return 0
