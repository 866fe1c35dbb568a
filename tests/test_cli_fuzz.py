"""Property-based tests: every subcommand driven with random and adversarial arguments.

For every argument list ``elastocap.cli.main`` is called in-process (stdout and stderr captured,
working directory a fresh temporary directory) and must

* exit with status 0, 1 or 2;
* print no traceback, and on stderr only one-line ``elastocap: ...`` messages;
* print strict JSON with ``--json`` (no NaN / Infinity tokens);
* leave no file behind unless it is complete: nothing new after exit status 2, no temporary
  files ever, and every new file readable (NetCDF opens, images end properly, JSON parses);
* not fail with an internal error, apart from the defects of :data:`KNOWN_DEFECTS`.

The expensive parts are bounded: dynamic runs get tiny ``--t-end``, figures and the explorer's
data are replaced by cheap stand-ins (their arguments are what is fuzzed here), the paper's
claims by two cheap ones, and sweeps run on an in-process dask cluster given with ``--scheduler``.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import re
import signal
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from elastocap.cli import COMMANDS, main

#: seconds one call may take before the example counts as hanging
CALL_LIMIT = 60
#: internal errors that are known defects of code this test does not own (exit 1, one line):
#: (command, regular expression on the message).  Fixed since fuzzing found them: the statics'
#: ZeroDivisionError at extreme H_inf, the dynamics' "math domain error" at H_inf = 50 or
#: Gamma = 1e-8.
KNOWN_DEFECTS: tuple = (
    # dynamics core (compiled kernels): `elastocap simulate --gamma 486.574 --hinf 1.1 --t-end 7.9e-4`
    # raises ZeroDivisionError in discretization.cell_rates_kernel during the early transient
    ("simulate", r"internal error: ZeroDivisionError: division by zero"),
    ("lab", r"internal error: ZeroDivisionError: division by zero"),
)

FUZZ = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much], database=None)

# ----------------------------------------------------------------------------- building blocks
BAD_NUMBERS = [
    "nan",
    "NaN",
    "-nan",
    "inf",
    "-inf",
    "Infinity",
    "1e400",
    "-1e400",
    "-1",
    "0",
    "-0",
    "0.0",
    "5e-324",
    "1e-320",
    "1e308",
    "",
    " ",
    "abc",
    "1,5",
    "0x10",
    "1_0",
    "١٢",
    "½",
    "🙂",
    "None",
    "True",
    "[1]",
    "1e",
    "e5",
    "+",
    "--json",
    "ﬁ",
    "1" * 400,
]
JUNK = ["--bogus", "-x", "--json=1", "--", "---", "é", "-o", "--help=no", "\x00", "--quick=3"]


def mostly(valid, bad, percent_valid=80):
    """``valid`` in about ``percent_valid`` % of the draws, else ``bad``."""
    return st.integers(0, 99).flatmap(lambda k: valid if k < percent_valid else bad)


def numbers(valid):
    """A number as text: mostly ``valid`` values, else adversarial text or any float."""
    return mostly(valid.map(repr), st.one_of(st.sampled_from(BAD_NUMBERS), st.floats().map(repr)))


def positive(lo, hi):
    return numbers(st.floats(lo, hi))


def path_token(*exts):
    """Output paths: mostly fine (some unicode), else in a missing directory, a directory, under a
    file, in /proc, a named pipe (never a real device: a writer that renamed onto /dev/null would
    replace the machine's /dev/null -- fuzzing found exactly that), empty."""
    ext = st.sampled_from(exts)
    good = st.one_of(
        ext.map(lambda e: f"out{e}"),
        ext.map(lambda e: f"ünï cödé{e}"),
        ext.map(lambda e: os.fsdecode(b"not utf-8 \xff") + e),
        ext.map(lambda e: "x" * 240 + e),
    )
    bad = st.one_of(
        ext.map(lambda e: f"no/such/dir/x{e}"),
        ext.map(lambda e: f"file/x{e}"),
        ext.map(lambda e: "x" * 300 + e),
        ext.map(lambda e: "x/" * 2100 + e),
        ext.map(lambda e: f"/proc/x{e}"),
        ext.map(lambda e: f"dir{e}"),
        st.sampled_from(["dir", "file", "", ".", "/", "fifo"]),
    )
    return mostly(good, bad, 60)


@st.composite
def options(draw, spec: dict, required=(), always=()):
    """argv from ``{option: strategy or None (a flag)}``; options are dropped at random
    (``required`` ones rarely, ``always`` ones never)."""
    argv = []
    for name, strategy in spec.items():
        # (hypothesis favours small integers: the common case is the small one)
        keep = name in always or (draw(st.booleans()) if name not in required else draw(st.integers(0, 19)) < 19)
        if keep:
            argv += [name] if strategy is None else [name, draw(strategy)]
    if draw(st.integers(0, 19)) == 19:
        argv.insert(draw(st.integers(0, len(argv))), draw(st.sampled_from(JUNK)))
    return argv


# ----------------------------------------------------------------------------- per command
def equilibria_argv():
    return options(
        {
            "--gamma": positive(1e-4, 1e5),
            "--hinf": positive(0.05, 1e3),
            "--json": None,
            "--adhesion": mostly(
                st.sampled_from(["0", "-0.0", "0.5", "1e-300"]),
                st.sampled_from(["1e300", "1e301", "nan", "inf", "-1", "abc", *BAD_NUMBERS]),
                60,
            ),
        },
        required=("--gamma", "--hinf"),
    ).map(lambda a: ["equilibria", *a])


def simulate_argv():
    return options(
        {
            "--gamma": positive(1e-2, 1e3),
            "--hinf": positive(0.35, 50.0),
            "--t-end": numbers(st.floats(1e-7, 1e-3)).filter(_tiny_or_invalid),
            "--cells": mostly(
                st.integers(10, 40).map(str), st.sampled_from(["2.7", "9", "-5", "1e9", "100000", "abc", "", "20.0"])
            ),
            "--rtol": positive(1e-8, 1e-3),
            "-o": path_token(".nc"),
            "--json": None,
            "--film": mostly(
                st.sampled_from(["0", "1e-3", "1e-12", "0.1", "-0.0"]),
                st.sampled_from(["10", "1e300", "1e-300", "1e-320", "0.2", *BAD_NUMBERS]),
                60,
            ),
            "--adhesion": mostly(
                st.sampled_from(["0", "1", "1e3"]), st.sampled_from(["1e6", "1e300", "-0.0", *BAD_NUMBERS]), 60
            ),
        },
        required=("--gamma", "--hinf", "--t-end"),
    ).map(lambda a: ["simulate", *a])


def _tiny_or_invalid(text):
    try:
        return not (float(text) > 1e-3 and math.isfinite(float(text)))
    except ValueError:
        return True


def asymptotics_argv():
    return options({"--gamma": positive(1e-2, 1e5), "--hinf": positive(0.1, 100.0), "--json": None}).map(
        lambda a: ["asymptotics", *a]
    )


#: (Gamma, H_inf) with a stable contacting equilibrium, where every strategy can start
CONTACTING = [(100.0, 5.0), (10.0, 2.0), (1000.0, 10.0), (30.0, 3.0)]


@st.composite
def detach_argv(draw):
    gamma, hinf = draw(mostly(st.sampled_from(CONTACTING), st.tuples(st.floats(1.0, 1e4), st.floats(0.5, 30.0)), 70))
    argv = [
        "detach",
        *draw(
            options(
                {
                    "--gamma": mostly(st.just(repr(gamma)), numbers(st.floats(1.0, 1e4))),
                    "--hinf": mostly(st.just(repr(hinf)), numbers(st.floats(0.5, 30.0))),
                    "--json": None,
                },
                required=("--gamma", "--hinf"),
            )
        ),
    ]
    strategy = draw(
        mostly(
            st.sampled_from(["yank", "yank", "yank", "peel", "optimal"]), st.sampled_from(["dynamic", "sideways", ""])
        )
    )
    if draw(st.integers(0, 9)) < 9:
        argv += ["--strategy", strategy]
    if strategy == "peel" or draw(st.integers(0, 9)) == 9:
        argv += ["--delta-gamma", draw(numbers(st.floats(0.0, gamma)))]
    if draw(st.integers(0, 9)) == 9:  # a valid dynamic pull takes half a minute: only bad rates
        argv += ["--rate", draw(st.sampled_from(BAD_NUMBERS))]
    return argv


QUANTITIES = [
    "0.6 mm",
    "600 um",
    "5 N/m",
    "2.5 N/m",
    "1 mm",
    "abc",
    "5",
    "-1 mm",
    "0 mm",
    "1e400 mm",
    "nan mm",
    "3 s",
    "",
    "mm",
    "1e-30 mm",
    "1e30 N/m",
    "5 N/m/s",
    "0.3 mm + 1 s",
]


def lab_argv():
    preset = mostly(
        st.sampled_from(["experiment-1", "experiment-2", "load-test", "tension-change"]),
        st.sampled_from(["nope", "", "EXPERIMENT-1"]),
    )
    return options(
        {
            "--preset": preset,
            "--gap": mostly(st.sampled_from(QUANTITIES[:5]), st.sampled_from(QUANTITIES)),
            "--tension": mostly(st.sampled_from(QUANTITIES[:5]), st.sampled_from(QUANTITIES)),
            "--list": None,
            "--json": None,
        },
        required=("--preset",),
    ).map(lambda a: ["lab", *a])


STEPS = [
    "hold for 0.01 s",
    "hold for 0.02 s",
    "set tension to 5 N/m",
    "hold at 0.74 mm for 0.01 s",
    "hold for 1e400 s",
    "hold for -1 s",
    "hold for nan s",
    "jump",
    "",
    "hold for 1 parsec",
    "lower 5 um every 0.01 s 1 times",
    "ramp tension to 7 N/m over 0.01 s",
    "lower to 0 mm at 1 um/s",
]
TOML_VALUES = [
    '"abc"',
    "2.7",
    "-1",
    "0",
    "true",
    "[1, 2]",
    "{a = 1}",
    "1e400",
    "nan",
    "20",
    "3",
    '"20"',
    "1e-7",
    '"2 mm"',
    '"flat"',
    '"contact"',
]


@st.composite
def protocol_file(draw):
    """A protocol file: mostly valid TOML that is cheap to run, with the odd adversarial part."""
    if draw(st.integers(0, 19)) == 19:
        return draw(
            st.sampled_from(
                [
                    b"\xff\xfe" + 'steps = ["hold for 1 s"]'.encode("utf-16-le"),
                    b"\x80\x81 not utf-8",
                    b"steps = [",
                    b"",
                    b"[system]\n[system]\n",
                ]
            )
        )
    lines = []
    if draw(st.integers(0, 9)) < 9:
        steps = draw(
            st.lists(
                mostly(st.sampled_from(STEPS[:4]), st.sampled_from(STEPS), 90),
                min_size=0 if draw(st.integers(0, 9)) == 9 else 1,
                max_size=3,
            )
        )
        lines.append("steps = " + json.dumps(steps))
    if draw(st.integers(0, 9)) == 9:
        lines.append(draw(st.sampled_from(['protocol = "hold for 1 s"', "run = [1, 2]", 'system = "x"', "colour = 1"])))
    preset = draw(mostly(st.sampled_from(["experiment-2", "load-test"]), st.just("nope"), 90))
    lines += ["[system]", f'preset = "{preset}"']
    if draw(st.integers(0, 3)) == 3:
        key = draw(
            st.sampled_from(["gap", "tension", "volume", "viscosity", "colour", "film_thickness", "adhesion_energy"])
        )
        lines.append(
            f"{key} = "
            + draw(
                mostly(
                    st.sampled_from(['"0.74 mm"', '"5 N/m"', '"35 nm"', '"0 nm"', '"5 mJ/m^2"']),
                    st.sampled_from([*TOML_VALUES, '"1 km"', "5.0", "1e-300", '"5 s"', '"1e4 J/m^2"']),
                )
            )
        )
    lines += ["[run]", "cells = 20", "samples = 2"]
    if draw(st.integers(0, 4)) == 4:
        key = draw(st.sampled_from(["cells", "samples", "rtol", "atol", "initial", "detach_gap", "colour"]))
        lines = [ln for ln in lines if not ln.startswith(f"{key} =")]
        lines.append(f"{key} = " + draw(st.sampled_from(TOML_VALUES)))
    return ("\n".join(lines) + "\n").encode()


def lab_run_argv():
    return st.tuples(
        protocol_file(),
        options({"-o": path_token(".nc"), "--json": None}),
        mostly(st.just("p.toml"), st.sampled_from(["dir", "missing.toml", "file", ""]), 90),
    ).map(lambda t: ["lab", "run", t[2], *t[1], {"file_bytes": t[0]}])


FIT_PROTOCOL = b"""[system]
preset = "experiment-1"
gap = "0.7 mm"
viscosity = "500 Pa*s"
[protocol]
steps = ["hold for 4 s"]
[run]
initial = "flat"
cells = 20
"""
RECORDS = [
    b"time [s], gap [mm], force [mN]\n0, 0.7, 0\n2, 0.7, 0.25\n4, 0.7, 0.42\n",
    b"time [s], gap [mm], force [mN], sigma [mN]\n0, 0.7, 0, 0.01\n2, 0.7, 0.25, 0.01\n4, 0.7, 0.42, 0.01\n",
    b"time [s], gap [mm]\n0, 0.7\n1, 0.7\n2, 0.7\n",
    b"time [s], gap [mm], force [kg]\n0, 0.7, 0\n1, 0.7, 0\n2, 0.7, 0\n",
    b"time [s], gap [mm], force [mN]\n0, 0.7, nan\n1, 0.7, 0\n2, 0.7, 0\n",
    b"time, gap, force\n0, 1, 2\n",
    b"time [s], gap [mm], force [mN]\n0, 0.7, 0\n9, 0.7, 0\n99, 0.7, 0\n",
    b"\xff\xfe",
    b"",
    b"time [s], gap [mm], force [10**3 mN]\n0, 0.7, 0\n1, 0.7, 0\n2, 0.7, 0\n",
]


def fit_argv():
    """``fit DATA --protocol P --fit ...`` on a cheap protocol (a 4 s hold on 20 cells)."""
    fields = mostly(
        st.sampled_from(["tension", "viscosity", "tension,viscosity", "tension=5N/m", "surface_tension,contact_angle"]),
        st.sampled_from(["", "nope", "tension,tension", "tension=5 mm", "gap=-1mm", ",", "tension="]),
    )
    opts = options(
        {
            "--max-evaluations": mostly(st.integers(1, 2).map(str), st.sampled_from(["0", "-1", "abc", "2.5"])),
            "--cells": mostly(st.sampled_from(["20"]), st.sampled_from(["9", "abc", "1e9"])),
            "-o": mostly(st.sampled_from(["rep", "dir"]), st.sampled_from(["file", "/proc/x", "", "no/such/r"])),
            "--json": None,
        },
        always=("--max-evaluations",),
    )
    return st.tuples(
        mostly(st.sampled_from(RECORDS[:2]), st.sampled_from(RECORDS)),
        fields,
        opts,
        mostly(st.just("p.toml"), st.sampled_from(["missing.toml", "dir", "file"]), 90),
    ).map(
        lambda t: [
            "fit",
            "d.csv",
            "--protocol",
            t[3],
            "--fit",
            t[1],
            *t[2],
            {"file_bytes": FIT_PROTOCOL, "data_bytes": t[0]},
        ]
    )


def design_argv():
    """``design`` on a cheap request: one volume and tension, a short gap range, one candidate on 40 cells."""
    opts = options(
        {
            "--load": mostly(
                st.sampled_from(["2.7g", "26.5mN", "2N"]), st.sampled_from(["0 N", "abc", "-1 g", "1e400 mN", "5 mm"])
            ),
            "--max-wait": mostly(
                st.sampled_from(["30s", "0.05s"]), st.sampled_from(["0 s", "abc", "30 mN", "nan s", ""])
            ),
            "--volume": mostly(
                st.sampled_from(["20uL"]), st.sampled_from(["20uL..1uL", "abc", "-1uL", "1..", "..", "20 N/m"])
            ),
            "--tension": mostly(
                st.sampled_from(["10N/m"]), st.sampled_from(["0.5..", "0", "1e400 N/m", "5 mm", "nan N/m"])
            ),
            "--gap": mostly(
                st.sampled_from(["0.3..0.6mm", "0.5mm"]), st.sampled_from(["2..0.1mm", "0 mm", "abc", "1e30 mm"])
            ),
            "--max-release-work": mostly(st.sampled_from(["20uJ", "1 nJ"]), st.sampled_from(["-1 J", "abc", "3 mm"])),
            "--margin": mostly(st.sampled_from(["1.25", "2"]), st.sampled_from(["0.5", "nan", "inf", "abc"])),
            "--candidates": st.just("1"),
            "--cells": st.just("40"),
            "-o": mostly(st.sampled_from(["d.png"]), st.sampled_from(["dir.png", "file", "/proc/x.png", "x.txt"])),
            "--json": None,
        },
        required=("--load", "--max-wait", "--volume", "--tension", "--gap"),
        always=("--candidates", "--cells"),
    )
    return opts.map(lambda a: ["design", *a])


PARAMS = [
    "x=1,2",
    "x=linspace:0:1:3",
    "x=-1,1",
    "y=1,2",
    "x",
    "=1",
    "x=",
    "x=linspace:0:1:1e12",
    "x=arange:0:1:0",
    "x=nan",
    "x=inf,1",
    "1x=2",
    "x=logspace:0:400:3",
    "x=1,1",
    "gamma=1,10",
    "hinf=2,5",
    "x=arange:0:3",
]


@st.composite
def sweep_argv(draw):
    argv = ["sweep"]
    if draw(st.integers(0, 9)) < 9:
        argv.append(
            draw(
                mostly(
                    st.sampled_from(["selftest", "selftest", "equilibria", "elastocap.sweep.tasks:selftest_task"]),
                    st.sampled_from(["nosuch", "x:y", "", "elastocap:no_such"]),
                )
            )
        )
    if draw(st.integers(0, 9)) < 8:
        names = draw(
            st.lists(
                st.sampled_from(["x", "y"] if "equilibria" not in argv else ["gamma", "hinf"]),
                min_size=1,
                max_size=2,
                unique=True,
            )
        )
        for name in names:
            spec = draw(
                mostly(
                    st.sampled_from(["1,2", "linspace:0:1:3", "-1,1", "arange:0:3", "5"]),
                    st.sampled_from(
                        ["", "linspace:0:1:1e12", "arange:0:1:0", "nan", "inf,1", "logspace:0:400:3", "1,1"]
                    ),
                )
            )
            argv += ["--param", draw(mostly(st.just(f"{name}={spec}"), st.sampled_from(["x", "=1", "1x=2"]), 90))]
    else:
        argv += ["--points", draw(st.sampled_from(["points.json", "bad.json", "missing.json", "dir"]))]
    if draw(st.integers(0, 3)) == 3:
        argv += [
            "--set",
            draw(
                mostly(
                    st.sampled_from(["sleep=0", "y=2"]), st.sampled_from(["sleep=abc", "sleep=-1", "oops", "x=1", "=2"])
                )
            ),
        ]
    if draw(st.integers(0, 19)) < 19:
        argv += [
            "-o",
            draw(mostly(st.sampled_from(["s", "store", "dir"]), st.sampled_from(["file", "/proc/x", "", "no/such/s"]))),
        ]
    # always a scheduler: a local process cluster takes seconds to start
    argv += [
        "--scheduler",
        draw(mostly(st.just("{scheduler}"), st.sampled_from(["tcp://127.0.0.1:9", "nowhere", ""]), 90)),
    ]
    if draw(st.integers(0, 19)) == 19:
        argv += ["--workers", draw(st.sampled_from(["0", "-1", "abc", "1000", "2.5"]))]
    if draw(st.booleans()):
        argv += ["--batch-size", draw(mostly(st.sampled_from(["1", "2", "500"]), st.sampled_from(["0", "-1", "abc"])))]
    for flag in ("--resume", "--retry-failed", "--no-progress", "--json"):
        if draw(st.integers(0, 3)) == 3:
            argv.append(flag)
    return argv


def figure_argv():
    from elastocap.figures import FIGURES

    name = mostly(st.sampled_from(list(FIGURES)), st.sampled_from(["99", "", "2A", "../2a"]))
    return st.tuples(
        name,
        options(
            {
                "-o": mostly(path_token(".png", ".svg", ".pdf"), path_token(".gif", "")),
                "--dpi": mostly(
                    st.integers(10, 120).map(str), st.sampled_from(["100000", "0", "-1", "9", "72.5", "abc", "1201"])
                ),
                "--quick": None,
            }
        ),
    ).map(lambda t: ["figure", t[0], *t[1]])


def paper_argv():
    only = mostly(st.sampled_from(["2a", "jones-wilson,4"]), st.sampled_from(["99", "", ",", "2a,,4", "ünï"]))
    return options(
        {
            "-o": mostly(
                st.sampled_from(["paper", "dir"]), st.sampled_from(["file", "/proc/x", "", "no/such/p", "out/paper"])
            ),
            "--only": only,
            "--quick": None,
        },
        required=("--only",),
    ).map(lambda a: ["paper", *a])


EXAMPLES = ["adhesion-test", "experiment-1", "experiment-2", "experiment-3", "tension-change"]


def lab_examples_argv():
    """``lab examples [NAME [-o FILE]]`` and ``lab run --example`` (never a valid example run:
    those are the paper's whole experiments, minutes each)."""
    examples = options({"-o": mostly(path_token(".toml"), st.sampled_from(["dir", "file", ""]))}).flatmap(
        lambda opts: mostly(st.sampled_from(EXAMPLES), st.sampled_from(["nope", "", "../x"])).map(
            lambda name: ["lab", "examples", name, *opts]
        )
    )
    listing = st.just(["lab", "examples"])
    run_bad = st.sampled_from(
        [
            ["lab", "run", "--example", "nope"],
            ["lab", "run", "p.toml", "--example", "experiment-1"],
            ["lab", "run"],
            ["lab", "run", "--example", "experiment-1", "-o", "dir"],
            ["lab", "run", "--example", "experiment-1", "-o", "/proc/x.nc"],
        ]
    )
    return st.one_of(examples, listing, run_bad)


def explore_argv():
    return options(
        {
            "-o": mostly(path_token(".html", ".htm"), path_token(".txt", "")),
            "--rows-per-decade": mostly(
                st.integers(2, 40).map(str), st.sampled_from(["1", "0", "-3", "1e9", "abc", "2.5", "201"])
            ),
            "--cells": mostly(st.integers(20, 200).map(str), st.sampled_from(["19", "0", "abc", "1e12", "2001"])),
        }
    ).map(lambda a: ["explore", *a])


STRATEGIES = {
    "equilibria": (equilibria_argv, 60),
    "simulate": (simulate_argv, 25),
    "asymptotics": (asymptotics_argv, 30),
    "detach": (lambda: detach_argv(), 25),
    "lab": (lab_argv, 20),
    "fit": (fit_argv, 15),
    "design": (design_argv, 15),
    "lab run": (lab_run_argv, 30),
    "lab examples": (lab_examples_argv, 20),
    "sweep": (lambda: sweep_argv(), 30),
    "figure": (figure_argv, 40),
    "paper": (paper_argv, 20),
    "explore": (explore_argv, 20),
}


def test_every_subcommand_is_fuzzed():
    assert {name.split()[0] for name in STRATEGIES} == set(COMMANDS)


# ----------------------------------------------------------------------------- the property
class _Hang(BaseException):
    pass


def _alarm(signum, frame):
    raise _Hang(f"a call took more than {CALL_LIMIT} s")


def _snapshot(root: Path) -> dict:
    return {p.relative_to(root): (p.is_dir(), p.stat().st_size if p.is_file() else 0) for p in root.rglob("*")}


def _complete(path: Path) -> bool:
    data = path.read_bytes()
    if path.suffix == ".nc":
        import xarray as xr

        with xr.open_dataset(path) as ds:
            ds.load()
        return True
    if path.suffix == ".png":
        return data.startswith(b"\x89PNG") and data.endswith(b"IEND\xaeB`\x82")
    if path.suffix == ".svg":
        return data.rstrip().endswith(b"</svg>")
    if path.suffix == ".pdf":
        return data.rstrip().endswith(b"%%EOF")
    if path.suffix in (".html", ".htm"):
        return data.rstrip().endswith(b"</html>")
    if path.suffix in (".json", ".jsonl"):
        for line in [data] if path.suffix == ".json" else data.splitlines():
            json.loads(line)
    return True


def _strict(name):
    raise ValueError(f"non-standard JSON token {name}")


def check_command(argv, scheduler: str):
    """Run ``argv`` in a fresh directory and check every property of the module docstring."""
    extra = argv[-1] if argv and isinstance(argv[-1], dict) else {}
    argv = [a.replace("{scheduler}", scheduler) for a in argv if isinstance(a, str)]
    old_cwd = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        (root / "dir").mkdir()
        (root / "dir.png").mkdir()
        (root / "dir.nc").mkdir()
        (root / "file").write_text("not a directory")
        os.mkfifo(root / "fifo")
        (root / "points.json").write_text('[{"x": 1.0}, {"x": -1.0}]')
        (root / "bad.json").write_text('[{"x": NaN}]')
        if "file_bytes" in extra:
            (root / "p.toml").write_bytes(extra["file_bytes"])
        if "data_bytes" in extra:
            (root / "d.csv").write_bytes(extra["data_bytes"])
        before = _snapshot(root)
        out, err = io.StringIO(), io.StringIO()
        os.chdir(root)
        previous = signal.signal(signal.SIGALRM, _alarm)
        signal.alarm(CALL_LIMIT)
        try:
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                rc = main(argv)
        finally:
            signal.alarm(0)
            signal.signal(signal.SIGALRM, previous)
            os.chdir(old_cwd)
        out, err = out.getvalue(), err.getvalue()
        event(f"exit status {rc}")
        context = f"argv={argv!r}\nrc={rc}\nstderr={err!r}\nstdout={out[:500]!r}"
        assert rc in (0, 1, 2), context
        assert "Traceback" not in err and "  File " not in err, context
        for line in err.splitlines():
            # the one-line answer, the paper's reports, or a progress line "[  12.3 s] stage done"
            assert line.startswith(("elastocap: ", "figure ", "claim not ", "explorer not ", "[")), context
        internal = [ln for ln in err.splitlines() if ln.startswith("elastocap: internal error:")]
        for line in internal:
            command = argv[0] if argv else ""
            assert any(c == command and re.search(rx, line) for c, rx in KNOWN_DEFECTS), context
        if "--json" in argv and rc != 2 and out.strip():
            json.loads(out, parse_constant=_strict)
        after = _snapshot(root)
        new = sorted(str(p) for p in set(after) - set(before))
        assert not [p for p in new if Path(p).name.endswith(".tmp")], f"temporary files left: {new}\n{context}"
        if rc == 2:
            assert after == before, f"bad input changed files: {new}\n{context}"
        for rel in new:
            if not after[Path(rel)][0]:
                assert _complete(root / rel), f"incomplete {rel}\n{context}"
    return rc, out, err


# ----------------------------------------------------------------------------- fixtures and tests
@pytest.fixture(scope="module")
def scheduler():
    """An in-process dask cluster (threads), so that fuzzed sweeps start in milliseconds."""
    from dask.distributed import LocalCluster

    with LocalCluster(
        n_workers=1, processes=False, threads_per_worker=1, dashboard_address=":0", silence_logs=50
    ) as cluster:
        yield cluster.scheduler_address


@pytest.fixture(scope="module", autouse=True)
def cheap_figures_and_claims():
    """Figures and claims stand-ins: their arguments, not their numerics, are fuzzed here."""
    import elastocap.figures.render as figs
    import elastocap.paper as paper
    from elastocap.figures import FIGURES
    from elastocap.figures.style import new_figure
    from elastocap.sweep import engine

    def tiny(name, quick=False):
        fig, ax = new_figure(size=(1.2, 1.0))
        ax.plot([0, 1], [0, 1], label=name)
        ax.legend()
        return fig

    import elastocap.explorer.page as explorer_page

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(figs, "make_figure", tiny)
        mp.setattr(explorer_page, "explorer_data", lambda **kw: ({}, explorer_page.ExplorerReport("")))
        mp.setattr(explorer_page, "explorer_specs", lambda **kw: ([], []))
        mp.setattr(explorer_page, "part_specs", lambda: [])  # Bokeh's plots and the presets: not built
        mp.setattr(explorer_page, "explorer_html", lambda data: "<!DOCTYPE html><html></html>\n")
        every = tuple(FIGURES)
        mp.setattr(
            paper,
            "CLAIMS",
            [
                paper.Claim("cheap", "1", dict, every, "1", lambda n: True),
                paper.Claim("wrong", "1", dict, every, "2", lambda n: False),
            ],
        )
        mp.setattr(engine, "SCHEDULER_TIMEOUT", 0.2)
        yield


@pytest.mark.parametrize("name", list(STRATEGIES))
def test_subcommand_survives_random_and_adversarial_arguments(name, scheduler):
    """The default run: the derandomised examples of ``tests/conftest.py``'s profile."""
    make, n = STRATEGIES[name]

    @settings(FUZZ, max_examples=n)
    @given(make())
    def run(argv):
        check_command(argv, scheduler)

    run()


#: examples of the default run multiplied by this in the long randomised job
LONG_FUZZ_FACTOR = 20


@pytest.mark.slow
@pytest.mark.parametrize("name", list(STRATEGIES))
def test_subcommand_survives_a_long_random_fuzz(name, scheduler):
    """The long job: fresh random draws every run (``derandomize=False`` whatever the profile),
    ``LONG_FUZZ_FACTOR`` times the examples.  A failure it finds is added to :data:`REGRESSIONS`."""
    make, n = STRATEGIES[name]

    @settings(FUZZ, max_examples=LONG_FUZZ_FACTOR * n, derandomize=False)
    @given(make())
    def run(argv):
        check_command(argv, scheduler)

    run()


#: (argument list, exit status, text the message must contain) of the defects fuzzing found (all
#: fixed): checked in every default run
REGRESSIONS = [
    # a subnormal Gamma: the deflection unknowns d = (H_ref - H)/Gamma overflowed and the
    # compiled Jacobian raised "ZeroDivisionError: complex division by zero"; now refused
    (["simulate", "--gamma", "5e-324", "--hinf", "1.0", "--t-end", "1e-07"], 2, "`gamma` must be at least"),
]


@pytest.mark.parametrize("argv, rc, words", REGRESSIONS, ids=[" ".join(r[0]) for r in REGRESSIONS])
def test_what_fuzzing_found_stays_fixed(argv, rc, words, scheduler, monkeypatch):
    monkeypatch.setattr(sys.modules[__name__], "event", lambda *args: None)  # outside @given
    got, _, err = check_command(argv, scheduler)
    assert got == rc and words in err and "internal error" not in err, err
