"""Exact trade-offs between length and outage, beyond the alpha of the paper.

- :func:`pareto`: every non-dominated pair (path length, outage distance)
  between two cells, each with one path.
- :func:`constrained_plan` (also reached through :func:`skyroute.plan`'s
  ``max_*`` arguments): the shortest path whose outage stays within bounds.

How each bound is solved, exactly:

- ``max_outage_m`` / ``max_outage_s`` (total outage): the shortest path with
  at most that outage distance is a point of the Pareto front of (length,
  outage distance), so it is read off the front.
- ``max_qod`` / ``max_qod_s`` (longest contiguous outage, in states or in
  seconds at the planning speed): a label-setting search over (cell, outage
  run in progress), in which a label is dropped when another at the same
  cell is no longer and has no longer a run; exact. The least reachable run
  is found first, by one exact minimax search, so that an infeasible bound
  is answered without it.

Every search runs within a :class:`skyroute.search.SearchBudget` (memory,
deadline, progress); ``docs/tradeoffs.md`` describes the searches.
- ``max_qor_pct``: QOR counts visited states, a ratio that no additive cost
  expresses. skyroute restricts it to the Pareto front of (length, outage
  distance): the answer is the shortest front path whose QOR meets the bound.
  This can miss a path that the front drops (another is as short and has less
  outage distance) but that visits more states and so has a lower QOR; such a
  path is never shorter than the one found by more than the length of the
  extra steps, and the error message says when no front path qualifies.
"""

from __future__ import annotations

import math

import numpy as np

from .config import BOUND_SLACK
from .errors import InfeasibleConstraintError, InvalidInputError
from .metrics import DEFAULT_SPEED_MPS, Trajectory, build_trajectory, build_volume_trajectory, check_speed
from .qmap import QualityMap
from .search import SearchBudget, least_run_bound, pareto_paths, run_bounded_path
from .search.volume import volume_front
from .volume import QualityVolume

__all__ = ["constrained_plan", "pareto"]


def _trajectory(qm: QualityMap, cells: np.ndarray, speed: float, model: str, corner_cutting: bool, labels: int):
    return build_trajectory(
        qm,
        cells,
        speed_mps=speed,
        alpha=1.0,
        cost=None,
        expanded=labels,
        algorithm="boa*",
        model=model,
        corner_cutting=corner_cutting,
    )


def pareto(
    qm: QualityMap | QualityVolume,
    source,
    destination,
    *,
    corner_cutting: bool = True,
    speed_mps: float = DEFAULT_SPEED_MPS,
    budget: SearchBudget | None = None,
    vertical: str = "any",
    min_altitude_m: float | None = None,
    max_altitude_m: float | None = None,
) -> list[Trajectory]:
    """The Pareto front of (path length, outage distance) from `source` to `destination`.

    Parameters
    ----------
    qm : QualityMap or QualityVolume
        On a volume, lengths are 3-D (the steps of :func:`skyroute.plan` on a
        volume) and climbs, descents and handovers carry no cost of their own.
    source, destination : tuple of int
        Cells ``(i, j)``, or ``(i, j, k)`` on a volume.
    corner_cutting : bool, optional
        As in :func:`skyroute.plan` (it matters only next to impassable cells).
    vertical, min_altitude_m, max_altitude_m : optional
        On a volume, as in :func:`skyroute.plan`.
    speed_mps : float, optional
        Flight speed for the time metrics, m/s.
    budget : SearchBudget, optional
        Memory limit, deadline and progress callback of the search (default:
        half the available memory, no deadline).

    Returns
    -------
    list of Trajectory
        One path per non-dominated (``length_m``, ``outage_m``) pair, by
        increasing length (and so decreasing outage); ``model="pareto"``,
        ``algorithm="boa*"``. The first is a shortest path with the least
        outage among shortest paths, the last an outage-minimal path. Their
        ``expanded`` is the number of labels the search created.

    Examples
    --------
    >>> mask = np.zeros((5, 5), dtype=bool)
    >>> mask[2, 0:4] = True
    >>> front = pareto(QualityMap.from_outage(mask), (0, 0), (4, 0))
    >>> [(round(t.length_m, 1), t.outage_m) for t in front]
    [(40.0, 10.0), (96.6, 0.0)]
    """
    speed = check_speed(speed_mps)
    if isinstance(qm, QualityVolume):
        front = volume_front(
            qm, source, destination, vertical=vertical, corner_cutting=corner_cutting, min_altitude_m=min_altitude_m,
            max_altitude_m=max_altitude_m, budget=budget,
        )  # fmt: skip
        return [
            build_volume_trajectory(
                qm,
                cells,
                speed_mps=speed,
                alpha=1.0,
                cost=None,
                expanded=front.labels,
                algorithm="boa*",
                corner_cutting=corner_cutting,
                model="pareto",
            )  # fmt: skip
            for cells in front.paths
        ]
    if (vertical, min_altitude_m, max_altitude_m) != ("any", None, None):
        raise InvalidInputError("vertical and the altitude limits apply to a QualityVolume, not a map.")
    found = pareto_paths(qm, source, destination, corner_cutting=corner_cutting, budget=budget)
    return [_trajectory(qm, cells, speed, "pareto", corner_cutting, found.labels) for cells in found.paths]


