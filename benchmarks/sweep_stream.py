"""A million-point sweep: memory, time to the first saved point, Ctrl-C latency, task-id hashing.

Case (fixed): ``elastocap sweep selftest`` over x = linspace(0, 1, 1000) x y = linspace(0, 1, 1000)
(1e6 points, one point per dask task) on ``--workers W`` local workers, run as a command and
interrupted with SIGINT to its process group (what a terminal's Ctrl-C does) ``--run`` seconds
after start.  Printed, as medians over ``--repeats``: seconds to the first point in the store,
the driver's peak resident memory, points saved, seconds from Ctrl-C to the command's exit and
its stderr line count; then the planning cost (task ids hashed per microsecond, one core).

Run: ``python benchmarks/sweep_stream.py [--repeats 3] [--run 20] [--workers 2]``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPEATS, RUN_SECONDS, WORKERS = 3, 20.0, 2
GRID = ["--param", "x=linspace:0:1:1000", "--param", "y=linspace:0:1:1000"]


def _once(store: Path, run_for: float, workers: int) -> dict:
    import psutil

    cmd = [
        sys.executable,
        "-m",
        "elastocap",
        "sweep",
        "selftest",
        *GRID,
        "-o",
        str(store),
        "--workers",
        str(workers),
        "--no-progress",
    ]
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    driver, first, peak = psutil.Process(proc.pid), None, 0
    manifest = store / "manifest.jsonl"
    while time.monotonic() - t0 < run_for and proc.poll() is None:
        try:
            peak = max(peak, driver.memory_info().rss)
        except psutil.Error:
            pass
        if first is None and manifest.exists() and manifest.stat().st_size:
            first = time.monotonic() - t0
        time.sleep(0.05)
    saved = (
        sum(len(json.loads(line)["points"]) for line in manifest.read_text().splitlines()) if manifest.exists() else 0
    )
    t1 = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)
    proc.wait(timeout=120)
    exit_s = time.monotonic() - t1
    err = proc.stderr.read().decode()
    return {
        "first": first if first is not None else float("nan"),
        "rss_mb": peak / 1e6,
        "saved": saved,
        "exit_s": exit_s,
        "stderr_lines": len(err.splitlines()),
        "rc": proc.returncode,
    }


def _hash_rate() -> float:
    from elastocap.sweep.spec import SweepSpec

    spec = SweepSpec("selftest", axes={"x": [i / 999 for i in range(1000)], "y": [i / 999 for i in range(1000)]})
    t0 = time.perf_counter()
    spec.id_array()
    return (time.perf_counter() - t0) / spec.size * 1e6


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=REPEATS)
    ap.add_argument("--run", type=float, default=RUN_SECONDS)
    ap.add_argument("--workers", type=int, default=WORKERS)
    args = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory(prefix="elastocap-bench-") as tmp:
        for i in range(args.repeats):
            store = Path(tmp) / f"s{i}"
            rows.append(_once(store, args.run, args.workers))
            shutil.rmtree(store, ignore_errors=True)
    med = {k: statistics.median(r[k] for r in rows) for k in ("first", "rss_mb", "saved", "exit_s", "stderr_lines")}
    print(
        f"1e6-point selftest sweep, {args.workers} workers, Ctrl-C after {args.run:g} s "
        f"(median of {args.repeats}; exit statuses {sorted({r['rc'] for r in rows})})"
    )
    print(
        f"{'first point saved [s]':>24} {'driver peak RSS [MB]':>21} {'points saved':>13} "
        f"{'Ctrl-C to exit [s]':>19} {'stderr lines':>13}"
    )
    print(
        f"{med['first']:24.2f} {med['rss_mb']:21.0f} {med['saved']:13.0f} {med['exit_s']:19.2f} "
        f"{med['stderr_lines']:13.0f}"
    )
    print(f"task ids: {statistics.median(_hash_rate() for _ in range(3)):.2f} us per grid point (one core)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
