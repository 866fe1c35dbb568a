"""Tiny timing helpers shared by the benchmark scripts: medians over repeats, a plain table."""

from __future__ import annotations

import statistics
import time


def median_time(fn, repeats: int = 5, number: int = 1) -> float:
    """Median wall time (s) of ``number`` calls of ``fn``, over ``repeats`` repeats, per call."""
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - t0) / number)
    return statistics.median(samples)


def print_table(rows, headers) -> None:
    widths = [max(len(str(h)), *(len(str(r[i])) for r in rows)) for i, h in enumerate(headers)]
    line = "  ".join(str(h).ljust(w) for h, w in zip(headers, widths))
    print(line)
    print("-" * len(line))
    for r in rows:
        print("  ".join(str(c).ljust(w) for c, w in zip(r, widths)))
