"""The Grid protocol: what metrics and exports read of a map or a volume, and the one cost-per-metre formula."""

from dataclasses import dataclass

import numpy as np
import pytest

from skyroute import QualityMap, QualityVolume, plan
from skyroute.geo import GeoFrame
from skyroute.grid import Grid, cell_cost_per_m
from skyroute.metrics import build_trajectory


def test_maps_and_volumes_are_grids_with_an_empty_blocked_slot():
    qm = QualityMap.from_sinr(np.array([[0.0, -5.0], [2.0, -3.5]]), sigma_db=2.0)
    qv = QualityVolume.from_map(qm)
    for grid in (qm, qv):
        assert isinstance(grid, Grid) and grid.blocked is None
    assert not isinstance(np.zeros((2, 2)), Grid)


@pytest.mark.parametrize("alpha", [1.0, 2.5, 40.0])
def test_one_formula_for_the_cost_per_metre(alpha):
    p = np.array([[0.0, 0.25], [0.5, 1.0]])
    qm = QualityMap.from_probability(p)
    expected = np.array([[1.0, 1.0 + 0.25 * (alpha - 1)], [1.0 + 0.5 * (alpha - 1), alpha]])
    np.testing.assert_allclose(qm.cell_cost_per_m(alpha), expected, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(QualityVolume.from_map(qm).cell_cost_per_m(alpha)[:, :, 0], qm.cell_cost_per_m(alpha))
    cost = np.array([[1.0, 3.0], [2.0, 1.5]])
    assert cell_cost_per_m(alpha, p, cost) is cost  # a cost map replaces the outage model
    assert QualityMap.from_outage(p > 0.3).cell_cost_per_m(alpha) is None


@dataclass(frozen=True)
class _Bare:
    """A grid that is no QualityMap: only the protocol's members."""

    outage: np.ndarray
    resolution_m: float
    origin_m: tuple[float, float]
    frame: GeoFrame | None = None
    serving_cell: np.ndarray | None = None
    outage_probability: np.ndarray | None = None
    blocked: np.ndarray | None = None

    def cell_cost_per_m(self, alpha: float):
        return cell_cost_per_m(alpha, self.outage_probability)


def test_the_metrics_read_a_grid_through_the_protocol_only():
    mask = np.zeros((5, 5), dtype=bool)
    mask[2, 0:4] = True
    serving = np.zeros((5, 5), dtype=np.int32)
    serving[3:, :] = 1
    qm = QualityMap.from_outage(mask, resolution_m=7.0, origin_m=(100.0, -20.0)).with_serving_cells(serving)
    t = plan(qm, (0, 0), (4, 0), alpha=3.0)
    bare = _Bare(qm.outage, qm.resolution_m, qm.origin_m, serving_cell=serving)
    assert isinstance(bare, Grid)
    again = build_trajectory(bare, t.cells, speed_mps=10.0, alpha=3.0, cost=None, expanded=0, algorithm=None,
                             model="additive", corner_cutting=True)  # fmt: skip
    assert again.metrics() | {"expanded": t.expanded} == t.metrics()
    np.testing.assert_array_equal(again.waypoints_m, t.waypoints_m)
    assert again.handovers == t.handovers == 1
