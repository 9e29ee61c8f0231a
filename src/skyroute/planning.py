"""`plan`: one quality-aware flight between two cells of a quality map."""

from __future__ import annotations

import math

from .errors import InvalidInputError
from .metrics import DEFAULT_SPEED_MPS, Trajectory, build_trajectory, check_speed
from .qmap import QualityMap
from .search import SearchBudget, grid_path, parse_alpha
from .search.volume import check_cost
from .volume import QualityVolume

__all__ = ["plan"]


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
    alpha = parse_alpha(alpha)
    speed = check_speed(speed_mps)
    if isinstance(qm, QualityVolume):
        return _plan_volume(
            qm, source, destination, alpha=alpha, algorithm=algorithm, model=model, corner_cutting=corner_cutting,
            speed=speed, climb_cost=climb_cost, descent_cost=descent_cost, handover_cost=handover_cost,
            vertical=vertical, min_altitude_m=min_altitude_m, max_altitude_m=max_altitude_m,
        )  # fmt: skip
    handover = check_cost("handover_cost", handover_cost)
    if qm.is_weighted or handover > 0:
        return _plan_weighted(
            qm, source, destination, alpha=alpha, algorithm=algorithm, model=model, speed=speed,
            handover_cost=handover, corner_cutting=corner_cutting,
        )  # fmt: skip
    volume_only = {"climb_cost": climb_cost, "descent_cost": descent_cost}
    if (
        any(v != 0.0 for v in volume_only.values())
        or vertical != "any"
        or (min_altitude_m, max_altitude_m) != (None, None)
    ):
        raise InvalidInputError(
            "climb and descent costs, vertical and the altitude limits apply to a QualityVolume, not a map."
        )
    result = grid_path(
        qm, source, destination, alpha=alpha, algorithm=algorithm, model=model, corner_cutting=corner_cutting
    )
    return build_trajectory(
        qm,
        result.cells,
        speed_mps=speed,
        alpha=alpha,
        cost=result.cost,
        expanded=result.expanded,
        algorithm=algorithm,
        model=model,
        corner_cutting=corner_cutting,
        extra={"heap_bytes": result.heap_bytes, "work_bytes": result.work_bytes},
    )


def _plan_volume(qv: QualityVolume, source, destination, *, alpha, algorithm, model, corner_cutting, speed, **costs):
    from .metrics import build_volume_trajectory
    from .search.volume import volume_path

    if model != "additive":
        raise InvalidInputError("a volume is planned with the additive model; the paper's model is 2-D only.")
    weight = qv.cell_cost_per_m(alpha)
    if weight is not None and math.isinf(alpha):
        raise InvalidInputError(_SOFT_INF)
    result = volume_path(
        qv, source, destination, alpha=alpha, algorithm=algorithm, corner_cutting=corner_cutting, weight=weight,
        **costs,
    )  # fmt: skip
    return build_volume_trajectory(
        qv,
        result.cells,
        speed_mps=speed,
        alpha=alpha,
        cost=result.cost,
        expanded=result.expanded,
        algorithm=algorithm,
        corner_cutting=corner_cutting,
        extra={"work_bytes": result.work_bytes},
    )


_SOFT_INF = (
    "alpha = inf would forbid every cell with an outage probability above 0, that is every cell of a soft map; "
    "give a finite alpha."
)


def _plan_weighted(
    qm: QualityMap, source, destination, *, alpha, algorithm, model, speed, handover_cost, corner_cutting
) -> Trajectory:
    """A map whose cells cost by a probability or a cost map, or whose handovers cost: the one-layer volume search."""
    from .search.volume import volume_path

    what = "a map planned with a handover cost" if handover_cost > 0 else "a soft or a cost map"
    if model != "additive":
        raise InvalidInputError(f"{what} is planned with the additive model.")
    if qm.cost_per_m is not None and alpha != 1.0:
        raise InvalidInputError("a cost map sets each cell's cost itself; alpha does not apply (leave it at 1).")
    if math.isinf(alpha) and qm.is_weighted:
        raise InvalidInputError(_SOFT_INF)
    if handover_cost > 0 and qm.serving_cell is None:
        raise InvalidInputError(
            "handover_cost needs the serving cells, and this map has none; use a radio map (skyroute map) or a "
            "GeoTIFF with a serving-cell band."
        )
    src, dst = qm.check_cell(source, "source"), qm.check_cell(destination, "destination")
    weight = qm.cell_cost_per_m(alpha)
    result = volume_path(
        QualityVolume.from_map(qm), (*src, 0), (*dst, 0), alpha=alpha, algorithm=algorithm,
        weight=None if weight is None else weight[:, :, None], handover_cost=handover_cost,
        corner_cutting=corner_cutting,
    )  # fmt: skip
    return build_trajectory(
        qm,
        result.cells[:, :2],
        speed_mps=speed,
        alpha=alpha,
        cost=result.cost,
        expanded=result.expanded,
        algorithm=algorithm,
        model=model,
        corner_cutting=corner_cutting,
    )
