"""The SKYMAP head-to-head: its benchmark rebuilt, every row of its tables, and exact length budgets.

SKYMAP (2025) learns each base station's received power in 3-D from 2 % of
the airspace's points and plans on the learned SINR's outage probability.
`run_skymap` rebuilds its benchmark on skyroute's cities
(:mod:`.skymap_city`) or on a city given as arrays, and plans every pair on
one explicit graph (:mod:`skyroute.search.graph`):

- the graph: a node every other 10 m cell (20 m) on every layer where the
  airspace is valid, 26 neighbours, Euclidean edge lengths; an edge whose
  segment passes through a building is refused (skyroute's box LOS), or,
  with ``compat="skymap-code"``, kept when both ends are valid;
- each map's outage length of an edge: the trapezoid ``l (c_u + c_v) / 2``
  over its end nodes (compat), or by default the 10 m grid along it,
  ``l (c_u + 2 c_m + c_v) / 4`` with ``c_m`` at the grid point between the
  ends (linear in altitude between two layers for a vertical step);
- the rows (`ROWS`): the shortest path, the learned maps' paths at
  ``lambda = 8`` (cost ``l (1 + lambda c)``: skyroute's additive model at
  ``alpha = lambda + 1``), the oracle, the least-outage end of the exact front
  on the truth, and the length budgets (`BUDGETS`): the exact least-outage
  path within ``(1 + delta)`` of the shortest beside LB-RAP's bisection on
  ``lambda`` (`BISECTION_MAX_LAMBDA`, `BISECTION_STEPS`), on the learned map
  and on the truth;
- skyroute's own rows (`SCENARIO_ROWS`): each site's power kriged around
  its physics in the city's scenario (:func:`prior_scenario`: the sites and
  buildings an operator knows, no shadowing), its residuals scaled by each
  link's shadowing sd (`SCALED_RESIDUALS`), then planned as the SKYMAP
  rows; one of them on a prior with its sites misplaced.

Every row is scored on the true SINR by both metrics, the node trapezoid and
the 10 m grid along every edge (docs/skymap.md).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..config import BOUND_SLACK
from ..errors import InvalidInputError, NoPathError
from . import skymap_city as cities
from .skymap_city import SkymapCity

__all__ = [
    "BUDGETS",
    "COMPAT",
    "PAPER_TABLE8",
    "PAPER_TABLE9",
    "ROWS",
    "SkymapCityResult",
    "SkymapGraph",
    "SkymapRow",
    "SkymapStudy",
    "build_graph",
    "edge_outage_m",
    "report_markdown",
    "run_city",
    "run_skymap",
    "write_outputs",
]

#: The outage weight of SKYMAP's edge cost ``l (1 + lambda c)``.
LAMBDA = 8.0
#: Outage: SINR below this, dB.
THRESHOLD_DB = 0.0
#: A node every `NODE_STRIDE` cells of the 10 m grid (20 m).
NODE_STRIDE = 2
PAIRS_PER_CITY = 40
MIN_PAIR_DISTANCE_M = 400.0
MIN_PAIR_ALT_M = 60.0
#: Share of the valid points measured, and the measurement noise, dB.
SAMPLE_SHARE = 0.02
SAMPLE_NOISE_DB = 2.0
#: The published code seeds a city's measurement set with this plus the city's seed.
CODE_SAMPLE_SEED = 300
#: Length budgets: a share over the shortest path's length.
BUDGETS = (0.05, 0.10, 0.20)
#: LB-RAP's bisection on lambda: the range's top and the steps.
BISECTION_MAX_LAMBDA = 64.0
BISECTION_STEPS = 12
#: The compat modes (``None``: skyroute's choices): the city's, one list for the city and the study.
COMPAT = cities.COMPATS
#: The robustness prior's error: each site moved by a uniform draw of up to this along x and y, m (per city,
#: from the seed). A per-site power error alone would test nothing: each site's level is fitted to its samples.
PRIOR_SITE_ERROR_M = 20.0
#: skyroute's own learners krige each site's residual scaled by its link's shadowing sd, which the prior's
#: LOS state and height give (``learn(..., scaled_residuals=True)``; docs/skymap.md says what it changes).
SCALED_RESIDUALS = True
#: Pair draws tried before a city is declared too small for its pairs.
_PAIR_TRIES = 200_000

#: The learned models of each site's power: kriging's trend and covariance family, and what it stands for.
#: SKYMAP's Gaussian process has a squared-exponential kernel, the family of the city's Gaussian-filtered
#: shadowing; PR-Kriging is ordinary kriging with a standard (exponential) variogram and no trend. skyroute's
#: own learner takes each site's trend from the city's scenario (its sites and buildings: what an operator
#: knows), so kriging learns only the shadowing, a Gaussian-filtered field: the Gaussian family again.
#: The third field: whether the residuals are kriged scaled by each link's shadowing sd (``scaled_residuals``).
LEARNERS = {
    "learned": ("altitude", "Gaussian", False, "the mean of each altitude layer, Gaussian covariance (the SKYMAP "
                "rows)"),
    "kriging": ("none", "Exponential", False, "a constant, exponential covariance (the PR-Kriging rows)"),
    "skyroute": ("scenario", "Gaussian", SCALED_RESIDUALS, "each site's own power in the city's scenario without "
                 "shadowing, its level fitted, Gaussian covariance"
                 + (", the residuals scaled by each link's shadowing sd" if SCALED_RESIDUALS else "")
                 + " (the skyroute rows)"),
    "skyroute-off": ("scenario", "Gaussian", SCALED_RESIDUALS, f"the same, the prior's sites each moved by up to "
                     f"+-{PRIOR_SITE_ERROR_M:g} m along x and y (the robustness row)"),
}  # fmt: skip
#: The learners whose trend is the city's scenario: a city given as arrays has none, and goes without their rows.
SCENARIO_LEARNERS = tuple(name for name, (trend, *_) in LEARNERS.items() if trend == "scenario")
#: The rows of Table 8, each with what it plans on (the paper's names where it has them).
ROWS = {
    "shortest": "the shortest path",
    "pr-kriging": "per-site ordinary kriging, mean SINR < 0 dB as a hard 0/1 cost (the paper's PR-Kriging)",
    "kriging-risk": "per-site ordinary kriging's own outage probability (the fair baseline)",
    "skymap-mean": "the learned mean SINR < 0 dB as a hard 0/1 cost (SKYMAP-mean)",
    "skymap-risk": "the learned outage probability (SKYMAP-risk)",
    "oracle": "the true outage (the paper's oracle)",
    "least-outage": "the least-outage end of the exact front on the true map, the shortest such",
    "skyroute-mean": "skyroute's learned mean SINR < 0 dB as a hard 0/1 cost (each site kriged around its physics)",
    "skyroute-risk": "skyroute's learned outage probability (each site kriged around its physics)",
    "skyroute-off-risk": "the same with a wrong prior: its sites misplaced (robustness)",
}
#: The rows that plan on a scenario learner's map: row -> (learner, soft: its probability, else its mean's 0/1).
SCENARIO_ROWS = {"skyroute-mean": ("skyroute", False), "skyroute-risk": ("skyroute", True),
                 "skyroute-off-risk": ("skyroute-off", True)}  # fmt: skip
#: The budget rows' planners and the maps they plan on.
BUDGET_PLANNERS = {"lb-rap": "LB-RAP's bisection on lambda", "exact": "the exact least-outage path within the budget"}
BUDGET_MAPS = {"learned": "the learned outage probability", "truth": "the true outage"}

#: The paper's Table 8 (mean over its 200 pairs): node outage share (%) and length (m).
PAPER_TABLE8 = {
    "shortest": (37.3, 532.0),
    "pr-kriging": (16.5, 557.0),
    "skymap-mean": (12.7, 562.0),
    "skymap-risk": (2.5, 598.0),
    "oracle": (1.0, 555.0),
}
#: The published code rerun and scored on the 10 m grid along every edge (outage share, %).
CODE_GRID_TABLE8 = {"skymap-risk": 3.1, "oracle": 5.0}
#: The paper's Table 9 (LB-RAP on the learned map): budget -> node outage share (%) and extra length (%).
PAPER_TABLE9 = {0.05: (10.0, 3.3), 0.10: (5.4, 7.6), 0.20: (2.7, 14.2)}


def budget_row(planner: str, on: str, delta: float) -> str:
    """The name of a budget row: ``"lb-rap/learned/+5%"``."""
    return f"{planner}/{on}/+{100 * delta:g}%"


# -- the graph ------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class SkymapGraph:
    """The planning graph of one city: nodes on the 10 m grid's cells, undirected edges with their lengths.

    Attributes
    ----------
    cells : ndarray of int, (N, 3)
        Each node's cell ``(i, j, k)`` on the city's grid.
    xyz_m : ndarray, (N, 3)
        Each node's position, metres.
    u, v : ndarray of int, (E,)
        The edges' end nodes (``u < v``).
    length_m : ndarray, (E,)
    refused : int
        Edges between valid nodes refused because their segment passes through a building.
    """

    cells: np.ndarray
    xyz_m: np.ndarray
    u: np.ndarray
    v: np.ndarray
    length_m: np.ndarray
    refused: int

    def __repr__(self) -> str:
        return f"SkymapGraph({len(self.cells)} nodes, {len(self.u)} edges, {self.refused} refused)"

    def search_graph(self, outage_m: np.ndarray):
        """The :class:`~skyroute.search.graph.EdgeGraph` of these edges with the per-edge outage `outage_m`."""
        from ..search.graph import EdgeGraph

        # The nodes' coordinates let the searches run A* (the straight line is a lower bound on the length).
        return EdgeGraph.from_edges(len(self.cells), self.u, self.v, self.length_m, outage_m, xyz_m=self.xyz_m)


def _offsets() -> list[tuple[int, int, int]]:
    """The 13 of the 26 neighbour offsets that come first in (i, j, k) order: each undirected edge once."""
    every = [(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1) if (a, b, c) != (0, 0, 0)]
    return [d for d in every if d > (0, 0, 0)]


def build_graph(city, *, compat: str | None = None) -> SkymapGraph:
    """The graph of `city`: valid nodes every `NODE_STRIDE` cells, 26 neighbours, buildings' edges refused.

    With ``compat="skymap-code"`` an edge is kept when both ends are valid,
    as the published code does, though its segment may cross a building.
    """
    valid = np.asarray(city.valid, dtype=bool)[::NODE_STRIDE, ::NODE_STRIDE, :]
    na, nb, nz = valid.shape
    ids = np.full(valid.shape, -1, dtype=np.int64)
    a, b, k = np.nonzero(valid)
    ids[a, b, k] = np.arange(a.size)
    cells = np.column_stack([a * NODE_STRIDE, b * NODE_STRIDE, k])
    xs, zs = np.asarray(city.xs_m, dtype=np.float64), np.asarray(city.zs_m, dtype=np.float64)
    xyz = np.column_stack([xs[cells[:, 0]], xs[cells[:, 1]], zs[cells[:, 2]]])
    us, vs = [], []
    for da, db, dk in _offsets():
        a2, b2, k2 = a + da, b + db, k + dk
        inside = (a2 >= 0) & (a2 < na) & (b2 >= 0) & (b2 < nb) & (k2 >= 0) & (k2 < nz)
        other = np.full(a.size, -1, dtype=np.int64)
        other[inside] = ids[a2[inside], b2[inside], k2[inside]]
        keep = other >= 0
        us.append(np.flatnonzero(keep))
        vs.append(other[keep])
    u, v = np.concatenate(us), np.concatenate(vs)
    refused = 0
    if compat != "skymap-code":
        from ..radio.buildings import line_of_sight

        clear = line_of_sight(city.buildings(), xyz[u], xyz[v])
        refused = int((~clear).sum())
        u, v = u[clear], v[clear]
    flip = u > v
    u, v = np.where(flip, v, u), np.where(flip, u, v)
    order = np.lexsort((v, u))
    u, v = u[order], v[order]
    length = np.linalg.norm(xyz[v] - xyz[u], axis=1)
    return SkymapGraph(cells, xyz, u, v, length, refused)


def edge_outage_m(field_: np.ndarray, soft: bool, cells_u: np.ndarray, cells_v: np.ndarray, length_m: np.ndarray,
                  rule: str) -> np.ndarray:  # fmt: skip
    """The outage length of each segment from cell `cells_u` to cell `cells_v` on a map.

    Parameters
    ----------
    field_ : ndarray, (nx, ny, nz)
        The map on the 10 m grid: an SINR in dB (``soft=False``: outage
        where it is below `THRESHOLD_DB`, a 0/1 cost) or an outage probability
        (``soft=True``). A non-finite SINR counts as outage.
    cells_u, cells_v : ndarray of int, (E, 3)
        The segments' end cells, `NODE_STRIDE` cells apart at most.
    length_m : ndarray, (E,)
    rule : {"node", "grid"}
        ``"node"``: ``l (c_u + c_v) / 2`` (the published code's trapezoid);
        ``"grid"``: ``l (c_u + 2 c_m + c_v) / 4`` with ``c_m`` at the grid
        point halfway, its value (SINR or probability) the mean of the two
        layers' for a vertical step, then thresholded.

    Returns
    -------
    ndarray, (E,)
        Metres in outage (expected metres for a probability).
    """

    def cost(values: np.ndarray) -> np.ndarray:
        if soft:
            return values
        return np.where(np.isfinite(values), values < THRESHOLD_DB, True).astype(float)

    cu = cost(field_[cells_u[:, 0], cells_u[:, 1], cells_u[:, 2]])
    cv = cost(field_[cells_v[:, 0], cells_v[:, 1], cells_v[:, 2]])
    if rule == "node":
        return length_m * (cu + cv) / 2.0
    if rule != "grid":
        raise InvalidInputError(f"the outage rule is node or grid, not {rule!r}.")
    mi = (cells_u[:, 0] + cells_v[:, 0]) // 2
    mj = (cells_u[:, 1] + cells_v[:, 1]) // 2
    mid = (field_[mi, mj, cells_u[:, 2]] + field_[mi, mj, cells_v[:, 2]]) / 2.0
    return length_m * (cu + 2.0 * cost(mid) + cv) / 4.0


# -- the learned maps -----------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class LearnedFields:
    """One learned model's SINR on the city's 10 m grid: the mean (dB) and ``P(SINR < 0 dB)``."""

    name: str
    learned: Any  # the LearnedMap by site
    mean_db: np.ndarray
    p_out: np.ndarray


def _measurements(city, flat: np.ndarray, rsrp_dbm: np.ndarray):
    """The samples as skyroute measurements: the strongest site the serving cell, the others neighbours."""
    import pandas as pd

    from ..measurements import Measurements

    nx, ny, nz = np.shape(city.valid)
    i, rest = np.divmod(flat, ny * nz)
    j, k = np.divmod(rest, nz)
    xs, zs = np.asarray(city.xs_m, dtype=np.float64), np.asarray(city.zs_m, dtype=np.float64)
    serving = np.argmax(rsrp_dbm, axis=1)
    rows = np.arange(flat.size)
    table = pd.DataFrame({"x_m": xs[i], "y_m": xs[j], "alt_m": zs[k], "pci": serving,
                          "rsrp_dbm": rsrp_dbm[rows, serving]})  # fmt: skip
    n_sites = rsrp_dbm.shape[1]
    r, s = np.nonzero(np.arange(n_sites)[None, :] != serving[:, None])
    neighbours = pd.DataFrame({"row": r, "pci": s, "rsrp_dbm": rsrp_dbm[r, s]})
    return Measurements(table, neighbours=neighbours)


def prior_scenario(city, error_seed: int | None = None):
    """The scenario of a built city's mean powers (None for a city given as arrays, which has no seed).

    Its buildings are the city's seed's, its sites at the city's positions
    (rooftop-mounted, as the city's): its per-site powers on the grid are the
    city's `rsrp_mean_dbm` (the shadowing aside). With `error_seed` each site
    is moved by a seeded uniform draw of up to `PRIOR_SITE_ERROR_M` along x
    and y: a wrong prior.
    """
    if getattr(city, "seed", None) is None:
        return None
    xy = np.asarray(city.bs_xyz, dtype=np.float64)[:, :2]
    if error_seed is not None:
        xy = xy + np.random.default_rng(error_seed).uniform(-PRIOR_SITE_ERROR_M, PRIOR_SITE_ERROR_M, xy.shape)
    return cities.city_scenario(int(city.seed), xy)


def learn_fields(city, flat: np.ndarray, rsrp_dbm: np.ndarray, *, name: str, independent: bool,
                 seed: int, scenario=None) -> LearnedFields:  # fmt: skip
    """Learn each site's power as `LEARNERS` [`name`] says, and their SINR on the city's grid.

    A scenario learner's trend is `scenario` (:func:`prior_scenario`), site
    ``s`` its cell ``s``. The outage probability is the Monte Carlo of :meth:`LearnedMap.sinr`
    over the sites' joint predictive law (their learned inter-site
    correlation), or with `independent` over independent sites (the
    published code's draws).
    """
    from ..learn import learn

    trend, model, scaled, _ = LEARNERS[name]
    lm = learn(_measurements(city, flat, rsrp_dbm), "rsrp_dbm", by="pci", trend=trend, model=model, seed=seed,
               min_cell_samples=2, scenario=scenario, scaled_residuals=scaled)  # fmt: skip
    if lm.cells is None or len(lm.cells) < np.shape(rsrp_dbm)[1]:
        raise InvalidInputError("every site needs samples to learn its power from; give more samples.")
    if independent:
        lm = replace(lm, cell_correlation=np.eye(len(lm.cells)))
    nx, ny, nz = np.shape(city.valid)
    xs, zs = np.asarray(city.xs_m, dtype=np.float64), np.asarray(city.zs_m, dtype=np.float64)
    gx, gy, gz = np.meshgrid(xs[:nx], xs[:ny], zs[:nz], indexing="ij")
    noise = float(city.noise_dbm)
    _, _, p = lm.sinr(gx, gy, gz, THRESHOLD_DB, noise_dbm=noise, seed=seed)
    assert p is not None and lm.cells is not None
    # The mean map is the SINR of the sites' mean powers (the Monte Carlo's mean SINR is biased up where two
    # sites are close: the stronger of two noisy draws is stronger than either mean).
    powers = np.stack([lm.cells[pci].predict(gx, gy, gz)[0] for pci in sorted(lm.cells)], axis=-1)
    return LearnedFields(name, lm, cities.sinr_db(powers, noise), p)


# -- pairs and rows -------------------------------------------------------------------------------------------


def draw_pairs(graph: SkymapGraph, count: int, seed: int) -> np.ndarray:
    """`count` seeded node pairs, ``MIN_PAIR_DISTANCE_M`` apart horizontally, both at ``MIN_PAIR_ALT_M`` or higher.

    Both ends in one connected part of the graph; drawn uniformly among the
    eligible nodes, a pair redrawn until it qualifies.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    n = len(graph.cells)
    _, part = connected_components(coo_matrix((np.ones(len(graph.u)), (graph.u, graph.v)), shape=(n, n)),
                                   directed=False)  # fmt: skip
    high = np.flatnonzero(graph.xyz_m[:, 2] >= MIN_PAIR_ALT_M)
    if high.size < 2:
        raise InvalidInputError(f"the city has no two nodes at {MIN_PAIR_ALT_M:g} m or higher to pair.")
    rng = np.random.default_rng(seed)
    pairs: list[tuple[int, int]] = []
    for _ in range(_PAIR_TRIES):
        if len(pairs) == count:
            break
        s, d = high[rng.integers(0, high.size, 2)]
        far = np.hypot(*(graph.xyz_m[s, :2] - graph.xyz_m[d, :2])) >= MIN_PAIR_DISTANCE_M
        if far and part[s] == part[d]:
            pairs.append((int(s), int(d)))
    if len(pairs) < count:
        raise InvalidInputError(
            f"only {len(pairs)} of {count} pairs {MIN_PAIR_DISTANCE_M:g} m apart at {MIN_PAIR_ALT_M:g} m or higher "
            "were found in the city; give fewer pairs or a larger city."
        )
    return np.array(pairs, dtype=np.int64).reshape(-1, 2)


@dataclass(frozen=True)
class SkymapRow:
    """One planner's path for one pair, scored on the truth.

    Attributes
    ----------
    outage_node, outage_grid : float
        The share of the length in true outage: node trapezoid, and the 10 m grid along every edge.
    planned_outage_m : float
        Its outage length on the map it planned on, by the planning rule (NaN for the shortest).
    budget_m : float
        The length budget (NaN outside the budget rows).
    extra_length : float
        The length over the shortest path's, a share.
    """

    city: int
    pair: int
    method: str
    length_m: float
    outage_node: float
    outage_grid: float
    planned_outage_m: float
    budget_m: float
    extra_length: float


@dataclass(frozen=True, eq=False)
class SkymapCityResult:
    """One city's study: its graph, samples, learned fields, pairs, rows and exact fronts on the truth."""

    city_id: int
    city: SkymapCity
    graph: SkymapGraph
    sample_flat: np.ndarray
    learned: LearnedFields
    kriging: LearnedFields
    pairs: np.ndarray
    rows: list[SkymapRow]
    paths: dict[tuple[int, str], np.ndarray]  # (pair, method) -> nodes
    fronts: list[np.ndarray]  # per pair: (F, 2) length and outage length on the truth
    seconds: dict[str, float]
    scenario_fields: dict[str, LearnedFields] = field(default_factory=dict)  # the scenario learners' (if any)


class _Optima:
    """The path of least ``length + lambda * outage`` at any lambda of one pair, with as few searches as it takes.

    The least cost over paths is concave and piecewise linear in lambda, so a
    path optimal at two lambdas is optimal between them, and two paths A and B
    optimal at ``a < b`` are the only optima on ``[a, b]`` when a search where
    their lines cross finds nothing cheaper (A below the crossing, B above).
    A lambda between two such known optima is answered without a search;
    otherwise the crossing is searched, which either certifies them or finds a
    new optimum between. Each answer is an exact optimum at its lambda; of
    paths tied there, it is the one found at a neighbouring lambda.
    """

    def __init__(self, g, src: int, dst: int):
        self.g, self.src, self.dst = g, src, dst
        self.found: dict[float, Any] = {}
        self.certified: set[tuple[float, float]] = set()
        self.searches = 0

    def _search(self, lam: float):
        from ..search.graph import shortest

        self.searches += 1
        return shortest(self.g, self.src, self.dst, weight_outage=lam)

    def search(self, lam: float):
        self.found[lam] = self._search(lam)
        return self.found[lam]

    @staticmethod
    def _same(a, b) -> bool:
        return abs(a.length_m - b.length_m) <= 1e-9 * max(1.0, a.length_m) and abs(
            a.outage_m - b.outage_m
        ) <= 1e-9 * max(1.0, a.length_m)

    def at(self, lam: float):
        while True:
            if lam in self.found:
                return self.found[lam]
            below = [x for x in self.found if x < lam]
            above = [x for x in self.found if x > lam]
            if not below or not above:
                return self.search(lam)
            a, b = max(below), min(above)
            pa, pb = self.found[a], self.found[b]
            if self._same(pa, pb):
                return pa
            cross = (pb.length_m - pa.length_m) / (pa.outage_m - pb.outage_m)
            cross = min(max(cross, a), b)
            if (a, b) in self.certified:
                if lam == cross:
                    return self.search(lam)
                return pa if lam < cross else pb
            probe = self._search(cross)
            line = pa.length_m + cross * pa.outage_m
            if probe.cost >= line - 1e-9 * max(1.0, line):
                self.certified.add((a, b))
            else:
                self.found[cross] = probe


def _bisection(optima: _Optima, budget_m: float):
    """LB-RAP: bisect lambda in [0, BISECTION_MAX_LAMBDA]; the largest-lambda path tried that meets the budget."""
    best = optima.at(0.0)
    lo, hi = 0.0, BISECTION_MAX_LAMBDA
    for _ in range(BISECTION_STEPS):
        mid = (lo + hi) / 2.0
        path = optima.at(mid)
        if path.length_m <= budget_m:
            best, lo = path, mid
        else:
            hi = mid
    return best


def run_city(city, city_id: int, *, pairs: int = PAIRS_PER_CITY, seed: int = 0, compat: str | None = None,
             progress: Callable[[str], None] | None = None) -> SkymapCityResult:  # fmt: skip
    """Every row of both tables for the pairs of one city (see the module)."""
    from ..search.graph import front, least_outage_within, shortest

    say = progress or (lambda _msg: None)
    code = compat == "skymap-code"
    rule = "node" if code else "grid"
    seconds: dict[str, float] = {}
    stream = np.random.SeedSequence([int(seed), int(city_id)]).generate_state(4)
    t0 = time.perf_counter()
    say(f"city {city_id}: the graph")
    graph = build_graph(city, compat=compat)
    seconds["graph"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    flat, rsrp = _samples(city, int(stream[0]), compat, int(city_id))
    say(f"city {city_id}: learning each site's power from {flat.size} samples")
    learned, kriging = (learn_fields(city, flat, rsrp, name=name, independent=code, seed=int(stream[1]))
                        for name in ("learned", "kriging"))  # fmt: skip
    priors = {"skyroute": prior_scenario(city), "skyroute-off": prior_scenario(city, int(stream[3]))}
    scenario_fields = {
        name: learn_fields(city, flat, rsrp, name=name, independent=code, seed=int(stream[1]), scenario=priors[name])
        for name in SCENARIO_LEARNERS
        if priors[name] is not None
    }
    seconds["learning"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    truth = np.asarray(city.sinr_true_db, dtype=np.float64)
    cu, cv = graph.cells[graph.u], graph.cells[graph.v]

    base = graph.search_graph(np.zeros(len(graph.u)))

    def planned(field_: np.ndarray, soft: bool):
        return base.with_outage(edge_outage_m(field_, soft, cu, cv, graph.length_m, rule))

    maps = {
        "truth": planned(truth, False),
        "pr-kriging": planned(kriging.mean_db, False),
        "kriging-risk": planned(kriging.p_out, True),
        "skymap-mean": planned(learned.mean_db, False),
        "skymap-risk": planned(learned.p_out, True),
    }
    plans = {"pr-kriging": "pr-kriging", "kriging-risk": "kriging-risk", "skymap-mean": "skymap-mean",
             "skymap-risk": "skymap-risk", "oracle": "truth"}  # fmt: skip
    for row, (name, soft) in SCENARIO_ROWS.items():
        if name in scenario_fields:
            got = scenario_fields[name]
            maps[row] = planned(got.p_out if soft else got.mean_db, soft)
            plans[row] = row
    budget_maps = {"learned": maps["skymap-risk"], "truth": maps["truth"]}
    given = getattr(city, "pairs", None)
    chosen = np.asarray(given, dtype=np.int64).reshape(-1, 2)[:pairs] if given is not None else None
    pair_nodes = (
        _pairs_to_nodes(graph, city, chosen) if chosen is not None else draw_pairs(graph, pairs, int(stream[2]))
    )
    say(f"city {city_id}: planning {len(pair_nodes)} pairs")

    def plan_pair(p: int, src: int, dst: int):
        """Every row of pair `p`: its rows, paths by method, and the exact front on the truth."""
        rows: list[SkymapRow] = []
        paths: dict[tuple[int, str], np.ndarray] = {}

        def add(method: str, nodes: np.ndarray, planned_m: float, short_m: float, budget_m: float) -> None:
            length, node_share, grid_share = _score(graph, truth, nodes)
            paths[(p, method)] = nodes
            rows.append(SkymapRow(city_id, p, method, length, node_share, grid_share, planned_m, budget_m,
                                  length / short_m - 1.0))  # fmt: skip

        try:
            short = shortest(maps["truth"], src, dst)
        except NoPathError:
            raise InvalidInputError(f"pair {p} of city {city_id} has no path between its nodes.") from None
        add("shortest", short.nodes, math.nan, short.length_m, math.nan)
        for method, on in plans.items():
            path = shortest(maps[on], src, dst, weight_outage=LAMBDA)
            add(method, path.nodes, path.outage_m, short.length_m, math.nan)
        exact_front = front(maps["truth"], src, dst)
        least = min(exact_front, key=lambda f: (f.outage_m, f.length_m))
        add("least-outage", least.nodes, least.outage_m, short.length_m, math.nan)
        for on, g in budget_maps.items():
            optima = _Optima(g, src, dst)
            for delta in BUDGETS:
                budget_m = (1.0 + delta) * short.length_m
                lb = _bisection(optima, budget_m)
                add(budget_row("lb-rap", on, delta), lb.nodes, lb.outage_m, short.length_m, budget_m)
                # On the truth the exact front is at hand: its least-outage point within the budget is the optimum.
                ex = (
                    min((f for f in exact_front if f.length_m <= budget_m + BOUND_SLACK),
                        key=lambda f: (f.outage_m, f.length_m))
                    if on == "truth" else least_outage_within(g, src, dst, budget_m)
                )  # fmt: skip
                add(budget_row("exact", on, delta), ex.nodes, ex.outage_m, short.length_m, budget_m)
        return rows, paths, np.array([(f.length_m, f.outage_m) for f in exact_front])

    # The searches release the GIL: pairs are planned side by side, and gathered in their order.
    with ThreadPoolExecutor(max_workers=_workers()) as pool:
        planned_pairs = list(pool.map(lambda args: plan_pair(*args),
                                      [(p, int(s), int(d)) for p, (s, d) in enumerate(pair_nodes)]))  # fmt: skip
    rows = [r for pr in planned_pairs for r in pr[0]]
    paths = {k: v for pr in planned_pairs for k, v in pr[1].items()}
    fronts = [pr[2] for pr in planned_pairs]
    seconds["planning"] = time.perf_counter() - t0
    return SkymapCityResult(city_id, city, graph, flat, learned, kriging, pair_nodes, rows, paths, fronts, seconds,
                            scenario_fields)  # fmt: skip


def _workers() -> int:
    """Threads planning pairs: the cores this process may use, at most 4."""
    import os

    return max(1, min(4, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1))


def _samples(city, seed: int, compat: str | None, city_id: int) -> tuple[np.ndarray, np.ndarray]:
    """The city's fixed measurement set when it has one, else `SAMPLE_SHARE` of its valid points drawn.

    In compat mode a built city's set is the published code's: seeded with
    300 + the city's seed, as its studies do (`skymap_city.sample`).
    """
    flat = getattr(city, "sample_flat", None)
    if flat is not None:
        return np.asarray(flat, dtype=np.int64), np.asarray(city.sample_rsrp_dbm, dtype=np.float64)
    if compat == "skymap-code" and getattr(city, "stream", None) is not None:
        drawn = cities.sample(city, share=SAMPLE_SHARE, noise_db=SAMPLE_NOISE_DB, seed=CODE_SAMPLE_SEED + city_id,
                              compat=compat)  # fmt: skip
    else:
        drawn = cities.sample(city, share=SAMPLE_SHARE, noise_db=SAMPLE_NOISE_DB, seed=seed)
    return np.asarray(drawn.flat, dtype=np.int64), np.asarray(drawn.rsrp_dbm, dtype=np.float64)


def _pairs_to_nodes(graph: SkymapGraph, city, pairs: np.ndarray) -> np.ndarray:
    """A city's given pairs (flat grid indices ``(i * ny + j) * nz + k``) as graph nodes, each checked."""
    nx, ny, nz = np.shape(city.valid)
    lookup = {(int(i), int(j), int(k)): n for n, (i, j, k) in enumerate(graph.cells)}
    out = np.empty(pairs.shape, dtype=np.int64)
    for p, ends in enumerate(pairs):
        for e, flat in enumerate(ends):
            i, rest = divmod(int(flat), ny * nz)
            j, k = divmod(rest, nz)
            node = lookup.get((i, j, k))
            if node is None:
                raise InvalidInputError(
                    f"pair {p} of the city names grid point {int(flat)} (cell {i}, {j}, {k}), which is not a "
                    f"valid node (every {NODE_STRIDE}nd cell, valid airspace)."
                )
            out[p, e] = node
    return out


def _score(graph: SkymapGraph, truth: np.ndarray, nodes: np.ndarray) -> tuple[float, float, float]:
    """A path's length and its true outage share by the node trapezoid and by the 10 m grid."""
    a, b = graph.cells[nodes[:-1]], graph.cells[nodes[1:]]
    seg = np.linalg.norm(graph.xyz_m[nodes[1:]] - graph.xyz_m[nodes[:-1]], axis=1)
    length = float(seg.sum())
    if length == 0.0:
        return 0.0, 0.0, 0.0
    node = float(edge_outage_m(truth, False, a, b, seg, "node").sum()) / length
    grid = float(edge_outage_m(truth, False, a, b, seg, "grid").sum()) / length
    return length, node, grid


# -- the study ------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class SkymapStudy:
    """The whole study: each city's result, and the settings it ran with."""

    cities: list[SkymapCityResult]
    compat: str | None
    seed: int
    seconds: dict[str, float] = field(default_factory=dict)

    @property
    def rows(self) -> list[SkymapRow]:
        return [r for c in self.cities for r in c.rows]

    def values(self, method: str, what: str, city: int | None = None) -> np.ndarray:
        """A row's `what` (``"outage_node"``, ``"outage_grid"``, ``"length_m"``, ...) over pairs (of `city`)."""
        return np.array([getattr(r, what) for r in self.rows if r.method == method and city in (None, r.city)])


def parse_cities(text: str) -> list[int]:
    """City seeds from ``"1-5"``, ``"3"`` or ``"1,3,5"``."""
    out: list[int] = []
    try:
        for part in str(text).split(","):
            lo, _, hi = part.strip().partition("-")
            a, b = int(lo), int(hi or lo)
            if b < a:
                raise ValueError
            out.extend(range(a, b + 1))
    except ValueError:
        raise InvalidInputError(f"--cities is a range such as 1-5, or seeds such as 1,3; got {text!r}.") from None
    if not out:
        raise InvalidInputError(f"--cities names no city: {text!r}.")
    return sorted(set(out))


def run_skymap(city_ids: Sequence[int] = (1, 2, 3, 4, 5), *, pairs: int = PAIRS_PER_CITY, seed: int = 0,
               compat: str | None = None, city=None,
               progress: Callable[[str], None] | None = None) -> SkymapStudy:  # fmt: skip
    """Build each seeded city (or take `city`, given as arrays) and run every row on its pairs."""
    if compat not in (None, *COMPAT):
        raise InvalidInputError(f"compat is none or {', '.join(COMPAT)}, got {compat!r}.")
    if int(pairs) < 1:
        raise InvalidInputError(f"the pairs a city must be at least 1, got {pairs}.")
    say = progress or (lambda _msg: None)
    results, seconds = [], {}
    t_all = time.perf_counter()
    if city is not None:
        results.append(run_city(city, 0, pairs=pairs, seed=seed, compat=compat, progress=say))
    else:
        for c in city_ids:
            t0 = time.perf_counter()
            say(f"city {c}: building it (buildings, sites, path loss, shadowing)")
            built = cities.build_city(int(c), compat=compat)
            seconds[f"city {c} build"] = time.perf_counter() - t0
            results.append(run_city(built, int(c), pairs=pairs, seed=seed, compat=compat, progress=say))
    for r in results:
        for name, sec in r.seconds.items():
            seconds[name] = seconds.get(name, 0.0) + sec
    seconds["total"] = time.perf_counter() - t_all
    return SkymapStudy(results, compat, int(seed), seconds)


# -- report ---------------------------------------------------------------------------------------------------


def mean_interval(values: np.ndarray) -> tuple[float, float]:
    """The mean and the half-width of its 95 % Student-t interval (0 for one value, NaN for none)."""
    from scipy.stats import t

    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return math.nan, math.nan
    if v.size == 1:
        return float(v[0]), 0.0
    return float(v.mean()), float(t.ppf(0.975, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))


def _pct(values: np.ndarray) -> str:
    m, h = mean_interval(100.0 * np.asarray(values, dtype=np.float64))
    return f"{m:.1f} +- {h:.1f}"


def _metres(values: np.ndarray) -> str:
    m, h = mean_interval(values)
    return f"{m:.0f} +- {h:.0f}"


def table8_lines(study: SkymapStudy) -> list[str]:
    """Table 8 beside the paper's: each row's mean over all pairs with its 95 % interval, then per city."""
    lines = [
        "| row | paper: outage (nodes) | paper: length | outage, nodes (%) | outage, 10 m grid (%) | length (m) |",
        "|---|---|---|---|---|---|",
    ]
    shown = [name for name in ROWS if study.values(name, "length_m").size]  # a row no city has is left out
    for name in shown:
        paper = PAPER_TABLE8.get(name)
        po, pl = (f"{paper[0]:.1f} %", f"{paper[1]:.0f} m") if paper else ("", "")
        lines.append(
            f"| {name} | {po} | {pl} | {_pct(study.values(name, 'outage_node'))} | "
            f"{_pct(study.values(name, 'outage_grid'))} | {_metres(study.values(name, 'length_m'))} |"
        )
    return lines + _per_city_lines(study, shown, "length_m", "length (m)", 1.0)


def _per_city_lines(study: SkymapStudy, methods: list[str], what: str, label: str, scale: float) -> list[str]:
    """Each method's mean outage on the nodes and on the grid, and its `what`, city by city (none for one city)."""
    if len(study.cities) < 2:
        return []
    ids = [c.city_id for c in study.cities]
    lines = ["", f"Per city, mean outage on the nodes / on the 10 m grid (%), and {label}:", "",
             "| row | " + " | ".join(f"city {c}" for c in ids) + " |", "|---|" + "---|" * len(ids)]  # fmt: skip
    for name in methods:
        cells = []
        for c in ids:
            node, grid = study.values(name, "outage_node", c), study.values(name, "outage_grid", c)
            if node.size == 0:
                cells.append("")
                continue
            cells.append(
                f"{100 * node.mean():.1f} / {100 * grid.mean():.1f}, {scale * study.values(name, what, c).mean():.1f}"
            )
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return lines


def table9_lines(study: SkymapStudy) -> list[str]:
    """Table 9 beside the paper's: each budget row's outage and extra length, and what the bisection leaves."""
    lines = [
        "| budget | row | paper: outage / extra | outage, nodes (%) | outage, 10 m grid (%) | extra length (%) | "
        "planned outage (m) |",
        "|---|---|---|---|---|---|---|",
    ]
    for delta in BUDGETS:
        for on in BUDGET_MAPS:
            for planner in BUDGET_PLANNERS:
                name = budget_row(planner, on, delta)
                paper = PAPER_TABLE9[delta] if (planner, on) == ("lb-rap", "learned") else None
                shown = f"{paper[0]:.1f} % / {paper[1]:.1f} %" if paper else ""
                lines.append(
                    f"| +{100 * delta:g} % | {planner} on the {on} | {shown} | "
                    f"{_pct(study.values(name, 'outage_node'))} | {_pct(study.values(name, 'outage_grid'))} | "
                    f"{_pct(study.values(name, 'extra_length'))} | "
                    f"{_metres(study.values(name, 'planned_outage_m'))} |"
                )
    names = [budget_row(p, on, d) for d in BUDGETS for on in BUDGET_MAPS for p in BUDGET_PLANNERS]
    return lines + _per_city_lines(study, names, "extra_length", "extra length (%)", 100.0)


def left_on_the_table(study: SkymapStudy, on: str, delta: float) -> tuple[float, float]:
    """The planned outage LB-RAP leaves over the exact optimum: mean metres, and the share of pairs it is > 0."""
    lb = study.values(budget_row("lb-rap", on, delta), "planned_outage_m")
    ex = study.values(budget_row("exact", on, delta), "planned_outage_m")
    gap = lb - ex
    return float(gap.mean()), float((gap > 1e-9 * np.maximum(1.0, lb)).mean())


def report_markdown(study: SkymapStudy) -> str:
    """The study's report: every number in it computed from `study` or quoted from the paper's tables."""
    first = study.cities[0]
    n_pairs = sum(len(c.pairs) for c in study.cities)
    ids = ", ".join(str(c.city_id) for c in study.cities)
    mode = study.compat or "none (skyroute's choices)"
    rule = "the two end nodes (trapezoid)" if study.compat else "the 10 m grid along each edge"
    graphs = "; ".join(
        f"city {c.city_id}: {len(c.graph.cells)} nodes, {len(c.graph.u)} edges ({c.graph.refused} refused through "
        f"buildings), {c.sample_flat.size} samples"
        for c in study.cities
    )
    drawn = (
        "the pairs given with the city"
        if getattr(first.city, "pairs", None) is not None
        else f"at least {MIN_PAIR_DISTANCE_M:g} m apart horizontally, both ends at {MIN_PAIR_ALT_M:g} m or higher"
    )
    without = [str(c.city_id) for c in study.cities if not c.scenario_fields]
    left_out = (
        f" The rows {', '.join(SCENARIO_ROWS)} are left out for city {', '.join(without)}: a city given as arrays "
        "has no scenario to take their trend from."
        if without
        else ""
    )
    lines = [
        "# SKYMAP head to head: its benchmark rebuilt, and exact length budgets",
        "",
        f"Cities {ids}, {n_pairs} pairs ({drawn}), compat mode {mode}, seed {study.seed}. {graphs}.{left_out}",
        f"Planning: edge cost l (1 + {LAMBDA:g} c), outage scored on {rule}; learned maps: kriging of each site's "
        "power ("
        + "; ".join(f"{name}: {text}" for name, (*_, text) in LEARNERS.items())
        + "), their SINR and outage probability by Monte Carlo over the sites' "
        + (
            "independent laws (the published code's draws)."
            if study.compat
            else "joint law (learned inter-site correlation)."
        )
        + " Every row is scored on the true SINR on the nodes (the paper's metric) and on the 10 m grid along "
        "every edge. Means with their 95 % interval over the pairs.",
        "",
        "## Table 8: planners at lambda = 8",
        "",
        *table8_lines(study),
        "",
        "The published code rerun, scored on the 10 m grid: "
        + ", ".join(f"{k} {v:.1f} %" for k, v in CODE_GRID_TABLE8.items())
        + ".",
        "",
        "## Table 9: length budgets",
        "",
        *table9_lines(study),
        "",
    ]
    for on in BUDGET_MAPS:
        parts = []
        for delta in BUDGETS:
            gap, share = left_on_the_table(study, on, delta)
            parts.append(f"+{100 * delta:g} %: {gap:.1f} m ({100 * share:.0f} % of the pairs)")
        lines.append(f"Outage LB-RAP leaves over the exact optimum on the {on} (planned metres): " + "; ".join(parts)
                     + ".")  # fmt: skip
    risk = study.values("skymap-risk", "extra_length")
    lines += [
        "",
        "The fixed-lambda SKYMAP-risk paths over each budget: "
        + ", ".join(f"+{100 * d:g} %: {100 * (risk > d).mean():.1f} %" for d in BUDGETS)
        + ".",
        "",
        "Time: " + ", ".join(f"{name} {sec:.1f} s" for name, sec in study.seconds.items()) + ".",
        "",
    ]
    return "\n".join(lines)


CSV_COLUMNS = ("city", "pair", "method", "length_m", "outage_node", "outage_grid", "planned_outage_m", "budget_m",
               "extra_length")  # fmt: skip


def pairs_csv(study: SkymapStudy) -> str:
    """Every row of every pair, one line each (`CSV_COLUMNS`; NaN where a column does not apply)."""
    import csv
    import io

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for r in study.rows:
        w.writerow([r.city, r.pair, r.method, f"{r.length_m:.6f}", f"{r.outage_node:.6f}", f"{r.outage_grid:.6f}",
                    f"{r.planned_outage_m:.6f}", f"{r.budget_m:.6f}", f"{r.extra_length:.6f}"])  # fmt: skip
    return buf.getvalue()


# -- figures --------------------------------------------------------------------------------------------------

#: The Table 8 rows the example figure draws, with their colours.
_FIGURE_ROWS = ("shortest", "pr-kriging", "skymap-mean", "skymap-risk", "oracle", "least-outage")


def example_pairs(result: SkymapCityResult, count: int) -> list[int]:
    """The `count` pairs whose exact fronts on the truth have the most points (the richest trade-offs), in order."""
    sizes = [len(f) for f in result.fronts]
    return sorted(sorted(range(len(sizes)), key=lambda p: (-sizes[p], p))[:count])


def plot_city_paths(result: SkymapCityResult, pair: int | None = None):
    """The city's buildings with one pair's paths from above (default: the richest front's), and their profiles."""
    from .. import plot

    plt = plot._pyplot()
    city, g = result.city, result.graph
    if pair is None:
        pair = example_pairs(result, 1)[0]
    fig, (top, side) = plt.subplots(1, 2, figsize=(12.0, 5.4), gridspec_kw={"width_ratios": [1.0, 1.2]})
    h = np.asarray(city.building_height, dtype=np.float64)
    res = float(city.building_res_m)
    image = top.imshow(np.where(h > 0, h, np.nan).T, origin="lower", extent=(0, h.shape[0] * res, 0,
                       h.shape[1] * res), cmap="copper_r")  # fmt: skip
    fig.colorbar(image, ax=top, label="building height (m)", shrink=0.8)
    bs = np.asarray(city.bs_xyz, dtype=np.float64)
    top.plot(bs[:, 0], bs[:, 1], "^", color="red", mec="white", ms=10, label="sites")
    for name, colour in zip(_FIGURE_ROWS, plot.PATH_COLOURS, strict=False):
        nodes = result.paths.get((pair, name))
        if nodes is None:
            continue
        xyz = g.xyz_m[nodes]
        top.plot(xyz[:, 0], xyz[:, 1], "-", color=colour, lw=1.6, label=name)
        along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xyz, axis=0), axis=1))])
        side.plot(along, xyz[:, 2], "-", color=colour, lw=1.6, label=name)
    s, d = g.xyz_m[result.pairs[pair]]
    top.plot(*s[:2], "o", color="white", mec="black", ms=8, zorder=5)
    top.plot(*d[:2], "*", color="white", mec="black", ms=12, zorder=5)
    top.set(xlabel="x (m)", ylabel="y (m)", aspect="equal", title=f"city {result.city_id}, pair {pair}")
    plot.keep_markers_whole(top)
    for z in np.asarray(city.zs_m, dtype=np.float64):
        side.axhline(z, color="0.88", lw=0.6, zorder=0)
    side.set(xlabel="distance along the path (m)", ylabel="altitude (m)", title="altitude profiles")
    side.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    return fig


