"""The Pareto front through a quality volume: against a label-correcting search over a graph built here."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracles import pareto_front, volume_edges

import skyroute
from skyroute import InvalidInputError, QualityMap, QualityVolume, SearchLimitError
from skyroute.search import SearchBudget

TOL = 1e-7


def reference_front(outage, altitudes, res, src, dst, vertical, allowed):
    """Every non-dominated (length, outage distance) from src to dst, by label-correcting search (Martins)."""
    edges = volume_edges(outage, None, altitudes, res, 1.0, 0.0, 0.0, 0.0, vertical, True, allowed=allowed)
    return pareto_front(edges, src, dst, tol=TOL)


@st.composite
def volume_case(draw):
    n, m, nk = draw(st.integers(1, 6)), draw(st.integers(1, 6)), draw(st.integers(1, 3))
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    outage = rng.random((n, m, nk)) < draw(st.floats(0.0, 0.7))
    altitudes = np.cumsum(rng.uniform(5.0, 40.0, nk)) + 30.0
    src = tuple(int(rng.integers(0, s)) for s in (n, m, nk))
    dst = tuple(int(rng.integers(0, s)) for s in (n, m, nk))
    return outage, altitudes, src, dst, draw(st.sampled_from(["any", "column"]))


def _recount(qv, cells):
    z = qv.altitudes_m[cells[:, 2]]
    xy = (cells[:, :2] + 0.5) * qv.resolution_m
    step = np.sqrt((np.diff(xy, axis=0) ** 2).sum(1) + np.diff(z) ** 2)
    out = qv.outage[cells[:, 0], cells[:, 1], cells[:, 2]].astype(float)
    return float(step.sum()), float((0.5 * step * (out[:-1] + out[1:])).sum())


@settings(max_examples=120, deadline=None)
@given(volume_case())
def test_front_equals_the_label_correcting_search(case):
    outage, altitudes, src, dst, vertical = case
    qv = QualityVolume.from_outage(outage, 10.0, altitudes)
    ref = reference_front(outage, altitudes, 10.0, src, dst, vertical, np.ones(len(altitudes), dtype=bool))
    front = skyroute.pareto(qv, src, dst, vertical=vertical)
    got = [(t.length_m, t.outage_m) for t in front]
    assert len(got) == len(ref)
    for (length, out), (rl, ro) in zip(got, ref, strict=True):
        assert length == pytest.approx(rl, rel=1e-9, abs=1e-9) and out == pytest.approx(ro, rel=1e-9, abs=1e-9)
    for t in front:
        assert tuple(t.cells[0]) == src and tuple(t.cells[-1]) == dst
        steps = np.abs(np.diff(t.cells, axis=0))
        assert (steps.max(axis=1, initial=1) == 1).all()
        if vertical == "column":
            assert all(d[2] == 0 or (d[0] == 0 and d[1] == 0) for d in steps)
        assert (t.length_m, t.outage_m) == pytest.approx(_recount(qv, t.cells), abs=1e-9)
        assert t.model == "pareto" and t.algorithm == "boa*"


@pytest.mark.parametrize("seed", range(4))
def test_a_one_layer_volume_has_the_front_of_the_map(seed):
    rng = np.random.default_rng(seed)
    mask = rng.random((14, 11)) < 0.45
    qm = QualityMap.from_outage(mask, resolution_m=10.0)
    flat = skyroute.pareto(qm, (0, 0), (13, 10))
    deep = skyroute.pareto(QualityVolume.from_map(qm, 120.0), (0, 0, 0), (13, 10, 0))
    assert [(round(t.length_m, 9), round(t.outage_m, 9)) for t in flat] == [
        (round(t.length_m, 9), round(t.outage_m, 9)) for t in deep
    ]


def test_the_front_climbs_over_a_hole_and_keeps_to_the_allowed_layers():
    outage = np.zeros((9, 9, 3), dtype=bool)
    outage[4, :, 0] = True  # a wall of outage across the lowest layer
    outage[:, 4, 1] = True
    qv = QualityVolume.from_outage(outage, 10.0, [60.0, 90.0, 120.0])
    front = skyroute.pareto(qv, (0, 0, 0), (8, 8, 0))
    assert front[-1].outage_m == 0.0 and front[-1].climb_m > 0  # the outage-free end leaves layer 0
    assert front[0].outage_m > 0 and front[0].length_m < front[-1].length_m
    low = skyroute.pareto(qv, (0, 0, 0), (8, 8, 0), max_altitude_m=60.0)
    assert all((t.cells[:, 2] == 0).all() for t in low)
    assert low[-1].outage_m > 0  # the wall cannot be avoided on one layer
    with pytest.raises(InvalidInputError, match="outside the allowed altitudes"):
        skyroute.pareto(qv, (0, 0, 2), (8, 8, 0), max_altitude_m=100.0)
    with pytest.raises(InvalidInputError, match="vertical applies to a volume, not to a map"):
        skyroute.pareto(qv.layer(0), (0, 0), (8, 8), vertical="column")


def test_the_volume_front_stops_at_its_memory_limit_with_a_sentence():
    rng = np.random.default_rng(3)
    qv = QualityVolume.from_outage(rng.random((40, 40, 4)) < 0.5, 10.0, [60.0, 90.0, 120.0, 150.0])
    with pytest.raises(SearchLimitError, match="memory limit"):
        skyroute.pareto(qv, (0, 0, 0), (39, 39, 3), budget=SearchBudget(max_memory_bytes=2**20))


def test_pareto_and_sweep_commands_on_a_volume(capsys, tmp_path):
    import csv
    import json

    from conftest import run_cli as run

    rng = np.random.default_rng(5)
    outage = rng.random((16, 16, 3)) < 0.4
    serving = rng.integers(0, 3, (16, 16, 3))
    qv = QualityVolume.from_outage(outage, 10.0, [60.0, 90.0, 120.0], serving_cell=serving)
    vol = tmp_path / "vol.npz"
    qv.save(vol)
    code, out, err = run(capsys, "pareto", vol, "--cells", "--from", 0, 0, 60, "--to", 15, 15, 120, "--json",
                         tmp_path / "front.json", "--png", tmp_path / "front.png", "--quiet")  # fmt: skip
    assert code == 0, err
    doc = json.loads((tmp_path / "front.json").read_text())
    expected = skyroute.pareto(qv, (0, 0, 0), (15, 15, 2))
    assert [p["metrics"]["length_m"] for p in doc["front"]] == pytest.approx([t.length_m for t in expected])
    assert "climb m" in out and (tmp_path / "front.png").stat().st_size > 0
    code, _, err = run(capsys, "pareto", vol, "--cells", "--from", 0, 0, "--to", 15, 15, 120)
    assert code == 1 and "give the source's altitude" in err and err.count("\n") == 1

    pairs = tmp_path / "pairs.csv"
    pairs.write_text("name,source_i,source_j,destination_i,destination_j\np,0,0,15,15\n")
    code, out, err = run(capsys, "sweep", "--map", vol, "--pairs", pairs, "--alphas", "1,3", "--heights", "60,120",
                         "--handover-costs", "0,25", "--out", tmp_path / "sw", "--quiet")  # fmt: skip
    assert code == 0, err
    rows = list(csv.DictReader((tmp_path / "sw" / "metrics.csv").open()))
    # 2 heights x (cost 0: 2 models x 2 algorithms, cost 25: additive x 2 algorithms) x 2 alphas
    assert len(rows) == 2 * (4 + 2) * 2
    for row in rows:
        k = qv.layer_at(float(row["height_m"]))
        t = skyroute.plan(qv.layer(k), (0, 0), (15, 15), alpha=float(row["alpha"]), model=row["model"],
                          algorithm=row["algorithm"], handover_cost=float(row["handover_cost"]))  # fmt: skip
        assert float(row["cost"]) == pytest.approx(t.cost, abs=1e-5) and int(row["handovers"]) == t.handovers
    costly = [r for r in rows if r["handover_cost"] == "25" and r["alpha"] == "1"]
    free = [r for r in rows if r["handover_cost"] == "0" and r["alpha"] == "1" and r["model"] == "additive"]
    assert sum(int(r["handovers"]) for r in costly) <= sum(int(r["handovers"]) for r in free)
    assert (tmp_path / "sw" / "length_m_h60m_ho25.png").exists()
    assert (tmp_path / "sw" / "paths_p_h120m_ho0.png").exists()
    code, _, err = run(capsys, "sweep", "--map", vol, "--pairs", pairs, "--heights", "75", "--out", tmp_path / "x")
    assert code == 1 and "no layer at 75 m" in err
    flat = tmp_path / "flat.npz"
    QualityMap.from_outage(outage[:, :, 0]).save(flat)
    code, _, err = run(
        capsys, "sweep", "--map", flat, "--pairs", pairs, "--handover-costs", "5", "--out", tmp_path / "y"
    )
    assert code == 1 and "needs the serving cells" in err and err.count("\n") == 1


def test_a_handover_cost_on_a_map_with_serving_cells_equals_the_one_layer_volume():
    rng = np.random.default_rng(8)
    outage = rng.random((20, 20)) < 0.4
    serving = rng.integers(0, 4, (20, 20))
    qm = QualityMap.from_outage(outage).with_serving_cells(serving)
    qv = QualityVolume.from_outage(outage[:, :, None], 10.0, [0.0], serving_cell=serving[:, :, None])
    for algorithm in ("dijkstra", "astar"):
        flat = skyroute.plan(qm, (0, 0), (19, 19), alpha=2.0, handover_cost=30.0, algorithm=algorithm)
        deep = skyroute.plan(qv, (0, 0, 0), (19, 19, 0), alpha=2.0, handover_cost=30.0, algorithm=algorithm)
        assert flat.cost == pytest.approx(deep.cost, rel=1e-12) and flat.handovers == deep.handovers
        assert flat.cost == pytest.approx(flat.length_m + flat.outage_m + 30.0 * flat.handovers, rel=1e-9)
        cheap = skyroute.plan(qm, (0, 0), (19, 19), alpha=2.0, algorithm=algorithm)
        assert flat.handovers <= cheap.handovers
    with pytest.raises(InvalidInputError, match="additive model"):
        skyroute.plan(qm, (0, 0), (19, 19), handover_cost=3.0, model="paper")
    with pytest.raises(InvalidInputError, match="needs the serving cells"):
        skyroute.plan(QualityMap.from_outage(outage), (0, 0), (19, 19), handover_cost=3.0)


def test_equal_lengths_that_differ_in_the_last_bit_keep_only_the_point_with_less_outage():
    from skyroute.search.volume import _nondominated

    found = [(59.4360648540116, 48.83, 0), (59.436064854011605, 10.0, 1), (70.0, 0.0, 2), (70.0 + 1e-12, 0.0, 3)]
    assert [e for _, _, e in _nondominated(found)] == [1, 2]
