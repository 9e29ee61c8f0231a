"""The library column of the option matrix: every rule and every bound, on a map and a volume, in every search.

Each combination either changes a named output field against the default
(the option reached the search and did something) or raises
InvalidInputError with one sentence that names the option. Which of the two
is read from `RULES` (a rule) and from the searches' own terms (a bound
bounds one plan; a run bound on a binary map only); the rows are derived from `RULES` and
`BOUNDS`, so a new rule or bound without a case here fails
`test_every_rule_and_bound_has_a_case`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pytest

from skyroute import QualityMap, QualityVolume, distance_field, pareto, plan, plan_many
from skyroute.errors import InvalidInputError
from skyroute.fields import DistanceField
from skyroute.rules import BOUNDS, RULES, Bounds, FlightRules

KINDS = ("map", "volume")
# The searches of the matrix: a plan at an alpha, a plan under each bound, the front, a distance field, many plans.
SEARCHES = ("plan", *(b.name for b in BOUNDS), "pareto", "field", "many")
# The search of rules.RULES that each column runs.
RULE_SEARCH = {"plan": "plan", "pareto": "pareto", "field": "field", "many": "plan"} | {
    b.name: "bounded" for b in BOUNDS
}
# A loose value of each bound, met by every path of the cases below: a bounded plan that runs.
LOOSE = {"max_qod": 100, "max_qod_s": 1e4, "max_outage_s": 1e4, "max_outage_m": 1e5, "max_qor_pct": 100,
         "max_length_m": 1e5, "max_length_pct": 1e4}  # fmt: skip
BOUND = {b.name: b for b in BOUNDS}


def _pinch() -> np.ndarray:
    """Two outage cells touching at a corner between (1, 1) and (2, 2): with alpha = inf, a diagonal to cut."""
    mask = np.zeros((4, 4), bool)
    mask[1, 2] = mask[2, 1] = True
    return mask


def _pinch_volume() -> QualityVolume:
    return QualityVolume.from_outage(np.repeat(_pinch()[:, :, None], 2, axis=2), 10.0, [10.0, 20.0])


def _walled(floor_in_outage: int) -> QualityVolume:
    """A wall of outage across layer 1 of three; layer `floor_in_outage` all in outage, the third layer clear."""
    outage = np.zeros((5, 5, 3), bool)
    outage[2, :, 1] = True
    outage[:, :, floor_in_outage] = True
    return QualityVolume.from_outage(outage, 10.0, [10.0, 20.0, 30.0])


def _wall_below() -> QualityVolume:
    """A wall of outage across the lower of two layers: a plan at alpha 5 climbs over it."""
    outage = np.zeros((5, 5, 2), bool)
    outage[2, :, 0] = True
    return QualityVolume.from_outage(outage, 10.0, [10.0, 20.0])


def _serving() -> np.ndarray:
    """Cell 1 serves a patch across the straight line from (0, 0) to (0, 4): two handovers on it."""
    serving = np.zeros((5, 5), np.int32)
    serving[0:2, 2] = 1
    return serving


def _open_map() -> QualityMap:
    return QualityMap.from_outage(np.zeros((5, 5), bool))


def _open_volume() -> QualityVolume:
    return QualityVolume.from_outage(np.zeros((5, 5, 3), bool), 10.0, [10.0, 20.0, 30.0])


@dataclass(frozen=True)
class Case:
    """A grid, two cells and a value of one rule at which the rule changes `plan_field` (and the others)."""

    grid: Callable[[], QualityMap | QualityVolume]
    source: tuple[int, ...]
    destination: tuple[int, ...]
    value: object
    plan_field: str  # of the Trajectory of a plan and of many plans
    alpha: object = 1.0
    front_field: str = "length_m"  # of the front point `front_point`, and of a bounded plan
    front_point: int = 0


# For each rule, a case on each kind that the rule applies to (rules.RULES says which).
CASES: dict[str, dict[str, Case]] = {
    # A bounded plan and the front have no impassable cell next to which a corner could be cut (no cell is
    # blocked for them yet), so there the rule's effect is the trajectory's own record of it.
    "corner_cutting": {
        "map": Case(lambda: QualityMap.from_outage(_pinch()), (1, 1), (2, 2), False, "length_m", alpha="inf",
                    front_field="corner_cutting"),
        "volume": Case(_pinch_volume, (1, 1, 0), (2, 2, 0), False, "length_m", alpha="inf",
                       front_field="corner_cutting"),
    },
    "neighbours": {
        "map": Case(_open_map, (0, 0), (4, 4), 4, "n_states"),
        "volume": Case(_open_volume, (0, 0, 0), (4, 4, 0), 4, "n_states"),
    },
    "vertical": {"volume": Case(_open_volume, (0, 0, 0), (4, 4, 2), "column", "length_m")},
    "min_altitude_m": {
        "volume": Case(lambda: _walled(2), (0, 2, 1), (4, 2, 1), 20.0, "outage_m", alpha=5.0, front_field="outage_m",
                       front_point=-1),
    },
    "max_altitude_m": {
        "volume": Case(lambda: _walled(0), (0, 2, 1), (4, 2, 1), 20.0, "outage_m", alpha=5.0, front_field="outage_m",
                       front_point=-1),
    },
    "climb_cost": {"volume": Case(_wall_below, (0, 2, 0), (4, 2, 0), 50.0, "climb_m", alpha=5.0)},
    "descent_cost": {"volume": Case(_wall_below, (0, 2, 0), (4, 2, 0), 50.0, "descent_m", alpha=5.0)},
    "handover_cost": {
        "map": Case(lambda: _open_map().with_serving_cells(_serving()), (0, 0), (0, 4), 100.0, "handovers"),
        "volume": Case(lambda: QualityVolume.from_outage(np.zeros((5, 5, 1), bool), 10.0, [10.0],
                                                         serving_cell=_serving()[:, :, None]),
                       (0, 0, 0), (0, 4, 0), 100.0, "handovers"),
    },
}  # fmt: skip


def _run(search: str, case: Case, rules: FlightRules):
    """Run `search` on the case under `rules`; the result is a Trajectory, a front or a distance field."""
    grid = case.grid()
    if search == "plan":
        return plan(grid, case.source, case.destination, alpha=case.alpha, rules=rules)
    if search == "pareto":
        return pareto(grid, case.source, case.destination, rules=rules)
    if search == "field":
        return distance_field(grid, case.source, alpha=case.alpha, rules=rules)
    if search == "many":
        (t,) = plan_many(grid, [(case.source, case.destination)], alpha=case.alpha, rules=rules)
        return t
    return plan(grid, case.source, case.destination, rules=rules, bounds=Bounds(**{search: LOOSE[search]}))


def _read(result, case: Case, search: str):
    if isinstance(result, DistanceField):
        return float(result.cost[case.destination])
    if isinstance(result, list):
        return getattr(result[case.front_point], case.front_field)
    # A bounded plan is a label search's path, read as the front's points are.
    return getattr(result, case.front_field if search in LOOSE else case.plan_field)


def _refused(make, name: str) -> None:
    with pytest.raises(InvalidInputError) as err:
        make()
    text = str(err.value)
    assert name in text and "\n" not in text and text.endswith("."), text


def _honoured(rule, kind: str, search: str) -> bool:
    return kind in rule.kinds and RULE_SEARCH[search] in rule.searches


def test_every_rule_and_bound_has_a_case():
    for rule in RULES:
        assert set(CASES[rule.name]) == set(rule.kinds), rule.name
    assert set(LOOSE) == {b.name for b in BOUNDS}
    assert set(RULE_SEARCH) == set(SEARCHES)


@pytest.mark.parametrize("search", SEARCHES)
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("rule", RULES, ids=lambda r: r.name)
def test_a_rule_changes_its_field_or_is_refused_by_name(rule, kind, search):
    case = CASES[rule.name].get(kind)
    if case is None:  # the rule does not apply to this kind: a grid of the kind refuses it by name
        other = next(iter(CASES[rule.name].values()))
        grid = (_open_map if kind == "map" else _open_volume)()
        cells = ((0, 0), (1, 1)) if kind == "map" else ((0, 0, 0), (1, 1, 0))
        case = Case(lambda: grid, *cells, other.value, "length_m")
        _refused(lambda: _run(search, case, FlightRules(**{rule.name: case.value})), rule.name)
        return
    rules = FlightRules(**{rule.name: case.value})
    if not _honoured(rule, kind, search):
        _refused(lambda: _run(search, case, rules), rule.name)
        return
    if kind == "volume" and search in LOOSE and BOUND[search].run:
        # The rule is one a bounded plan honours, but a run bound applies to a binary map only: the bound is refused.
        _refused(lambda: _run(search, case, rules), search)
        return
    if search in LOOSE and case.front_point != (-1 if BOUND[search].length else 0):
        # A loose bound picks an end of the front, the shortest (an outage bound) or the least outage (a length
        # bound); where the rule shows at the other end, the plan is that end of the front under the same rules.
        front = pareto(case.grid(), case.source, case.destination, rules=rules)
        end = front[-1 if BOUND[search].length else 0]
        got = _run(search, case, rules)
        assert (got.length_m, got.outage_m) == pytest.approx((end.length_m, end.outage_m), abs=1e-9)
        return
    assert _read(_run(search, case, rules), case, search) != _read(_run(search, case, FlightRules()), case, search)


# A map on which the shortest path from (0, 0) to (4, 0) crosses one outage cell (10 m, one state in 5).
def _wall_map() -> QualityMap:
    mask = np.zeros((5, 5), bool)
    mask[2, 0:4] = True
    return QualityMap.from_outage(mask, resolution_m=10.0)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("bound", BOUNDS, ids=lambda b: b.name)
def test_a_bound_changes_its_field_or_is_refused_by_name(bound, kind):
    # The bound's own metric: the longest run for a run bound, else the total it bounds.
    metric = bound.name if bound.run else bound.name.removeprefix("max_")
    if bound.length:
        # A length bound trades the shortest path's outage for length: within 100 m (150 % over 40 m) none is left.
        grid_l = _wall_map() if kind == "map" else QualityVolume.from_map(_wall_map())
        ends = ((0, 0), (4, 0)) if kind == "map" else ((0, 0, 0), (4, 0, 0))
        free = plan(grid_l, *ends)
        bounded = plan(grid_l, *ends, bounds=Bounds(**{bound.name: 100 if bound.unit == "m" else 150}))
        assert free.outage_m > 0 and bounded.outage_m == 0 and bounded.length_m <= 100
        assert bounded.model == "constrained" and bounded.length_m > free.length_m
        src, dst = ends
        grid: QualityMap | QualityVolume = grid_l
    elif kind == "map":
        qm = _wall_map()
        free = plan(qm, (0, 0), (4, 0))
        bounded = plan(qm, (0, 0), (4, 0), bounds=Bounds(**{bound.name: 0}))
        assert getattr(free, metric) > 0 and getattr(bounded, metric) == 0
        assert bounded.model == "constrained" and bounded.length_m > free.length_m
        src, dst = (0, 0), (4, 0)
        grid = qm
    else:
        grid = QualityVolume.from_map(_wall_map())
        src, dst = (0, 0, 0), (4, 0, 0)
        if bound.run:
            _refused(lambda: plan(grid, src, dst, bounds=Bounds(**{bound.name: 0})), bound.name)
        else:
            # A total-outage or QOR bound on a binary volume: the one-layer volume's answer is the map's.
            deep = plan(grid, src, dst, bounds=Bounds(**{bound.name: 0}))
            flat = plan(_wall_map(), (0, 0), (4, 0), bounds=Bounds(**{bound.name: 0}))
            assert getattr(deep, metric) == 0 and deep.length_m == pytest.approx(flat.length_m)
    # The searches that run no bounded plan refuse it by name.
    _refused(lambda: pareto(grid, src, dst, **{bound.name: 0}), bound.name)
    _refused(lambda: distance_field(grid, src, **{bound.name: 0}), bound.name)
    _refused(lambda: plan_many(grid, [(src, dst)], **{bound.name: 0}), bound.name)


def test_the_flat_keywords_are_the_objects_fields():
    qm = _open_map()
    flat = plan(qm, (0, 0), (4, 4), corner_cutting=False, max_qor_pct=50)
    folded = plan(qm, (0, 0), (4, 4), rules=FlightRules(corner_cutting=False), bounds=Bounds(max_qor_pct=50))
    _refused(lambda: plan(qm, (0, 0), (4, 4), rules=FlightRules(), neighbours=4), "neighbours")
    _refused(lambda: plan(qm, (0, 0), (4, 4), bounds=Bounds(max_qod=1), max_qor_pct=50), "max_qor_pct")
    with pytest.raises(TypeError, match="neighbors"):
        plan(qm, (0, 0), (4, 4), neighbors=4)  # type: ignore[call-arg]
    assert flat.cells.tolist() == folded.cells.tolist() and flat.corner_cutting is folded.corner_cutting is False
