"""The radio map against the check values of docs/radio.md, symmetry and an independent NumPy oracle."""

import math
import re

import numpy as np
import pytest
from conftest import ROOT
from numpy_radio import sinr_map_numpy

from skyroute import InvalidMapError, ScenarioError
from skyroute.radio import Scenario, compute
from skyroute.radio import antenna as ant
from skyroute.radio import pathloss as pl
from skyroute.radio.layout import hex19_sites, wrap_shifts
from skyroute.radio.noise import noise_power_dbm

DB = 0.01  # tolerance of the check values, dB


@pytest.mark.parametrize("d3d, expected", [(100.0, 100.94), (175.0, 106.29), (500.0, 116.32), (1000.0, 122.94)])
def test_uma_av_los_path_loss_at_28_ghz(d3d, expected):
    assert pl.pathloss_db(pl.UMA_AV, True, d3d, d3d, 200.0, 25.0, 28.0) == pytest.approx(expected, abs=DB)


def test_uma_av_nlos_and_the_terrestrial_fallback():
    # TR 36.777 Table B-2 NLOS at 200 m, 500 m, 28 GHz, typed in by hand.
    expected = -17.5 + (46 - 7 * math.log10(200)) * math.log10(500) + 20 * math.log10(40 * math.pi * 28 / 3)
    assert pl.pathloss_db(pl.UMA_AV, False, 480.0, 500.0, 200.0, 25.0, 28.0) == pytest.approx(expected, abs=1e-9)
    # Below 22.5 m: TR 38.901 UMa PL1 before the breakpoint.
    d3 = math.hypot(50.0, 25.0 - 10.0)
    expected = 28 + 22 * math.log10(d3) + 20 * math.log10(28)
    assert pl.pathloss_db(pl.UMA_AV, True, 50.0, d3, 10.0, 25.0, 28.0) == pytest.approx(expected, abs=1e-9)


def test_terrestrial_two_slope_los_beyond_the_breakpoint():
    # TR 38.901 Table 7.4.1-1: d'BP = 4 (hBS - 1)(hUT - 1) fc / c; at 28 GHz, UMi, h = 1.5 m: 9 * 0.5 * 4 * 28e9 / c.
    h_bs, h_ut, fc = 10.0, 1.5, 28.0
    d_bp = 4 * 9.0 * 0.5 * fc * 1e9 / 299_792_458.0
    d = 2 * d_bp
    d3 = math.hypot(d, h_bs - h_ut)
    expected = 32.4 + 40 * math.log10(d3) + 20 * math.log10(fc) - 9.5 * math.log10(d_bp**2 + (h_bs - h_ut) ** 2)
    assert pl.pathloss_db(pl.UMI_AV, True, d, d3, h_ut, h_bs, fc) == pytest.approx(expected, abs=1e-9)
    near = 32.4 + 21 * math.log10(math.hypot(50, 8.5)) + 20 * math.log10(fc)
    assert pl.pathloss_db(pl.UMI_AV, True, 50.0, math.hypot(50, 8.5), h_ut, h_bs, fc) == pytest.approx(near, abs=1e-9)


def test_other_scenarios_follow_their_annex_formulas():
    h, d, fc = 150.0, 400.0, 2.0
    umi_los = max(
        32.45 + 20 * math.log10(fc) + 20 * math.log10(d),
        30.9 + (22.25 - 0.5 * math.log10(h)) * math.log10(d) + 20 * math.log10(fc),
    )
    assert pl.pathloss_db(pl.UMI_AV, True, d, d, h, 10.0, fc) == pytest.approx(umi_los, abs=1e-9)
    rma_los = max(23.9 - 1.8 * math.log10(h), 20) * math.log10(d) + 20 * math.log10(40 * math.pi * fc / 3)
    assert pl.pathloss_db(pl.RMA_AV, True, d, d, h, 35.0, fc) == pytest.approx(rma_los, abs=1e-9)
    assert pl.pathloss_db(pl.RMA_AV, False, d, d, h, 35.0, fc) >= rma_los


