"""``elastocap simulate``: one lubrication-dynamics run from the flat start (``eq:PDE``)."""

from __future__ import annotations

import sys
import time

from ..contact import ADHESION_MAX, ATTRACTION_MAX, FILM_RANGE
from ..params import RTOL_RANGE
from ..physics import BENDING_RANGE
from ._common import (
    CodeDefault,
    _usage,
    bounded_float,
    bounded_int,
    check_writable,
    nonnegative_float,
    positive_float,
    print_json,
    resolve,
)

EXIT_1 = (
    "the run ended with status failed (partial results are still written with -o), or -o could "
    "not be written (a full disk: nothing at the name)"
)
#: mesh cells the command line accepts
MIN_CELLS, MAX_CELLS = 10, 20_000


def register(sub) -> None:
    p = sub.add_parser("simulate", help="lubrication dynamics from the flat start H = H_inf, or continued from a file")
    p.add_argument(
        "--gamma",
        type=positive_float("gamma"),
        default=None,
        help="deformability Gamma > 0 (required unless --continue, which keeps the run's last one)",
    )
    p.add_argument(
        "--hinf",
        type=positive_float("hinf"),
        default=None,
        help="clamp height H_inf > 0, pi*H_inf > 1 (required unless --continue, which keeps the run's last one)",
    )
    p.add_argument(
        "--t-end",
        type=positive_float("t-end"),
        required=True,
        help="duration t > 0 (with --continue: counted from the end of the run)",
    )
    p.add_argument(
        "--continue",
        dest="continue_from",
        metavar="FILE",
        default=None,
        help="continue the run in FILE (written by -o) from its last state and mesh; the file is "
        "checked first (complete, finite, written by this version or an older one)",
    )
    p.add_argument(
        "--cells",
        type=bounded_int("cells", MIN_CELLS, MAX_CELLS),
        default=CodeDefault("elastocap.dynamics.mesh:DEFAULT_CELLS"),
        help=f"number of mesh cells, {MIN_CELLS}..{MAX_CELLS}; not with --continue (default: %(default)s)",
    )
    p.add_argument(
        "--rtol",
        type=bounded_float("rtol", *RTOL_RANGE),
        default=CodeDefault("elastocap.dynamics.solver:DEFAULT_RTOL"),
        help=f"BDF relative tolerance, {RTOL_RANGE[0]:g}..{RTOL_RANGE[1]:g} (default: %(default)s)",
    )
    p.add_argument(
        "--film",
        type=nonnegative_float("film"),
        default=CodeDefault("elastocap.contact:DEFAULT_FILM"),
        help=f"film thickness eps of the disjoining pressure in units of V/L^2: 0 (the "
        f"paper's sharp contact) or {FILM_RANGE[0]:g}..{FILM_RANGE[1]:g}; --continue keeps "
        f"the run's own (default: %(default)s)",
    )
    p.add_argument(
        "--adhesion",
        type=nonnegative_float("adhesion"),
        default=CodeDefault("elastocap.params:PAPER_ADHESION"),
        help="solid-solid adhesion W = w/(gamma cos theta) carried by the film, needs "
        f"--film > 0, W <= {ADHESION_MAX:g} and W*eps^2 <= {ATTRACTION_MAX:g}; --continue "
        "keeps the run's own (default: %(default)s)",
    )
    p.add_argument(
        "--bending",
        type=nonnegative_float("bending"),
        default=None,
        help=f"bending stiffness beta = B/(T L^2) of the sheet: 0 (the paper's membrane) "
        f"or {BENDING_RANGE[0]:g}..{BENDING_RANGE[1]:g}; --continue keeps the run's own "
        "(default: the membrane)",
    )
    p.add_argument("-o", "--output", default=None, help="write the Result to this NetCDF file")
    p.add_argument("--json", action="store_true", help="print a JSON summary instead of a table")
    p.set_defaults(func=run)


def _progress(t_end, start=0.0):
    if not sys.stderr.isatty():
        return None, None
    import math

    from tqdm import tqdm

    lo = math.log10(min(1e-12, t_end))
    bar = tqdm(
        total=1000, file=sys.stderr, desc="simulate", unit="", leave=False, bar_format="{l_bar}{bar}| t={postfix}"
    )

    def update(t):
        frac = (math.log10(max(t - start, 1e-300)) - lo) / (math.log10(t_end) - lo)
        bar.n = int(1000 * min(max(frac, 0.0), 1.0))
        bar.set_postfix_str(f"{t:.3g}", refresh=False)
        bar.refresh()

    return update, bar


