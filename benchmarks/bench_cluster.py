"""A 200-run sweep in-process and on a two-worker Dask LocalCluster: the same metrics.csv, and the wall times.

The map is ``synthetic.correlated_outage((1024, 1024), seed=0)``; 10 pairs
drawn at random (seed 2, no shared sources), 10 alphas from 1 to 3, the
additive model, Dijkstra and A*: 200 runs. The sweep runs through
:func:`skyroute.experiments.sweep.iter_runs`, as ``skyroute sweep`` does,
once in this process and once with a client of a ``LocalCluster`` of 2
worker processes (its start, and the workers' warm-up, timed apart).
Run: ``python benchmarks/bench_cluster.py [--size 1024] [--workers 2]``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from skyroute.experiments import cluster
from skyroute.experiments.sweep import Pair, iter_runs, write_metrics
from skyroute.synthetic import correlated_outage

ALPHAS = [1.0 + 0.2 * k for k in range(10)]


def main() -> int:
    from rich.console import Console
    from rich.table import Table

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    n = args.size
    qm = correlated_outage((n, n), seed=0)
    rng = np.random.default_rng(2)
    pairs = [
        Pair(f"p{k}", tuple(rng.integers(0, n, 2).tolist()), tuple(rng.integers(0, n, 2).tolist())) for k in range(10)
    ]
    options = dict(algorithms=("dijkstra", "astar"), models=("additive",))
    list(iter_runs(qm, pairs[:1], [1.0], **options))  # compile or load the kernels here

    t0 = time.perf_counter()
    here = list(iter_runs(qm, pairs, ALPHAS, **options))
    here_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    with cluster.connect(workers=args.workers) as client:
        start_s = time.perf_counter() - t0
        t1 = time.perf_counter()
        there = list(iter_runs(qm, pairs, ALPHAS, client=client, **options))
        there_s = time.perf_counter() - t1
    total_s = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        a, b = Path(tmp) / "a.csv", Path(tmp) / "b.csv"
        write_metrics(here, a)
        write_metrics(there, b)
        same = a.read_bytes() == b.read_bytes()
    table = Table(title=f"{len(here)} runs, {n} x {n}, {args.workers}-worker LocalCluster")
    for col in ("where", "seconds", "vs in-process"):
        table.add_column(col, justify="left" if col == "where" else "right")
    table.add_row("in-process", f"{here_s:.2f}", "1.00x")
    table.add_row("cluster: the sweep", f"{there_s:.2f}", f"{there_s / here_s:.2f}x")
    table.add_row("cluster: start and warm-up", f"{start_s:.2f}", "")
    table.add_row("cluster: all (as skyroute sweep --workers)", f"{total_s:.2f}", f"{total_s / here_s:.2f}x")
    Console(width=120).print(table)
    print("metrics.csv identical:", same)
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