def test_los_probability_of_the_annex():
    assert pl.los_probability(pl.UMA_AV, 5000.0, 200.0) == 1.0  # 100 m < h <= 300 m
    h, d = 50.0, 300.0
    d1 = max(460 * math.log10(h) - 700, 18)
    p1 = 4300 * math.log10(h) - 3800
    assert pl.los_probability(pl.UMA_AV, d, h) == pytest.approx(d1 / d + math.exp(-d / p1) * (1 - d1 / d))
    assert pl.los_probability(pl.UMA_AV, 10.0, 1.5) == 1.0
    assert 0 < pl.los_probability(pl.RMA_AV, 2000.0, 20.0) < 1


def test_shadow_fading_std_at_200_m():
    assert pl.shadow_std_db(pl.UMA_AV, True, 200.0) == pytest.approx(1.24, abs=DB)
    assert pl.shadow_std_db(pl.UMA_AV, False, 200.0) == 6.0


def test_element_gain_straight_above_the_bs_is_minus_15_dbi():
    assert ant.element_gain_dbi(0.0, 0.0) == pytest.approx(-15.0, abs=DB)
    assert ant.element_gain_dbi(90.0, 0.0) == 8.0
    assert ant.element_gain_dbi(90.0, 180.0) == pytest.approx(8.0 - 30.0)


@pytest.mark.parametrize("m", [1, 2, 4, 8, 10, 16])
def test_peak_column_gain_is_8_plus_10_log10_m(m):
    steer = 90.0 + 12.0
    element = ant.PRESETS["38.901-element"].pattern(0.0)
    gain = ant.gain_dbi(ant.COLUMN, element, steer, 0.0, m, 0.5, 12.0)
    # The element is 12 degrees off its own peak there; the array adds 10 log10 M.
    assert gain - ant.element_gain_dbi(steer, 0.0) == pytest.approx(10 * math.log10(m), abs=DB)
    boresight = ant.gain_dbi(ant.COLUMN, element, 90.0, 0.0, m, 0.5, 0.0)
    assert boresight == pytest.approx(8 + 10 * math.log10(m), abs=DB)
    column = Scenario.paper().replace(antenna={"model": "38.901-column", "elements": m}).antenna
    assert column.peak_gain_dbi == pytest.approx(8 + 10 * math.log10(m))


def test_column_matches_the_weighted_sum_of_the_spec():
    m, dv, tilt = 10, 0.5, 12.0
    k = np.arange(m)
    w = np.exp(-2j * np.pi * k * dv * np.cos(np.radians(90 + tilt))) / np.sqrt(m)
    for theta in np.linspace(1, 179, 37):
        af = np.abs(np.sum(w * np.exp(2j * np.pi * k * dv * np.cos(np.radians(theta))))) ** 2
        assert ant.column_gain_db(theta, m, dv, tilt) == pytest.approx(10 * np.log10(af), abs=1e-9)


def test_mechanical_tilt_moves_the_boresight_down():
    th, ph = ant.to_antenna_frame(100.0, 0.0, 10.0)
    assert th == pytest.approx(90.0) and ph == pytest.approx(0.0)
    th, ph = ant.to_antenna_frame(0.0, 0.0, 10.0)
    assert th == pytest.approx(10.0) and abs(ph) == pytest.approx(180.0)


def test_36814_pattern_peaks_at_its_tilt():
    assert ant.macro_3d_gain_dbi(90.0 + 8.0, 0.0, 8.0) == 14.0
    assert ant.macro_3d_gain_dbi(0.0, 0.0, 8.0) == pytest.approx(14.0 - 20.0)


def test_noise_power_at_20_mhz():
    assert noise_power_dbm(20.0, 9.0) == pytest.approx(-91.99, abs=DB)


