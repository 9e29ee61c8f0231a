"""Speed of the exact trade-offs: the Pareto front and an outage-run bound.

Maps: the paper's scenario (61 x 61 cells of 10 m at 200 m, full load, with
and without wrap-around), a 512 x 512 and a 1000 x 1000 spatially correlated
outage map (45 % outage). Reports the median time, the number of front points
and of labels created and kept, the search's arrays and the process's peak
memory, and a bound on the longest outage that no path meets (its answer is
the least reachable value). On the two large maps the front is also found by
the forward search alone, on the same input, for the ratio.
Run: ``python benchmarks/bench_tradeoffs.py [--no-large]``.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import sys
import time

import numpy as np

import skyroute
from skyroute import radio
from skyroute.search import pareto_paths
from skyroute.synthetic import correlated_outage


def timed(fn, repeats):
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def corners(qm):
    served = np.argwhere(~qm.outage)
    return (
        tuple(int(v) for v in served[np.argmin(served.sum(1))]),
        tuple(int(v) for v in served[np.argmax(served.sum(1))]),
    )


def main():
    from rich.console import Console
    from rich.table import Table

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--no-large", action="store_true", help="Leave out the 1000 x 1000 map (about a minute and a half)."
    )
    args = parser.parse_args()
    skyroute.pareto(correlated_outage((8, 8)), (0, 0), (7, 7))  # compile or load the cache
    skyroute.plan(correlated_outage((8, 8)), (0, 0), (7, 7), max_qod_s=100)
    maps = {
        "paper 61^2": radio.compute(radio.Scenario.paper()).quality_map(),
        "paper 61^2, wrap-around": radio.compute(radio.Scenario.packaged("paper-wraparound")).quality_map(),
        "correlated 512^2": correlated_outage((512, 512), outage_share=0.45, correlation_cells=512 / 60, seed=512),
    }
    if not args.no_large:
        maps["correlated 1000^2"] = correlated_outage((1000, 1000), seed=0)
    table = Table(title="Exact trade-offs (median of repeats)")
    for col in ("map", "query", "median s", "result", "labels (kept)", "search MiB", "process peak MiB"):
        table.add_column(col, justify="right" if col not in ("map", "query") else "left")
    for name, qm in maps.items():
        src, dst = corners(qm)
        repeats = 5 if qm.shape[0] < 100 else (3 if qm.shape[0] < 600 else 1)
        sec, found = timed(lambda: pareto_paths(qm, src, dst), repeats)
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        table.add_row(
            name,
            f"full front {src} -> {dst}",
            f"{sec:.4f}",
            f"{len(found.paths)} points",
            f"{found.labels:,} ({found.kept:,})",
            f"{found.memory_bytes / 2**20:,.0f}",
            f"{peak:,.0f}",
        )
        if qm.shape[0] >= 500:
            # The same front by the forward search alone, on the same input: the two halves' gain.
            one_sec, one = timed(lambda: pareto_paths(qm, src, dst, bidirectional=False), repeats)
            same = len(one.paths) == len(found.paths)
            table.add_row(
                name,
                "full front, forward search alone",
                f"{one_sec:.4f}",
                f"{len(one.paths)} points ({'same front' if same else 'A DIFFERENT FRONT'}); "
                f"bidirectional {one_sec / sec:.2f}x faster",
                f"{one.labels:,} ({one.kept:,})",
                f"{one.memory_bytes / 2**20:,.0f}",
                "",
            )
        shortest = skyroute.evaluate(qm, found.paths[0])
        for bound_s in (5.0, shortest.max_qod_s / 2):

            def query():
                try:
                    return skyroute.plan(qm, src, dst, max_qod_s=bound_s)
                except skyroute.InfeasibleConstraintError as err:
                    return err

            sec, t = timed(query, repeats)
            result = str(t) if isinstance(t, Exception) else f"{t.length_m:.1f} m, longest outage {t.max_qod_s:.1f} s"
            table.add_row(
                name,
                f"max_qod_s = {bound_s:.1f}",
                f"{sec:.4f}",
                result,
                "-" if isinstance(t, Exception) else f"{t.expanded:,}",
                "",
                "",
            )
    Console(width=200).print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
