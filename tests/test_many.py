"""Many questions from one search: distance fields and plan_many, against scipy and against single plans."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracles import csgraph_field, volume_field

import skyroute
from skyroute import NoPathError, QualityMap, QualityVolume


@st.composite
def map_case(draw):
    n, m = draw(st.integers(1, 14)), draw(st.integers(1, 14))
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    mask = rng.random((n, m)) < draw(st.floats(0.0, 0.6))
    src = (int(rng.integers(0, n)), int(rng.integers(0, m)))
    return mask, src, draw(st.sampled_from([1.0, 1.5, 4.0, math.inf])), draw(st.booleans())


def _same(a, b):
    """Equal costs to 1e-9 relative, inf where both are unreached."""
    both = np.isfinite(a) & np.isfinite(b)
    return np.array_equal(np.isfinite(a), np.isfinite(b)) and np.allclose(a[both], b[both], rtol=1e-9, atol=1e-9)


@settings(max_examples=120, deadline=None)
@given(map_case())
def test_distance_field_equals_scipy_from_the_source_to_every_cell(case):
    mask, src, alpha, cc = case
    qm = QualityMap.from_outage(mask)
    if math.isinf(alpha) and mask[src]:
        with pytest.raises(NoPathError):
            skyroute.distance_field(qm, src, alpha=alpha, corner_cutting=cc)
        return
    field = skyroute.distance_field(qm, src, alpha=alpha, corner_cutting=cc)
    assert _same(field.cost, csgraph_field(mask, 10.0, alpha, src, cc))
    # Paths read off the field are plan's Dijkstra paths, and the predecessor field walks back along them.
    rng = np.random.default_rng(len(mask.ravel()))
    moves = field.moves
    for _ in range(5):
        cell = tuple(int(rng.integers(0, s)) for s in mask.shape)
        if not np.isfinite(field.cost[cell]):
            continue
        single = skyroute.plan(qm, src, cell, alpha=alpha, algorithm="dijkstra", corner_cutting=cc)
        path = field.path_to(cell)
        assert np.array_equal(path, single.cells)
        walk = [cell]
        while walk[-1] != src:
            walk.append(tuple(int(v) for v in np.subtract(walk[-1], moves[field.predecessor[walk[-1]]])))
        assert np.array_equal(np.array(walk[::-1]), path)
        assert field.trajectory_to(cell).cost == pytest.approx(single.cost, rel=1e-12)


@settings(max_examples=60, deadline=None)
@given(map_case(), st.integers(1, 12), st.sampled_from(["additive", "paper"]))
def test_plan_many_equals_one_plan_per_pair(case, n_pairs, model):
    mask, _, alpha, cc = case
    qm = QualityMap.from_outage(mask)
    rng = np.random.default_rng(n_pairs)
    sources = [tuple(int(rng.integers(0, s)) for s in mask.shape) for _ in range(3)]
    pairs = [(sources[k % 3], tuple(int(rng.integers(0, s)) for s in mask.shape)) for k in range(n_pairs)]
    for algorithm in ("dijkstra", "astar"):
        many = skyroute.plan_many(
            qm, pairs, alpha=alpha, model=model, algorithm=algorithm, corner_cutting=cc, return_errors=True
        )
        for (src, dst), got in zip(pairs, many, strict=True):
            try:
                single = skyroute.plan(qm, src, dst, alpha=alpha, model=model, algorithm=algorithm, corner_cutting=cc)
            except NoPathError as err:
                assert isinstance(got, NoPathError) and str(got) == str(err)
                continue
            assert not isinstance(got, NoPathError)
            assert got.cost == single.cost and np.array_equal(got.cells, single.cells)
            assert got.metrics() | {"expanded": 0} == single.metrics() | {"expanded": 0}


def test_plan_many_on_the_paper_map_equals_100_single_plans():
    from skyroute import radio

    qm = radio.compute(radio.Scenario.paper()).quality_map()
    rng = np.random.default_rng(7)
    n, m = qm.shape
    sources = [(int(rng.integers(0, n)), int(rng.integers(0, m))) for _ in range(4)]
    pairs = [(sources[k % 4], (int(rng.integers(0, n)), int(rng.integers(0, m)))) for k in range(100)]
    for alpha, model in ((1.3, "additive"), (3.0, "paper")):
        many = skyroute.plan_many(qm, pairs, alpha=alpha, model=model)
        for (src, dst), got in zip(pairs, many, strict=True):
            single = skyroute.plan(qm, src, dst, alpha=alpha, model=model, algorithm="dijkstra")
            assert got.cost == single.cost and np.array_equal(got.cells, single.cells)
        # One search per source: the four searches close no more cells than four full fields.
        assert max(t.expanded for t in many) <= n * m


def test_plan_many_reports_pairs_without_a_path_in_place():
    mask = np.zeros((8, 8), dtype=bool)
    mask[:, 4] = True
    qm = QualityMap.from_outage(mask)
    pairs = [((0, 0), (7, 0)), ((0, 0), (0, 7)), ((0, 0), (3, 4)), ((3, 4), (0, 0))]
    got = skyroute.plan_many(qm, pairs, alpha="inf", return_errors=True)
    assert got[0].length_m == pytest.approx(70.0)
    assert isinstance(got[1], NoPathError) and "every path crosses outage" in str(got[1])
    assert isinstance(got[2], NoPathError) and "destination (3, 4) is in outage" in str(got[2])
    assert isinstance(got[3], NoPathError) and "source (3, 4) is in outage" in str(got[3])
    with pytest.raises(NoPathError):
        skyroute.plan_many(qm, pairs, alpha="inf")
    with pytest.raises(skyroute.InvalidInputError, match="pair 0 must be"):
        skyroute.plan_many(qm, [(0, 0)])


@st.composite
def volume_case(draw):
    n, m, nk = draw(st.integers(1, 8)), draw(st.integers(1, 8)), draw(st.integers(1, 3))
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    outage = rng.random((n, m, nk)) < draw(st.floats(0.0, 0.6))
    altitudes = np.cumsum(rng.uniform(5.0, 60.0, nk)) + 30.0
    serving = rng.integers(0, 3, (n, m, nk))
    src = tuple(int(rng.integers(0, s)) for s in (n, m, nk))
    return outage, altitudes, serving, src, draw(st.sampled_from([1.0, 2.5, math.inf])), draw(st.booleans())


@settings(max_examples=80, deadline=None)
@given(volume_case())
def test_fields_and_many_plans_through_a_volume(case):
    outage, altitudes, serving, src, alpha, cc = case
    qv = QualityVolume.from_outage(outage, 10.0, altitudes, serving_cell=serving)
    costs = dict(climb_cost=0.5, descent_cost=0.2, handover_cost=7.0)
    if math.isinf(alpha) and outage[src]:
        with pytest.raises(NoPathError):
            skyroute.distance_field(qv, src, alpha=alpha, corner_cutting=cc, **costs)
        return
    field = skyroute.distance_field(qv, src, alpha=alpha, corner_cutting=cc, **costs)
    ref = volume_field(outage, serving, altitudes, 10.0, src, alpha, 0.5, 0.2, 7.0, "any", cc)
    assert _same(field.cost, ref)
    rng = np.random.default_rng(int(outage.sum()))
    pairs = [(src, tuple(int(rng.integers(0, s)) for s in outage.shape)) for _ in range(6)]
    many = skyroute.plan_many(qv, pairs, alpha=alpha, corner_cutting=cc, return_errors=True, **costs)
    for (_, dst), got in zip(pairs, many, strict=True):
        if not np.isfinite(ref[dst]) or (math.isinf(alpha) and outage[dst]):
            assert isinstance(got, NoPathError)
            continue
        single = skyroute.plan(qv, src, dst, alpha=alpha, algorithm="dijkstra", corner_cutting=cc, **costs)
        assert got.cost == single.cost and np.array_equal(got.cells, single.cells)
        assert np.array_equal(field.path_to(dst), single.cells)


def test_a_field_without_predecessors_keeps_only_costs():
    qm = QualityMap.from_outage(np.zeros((5, 5), dtype=bool))
    field = skyroute.distance_field(qm, (0, 0), predecessors=False)
    assert field.cost[4, 4] == pytest.approx(40 * math.sqrt(2)) and not field.has_paths
    with pytest.raises(skyroute.InvalidInputError, match="predecessors=True"):
        field.path_to((4, 4))
    soft = QualityMap.from_sinr(np.linspace(-8, 4, 25).reshape(5, 5), sigma_db=3.0)
    f2 = skyroute.distance_field(soft, (0, 0), alpha=3.0)
    single = skyroute.plan(soft, (0, 0), (4, 4), alpha=3.0, algorithm="dijkstra")
    assert f2.cost[4, 4] == single.cost and np.array_equal(f2.path_to((4, 4)), single.cells)
    assert f2.cost.shape == (5, 5) and f2.predecessor.shape == (5, 5) and f2.moves.shape == (26, 2)