def test_layout_and_wrap_shifts():
    sites = hex19_sites(500.0)
    d = np.hypot(*(sites[:, None, :] - sites[None, :, :]).transpose(2, 0, 1))
    assert np.isclose(np.sort(d[0])[1:7], 500.0).all()
    shifts = wrap_shifts(500.0, True)[1:]
    assert np.allclose(np.hypot(shifts[:, 0], shifts[:, 1]), math.sqrt(19) * 500.0)
    # 19 sites and their 6 copies tile the plane: no two of the 133 positions coincide.
    allpos = (sites[None, :, :] + wrap_shifts(500.0, True)[:, None, :]).reshape(-1, 2)
    dd = np.hypot(*(allpos[:, None] - allpos[None, :]).transpose(2, 0, 1)) + np.eye(len(allpos)) * 1e9
    assert dd.min() == pytest.approx(500.0)


# The paper scenario with wrap-around, whose map repeats on the site lattice.
WRAPPED = Scenario.paper().replace(network={"wrap_around": True})


def _sinr_at(points, scenario):
    """SINR at arbitrary points: a 1 x 1 map centred on each point (the float64 kernel)."""
    res = scenario.area.resolution_m
    out = []
    for x, y in points:
        s = scenario.replace(area={"cells": (1, 1), "origin_m": (x - res / 2, y - res / 2)})
        out.append(compute(s, exact=True).sinr_db[0, 0])
    return np.array(out)


@pytest.fixture(scope="module")
def random_points():
    rng = np.random.default_rng(7)
    return rng.uniform(-1200, 1200, size=(25, 2))


@pytest.mark.parametrize("site", [0, 3, 11])
def test_sinr_is_invariant_under_120_degree_rotation_about_a_site(random_points, site):
    s = WRAPPED
    centre = hex19_sites(500.0)[site]
    c, r = math.cos(2 * math.pi / 3), math.sin(2 * math.pi / 3)
    rotated = centre + (random_points - centre) @ np.array([[c, r], [-r, c]])
    assert np.max(np.abs(_sinr_at(random_points, s) - _sinr_at(rotated, s))) < 1e-9


@pytest.mark.parametrize("neighbour", [1, 2, 5])
def test_sinr_is_invariant_under_a_shift_to_a_neighbouring_site(random_points, neighbour):
    s = WRAPPED
    shift = hex19_sites(500.0)[neighbour]
    assert np.max(np.abs(_sinr_at(random_points, s) - _sinr_at(random_points + shift, s))) < 1e-9


def test_without_wrap_around_the_edge_differs():
    s = Scenario.paper().replace(network={"wrap_around": False})
    pts = np.array([[900.0, 100.0]])
    shift = hex19_sites(500.0)[1]
    assert abs(_sinr_at(pts, s)[0] - _sinr_at(pts - shift, s)[0]) > 0.1


@pytest.mark.parametrize(
    "antenna",
    [
        {"model": "38.901-column"},
        {"model": "38.901-element"},
        {"model": "3gpp-extended"},
        {"model": "3gpp-extended", "sll_upper_db": -25.0, "combine": "capped", "cap_db": 28.0},
    ],
    ids=["column", "element", "extended", "extended-capped"],
)
def test_kernel_agrees_with_the_numpy_implementation(antenna):
    s = Scenario.paper().replace(
        area={"cells": (23, 17), "origin_m": (-800.0, 100.0), "resolution_m": 25.0}, antenna=antenna
    )
    m = compute(s, exact=True)
    ref, serving = sinr_map_numpy(s)
    assert np.max(np.abs(m.sinr_db - ref)) < 1e-9
    assert np.array_equal(m.serving_cell, serving)


