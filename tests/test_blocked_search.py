"""Every 2-D search on maps with blocked cells, against scipy's Dijkstra and exhaustive searches on the allowed moves.

The oracles (tests/oracles.py) build the graph of the moves the rules allow,
written out cell by cell: no move enters a blocked cell, and a diagonal is
refused when either cell of the 2 x 2 box it spans is blocked, whatever
corner_cutting says (docs/airspace.md); corner_cutting keeps governing the walls
that alpha = inf makes of outage (docs/planning.md).
"""

import math

import numpy as np
import pytest
from conftest import run_cli
from hypothesis import given, settings
from hypothesis import strategies as st
from oracles import (
    csgraph_field,
    front_by_brute_force,
    front_by_label_correcting,
    grid_moves,
    least_run_oracle,
    moves_graph,
    run_bounded_shortest,
)

from skyroute import (
    InfeasibleConstraintError,
    InvalidInputError,
    NoPathError,
    QualityMap,
    distance_field,
    pareto,
    plan,
    plan_many,
)
from skyroute.search import least_run_bound

RES = 10.0
ALPHAS = (1.0, 3.0, math.inf)
PLANNERS = [(a, m) for a in ("dijkstra", "astar") for m in ("additive", "paper")]
ZONES = ("a", "b")
# What the cut-off sentence calls the outage cells that alpha = inf makes walls.
OUTAGE_WALLS = "the outage cells that alpha = inf forbids"


@st.composite
def blocked_case(draw, max_n=8, max_m=8):
    """A small map: random outage, random blocked cells in two zones "a" and "b", free endpoints."""
    n = draw(st.integers(1, max_n))
    m = draw(st.integers(1, max_m))
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    outage = rng.random((n, m)) < draw(st.sampled_from([0.0, 0.2, 0.5]))
    blocked = rng.random((n, m)) < draw(st.sampled_from([0.1, 0.3, 0.5, 0.6]))
    src = (draw(st.integers(0, n - 1)), draw(st.integers(0, m - 1)))
    dst = (draw(st.integers(0, n - 1)), draw(st.integers(0, m - 1)))
    blocked[src] = blocked[dst] = False
    in_a = rng.random((n, m)) < 0.5
    return outage, {"a": blocked & in_a, "b": blocked & ~in_a}, src, dst


def map_of(outage, zones) -> QualityMap:
    qm = QualityMap.from_outage(outage, resolution_m=RES)
    for name, cells in zones.items():
        if cells.any():
            qm = qm.with_blocked(cells, name=name, kind="zone")
    return qm


def union(zones):
    return np.logical_or.reduce(list(zones.values()))


def lengths_from(moves, shape, src):
    """The least length flown from `src` to every cell over `moves`, metres (scipy's Dijkstra)."""
    from scipy.sparse.csgraph import dijkstra

    graph = moves_graph(moves, shape, lambda u, v, step: RES * step)
    return dijkstra(graph, indices=src[0] * shape[1] + src[1]).reshape(shape)


def walk(cells, moves, outage, alpha):
    """(length, additive cost) of the path `cells`; fails unless every step is an allowed move."""
    length = cost = 0.0
    weight = np.where(outage, 1.0 if math.isinf(alpha) else alpha, 1.0)
    for u, v in zip(map(tuple, cells[:-1]), map(tuple, cells[1:]), strict=True):
        steps = dict(moves[u])
        assert v in steps, f"the move {u} -> {v} is not allowed"
        length += RES * steps[v]
        cost += RES * steps[v] * (weight[u] + weight[v]) / 2
    return length, cost


def reachable_of(moves, src):
    seen, todo = {src}, [src]
    while todo:
        for v, _ in moves[todo.pop()]:
            if v not in seen:
                seen.add(v)
                todo.append(v)
    return seen