def plot_slice(result: SkymapCityResult, alt_m: float = 90.0):
    """The true and the learned mean SINR at the layer nearest `alt_m`, on one colour scale, 0 dB contoured."""
    from .. import plot

    plt = plot._pyplot()
    city = result.city
    zs = np.asarray(city.zs_m, dtype=np.float64)
    k = int(np.argmin(np.abs(zs - alt_m)))
    xs = np.asarray(city.xs_m, dtype=np.float64)
    truth = np.asarray(city.sinr_true_db, dtype=np.float64)[:, :, k]
    learned = result.learned.mean_db[:, :, k]
    lo, hi = np.nanpercentile(np.concatenate([truth.ravel(), learned.ravel()]), [1, 99])
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 5.0), sharey=True)
    step = xs[1] - xs[0] if xs.size > 1 else 10.0
    extent = (xs[0] - step / 2, xs[-1] + step / 2, xs[0] - step / 2, xs[-1] + step / 2)
    image = None
    for ax, values, title in ((axes[0], truth, "true SINR"), (axes[1], learned, "learned mean SINR")):
        image = ax.imshow(values.T, origin="lower", extent=extent, cmap="viridis", vmin=lo, vmax=hi)
        ax.contour(xs, xs, values.T, levels=[THRESHOLD_DB], colors="white", linewidths=1.0)
        ax.set(xlabel="x (m)", aspect="equal", title=f"{title} at {zs[k]:g} m")
    nx, ny, nz = np.shape(city.valid)
    i, rest = np.divmod(result.sample_flat, ny * nz)
    j, kk = np.divmod(rest, nz)
    near = kk == k
    axes[1].plot(xs[i[near]], xs[j[near]], ".", color="red", ms=3, label=f"samples at {zs[k]:g} m")
    axes[1].legend(fontsize=8, loc="upper right")
    axes[0].set_ylabel("y (m)")
    fig.colorbar(image, ax=axes, label="SINR (dB); white: 0 dB", shrink=0.85)
    return fig