def test_paper_scenario_outage_share_and_quality_map():
    centred = WRAPPED.replace(antenna={"model": "38.901-column"}, area={"origin_m": (-305.0, -305.0)})
    assert compute(centred).outage_share() == pytest.approx(0.907, abs=0.001)  # the 10 x 1 column (docs/radio.md)
    m = compute(Scenario.paper())
    share = m.outage_share()
    assert 0.40 <= share <= 0.50  # the paper's maps show 40-50 % outage
    qm = m.quality_map()
    assert qm.shape == (61, 61) and qm.outage_share == pytest.approx(share)
    assert qm.origin_m == (800.0, -1100.0) and qm.resolution_m == 10.0
    assert -10 < m.summary()["sinr_p50_db"] < 0


def test_interference_load_and_height_list():
    s = Scenario.paper().replace(area={"cells": (9, 9)}, ue={"altitude_m": (100.0, 200.0)})
    with pytest.raises(ScenarioError, match="lists 2 altitudes"):
        compute(s)
    lo = compute(s, altitude_m=200.0)
    half = compute(s.replace(propagation={"interference_load": 0.5}), altitude_m=200.0)
    assert np.all(half.sinr_db > lo.sinr_db)
    assert lo.altitude_m == 200.0


def test_shadowing_and_probabilistic_los_are_seeded():
    s = Scenario.paper().replace(
        area={"cells": (20, 20)},
        ue={"altitude_m": 50.0},
        propagation={"shadow_fading": True, "los": "probabilistic", "seed": 3},
    )
    a, b = compute(s), compute(s)
    assert np.array_equal(a.sinr_db, b.sinr_db)
    c = compute(s.replace(propagation={"seed": 4}))
    assert not np.array_equal(a.sinr_db, c.sinr_db)


def test_saved_radio_map_loads_as_a_quality_map(tmp_path):
    from skyroute import QualityMap

    m = compute(Scenario.paper().replace(area={"cells": (7, 5)}))
    m.save(tmp_path / "r.npz")
    qm = QualityMap.load(tmp_path / "r.npz")
    assert np.array_equal(qm.outage, m.sinr_db < -3.0)
    data = np.load(tmp_path / "r.npz")
    assert set(data.files) >= {"sinr_db", "serving_cell", "rsrp_dbm", "x_m", "y_m", "scenario"}


def test_the_shipped_paper_toml_is_the_built_in_scenario():
    assert Scenario.from_toml(ROOT / "scenarios" / "paper.toml") == Scenario.paper()


@pytest.mark.parametrize(
    "toml, key",
    [
        ("[network]\nisd = 500\n", "unknown key 'network.isd'"),
        ("[ue]\naltitude_m = 450\n", "ue.altitude_m 450 is outside the UMa-AV model's range, 1.5 to 300 m"),
        ("[network]\nisd_m = -500\n", "network.isd_m: input should be greater than 0"),
        (
            "[antenna]\nmodel = '38.901-column'\nelements = 0\n",
            "antenna.elements: input should be greater than or equal to 1",
        ),
        ("[antenna]\nmodel = 'dipole'\n", "antenna.model"),
        ("[area]\ncells = [10]\n", "area.cells"),
        ("network = 3\n", "network"),
        ("[network\n", "not valid TOML"),
    ],
)
def test_bad_scenario_files_name_the_key(tmp_path, toml, key):
    path = tmp_path / "bad.toml"
    path.write_text(toml)
    with pytest.raises(ScenarioError) as info:
        Scenario.from_toml(path)
    assert key in str(info.value) and str(path) in str(info.value)


def test_a_radio_map_too_large_for_memory_is_refused():
    with pytest.raises(InvalidMapError, match="cells would need"):
        compute(Scenario.paper().replace(area={"cells": (100_000, 100_000)}))


