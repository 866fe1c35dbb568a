"""Start-up costs: the command line, and the first call of the API in a fresh process.

Each case runs in a new interpreter (``python -m elastocap ...`` or ``python -c ...``), as a user
meets it, and the table prints the median wall time over ``--repeat`` runs.  The first table is
the command line; the second separates what a first ``simulate`` call costs in a fresh process:
importing the solvers, the call (``stats["wall_time_total"]``, measured around the call if the
Result does not record it) and the integration loop alone (``stats["wall_time"]``).

Run: ``python benchmarks/cli.py [--repeat 7]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
from _timing import print_table  # noqa: E402

COMMANDS = [
    ["--version"],
    ["--help"],
    ["equilibria", "--gamma", "100", "--hinf", "8", "--json"],
    ["lab", "examples"],
]

FIRST_CALL = r"""
import json, time
t0 = time.perf_counter()
import elastocap as ec
simulate = ec.simulate
t1 = time.perf_counter()
run = simulate(1.0, 5.0, 1e-2)
t2 = time.perf_counter()
again = simulate(1.0, 5.0, 1e-2)
t3 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "call": t2 - t1,
                  "total": run.stats.get("wall_time_total", t2 - t1), "loop": run.stats["wall_time"],
                  "second_call": t3 - t2, "second_loop": again.stats["wall_time"]}))
"""

FIRST_EQUILIBRIA = r"""
import json, time
t0 = time.perf_counter()
import elastocap as ec
eqs = ec.equilibria(100.0, 8.0)
t1 = time.perf_counter()
ec.equilibria(100.0, 7.0)
t2 = time.perf_counter()
print(json.dumps({"first": t1 - t0, "second": t2 - t1}))
"""


def _wall(argv) -> float:
    t0 = time.perf_counter()
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def _json(code) -> dict:
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    rows = [
        [
            "python -c pass (interpreter alone)",
            f"{statistics.median(_wall([sys.executable, '-c', 'pass']) for _ in range(args.repeat)):.3f} s",
        ]
    ]
    for cmd in COMMANDS:
        t = statistics.median(_wall([sys.executable, "-m", "elastocap", *cmd]) for _ in range(args.repeat))
        rows.append(["elastocap " + " ".join(cmd), f"{t:.3f} s"])
    print_table(rows, ["command (fresh process)", "median"])
    print()
    eq = [_json(FIRST_EQUILIBRIA) for _ in range(args.repeat)]
    sim = [_json(FIRST_CALL) for _ in range(args.repeat)]

    def med(samples, key):
        return statistics.median(s[key] for s in samples)

    rows = [
        ["import elastocap + first equilibria(100, 8)", f"{med(eq, 'first'):.3f} s"],
        ["second equilibria call (new H_inf)", f"{med(eq, 'second') * 1e3:.2f} ms"],
        ["import elastocap.dynamics (first use of ec.simulate)", f"{med(sim, 'import'):.3f} s"],
        ["first simulate(1, 5, 1e-2): whole call (wall_time_total)", f"{med(sim, 'total'):.3f} s"],
        ["first simulate(1, 5, 1e-2): loop only (stats['wall_time'])", f"{med(sim, 'loop'):.3f} s"],
        ["second simulate(1, 5, 1e-2): whole call", f"{med(sim, 'second_call'):.3f} s"],
        ["second simulate(1, 5, 1e-2): loop only", f"{med(sim, 'second_loop'):.3f} s"],
    ]
    print_table(rows, ["first call in a fresh process", "median"])


if __name__ == "__main__":
    main()
