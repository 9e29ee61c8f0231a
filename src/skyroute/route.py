"""Which search a request runs: the one place that tells a map from a volume and a bounded plan from one at an alpha.

The faces (:func:`skyroute.plan`, :func:`skyroute.plan_many`,
:func:`skyroute.distance_field`, :func:`skyroute.pareto`,
:func:`skyroute.tradeoffs.constrained_plan`) fold their keywords into a
:class:`~skyroute.rules.FlightRules` and a :class:`~skyroute.rules.Bounds`
and come here. Each entry asks :meth:`FlightRules.check_for` with the grid's
kind and its search before anything runs, so that a rule a search cannot
honour is refused by name:

- :func:`plan`: with a bound, :func:`bounded`; without, one search at a
  fixed alpha, set up by `_Route`;
- :func:`front`: the Pareto front of (length, expected outage distance), by
  the 2-D label search (a binary map) or the volume's BOA* (a volume, or a
  soft map as its one-layer volume);
- :func:`bounded`: the flight within the bounds, read off the front (the
  methods are those of :mod:`skyroute.tradeoffs`);
- `_Route`: how a map or a volume is searched from one source at an alpha
  (a plan, many plans, a distance field) and how its results become
  trajectories.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._checks import check_unbounded_choices
from .config import BOUND_SLACK
from .errors import InfeasibleConstraintError, InvalidInputError
from .metrics import Trajectory, build_trajectory, build_volume_trajectory, check_speed
from .qmap import QualityMap
from .rules import Bounds, FlightRules
from .search import (
    ALGORITHMS,
    MODELS,
    GridRun,
    SearchBudget,
    _check_choice,
    least_run_bound,
    outage_endpoint,
    pareto_paths,
    parse_alpha,
    run_bounded_path,
)
from .search._grid import MOVES, check_ends_free
from .search._label_paths import check_joined
from .search.volume import VolumeRun, volume_front
from .volume import QualityVolume

__all__ = ["altitudes_of", "bounded", "front", "kind_of", "plan"]


def kind_of(grid: QualityMap | QualityVolume) -> str:
    """The kind of `grid` in the terms of :mod:`skyroute.rules`: ``"volume"`` or ``"map"``."""
    return "volume" if isinstance(grid, QualityVolume) else "map"


def altitudes_of(grid: QualityMap | QualityVolume) -> np.ndarray | None:
    """The layers' altitudes of a volume, m; None for a map (one flight height, if any, in its metadata)."""
    return grid.altitudes_m if isinstance(grid, QualityVolume) else None


def plan(
    grid: QualityMap | QualityVolume, source, destination, *, alpha, algorithm: str, model: str, rules: FlightRules,
    bounds: Bounds, budget: SearchBudget | None, speed_mps: float,
) -> Trajectory:  # fmt: skip
    """One flight: with `bounds`, the shortest within them (:func:`bounded`); else the search at `alpha`."""
    speed = check_speed(speed_mps)
    if bounds:
        if parse_alpha(alpha) != 1.0:
            raise InvalidInputError(
                "with a bound (max_*) the plan is the exact optimum within it; alpha does not apply (leave it at 1)."
            )
        # A label search has no algorithm or model to choose: one that would not be used is refused, not dropped.
        check_unbounded_choices(next(iter(bounds.given())), model=(model, "additive"), algorithm=(algorithm, "astar"))
        return bounded(grid, source, destination, rules=rules, bounds=bounds, budget=budget, speed_mps=speed)
    route = _Route.of(grid, source, [destination], alpha=alpha, model=model, rules=rules)
    _check_choice(algorithm, ALGORITHMS, "algorithm")
    route.search(algorithm, route.destinations[0])
    return route.trajectory(route.destinations[0], algorithm=algorithm, speed_mps=speed)


def front(
    grid: QualityMap | QualityVolume, source, destination, *, rules: FlightRules, budget: SearchBudget | None,
    speed_mps: float,
) -> list[Trajectory]:  # fmt: skip
    """The Pareto front of (length, expected outage distance), one trajectory a point (see :func:`skyroute.pareto`)."""
    speed = check_speed(speed_mps)
    rules.check_for(kind_of(grid), "pareto")
    return _front(grid, source, destination, rules=rules, budget=budget, speed=speed, model="pareto")


