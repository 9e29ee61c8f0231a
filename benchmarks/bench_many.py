"""One source, many destinations: `plan_many` against one plan per pair and scikit-image's MCP.

A 2048 x 2048 correlated outage map (``synthetic.correlated_outage``, seed 0),
alpha 1.3, one source and 1000 destinations drawn at random (seed 1). Timed
in one process, on the same map:

- ``skyroute.plan_many`` (one Dijkstra from the source, stopped when the
  1000 destinations are closed, and the 1000 trajectories with their metrics);
- ``skyroute.distance_field`` (the search run over every cell, and 1000 paths
  read off it);
- 1000 separate ``skyroute.plan`` calls (A*, the default);
- scikit-image's ``MCP_Geometric.find_costs`` from the source and 1000
  ``traceback`` calls;
- the reference: one ``skyroute.plan`` Dijkstra corner to corner, and one
  from the source to its farthest destination.

Costs are checked against each other (to 1e-9 relative).
Run: ``python benchmarks/bench_many.py [--size 2048] [--destinations 1000]``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

import skyroute
from skyroute.synthetic import correlated_outage

ALPHA = 1.3


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def main() -> int:
    from rich.console import Console
    from rich.table import Table
    from skimage.graph import MCP_Geometric

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=2048)
    parser.add_argument("--destinations", type=int, default=1000)
    args = parser.parse_args()
    n = args.size
    qm = correlated_outage((n, n), seed=0)
    rng = np.random.default_rng(1)
    src = tuple(int(v) for v in rng.integers(0, n, 2))
    dsts = [tuple(int(v) for v in rng.integers(0, n, 2)) for _ in range(args.destinations)]
    pairs = [(src, d) for d in dsts]
    skyroute.plan_many(qm, pairs[:2], alpha=ALPHA)  # compile or load the kernels
    skyroute.plan(qm, src, dsts[0], alpha=ALPHA)

    rows: list[tuple[str, float]] = []
    corner_s, _ = timed(lambda: skyroute.plan(qm, (0, 0), (n - 1, n - 1), alpha=ALPHA, algorithm="dijkstra"))
    far = max(dsts, key=lambda d: math.hypot(d[0] - src[0], d[1] - src[1]))
    far_s, _ = timed(lambda: skyroute.plan(qm, src, far, alpha=ALPHA, algorithm="dijkstra"))
    many_s, many = timed(lambda: skyroute.plan_many(qm, pairs, alpha=ALPHA))
    rows.append(("skyroute plan_many", many_s))

    def field_paths():
        field = skyroute.distance_field(qm, src, alpha=ALPHA)
        return field, [field.path_to(d) for d in dsts]

    field_s, (field, _) = timed(field_paths)
    rows.append(("skyroute distance_field + path_to", field_s))
    single_s, singles = timed(lambda: [skyroute.plan(qm, src, d, alpha=ALPHA) for d in dsts])
    rows.append((f"{len(dsts)} x skyroute plan (A*)", single_s))

    def mcp():
        m = MCP_Geometric(np.where(qm.outage, ALPHA, 1.0), fully_connected=True, sampling=(qm.resolution_m,) * 2)
        cum, _ = m.find_costs([src])
        return cum, [m.traceback(d) for d in dsts]

    mcp_s, (cum, _) = timed(mcp)
    rows.append(("skimage MCP_Geometric find_costs + traceback", mcp_s))

    costs = np.array([t.cost for t in many])
    agree = (
        np.allclose(costs, [t.cost for t in singles], rtol=1e-9)
        and np.allclose(costs, [field.cost[d] for d in dsts], rtol=1e-9)
        and np.allclose(costs, [cum[d] for d in dsts], rtol=1e-9)
    )
    table = Table(title=f"1 source x {len(dsts)} destinations, {n} x {n}, alpha {ALPHA}")
    for col in ("method", "seconds", "vs plan_many", "vs 1 Dijkstra corner to corner", "vs 1 Dijkstra to the farthest"):
        table.add_column(col, justify="left" if col == "method" else "right")
    for name, sec in rows:
        table.add_row(name, f"{sec:.3f}", f"{sec / many_s:.2f}x", f"{sec / corner_s:.2f}x", f"{sec / far_s:.2f}x")
    table.add_row("1 skyroute Dijkstra, corner to corner", f"{corner_s:.3f}", "", "1.00x", "")
    table.add_row("1 skyroute Dijkstra, source to farthest", f"{far_s:.3f}", "", "", "1.00x")
    Console(width=160).print(table)
    print(f"source {src}; the one search closed {many[0].expanded:,} of {n * n:,} cells")
    print("costs agree (plan_many, plans, field, MCP) to 1e-9:", agree)
    return 0 if agree else 1


if __name__ == "__main__":
    sys.exit(main())