def check_no_path(err, outage, zones, moves, src, dst, alpha):
    """The NoPathError names exactly the zones with a cell next to the source's reachable cells (8 around each)."""
    n, m = outage.shape
    reached = reachable_of(moves, src)
    ring = {
        (i + di, j + dj)
        for i, j in reached
        for di in (-1, 0, 1)
        for dj in (-1, 0, 1)
        if 0 <= i + di < n and 0 <= j + dj < m and (i + di, j + dj) not in reached
    }
    bordering = [name for name in ZONES if any(zones[name][c] for c in ring)]
    message = str(err)
    for name in ZONES:
        assert (f"the no-fly zone '{name}'" in message) == (name in bordering), (message, bordering)
    if bordering:
        labels = [f"the no-fly zone '{name}'" for name in bordering]
        if math.isinf(alpha) and any(outage[c] for c in ring):
            labels.append(OUTAGE_WALLS)
        named = labels[0] if len(labels) == 1 else ", ".join(labels[:-1]) + " and " + labels[-1]
        assert message == f"no path from {src} to {dst}: every cell reachable from {src} is closed off by {named}."
    else:
        assert "every path crosses outage" in message


def inf_alpha_endpoint_in_outage(outage, src, dst, alpha):
    return math.isinf(alpha) and (outage[src] or outage[dst])


@settings(max_examples=60, deadline=None)
@given(blocked_case(), st.sampled_from([4, 8]), st.booleans(), st.sampled_from(ALPHAS))
def test_plans_equal_scipy_dijkstra_on_the_allowed_moves(case, neighbours, corner_cutting, alpha):
    outage, zones, src, dst = case
    qm = map_of(outage, zones)
    blocked = union(zones)
    rules = dict(corner_cutting=corner_cutting, neighbours=neighbours)
    if inf_alpha_endpoint_in_outage(outage, src, dst, alpha):
        with pytest.raises(NoPathError, match="is in outage"):
            plan(qm, src, dst, alpha=alpha, **rules)
        return
    walls = outage if math.isinf(alpha) else None
    moves = grid_moves(outage.shape, blocked=blocked, walls=walls, corner_cutting=corner_cutting, neighbours=neighbours)
    cost = csgraph_field(outage, RES, alpha, src, corner_cutting, blocked=blocked, neighbours=neighbours)[dst]
    shortest = lengths_from(moves, outage.shape, src)[dst]
    for algorithm, model in PLANNERS:
        if math.isinf(cost):
            with pytest.raises(NoPathError) as info:
                plan(qm, src, dst, alpha=alpha, algorithm=algorithm, model=model, **rules)
            check_no_path(info.value, outage, zones, moves, src, dst, alpha)
            continue
        t = plan(qm, src, dst, alpha=alpha, algorithm=algorithm, model=model, **rules)
        assert tuple(t.cells[0]) == src and tuple(t.cells[-1]) == dst
        assert not blocked[t.cells[:, 0], t.cells[:, 1]].any()
        length, path_cost = walk(t.cells, moves, outage, alpha)
        assert t.length_m == pytest.approx(length, rel=1e-9)
        if model == "additive":
            assert t.cost == pytest.approx(cost, rel=1e-9) and path_cost == pytest.approx(cost, rel=1e-9)
        elif alpha == 1.0 or math.isinf(alpha):
            # The paper's key is the length flown where no cell it enters costs more than another.
            assert t.length_m == pytest.approx(shortest, rel=1e-9)


