"""The fit's forward model and fits (elastocap.lab.fit): integrator noise, cost per run and per fit.

Sections (all by default):

* ``noise``  -- the change of the force of the cheap retraction protocol of ``tests/fit_cases.py``
                when tension or viscosity changes by a relative 1e-6, 1e-4 and 1e-3 (largest
                change over the record, over the peak force): the finite-difference step of the
                Jacobian (``DIFF_STEP`` = 1e-3 in the logarithm) must stand far above the
                integrator's noise floor (the change at 1e-6 that is not proportional to the step);
* ``timing`` -- median CPU seconds (``--repeat``) of one forward run and of one fit of the cheap
                protocols (one field on the short hold, two on the retraction), and the runs per fit.

CPU seconds, not wall: the machine is shared (2 cores) and wall times vary by 2x with load.

Run: ``PYTHONPATH=src:tests python benchmarks/fit.py [noise timing] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from _timing import print_table  # noqa: E402
from fit_cases import (  # noqa: E402
    RETRACT,
    RETRACT_NOISE,
    RETRACT_START,
    RETRACT_TIMES,
    RETRACT_TRUTH,
    SHORT_HOLD,
    SHORT_HOLD_TIMES,
    protocol_file,
)

from elastocap.lab import fit, read_protocol, synthetic_record  # noqa: E402
from elastocap.lab.protocol import Protocol  # noqa: E402


def _force(path, times, **changes):
    protocol, options = read_protocol(path)
    p = Protocol(protocol.steps, protocol.system.with_(**changes)) if changes else protocol
    return synthetic_record(p, times, options=options).force


def noise(directory: Path) -> None:
    path = protocol_file(directory, RETRACT)
    base = _force(path, RETRACT_TIMES)
    peak = np.abs(base).max()
    rows = []
    for name, value in RETRACT_TRUTH.items():
        for rel in (1e-6, 1e-4, 1e-3):
            change = np.abs(_force(path, RETRACT_TIMES, **{name: value * (1 + rel)}) - base).max() / peak
            rows.append([name, f"{rel:.0e}", f"{change:.3e}", f"{change / rel:.4g}"])
    print_table(rows, ["field", "relative step", "max |dF| / peak", "per unit step"])


def _median_cpu(fn, repeats):
    samples, out = [], None
    for _ in range(repeats):
        t0 = time.process_time()
        out = fn()
        samples.append(time.process_time() - t0)
    return statistics.median(samples), out


def timing(directory: Path, repeats: int) -> None:
    hold = protocol_file(directory, SHORT_HOLD, "hold.toml")
    retract = protocol_file(directory, RETRACT, "retract.toml")
    rec_hold = synthetic_record(hold, SHORT_HOLD_TIMES, noise=5e-6, seed=0)
    rec_retract = synthetic_record(retract, RETRACT_TIMES, noise=RETRACT_NOISE, seed=0)
    cases = [
        ("one run, short hold (20 cells)", lambda: _force(hold, SHORT_HOLD_TIMES)),
        ("one run, retraction (20 cells)", lambda: _force(retract, RETRACT_TIMES)),
        ("fit tension, short hold", lambda: fit(rec_hold, hold, "tension", start={"tension": "6 N/m"})),
        (
            "fit tension+viscosity, retraction",
            lambda: fit(rec_retract, retract, list(RETRACT_TRUTH), start=RETRACT_START),
        ),
    ]
    rows = []
    for label, fn in cases:
        seconds, out = _median_cpu(fn, repeats)
        runs = getattr(out, "evaluations", 1)
        rows.append([label, f"{seconds:.3g}", runs])
    print_table(rows, ["case", "median CPU s", "forward runs"])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sections", nargs="*", default=["noise", "timing"], help="noise, timing (default both)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    unknown = set(args.sections) - {"noise", "timing"}
    if unknown:
        ap.error(f"unknown section(s) {sorted(unknown)}; allowed: noise, timing")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        if "noise" in args.sections:
            noise(d)
            print()
        if "timing" in args.sections:
            timing(d, args.repeat)


if __name__ == "__main__":
    main()