@pytest.mark.parametrize("name", sorted(pl.SCENARIOS))
def test_the_aerial_formulas_start_above_the_switch_height_of_the_table(name):
    row = pl.SCENARIOS[name]
    h_bs, fc, d = row.bs_height_m, 2.0, 300.0
    below, above = row.aerial_from_m, row.aerial_from_m + 1e-6
    # TR 36.777 Table B-3: the terrestrial LOS shadow-fading std is 4 dB for every scenario; the aerial one is not.
    assert pl.shadow_std_db(row.code, True, below) == 4.0
    assert pl.shadow_std_db(row.code, True, above) != 4.0
    # NLOS path loss jumps at the switch: TR 38.901's formula below, the annex's above.
    d3_below = math.hypot(d, h_bs - below)
    d3_above = math.hypot(d, h_bs - above)
    assert pl.pathloss_db(row.code, False, d, d3_below, below, h_bs, fc) != pytest.approx(
        pl.pathloss_db(row.code, False, d, d3_above, above, h_bs, fc), abs=1e-3
    )


def test_the_schema_accepts_exactly_the_kernels_models():
    for name in pl.SCENARIOS:
        assert Scenario.paper().replace(propagation={"pathloss_model": name}).propagation.pathloss_model == name
    for name in ant.MODELS:
        assert Scenario.paper().replace(antenna={"model": name}).antenna.model == name
    with pytest.raises(ScenarioError, match="propagation.pathloss_model"):
        Scenario.paper().replace(propagation={"pathloss_model": "UMa"})


def test_public_patterns_are_the_kernels_parts():
    # The kernel combines vertical_parts and pattern_dbi; the public gain must be the same numbers.
    for name in ant.MODELS:
        a = Scenario.paper().replace(antenna={"model": name}).antenna
        for theta, phi in ((0.0, 0.0), (95.0, 40.0), (120.0, -170.0), (179.0, 90.0)):
            cos_steer = math.cos(math.radians(90.0 + (a.electrical_tilt_deg or 0.0)))
            a_v, factor = ant.vertical_parts(
                a.kernel_model,
                a.pattern(),
                theta,
                math.cos(math.radians(theta)),
                a.elements or 1,
                a.spacing_wavelengths or 0.5,
                cos_steer,
            )
            kernel = ant.pattern_dbi(a.kernel_model, a.pattern(), a_v, phi) + 10 * math.log10(factor)
            assert a.gain_dbi(theta, phi) == pytest.approx(kernel, abs=1e-12)


# -- The 3GPP extended (Gunnarsson) pattern, Kathrein 742215 defaults --------------------------------

EXT = Scenario.paper().antenna  # G_m 18 dBi, phi_3dB 65, FBR 30, theta_3dB 6.2, tilt 6, SLL -18


def test_the_paper_uses_the_extended_model_with_the_kathrein_defaults():
    assert EXT.model == "3gpp-extended" and EXT.preset == "kathrein-742215"
    assert (EXT.g_max_dbi, EXT.phi_3db_deg, EXT.fbr_db, EXT.theta_3db_deg) == (18.0, 65.0, 30.0, 6.2)
    assert (EXT.electrical_tilt_deg, EXT.sll_upper_db, EXT.sll_lower_db, EXT.combine) == (6.0, -18.0, -18.0, "additive")
    assert EXT.peak_gain_dbi == 18.0


def test_extended_pattern_values_by_hand():
    peak = 90.0 + 6.0  # zenith of the beam's peak: 6 degrees below the horizon
    assert EXT.gain_dbi(peak, 0.0) == 18.0
    # -3 dB points: 12 (x / x_3dB)^2 = 3 at x = x_3dB / 2.
    assert EXT.gain_dbi(peak, 32.5) == pytest.approx(15.0, abs=1e-12)
    assert EXT.gain_dbi(peak - 3.1, 0.0) == pytest.approx(15.0, abs=1e-12)
    assert EXT.gain_dbi(peak + 3.1, 0.0) == pytest.approx(15.0, abs=1e-12)
    # Front-to-back ratio behind, side-lobe floor far off the beam, both together with no cap.
    assert EXT.gain_dbi(peak, 180.0) == 18.0 - 30.0
    assert EXT.gain_dbi(0.0, 0.0) == 18.0 - 18.0
    assert EXT.gain_dbi(0.0, 180.0) == 18.0 - 30.0 - 18.0
    # A few angles typed in: phi = 40 deg, 10 deg above the horizon; phi = -100, 8 deg below.
    assert EXT.gain_dbi(80.0, 40.0) == pytest.approx(18 - 12 * (40 / 65) ** 2 - 18, abs=1e-12)
    assert EXT.gain_dbi(98.0, -100.0) == pytest.approx(18 - 12 * (100 / 65) ** 2 - 12 * (2 / 6.2) ** 2, abs=1e-12)


