"""Length budgets (max_length_m, max_length_pct): the least (expected) outage within a length, on every map kind.

The oracle is the exact front of a label-correcting search (Martins,
`oracles.soft_pareto_front`) over the explicit graph of the grid's moves
(`oracles.volume_edges`, a map as its one layer: blocked cells and the box
rule), each move of length l given the outage ``l (p(u) + p(v)) / 2`` with p
the outage probability, or 0 and 1 on a binary grid. Within a budget the
answer is the front's last point no longer than it.
"""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracles import random_soft_case, soft_pareto_front

import skyroute
from skyroute import InfeasibleConstraintError, InvalidInputError, QualityMap, QualityVolume
from skyroute.rules import BOUNDS

TOL = 1e-7
KINDS = ("binary map", "soft map", "binary volume", "soft volume")


def least_within(front, length_m):
    """The oracle's answer: the point of least outage no longer than `length_m` (None: none is)."""
    inside = [p for p in front if p[0] <= length_m + 1e-9]
    return min(inside, key=lambda p: (p[1], p[0])) if inside else None


def make_grid(kind, prob, blocked, altitudes):
    """The grid of `kind` over `prob` (thresholded at 0.5 for a binary one), with `blocked` cells."""
    binary = prob > 0.5
    if kind.endswith("map"):
        grid = QualityMap.from_outage(binary[:, :, 0], 10.0) if kind == "binary map" else None
        grid = grid or QualityMap.from_probability(prob[:, :, 0], 10.0)
        return grid.with_blocked(blocked[:, :, 0]) if blocked.any() else grid
    if kind == "binary volume":
        vol = QualityVolume.from_outage(binary, 10.0, altitudes)
    else:
        vol = QualityVolume.from_probability(prob, 10.0, altitudes)
    return vol.with_blocked(blocked) if blocked.any() else vol


def outage_of(t):
    return t.outage_m if t.expected_outage_m is None else t.expected_outage_m


@st.composite
def case(draw):
    kind = draw(st.sampled_from(KINDS))
    nk = 1 if kind.endswith("map") else draw(st.integers(1, 3))
    n, m = draw(st.integers(2, 6)), draw(st.integers(2, 6))
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    prob, blocked, altitudes, src, dst = random_soft_case(rng, (n, m, nk), draw(st.sampled_from([0.0, 0.15])))
    return kind, prob, blocked, altitudes, src, dst, draw(st.sampled_from([1.0, 1.03, 1.1, 1.3, 2.0]))


@settings(max_examples=120, deadline=None)
@given(case())
def test_budgeted_path_is_the_least_outage_within_the_length(case):
    kind, prob, blocked, altitudes, src, dst, factor = case
    costs = (prob > 0.5).astype(float) if kind.startswith("binary") else prob
    front = soft_pareto_front(costs, altitudes, 10.0, src, dst, blocked=blocked, tol=TOL)
    if not front:
        return  # parted by blocked cells: the searches' refusal is tested with them
    grid = make_grid(kind, prob, blocked, altitudes)
    ends = (src[:2], dst[:2]) if kind.endswith("map") else (src, dst)
    budget = front[0][0] * factor
    want = least_within(front, budget)
    for bounds in ({"max_length_m": budget}, {"max_length_pct": 100.0 * (factor - 1.0)}):
        t = skyroute.plan(grid, *ends, **bounds)
        assert t.model == "constrained" and t.algorithm == "boa*"
        assert t.length_m <= budget + 1e-9
        assert (t.length_m, outage_of(t)) == pytest.approx(want, rel=1e-9, abs=1e-9)
        assert tuple(t.cells[0]) == ends[0] and tuple(t.cells[-1]) == ends[1]


