"""Pareto fronts and outage-bounded shortest paths against the exhaustive searches of oracles.py."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracles import (
    front_by_brute_force,
    front_by_label_correcting,
    least_run_oracle,
    neighbours,
    run_bounded_shortest,
)

from skyroute import InfeasibleConstraintError, InvalidInputError, QualityMap, pareto, plan
from skyroute.cli import main
from skyroute.search import least_run_bound


@st.composite
def small_case(draw, max_side=12):
    n = draw(st.integers(1, max_side))
    m = draw(st.integers(1, max_side))
    mask = np.random.default_rng(draw(st.integers(0, 2**31))).random((n, m)) < draw(st.floats(0, 0.8))
    src = (draw(st.integers(0, n - 1)), draw(st.integers(0, m - 1)))
    dst = (draw(st.integers(0, n - 1)), draw(st.integers(0, m - 1)))
    return mask, src, dst


def _points(front):
    return [(t.length_m, t.outage_m) for t in front]


def _same(a, b):
    return len(a) == len(b) and all(
        abs(x - y) < 1e-7 and abs(p - q) < 1e-7 for (x, p), (y, q) in zip(a, b, strict=True)
    )


@settings(max_examples=120, deadline=None)
@given(small_case())
def test_front_equals_the_label_correcting_search(case):
    mask, src, dst = case
    qm = QualityMap.from_outage(mask, resolution_m=10.0)
    front = pareto(qm, src, dst)
    assert _same(_points(front), front_by_label_correcting(mask, 10.0, src, dst))
    for t in front:
        assert tuple(t.cells[0]) == src and tuple(t.cells[-1]) == dst
    lengths = [t.length_m for t in front]
    assert lengths == sorted(lengths)


@settings(max_examples=40, deadline=None)
@given(small_case(max_side=3), st.integers(1, 4))
def test_front_equals_brute_force_over_simple_paths(case, cols):
    mask, src, dst = case
    mask = np.resize(mask, (mask.shape[0], min(cols, 4)))
    src = (min(src[0], mask.shape[0] - 1), min(src[1], mask.shape[1] - 1))
    dst = (min(dst[0], mask.shape[0] - 1), min(dst[1], mask.shape[1] - 1))
    qm = QualityMap.from_outage(mask, resolution_m=1.0)
    assert _same(_points(pareto(qm, src, dst)), front_by_brute_force(mask, 1.0, src, dst))


@settings(max_examples=100, deadline=None)
@given(small_case(), st.integers(0, 4), st.sampled_from([0.0, 0.5, 1.0, 1.5, 2.5, 4.0]))
def test_run_bounds_equal_the_exhaustive_optimum(case, states, seconds):
    mask, src, dst = case
    qm = QualityMap.from_outage(mask, resolution_m=10.0)
    for kwargs, expected in (
        ({"max_qod": states}, run_bounded_shortest(mask, 10.0, src, dst, states, True)),
        ({"max_qod_s": seconds}, run_bounded_shortest(mask, 10.0, src, dst, seconds * 10.0, False)),
    ):
        if math.isinf(expected):
            with pytest.raises(InfeasibleConstraintError, match="the least reachable is"):
                plan(qm, src, dst, **kwargs)
            continue
        t = plan(qm, src, dst, **kwargs)
        assert t.length_m == pytest.approx(expected, abs=1e-9)
        if "max_qod" in kwargs:
            assert t.max_qod <= states
        else:
            assert t.max_qod_s <= seconds + 1e-9


@settings(max_examples=100, deadline=None)
@given(small_case())
def test_the_least_reachable_run_equals_the_exhaustive_minimax(case):
    mask, src, dst = case
    qm = QualityMap.from_outage(mask, resolution_m=10.0)
    for unit, in_states in (("states", True), ("m", False)):
        expected = least_run_oracle(mask, 10.0, src, dst, in_states)
        assert least_run_bound(qm, src, dst, unit=unit) == pytest.approx(expected, abs=1e-9)
    # An infeasible bound just below it names it; the bound at it is met.
    least_m = least_run_oracle(mask, 10.0, src, dst, False)
    if least_m > 0:
        with pytest.raises(InfeasibleConstraintError, match=f"the least reachable is {least_m / 10.0:.2f} s"):
            plan(qm, src, dst, max_qod_s=least_m / 10.0 - 0.01)
    assert plan(qm, src, dst, max_qod_s=least_m / 10.0).max_qod_s <= least_m / 10.0 + 1e-9


@settings(max_examples=100, deadline=None)
@given(small_case(), st.floats(0, 60))
def test_total_outage_bound_is_the_shortest_front_point_within_it(case, bound_m):
    mask, src, dst = case
    qm = QualityMap.from_outage(mask, resolution_m=10.0)
    exhaustive = front_by_label_correcting(mask, 10.0, src, dst)
    feasible = [length for length, o in exhaustive if o <= bound_m + 1e-9]
    if not feasible:
        with pytest.raises(InfeasibleConstraintError, match="the least reachable is"):
            plan(qm, src, dst, max_outage_m=bound_m)
        return
    t = plan(qm, src, dst, max_outage_m=bound_m)
    assert t.length_m == pytest.approx(min(feasible), abs=1e-7) and t.outage_m <= bound_m + 1e-9
    assert plan(qm, src, dst, max_outage_s=bound_m / 10.0).length_m == pytest.approx(t.length_m)


def test_every_additive_optimum_of_an_alpha_sweep_is_on_the_front():
    from skyroute.synthetic import correlated_outage

    qm = correlated_outage((60, 45), outage_share=0.45, correlation_cells=4, seed=2)
    src, dst = (0, 0), (59, 44)
    front = _points(pareto(qm, src, dst))
    for alpha in np.concatenate([np.linspace(1.01, 3, 40), [4, 6, 10, 30, 100, 1000]]):
        t = plan(qm, src, dst, alpha=float(alpha))
        assert any(abs(t.length_m - a) < 1e-7 and abs(t.outage_m - b) < 1e-7 for a, b in front), alpha


def test_cspy_agrees_on_a_total_outage_bound():
    cspy = pytest.importorskip("cspy")
    import networkx as nx

    mask = np.zeros((6, 5), dtype=bool)
    mask[2:4, 0:4] = True
    mask[1, 2] = True
    qm = QualityMap.from_outage(mask, resolution_m=10.0)
    src, dst, bound = (0, 0), (5, 0), 12.0
    g = nx.DiGraph(directed=True, n_res=2)
    name = {src: "Source", dst: "Sink"}
    for i in range(6):
        for j in range(5):
            for v, step in neighbours(mask, (i, j)):
                if v == src or (i, j) == dst:
                    continue
                out = 10.0 * step * (int(mask[i, j]) + int(mask[v])) / 2
                g.add_edge(
                    name.get((i, j), f"{i},{j}"),
                    name.get(v, f"{v[0]},{v[1]}"),
                    res_cost=np.array([1.0, out]),
                    weight=10.0 * step,
                )
    alg = cspy.BiDirectional(g, max_res=[100.0, bound], min_res=[0.0, 0.0], direction="forward", elementary=True)
    alg.run()
    t = plan(qm, src, dst, max_outage_m=bound)
    assert alg.total_cost == pytest.approx(t.length_m)
    assert t.outage_m <= bound


def test_qor_bound_on_the_front_and_bad_bounds(capsys):
    mask = np.zeros((5, 5), dtype=bool)
    mask[2, 0:4] = True
    qm = QualityMap.from_outage(mask)
    assert plan(qm, (0, 0), (4, 0), max_qor_pct=25).qor_pct == 20.0
    assert plan(qm, (0, 0), (4, 0), max_qor_pct=10).qor_pct == 0.0
    with pytest.raises(InvalidInputError, match="alpha does not apply"):
        plan(qm, (0, 0), (4, 0), alpha=2, max_qod=1)
    with pytest.raises(InvalidInputError, match=">= 0"):
        plan(qm, (0, 0), (4, 0), max_outage_s=-1)
    with pytest.raises(InvalidInputError, match="cannot be combined"):
        plan(qm, (0, 0), (4, 0), max_qod=1, max_outage_s=3)
    wall = np.zeros((5, 5), dtype=bool)
    wall[2, :] = True
    with pytest.raises(InfeasibleConstraintError, match=r"within 0.5 s at 10 m/s; the least reachable is 1.00 s"):
        plan(QualityMap.from_outage(wall), (0, 0), (4, 0), max_qod_s=0.5)


def test_pareto_and_bounded_plan_cli(tmp_path, capsys):
    mask = np.zeros((5, 5), dtype=bool)
    mask[2, 0:4] = True
    QualityMap.from_outage(mask).save(tmp_path / "m.npz")
    code = main(
        [
            "pareto",
            str(tmp_path / "m.npz"),
            "--cells",
            "--from",
            "0",
            "0",
            "--to",
            "4",
            "0",
            "--csv",
            str(tmp_path / "f.csv"),
            "--json",
            str(tmp_path / "f.json"),
            "--png",
            str(tmp_path / "f.png"),
        ]
    )
    assert code == 0, capsys.readouterr().err
    lines = (tmp_path / "f.csv").read_text().splitlines()
    assert lines[0].startswith("point,length_m,outage_m") and len(lines) == 3
    assert (tmp_path / "f.png").exists()
    code = main(
        ["plan", str(tmp_path / "m.npz"), "--cells", "--from", "0", "0", "--to", "4", "0", "--max-qod-s", "0.5"]
    )
    assert code == 0 and "96.6 m" in capsys.readouterr().out
    wall = np.zeros((5, 5), dtype=bool)
    wall[2, :] = True
    QualityMap.from_outage(wall).save(tmp_path / "w.npz")
    code = main(
        ["plan", str(tmp_path / "w.npz"), "--cells", "--from", "0", "0", "--to", "4", "0", "--max-outage-s", "0.2"]
    )
    err = capsys.readouterr().err
    assert code == 1 and "no path keeps the outage within 0.2 s at 10 m/s; the least reachable is 1.00 s" in err


def _all_simple_path_costs(mask, src, dst):
    """(length, outage) of every simple path, by an explicit-stack depth-first walk (compiled)."""
    from numba import njit

    @njit(cache=False)
    def walk(mask, si, sj, di_, dj_):
        n, m = mask.shape
        moves = np.array([(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)])
        on_path = np.zeros((n, m), dtype=np.bool_)
        stack_i = np.empty(n * m, np.int64)
        stack_j = np.empty(n * m, np.int64)
        stack_k = np.zeros(n * m, np.int64)
        g1 = np.zeros(n * m + 1)
        g2 = np.zeros(n * m + 1)
        out = []
        depth = 0
        stack_i[0], stack_j[0] = si, sj
        on_path[si, sj] = True
        while depth >= 0:
            i, j = stack_i[depth], stack_j[depth]
            if i == di_ and j == dj_:
                out.append((g1[depth], g2[depth]))
                stack_k[depth] = 8
            if stack_k[depth] == 8:
                on_path[i, j] = False
                stack_k[depth] = 0
                depth -= 1
                continue
            k = stack_k[depth]
            stack_k[depth] += 1
            a, b = i + moves[k, 0], j + moves[k, 1]
            if 0 <= a < n and 0 <= b < m and not on_path[a, b]:
                step = np.sqrt(2.0) if k >= 4 else 1.0
                depth += 1
                stack_i[depth], stack_j[depth], stack_k[depth] = a, b, 0
                g1[depth] = g1[depth - 1] + step
                g2[depth] = g2[depth - 1] + step * (int(mask[i, j]) + int(mask[a, b])) / 2
                on_path[a, b] = True
        return out

    return walk(mask, src[0], src[1], dst[0], dst[1])


@pytest.mark.parametrize("seed", range(4))
def test_front_equals_brute_force_on_4_by_4_maps(seed):
    rng = np.random.default_rng(seed)
    mask = rng.random((4, 4)) < 0.45
    src, dst = (0, int(rng.integers(4))), (3, int(rng.integers(4)))
    costs = {(round(a, 9), round(b, 9)) for a, b in _all_simple_path_costs(mask, src, dst)}
    brute = sorted(p for p in costs if not any(q != p and q[0] <= p[0] and q[1] <= p[1] for q in costs))
    front = pareto(QualityMap.from_outage(mask, resolution_m=1.0), src, dst)
    assert _same(_points(front), brute)


@settings(max_examples=60, deadline=None)
@given(small_case(max_side=25), st.booleans())
def test_bidirectional_front_equals_the_forward_search_and_its_paths_score_their_points(case, corner_cutting):
    from skyroute.metrics import evaluate
    from skyroute.search import pareto_paths

    mask, src, dst = case
    qm = QualityMap.from_outage(mask, resolution_m=10.0)
    both = pareto_paths(qm, src, dst, corner_cutting=corner_cutting)
    one = pareto_paths(qm, src, dst, corner_cutting=corner_cutting, bidirectional=False)
    scored = [(evaluate(qm, p).length_m, evaluate(qm, p).outage_m) for p in both.paths]
    assert _same(scored, [(evaluate(qm, p).length_m, evaluate(qm, p).outage_m) for p in one.paths])
    assert all(tuple(p[0]) == src and tuple(p[-1]) == dst for p in both.paths)


@pytest.mark.parametrize(
    ("rule", "value"), [("neighbours", 4), ("handover_cost", 5.0), ("climb_cost", 1.0), ("descent_cost", 1.0)]
)
def test_a_bounded_plan_refuses_the_rules_it_cannot_honour_by_name(rule, value):
    # Issue 21, defect 3: a bounded plan dropped these rules and returned the 8-neighbour shortest path.
    serving = np.zeros((5, 5), dtype=np.int32)
    serving[:, 2:] = 1
    qm = QualityMap.from_outage(np.zeros((5, 5), dtype=bool)).with_serving_cells(serving)
    assert plan(qm, (0, 0), (4, 4), max_qor_pct=50).n_states == 5  # the diagonal
    with pytest.raises(InvalidInputError, match=rule):
        plan(qm, (0, 0), (4, 4), max_qor_pct=50, **{rule: value})


@pytest.mark.parametrize("bound", ["max_qod", "max_qod_s", "max_outage_s", "max_outage_m", "max_qor_pct"])
def test_every_bound_gives_a_constrained_plan(bound):
    # Issue 21, defect 4: the bounds read off the front returned model "pareto".
    mask = np.zeros((5, 5), dtype=bool)
    mask[2, 0:4] = True
    t = plan(QualityMap.from_outage(mask), (0, 0), (4, 0), **{bound: 0})
    assert (t.model, t.algorithm, t.outage_m) == ("constrained", "boa*", 0.0)


@pytest.mark.parametrize("choice", [{"algorithm": "dijkstra"}, {"model": "paper"}])
def test_a_bounded_plan_refuses_a_search_choice_it_would_not_use(choice):
    qm = QualityMap.from_outage(np.zeros((5, 5), dtype=bool))
    with pytest.raises(InvalidInputError, match=f"{next(iter(choice))} chooses the search of a plan at a fixed alpha"):
        plan(qm, (0, 0), (4, 4), max_outage_m=10.0, **choice)
    assert plan(qm, (0, 0), (4, 4), max_outage_m=10.0).model == "constrained"