def test_upper_and_lower_side_lobes_and_the_cap():
    a = Scenario.paper().replace(antenna={"sll_upper_db": -25.0, "sll_lower_db": -15.0}).antenna
    assert a.gain_dbi(60.0, 0.0) == 18.0 - 25.0  # above the beam
    assert a.gain_dbi(150.0, 0.0) == 18.0 - 15.0  # below it
    capped = Scenario.paper().replace(antenna={"combine": "capped", "cap_db": 30.0}).antenna
    assert capped.gain_dbi(0.0, 180.0) == 18.0 - 30.0  # 48 dB of attenuation capped at 30


def test_36814_is_the_extended_model_with_its_preset_and_a_cap():
    preset = Scenario.paper().replace(antenna={"preset": "36.814", "electrical_tilt_deg": 8.0}).antenna
    fixed = Scenario.paper().replace(antenna={"model": "36.814-3d", "electrical_tilt_deg": 8.0}).antenna
    for theta, phi in ((98.0, 0.0), (0.0, 0.0), (95.0, 120.0), (130.0, -60.0)):
        assert preset.gain_dbi(theta, phi) == fixed.gain_dbi(theta, phi) == ant.macro_3d_gain_dbi(theta, phi, 8.0)
    # TR 36.814's cap: A_m = 25 dB bounds the sum of both cuts (20 + 25 would be 45).
    assert fixed.gain_dbi(0.0, 180.0) == 14.0 - 25.0


@pytest.mark.parametrize(
    "antenna, sentence",
    [
        ({"g_max_dbi": 90.0}, "antenna.g_max_dbi"),
        ({"sll_upper_db": 5.0}, "antenna.sll_upper_db"),
        ({"combine": "max"}, "antenna.combine"),
        ({"preset": "dipole"}, "antenna.preset"),
        ({"theta_3db_deg": 0.0}, "antenna.theta_3db_deg"),
        ({"model": "38.901-element", "g_max_dbi": 10.0}, "g_max_dbi applies to model '3gpp-extended' only"),
        ({"model": "3gpp-extended", "elements": 8}, "elements applies to model '38.901-column' only"),
        ({"model": "isotropic", "electrical_tilt_deg": 3.0}, "electrical_tilt_deg does not apply to 'isotropic'"),
    ],
)
def test_bad_antenna_keys_get_one_sentence(antenna, sentence):
    with pytest.raises(ScenarioError, match=re.escape(sentence)):
        Scenario.paper().replace(antenna=antenna)


