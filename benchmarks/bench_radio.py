"""Radio-map speed and memory: the float32 and float64 kernels against a straightforward NumPy implementation.

All run in this process on the paper's scenario with wrap-around over
square areas of 61^2, 1000^2 and 2000^2 points (or on the pinned scenario of
``paper_b76e915.toml`` with ``--pinned``). Reports point-cells per second
(points x 57 cells / seconds) and peak memory. The NumPy implementation runs
up to ``--numpy-max`` points a side; where it runs, the float64 kernel must
agree within 1e-6 dB and the float32 one within its stated 1e-4 dB.
Run: ``python benchmarks/bench_radio.py [--sizes 61 1000 2000] [--threads N]``.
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
from skyroute.radio._fast import FAST_TOLERANCE_DB  # noqa: E402

N_CELLS = 57
PINNED = Path(__file__).with_name("paper_b76e915.toml")
EXACT_TOLERANCE_DB = 1e-6


def peak_traced(fn):
    tracemalloc.start()
    t0 = time.perf_counter()
    out = fn()
    sec = time.perf_counter() - t0
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return out, sec, peak


def _timed(s, exact, repeats):
    """The map, the median seconds of `repeats` calls and the traced peak of the last."""
    times = []
    for _ in range(repeats):
        m, sec, peak = peak_traced(lambda: radio.compute(s, exact=exact))
        times.append(sec)
    return m, sorted(times)[len(times) // 2], peak


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[61, 1000, 2000])
    parser.add_argument("--numpy-max", type=int, default=1000, help="largest size the NumPy baseline runs on")
    parser.add_argument("--pinned", action="store_true", help=f"the pinned scenario {PINNED.name} (2000^2) only")
    parser.add_argument("--threads", type=int, default=None, help="Numba threads (default: all)")
    args = parser.parse_args(argv)
    if args.threads is not None:
        import numba

        numba.set_num_threads(args.threads)
    if args.pinned:
        pinned = radio.Scenario.from_toml(PINNED)
        cases = [(pinned.area.cells[0], pinned)]
    else:
        # The paper scenario with wrap-around, as in 3GPP system-level studies: every point sees all copies.
        base = radio.Scenario.paper().replace(network={"wrap_around": True})
        cases = []
        for size in args.sizes:
            half = size * base.area.resolution_m / 2
            cases.append((size, base.replace(area={"cells": (size, size), "origin_m": (-half, -half)})))
    for _, s in cases:  # compile or load the cached kernels
        small = s.replace(area={"cells": (4, 4)})
        radio.compute(small)
        radio.compute(small, exact=True)
    rows = []
    for size, s in cases:
        points = size * size
        # Small maps take milliseconds: the median of several calls, traced memory from the last.
        repeats = 7 if size <= 300 else 1
        fast, f_sec, f_peak = _timed(s, False, repeats)
        exact, e_sec, e_peak = _timed(s, True, repeats)
        # The process's peak resident memory so far (Python, NumPy, Numba and the maps).
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        row = {
            "size": size,
            "fast_s": f_sec,
            "fast_peak_mb": f_peak / 2**20,
            "exact_s": e_sec,
            "rss_mb": rss / 1024,
            "fast_vs_exact_db": float(np.max(np.abs(fast.sinr_db - exact.sinr_db))),
        }
        if size <= args.numpy_max:
            (ref, _), nsec, _ = peak_traced(lambda: sinr_map_numpy(s))
            row.update(
                np_s=nsec,
                exact_diff_db=float(np.max(np.abs(ref - exact.sinr_db))),
                fast_diff_db=float(np.max(np.abs(ref - fast.sinr_db))),
            )
        rows.append(row)
        print(f"done {size}^2", file=sys.stderr, flush=True)
    from rich.console import Console
    from rich.table import Table

    title = f"Radio map ({PINNED.name if args.pinned else 'paper scenario, wrap-around on'})"
    table = Table(title=title)
    for col in (
        "points",
        "float32 s",
        "M point-cells/s",
        "peak MB (traced)",
        "float64 s",
        "M point-cells/s",
        "float32 speed-up",
        "process peak RSS MB",
        "NumPy s",
        "|f32 - f64| dB",
        "|f64 - NumPy| dB",
        "|f32 - NumPy| dB",
    ):
        table.add_column(col, justify="right")
    for r in rows:
        has_np = "np_s" in r
        points = r["size"] ** 2
        table.add_row(
            f"{r['size']}^2",
            f"{r['fast_s']:.3f}",
            f"{points * N_CELLS / r['fast_s'] / 1e6:.1f}",
            f"{r['fast_peak_mb']:.0f}",
            f"{r['exact_s']:.3f}",
            f"{points * N_CELLS / r['exact_s'] / 1e6:.1f}",
            f"{r['exact_s'] / r['fast_s']:.1f}x",
            f"{r['rss_mb']:.0f}",
            f"{r['np_s']:.2f}" if has_np else "-",
            f"{r['fast_vs_exact_db']:.1e}",
            f"{r['exact_diff_db']:.1e}" if has_np else "-",
            f"{r['fast_diff_db']:.1e}" if has_np else "-",
        )
    Console(width=200).print(table)
    compared = [r for r in rows if "np_s" in r]
    bad = [r for r in compared if r["exact_diff_db"] > EXACT_TOLERANCE_DB or r["fast_diff_db"] > FAST_TOLERANCE_DB]
    bad_pair = [r for r in rows if r["fast_vs_exact_db"] > FAST_TOLERANCE_DB]
    print(
        f"agreement with the NumPy implementation: {len(compared) - len(bad)} of {len(compared)} compared maps "
        f"(float64 within {EXACT_TOLERANCE_DB:g} dB, float32 within {FAST_TOLERANCE_DB:g} dB); "
        f"{len(rows) - len(compared)} larger than --numpy-max {args.numpy_max} not compared; "
        f"float32 within {FAST_TOLERANCE_DB:g} dB of float64 on {len(rows) - len(bad_pair)} of {len(rows)} maps"
    )
    return 1 if bad or bad_pair else 0


if __name__ == "__main__":
    sys.exit(main())
