"""Renamed scenario keys, attributes and keywords: the old names still work, each with one FutureWarning."""

import tomllib
import warnings

import numpy as np
import pytest

from skyroute import ScenarioError
from skyroute.radio import Scenario, compute, prepare
from skyroute.radio._renamed import SCENARIO_KEYS
from skyroute.radio.buildings import p1410_city
from skyroute.radio.scenario import packaged_scenario_path, packaged_scenarios

# (section, old key, new key, a value other than the default)
RENAMED = [
    ("propagation", "scenario", "pathloss_model", '"UMi-AV"'),
    ("buildings", "alpha", "built_fraction", "0.25"),
    ("ue", "height_m", "altitude_m", "[60.0, 90.0]"),
]


def test_the_table_lists_every_renamed_key():
    assert {(s, old, new) for s, old, new, _ in RENAMED} == {
        (s, old, new) for s, keys in SCENARIO_KEYS.items() for old, new in keys.items()
    }


@pytest.mark.parametrize("section, old, new, value", RENAMED)
def test_an_old_key_in_a_scenario_file_reads_as_the_new_one_with_one_warning(tmp_path, section, old, new, value):
    (tmp_path / "old.toml").write_text(f"[{section}]\n{old} = {value}\n")
    (tmp_path / "new.toml").write_text(f"[{section}]\n{new} = {value}\n")
    with pytest.warns(FutureWarning, match=rf"old\.toml: {section}\.{old} is renamed {section}\.{new}") as caught:
        s = Scenario.from_toml(tmp_path / "old.toml")
    assert len(caught) == 1
    assert s == Scenario.from_toml(tmp_path / "new.toml") != Scenario.paper()
    assert new in s.to_dict()[section] and old not in s.to_dict()[section]


@pytest.mark.parametrize("section, old, new, value", RENAMED)
def test_an_old_keyword_of_replace_works_with_a_warning(section, old, new, value):
    v = tomllib.loads(f"v = {value}")["v"]
    v = tuple(v) if isinstance(v, list) else v
    with pytest.warns(FutureWarning, match=rf"{section}\.{old} is renamed"):
        s = Scenario.paper().replace(**{section: {old: v}})
    assert s == Scenario.paper().replace(**{section: {new: v}})


@pytest.mark.parametrize("section, old, new, value", RENAMED)
def test_both_names_at_once_are_refused_naming_both(tmp_path, section, old, new, value):
    (tmp_path / "both.toml").write_text(f"[{section}]\n{old} = {value}\n{new} = {value}\n")
    with pytest.raises(ScenarioError, match=rf"{section}\.{old} is the old name of {section}\.{new}; give only {new}"):
        Scenario.from_toml(tmp_path / "both.toml")


def test_the_packaged_scenarios_use_only_the_new_names():
    for name in packaged_scenarios():
        data = tomllib.loads(packaged_scenario_path(name).read_text(encoding="utf-8"))
        assert not [(s, old) for s, old, _, _ in RENAMED if old in data.get(s, {})], name
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            Scenario.packaged(name)


def test_the_old_attribute_names_read_the_new_values_with_a_warning():
    s = Scenario.paper().replace(ue={"altitude_m": (60.0, 90.0)}, buildings={"built_fraction": 0.2})
    with pytest.warns(FutureWarning, match="Propagation.scenario is renamed Propagation.pathloss_model"):
        assert s.propagation.scenario == "UMa-AV"
    with pytest.warns(FutureWarning, match="BuildingsSection.alpha is renamed BuildingsSection.built_fraction"):
        assert s.buildings.alpha == 0.2
    with pytest.warns(FutureWarning, match="UE.height_m is renamed UE.altitude_m"):
        assert s.ue.height_m == (60.0, 90.0)
    with pytest.warns(FutureWarning, match="UE.heights_m is renamed UE.altitudes_m"):
        assert s.ue.heights_m == (60.0, 90.0) == s.ue.altitudes_m
    params = prepare(s, altitude_m=60.0).params
    with pytest.warns(FutureWarning, match="MapParams.scenario is renamed MapParams.pathloss_code"):
        assert params.scenario == params.pathloss_code == 0
    with pytest.warns(FutureWarning, match="MapParams.ue_height_m is renamed MapParams.altitude_m"):
        assert params.ue_height_m == params.altitude_m == 60.0


def test_the_old_altitude_keyword_gives_the_same_map_with_a_warning():
    s = Scenario.paper().replace(area={"cells": (5, 4)}, ue={"altitude_m": (100.0, 200.0)})
    new = compute(s, altitude_m=100.0)
    with pytest.warns(FutureWarning, match=r"compute\(height_m=...\) is renamed altitude_m=..."):
        old = compute(s, height_m=100.0)
    assert np.array_equal(old.sinr_db, new.sinr_db) and new.altitude_m == 100.0
    with pytest.warns(FutureWarning, match="RadioMap.height_m is renamed RadioMap.altitude_m"):
        assert old.height_m == 100.0
    with pytest.warns(FutureWarning, match=r"prepare\(height_m=...\)"):
        inputs = prepare(s, height_m=200.0)
    with pytest.warns(FutureWarning, match="MapInputs.height_m is renamed MapInputs.altitude_m"):
        assert inputs.height_m == inputs.altitude_m == 200.0
    with pytest.raises(ScenarioError, match="give only altitude_m"):
        compute(s, altitude_m=100.0, height_m=100.0)


def test_the_old_built_fraction_keyword_gives_the_same_city_with_a_warning():
    with pytest.warns(FutureWarning, match=r"p1410_city\(alpha=...\) is renamed built_fraction=..."):
        old = p1410_city(alpha=0.2, seed=3)
    new = p1410_city(built_fraction=0.2, seed=3)
    assert np.array_equal(old.boxes, new.boxes) and not np.array_equal(new.boxes, p1410_city(seed=3).boxes)