@settings(max_examples=40, deadline=None)
@given(blocked_case(max_n=6, max_m=6), st.sampled_from([4, 8]), st.booleans(), st.sampled_from(ALPHAS))
def test_distance_fields_and_plan_many_equal_scipy_dijkstra(case, neighbours, corner_cutting, alpha):
    outage, zones, src, _ = case
    qm = map_of(outage, zones)
    blocked = union(zones)
    rules = dict(corner_cutting=corner_cutting, neighbours=neighbours)
    if math.isinf(alpha) and outage[src]:
        return  # refused as in test_plans_equal_scipy_dijkstra_on_the_allowed_moves
    walls = outage if math.isinf(alpha) else None
    moves = grid_moves(outage.shape, blocked=blocked, walls=walls, corner_cutting=corner_cutting, neighbours=neighbours)
    oracle = csgraph_field(outage, RES, alpha, src, corner_cutting, blocked=blocked, neighbours=neighbours)
    field = distance_field(qm, src, alpha=alpha, **rules)
    assert np.array_equal(np.isfinite(field.cost), np.isfinite(oracle))
    reached = np.isfinite(oracle)
    np.testing.assert_allclose(field.cost[reached], oracle[reached], rtol=1e-9)
    free = [tuple(int(v) for v in c) for c in np.argwhere(~blocked)]
    many = plan_many(qm, [(src, c) for c in free], alpha=alpha, return_errors=True, **rules)
    for cell, t in zip(free, many, strict=True):
        if not reached[cell]:
            assert isinstance(t, NoPathError)
            with pytest.raises(NoPathError):
                field.path_to(cell)
            continue
        assert t.cost == pytest.approx(oracle[cell], rel=1e-9)
        assert walk(t.cells, moves, outage, alpha)[1] == pytest.approx(oracle[cell], rel=1e-9)
        assert np.array_equal(field.path_to(cell), t.cells)  # Dijkstra's one path, as plan_many's
    for cell in map(tuple, np.argwhere(blocked)):
        with pytest.raises(InvalidInputError, match="lies in the no-fly zone"):
            field.path_to(cell)


@settings(max_examples=40, deadline=None)
@given(blocked_case(max_n=3, max_m=4), st.booleans())
def test_the_pareto_front_equals_brute_force_over_the_allowed_moves(case, corner_cutting):
    outage, zones, src, dst = case
    qm = map_of(outage, zones)
    blocked = union(zones)
    moves = grid_moves(outage.shape, blocked=blocked, corner_cutting=corner_cutting)
    brute = front_by_brute_force(outage, RES, src, dst, moves)
    if not brute:
        with pytest.raises(NoPathError) as info:
            pareto(qm, src, dst, corner_cutting=corner_cutting)
        check_no_path(info.value, outage, zones, moves, src, dst, 1.0)
        return
    front = pareto(qm, src, dst, corner_cutting=corner_cutting)
    assert len(front) == len(brute)
    for t, (length, outage_m) in zip(front, brute, strict=True):
        assert (t.length_m, t.outage_m) == pytest.approx((length, outage_m), abs=1e-7)
        assert walk(t.cells, moves, outage, 1.0)[0] == pytest.approx(length, abs=1e-7)


@settings(max_examples=60, deadline=None)
@given(blocked_case(), st.booleans(), st.integers(0, 3), st.sampled_from([0.0, 0.5, 1.5, 4.0]))
def test_bounded_plans_equal_the_exhaustive_optima_over_the_allowed_moves(case, corner_cutting, states, seconds):
    outage, zones, src, dst = case
    qm = map_of(outage, zones)
    moves = grid_moves(outage.shape, blocked=union(zones), corner_cutting=corner_cutting)
    cc = dict(corner_cutting=corner_cutting)
    front = front_by_label_correcting(outage, RES, src, dst, moves) if dst in reachable_of(moves, src) else []
    if not front:
        for call in (
            lambda: plan(qm, src, dst, max_qod=states, **cc),
            lambda: plan(qm, src, dst, max_outage_m=seconds * RES, **cc),
            lambda: least_run_bound(qm, src, dst, unit="m", **cc),
        ):
            with pytest.raises(NoPathError) as info:
                call()
            check_no_path(info.value, outage, zones, moves, src, dst, 1.0)
        return
    for unit, in_states in (("states", True), ("m", False)):
        least = least_run_oracle(outage, RES, src, dst, in_states, moves)
        assert least_run_bound(qm, src, dst, unit=unit, **cc) == pytest.approx(least, abs=1e-9)
    feasible = [length for length, o in front if o <= seconds * RES + 1e-9]
    for kwargs, expected in (
        ({"max_qod": states}, run_bounded_shortest(outage, RES, src, dst, states, True, moves)),
        ({"max_qod_s": seconds}, run_bounded_shortest(outage, RES, src, dst, seconds * RES, False, moves)),
        ({"max_outage_m": seconds * RES}, min(feasible, default=math.inf)),
    ):
        if math.isinf(expected):
            with pytest.raises(InfeasibleConstraintError, match="the least reachable is"):
                plan(qm, src, dst, **kwargs, **cc)
            continue
        t = plan(qm, src, dst, **kwargs, **cc)
        assert t.length_m == pytest.approx(expected, abs=1e-7)
        assert walk(t.cells, moves, outage, 1.0)[0] == pytest.approx(expected, abs=1e-7)


