"""Exact searches on an explicit graph (skyroute.search.graph) against independent oracles.

Dijkstra against scipy.sparse.csgraph; the front and the length budget
against every simple path enumerated by networkx (a path with a repeated
node is never better in both costs, all costs being >= 0).
"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from skyroute.errors import InfeasibleConstraintError, InvalidInputError, NoPathError, SearchLimitError
from skyroute.search import SearchBudget
from skyroute.search.graph import EdgeGraph, GraphPath, front, least_outage_within, shortest, shortest_paths

TOL = 1e-9


def _random_edges(seed: int, n: int, m: int, *, integer: bool = False, directed: bool = False):
    """`m` distinct edges on `n` nodes (no loops; undirected ones listed once), lengths and outage lengths.

    Integer costs (lengths 1 to 3, outage 0 to the length) make many ties.
    """
    rng = np.random.default_rng(seed)
    seen: set[tuple[int, int]] = set()
    while len(seen) < m:
        a, b = (int(x) for x in rng.integers(0, n, 2))
        if a == b:
            continue
        seen.add((a, b) if directed else (min(a, b), max(a, b)))
    u, v = (np.array(x) for x in zip(*sorted(seen), strict=True))
    if integer:
        length = rng.integers(1, 4, m).astype(float)
        outage = np.floor(rng.uniform(0, length + 1)).clip(max=length)
    else:
        length = rng.uniform(1.0, 10.0, m)
        outage = length * rng.choice([0.0, 0.3, 1.0, rng.uniform()], m)
    return u, v, length, outage


def _check_path(g: EdgeGraph, p: GraphPath, src: int, dst: int, weight: float = 0.0) -> None:
    """`p` runs from `src` to `dst` along edges of `g`, and its costs are the sums of theirs."""
    assert p.nodes[0] == src and p.nodes[-1] == dst
    length = outage = 0.0
    for a, b in zip(p.nodes[:-1], p.nodes[1:], strict=True):
        row = g.indices[g.indptr[a] : g.indptr[a + 1]]
        assert b in row, f"{a}->{b} is not an edge"
        s = g.indptr[a] + int(np.flatnonzero(row == b)[0])
        length += g.length_m[s]
        outage += g.outage_m[s]
    assert p.length_m == pytest.approx(length, rel=TOL, abs=TOL)
    assert p.outage_m == pytest.approx(outage, rel=TOL, abs=TOL)
    if weight:
        assert p.cost == pytest.approx(length + weight * outage, rel=TOL, abs=TOL)


def _nx_graph(u, v, length, outage, directed: bool):
    G = nx.DiGraph() if directed else nx.Graph()
    for a, b, ln, out in zip(u, v, length, outage, strict=True):
        G.add_edge(int(a), int(b), length=float(ln), outage=float(out))
    return G


def _simple_paths(G, src: int, dst: int) -> list[tuple[float, float]]:
    """(length, outage) of every simple path from `src` to `dst`."""
    if src == dst:
        return [(0.0, 0.0)]
    if src not in G or dst not in G:
        return []
    out = []
    for path in nx.all_simple_paths(G, src, dst):
        edges = [G.edges[a, b] for a, b in zip(path[:-1], path[1:], strict=True)]
        out.append((sum(e["length"] for e in edges), sum(e["outage"] for e in edges)))
    return out


def _brute_front(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The non-dominated points of `points`, by length (repeats to TOL once)."""
    kept: list[tuple[float, float]] = []
    for ln, out in sorted(points):
        if not kept or out < kept[-1][1] - TOL:
            if kept and abs(kept[-1][0] - ln) <= TOL:
                kept[-1] = (ln, out)
            else:
                kept.append((ln, out))
    return kept


def _brute_within(points: list[tuple[float, float]], budget: float) -> tuple[float, float]:
    """The least outage, then the shorter, among `points` no longer than `budget`."""
    fit = [(out, ln) for ln, out in points if ln <= budget + TOL]
    least = min(out for out, _ in fit)
    return min(ln for out, ln in fit if out <= least + TOL), least


