"""Planning: 2-D and 3-D searches, the label search and Pareto front, distance fields and plan_many, with peers.

Peers on the same map and the same additive edge costs (benchmarks/bench_planners.py):
SciPy's ``csgraph.dijkstra`` (its query, graph built in setup), scikit-image's
``MCP_Geometric``, pyastar2d (a simpler cost model, reported as such there).
"""

from __future__ import annotations

import contextlib
import sys
import time
from pathlib import Path

import numpy as np

from ._paired import missing, ratio

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

SIZE = 512
ALPHA = 10.0
#: Paired repeats of the single-threaded searches' ratios, timed by CPU time (`_paired.ratio`).
SEARCH_REPEATS = 9


def _map(size: int):
    """A correlated-outage map (45 % outage) and a corner-to-corner pair in its largest served region."""
    from scipy.ndimage import label

    from skyroute.synthetic import correlated_outage

    qm = correlated_outage((size, size), outage_share=0.45, correlation_cells=max(2.0, size / 60), seed=size)
    regions, _ = label(~qm.outage, structure=np.ones((3, 3)))
    largest = np.argmax(np.bincount(regions.ravel())[1:]) + 1
    served = np.argwhere(regions == largest)
    src = tuple(int(v) for v in served[np.argmin(served.sum(axis=1))])
    dst = tuple(int(v) for v in served[np.argmax(served.sum(axis=1))])
    return qm, src, dst


class Search2D:
    """Dijkstra and A* on a 512^2 map, each against its peers."""

    timeout = 600
    warmup_time = 0.0

    def setup(self):
        from bench_planners import additive_graph, cell_costs

        import skyroute

        self.qm, self.src, self.dst = _map(SIZE)
        self.plan = skyroute.plan
        self.graph = additive_graph(self.qm, ALPHA)
        self.costs = cell_costs(self.qm, ALPHA)
        self.weights = np.where(self.qm.outage, np.float32(ALPHA), 1.0).astype(np.float32)
        self.dijkstra()
        self.astar()

    def dijkstra(self):
        self.plan(self.qm, self.src, self.dst, alpha=ALPHA, algorithm="dijkstra")

    def astar(self):
        self.plan(self.qm, self.src, self.dst, alpha=ALPHA, algorithm="astar")

    def scipy(self):
        from scipy.sparse.csgraph import dijkstra

        n = self.qm.shape[1]
        dijkstra(self.graph, indices=self.src[0] * n + self.src[1], min_only=True)

    def mcp(self):
        from skimage.graph import MCP_Geometric

        res = self.qm.resolution_m
        MCP_Geometric(self.costs, fully_connected=True, sampling=(res, res)).find_costs([self.src], ends=[self.dst])

    def pyastar2d(self):
        import pyastar2d

        pyastar2d.astar_path(self.weights, self.src, self.dst, allow_diagonal=True)

    def time_dijkstra(self):
        self.dijkstra()

    def time_astar(self):
        self.astar()

    def time_peer_scipy_dijkstra(self):
        self.scipy()

    def time_peer_skimage_mcp(self):
        self.mcp()

    def time_peer_pyastar2d(self):
        self.pyastar2d()

    def track_dijkstra_over_scipy(self):
        return ratio(self.dijkstra, self.scipy, SEARCH_REPEATS, time.process_time)

    def track_dijkstra_over_skimage_mcp(self):
        return ratio(self.dijkstra, self.mcp, SEARCH_REPEATS, time.process_time)

    def track_astar_over_pyastar2d(self):
        return ratio(self.astar, self.pyastar2d, SEARCH_REPEATS, time.process_time)

    track_dijkstra_over_scipy.unit = "ratio"  # type: ignore[attr-defined]
    track_dijkstra_over_skimage_mcp.unit = "ratio"  # type: ignore[attr-defined]
    track_astar_over_pyastar2d.unit = "ratio"  # type: ignore[attr-defined]


