"""Radio-map speed and memory against a straightforward NumPy implementation.

Both run in this process on the paper's scenario with wrap-around over
square areas of 61^2, 1000^2 and 2000^2 points, and must agree. Reports
point-cells per second (points x 57 cells / seconds) and peak memory.
Run: ``python benchmarks/bench_radio.py [--sizes 61 1000 2000]``.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

# The NumPy baseline is the tests' independent oracle; the benchmark borrows it.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from numpy_radio import sinr_map_numpy  # noqa: E402

from skyroute import radio  # noqa: E402

N_CELLS = 57


def peak_traced(fn):
    tracemalloc.start()
    t0 = time.perf_counter()
    out = fn()
    sec = time.perf_counter() - t0
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return out, sec, peak


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[61, 1000, 2000])
    parser.add_argument("--numpy-max", type=int, default=1000, help="largest size the NumPy baseline runs on")
    args = parser.parse_args(argv)
    # The paper scenario with wrap-around, as in 3GPP system-level studies: every point sees all copies.
    base = radio.Scenario.paper().replace(network={"wrap_around": True})
    radio.compute(base.replace(area={"cells": (4, 4)}))  # compile or load the cached kernel
    rows = []
    for size in args.sizes:
        half = size * base.area.resolution_m / 2
        s = base.replace(area={"cells": (size, size), "origin_m": (-half, -half)})
        points = size * size
        # Small maps take milliseconds: the median of several calls, traced memory from the last.
        times = []
        for _ in range(7 if size <= 300 else 1):
            m, sec, peak = peak_traced(lambda: radio.compute(s))
            times.append(sec)
        sec = sorted(times)[len(times) // 2]
        # The process's peak resident memory so far (Python, NumPy, Numba and the maps).
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        row = {
            "size": size,
            "sky_s": sec,
            "sky_rate": points * N_CELLS / sec,
            "sky_peak_mb": peak / 2**20,
            "rss_mb": rss / 1024,
        }
        if size <= args.numpy_max:
            (ref, _), nsec, npeak = peak_traced(lambda: sinr_map_numpy(s))
            row.update(
                np_s=nsec,
                np_rate=points * N_CELLS / nsec,
                np_peak_mb=npeak / 2**20,
                max_diff_db=float(np.max(np.abs(ref - m.sinr_db))),
            )
        rows.append(row)
        print(f"done {size}^2", file=sys.stderr, flush=True)
    from rich.console import Console
    from rich.table import Table

    table = Table(title="Radio map (paper scenario, wrap-around on)")
    for col in (
        "points",
        "skyroute s",
        "M point-cells/s",
        "peak MB (traced)",
        "process peak RSS MB",
        "NumPy s",
        "NumPy M point-cells/s",
        "NumPy peak MB",
        "speed-up",
        "max |diff| dB",
    ):
        table.add_column(col, justify="right")
    for r in rows:
        has_np = "np_s" in r
        table.add_row(
            f"{r['size']}^2",
            f"{r['sky_s']:.3f}",
            f"{r['sky_rate'] / 1e6:.1f}",
            f"{r['sky_peak_mb']:.0f}",
            f"{r['rss_mb']:.0f}",
            f"{r['np_s']:.2f}" if has_np else "-",
            f"{r['np_rate'] / 1e6:.1f}" if has_np else "-",
            f"{r['np_peak_mb']:.0f}" if has_np else "-",
            f"{r['np_s'] / r['sky_s']:.1f}x" if has_np else "-",
            f"{r['max_diff_db']:.1e}" if has_np else "-",
        )
    Console(width=160).print(table)
    bad = [r for r in rows if r.get("max_diff_db", 0.0) > 1e-6]
    print(f"agreement with the NumPy implementation: {len(rows) - len(bad)} of {len(rows)} maps within 1e-6 dB")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