def test_at_200_m_every_link_sits_on_the_side_lobe_floor():
    # The UAV is 175 m above every BS; the nearest copies of the sites lie within about 1.25 km, so every
    # link is more than 8 degrees above the horizon and so 14 degrees above the beam's peak (6 degrees
    # below it), farther than the 7.6 degrees at which 12 (x / 6.2)^2 reaches the 18 dB floor. A_V is
    # then the constant SLL for all 57 cells, and the map equals that of the horizontal cut alone.
    s = WRAPPED.replace(area={"origin_m": (-1000.0, -1000.0), "cells": (40, 40), "resolution_m": 50.0})
    shifts = wrap_shifts(500.0, True)
    sites = hex19_sites(500.0)
    worst_elevation = 90.0
    for x in np.linspace(-975, 975, 40):
        for y in np.linspace(-975, 975, 40):
            copies = (sites[:, None, :] + shifts[None, :, :]).reshape(-1, 2)
            d = np.hypot(copies[:, 0] - x, copies[:, 1] - y).reshape(19, -1).min(axis=1)
            worst_elevation = min(worst_elevation, float(np.degrees(np.arctan2(175.0, d.max()))))
    assert worst_elevation + 6.0 > 6.2 * math.sqrt(18 / 12)
    flat = s.replace(antenna={"theta_3db_deg": 1e-3})  # A_V on the floor at every angle but the peak itself
    assert np.max(np.abs(compute(s).sinr_db - compute(flat).sinr_db)) < 0.01


def test_outage_share_of_the_network_at_full_load_is_48_percent():
    # 2 km x 2 km centred on the central site, wrap-around on, full load, -3 dB: 48.1 % (docs/radio.md).
    s = WRAPPED.replace(area={"origin_m": (-1000.0, -1000.0), "cells": (200, 200)})
    assert compute(s).outage_share() == pytest.approx(0.481, abs=0.0005)


# Table B-2 (path loss) and B-3 (shadow fading) of TR 36.777 Annex B, aerial part, transcribed independently in
# NumPy: name -> (LOS path loss, NLOS path loss, LOS shadow std, NLOS shadow std) of (d3D, h_UT, fc).
def _fspl(d, fc):
    return 32.45 + 20 * np.log10(fc) + 20 * np.log10(d)


def _uma_los(d, h, fc):
    return 28.0 + 22 * np.log10(d) + 20 * np.log10(fc)


def _umi_los(d, h, fc):
    return np.maximum(_fspl(d, fc), 30.9 + (22.25 - 0.5 * np.log10(h)) * np.log10(d) + 20 * np.log10(fc))


def _rma_los(d, h, fc):
    return np.maximum(23.9 - 1.8 * np.log10(h), 20.0) * np.log10(d) + 20 * np.log10(40 * np.pi * fc / 3)


ANNEX_B = {
    "UMa-AV": (
        _uma_los,
        lambda d, h, fc: -17.5 + (46 - 7 * np.log10(h)) * np.log10(d) + 20 * np.log10(40 * np.pi * fc / 3),
        lambda h: 4.64 * np.exp(-0.0066 * h),
        lambda h: np.full_like(h, 6.0),
    ),
    "UMi-AV": (
        _umi_los,
        lambda d, h, fc: np.maximum(
            _umi_los(d, h, fc), 32.4 + (43.2 - 7.6 * np.log10(h)) * np.log10(d) + 20 * np.log10(fc)
        ),
        lambda h: np.maximum(5 * np.exp(-0.01 * h), 2.0),
        lambda h: np.full_like(h, 8.0),
    ),
    "RMa-AV": (
        _rma_los,
        lambda d, h, fc: np.maximum(
            _rma_los(d, h, fc), -12 + (35 - 5.3 * np.log10(h)) * np.log10(d) + 20 * np.log10(40 * np.pi * fc / 3)
        ),
        lambda h: 4.2 * np.exp(-0.0046 * h),
        lambda h: np.full_like(h, 6.0),
    ),
}