@pytest.mark.parametrize("directed", [False, True])
@pytest.mark.parametrize("seed", range(6))
def test_shortest_equals_scipy_dijkstra(seed, directed):
    u, v, length, outage = _random_edges(seed, 40, 90, directed=directed)
    n = 43  # nodes 40 to 42 have no edges: unreachable, besides any the draw leaves so
    g = EdgeGraph.from_edges(n, u, v, length, outage, symmetric=not directed)
    for weight in (0.0, 1.0, 8.0):
        w = length + weight * outage
        rows, cols, vals = (u, v, w) if directed else (np.r_[u, v], np.r_[v, u], np.r_[w, w])
        oracle = dijkstra(sp.csr_matrix((vals, (rows, cols)), shape=(n, n)), directed=True, indices=[0, 7])
        for row, src in enumerate((0, 7)):
            for dst in range(n):
                if not math.isfinite(oracle[row, dst]):
                    with pytest.raises(NoPathError, match=f"no path from node {src} to node {dst}"):
                        shortest(g, src, dst, weight_outage=weight)
                    continue
                p = shortest(g, src, dst, weight_outage=weight)
                assert p.cost == pytest.approx(oracle[row, dst], rel=TOL, abs=TOL)
                _check_path(g, p, src, dst, weight)


def _lattice(side: int, seed: int, *, coordinates: bool = False) -> EdgeGraph:
    """A `side` x `side` lattice with 8 neighbours, unit and diagonal steps, random outage shares."""
    i, j = np.divmod(np.arange(side * side), side)
    u, v = [], []
    for di, dj in ((0, 1), (1, 0), (1, 1), (1, -1)):
        ok = (i + di < side) & (j + dj >= 0) & (j + dj < side)
        u.append(np.flatnonzero(ok))
        v.append((i[ok] + di) * side + j[ok] + dj)
    a, b = np.concatenate(u), np.concatenate(v)
    length = np.hypot(i[a] - i[b], j[a] - j[b])
    outage = length * np.random.default_rng(seed).uniform(size=a.size)
    xyz = np.stack([i, j, np.zeros(side * side)], axis=1).astype(float) if coordinates else None
    return EdgeGraph.from_edges(side * side, a, b, length, outage, xyz_m=xyz)


@pytest.mark.parametrize("seed", range(4))
def test_astar_with_coordinates_equals_scipy_dijkstra(seed):
    # Random points, edges at least as long as their straight lines (some exactly): A*'s heuristic is
    # the straight line to the destination, below every weight at any weight_outage.
    rng = np.random.default_rng(seed + 40)
    n = 60
    xyz = rng.uniform(0.0, 100.0, (n, 3))
    u, v, _, _ = _random_edges(seed + 40, n, 200)
    chord = np.linalg.norm(xyz[u] - xyz[v], axis=1)
    length = chord * np.where(rng.uniform(size=u.size) < 0.5, 1.0, rng.uniform(1.0, 1.5, u.size))
    outage = length * rng.uniform(size=u.size)
    g = EdgeGraph.from_edges(n, u, v, length, outage, xyz_m=xyz)
    plain = EdgeGraph.from_edges(n, u, v, length, outage)
    for weight in (0.0, 8.0):
        w = length + weight * outage
        oracle = dijkstra(sp.csr_matrix((np.r_[w, w], (np.r_[u, v], np.r_[v, u])), shape=(n, n)), indices=3)
        for dst in range(n):
            if math.isfinite(oracle[dst]):
                p = shortest(g, 3, dst, weight_outage=weight)
                assert p.cost == pytest.approx(oracle[dst], rel=TOL, abs=TOL)
                _check_path(g, p, 3, dst, weight)
                assert p.cost == pytest.approx(shortest(plain, 3, dst, weight_outage=weight).cost, rel=TOL)