def _front(
    grid: QualityMap | QualityVolume, source, destination, *, rules: FlightRules, budget: SearchBudget | None,
    speed: float, model: str, max_length_m: float = math.inf,
) -> list[Trajectory]:  # fmt: skip
    """The front's trajectories, by increasing length; with `max_length_m` only its points within that length (m).

    A binary map goes to the 2-D label search (integer step counts, exact
    lengths), which finds the whole front; a soft map, whose second costs are
    real numbers, to the volume's BOA* on its one-layer volume; a volume to
    the volume's BOA*, which drops the labels that cannot meet `max_length_m`.
    """
    common: dict = dict(speed_mps=speed, alpha=1.0, cost=None, algorithm="boa*", corner_cutting=rules.corner_cutting,
                        model=model)  # fmt: skip
    if isinstance(grid, QualityVolume):
        found = volume_front(grid, source, destination, rules=rules, budget=budget, max_length_m=max_length_m)
        return [build_volume_trajectory(grid, cells, expanded=found.labels, **common) for cells in found.paths]
    _check_has_outage(grid)
    if grid.outage_probability is not None:
        src, dst = grid.check_cell(source, "source"), grid.check_cell(destination, "destination")
        # In the map's own terms, before the map becomes a one-layer volume.
        check_ends_free(grid, (("source", src), ("destination", dst)))
        check_joined(grid, src, dst)
        found = volume_front(
            QualityVolume.from_map(grid), (*src, 0), (*dst, 0), rules=rules, budget=budget, max_length_m=max_length_m
        )
        return [build_trajectory(grid, cells[:, :2], expanded=found.labels, **common) for cells in found.paths]
    found = pareto_paths(grid, source, destination, corner_cutting=rules.corner_cutting, budget=budget)
    points = [build_trajectory(grid, cells, expanded=found.labels, **common) for cells in found.paths]
    return [t for t in points if t.length_m <= max_length_m + BOUND_SLACK]


def _check_has_outage(grid: QualityMap | QualityVolume) -> None:
    """Refuse a cost map, which keeps no outage for a front or a bound to count."""
    if isinstance(grid, QualityMap) and grid.cost_per_m is not None:
        raise InvalidInputError(
            "a cost map sets each cell's cost itself and keeps no outage to trade against length; the Pareto front "
            "and the bounds need a binary or a soft map."
        )


def outage_of(t: Trajectory) -> float:
    """The outage distance a front and the outage bounds count, m: the expected one on a soft grid."""
    return t.outage_m if t.expected_outage_m is None else t.expected_outage_m


