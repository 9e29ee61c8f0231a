"""FlightRules and Bounds: each field declared once, checked once."""

from dataclasses import fields

import pytest

from skyroute.errors import InvalidInputError
from skyroute.rules import BOUNDS, RULES, Bounds, FlightRules


def test_every_rule_and_bound_is_declared_once():
    assert [f.name for f in fields(FlightRules)] == [r.name for r in RULES]
    assert [f.name for f in fields(Bounds)] == [b.name for b in BOUNDS]


@pytest.mark.parametrize(
    "kwargs, words",
    [
        (dict(neighbours=6), "neighbours must be 8 or 4"),
        (dict(neighbours=True), "neighbours must be 8 or 4"),
        (dict(vertical="up"), "vertical must be one of"),
        (dict(min_altitude_m=100, max_altitude_m=50), "above max_altitude_m"),
        (dict(climb_cost=-1), "climb_cost must be a finite number >= 0"),
        (dict(handover_cost="x"), "handover_cost must be a number"),
        (dict(max_altitude_m=float("nan")), "max_altitude_m must be a finite number"),
    ],
)
def test_bad_rules_are_refused_by_name(kwargs, words):
    with pytest.raises(InvalidInputError, match=words):
        FlightRules(**kwargs)


def test_a_rule_a_search_cannot_honour_is_refused_by_name():
    assert FlightRules().check_for("map", "bounded") == FlightRules()
    with pytest.raises(InvalidInputError, match="climb_cost applies to a volume, not to a map"):
        FlightRules(climb_cost=1).check_for("map", "plan")
    with pytest.raises(InvalidInputError, match="neighbours is not honoured by a bounded plan"):
        FlightRules(neighbours=4).check_for("map", "bounded")


def test_bounds_are_checked_once():
    assert not Bounds() and Bounds(max_qod=0)
    with pytest.raises(InvalidInputError, match="max_outage_m must be a number >= 0"):
        Bounds(max_outage_m=-1)
    with pytest.raises(InvalidInputError, match="cannot be combined"):
        Bounds(max_qod=1, max_outage_m=10)


def test_short_reprs():
    assert repr(FlightRules()) == "FlightRules()"
    assert repr(FlightRules(neighbours=4, climb_cost=2)) == "FlightRules(neighbours=4, climb_cost=2.0)"
    assert repr(Bounds(max_qor_pct=5)) == "Bounds(max_qor_pct=5.0)"