@settings(max_examples=60, deadline=None)
@given(case(), st.floats(0.0, 1.0))
def test_a_length_and_an_outage_bound_are_both_met_or_refused(case, share):
    kind, prob, blocked, altitudes, src, dst, factor = case
    costs = (prob > 0.5).astype(float) if kind.startswith("binary") else prob
    front = soft_pareto_front(costs, altitudes, 10.0, src, dst, blocked=blocked, tol=TOL)
    if not front:
        return
    grid = make_grid(kind, prob, blocked, altitudes)
    ends = (src[:2], dst[:2]) if kind.endswith("map") else (src, dst)
    budget = front[0][0] * factor
    cap = front[0][1] * share
    within = [p for p in front if p[0] <= budget + 1e-9 and p[1] <= cap + 1e-9]
    if not within:
        with pytest.raises(InfeasibleConstraintError, match="no path within"):
            skyroute.plan(grid, *ends, max_length_m=budget, max_outage_m=cap)
        return
    t = skyroute.plan(grid, *ends, max_length_m=budget, max_outage_m=cap)
    assert t.length_m <= budget + 1e-9 and outage_of(t) <= cap + 1e-9
    assert (t.length_m, outage_of(t)) == pytest.approx(min(within, key=lambda p: (p[1], p[0])), rel=1e-9, abs=1e-9)


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("kind", KINDS)
def test_an_outage_bound_alone_is_the_shortest_path_within_it_on_every_kind(kind, seed):
    rng = np.random.default_rng(seed)
    shape = (6, 5, 1 if kind.endswith("map") else 2)
    prob, blocked, altitudes, src, dst = random_soft_case(rng, shape, 0.1)
    costs = (prob > 0.5).astype(float) if kind.startswith("binary") else prob
    front = soft_pareto_front(costs, altitudes, 10.0, src, dst, blocked=blocked, tol=TOL)
    grid = make_grid(kind, prob, blocked, altitudes)
    ends = (src[:2], dst[:2]) if kind.endswith("map") else (src, dst)
    for cap in (front[0][1], (front[0][1] + front[-1][1]) / 2, front[-1][1]):
        t = skyroute.plan(grid, *ends, max_outage_m=cap)
        want = min((p for p in front if p[1] <= cap + 1e-9), key=lambda p: (p[0], p[1]))
        assert (t.length_m, outage_of(t)) == pytest.approx(want, rel=1e-9, abs=1e-9)


@pytest.mark.parametrize("kind", KINDS)
def test_a_budget_below_the_shortest_length_is_one_sentence(kind):
    prob = np.random.default_rng(5).random((6, 7, 1 if kind.endswith("map") else 2))
    grid = make_grid(kind, prob, np.zeros(prob.shape, dtype=bool), np.array([50.0, 80.0][: prob.shape[2]]))
    ends = ((0, 0), (5, 6)) if kind.endswith("map") else ((0, 0, 0), (5, 6, 1))
    shortest = skyroute.plan(grid, *ends).length_m
    with pytest.raises(InfeasibleConstraintError) as err:
        skyroute.plan(grid, *ends, max_length_m=shortest - 1.0)
    message = str(err.value)
    assert message == f"no path is within max_length_m = {shortest - 1.0:g} m; the shortest is {shortest:.1f} m long."
    # Exactly the shortest length is feasible, as a budget of 0 % over it is.
    t = skyroute.plan(grid, *ends, max_length_m=shortest)
    assert t.length_m == pytest.approx(shortest, rel=1e-12)
    assert skyroute.plan(grid, *ends, max_length_pct=0).length_m == pytest.approx(shortest, rel=1e-12)


def test_an_infeasible_pair_of_bounds_names_the_shortest_length_that_meets_the_outage():
    mask = np.zeros((5, 5), dtype=bool)
    mask[2, 0:4] = True
    qm = QualityMap.from_outage(mask)
    with pytest.raises(InfeasibleConstraintError) as err:
        skyroute.plan(qm, (0, 0), (4, 0), max_length_m=50, max_outage_m=0)
    assert str(err.value) == (
        "no path within 50 m keeps the outage within 0 m; the least there is 10.0 m, and the shortest path that "
        "keeps it is 96.6 m long."
    )
    assert skyroute.plan(qm, (0, 0), (4, 0), max_length_m=100, max_outage_m=0).length_m == pytest.approx(96.57, 1e-3)


