"""Speed of the explicit-graph searches (skyroute.search.graph) on a graph the size of the SKYMAP study's.

Nodes every 20 m on a 30 x 30 lattice and 9 layers 15 m apart from 30 m,
26 neighbours, each edge's outage length ``l (p(u) + p(v)) / 2`` from a
smooth outage-probability field. For `--pairs` random pairs at least 400 m
apart horizontally: Dijkstra (the graph without its coordinates) and A*
(with them) at weight 0 and 8 against scipy's ``csgraph.dijkstra`` on the
same edge weights (a single-source query, run in the same process), the
exact front, and the least-outage path within 5, 10 and 20 % of the
shortest length. Reports medians and the ratios to scipy.
Run: ``python benchmarks/bench_graph.py [--pairs 10]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import statistics
import time

import numpy as np
import scipy.sparse as sp
from scipy import ndimage
from scipy.sparse.csgraph import dijkstra

from skyroute.search.graph import EdgeGraph, front, least_outage_within, shortest

SHAPE = (30, 30, 9)
SPACING_M = 20.0
ALTITUDES_M = 30.0 + 15.0 * np.arange(SHAPE[2])


def lattice(seed: int) -> EdgeGraph:
    nx, ny, nz = SHAPE
    idx = np.arange(nx * ny * nz).reshape(SHAPE)
    ii, jj, kk = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
    xyz = np.stack([SPACING_M * ii, SPACING_M * jj, ALTITUDES_M[kk]], axis=-1).reshape(-1, 3)
    u, v = [], []
    for d in itertools.product((-1, 0, 1), repeat=3):
        if d <= (0, 0, 0):  # each undirected edge once
            continue
        a = tuple(slice(max(0, -k), n - max(0, k)) for k, n in zip(d, SHAPE, strict=True))
        b = tuple(slice(s.start + k, s.stop + k) for s, k in zip(a, d, strict=True))
        u.append(idx[a].ravel())
        v.append(idx[b].ravel())
    a_, b_ = np.concatenate(u), np.concatenate(v)
    length = np.linalg.norm(xyz[a_] - xyz[b_], axis=1)
    field = ndimage.gaussian_filter(np.random.default_rng(seed).standard_normal(SHAPE), (2.5, 2.5, 1.0))
    p = (1.0 / (1.0 + np.exp(-3.0 * (field / field.std() - 1.0)))).ravel()
    return EdgeGraph.from_edges(idx.size, a_, b_, length, length * (p[a_] + p[b_]) / 2, xyz_m=xyz)


def pairs(g: EdgeGraph, count: int, seed: int) -> list[tuple[int, int]]:
    rng = np.random.default_rng(seed)
    assert g.xyz_m is not None
    out: list[tuple[int, int]] = []
    while len(out) < count:
        s, d = (int(x) for x in rng.integers(0, g.n_nodes, 2))
        if np.hypot(*(g.xyz_m[s, :2] - g.xyz_m[d, :2])) >= 400.0:
            out.append((s, d))
    return out


def timed(f) -> tuple[float, object]:
    t0 = time.perf_counter()
    r = f()
    return time.perf_counter() - t0, r


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    g = lattice(args.seed)
    plain = dataclasses.replace(g, xyz_m=None)  # the same graph without coordinates: Dijkstra, not A*
    print(f"{g}: {SHAPE[0]} x {SHAPE[1]} x {SHAPE[2]} nodes, 26 neighbours")
    warm = pairs(g, 1, 99)[0]
    shortest(g, *warm), front(g, *warm), least_outage_within(g, *warm, 1e9)  # compile or load the kernels
    times: dict[str, list[float]] = {}
    points = []
    for s, d in pairs(g, args.pairs, args.seed + 1):
        for w in (0.0, 8.0):
            t, p = timed(lambda w=w: shortest(plain, s, d, weight_outage=w))
            ta, pa = timed(lambda w=w: shortest(g, s, d, weight_outage=w))
            m = sp.csr_matrix((g.length_m + w * g.outage_m, g.indices, g.indptr), shape=(g.n_nodes,) * 2)
            ts, dist = timed(lambda m=m: dijkstra(m, indices=s))
            for q in (p, pa):
                assert abs(dist[d] - q.cost) <= 1e-9 * dist[d]  # type: ignore[attr-defined]
            times.setdefault(f"dijkstra w={w:g}", []).append(t)
            times.setdefault(f"A* w={w:g}", []).append(ta)
            times.setdefault(f"scipy w={w:g}", []).append(ts)
        t, fr = timed(lambda: front(g, s, d))
        times.setdefault("front", []).append(t)
        points.append(len(fr))  # type: ignore[arg-type]
        for delta in (0.05, 0.10, 0.20):
            t, _ = timed(lambda delta=delta: least_outage_within(g, s, d, (1 + delta) * fr[0].length_m))  # type: ignore[index]
            times.setdefault(f"within +{delta:.0%}", []).append(t)
    med = {k: statistics.median(v) for k, v in times.items()}
    for k, v in med.items():
        print(f"{k:>16}: {1e3 * v:8.1f} ms (median of {len(times[k])})")
    for w in ("0", "8"):
        print(
            f"dijkstra / scipy at w={w}: {med[f'dijkstra w={w}'] / med[f'scipy w={w}']:.2f}, "
            f"A* / scipy {med[f'A* w={w}'] / med[f'scipy w={w}']:.2f}"
        )
    print(f"front points: median {statistics.median(points):g}, max {max(points)}")


if __name__ == "__main__":
    main()
