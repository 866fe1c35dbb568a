"""``elastocap lab``: a physical system in SI units, and ``elastocap lab run FILE.toml``."""

from __future__ import annotations

import sys

from ._common import check_writable, print_json

EXIT_1 = "`lab run`: the run ended with status failed (its partial record is still written)"


def register(sub) -> None:
    p = sub.add_parser("lab", help="physical systems in SI units: presets, validity, protocols")
    p.add_argument("--preset", help="a preset of the paper (see --list)")
    p.add_argument("--gap", help="override the clamp height, e.g. '0.6 mm'")
    p.add_argument("--tension", help="override the membrane tension, e.g. '5 N/m'")
    p.add_argument("--list", action="store_true", help="list the presets and exit")
    p.add_argument("--json", action="store_true", help="print JSON instead of tables")
    p.set_defaults(func=show, lab_command=None)
    lab_sub = p.add_subparsers(dest="lab_command", metavar="run")
    r = lab_sub.add_parser("run", help="run a TOML protocol file; results to NetCDF")
    r.add_argument("file", help="protocol file (TOML: [system], steps = [...], [run])")
    r.add_argument("-o", "--output", help="NetCDF output (default: FILE with suffix .nc)")
    r.add_argument("--json", action="store_true", help="print a JSON summary")
    r.set_defaults(func=run)


def show(args) -> int:
    from . import UsageError
    from ..lab.presets import PRESETS, preset

    if args.list:
        if args.json:
            print_json({n: {"description": p.description, "source": p.source,
                            "protocol": list(p.protocol)} for n, p in PRESETS.items()})
        else:
            for n, p in PRESETS.items():
                print(f"{n:<16} {p.source:<20} {p.description}")
        return 0
    if not args.preset:
        raise UsageError("lab: give --preset NAME (see --list) or 'lab run FILE.toml'")
    system = preset(args.preset)
    changes = {k: getattr(args, k) for k in ("gap", "tension") if getattr(args, k)}
    if changes:
        system = system.with_(**changes)
    rep = system.report()
    if args.json:
        rep["preset"] = args.preset
        rep["paper_gamma"] = PRESETS[args.preset].paper_gamma
        print_json(rep)
        return 0
    p = PRESETS[args.preset]
    print(f"preset {p.name} ({p.source}): {p.description}")
    print(system.describe())
    sm = rep["system"]
    paper = f"   (paper: {p.paper_gamma:g})" if p.paper_gamma else ""
    print(f"\nGamma = {sm['gamma']:.5g}{paper}")
    if sm["hinf"] is not None:
        print(f"H_inf = {sm['hinf']:.5g}")
    sc = sm["scales"]
    print(f"scales: L = {sc['horizontal_m'] * 1e3:.4g} mm, V/L^2 = {sc['vertical_m'] * 1e6:.4g} um, "
          f"force {sc['force_N'] * 1e3:.4g} mN, pressure {sc['pressure_Pa']:.4g} Pa"
          + (f", t* = {sc['time_s']:.4g} s" if sc["time_s"] else ""))
    print("\n" + str(system.validity(warn=False)))
    eqs = rep["equilibria"]
    if system.gap is not None:
        print()
        if not eqs:
            print("no equilibrium: the drop floods the clamp (R_M >= 1)")
        else:
            head = f"{'#':>2} {'state':<12} {'stability':<9} {'force [mN]':>11} {'r_m [mm]':>9} " \
                   f"{'c [mm]':>8} {'h_m [um]':>9}"
            print(head + "\n" + "-" * len(head))
            for i, e in enumerate(eqs, 1):
                state = "contact" if e["contact"] else "non-contact"
                stab = "stable" if e["stable"] else "unstable"
                print(f"{i:>2} {state:<12} {stab:<9} {e['force_N'] * 1e3:>11.5g} "
                      f"{e['r_m_m'] * 1e3:>9.4g} {e['c_m'] * 1e3:>8.4g} {e['h_m_m'] * 1e6:>9.4g}")
    if p.protocol:
        print("\nprotocol: " + "; ".join(p.protocol))
    if p.extras.get("load_mass"):
        print(f"\nload {p.extras['load_mass'] * 1e3:g} g weighs {p.load_force * 1e3:.4g} mN")
    return 0


def run(args) -> int:
    from pathlib import Path

    from ..lab.files import read_protocol, run_protocol

    protocol, options = read_protocol(args.file)  # bad input is refused before anything runs
    out = args.output or str(Path(args.file).with_suffix(".nc"))
    if Path(out).resolve() == Path(args.file).resolve():
        from . import UsageError

        raise UsageError(f"the output {out!r} would overwrite the protocol file; give -o OUTPUT.nc")
    check_writable(out, "-o/--output" if args.output else "the output (FILE with suffix .nc; give -o)")
    progress = None
    bar = None
    if sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(desc="lab run", unit=" solver steps", file=sys.stderr)
        progress = lambda t: bar.update(1)  # noqa: E731
    try:
        res = run_protocol(protocol, options, progress=progress)
    except NotImplementedError as exc:  # load steps need force control in the dynamics
        from . import UsageError

        raise UsageError(str(exc)) from None
    finally:
        if bar is not None:
            bar.close()
    res.to_netcdf(out)
    rows = []
    for i, step in enumerate(res.protocol.steps):
        sel = res.step == i
        if not sel.any():
            continue
        rows.append({"step": i, "text": step.text, "t_start_s": float(res.time_s[sel][0]),
                     "t_end_s": float(res.time_s[sel][-1]), "gap_mm": float(res.gap_m[sel][-1] * 1e3),
                     "force_mN": float(res.force_N[sel][-1] * 1e3),
                     "radius_mm": float(res.radius_m[sel][-1] * 1e3)})
    rc = 1 if res.status == "failed" else 0
    if args.json:
        print_json({"status": res.status, "message": res.message, "events": res.events,
                    "output": out, "steps": rows})
        return rc
    head = f"{'#':>2} {'t_end [s]':>10} {'gap [mm]':>9} {'force [mN]':>11} {'r_m [mm]':>9}  step"
    print(head + "\n" + "-" * len(head))
    for r in rows:
        print(f"{r['step']:>2} {r['t_end_s']:>10.5g} {r['gap_mm']:>9.5g} {r['force_mN']:>11.5g} "
              f"{r['radius_mm']:>9.4g}  {r['text']}")
    for e in res.events:
        print(e)
    print(f"status: {res.status} ({res.message}); wrote {out}")
    return rc
