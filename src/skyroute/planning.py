"""`plan`: one quality-aware flight between two cells of a quality map or volume; `plan_many`: many."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from . import route
from .errors import InvalidInputError, NoPathError
from .metrics import DEFAULT_SPEED_MPS, Trajectory, check_speed
from .qmap import QualityMap
from .rules import Bounds, FlightRules, fold
from .search import ALGORITHMS, SearchBudget, _check_choice
from .volume import QualityVolume

__all__ = ["plan", "plan_many"]


def plan(
    grid: QualityMap | QualityVolume,
    source,
    destination,
    *,
    alpha=1.0,
    algorithm: str = "astar",
    model: str = "additive",
    rules: FlightRules | None = None,
    bounds: Bounds | None = None,
    budget: SearchBudget | None = None,
    speed_mps: float = DEFAULT_SPEED_MPS,
    **flat: Any,
) -> Trajectory:
    """Plan a flight from `source` to `destination`; with a bound, the exact optimum within it.

    Without a bound, the search runs the given `model` and `algorithm` at
    `alpha`. With any bound it switches to the exact label searches of
    :mod:`skyroute.tradeoffs`: the result is then the shortest path that
    meets the outage bounds, or with a length bound the path of least
    (expected) outage within it, with ``model="constrained"`` and ``algorithm="boa*"``,
    and `alpha`, `algorithm` and `model` do not apply. Which search runs is
    decided in :mod:`skyroute.route`, which refuses by name a rule that the
    search would not honour.

    Parameters
    ----------
    grid : QualityMap or QualityVolume
        The map (cells ``(i, j)``) or the volume (cells ``(i, j, k)``); its
        outage cells are charged by `alpha`.
    source, destination : tuple of int
        Cells; use ``qm.cell_of(x_m, y_m)`` for points in metres.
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
        optimum of a fixed cost (2-D maps only).
    rules : FlightRules, optional
        How the flight may move and what it pays besides length: corner
        cutting, neighbours, the vertical moves and altitude limits and the
        climb, descent and handover costs of a volume
        (:class:`skyroute.rules.FlightRules`; default: its defaults).
    bounds : Bounds, optional
        Bounds on the longest outage run (``max_qod`` in states,
        ``max_qod_s`` in seconds at `speed_mps`; binary maps), the total
        (expected) outage (``max_outage_s``, ``max_outage_m``), the QOR
        (``max_qor_pct``; binary grids) and the length (``max_length_m``, or
        ``max_length_pct`` over the shortest path's length)
        (:class:`skyroute.rules.Bounds`). With outage bounds the result is
        the shortest path that meets them, with a length bound the path of
        least outage within it that meets the others
        (:func:`skyroute.tradeoffs.constrained_plan`).
    budget : skyroute.search.SearchBudget, optional
        Memory limit, deadline and progress of the label searches that a
        bound runs. The grid searches need no budget: their memory is a
        fixed number of bytes a cell, checked before they start.
    speed_mps : float, optional
        Constant flight speed for the time metrics, m/s.
    **flat
        A convenience: the fields of `FlightRules` and of `Bounds` by their
        own names (``neighbours=4``, ``max_qod=2``), folded into `rules` and
        `bounds` on entry. A field given both ways is refused by name.

    Returns
    -------
    Trajectory
        The path, its metrics and the inputs.

    Raises
    ------
    InvalidInputError
        A cell outside the map; alpha below 1, NaN or not a number; an unknown
        algorithm or model; a speed that is not positive; a rule or a bound
        that this grid or this search does not honour (naming it).
    NoPathError
        With alpha = inf: source or destination in outage, or every path
        crossing outage.
    InfeasibleConstraintError
        No path meets a bound; the message names the best reachable.

    Examples
    --------
    >>> import numpy as np
    >>> from skyroute import QualityMap, plan
    >>> from skyroute.rules import FlightRules
    >>> mask = np.zeros((5, 5), dtype=bool)
    >>> mask[2, 0:4] = True                     # a wall of outage across x = 2
    >>> qm = QualityMap.from_outage(mask, resolution_m=10.0)
    >>> plan(qm, (0, 0), (4, 0), alpha=1.0).length_m
    40.0
    >>> t = plan(qm, (0, 0), (4, 0), alpha="inf")
    >>> round(t.length_m, 1), t.qor_pct
    (96.6, 0.0)
    >>> plan(qm, (0, 0), (4, 4), rules=FlightRules(neighbours=4)).n_states
    9
    """
    rules, bounds = fold(rules, bounds, flat, where="plan")
    return route.plan(
        grid, source, destination, alpha=alpha, algorithm=algorithm, model=model, rules=rules, bounds=bounds,
        budget=budget, speed_mps=speed_mps,
    )  # fmt: skip


def plan_many(
    grid: QualityMap | QualityVolume,
    pairs: Sequence[tuple[Sequence[int], Sequence[int]]],
    *,
    alpha=1.0,
    algorithm: str = "dijkstra",
    model: str = "additive",
    rules: FlightRules | None = None,
    speed_mps: float = DEFAULT_SPEED_MPS,
    return_errors: bool = False,
    **flat: Any,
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
    **flat
        The fields of `FlightRules` by their own names, as in :func:`plan`;
        a bound is refused (plan a bounded flight with :func:`plan`).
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
    rules, _ = fold(rules, None, flat, where="plan_many", bounded=False)
    _check_choice(algorithm, ALGORITHMS, "algorithm")
    speed = check_speed(speed_mps)
    pairs = [_pair(p, n) for n, p in enumerate(pairs)]
    out: list[Trajectory | NoPathError | None] = [None] * len(pairs)
    groups: dict[tuple, list[int]] = {}
    for n, (src, _) in enumerate(pairs):
        groups.setdefault(tuple(src), []).append(n)
    for src, members in groups.items():
        if algorithm != "dijkstra":
            for n in members:
                out[n] = _or_error(
                    plan, grid, *pairs[n], alpha=alpha, algorithm=algorithm, model=model, rules=rules, speed_mps=speed
                )
            continue
        try:
            found = route._Route.of(grid, src, [pairs[n][1] for n in members], alpha=alpha, model=model, rules=rules,
                                    lenient=True)  # fmt: skip
        except NoPathError as err:
            for n in members:
                out[n] = err
            continue
        found.search("dijkstra", None)
        for n in members:
            out[n] = _or_error(found.trajectory, pairs[n][1], algorithm="dijkstra", speed_mps=speed)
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