def bounded(
    grid: QualityMap | QualityVolume, source, destination, *, rules: FlightRules, bounds: Bounds,
    budget: SearchBudget | None, speed_mps: float,
) -> Trajectory:  # fmt: skip
    """The flight within every bound of `bounds`, ``model="constrained"`` (see :mod:`skyroute.tradeoffs`).

    Without a length bound, the shortest path that meets the outage bounds;
    with one (``max_length_m``, ``max_length_pct``), the path of least
    (expected) outage within it that meets the outage bounds, the shorter of
    two with equal outage.

    Raises
    ------
    InvalidInputError
        No bound; a run bound (``max_qod``, ``max_qod_s``) on a grid other
        than a binary map, a QOR bound on a soft grid, any bound on a cost
        map; a rule the bounded searches do not honour (naming it).
    InfeasibleConstraintError
        No path meets the bounds; the message names the best value reachable
        (for a length bound, the shortest length).
    """
    speed = check_speed(speed_mps)
    given = bounds.given()
    if not given:
        raise InvalidInputError("a bounded plan needs at least one bound.")
    rules.check_for(kind_of(grid), "bounded")
    _check_has_outage(grid)
    first = next(iter(given))
    soft = grid.outage_probability is not None
    if "max_qod" in given or "max_qod_s" in given:
        if isinstance(grid, QualityVolume) or grid.is_weighted:
            raise InvalidInputError(
                f"{first} applies to a binary QualityMap; on a volume, a soft or a cost map bound the length or the "
                "total outage instead."
            )
        return _run_bounded(grid, source, destination, rules=rules, given=given, budget=budget, speed=speed)
    if soft and "max_qor_pct" in given:
        raise InvalidInputError(
            "max_qor_pct counts the states in outage, which a soft map or volume leaves to chance; bound its expected "
            "outage with max_outage_m or max_outage_s."
        )

    # A binary map's label search finds the whole front in one run: its first point is the shortest path. The
    # volume's drops what a length bound rules out, after one A* on length finds the shortest.
    def front_within(length_m: float = math.inf) -> list[Trajectory]:
        return _front(
            grid, source, destination, rules=rules, budget=budget, speed=speed, model="constrained",
            max_length_m=length_m,
        )  # fmt: skip

    whole = front_within() if isinstance(grid, QualityMap) and not grid.is_weighted else None
    limit = _length_limit(
        given,
        lambda: whole[0].length_m if whole else _shortest_length_m(grid, source, destination, rules=rules),
    )
    if whole is not None:
        points = [t for t in whole if t.length_m <= limit.length_m + BOUND_SLACK]
    else:
        points = front_within(limit.length_m)
    outage_m = min(given.get("max_outage_m", math.inf), given.get("max_outage_s", math.inf) * speed)
    qor = given.get("max_qor_pct", math.inf)
    meets = [t for t in points if outage_of(t) <= outage_m + BOUND_SLACK and t.qor_pct <= qor + BOUND_SLACK]
    if meets:
        # By increasing length and decreasing outage: the shortest that meets the outage bounds, or, with a length
        # bound, the least outage within it (the front holds one path an outage).
        return meets[-1] if limit.given else meets[0]
    expected = "expected outage" if soft else "outage"
    least_out = min(outage_of(t) for t in points)
    if least_out > outage_m + BOUND_SLACK:
        words, in_s = _outage_words(given, outage_m, speed)
        if not limit.given:
            reach = f"{_amount(least_out / speed, 2)} s" if in_s else f"{_amount(least_out, 1)} m"
            raise InfeasibleConstraintError(
                f"no path keeps the {expected} within {words}; the least reachable is {reach}."
            )
        whole = whole if whole is not None else front_within()
        shortest = next((t.length_m for t in whole if outage_of(t) <= outage_m + BOUND_SLACK), None)
        also = (
            f"the shortest path that keeps it is {shortest:.1f} m long"
            if shortest is not None
            else f"no path of any length keeps it (the least is {_amount(min(outage_of(t) for t in whole), 1)} m)"
        )
        raise InfeasibleConstraintError(
            f"no path {limit.words} keeps the {expected} within {words}; the least there is {_amount(least_out, 1)} m, "
            f"and {also}."
        )
    best_qor = min(t.qor_pct for t in points if outage_of(t) <= outage_m + BOUND_SLACK)
    raise InfeasibleConstraintError(
        f"no path on the length-outage Pareto front {limit.words + ' ' if limit.given else ''}keeps the QOR within "
        f"{given['max_qor_pct']:g} %; the least reachable there is {best_qor:.2f} %."
    )


def _amount(value: float, decimals: int) -> str:
    """`value` with `decimals` decimals, or two significant digits where those would show a positive value as 0."""
    return f"{value:.{decimals}f}" if value == 0 or value >= 10.0**-decimals else f"{value:.2g}"


def _outage_words(given: dict[str, float], outage_m: float, speed: float) -> tuple[str, bool]:
    """The outage bound that binds, in its own unit ("12 s at 10 m/s" or "100 m"), and whether it is in seconds."""
    if "max_outage_s" in given and given["max_outage_s"] * speed <= given.get("max_outage_m", math.inf):
        return f"{given['max_outage_s']:g} s at {speed:g} m/s", True
    return f"{outage_m:g} m", False


