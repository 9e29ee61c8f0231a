"""The focus-area window search: its pairs meet the paper's criteria, checked with the planners."""

import math

import numpy as np
import pytest
from scipy.ndimage import label

from skyroute import QualityMap, plan
from skyroute.experiments import paper_values as paper
from skyroute.experiments.windows import LENGTH_TOLERANCE, choose_pair, search_windows, served_regions


def _map_with_holes(seed=3):
    # 70 x 70 cells of 10 m: served, with random outage discs, and a band of outage across the middle
    # that leaves a gap, so that straight paths cross holes and detours exist.
    rng = np.random.default_rng(seed)
    i, j = np.meshgrid(np.arange(70), np.arange(70), indexing="ij")
    outage = np.zeros((70, 70), dtype=bool)
    for ci, cj, r in zip(rng.integers(5, 65, 12), rng.integers(5, 65, 12), rng.integers(3, 8, 12), strict=True):
        outage |= (i - ci) ** 2 + (j - cj) ** 2 <= r * r
    outage[20:50, 30:34] = True
    return QualityMap.from_outage(outage, resolution_m=10.0)


@pytest.mark.parametrize("name", list(paper.PAIRS))
def test_a_chosen_pair_meets_the_criteria_with_the_planners_numbers(name):
    qm = _map_with_holes()
    pick = choose_pair(qm, name, np.random.default_rng(0), set())
    assert pick is not None
    pair, note = pick
    target = paper.PAIRS[name]
    shortest = plan(qm, pair.source, pair.destination, alpha=1.0, algorithm="dijkstra", model="paper")
    detour = plan(qm, pair.source, pair.destination, alpha="inf", algorithm="dijkstra", model="paper")
    assert abs(shortest.length_m / target.shortest_m - 1) <= LENGTH_TOLERANCE
    assert shortest.qor_pct > 0 and not qm.outage[pair.source] and not qm.outage[pair.destination]
    assert note.shortest_m == pytest.approx(shortest.length_m) and note.qor_pct == pytest.approx(shortest.qor_pct)
    # The detour lengthening the search computed (scipy over served cells) is the alpha = inf plan's.
    assert note.detour_pct == pytest.approx(100 * (detour.length_m / shortest.length_m - 1), abs=1e-9)
    expected = abs(note.qor_pct - target.qor_shortest_pct["dijkstra"]) + abs(note.detour_pct - target.detour_pct)
    assert note.score == pytest.approx(expected)


def test_no_pair_where_no_served_region_spans_the_length():
    outage = np.zeros((61, 61), dtype=bool)
    outage[:, 30] = True  # two served halves of 300 m: nothing joins cells 815 m apart without outage
    qm = QualityMap.from_outage(outage, resolution_m=10.0)
    assert choose_pair(qm, "pair1", np.random.default_rng(0), set()) is None
    regions = served_regions(qm)
    assert regions.count == 2 and regions.largest_cells == 30 * 61
    assert regions.largest_extent_m == pytest.approx(10 * (60 + (math.sqrt(2) - 1) * 29))


def test_served_regions_against_scipy_labels():
    qm = _map_with_holes(7)
    labels, n = label(~qm.outage, structure=np.ones((3, 3)))
    regions = served_regions(qm)
    assert regions.count == n and regions.largest_cells == np.bincount(labels.ravel())[1:].max()


def test_windows_cover_the_edges_are_ranked_and_repeat():
    big = QualityMap.from_outage(np.tile(_map_with_holes().outage, (2, 2))[:130, :100], resolution_m=10.0)
    windows, searched = search_windows(big, (61, 61), 25, seed=1)
    # Starts every 25 cells plus the last one at the edge: i in {0, 25, 50, 69}, j in {0, 25, 39}.
    assert searched == 4 * 3
    assert windows and all(a.score <= b.score for a, b in zip(windows, windows[1:], strict=False))
    assert {(w.i, w.j) for w in windows} <= {(i, j) for i in (0, 25, 50, 69) for j in (0, 25, 39)}
    again, _ = search_windows(big, (61, 61), 25, seed=1)
    assert [(w.i, w.j, w.score) for w in again] == [(w.i, w.j, w.score) for w in windows]
    for w in windows:
        assert w.origin_m == (10.0 * w.i, 10.0 * w.j) and [p.name for p, _ in w.pairs] == list(paper.PAIRS)
