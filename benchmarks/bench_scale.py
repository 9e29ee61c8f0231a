"""Measured costs of a large study, and their extrapolation (the figures of docs/scaling.md).

The study: a 20 km x 20 km network at 10 m (2000 x 2000 cells), its sites
on a hexagonal grid of 1 km inter-site distance read from a sites file
(three cells a site), 5 heights, 10,000 pairs (100 depots x 100 delivery
points), one alpha. What is measured here, on this machine:

- radio: the rows of the map at one height (a band of rows of the full
  2000-column map, in-process and as row tiles on a 2-worker LocalCluster);
- search: on a 2000 x 2000 correlated outage map (the search's time does not
  depend on where the outage is), one ``plan_many`` from a depot to 100
  delivery points, and A* plans between random pairs;
- I/O: a sweep's run log (``metrics.partial.csv`` and ``runs.partial.jsonl``), per run.

The per-unit figures are then scaled to the whole study. Run:
``python benchmarks/bench_scale.py [--rows 16]``.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path

import numpy as np
from bench_many import timed

import skyroute
from skyroute.cli._options import duration_text
from skyroute.experiments import cluster
from skyroute.experiments.sweep import DEFAULT_RULES, Pair, RunLog, jobs_of, run_job, run_jobs, settings_of
from skyroute.radio import Scenario, prepare
from skyroute.synthetic import correlated_outage

SIDE_M, RES_M, ISD_M = 20_000.0, 10.0, 1000.0
HEIGHTS, PAIRS, DEPOTS = 5, 10_000, 100


def sites_file(folder: Path) -> tuple[Path, int]:
    """A hexagonal grid of three-cell sites over the area; returns the file and the number of sites."""
    rows = ["site,cell,x_m,y_m,height_m,azimuth_deg,mechanical_tilt_deg,electrical_tilt_deg,tx_power_dbm"]
    n_sites = 0
    dy = ISD_M * math.sqrt(3) / 2
    for r in range(int(SIDE_M / dy) + 1):
        for c in range(int(SIDE_M / ISD_M) + 1):
            x, y = c * ISD_M + (ISD_M / 2 if r % 2 else 0.0), r * dy
            if x > SIDE_M or y > SIDE_M:
                continue
            for k, az in enumerate((30.0, 150.0, 270.0)):
                rows.append(f"s{n_sites},s{n_sites}:{k},{x:.1f},{y:.1f},25,{az},0,6,46")
            n_sites += 1
    path = folder / "cells.csv"
    path.write_text("\n".join(rows) + "\n")
    return path, n_sites


def main() -> int:
    from rich.console import Console
    from rich.table import Table

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=16, help="rows of the 2000-column map to compute")
    args = parser.parse_args()
    n = int(SIDE_M / RES_M)
    console = Console(width=140)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        cells, n_sites = sites_file(folder)
        scenario = Scenario.paper().replace(
            network={"layout": "sites", "sites_file": str(cells)},
            area={"cells": (n, n), "resolution_m": RES_M, "origin_m": (0.0, 0.0)},
        )
        inputs = prepare(scenario, altitude_m=120.0)
        inputs.tile(0, 1)  # compile or load the kernel
        radio_s, _ = timed(lambda: inputs.tile(n // 2, n // 2 + args.rows))
        row_s = radio_s / args.rows
        tile_rows = 4 * args.rows
        qm = correlated_outage((n, n), seed=0)
        rng = np.random.default_rng(3)
        depots = [tuple(int(v) for v in rng.integers(0, n, 2)) for _ in range(4)]
        drops = [tuple(int(v) for v in rng.integers(0, n, 2)) for _ in range(PAIRS // DEPOTS)]
        depot = depots[0]
        skyroute.plan_many(qm, [(depot, drops[0])], alpha=1.3)
        many_s, many = timed(lambda: skyroute.plan_many(qm, [(depot, d) for d in drops], alpha=1.3))
        starts = [tuple(int(v) for v in rng.integers(0, n, 2)) for _ in range(10)]
        astar_s, _ = timed(lambda: [skyroute.plan(qm, s, d, alpha=1.3) for s, d in zip(starts, drops, strict=False)])
        astar_s /= len(starts)
        pairs = [Pair(f"p{k}", depot, d) for k, d in enumerate(drops)]
        settings = settings_of(qm)
        job = jobs_of(pairs, settings, [0.0], ["additive"], ["dijkstra"], [1.3])[0]
        runs = run_job(qm, pairs, job, None, 10.0, DEFAULT_RULES)

        # The same work on a 2-worker LocalCluster: radio rows in tiles, and 4 depots' jobs.
        four = [Pair(f"d{a}p{k}", d0, d) for a, d0 in enumerate(depots) for k, d in enumerate(drops)]
        four_jobs = jobs_of(four, settings, [0.0], ["additive"], ["dijkstra"], [1.3])
        here_jobs_s, _ = timed(lambda: [run_job(qm, four, j, None, 10.0, DEFAULT_RULES) for j in four_jobs])
        band = scenario.replace(area={"cells": (tile_rows, n)})
        here_band_s, _ = timed(lambda: prepare(band, altitude_m=120.0).tile(0, tile_rows))
        with cluster.connect(workers=2) as client:
            cluster_s, _ = timed(lambda: cluster.compute_maps(client, band, [120.0], rows_per_task=args.rows))
            jobs_s, _ = timed(lambda: list(run_jobs(settings, four, four_jobs, 10.0, DEFAULT_RULES, client)))
        radio_speedup = here_band_s / cluster_s
        search_speedup = here_jobs_s / jobs_s
        log = RunLog(folder / "sweep", {"bench": True}, resume=False)
        log.start(settings)
        io_s, _ = timed(lambda: [log.add(r) for r in runs])
        log.close()
        io_bytes = sum(p.stat().st_size for p in (folder / "sweep").iterdir())
        io_run_s, io_run_b = io_s / len(runs), io_bytes / len(runs)

    mean_states = float(np.mean([t.n_states for t in many]))
    table = Table(title="Measured on this machine")
    for col in ("what", "measured", "per unit"):
        table.add_column(col, justify="left" if col == "what" else "right")
    table.add_row(f"radio: {args.rows} rows x {n} columns, {n_sites} sites ({3 * n_sites} cells)", f"{radio_s:.2f} s",
                  f"{row_s:.3f} s a row")  # fmt: skip
    table.add_row(f"radio: {tile_rows} rows on a 2-worker LocalCluster (tiles of {args.rows})", f"{cluster_s:.2f} s",
                  f"{radio_speedup:.2f}x in-process")  # fmt: skip
    table.add_row(f"search: plan_many, 1 depot x {len(drops)} drops, {n} x {n}", f"{many_s:.2f} s",
                  f"{many[0].expanded:,} cells closed")  # fmt: skip
    table.add_row(f"search: 4 depots' jobs on a 2-worker LocalCluster ({here_jobs_s:.2f} s in-process)",
                  f"{jobs_s:.2f} s", f"{search_speedup:.2f}x in-process")  # fmt: skip
    table.add_row(f"search: A*, mean of {len(starts)} random pairs", f"{astar_s:.3f} s", "a pair")
    table.add_row(f"I/O: the run log, {len(runs)} runs of {mean_states:.0f} states", f"{io_s:.3f} s",
                  f"{1e3 * io_run_s:.2f} ms, {io_run_b / 1024:.1f} KiB a run")  # fmt: skip
    console.print(table)

    radio_total = HEIGHTS * n * row_s
    search_total = HEIGHTS * DEPOTS * many_s
    io_total = HEIGHTS * PAIRS * io_run_s
    one = radio_total + search_total + io_total
    two_radio, two_search = radio_total / radio_speedup, search_total / search_speedup
    est = Table(title=f"The study: {n} x {n}, {n_sites} sites, {HEIGHTS} heights, {PAIRS:,} pairs ({DEPOTS} depots)")
    for col in ("part", "1 process", "2 workers", "100 workers (estimate)"):
        est.add_column(col, justify="left" if col == "part" else "right")
    est.add_row(
        "radio maps", duration_text(radio_total), duration_text(two_radio), duration_text(radio_total / 100 * 1.1)
    )
    est.add_row(
        "searches (plan_many per depot)",
        duration_text(search_total),
        duration_text(two_search),
        duration_text(search_total / 100 * 1.1),
    )
    est.add_row("I/O (client only)", duration_text(io_total), duration_text(io_total), duration_text(io_total))
    est.add_row(
        "all",
        duration_text(one),
        duration_text(two_radio + two_search + io_total),
        duration_text((radio_total + search_total) / 90 + io_total),
    )
    console.print(est)
    astar_total = duration_text(HEIGHTS * PAIRS * astar_s)
    print(f"A* per pair instead of plan_many per depot: {astar_total} of search in one process")
    print(f"runs.jsonl and metrics.csv of the study: {HEIGHTS * PAIRS * io_run_b / 2**30:.1f} GiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
