"""The exact front of (length, expected outage distance) on soft volumes and soft maps.

The oracle is a label-correcting search (Martins, `oracles.soft_pareto_front`)
over the explicit graph of the volume's moves (`oracles.volume_edges`: blocked
cells and the box rule, the vertical mode), each move of length l given the
second cost ``l (p(u) + p(v)) / 2``.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracles import random_soft_case, soft_pareto_front

import skyroute
from skyroute import QualityMap, QualityVolume

TOL = 1e-7


@st.composite
def soft_case(draw, max_layers=3):
    n, m, nk = draw(st.integers(1, 6)), draw(st.integers(1, 6)), draw(st.integers(1, max_layers))
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    prob, blocked, altitudes, src, dst = random_soft_case(rng, (n, m, nk), draw(st.sampled_from([0.0, 0.15])))
    # Some cells certain of outage too, as a learned map's far-from-threshold cells are.
    prob[(rng.random(prob.shape) < 0.1) & (prob > 0)] = 1.0
    return prob, blocked, altitudes, src, dst, draw(st.sampled_from(["any", "column"]))


def _volume(prob, blocked, altitudes):
    qv = QualityVolume.from_probability(prob, 10.0, altitudes)
    return qv.with_blocked(blocked) if blocked.any() else qv


def _expected_recount(qv, cells):
    """(length, expected outage) of a path's cells, recounted from the volume."""
    z = qv.altitudes_m[cells[:, 2]]
    xy = (cells[:, :2] + 0.5) * qv.resolution_m
    step = np.sqrt((np.diff(xy, axis=0) ** 2).sum(1) + np.diff(z) ** 2)
    p = qv.outage_probability[cells[:, 0], cells[:, 1], cells[:, 2]]
    return float(step.sum()), float((0.5 * step * (p[:-1] + p[1:])).sum())


@settings(max_examples=100, deadline=None)
@given(soft_case())
def test_soft_volume_front_equals_the_label_correcting_search(case):
    prob, blocked, altitudes, src, dst, vertical = case
    ref = soft_pareto_front(prob, altitudes, 10.0, src, dst, vertical=vertical, blocked=blocked, tol=TOL)
    qv = _volume(prob, blocked, altitudes)
    if not ref:
        with pytest.raises(skyroute.NoPathError):
            skyroute.pareto(qv, src, dst, vertical=vertical)
        return
    front = skyroute.pareto(qv, src, dst, vertical=vertical)
    got = [(t.length_m, t.expected_outage_m) for t in front]
    assert len(got) == len(ref), (got, ref)
    for (length, out), (rl, ro) in zip(got, ref, strict=True):
        assert length == pytest.approx(rl, rel=1e-9, abs=1e-9) and out == pytest.approx(ro, rel=1e-9, abs=1e-9)
    for t in front:
        assert tuple(t.cells[0]) == src and tuple(t.cells[-1]) == dst
        assert not blocked[tuple(t.cells.T)].any()
        assert (t.length_m, t.expected_outage_m) == pytest.approx(_expected_recount(qv, t.cells), abs=1e-9)


@settings(max_examples=60, deadline=None)
@given(soft_case(max_layers=1))
def test_soft_map_front_equals_the_label_correcting_search(case):
    prob, blocked, altitudes, src, dst, _ = case
    ref = soft_pareto_front(prob, altitudes, 10.0, src, dst, blocked=blocked, tol=TOL)
    qm = QualityMap.from_probability(prob[:, :, 0], 10.0)
    if blocked.any():
        qm = qm.with_blocked(blocked[:, :, 0])
    if not ref:
        with pytest.raises(skyroute.NoPathError):
            skyroute.pareto(qm, src[:2], dst[:2])
        return
    front = skyroute.pareto(qm, src[:2], dst[:2])
    got = [(t.length_m, t.expected_outage_m) for t in front]
    assert len(got) == len(ref), (got, ref)
    for (length, out), (rl, ro) in zip(got, ref, strict=True):
        assert length == pytest.approx(rl, rel=1e-9, abs=1e-9) and out == pytest.approx(ro, rel=1e-9, abs=1e-9)
    assert all(t.cells.shape[1] == 2 and t.model == "pareto" for t in front)


@pytest.mark.parametrize("seed", range(4))
def test_every_alpha_optimum_lies_on_the_soft_front(seed):
    """The additive model at alpha costs length + (alpha - 1) x expected outage: its optimum is a front point."""
    rng = np.random.default_rng(seed)
    prob = rng.random((9, 8, 3)) ** 2
    qv = QualityVolume.from_probability(prob, 10.0, [40.0, 70.0, 100.0])
    src, dst = (0, 0, 0), (8, 7, 2)
    front = skyroute.pareto(qv, src, dst)
    for alpha in (1.5, 3.0, 9.0, 40.0):
        t = skyroute.plan(qv, src, dst, alpha=alpha)
        best = min(f.length_m + (alpha - 1.0) * f.expected_outage_m for f in front)
        assert t.cost == pytest.approx(best, rel=1e-9)
        # The plan's own point is one of the front's (or ties one in cost at this alpha).
        assert t.length_m + (alpha - 1.0) * t.expected_outage_m == pytest.approx(best, rel=1e-9)
    # The ends: the shortest path's length, and the least expected outage of any path.
    assert front[0].length_m == pytest.approx(skyroute.plan(qv, src, dst, alpha=1.0).length_m, rel=1e-12)
    least = skyroute.plan(qv, src, dst, alpha=1e6)
    assert front[-1].expected_outage_m == pytest.approx(least.expected_outage_m, rel=1e-6, abs=1e-9)


def test_soft_front_on_the_command_line(capsys, tmp_path):
    import json

    from conftest import run_cli as run

    prob = np.random.default_rng(3).random((7, 6, 2))
    qv = QualityVolume.from_probability(prob, 10.0, [60.0, 90.0])
    qv.save(tmp_path / "v.npz")
    args = ("pareto", tmp_path / "v.npz", "--cells", "--from", 0, 0, 60, "--to", 6, 5, 90)
    code, out, err = run(capsys, *args, "--json", tmp_path / "f.json", "--csv", tmp_path / "f.csv")
    assert code == 0, err
    assert "expected outage m" in out
    doc = json.loads((tmp_path / "f.json").read_text())
    direct = skyroute.pareto(qv, (0, 0, 0), (6, 5, 1))
    assert [p["metrics"]["expected_outage_m"] for p in doc["front"]] == pytest.approx(
        [t.expected_outage_m for t in direct]
    )
    header = (tmp_path / "f.csv").read_text().splitlines()[0].split(",")
    assert "expected_outage_m" in header
    code, _, err = run(capsys, *args, "--png", tmp_path / "f.png")
    assert code == 1 and "a soft one's front is in expected outage" in err and not (tmp_path / "f.png").exists()
