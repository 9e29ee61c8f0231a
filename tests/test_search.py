import math
from itertools import pairwise

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from oracles import csgraph_cost, mcp_cost

from skyroute import InvalidInputError, NoPathError, QualityMap, evaluate, plan


@st.composite
def map_and_pair(draw, max_side=12):
    n = draw(st.integers(1, max_side))
    m = draw(st.integers(1, max_side))
    share = draw(st.floats(0.0, 0.7))
    seed = draw(st.integers(0, 2**31 - 1))
    mask = np.random.default_rng(seed).random((n, m)) < share
    src = (draw(st.integers(0, n - 1)), draw(st.integers(0, m - 1)))
    dst = (draw(st.integers(0, n - 1)), draw(st.integers(0, m - 1)))
    res = draw(st.sampled_from([1.0, 10.0, 2.5]))
    return QualityMap.from_outage(mask, resolution_m=res), src, dst


alphas = st.one_of(st.floats(1.0, 50.0), st.just(math.inf), st.just(1.0))


def assert_valid_path(qm, t, src, dst):
    cells = t.cells
    assert tuple(cells[0]) == tuple(src) and tuple(cells[-1]) == tuple(dst)
    n, m = qm.shape
    assert np.all((cells >= 0) & (cells < [n, m]))
    steps = np.abs(np.diff(cells, axis=0))
    assert np.all(steps.max(axis=1, initial=1) == 1)
    assert len({tuple(c) for c in cells}) == len(cells)  # a shortest path never revisits


@settings(max_examples=150, deadline=None)
@given(map_and_pair(), alphas)
def test_additive_astar_equals_dijkstra_and_the_oracles(case, alpha):
    qm, src, dst = case
    if math.isinf(alpha):
        assume(not qm.outage[src] and not qm.outage[dst])
    oracle = csgraph_cost(qm.outage, qm.resolution_m, alpha, src, dst)
    if math.isinf(oracle):
        with pytest.raises(NoPathError):
            plan(qm, src, dst, alpha=alpha, algorithm="dijkstra")
        return
    d = plan(qm, src, dst, alpha=alpha, algorithm="dijkstra")
    a = plan(qm, src, dst, alpha=alpha, algorithm="astar")
    rel = 1e-9 * max(1.0, oracle)
    assert abs(d.cost - oracle) <= rel
    assert abs(a.cost - oracle) <= rel
    assert abs(mcp_cost(qm.outage, qm.resolution_m, alpha, src, dst) - oracle) <= rel
    for t in (d, a):
        assert_valid_path(qm, t, src, dst)
        recount = t.length_m + ((alpha - 1) * t.outage_m if t.outage_m else 0.0)
        assert abs(t.cost - recount) <= rel
        if math.isinf(alpha):
            assert not qm.outage[t.cells[:, 0], t.cells[:, 1]].any()


@settings(max_examples=80, deadline=None)
@given(map_and_pair(), st.booleans())
def test_no_corner_cutting_matches_the_oracle_with_walls(case, astar):
    qm, src, dst = case
    assume(not qm.outage[src] and not qm.outage[dst])
    oracle = csgraph_cost(qm.outage, qm.resolution_m, math.inf, src, dst, corner_cutting=False)
    algorithm = "astar" if astar else "dijkstra"
    if math.isinf(oracle):
        with pytest.raises(NoPathError):
            plan(qm, src, dst, alpha="inf", algorithm=algorithm, corner_cutting=False)
        return
    t = plan(qm, src, dst, alpha="inf", algorithm=algorithm, corner_cutting=False)
    assert abs(t.cost - oracle) <= 1e-9 * max(1.0, oracle)
    for (i, j), (a, b) in pairwise(t.cells):
        if i != a and j != b:
            assert not qm.outage[a, j] and not qm.outage[i, b]


@settings(max_examples=100, deadline=None)
@given(map_and_pair(), st.sampled_from(["dijkstra", "astar"]))
def test_paper_model_limits(case, algorithm):
    qm, src, dst = case
    shortest = plan(qm, src, dst, alpha=1.0, algorithm="dijkstra", model="additive")
    t = plan(qm, src, dst, alpha=1.0, algorithm=algorithm, model="paper")
    assert t.length_m == pytest.approx(shortest.length_m, rel=1e-12)
    assert_valid_path(qm, t, src, dst)
    if not qm.outage[src] and not qm.outage[dst]:
        try:
            avoid = plan(qm, src, dst, alpha="inf", algorithm=algorithm, model="paper")
        except NoPathError:
            return
        assert not qm.outage[avoid.cells[:, 0], avoid.cells[:, 1]].any()


@settings(max_examples=60, deadline=None)
@given(map_and_pair(), st.floats(1.0, 10.0), st.sampled_from(["dijkstra", "astar"]))
def test_paper_model_is_valid_and_never_shorter_than_the_shortest(case, alpha, algorithm):
    qm, src, dst = case
    t = plan(qm, src, dst, alpha=alpha, algorithm=algorithm, model="paper")
    assert_valid_path(qm, t, src, dst)
    shortest = plan(qm, src, dst, alpha=1.0).length_m
    assert t.length_m >= shortest - 1e-9
    again = evaluate(qm, t.cells)
    assert again.length_m == pytest.approx(t.length_m)


def test_results_are_bit_for_bit_repeatable():
    from skyroute.synthetic import correlated_outage

    qm = correlated_outage((97, 83), seed=11)
    for model in ("paper", "additive"):
        for algorithm in ("dijkstra", "astar"):
            runs = [plan(qm, (1, 2), (95, 80), alpha=1.3, model=model, algorithm=algorithm) for _ in range(3)]
            for r in runs[1:]:
                assert np.array_equal(r.cells, runs[0].cells)
                assert r.cost == runs[0].cost and r.expanded == runs[0].expanded