class Search3D:
    """A* through a 128^2 x 8 volume of correlated outage layers."""

    timeout = 600
    warmup_time = 0.0

    def setup(self):
        import skyroute

        if not hasattr(skyroute, "QualityVolume"):
            raise missing("QualityVolume")
        from skyroute.synthetic import correlated_outage

        layers = [
            correlated_outage((128, 128), outage_share=0.4, correlation_cells=3.0, seed=k).outage for k in range(8)
        ]
        self.qv = skyroute.QualityVolume.from_outage(np.stack(layers, axis=2), 10.0, tuple(30.0 * k for k in range(8)))
        self.plan = skyroute.plan
        self.src, self.dst = (0, 0, 0), (127, 127, 7)
        self.qv.outage[0, 0, :] = False
        self.qv.outage[127, 127, :] = False
        self.time_astar()

    def time_astar(self):
        self.plan(self.qv, self.src, self.dst, alpha=ALPHA, algorithm="astar")


class ParetoFront:
    """The label search's Pareto front of (length, outage distance) on a 96^2 map."""

    timeout = 600
    warmup_time = 0.0

    def setup(self):
        import skyroute

        self.qm, self.src, self.dst = _map(96)
        self.pareto = skyroute.pareto
        self.time_pareto()

    def time_pareto(self):
        self.pareto(self.qm, self.src, self.dst)


class Fields:
    """A full distance field from one cell of the 512^2 map, against SciPy's single-source Dijkstra."""

    timeout = 600
    warmup_time = 0.0

    def setup(self):
        from bench_planners import additive_graph

        import skyroute

        if not hasattr(skyroute, "distance_field"):
            raise missing("distance_field")
        self.qm, self.src, _ = _map(SIZE)
        self.field = skyroute.distance_field
        self.graph = additive_graph(self.qm, ALPHA)
        self.ours()

    def ours(self):
        self.field(self.qm, self.src, alpha=ALPHA, predecessors=False)

    def scipy(self):
        from scipy.sparse.csgraph import dijkstra

        n = self.qm.shape[1]
        dijkstra(self.graph, indices=self.src[0] * n + self.src[1])

    def time_distance_field(self):
        self.ours()

    def track_distance_field_over_scipy(self):
        return ratio(self.ours, self.scipy, SEARCH_REPEATS, time.process_time)

    track_distance_field_over_scipy.unit = "ratio"  # type: ignore[attr-defined]


class PlanMany:
    """16 pairs from 4 sources on a 256^2 map with plan_many, against 16 calls of plan."""

    timeout = 600
    warmup_time = 0.0

    def setup(self):
        import skyroute

        if not hasattr(skyroute, "plan_many"):
            raise missing("plan_many")
        self.qm, _, _ = _map(256)
        served = np.argwhere(~self.qm.outage)
        rng = np.random.default_rng(0)
        # 4 sources with 4 destinations each: plan_many searches once per source, a loop of plan once per pair.
        picks = [tuple(int(v) for v in c) for c in served[rng.choice(len(served), 20, replace=False)]]
        self.pairs = [(picks[s], picks[4 + 4 * s + d]) for s in range(4) for d in range(4)]
        self.plan, self.plan_many = skyroute.plan, skyroute.plan_many
        self.many()

    def many(self):
        self.plan_many(self.qm, self.pairs, alpha=ALPHA, return_errors=True)

    def one_by_one(self):
        for a, b in self.pairs:
            with contextlib.suppress(Exception):  # an unreachable pair counts as done, as with return_errors
                self.plan(self.qm, a, b, alpha=ALPHA, algorithm="dijkstra")

    def time_plan_many(self):
        self.many()

    def track_plan_many_over_plan_loop(self):
        return ratio(self.many, self.one_by_one, repeats=3)

    track_plan_many_over_plan_loop.unit = "ratio"  # type: ignore[attr-defined]