def test_astar_on_a_lattice_of_ties_equals_scipy_dijkstra():
    h = _lattice(12, 3, coordinates=True)
    for weight in (0.0, 1.0, 8.0):
        oracle = dijkstra(sp.csr_matrix((h.length_m + weight * h.outage_m, h.indices, h.indptr), shape=(144, 144)))
        for src, dst in ((0, 143), (11, 132), (5, 77), (70, 70)):
            p = shortest(h, src, dst, weight_outage=weight)
            assert p.cost == pytest.approx(oracle[src, dst], rel=TOL, abs=TOL)
            _check_path(h, p, src, dst, weight)


def test_an_edge_shorter_than_its_straight_line_is_refused():
    xyz = [[0.0, 0.0, 0.0], [3.0, 4.0, 0.0], [3.0, 4.0, 12.0]]
    with pytest.raises(
        InvalidInputError, match=r"edge 1 is 10 m long, shorter than the 12 m between its nodes in xyz_m\."
    ):
        EdgeGraph.from_edges(3, [0, 1], [1, 2], [5.0, 10.0], [0.0, 0.0], xyz_m=xyz)
    g = EdgeGraph.from_edges(3, [0, 1], [1, 2], [5.0, 12.0], [0.0, 0.0], xyz_m=xyz)
    assert shortest(g, 0, 2).length_m == 17.0 and g.xyz_m is not None and not g.xyz_m.flags.writeable


def test_shortest_paths_to_many_equal_one_by_one():
    u, v, length, outage = _random_edges(3, 30, 70)
    g = EdgeGraph.from_edges(30, u, v, length, outage)
    reach = np.isfinite(dijkstra(sp.csr_matrix((np.r_[length, length], (np.r_[u, v], np.r_[v, u])), shape=(30, 30)))[2])
    dsts = [d for d in (17, 2, 25, 9, 17) if reach[d]]
    assert len(dsts) >= 3
    many = shortest_paths(g, 2, dsts, weight_outage=2.5)
    for d, p in zip(dsts, many, strict=True):
        one = shortest(g, 2, d, weight_outage=2.5)
        assert p.nodes.tolist() == one.nodes.tolist() and p.cost == one.cost


def test_shortest_ties_go_to_the_neighbour_settled_first():
    # Two paths of equal cost, 0-1-3 and 0-2-3: node 1 is pushed and settled first, so 3 is reached from it.
    g = EdgeGraph.from_edges(4, [0, 0, 1, 2], [1, 2, 3, 3], [1.0, 1.0, 1.0, 1.0], [0.0, 0.0, 0.0, 0.0])
    assert shortest(g, 0, 3).nodes.tolist() == [0, 1, 3]
    # The other way round: from 3, node 1 is again the first of 3's neighbours.
    assert shortest(g, 3, 0).nodes.tolist() == [3, 1, 0]


def test_shortest_at_the_source_and_its_weights():
    g = EdgeGraph.from_edges(2, [0], [1], [5.0], [2.0])
    p = shortest(g, 1, 1)
    assert p.nodes.tolist() == [1] and (p.length_m, p.outage_m, p.cost) == (0.0, 0.0, 0.0)
    p = shortest(g, 0, 1, weight_outage=8.0)
    assert (p.length_m, p.outage_m, p.cost) == (5.0, 2.0, 21.0)
    for q in (*front(g, 1, 1), least_outage_within(g, 1, 1, 0.0)):
        assert q.nodes.tolist() == [1] and (q.length_m, q.outage_m) == (0.0, 0.0)
    lone = EdgeGraph.from_edges(1, [], [], [], [])
    assert repr(lone) == "EdgeGraph(nodes=1, edges=0)" and shortest(lone, 0, 0).nodes.tolist() == [0]


