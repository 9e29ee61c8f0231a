"""FlightRules and Bounds: each field declared once, checked once."""

import json
from dataclasses import fields

import numpy as np
import pytest
from conftest import run_cli

from skyroute import QualityMap, QualityVolume, plan
from skyroute.errors import InvalidInputError
from skyroute.rules import BOUNDS, PRESETS, RULES, Bounds, FlightRules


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


def test_the_floor_and_the_ceiling_are_named_so_in_the_registry_and_the_help():
    from skyroute.cli._mapoptions import RULES as GROUP

    helps = {r.name: r.help for r in RULES}
    assert helps["min_altitude_m"].startswith("the floor:") and helps["max_altitude_m"].startswith("the ceiling:")
    flags = {f.flag: f.help for f in GROUP.flags}
    assert flags["--min-altitude-m"].startswith("The floor:") and flags["--max-altitude-m"].startswith("The ceiling:")
    # One flag a preset, its help from the registry, with the regulation it comes from.
    assert {p.name for p in PRESETS} == {"open_category"}
    assert "120 m" in flags["--open-category"] and "Regulation (EU) 2019/947, UAS.OPEN.010" in flags["--open-category"]


def test_the_open_category_is_a_ceiling_of_120_m():
    assert FlightRules.open_category() == FlightRules(max_altitude_m=120.0)
    # A lower ceiling is within the category; the other rules go with it.
    assert FlightRules.open_category(max_altitude_m=90, min_altitude_m=30, neighbours=4) == FlightRules(
        min_altitude_m=30.0, max_altitude_m=90.0, neighbours=4
    )
    with pytest.raises(InvalidInputError, match=r"max_altitude_m \(150 m\) is above the ceiling of open_category"):
        FlightRules.open_category(max_altitude_m=150)
    with pytest.raises(InvalidInputError, match="min_altitude_m \\(130\\) is above max_altitude_m \\(120\\)"):
        FlightRules.open_category(min_altitude_m=130)


def _tall_volume() -> QualityVolume:
    """8 x 6 cells at 60, 100 and 130 m, an outage wall across the 100 m layer: from 100 m, climbing is shorter."""
    outage = np.zeros((8, 6, 3), bool)
    outage[3, :, 1] = True
    return QualityVolume.from_outage(outage, 10.0, [60.0, 100.0, 130.0])


def test_a_plan_in_the_open_category_stays_at_or_below_120_m():
    qv = _tall_volume()
    free = plan(qv, (0, 0, 1), (7, 5, 1), alpha="inf")
    kept = plan(qv, (0, 0, 1), (7, 5, 1), alpha="inf", rules=FlightRules.open_category())
    assert qv.altitudes_m[np.asarray(free.cells)[:, 2]].max() == 130.0
    assert qv.altitudes_m[np.asarray(kept.cells)[:, 2]].max() == 100.0 and kept.length_m > free.length_m


def test_open_category_on_the_command_line(capsys, tmp_path):
    _tall_volume().save(tmp_path / "v.npz")
    ends = ("--from", 5, 5, 100, "--to", 75, 55, 100, "--alpha", "inf")
    code, _, err = run_cli(capsys, "plan", tmp_path / "v.npz", *ends, "--open-category", "--json", tmp_path / "f.json")
    assert code == 0, err
    assert max(k for _, _, k in json.loads((tmp_path / "f.json").read_text())["cells"]) == 1
    code, _, err = run_cli(capsys, "plan", tmp_path / "v.npz", *ends, "--open-category", "--max-altitude-m", 150)
    assert code == 1 and err.count("\n") == 1, err
    assert "--max-altitude-m (150 m) is above the ceiling of --open-category (120 m above the ground" in err
    QualityMap.from_outage(np.zeros((8, 6), bool)).save(tmp_path / "m.npz")
    code, _, err = run_cli(capsys, "plan", tmp_path / "m.npz", "--from", 5, 5, "--to", 75, 55, "--open-category")
    assert code == 1 and "--open-category applies to a volume, not to a map." in err