# -- the box rule, the sentences -------------------------------------------------------------------------


def two_by_two(blocked_cells, outage_cells=()):
    outage = np.zeros((2, 2), dtype=bool)
    for c in outage_cells:
        outage[c] = True
    blocked = np.zeros((2, 2), dtype=bool)
    for c in blocked_cells:
        blocked[c] = True
    return QualityMap.from_outage(outage, resolution_m=RES).with_blocked(blocked, name="mast", kind="zone")


EVERY_PLANNER = {
    **{f"{a} {m}": (lambda qm, s, d, a=a, m=m, **kw: plan(qm, s, d, algorithm=a, model=m, **kw)) for a, m in PLANNERS},
    "plan_many": lambda qm, s, d, **kw: plan_many(qm, [(s, d)], **kw)[0],
    "distance field": lambda qm, s, d, **kw: distance_field(qm, s, **kw).trajectory_to(d),
    "pareto": lambda qm, s, d, **kw: pareto(qm, s, d, **kw)[0],
    "max_qod": lambda qm, s, d, **kw: plan(qm, s, d, max_qod=5, **kw),
    "max_qod_s": lambda qm, s, d, **kw: plan(qm, s, d, max_qod_s=5.0, **kw),
    "max_outage_m": lambda qm, s, d, **kw: plan(qm, s, d, max_outage_m=50.0, **kw),
}


@pytest.mark.parametrize("planner", EVERY_PLANNER)
@pytest.mark.parametrize("corner_cutting", [True, False])
def test_no_diagonal_passes_beside_a_blocked_cell_whatever_corner_cutting_says(planner, corner_cutting):
    run = EVERY_PLANNER[planner]
    # One orthogonal neighbour blocked: the diagonal (0, 0) -> (1, 1) is refused, the flight goes round.
    t = run(two_by_two([(0, 1)]), (0, 0), (1, 1), corner_cutting=corner_cutting)
    assert t.cells.tolist() == [[0, 0], [1, 0], [1, 1]] and t.length_m == pytest.approx(2 * RES)
    # Both blocked: no path at all.
    with pytest.raises(NoPathError, match="is closed off by the no-fly zone 'mast'"):
        run(two_by_two([(0, 1), (1, 0)]), (0, 0), (1, 1), corner_cutting=corner_cutting)


@pytest.mark.parametrize("algorithm, model", PLANNERS)
def test_corner_cutting_still_governs_the_walls_of_alpha_inf(algorithm, model):
    qm = two_by_two([], outage_cells=[(0, 1), (1, 0)])
    t = plan(qm, (0, 0), (1, 1), alpha="inf", algorithm=algorithm, model=model)
    assert t.length_m == pytest.approx(RES * math.sqrt(2))
    with pytest.raises(NoPathError, match="every path crosses outage or cuts a corner of it"):
        plan(qm, (0, 0), (1, 1), alpha="inf", algorithm=algorithm, model=model, corner_cutting=False)
    # A wall on one side and a blocked cell on the other: the blocked cell refuses the diagonal.
    mixed = QualityMap.from_outage(qm.outage.copy(), resolution_m=RES).with_blocked(
        np.array([[False, True], [False, False]]), name="mast", kind="zone"
    )
    with pytest.raises(NoPathError) as info:
        plan(mixed, (0, 0), (1, 1), alpha="inf", algorithm=algorithm, model=model)
    assert str(info.value) == (
        f"no path from (0, 0) to (1, 1): every cell reachable from (0, 0) is closed off by the no-fly zone 'mast' "
        f"and {OUTAGE_WALLS}."
    )