@pytest.mark.parametrize("directed", [False, True])
@pytest.mark.parametrize("integer", [False, True])
@pytest.mark.parametrize("seed", range(5))
def test_front_equals_the_brute_force_front(seed, integer, directed):
    n = 9
    u, v, length, outage = _random_edges(seed, n, 18, integer=integer, directed=directed)
    g = EdgeGraph.from_edges(n, u, v, length, outage, symmetric=not directed)
    G = _nx_graph(u, v, length, outage, directed)
    checked = 0
    for src, dst in ((0, n - 1), (1, 5), (3, 2)):
        points = _simple_paths(G, src, dst)
        if not points:
            with pytest.raises(NoPathError):
                front(g, src, dst)
            continue
        got = front(g, src, dst)
        for p in got:
            _check_path(g, p, src, dst)
        want = _brute_front(points)
        assert len(got) == len(want)
        for p, (ln, out) in zip(got, want, strict=True):
            assert p.length_m == pytest.approx(ln, abs=TOL) and p.outage_m == pytest.approx(out, abs=TOL)
        checked += 1
    assert checked >= 1


@pytest.mark.parametrize("integer", [False, True])
@pytest.mark.parametrize("seed", range(5))
def test_least_outage_within_equals_brute_force(seed, integer):
    n = 10
    u, v, length, outage = _random_edges(seed + 10, n, 22, integer=integer)
    g = EdgeGraph.from_edges(n, u, v, length, outage)
    G = _nx_graph(u, v, length, outage, False)
    points = _simple_paths(G, 0, n - 1)
    assert points
    shortest_m = min(ln for ln, _ in points)
    pareto = front(g, 0, n - 1)
    longest = pareto[-1]
    for budget in (shortest_m, 1.05 * shortest_m, 1.1 * shortest_m, 1.2 * shortest_m, 1.5 * shortest_m):
        p = least_outage_within(g, 0, n - 1, budget)
        _check_path(g, p, 0, n - 1)
        assert p.length_m <= budget + TOL
        ln, out = _brute_within(points, budget)
        assert p.outage_m == pytest.approx(out, abs=TOL) and p.length_m == pytest.approx(ln, abs=TOL)
    for budget in (longest.length_m, 2 * longest.length_m, math.inf):
        p = least_outage_within(g, 0, n - 1, budget)
        assert (p.length_m, p.outage_m) == pytest.approx((longest.length_m, longest.outage_m), abs=TOL)


def test_equal_outage_in_other_float_sums_ties_to_the_shorter():
    # 0.1 + 0.2 is 0.30000000000000004 in floats: the longer path 0-3 has the smaller sum, the shorter
    # 0-1-2 (via node 1, then 2; 2-3 free) the same outage in exact arithmetic.
    g = EdgeGraph.from_edges(4, [0, 1, 2, 0], [1, 2, 3, 3], [1.0, 0.5, 0.5, 5.0], [0.1, 0.2, 0.0, 0.3])
    p = least_outage_within(g, 0, 3, 10.0)
    assert p.nodes.tolist() == [0, 1, 2, 3] and p.length_m == 2.0
    assert [(q.length_m, q.nodes.tolist()) for q in front(g, 0, 3)] == [(2.0, [0, 1, 2, 3])]


def test_least_outage_within_below_the_shortest_names_it():
    g = EdgeGraph.from_edges(3, [0, 1], [1, 2], [5.0, 7.5], [0.0, 1.0])
    with pytest.raises(InfeasibleConstraintError, match=r"is 12 m long or shorter: the shortest is 12.5 m\."):
        least_outage_within(g, 0, 2, 12.0)
    assert least_outage_within(g, 0, 2, 12.5).nodes.tolist() == [0, 1, 2]


