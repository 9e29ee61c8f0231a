"""The short reprs: one line of what a map, a volume, a trajectory or a radio map is, never its arrays."""

import numpy as np

import skyroute
from skyroute import QualityMap, QualityVolume
from skyroute.radio import Scenario, compute, prepare
from skyroute.radio.buildings import p1410_city


def _short(text: str) -> str:
    assert "\n" not in text and len(text) < 200 and "array" not in text and "[" not in text, text
    return text


def _map() -> QualityMap:
    sinr = np.linspace(-10.0, 10.0, 40 * 30).reshape(40, 30)  # 30 % of the cells below -4 dB
    return QualityMap.from_sinr(sinr, resolution_m=5.0, threshold_db=-4.0)


def test_a_quality_map_prints_its_shape_resolution_threshold_and_outage_share():
    qm = _map()
    assert _short(repr(qm)) == "QualityMap(40 x 30 cells of 5 m, threshold -4 dB, outage 30.0 %)"
    given = QualityMap.from_outage(qm.outage, 2.5)
    assert _short(repr(given)) == "QualityMap(40 x 30 cells of 2.5 m, outage given, outage 30.0 %)"
    soft = QualityMap.from_sinr(qm.sinr_db, 5.0, -4.0, sigma_db=2.0)
    assert _short(repr(soft)).endswith(", outage probability)")


def test_a_quality_volume_prints_its_layers():
    qv = QualityVolume.from_sinr(np.stack([_map().sinr_db, _map().sinr_db + 20.0], axis=2), 5.0, [60.0, 90.0], -4.0)
    assert _short(repr(qv)) == (
        "QualityVolume(40 x 30 cells of 5 m at 2 altitudes (60, 90 m), threshold -4 dB, outage 15.0 %)"
    )


def test_a_trajectory_prints_length_states_qor_model_and_algorithm():
    t = skyroute.plan(_map(), (0, 0), (39, 29), alpha=2.0)
    text = _short(repr(t))
    assert text == (
        f"Trajectory({t.length_m:.1f} m, {t.n_states} states, QOR {t.qor_pct:.2f} %, model 'additive', "
        f"algorithm {t.algorithm!r}, alpha 2, (0, 0) -> (39, 29))"
    )
    assert t.n_states > 30 and t.algorithm is not None


def test_a_radio_map_its_inputs_and_a_city_print_one_line():
    s = Scenario.paper().replace(area={"cells": (30, 20)})
    rm = compute(s)
    low, high = rm.sinr_db.min(), rm.sinr_db.max()
    share = 100 * np.mean(rm.sinr_db < -3.0)
    assert _short(repr(rm)) == (
        f"RadioMap(30 x 20 points of 10 m at 200 m, SINR {low:.1f} to {high:.1f} dB, outage {share:.1f} % below -3 dB)"
    )
    assert _short(repr(prepare(s))) == "MapInputs(30 x 20 points at 200 m, 57 cells, fast kernel)"
    assert _short(repr(p1410_city(seed=1))) == "Buildings(1200 boxes, 0 footprints)"
