"""Exact trade-offs between length and outage, beyond the alpha of the paper.

- :func:`pareto`: every non-dominated pair (path length, outage distance)
  between two cells, each with one path; on a soft map or volume the outage
  distance is the expected one (each step's halves weighted by their cells'
  outage probabilities), the criterion of the soft additive model.
- :func:`constrained_plan` (also reached through :func:`skyroute.plan`'s
  ``max_*`` arguments): the shortest path whose outage stays within bounds,
  or the path of least outage within a length.

How each bound is solved, exactly:

- ``max_length_m`` / ``max_length_pct`` (the length, in metres or in percent
  over the shortest path's): the path of least (expected) outage within it,
  the shorter of two with equal outage, is the front's last point within the
  length; on a volume or a soft map the front search drops every label that
  cannot meet it. Given with an outage bound, the least-outage front point
  within the length that meets that bound too.

- ``max_outage_m`` / ``max_outage_s`` (total outage): the shortest path with
  at most that outage distance is a point of the Pareto front of (length,
  outage distance), so it is read off the front.
- ``max_qod`` / ``max_qod_s`` (longest contiguous outage, in states or in
  seconds at the planning speed): a label-setting search over (cell, outage
  run in progress), in which a label is dropped when another at the same
  cell is no longer and has no longer a run; exact. The least reachable run
  is found first, by one exact minimax search, so that an infeasible bound
  is answered without it.
- ``max_qor_pct``: QOR counts visited states, a ratio that no additive cost
  expresses. skyroute restricts it to the Pareto front of (length, outage
  distance): the answer is the shortest front path whose QOR meets the bound.
  This can miss a path that the front drops (another is as short and has less
  outage distance) but that visits more states and so has a lower QOR; such a
  path is never shorter than the one found by more than the length of the
  extra steps, and the error message says when no front path qualifies.

Every search runs within a :class:`skyroute.search.SearchBudget` (memory,
deadline, progress); ``docs/tradeoffs.md`` describes the searches. Which
one runs, on a map or a volume, is decided in :mod:`skyroute.route`.
"""

from __future__ import annotations

from typing import Any

from . import route
from .metrics import DEFAULT_SPEED_MPS, Trajectory
from .qmap import QualityMap
from .rules import Bounds, FlightRules, fold
from .search import SearchBudget
from .volume import QualityVolume

__all__ = ["constrained_plan", "pareto"]


def pareto(
    grid: QualityMap | QualityVolume,
    source,
    destination,
    *,
    rules: FlightRules | None = None,
    speed_mps: float = DEFAULT_SPEED_MPS,
    budget: SearchBudget | None = None,
    **flat: Any,
) -> list[Trajectory]:
    """The Pareto front of (path length, outage distance) from `source` to `destination`.

    Parameters
    ----------
    grid : QualityMap or QualityVolume
        A binary or a soft map, or a volume. On a volume, lengths are 3-D (the
        steps of :func:`skyroute.plan` on a volume) and climbs, descents and
        handovers carry no cost of their own. On a soft grid the outage is the
        expected one (``expected_outage_m``), so that the additive optimum at
        every alpha is a point of the front. A cost map is refused.
    source, destination : tuple of int
        Cells ``(i, j)``, or ``(i, j, k)`` on a volume.
    rules : FlightRules, optional
        As in :func:`skyroute.plan`. The front honours `corner_cutting` (it
        matters only next to impassable cells) and, on a volume, `vertical`
        and the altitude limits; it refuses any other rule by name.
    speed_mps : float, optional
        Flight speed for the time metrics, m/s.
    budget : SearchBudget, optional
        Memory limit, deadline and progress callback of the search (default:
        half the available memory, no deadline).
    **flat
        The fields of `FlightRules` by their own names, as in :func:`skyroute.plan`.

    Returns
    -------
    list of Trajectory
        One path per non-dominated (``length_m``, ``outage_m``) pair
        (``expected_outage_m`` on a soft grid), by
        increasing length (and so decreasing outage); ``model="pareto"``,
        ``algorithm="boa*"``. The first is a shortest path with the least
        outage among shortest paths, the last an outage-minimal path. Their
        ``expanded`` is the number of labels the search created.

    Examples
    --------
    >>> import numpy as np
    >>> mask = np.zeros((5, 5), dtype=bool)
    >>> mask[2, 0:4] = True
    >>> front = pareto(QualityMap.from_outage(mask), (0, 0), (4, 0))
    >>> [(round(t.length_m, 1), t.outage_m) for t in front]
    [(40.0, 10.0), (96.6, 0.0)]
    """
    rules, _ = fold(rules, None, flat, where="pareto", bounded=False)
    return route.front(grid, source, destination, rules=rules, budget=budget, speed_mps=speed_mps)


def constrained_plan(
    grid: QualityMap | QualityVolume,
    source,
    destination,
    *,
    bounds: Bounds | None = None,
    rules: FlightRules | None = None,
    speed_mps: float = DEFAULT_SPEED_MPS,
    budget: SearchBudget | None = None,
    **flat: Any,
) -> Trajectory:
    """The flight within every bound given: the shortest, or with a length bound the least outage; see the module.

    `grid` is a binary or a soft map or a volume (a run bound: a binary map).
    `bounds` and `rules` (or their fields by name, as in
    :func:`skyroute.plan`); the bounded searches honour `corner_cutting` and,
    on a volume, `vertical` and the altitude limits, and refuse any other
    rule by name. `budget` limits every label search it
    runs (see :func:`pareto`). The result has ``model="constrained"``
    whichever bound chose it.

    Raises
    ------
    InfeasibleConstraintError
        No path meets the bound; the message names the best value reachable
        (for a length bound, the shortest length).
    InvalidInputError
        No bound; a bound that is negative or not a number; a run bound
        (``max_qod``, ``max_qod_s``) combined with another bound, or given
        for a grid other than a binary map; a QOR bound on a soft grid.

    Examples
    --------
    >>> import numpy as np
    >>> mask = np.zeros((5, 5), dtype=bool)
    >>> mask[2, 0:4] = True
    >>> t = constrained_plan(QualityMap.from_outage(mask), (0, 0), (4, 0), max_outage_m=0)
    >>> round(t.length_m, 1), t.model
    (96.6, 'constrained')
    >>> [round(constrained_plan(QualityMap.from_outage(mask), (0, 0), (4, 0), max_length_m=m).outage_m, 1)
    ...  for m in (50, 100)]  # the least outage within 50 m, and within 100 m
    [10.0, 0.0]
    """
    rules, bounds = fold(rules, bounds, flat, where="constrained_plan")
    return route.bounded(grid, source, destination, rules=rules, bounds=bounds, budget=budget, speed_mps=speed_mps)