def plot_fronts(result: SkymapCityResult, pairs: int = 4):
    """The exact length-outage fronts on the truth of the `pairs` richest pairs, with the budget rows' points marked."""
    from .. import plot

    plt = plot._pyplot()
    chosen = example_pairs(result, pairs)
    shown = len(chosen)
    cols = 2 if shown > 1 else 1
    rows_ = math.ceil(shown / cols)
    fig, axes = plt.subplots(rows_, cols, figsize=(5.5 * cols, 4.0 * rows_), squeeze=False)
    by = {(r.pair, r.method): r for r in result.rows}
    for slot in range(rows_ * cols):
        ax = axes[slot // cols][slot % cols]
        if slot >= shown:
            ax.axis("off")
            continue
        p = chosen[slot]
        f = result.fronts[p]
        ax.step(f[:, 0], f[:, 1], where="post", color="0.4", lw=1.2, label="exact front (truth)")
        ax.plot(f[:, 0], f[:, 1], ".", color="0.4", ms=4)
        for delta, colour in zip(BUDGETS, plot.PATH_COLOURS, strict=False):
            ex = by[(p, budget_row("exact", "truth", delta))]
            lb = by[(p, budget_row("lb-rap", "truth", delta))]
            ax.axvline(ex.budget_m, color=colour, ls=":", lw=1.0)
            ax.plot(ex.length_m, ex.planned_outage_m, "o", mfc="none", mec=colour, ms=9,
                    label=f"+{100 * delta:g} %: exact")  # fmt: skip
            ax.plot(lb.length_m, lb.planned_outage_m, "x", color=colour, ms=8, label=f"+{100 * delta:g} %: LB-RAP")
        ax.set(xlabel="length (m)", ylabel="outage length (m)", title=f"city {result.city_id}, pair {p}")
        if slot == 0:
            ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig


OUTPUTS = ("report.md", "pairs.csv", "city.png", "slice_90m.png", "fronts.png")


def write_outputs(study: SkymapStudy, out) -> list[Path]:
    """The report, the per-pair table and the figures of `study` in the folder `out`; returns the paths."""
    from .._atomic import write_text
    from ..plot import save_figure

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_text(out / "report.md", report_markdown(study))
    write_text(out / "pairs.csv", pairs_csv(study))
    first = study.cities[0]
    save_figure(plot_city_paths(first), out / "city.png")
    save_figure(plot_slice(first), out / "slice_90m.png")
    save_figure(plot_fronts(first), out / "fronts.png")
    return [out / name for name in OUTPUTS]