def summary(res) -> dict:
    """JSON-able summary of a Result, with the stable static equilibrium nearest in R_M."""
    from ..statics import equilibria

    g, h = res.gamma[-1], res.hinf[-1]
    physics = res.physics
    try:
        eqs = [e for e in equilibria(float(g), float(h), physics=physics) if e.stable]
    except ValueError:  # physics the statics do not (yet) solve, e.g. a sheet with bending
        eqs = []
    target = min(eqs, key=lambda e: abs(e.r_m - res.r_m[-1])) if eqs else None
    out = {
        "gamma": float(g),
        "hinf": float(h),
        "t_end": float(res.t[-1]),
        "film": physics.film,
        "adhesion": physics.adhesion,
        "bending": physics.bending,
        "status": res.status,
        "message": res.message,
        "force": float(res.force[-1]),
        "r_m": float(res.r_m[-1]),
        "h_m": float(res.h_m[-1]),
        "h_min": float(res.h_min[-1]),
        "h_center": float(res.h_center[-1]),
        "volume_error": float(abs(res.volume_error).max()),
        "cells": int(res.mesh.n),
        "wall_time": float(res.stats.get("wall_time", 0.0)),
        "wall_time_total": float(res.stats.get("wall_time_total", 0.0)),
        "steps": int(res.stats.get("nsteps", 0)),
        "nfev": int(res.stats.get("nfev", 0)),
        "njev": int(res.stats.get("njev", 0)),
        "equilibrium": None,
    }
    if target is not None:
        out["equilibrium"] = {
            "contact": bool(target.contact),
            "r_m": target.r_m,
            "h_m": target.h_m,
            "c": target.c,
            "force": target.force,
            "force_rel_diff": float(res.force[-1] / target.force - 1),
        }
    return out


def _inputs(args):
    """``(gamma, hinf, initial, kwargs)`` of the ``simulate`` call, checked before any computation."""
    from ..params import check_gamma, check_hinf

    kwargs = {"rtol": resolve(args.rtol)}
    initial = "flat"
    if args.continue_from is not None:
        if not isinstance(args.cells, CodeDefault):
            raise _usage("--cells cannot be given with --continue: the run keeps its own mesh")
        from ..dynamics import load

        initial = load(args.continue_from)
        if initial.params.get("control", "gap") != "gap":
            raise _usage(
                f"--continue {args.continue_from!r}: a {initial.params['control']}-controlled "
                "run; the command line continues gap-controlled runs only"
            )
        # the contact model is the run's own unless given (simulate inherits it)
        kwargs["film"] = None if isinstance(args.film, CodeDefault) else args.film
        kwargs["adhesion"] = None if isinstance(args.adhesion, CodeDefault) else args.adhesion
        kwargs["bending"] = args.bending
        gamma = float(initial.gamma[-1]) if args.gamma is None else args.gamma
        hinf = float(initial.hinf[-1]) if args.hinf is None else args.hinf
    else:
        for name in ("gamma", "hinf"):
            if getattr(args, name) is None:
                raise _usage(f"--{name} is required (unless --continue FILE)")
        gamma, hinf = args.gamma, args.hinf
        if not isinstance(args.cells, CodeDefault):
            kwargs["mesh"] = args.cells
        kwargs["film"] = resolve(args.film)
        kwargs["adhesion"] = resolve(args.adhesion)
        kwargs["bending"] = args.bending
    # the run is compared with the statics: inputs they cannot represent are refused up front
    check_gamma(gamma)
    check_hinf(hinf)
    from ..dynamics.simulate import check_dynamics_controls, run_physics

    check_dynamics_controls(gamma, hinf)
    # bad combinations refused before running (a continued run's own physics by simulate)
    run_physics(
        initial if not isinstance(initial, str) else None,
        film=kwargs["film"],
        adhesion=kwargs["adhesion"],
        bending=kwargs["bending"],
    )
    return gamma, hinf, initial, kwargs


def run(args) -> int:
    started = time.perf_counter()
    if args.output is not None:
        check_writable(args.output)  # before the computation, not after it
    gamma, hinf, initial, kwargs = _inputs(args)
    from ..dynamics import simulate

    start = 0.0 if isinstance(initial, str) else float(initial.t[-1])
    update, bar = _progress(args.t_end, start)
    called = time.perf_counter()
    try:
        res = simulate(gamma, hinf, args.t_end, initial=initial, progress=update, **kwargs)
    finally:
        if bar is not None:
            bar.close()
    # stats["wall_time"] is the integration loop; the whole call adds the default mesh (a
    # statics solve) and the initial state, and a fresh process also imports the solvers
    now = time.perf_counter()
    res.stats.setdefault("wall_time_total", now - called)
    command_time = now - started
    if args.output is not None:
        res.to_netcdf(args.output)  # atomic: a kill leaves no partial file at the final name
    info = summary(res)
    info["wall_time_command"] = command_time
    rc = 0 if res.status != "failed" else 1
    if args.json:
        print_json(info)
        return rc
    print(f"Gamma = {info['gamma']:g}, H_inf = {info['hinf']:g}: {info['status']} ({info['message']})")
    rows = [
        ("t", info["t_end"]),
        ("force F", info["force"]),
        ("R_M", info["r_m"]),
        ("H_M", info["h_m"]),
        ("H_min", info["h_min"]),
        ("H(0)", info["h_center"]),
        ("|volume error|", info["volume_error"]),
        ("wall time, solver loop [s]", info["wall_time"]),
        ("wall time, simulate call [s]", info["wall_time_total"]),
        ("wall time, with imports [s]", info["wall_time_command"]),
        ("steps", info["steps"]),
    ]
    eq = info["equilibrium"]
    if eq is not None:
        state = "contacting" if eq["contact"] else "non-contacting"
        rows += [
            (f"static F ({state})", eq["force"]),
            ("static R_M", eq["r_m"]),
            ("F/F_static - 1", eq["force_rel_diff"]),
        ]
    for name, val in rows:
        print(f"  {name:<28} {val:>14.8g}")
    if args.output is not None:
        print(f"  written to {args.output}")
    return rc