@pytest.mark.parametrize("seed", range(4))
def test_every_weighted_optimum_lies_on_the_front(seed):
    u, v, length, outage = _random_edges(seed + 20, 25, 60)
    g = EdgeGraph.from_edges(25, u, v, length, outage)
    pareto = front(g, 0, 24)
    for weight in (0.0, 0.5, 1.0, 3.0, 8.0, 100.0):
        p = shortest(g, 0, 24, weight_outage=weight)
        best = min(q.length_m + weight * q.outage_m for q in pareto)
        assert p.cost == pytest.approx(best, rel=TOL)
        # Its point is one of the front's (at weight 0 a shortest path may carry more outage than the front's).
        if weight > 0:
            assert any(abs(q.length_m - p.length_m) <= 1e-7 and abs(q.outage_m - p.outage_m) <= 1e-7 for q in pareto)
    # The ends of the front: the shortest paths' least outage, and the least outage's shortest length.
    assert pareto[0].length_m == pytest.approx(shortest(g, 0, 24).length_m, rel=TOL)
    least = shortest(g, 0, 24, weight_outage=1e6)
    assert pareto[-1].outage_m == pytest.approx(least.outage_m, abs=1e-6)


def test_with_outage_shares_the_structure_and_equals_a_fresh_graph():
    u, v, length, outage = _random_edges(5, 20, 45)
    g = EdgeGraph.from_edges(20, u, v, length, outage)
    other = length * np.linspace(0.0, 1.0, length.size)
    h = g.with_outage(other)
    fresh = EdgeGraph.from_edges(20, u, v, length, other)
    assert np.shares_memory(h.indptr, g.indptr) and np.shares_memory(h.indices, g.indices)
    assert np.array_equal(h.outage_m, fresh.outage_m) and np.array_equal(g.outage_m, outage[g.edge_of])
    assert [(p.length_m, p.outage_m) for p in front(h, 0, 19)] == [
        (p.length_m, p.outage_m) for p in front(fresh, 0, 19)
    ]
    with pytest.raises(InvalidInputError, match=r"outage_m must have one entry per edge \(45\)"):
        g.with_outage(other[:-1])
    with pytest.raises(InvalidInputError, match=r"edge 3 has outage_m = -1\.0, outside \[0, length_m = "):
        g.with_outage(np.where(np.arange(45) == 3, -1.0, 0.0))


def test_repr_and_counts():
    g = EdgeGraph.from_edges(5, [0, 1], [1, 2], [1.0, 1.0], [0.0, 0.0])
    assert repr(g) == "EdgeGraph(nodes=5, edges=4)"
    d = EdgeGraph.from_edges(5, [0, 1], [1, 2], [1.0, 1.0], [0.0, 0.0], symmetric=False)
    assert repr(d) == "EdgeGraph(nodes=5, edges=2)"
    with pytest.raises(NoPathError):
        shortest(d, 2, 0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"n": 0}, r"the number of nodes must be at least 1, got 0\."),
        ({"n": 2.5}, r"the number of nodes must be an integer, got 2\.5\."),
        ({"v": [1, 2]}, r"u, v, length_m and outage_m must be 1-D with one entry per edge"),
        ({"v": [1, 7, 0]}, r"edge 1 has v = 7, not a node of the graph \(0 to 3\)\."),
        ({"u": [0, -1, 2]}, r"edge 1 has u = -1, not a node of the graph"),
        ({"u": [0, 1.5, 2]}, r"edge 1 has u = 1\.5, which is not a node index"),
        ({"v": [1, 1, 0]}, r"edge 1 is a self loop at node 1\."),
        ({"length_m": [1.0, -2.0, 1.0]}, r"edge 1 has length_m = -2\.0, not a finite number >= 0\."),
        ({"length_m": [1.0, np.nan, 1.0]}, r"edge 1 has length_m = nan, not a finite number >= 0\."),
        ({"length_m": [1.0, np.inf, 1.0]}, r"edge 1 has length_m = inf, not a finite number >= 0\."),
        ({"outage_m": [0.0, 1.5, 0.0]}, r"edge 1 has outage_m = 1\.5, outside \[0, length_m = 1\.0\]\."),
        ({"outage_m": [0.0, -0.1, 0.0]}, r"edge 1 has outage_m = -0\.1, outside \[0, length_m"),
        ({"outage_m": [0.0, np.nan, 0.0]}, r"edge 1 has outage_m = nan, outside \[0, length_m"),
        ({"u": [0, 1, 1], "v": [1, 2, 0]}, r"edges 0 and 2 both join node 0 to node 1 \(a symmetric graph takes each"),
        ({"xyz_m": np.zeros((3, 3))}, r"xyz_m must hold finite coordinates, one row of 3 a node \(4, 3\), got shape"),
    ],
)
def test_bad_edges_are_refused_in_one_sentence(kwargs, message):
    args = {"n": 4, "u": [0, 1, 2], "v": [1, 2, 3], "length_m": [1.0, 1.0, 1.0], "outage_m": [0.0, 1.0, 0.0]}
    args.update(kwargs)
    n = args.pop("n")
    with pytest.raises(InvalidInputError, match=message):
        EdgeGraph.from_edges(n, **args)