def helipad_map():
    """7 x 7, a no-fly zone 'helipad' at (3, 3) and buildings at (5, 5)."""
    qm = QualityMap.from_outage(np.zeros((7, 7), dtype=bool), resolution_m=RES)
    pad = np.zeros((7, 7), dtype=bool)
    pad[3, 3] = True
    houses = np.zeros((7, 7), dtype=bool)
    houses[5, 5] = True
    return qm.with_blocked(pad, name="helipad", kind="zone").with_blocked(houses, name="buildings", kind="building")


@pytest.mark.parametrize("planner", EVERY_PLANNER)
def test_an_endpoint_in_a_zone_is_one_sentence_naming_it(planner):
    run = EVERY_PLANNER[planner]
    qm = helipad_map()
    with pytest.raises(InvalidInputError) as info:
        run(qm, (0, 0), (3, 3))
    assert str(info.value) == "the destination (3, 3) lies in the no-fly zone 'helipad', which no flight may enter."
    with pytest.raises(
        InvalidInputError, match=r"^the source \(5, 5\) lies in buildings, which no flight may enter\.$"
    ):
        run(qm, (5, 5), (0, 0))


def test_an_endpoint_in_a_zone_is_refused_before_one_in_outage():
    outage = np.zeros((7, 7), dtype=bool)
    outage[3, 3] = True
    qm = QualityMap.from_outage(outage, resolution_m=RES).with_blocked(outage, name="helipad", kind="zone")
    with pytest.raises(InvalidInputError, match="lies in the no-fly zone 'helipad'"):
        plan(qm, (0, 0), (3, 3), alpha="inf")
    with pytest.raises(InvalidInputError, match="lies in the no-fly zone 'helipad'"):
        plan_many(qm, [((0, 0), (1, 1)), ((0, 0), (3, 3))], alpha="inf")


@pytest.mark.parametrize("planner", EVERY_PLANNER)
def test_a_source_cut_off_by_two_zones_names_both(planner):
    # The source (0, 0) is closed in by an L of zone "north" and zone "east"; zone "far" touches nothing it reaches.
    north, east, far = (np.zeros((6, 6), dtype=bool) for _ in range(3))
    north[0:3, 2] = True
    east[2, 0:2] = True
    far[5, 0] = True
    qm = QualityMap.from_outage(np.zeros((6, 6), dtype=bool), resolution_m=RES)
    for name, cells in (("north", north), ("east", east), ("far", far)):
        qm = qm.with_blocked(cells, name=name, kind="zone")
    with pytest.raises(NoPathError) as info:
        EVERY_PLANNER[planner](qm, (0, 0), (5, 5))
    assert str(info.value) == (
        "no path from (0, 0) to (5, 5): every cell reachable from (0, 0) is closed off by the no-fly zone 'north' "
        "and the no-fly zone 'east'."
    )


def test_the_command_line_says_one_sentence_for_a_blocked_endpoint(capsys, tmp_path):
    path = tmp_path / "helipad.npz"
    helipad_map().save(path)
    out_json = tmp_path / "never.json"
    code, _, err = run_cli(capsys, "plan", path, "--cells", "--from", 0, 0, "--to", 3, 3, "--json", out_json)
    assert code == 1 and "the destination (3, 3) lies in the no-fly zone 'helipad'" in err
    assert "Traceback" not in err and not out_json.exists()
    code, out, err = run_cli(capsys, "plan", path, "--cells", "--from", 2, 2, "--to", 4, 4)
    assert code == 0, err
