"""`plan`: one quality-aware flight between two cells of a quality map or volume; `plan_many`: many."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInputError, NoPathError
from .metrics import DEFAULT_SPEED_MPS, Trajectory, build_trajectory, check_speed
from .qmap import QualityMap
from .search import ALGORITHMS, MODELS, GridRun, SearchBudget, _check_choice, outage_endpoint, parse_alpha
from .search.volume import VolumeRun, check_cost
from .volume import QualityVolume

__all__ = ["plan", "plan_many"]


def plan(
    qm: QualityMap | QualityVolume,
    source,
    destination,
    *,
    alpha=1.0,
    algorithm: str = "astar",
    model: str = "additive",
    corner_cutting: bool = True,
    speed_mps: float = DEFAULT_SPEED_MPS,
    max_qod: float | None = None,
    max_qod_s: float | None = None,
    max_outage_s: float | None = None,
    max_outage_m: float | None = None,
    max_qor_pct: float | None = None,
    budget: SearchBudget | None = None,
    climb_cost: float = 0.0,
    descent_cost: float = 0.0,
    handover_cost: float = 0.0,
    vertical: str = "any",
    min_altitude_m: float | None = None,
    max_altitude_m: float | None = None,
    neighbours: int = 8,
) -> Trajectory:
    """Plan a flight from `source` to `destination`; with a ``max_*`` bound, the shortest flight that meets it.

    Without a bound, the search runs the given `model` and `algorithm` at
    `alpha`. With any ``max_*`` bound it switches to the exact label searches
    of :mod:`skyroute.tradeoffs`: the result is then the shortest path that
    meets the bound, with ``model="constrained"`` and ``algorithm="boa*"``,
    and `alpha`, `algorithm` and `model` do not apply.

    Parameters
    ----------
    qm : QualityMap
        The map; its outage cells are charged by `alpha`.
    source, destination : tuple of int
        Cells ``(i, j)``; use ``qm.cell_of(x_m, y_m)`` for points in metres.
    alpha : float or {"inf", "infinity"}, optional
        Biasing factor of outage cells, ``1 <= alpha <= inf``. 1 gives the
        shortest path, inf the outage-avoiding path.
    algorithm : {"astar", "dijkstra"}, optional
        A* uses the Euclidean heuristic (eq. 13) with the paper model and the
        octile distance with the additive model; Dijkstra none.
    model : {"additive", "paper"}, optional
        ``"additive"``: the exact optimum of ``L + (alpha - 1) L_out`` (metres
        flown, plus alpha - 1 times the metres flown in outage).
        ``"paper"``: the paper's eqs. 10-13, the open list ordered by
        ``m(v) (g(v) + h(v))`` with g the true distance; a valid path, not the
        optimum of a fixed cost.
    corner_cutting : bool, optional
        Allow a diagonal step between two impassable cells (the paper's rule).
        False forbids a diagonal step next to any impassable cell (MovingAI's
        rule). Only alpha = inf makes outage cells impassable.
    speed_mps : float, optional
        Constant flight speed for the time metrics, m/s.
    max_qod, max_qod_s, max_outage_s, max_outage_m, max_qor_pct : float, optional
        Bounds on the longest outage run (states, or seconds at `speed_mps`),
        the total outage (seconds or metres) and the QOR (%). With any of them
        the result is the shortest path that meets them
        (:func:`skyroute.tradeoffs.constrained_plan`, ``model="constrained"``);
        `alpha`, `algorithm` and `model` then do not apply.
    budget : skyroute.search.SearchBudget, optional
        Memory limit, deadline and progress of the label searches that a
        ``max_*`` bound runs. The grid searches need no budget: their memory
        is a fixed number of bytes a cell, checked before they start.
    climb_cost, descent_cost, handover_cost : float, optional
        On a :class:`~skyroute.QualityVolume` (cells ``(i, j, k)``): metres of
        cost per metre climbed or descended, and per change of serving cell
        (which needs the volume's serving cells). Default 0. `handover_cost`
        also applies to a map with serving cells (a radio map), with the
        additive model.
    vertical : {"any", "column"}, optional
        On a volume: the 26 moves, or straight climbs and descents only.
    min_altitude_m, max_altitude_m : float, optional
        On a volume: the layers a path may use.
    neighbours : {8, 4}, optional
        The in-layer moves: the 8 king's moves (default), or the 4 straight
        ones (the move set of grid-world studies such as SNARM's).

    Returns
    -------
    Trajectory
        The path, its metrics and the inputs.

    Raises
    ------
    InvalidInputError
        A cell outside the map; alpha below 1, NaN or not a number; an unknown
        algorithm or model; a speed that is not positive.
    NoPathError
        With alpha = inf: source or destination in outage, or every path
        crossing outage.
    InfeasibleConstraintError
        No path meets a ``max_*`` bound; the message names the best reachable.

    Examples
    --------
    >>> import numpy as np
    >>> from skyroute import QualityMap, plan
    >>> mask = np.zeros((5, 5), dtype=bool)
    >>> mask[2, 0:4] = True                     # a wall of outage across x = 2
    >>> qm = QualityMap.from_outage(mask, resolution_m=10.0)
    >>> plan(qm, (0, 0), (4, 0), alpha=1.0).length_m
    40.0
    >>> t = plan(qm, (0, 0), (4, 0), alpha="inf")
    >>> round(t.length_m, 1), t.qor_pct
    (96.6, 0.0)
    """
    bounds = dict(
        max_qod=max_qod,
        max_qod_s=max_qod_s,
        max_outage_s=max_outage_s,
        max_outage_m=max_outage_m,
        max_qor_pct=max_qor_pct,
    )
    if any(v is not None for v in bounds.values()):
        from .tradeoffs import constrained_plan

        if isinstance(qm, QualityVolume) or qm.is_weighted:
            raise InvalidInputError(
                "the max_* bounds apply to a binary QualityMap; a volume, a soft or a cost map is planned by its costs."
            )

        if parse_alpha(alpha) != 1.0:
            raise InvalidInputError(
                "with an outage bound the plan is the shortest path that meets it; "
                "alpha does not apply (leave it at 1)."
            )
        return constrained_plan(
            qm, source, destination, corner_cutting=corner_cutting, speed_mps=speed_mps, budget=budget, **bounds
        )
    speed = check_speed(speed_mps)
    route = _Route.of(
        qm, source, [destination], alpha=alpha, model=model, corner_cutting=corner_cutting, climb_cost=climb_cost,
        descent_cost=descent_cost, handover_cost=handover_cost, vertical=vertical, min_altitude_m=min_altitude_m,
        max_altitude_m=max_altitude_m, neighbours=neighbours,
    )  # fmt: skip
    _check_choice(algorithm, ALGORITHMS, "algorithm")
    route.search(algorithm, route.destinations[0])
    return route.trajectory(route.destinations[0], algorithm=algorithm, speed_mps=speed)


def plan_many(
    qm: QualityMap | QualityVolume,
    pairs: Sequence[tuple[Sequence[int], Sequence[int]]],
    *,
    alpha=1.0,
    algorithm: str = "dijkstra",
    model: str = "additive",
    corner_cutting: bool = True,
    speed_mps: float = DEFAULT_SPEED_MPS,
    climb_cost: float = 0.0,
    descent_cost: float = 0.0,
    handover_cost: float = 0.0,
    vertical: str = "any",
    min_altitude_m: float | None = None,
    max_altitude_m: float | None = None,
    neighbours: int = 8,
    return_errors: bool = False,
) -> list[Trajectory | NoPathError]:
    """Plan many flights, one search per source: :func:`plan` for each ``(source, destination)`` of `pairs`.

    With ``algorithm="dijkstra"`` the pairs are grouped by source, and one
    search runs from each source until all its destinations are closed.
    Dijkstra's order of expansion does not depend on the destination, and a
    closed cell's predecessor never changes, so each result is the one
    :func:`plan` gives: the same cost and the same path, cell for cell. Its
    ``expanded`` counts the cells the shared search closed. A* aims at one
    destination, so ``algorithm="astar"`` plans each pair on its own.

    Parameters
    ----------
    pairs : sequence of (source, destination)
        Cells ``(i, j)``, or ``(i, j, k)`` on a volume.
    return_errors : bool, optional
        False (default): a pair without a path raises its
        :class:`~skyroute.errors.NoPathError`. True: the error takes the
        pair's place in the list, as ``asyncio.gather(return_exceptions=True)``
        does.
    Other parameters as in :func:`plan`.

    Returns
    -------
    list of Trajectory (or NoPathError with `return_errors`), in the order of `pairs`.

    Examples
    --------
    >>> import numpy as np
    >>> from skyroute import QualityMap
    >>> qm = QualityMap.from_outage(np.zeros((6, 6), dtype=bool))
    >>> [round(t.length_m, 1) for t in plan_many(qm, [((0, 0), (5, 0)), ((0, 0), (5, 5))])]
    [50.0, 70.7]
    """
    _check_choice(algorithm, ALGORITHMS, "algorithm")
    speed = check_speed(speed_mps)
    options: dict = dict(
        alpha=alpha, model=model, corner_cutting=corner_cutting, climb_cost=climb_cost, descent_cost=descent_cost,
        handover_cost=handover_cost, vertical=vertical, min_altitude_m=min_altitude_m, max_altitude_m=max_altitude_m,
        neighbours=neighbours,
    )  # fmt: skip
    pairs = [_pair(p, n) for n, p in enumerate(pairs)]
    out: list[Trajectory | NoPathError | None] = [None] * len(pairs)
    groups: dict[tuple, list[int]] = {}
    for n, (src, _) in enumerate(pairs):
        groups.setdefault(tuple(src), []).append(n)
    for src, members in groups.items():
        if algorithm != "dijkstra":
            for n in members:
                out[n] = _or_error(plan, qm, *pairs[n], algorithm=algorithm, speed_mps=speed, **options)
            continue
        try:
            route = _Route.of(qm, src, [pairs[n][1] for n in members], lenient=True, **options)
        except NoPathError as err:
            for n in members:
                out[n] = err
            continue
        route.search("dijkstra", None)
        for n in members:
            out[n] = _or_error(route.trajectory, pairs[n][1], algorithm="dijkstra", speed_mps=speed)
    if not return_errors:
        for result in out:
            if isinstance(result, NoPathError):
                raise result
    return out  # type: ignore[return-value]


def _pair(pair, n: int):
    try:
        source, destination = pair
        return tuple(source), tuple(destination)
    except (TypeError, ValueError):
        raise InvalidInputError(f"pair {n} must be (source, destination), two cells, got {pair!r}.") from None


def _or_error(make, *args, **kwargs):
    """``make(*args, **kwargs)``, or the NoPathError it raises."""
    try:
        return make(*args, **kwargs)
    except NoPathError as err:
        return err


@dataclass(eq=False)
class _Route:
    """How a map or a volume is searched from one source, and how its results become trajectories.

    A binary map goes to the grid kernel; a soft or cost map, or a map whose
    handovers cost, to the one-layer volume search; a volume to the volume
    search. `destinations` are the cells the search serves, in its own terms.
    """

    grid: QualityMap | QualityVolume
    run: GridRun | VolumeRun
    destinations: list  # cells of the search: (i, j), or (i, j, k) on a volume or a map's one-layer volume
    reachable: list  # those the search can close (with alpha = inf, not in outage)
    alpha: float
    model: str
    corner_cutting: bool
    flat: bool  # a map searched as its one-layer volume

    @classmethod
    def of(
        cls, qm, source, destinations, *, alpha, model, corner_cutting, climb_cost, descent_cost, handover_cost,
        vertical, min_altitude_m, max_altitude_m, neighbours: int = 8, lenient: bool = False,
    ) -> _Route:  # fmt: skip
        """Check the inputs as :func:`plan` does and set up the search (`lenient`: skip endpoint outage checks)."""
        from .search.volume import VolumeRun

        alpha = parse_alpha(alpha)
        _check_choice(model, MODELS, "model")
        costs = dict(climb_cost=climb_cost, descent_cost=descent_cost, handover_cost=handover_cost)
        limits = dict(vertical=vertical, min_altitude_m=min_altitude_m, max_altitude_m=max_altitude_m)
        if isinstance(qm, QualityVolume):
            if model != "additive":
                raise InvalidInputError("a volume is planned with the additive model; the paper's model is 2-D only.")
            weight = qm.cell_cost_per_m(alpha)
            if weight is not None and math.isinf(alpha):
                raise InvalidInputError(_SOFT_INF)
            dsts = [qm.check_cell(d, "destination") for d in destinations]
            src = qm.check_cell(source, "source")
            checked = dsts if not lenient else _reachable_ends(qm, alpha, dsts)
            run = VolumeRun.start(
                qm, src, checked, alpha=alpha, corner_cutting=corner_cutting, weight=weight, neighbours=neighbours,
                **costs, **limits,
            )  # fmt: skip
            return cls(qm, run, dsts, checked, alpha, model, bool(corner_cutting), False)
        handover = check_cost("handover_cost", handover_cost)
        if any(v != 0.0 for v in (climb_cost, descent_cost)) or limits != dict(
            vertical="any", min_altitude_m=None, max_altitude_m=None
        ):
            raise InvalidInputError(
                "climb and descent costs, vertical and the altitude limits apply to a QualityVolume, not a map."
            )
        src2 = qm.check_cell(source, "source")
        dsts2 = [qm.check_cell(d, "destination") for d in destinations]
        if qm.is_weighted or handover > 0:
            what = "a map planned with a handover cost" if handover > 0 else "a soft or a cost map"
            if model != "additive":
                raise InvalidInputError(f"{what} is planned with the additive model.")
            if qm.cost_per_m is not None and alpha != 1.0:
                raise InvalidInputError(
                    "a cost map sets each cell's cost itself; alpha does not apply (leave it at 1)."
                )
            if math.isinf(alpha) and qm.is_weighted:
                raise InvalidInputError(_SOFT_INF)
            if handover > 0 and qm.serving_cell is None:
                raise InvalidInputError(
                    "handover_cost needs the serving cells, and this map has none; use a radio map (skyroute map) "
                    "or a GeoTIFF with a serving-cell band."
                )
            weight = qm.cell_cost_per_m(alpha)
            ends = [(*d, 0) for d in (dsts2 if not lenient else _reachable_ends(qm, alpha, dsts2))]
            run = VolumeRun.start(
                QualityVolume.from_map(qm), (*src2, 0), ends, alpha=alpha, corner_cutting=corner_cutting,
                weight=None if weight is None else weight[:, :, None], climb_cost=0.0, descent_cost=0.0,
                handover_cost=handover, vertical="any", min_altitude_m=None, max_altitude_m=None,
                neighbours=neighbours,
            )  # fmt: skip
            return cls(qm, run, [(*d, 0) for d in dsts2], ends, alpha, model, bool(corner_cutting), True)
        ends2 = dsts2 if not lenient else _reachable_ends(qm, alpha, dsts2)
        _check_endpoints(qm, alpha, (("source", src2), *(("destination", d) for d in ends2)))
        run2 = GridRun.start(qm, src2, alpha, model, corner_cutting, neighbours)
        return cls(qm, run2, dsts2, ends2, alpha, model, bool(corner_cutting), False)

    def search(self, algorithm: str, destination) -> None:
        """Search to `destination`, or (None) until every reachable destination of the route is closed."""
        if destination is not None:
            self.run.search(algorithm, self.run.node(destination))
            return
        if not self.reachable:
            return  # every destination fails on its own (alpha = inf, in outage)
        marks = np.zeros(self.run.n_nodes, dtype=np.uint8)
        for d in self.reachable:
            marks[self.run.node(d)] = 1
        self.run.search(algorithm, -1, marks)

    def trajectory(self, destination, *, algorithm: str, speed_mps: float) -> Trajectory:
        """The flight to `destination` (in the caller's terms for a map: ``(i, j)``)."""
        from .metrics import build_volume_trajectory

        if self.flat:
            destination = (*destination[:2], 0)
        cell = tuple(destination[: self.grid.outage.ndim])
        if math.isinf(self.alpha) and self.grid.outage[cell]:
            raise outage_endpoint("destination", cell)
        result = self.run.result(destination)
        common: dict = dict(speed_mps=speed_mps, alpha=self.alpha, cost=result.cost, expanded=result.expanded,
                            algorithm=algorithm, corner_cutting=self.corner_cutting)  # fmt: skip
        if isinstance(self.grid, QualityVolume):
            return build_volume_trajectory(self.grid, result.cells, extra={"work_bytes": result.work_bytes}, **common)
        if self.flat:
            return build_trajectory(self.grid, result.cells[:, :2], model=self.model, **common)
        extra = {"heap_bytes": result.heap_bytes, "work_bytes": result.work_bytes}
        return build_trajectory(self.grid, result.cells, model=self.model, extra=extra, **common)


def _reachable_ends(grid, alpha: float, cells: list) -> list:
    """The destinations a search can close: with alpha = inf, those not in outage (the others fail one by one)."""
    if not math.isinf(alpha):
        return cells
    return [c for c in cells if not grid.outage[tuple(c)]]


def _check_endpoints(qm: QualityMap, alpha: float, cells) -> None:
    if math.isinf(alpha):
        for name, cell in cells:
            if qm.outage[cell]:
                raise outage_endpoint(name, cell)


_SOFT_INF = (
    "alpha = inf would forbid every cell with an outage probability above 0, that is every cell of a soft map; "
    "give a finite alpha."
)
