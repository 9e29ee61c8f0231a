"""`distance_field`: the additive cost from one source to every cell, and the paths read off it.

Like scikit-image's ``MCP.find_costs``: one Dijkstra that runs until every
reachable cell is closed, keeping each cell's cost and the move that entered
it. Any path from the source is then a walk back along those moves, the same
path :func:`skyroute.plan` finds with ``algorithm="dijkstra"`` (Dijkstra's
order of expansion does not depend on the destination).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import InvalidInputError
from .metrics import DEFAULT_SPEED_MPS, Trajectory, check_speed
from .qmap import QualityMap
from .route import _Route
from .rules import FlightRules, fold
from .volume import QualityVolume

__all__ = ["DistanceField", "distance_field"]


@dataclass(frozen=True, eq=False)
class DistanceField:
    """The least additive cost from `source` to every cell.

    Attributes
    ----------
    source : tuple of int
        ``(i, j)``, or ``(i, j, k)`` on a volume.
    cost : ndarray of float
        N x M (or N x M x K) costs, metres of cost; inf where no path reaches.
    alpha : float
    expanded : int
        Cells the search closed.
    """

    source: tuple[int, ...]
    cost: np.ndarray
    alpha: float
    expanded: int
    _route: _Route | None

    @property
    def has_paths(self) -> bool:
        return self._route is not None

    @property
    def moves(self) -> np.ndarray:
        """The moves, ``(di, dj)`` or ``(di, dj, dk)``, that :attr:`predecessor` indexes."""
        return self._need_route().moves()

    @property
    def predecessor(self) -> np.ndarray:
        """For each cell the index into :attr:`moves` of the move that entered it; -1 at the source and off paths."""
        route = self._need_route()
        parent = route.interior(route.run.parent)
        parent[~np.isfinite(self.cost)] = -1
        parent[self.source] = -1
        return parent

    def path_to(self, cell) -> np.ndarray:
        """The cells of the least-cost path from the source to `cell`, source first."""
        return self._need_route().path_cells(cell)

    def trajectory_to(self, cell, *, speed_mps: float = DEFAULT_SPEED_MPS) -> Trajectory:
        """The flight to `cell` with its metrics, as :func:`skyroute.plan` with Dijkstra gives it."""
        route = self._need_route()
        return route.trajectory(tuple(cell), algorithm="dijkstra", speed_mps=check_speed(speed_mps))

    def _need_route(self) -> _Route:
        if self._route is None:
            raise InvalidInputError("this distance field was computed without predecessors; use predecessors=True.")
        return self._route


def distance_field(
    grid: QualityMap | QualityVolume,
    source,
    *,
    alpha=1.0,
    rules: FlightRules | None = None,
    predecessors: bool = True,
    **flat: Any,
) -> DistanceField:
    """The additive cost from `source` to every cell of a map or a volume (and, with `predecessors`, the paths).

    The cost model is :func:`skyroute.plan`'s additive one, with the same
    `rules` (or their fields by name); the search is Dijkstra, run until
    every reachable cell is closed. With ``predecessors=False`` only the
    costs are kept.

    Examples
    --------
    >>> import numpy as np
    >>> from skyroute import QualityMap
    >>> mask = np.zeros((4, 4), dtype=bool)
    >>> mask[1, :3] = True
    >>> field = distance_field(QualityMap.from_outage(mask), (0, 0), alpha=3.0)
    >>> round(float(field.cost[3, 0]), 3), field.path_to((3, 0)).tolist()
    (50.0, [[0, 0], [1, 0], [2, 0], [3, 0]])
    """
    rules, _ = fold(rules, None, flat, where="distance_field", bounded=False)
    route = _Route.of(grid, source, [], alpha=alpha, model="additive", rules=rules, search="field")
    route.run.search("dijkstra", -1, None)
    cost = route.interior(route.run.g)
    src = tuple(int(v) for v in (route.grid.check_cell(source, "source")))
    return DistanceField(
        source=src,
        cost=cost,
        alpha=route.alpha,
        expanded=route.run.expanded,
        _route=route if predecessors else None,
    )