def test_every_pathloss_code_computes_its_own_scenarios_formulas_and_no_others():
    assert set(ANNEX_B) == set(pl.SCENARIOS)  # a scenario added to the table needs its row here
    assert sorted(s.code for s in pl.SCENARIOS.values()) == list(range(len(pl.SCENARIOS)))
    rng = np.random.default_rng(21)
    d = rng.uniform(30.0, 5000.0, 200)
    h = rng.uniform(40.0, 300.0, 200)  # above every scenario's aerial switch height
    fc = 2.0
    for name, row in pl.SCENARIOS.items():
        kernel = np.array(
            [
                [pl.pathloss_db(row.code, los, dk, dk, hk, row.bs_height_m, fc) for dk, hk in zip(d, h, strict=True)]
                for los in (True, False)
            ]
            + [[pl.shadow_std_db(row.code, los, hk) for hk in h] for los in (True, False)]
        )
        for other, (los_db, nlos_db, los_std, nlos_std) in ANNEX_B.items():
            oracle = np.array([los_db(d, h, fc), nlos_db(d, h, fc), los_std(h), nlos_std(h)])
            agrees = np.abs(kernel - oracle).max(axis=1) < 1e-9
            if other == name:
                assert agrees.all(), (name, agrees)
            else:  # each formula set differs from another scenario's in its path loss, one of them at least
                assert not agrees[:2].all(), (name, other)


@pytest.mark.parametrize("code", [-1, len(pl.SCENARIOS), 7, 1 << 20])
def test_an_unknown_pathloss_code_is_refused_not_computed_as_another_scenario(code):
    with pytest.raises(ValueError, match="unknown path-loss code"):
        pl.pathloss_db(code, True, 300.0, 320.0, 200.0, 25.0, 2.0)
    with pytest.raises(ValueError, match="unknown path-loss code"):
        pl.los_probability(code, 300.0, 200.0)
    with pytest.raises(ValueError, match="unknown path-loss code"):
        pl.shadow_std_db(code, True, 200.0)


def test_a_pattern_row_decodes_to_the_pattern_it_encodes():
    patterns = [ant.NO_PATTERN, *(p.pattern(t) for p in ant.PRESETS.values() for t in (0.0, 6.0, -3.5))]
    for p in patterns:
        row = np.array(ant.encode_pattern(p))
        assert row.shape == (ant.PATTERN_WIDTH,) and row.dtype == np.float64
        assert ant.decode_pattern(row) == p
    # The cell table the kernels read: each cell's row decodes to the pattern of that cell's antenna.
    from skyroute.radio.sites import network_cells

    for model in ant.MODELS:
        s = Scenario.paper().replace(antenna={"model": model})
        cells = network_cells(s)
        _, index, table = cells.kernel_tables(s.antenna)
        for c in range(cells.n_cells):
            expected = s.antenna.pattern(float(cells.electrical_tilt_deg[c]), cells.preset[c])
            assert ant.decode_pattern(table[index[c]]) == expected


def test_the_radio_tables_end_with_the_buildings_tables_field_for_field():
    # The LOS test reads the map's bundle as a BuildingTables (radio/_kernel.py says why it is not nested).
    from skyroute.radio._kernel import RadioTables
    from skyroute.radio.buildings import BuildingTables

    n = len(BuildingTables._fields)
    assert RadioTables._fields[-n:] == BuildingTables._fields
    from skyroute.radio import prepare

    bundle = prepare(Scenario.paper().replace(area={"cells": (2, 2)})).tables
    assert bundle.cell_f.shape[0] == 57 and bundle.boxes.shape == (0, 5)


@pytest.mark.parametrize("exact", [False, True])
def test_compute_in_bands_with_progress_matches_one_call(exact):
    # With a progress callback the map is filled in bands of at least 64 rows, straight into the full outputs:
    # every band reported in order, and every output (fading's included) identical to the single call's.
    s = Scenario.packaged("snarm").replace(area={"cells": (200, 5), "resolution_m": 20.0},
                                           propagation={"fading_samples": 20})  # fmt: skip
    seen = []
    banded = compute(s, progress=lambda done, total: seen.append((done, total)), exact=exact)
    whole = compute(s, exact=exact)
    assert seen == [(64, 200), (128, 200), (192, 200), (200, 200)]
    for name in ("sinr_db", "serving_cell", "rsrp_dbm", "outage_probability", "outage_se"):
        assert np.array_equal(getattr(banded, name), getattr(whole, name)), name
    assert np.isfinite(whole.outage_probability).all()