def _check_bound(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a number, got {value!r}.") from None
    if math.isnan(v) or v < 0:
        raise InvalidInputError(f"{name} must be a number >= 0, got {value!r}.")
    return v


def constrained_plan(
    qm: QualityMap,
    source,
    destination,
    *,
    max_qod=None,
    max_qod_s=None,
    max_outage_s=None,
    max_outage_m=None,
    max_qor_pct=None,
    corner_cutting: bool = True,
    speed_mps: float = DEFAULT_SPEED_MPS,
    budget: SearchBudget | None = None,
) -> Trajectory:
    """The shortest path that meets every bound given; see the module docstring for the method.

    `budget` limits every label search it runs (see :func:`pareto`).

    Raises
    ------
    InfeasibleConstraintError
        No path meets the bound; the message names the best value reachable.
    InvalidInputError
        A bound that is negative or not a number, or a run bound (``max_qod``,
        ``max_qod_s``) combined with another bound.
    """
    speed = check_speed(speed_mps)
    bounds = {
        k: _check_bound(k, v)
        for k, v in dict(
            max_qod=max_qod,
            max_qod_s=max_qod_s,
            max_outage_s=max_outage_s,
            max_outage_m=max_outage_m,
            max_qor_pct=max_qor_pct,
        ).items()
        if v is not None
    }
    if not bounds:
        raise InvalidInputError("constrained_plan needs at least one bound.")
    run_bounds = [k for k in ("max_qod", "max_qod_s") if k in bounds]
    if run_bounds and len(bounds) > 1:
        raise InvalidInputError(
            "a bound on the longest outage (max_qod or max_qod_s) cannot be combined with another bound; give it alone."
        )
    if run_bounds:
        key = run_bounds[0]
        if key == "max_qod":
            unit, bound = "states", float(math.floor(bounds[key] + BOUND_SLACK))
        else:
            unit, bound = "m", bounds[key] * speed
        # The least reachable run first: one cheap search decides feasibility, and an infeasible bound
        # then needs no search for the shortest path.
        least = least_run_bound(qm, source, destination, unit=unit, corner_cutting=corner_cutting)
        found = None
        if least <= bound + BOUND_SLACK:
            found = run_bounded_path(
                qm, source, destination, bound=bound, unit=unit, corner_cutting=corner_cutting, budget=budget
            )
        if found is None or not found.paths:
            if key == "max_qod":
                raise InfeasibleConstraintError(
                    f"no path keeps every outage run within {bounds[key]:g} states; the least reachable is "
                    f"{least:g} states."
                )
            raise InfeasibleConstraintError(
                f"no path keeps every outage run within {bounds[key]:g} s at {speed:g} m/s; the least reachable "
                f"is {least / speed:.2f} s."
            )
        return _trajectory(qm, found.paths[0], speed, "constrained", corner_cutting, found.labels)
    front = pareto(qm, source, destination, corner_cutting=corner_cutting, speed_mps=speed, budget=budget)
    limit_m = min(bounds.get("max_outage_m", math.inf), bounds.get("max_outage_s", math.inf) * speed)
    for t in front:
        if t.outage_m <= limit_m + BOUND_SLACK and t.qor_pct <= bounds.get("max_qor_pct", math.inf) + BOUND_SLACK:
            return t
    least_out = front[-1].outage_m
    if least_out > limit_m + BOUND_SLACK:
        if "max_outage_s" in bounds and bounds["max_outage_s"] * speed <= bounds.get("max_outage_m", math.inf):
            raise InfeasibleConstraintError(
                f"no path keeps the outage within {bounds['max_outage_s']:g} s at {speed:g} m/s; the least reachable "
                f"is {least_out / speed:.2f} s."
            )
        raise InfeasibleConstraintError(
            f"no path keeps the outage within {limit_m:g} m; the least reachable is {least_out:.1f} m."
        )
    best_qor = min(t.qor_pct for t in front if t.outage_m <= limit_m + BOUND_SLACK)
    raise InfeasibleConstraintError(
        f"no path on the length-outage Pareto front keeps the QOR within {bounds['max_qor_pct']:g} %; the least "
        f"reachable there is {best_qor:.2f} %."
    )