@dataclass(frozen=True)
class _LengthLimit:
    """The length bound of a plan, m (inf: none), and how a sentence says it."""

    length_m: float
    words: str

    @property
    def given(self) -> bool:
        return math.isfinite(self.length_m)


def _length_limit(given: dict[str, float], shortest_of) -> _LengthLimit:
    """The tighter of ``max_length_m`` and ``max_length_pct`` over the shortest path's length (`shortest_of()`, m).

    A bound below the shortest length is refused with that length.
    """
    if "max_length_m" not in given and "max_length_pct" not in given:
        return _LengthLimit(math.inf, "")
    shortest = shortest_of()
    by_pct = shortest * (1.0 + given["max_length_pct"] / 100.0) if "max_length_pct" in given else math.inf
    if given.get("max_length_m", math.inf) <= by_pct:
        limit = given["max_length_m"]
        if limit < shortest - BOUND_SLACK:
            raise InfeasibleConstraintError(
                f"no path is within max_length_m = {limit:g} m; the shortest is {shortest:.1f} m long."
            )
        return _LengthLimit(limit, f"within {limit:g} m")
    return _LengthLimit(by_pct, f"within {given['max_length_pct']:g} % of the shortest ({by_pct:.1f} m)")


def _shortest_length_m(grid: QualityMap | QualityVolume, source, destination, *, rules: FlightRules) -> float:
    """The length of a shortest path between two cells of a soft map or a volume under `rules`, m.

    A* on length alone (alpha = 1) over the volume's moves, those of its front.
    """
    route = _Route.of(grid, source, [destination], alpha=1.0, model="additive", rules=rules)
    route.search("astar", route.destinations[0])
    return route.run.result(route.destinations[0]).cost


def _run_bounded(
    qm: QualityMap, source, destination, *, rules: FlightRules, given: dict[str, float], budget, speed: float
) -> Trajectory:
    """The shortest path whose longest outage run meets the one run bound of `given` (``max_qod`` or ``max_qod_s``)."""
    key = "max_qod" if "max_qod" in given else "max_qod_s"
    if key == "max_qod":
        unit, bound = "states", float(math.floor(given[key] + BOUND_SLACK))
    else:
        unit, bound = "m", given[key] * speed
    cc = rules.corner_cutting
    # The least reachable run first: one cheap search decides feasibility, and an infeasible bound
    # then needs no search for the shortest path.
    least = least_run_bound(qm, source, destination, unit=unit, corner_cutting=cc)
    found = None
    if least <= bound + BOUND_SLACK:
        found = run_bounded_path(qm, source, destination, bound=bound, unit=unit, corner_cutting=cc, budget=budget)
    if found is None or not found.paths:
        if key == "max_qod":
            raise InfeasibleConstraintError(
                f"no path keeps every outage run within {given[key]:g} states; the least reachable is {least:g} states."
            )
        raise InfeasibleConstraintError(
            f"no path keeps every outage run within {given[key]:g} s at {speed:g} m/s; the least reachable "
            f"is {least / speed:.2f} s."
        )
    return _label_trajectory(qm, found.paths[0], speed, rules, found.labels, "constrained")


