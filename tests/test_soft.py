"""Soft outage and cost maps: the exact optimum of length plus (alpha - 1) times the expected outage."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.stats import norm

import skyroute
from skyroute import InvalidInputError, InvalidMapError, QualityMap, QualityVolume

MOVES = [(di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1) if (di, dj) != (0, 0)]


def reference(cost, res, src, dst):
    """scipy's Dijkstra on the explicit 8-connected graph with step cost l (c(u) + c(v)) / 2."""
    n, m = cost.shape
    idx = np.arange(n * m).reshape(n, m)
    rows, cols, data = [], [], []
    for i in range(n):
        for j in range(m):
            for di, dj in MOVES:
                a, b = i + di, j + dj
                if 0 <= a < n and 0 <= b < m:
                    rows.append(idx[i, j])
                    cols.append(idx[a, b])
                    data.append(res * math.hypot(di, dj) * (cost[i, j] + cost[a, b]) / 2)
    graph = csr_matrix((data, (rows, cols)), shape=(n * m, n * m))
    return float(dijkstra(graph, indices=idx[src])[idx[dst]])


@st.composite
def soft_case(draw):
    n, m = draw(st.integers(1, 12)), draw(st.integers(1, 12))
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    sinr = rng.normal(-2.0, 6.0, (n, m))
    src = (int(rng.integers(0, n)), int(rng.integers(0, m)))
    dst = (int(rng.integers(0, n)), int(rng.integers(0, m)))
    return sinr, src, dst, draw(st.sampled_from([0.5, 2.0, 6.0])), draw(st.sampled_from([1.0, 2.0, 10.0]))


@settings(max_examples=80, deadline=None)
@given(soft_case())
def test_soft_plan_is_the_exact_optimum_of_the_expected_outage_cost(case):
    sinr, src, dst, sigma, alpha = case
    qm = QualityMap.from_sinr(sinr, 10.0, sigma_db=sigma)
    p = norm.cdf((-3.0 - sinr) / sigma)
    assert np.allclose(qm.outage_probability, p, rtol=1e-12, atol=1e-15)
    ref = reference(1.0 + (alpha - 1.0) * p, 10.0, src, dst)
    for algorithm in ("dijkstra", "astar"):
        t = skyroute.plan(qm, src, dst, alpha=alpha, algorithm=algorithm)
        assert t.cost == pytest.approx(ref, rel=1e-9, abs=1e-9)
        assert t.cost == pytest.approx(t.length_m + (alpha - 1.0) * t.expected_outage_m, rel=1e-9, abs=1e-9)
        assert t.expected_outage_s == pytest.approx(t.expected_outage_m / t.speed_mps)


@settings(max_examples=40, deadline=None)
@given(soft_case())
def test_sigma_zero_is_the_binary_plan(case):
    sinr, src, dst, _, alpha = case
    binary = skyroute.plan(QualityMap.from_sinr(sinr, 10.0), src, dst, alpha=alpha)
    soft = skyroute.plan(QualityMap.from_sinr(sinr, 10.0, sigma_db=0.0), src, dst, alpha=alpha)
    assert soft.cost == pytest.approx(binary.cost, rel=1e-12, abs=1e-12)
    assert soft.expected_outage_m == pytest.approx(soft.outage_m, abs=1e-9)


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 10), st.integers(1, 10), st.integers(0, 2**31))
def test_a_cost_map_is_planned_exactly(n, m, seed):
    rng = np.random.default_rng(seed)
    cost = 1.0 + rng.exponential(2.0, (n, m))
    qm = QualityMap.from_cost(cost, 5.0)
    src, dst = (0, 0), (n - 1, m - 1)
    t = skyroute.plan(qm, src, dst)
    assert t.cost == pytest.approx(reference(cost, 5.0, src, dst), rel=1e-9) and t.outage_m == 0.0