def test_bounds_the_grid_cannot_take_are_refused_by_name():
    soft = QualityMap.from_probability(np.full((3, 3), 0.5), 10.0)
    with pytest.raises(InvalidInputError, match="max_qor_pct counts the states in outage"):
        skyroute.plan(soft, (0, 0), (2, 2), max_qor_pct=10, max_length_pct=5)
    with pytest.raises(InvalidInputError, match="max_qod applies to a binary QualityMap"):
        skyroute.plan(QualityVolume.from_map(soft), (0, 0, 0), (2, 2, 0), max_qod=1)
    cost = QualityMap.from_cost(np.full((3, 3), 2.0), 10.0)
    with pytest.raises(InvalidInputError, match="a cost map sets each cell's cost itself"):
        skyroute.plan(cost, (0, 0), (2, 2), max_length_m=100)
    with pytest.raises(InvalidInputError, match="alpha does not apply"):
        skyroute.plan(soft, (0, 0), (2, 2), max_length_m=100, alpha=3)


def test_the_length_bounds_are_in_the_registry_once():
    names = [b.name for b in BOUNDS]
    assert names.count("max_length_m") == names.count("max_length_pct") == 1
    assert {b.name: b.unit for b in BOUNDS if b.length} == {"max_length_m": "m", "max_length_pct": "%"}


def test_plan_help_shows_each_length_flag_once(capsys):
    from conftest import run_cli as run

    code, out, _ = run(capsys, "plan", "--help")
    assert code == 0
    flat = " ".join(out.replace("│", " ").split())
    # One row each in the Bounds panel: the flag, its unit's metavar, its help.
    for flag, metavar in (("--max-length-m", "M"), ("--max-length-pct", "PCT")):
        assert flat.count(f"{flag} {metavar} ") == flat.count(f"{flag} {metavar} A bound on") == 1
    assert "the path's length (m)" in flat and "over the shortest path's, in percent (%)" in flat


@pytest.mark.parametrize("kind", KINDS)
def test_length_flags_end_to_end(kind, capsys, tmp_path):
    from conftest import run_cli as run

    rng = np.random.default_rng(11)
    prob = rng.random((8, 7, 1 if kind.endswith("map") else 2))
    grid = make_grid(kind, prob, np.zeros(prob.shape, dtype=bool), np.array([60.0, 90.0][: prob.shape[2]]))
    grid.save(tmp_path / "g.npz")
    if kind.endswith("map"):
        ends, where, metres = ((0, 0), (7, 6)), ("--from", 0, 0, "--to", 7, 6), 100
    else:
        ends, where, metres = ((0, 0, 0), (7, 6, 1)), ("--from", 0, 0, 60, "--to", 7, 6, 90), 125
    for flag, value, name in (("--max-length-m", metres, "max_length_m"), ("--max-length-pct", 10, "max_length_pct")):
        out_file = tmp_path / f"{name}.json"
        code, out, err = run(capsys, "plan", tmp_path / "g.npz", "--cells", *where, flag, value, "--json", out_file)
        assert code == 0, err
        doc = json.loads(out_file.read_text())
        direct = skyroute.plan(type(grid).load(tmp_path / "g.npz"), *ends, **{name: float(value)})
        assert doc["metrics"]["length_m"] == pytest.approx(direct.length_m)
        assert f"{direct.length_m:.1f} m" in out
    code, _, err = run(capsys, "plan", tmp_path / "g.npz", "--cells", *where, "--max-length-m", 10)
    assert code == 1 and "the shortest is" in err and "Traceback" not in err