def _label_trajectory(qm: QualityMap, cells: np.ndarray, speed: float, rules: FlightRules, labels: int, model: str):
    """The trajectory of a path found by a label search (BOA*): alpha 1, its cost its length plus nothing."""
    return build_trajectory(
        qm, cells, speed_mps=speed, alpha=1.0, cost=None, expanded=labels, algorithm="boa*", model=model,
        corner_cutting=rules.corner_cutting,
    )  # fmt: skip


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
        cls, grid, source, destinations, *, alpha, model: str, rules: FlightRules, search: str = "plan",
        lenient: bool = False,
    ) -> _Route:  # fmt: skip
        """Check the inputs for `search` (``"plan"`` or ``"field"``) and set up the search.

        `lenient`: a destination in outage with alpha = inf fails on its own
        later (:meth:`trajectory`), not here.
        """
        alpha = parse_alpha(alpha)
        _check_choice(model, MODELS, "model")
        rules.check_for(kind_of(grid), search)
        cc = rules.corner_cutting
        if isinstance(grid, QualityVolume):
            if model != "additive":
                raise InvalidInputError("a volume is planned with the additive model; the paper's model is 2-D only.")
            weight = grid.cell_cost_per_m(alpha)
            if weight is not None and math.isinf(alpha):
                raise InvalidInputError(_SOFT_INF)
            dsts = [grid.check_cell(d, "destination") for d in destinations]
            src = grid.check_cell(source, "source")
            checked = dsts if not lenient else _reachable_ends(grid, alpha, dsts)
            run = VolumeRun.start(grid, src, checked, alpha=alpha, rules=rules, weight=weight)
            return cls(grid, run, dsts, checked, alpha, model, cc, False)
        handover = rules.handover_cost
        src2 = grid.check_cell(source, "source")
        dsts2 = [grid.check_cell(d, "destination") for d in destinations]
        if grid.is_weighted or handover > 0:
            what = "a map planned with a handover cost" if handover > 0 else "a soft or a cost map"
            if model != "additive":
                raise InvalidInputError(f"{what} is planned with the additive model.")
            if grid.cost_per_m is not None and alpha != 1.0:
                raise InvalidInputError(
                    "a cost map sets each cell's cost itself; alpha does not apply (leave it at 1)."
                )
            if math.isinf(alpha) and grid.is_weighted:
                raise InvalidInputError(_SOFT_INF)
            if handover > 0 and grid.serving_cell is None:
                raise InvalidInputError(
                    "handover_cost needs the serving cells, and this map has none; use a radio map (skyroute map) "
                    "or a GeoTIFF with a serving-cell band."
                )
            # In the map's own terms, before the map becomes a one-layer volume.
            check_ends_free(grid, (("source", src2), *(("destination", d) for d in dsts2)))
            weight = grid.cell_cost_per_m(alpha)
            ends = [(*d, 0) for d in (dsts2 if not lenient else _reachable_ends(grid, alpha, dsts2))]
            # The map's rules are the volume's (check_for kept the volume-only ones at their defaults).
            run = VolumeRun.start(
                QualityVolume.from_map(grid), (*src2, 0), ends, alpha=alpha, rules=rules,
                weight=None if weight is None else weight[:, :, None],
            )  # fmt: skip
            return cls(grid, run, [(*d, 0) for d in dsts2], ends, alpha, model, cc, True)
        ends2 = dsts2 if not lenient else _reachable_ends(grid, alpha, dsts2)
        # A blocked endpoint is refused (by the layout) before one in outage is.
        run2 = GridRun.start(grid, src2, alpha, model, cc, rules.neighbours, destinations=dsts2)
        _check_endpoints(grid, alpha, (("source", src2), *(("destination", d) for d in ends2)))
        return cls(grid, run2, dsts2, ends2, alpha, model, cc, False)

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

    # -- what a distance field reads off the search ---------------------------------------------
    def moves(self) -> np.ndarray:
        """The moves, ``(di, dj)`` or ``(di, dj, dk)``, that the search's parent indices index."""
        if isinstance(self.run, GridRun):
            return MOVES[: self.run.neighbours].copy()
        moves = self.run.pb.moves[:, [1, 2, 0]]  # the kernel's (dk, di, dj) as (di, dj, dk)
        return moves[:, :2].copy() if self.flat else moves.copy()

    def interior(self, padded: np.ndarray) -> np.ndarray:
        """A per-node array of the padded search as the map's N x M (or the volume's N x M x K)."""
        if isinstance(self.run, GridRun):
            return self.run.grid.interior(padded).copy()
        k2, n2, m2 = self.run.pb.cls.shape
        inner = np.moveaxis(padded.reshape(k2, n2, m2)[1:-1, 1:-1, 1:-1], 0, 2)
        return inner[:, :, 0].copy() if self.flat else inner.copy()

    def path_cells(self, cell) -> np.ndarray:
        """The cells of the least-cost path to `cell` (checked, in the caller's terms), source first."""
        checked = self.grid.check_cell(cell, "cell")
        if self.flat:
            return self.run.result((*checked, 0)).cells[:, :2]
        return self.run.result(checked).cells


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
