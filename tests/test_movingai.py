"""Blocked maps against the MovingAI benchmark's known optimal lengths."""

import pytest
from conftest import MOVINGAI

from skyroute import NoPathError, QualityMap, plan
from skyroute.io import read_movingai_scen

SCENARIOS = sorted(MOVINGAI.glob("*.scen")) if MOVINGAI.is_dir() else []


def _map_of(scen):
    # The second field of each problem names the map, sometimes with a folder.
    first = scen.read_text().splitlines()[1]
    return MOVINGAI / first.split("\t")[1].split("/")[-1]


def test_the_benchmark_files_are_there():
    assert len(SCENARIOS) == 6, f"expected the six MovingAI scenario files in {MOVINGAI}"


@pytest.mark.parametrize("scen", SCENARIOS, ids=lambda p: p.name)
def test_every_problem_has_the_known_optimal_length(scen):
    qm = QualityMap.load(_map_of(scen))
    problems = read_movingai_scen(scen)
    assert problems
    solved = unreachable = 0
    for p in problems:
        assert qm.shape[0] > p.start[0] >= 0 and qm.shape[1] > p.start[1] >= 0
        if p.optimal_length == 0 and p.start != p.goal:
            with pytest.raises(NoPathError):
                plan(qm, p.start, p.goal, alpha="inf", corner_cutting=False)
            unreachable += 1
            continue
        t = plan(qm, p.start, p.goal, alpha="inf", model="additive", corner_cutting=False, algorithm="astar")
        assert t.length_m == pytest.approx(p.optimal_length, rel=1e-5, abs=1e-9), (p, t.length_m)
        assert not qm.blocked[t.cells[:, 0], t.cells[:, 1]].any()
        solved += 1
    assert solved + unreachable == len(problems)


def test_dijkstra_agrees_on_a_sample():
    # The terrain is blocked, not outage: no alpha makes it passable, and a finite one changes nothing.
    scen = MOVINGAI / "arena.map.scen"
    qm = QualityMap.load(MOVINGAI / "arena.map")
    for p in read_movingai_scen(scen)[::7]:
        if p.optimal_length == 0 and p.start != p.goal:
            continue
        t = plan(qm, p.start, p.goal, alpha=1.0, corner_cutting=False, algorithm="dijkstra")
        assert t.length_m == pytest.approx(p.optimal_length, rel=1e-5, abs=1e-9)


def test_map_rows_are_flipped_into_the_map_frame(tmp_path):
    path = tmp_path / "tiny.map"
    path.write_text("type octile\nheight 2\nwidth 3\nmap\n@..\n..T\n")
    qm = QualityMap.load(path)
    assert qm.shape == (3, 2) and qm.resolution_m == 1.0
    # The top row (y = 0 in the file) is j = 1 here; the terrain is blocked, never outage.
    assert qm.blocked[:, 1].tolist() == [True, False, False]
    assert qm.blocked[:, 0].tolist() == [False, False, True]
    assert not qm.outage.any() and qm.obstacles.names_at((0, 1)) == ["tiny.map"]