def test_both_directions_are_not_a_repeat_of_a_directed_graph():
    g = EdgeGraph.from_edges(2, [0, 1], [1, 0], [1.0, 2.0], [0.0, 0.0], symmetric=False)
    assert shortest(g, 0, 1).length_m == 1.0 and shortest(g, 1, 0).length_m == 2.0


@pytest.mark.parametrize("search", ["shortest", "front", "within"])
def test_bad_nodes_and_numbers_are_refused(search):
    g = EdgeGraph.from_edges(3, [0, 1], [1, 2], [1.0, 1.0], [0.0, 0.0])
    call = {
        "shortest": lambda s, d: shortest(g, s, d),
        "front": lambda s, d: front(g, s, d),
        "within": lambda s, d: least_outage_within(g, s, d, 5.0),
    }[search]
    with pytest.raises(InvalidInputError, match=r"the source 3 is not a node of the graph \(0 to 2\)\."):
        call(3, 0)
    with pytest.raises(InvalidInputError, match=r"the destination -1 is not a node of the graph"):
        call(0, -1)
    with pytest.raises(InvalidInputError, match=r"the source must be a node index \(an integer\), got 1\.0\."):
        call(1.0, 2)
    with pytest.raises(InvalidInputError, match=r"the destination must be a node index \(an integer\), got True\."):
        call(0, True)


def test_bad_weight_and_budget_are_refused():
    g = EdgeGraph.from_edges(3, [0, 1], [1, 2], [1.0, 1.0], [0.0, 0.0])
    for bad in (-1.0, math.inf, math.nan, "x", None):
        with pytest.raises(InvalidInputError, match="weight_outage must be"):
            shortest(g, 0, 2, weight_outage=bad)
    for bad in (-1.0, -math.inf, math.nan, "x", None, True):
        with pytest.raises(
            InvalidInputError, match=r"max_length_m must be a number of metres >= 0 \(inf: no limit\), got"
        ):
            least_outage_within(g, 0, 2, bad)


def test_unreachable_destination_is_refused_by_every_search():
    g = EdgeGraph.from_edges(4, [0, 2], [1, 3], [1.0, 1.0], [0.0, 0.0])
    for call in (
        lambda: shortest(g, 0, 3),
        lambda: shortest_paths(g, 0, [1, 3]),
        lambda: front(g, 0, 3),
        lambda: least_outage_within(g, 0, 3, 10.0),
    ):
        with pytest.raises(NoPathError, match=r"no path from node 0 to node 3: no edges lead from one to the other\."):
            call()


def test_front_within_a_memory_budget_stops_with_a_sentence():
    g = _lattice(40, 7)
    pareto = front(g, 0, 1599)
    assert len(pareto) > 10  # a front that needs more labels than the search's first arrays hold
    with pytest.raises(SearchLimitError, match="before passing the memory limit of 0 MiB"):
        front(g, 0, 1599, budget=SearchBudget(max_memory_bytes=400_000))
    with pytest.raises(SearchLimitError, match="before passing the memory limit"):
        least_outage_within(g, 0, 1599, 1.2 * pareto[0].length_m, budget=SearchBudget(max_memory_bytes=400_000))