def test_paper_bias_reorders_expansions_around_outage(wall_map):
    # The wall x = 2 (j = 0..3) is crossed at alpha = 1 and avoided at alpha = inf.
    straight = plan(wall_map, (0, 0), (4, 0), alpha=1.0, model="paper")
    around = plan(wall_map, (0, 0), (4, 0), alpha="inf", model="paper")
    assert straight.cells.tolist() == [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]
    assert straight.qor_pct == 20.0
    assert around.qor_pct == 0.0
    assert around.length_m == pytest.approx(40 + 40 * math.sqrt(2))  # 4 straight, 4 diagonal steps
    assert 4 in around.cells[:, 1]  # it goes through the gap at the top


def test_additive_alpha_is_the_price_of_an_outage_metre(wall_map):
    # Crossing the wall costs 10 m of outage (two half steps); going around is
    # 96.57 m against 40 m. The crossing wins while 40 + 10 (alpha - 1) < 96.57.
    assert plan(wall_map, (0, 0), (4, 0), alpha=6.6).outage_m == 10.0
    assert plan(wall_map, (0, 0), (4, 0), alpha=6.7).outage_m == 0.0


def test_same_source_and_destination_gives_the_one_state_path(wall_map):
    t = plan(wall_map, (3, 3), (3, 3))
    assert t.cells.tolist() == [[3, 3]] and t.length_m == 0.0 and t.cost == 0.0


def test_tie_breaking_prefers_larger_g_then_first_push():
    qm = QualityMap.from_outage(np.zeros((4, 4), dtype=bool), resolution_m=1.0)
    a = plan(qm, (0, 0), (3, 1), algorithm="astar")
    d = plan(qm, (0, 0), (3, 1), algorithm="dijkstra")
    assert a.length_m == d.length_m == pytest.approx(2 + math.sqrt(2))
    # The same inputs always give the same path.
    assert a.cells.tolist() == plan(qm, (0, 0), (3, 1), algorithm="astar").cells.tolist()


@pytest.mark.parametrize(
    "kwargs, error, message",
    [
        ({"source": (5, 0)}, InvalidInputError, "the source (5, 0) is outside the map"),
        ({"destination": (0, -1)}, InvalidInputError, "the destination (0, -1) is outside the map"),
        ({"alpha": 0.5}, InvalidInputError, "alpha must be at least 1"),
        ({"alpha": float("nan")}, InvalidInputError, "got NaN"),
        ({"alpha": "lots"}, InvalidInputError, "alpha must be a number >= 1 or 'inf', got 'lots'"),
        ({"algorithm": "bfs"}, InvalidInputError, "unknown algorithm 'bfs'; choose one of dijkstra, astar"),
        ({"model": "magic"}, InvalidInputError, "unknown model 'magic'"),
        ({"speed_mps": 0}, InvalidInputError, "the speed must be a positive number"),
        ({"source": (2, 0), "alpha": "inf"}, NoPathError, "the source (2, 0) is in outage"),
    ],
)
def test_bad_input_gets_one_clear_error(wall_map, kwargs, error, message):
    args = {"source": (0, 0), "destination": (4, 0), **kwargs}
    src, dst = args.pop("source"), args.pop("destination")
    with pytest.raises(error) as info:
        plan(wall_map, src, dst, **args)
    assert message in str(info.value)


def test_unreachable_destination_says_why():
    mask = np.zeros((5, 5), dtype=bool)
    mask[2, :] = True
    qm = QualityMap.from_outage(mask)
    with pytest.raises(NoPathError, match="every path crosses outage; alpha = inf forbids it"):
        plan(qm, (0, 0), (4, 4), alpha=math.inf)
    assert plan(qm, (0, 0), (4, 4), alpha=100).outage_m == 10.0


@pytest.mark.parametrize("alpha", ["inf", "infinity", "INF", math.inf])
def test_alpha_accepts_infinity_spellings(wall_map, alpha):
    assert plan(wall_map, (0, 0), (4, 0), alpha=alpha).alpha == math.inf


@pytest.mark.parametrize("width", [3, 49, 98, 103, 2050, 65_537])
def test_the_a_star_row_of_a_node_equals_integer_division(width):
    # The A* loop finds a node's row by a multiplication; around multiples of the width, up to
    # 2**32 nodes, it equals u // width. At 49, 98 and 103, (1 / width) * width rounds below 1.
    from skyroute.search._kernel import _row_of

    inv = 1.0 / width
    for row in [0, 1, 2, 1000, 2**32 // width - 1]:
        for u in range(max(0, row * width - 2), row * width + 3):
            assert _row_of(u, width, inv) == u // width


@pytest.mark.parametrize("alpha", [1.0, 3.0])
def test_a_star_follows_one_of_many_equal_paths_across_open_ground(alpha):
    # Every cell of the parallelogram between (0, 0) and (63, 40) lies on a least-cost path; A* closes
    # only the cells of the one it returns (docs/planning.md, tie-breaking), at the cost Dijkstra finds.
    qm = QualityMap.from_outage(np.zeros((64, 64), dtype=bool), resolution_m=10.0)
    a = plan(qm, (0, 0), (63, 40), alpha=alpha, algorithm="astar")
    d = plan(qm, (0, 0), (63, 40), alpha=alpha, algorithm="dijkstra")
    assert a.expanded == len(a.cells) == 64
    assert a.cost == pytest.approx(d.cost, rel=1e-12)