def test_a_soft_volume_of_one_layer_plans_as_the_soft_map():
    sinr = np.random.default_rng(4).normal(-2.0, 5.0, (9, 7))
    qm = QualityMap.from_sinr(sinr, 10.0, sigma_db=3.0)
    qv = QualityVolume.from_sinr(sinr[:, :, None], 10.0, [100.0], sigma_db=3.0)
    flat, deep = skyroute.plan(qm, (0, 0), (8, 6), alpha=4.0), skyroute.plan(qv, (0, 0, 0), (8, 6, 0), alpha=4.0)
    assert deep.cost == pytest.approx(flat.cost, rel=1e-12)
    assert deep.expected_outage_m == pytest.approx(flat.expected_outage_m, rel=1e-12)


def test_soft_and_cost_maps_round_trip(tmp_path):
    sinr = np.random.default_rng(5).normal(0.0, 4.0, (6, 5))
    QualityMap.from_sinr(sinr, 10.0, sigma_db=2.5).save(tmp_path / "s.npz")
    back = QualityMap.load(tmp_path / "s.npz")
    assert back.metadata["sigma_db"] == 2.5
    assert np.array_equal(back.outage_probability, QualityMap.from_sinr(sinr, 10.0, sigma_db=2.5).outage_probability)
    QualityMap.from_cost(np.full((3, 4), 2.0), 10.0).save(tmp_path / "c.npz")
    assert np.array_equal(QualityMap.load(tmp_path / "c.npz").cost_per_m, np.full((3, 4), 2.0))


@pytest.mark.parametrize(
    ("make", "error", "message"),
    [
        (lambda: QualityMap.from_sinr(np.zeros((2, 2)), sigma_db=-1.0), InvalidMapError, "sigma_db must be"),
        (lambda: QualityMap.from_cost(np.full((2, 2), 0.5)), InvalidMapError, "at least 1 per metre"),
        (lambda: QualityMap.from_cost(np.array([[1.0, np.nan]])), InvalidMapError, "NaN"),
        (lambda: skyroute.plan(QualityMap.from_sinr(np.zeros((2, 2)), sigma_db=1.0), (0, 0), (1, 1), alpha="inf"),
         InvalidInputError, "give a finite alpha"),
        (lambda: skyroute.plan(QualityMap.from_cost(np.full((2, 2), 2.0)), (0, 0), (1, 1), alpha=3),
         InvalidInputError, "alpha does not apply"),
        (lambda: skyroute.plan(QualityMap.from_sinr(np.zeros((2, 2)), sigma_db=1.0), (0, 0), (1, 1), max_qod=1),
         InvalidInputError, "bounds apply to a binary QualityMap"),
    ],
)  # fmt: skip
def test_bad_soft_input_is_one_sentence(make, error, message):
    with pytest.raises(error, match=message):
        make()


def test_plan_sigma_db_on_the_command_line(capsys, tmp_path):
    import json

    from conftest import run_cli as run

    sinr = np.random.default_rng(6).normal(-2.0, 5.0, (12, 10))
    QualityMap.from_sinr(sinr, 10.0).save(tmp_path / "m.npz")
    args = ("plan", tmp_path / "m.npz", "--cells", "--from", 0, 0, "--to", 11, 9, "--alpha", 4)
    code, out, err = run(capsys, *args, "--sigma-db", 3, "--json", tmp_path / "f.json")
    assert code == 0, err
    assert "expected outage" in out
    doc = json.loads((tmp_path / "f.json").read_text())
    direct = skyroute.plan(QualityMap.from_sinr(sinr, 10.0, sigma_db=3.0), (0, 0), (11, 9), alpha=4)
    assert doc["metrics"]["cost"] == pytest.approx(direct.cost) and "expected_outage_m" in doc["metrics"]
    QualityMap.from_outage(sinr < -3).save(tmp_path / "o.npz")
    code, _, err = run(capsys, "plan", tmp_path / "o.npz", *args[2:], "--sigma-db", 3)
    assert code == 1 and "a soft outage (--sigma-db) needs SINR values" in err
