"""The SKYMAP benchmark's city rebuilt: each element against its description (docs/skymap.md, "The city")."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numpy_radio import sinr_map_numpy
from scipy import stats

from skyroute.errors import InvalidInputError, ScenarioError
from skyroute.experiments import skymap_city as sc
from skyroute.radio import pathloss
from skyroute.radio.buildings import Buildings, lattice_boxes, raster_boxes, rasterise
from skyroute.radio.radiomap import compute, prepare
from skyroute.radio.scenario import Scenario
from skyroute.radio.shadowing import gaussian_fields
from skyroute.radio.sites import network_cells

SIDE_M = 600.0
PITCH_M = SIDE_M / math.sqrt(180)  # 44.72 m: 180 buildings asked, a 13 x 13 lattice placed
WIDTH_M = 1000.0 * math.sqrt(0.3 / 500)  # sqrt(alpha / beta) km = 24.49 m
SPEC = Scenario.packaged("skymap").buildings.spec


@pytest.fixture(scope="module")
def city():
    return sc.build_city(1)


# -- buildings -----------------------------------------------------------------------------------------------------


def test_the_lattice_places_169_buildings_of_the_stated_sizes_about_the_lattice_points():
    boxes = lattice_boxes(np.random.default_rng(7), SPEC)
    assert boxes.shape == (169, 5)
    cx, cy = (boxes[:, 0] + boxes[:, 2]) / 2, (boxes[:, 1] + boxes[:, 3]) / 2
    i, j = np.divmod(np.arange(169), 13)
    assert np.abs(cx - (i + 0.5) * PITCH_M).max() <= 3.0 and np.abs(cy - (j + 0.5) * PITCH_M).max() <= 3.0
    for side in (boxes[:, 2] - boxes[:, 0], boxes[:, 3] - boxes[:, 1]):
        share = side / WIDTH_M
        assert share.min() >= 0.8 and share.max() <= 1.2
        assert abs(share.mean() - 1.0) < 3 * (0.4 / math.sqrt(12)) / math.sqrt(169)  # U(0.8, 1.2): 3 SE
    sides = np.column_stack([boxes[:, 2] - boxes[:, 0], boxes[:, 3] - boxes[:, 1]])
    assert abs(np.corrcoef(sides.T)[0, 1]) < 3 / math.sqrt(169)  # the two sides drawn apart


def test_the_city_raster_keeps_169_buildings_an_empty_far_strip_and_a_built_fraction_of_028(city):
    h = city.building_height
    assert h.shape == (300, 300) and city.building_res_m == 2.0
    assert len(city.buildings()) == 169
    # The last lattice column ends at most 12.5 pitches + 3 m + 0.6 width out: a strip over 23 m wide stays empty.
    edge_m = 12.5 * PITCH_M + 3.0 + 0.6 * WIDTH_M
    first_empty = math.ceil(edge_m / 2.0)
    assert 600.0 - edge_m > 23.0 and not h[first_empty:, :].any() and not h[:, first_empty:].any()
    assert h[: first_empty - 15, :].any(axis=1).sum() > 100  # ... while buildings stand up to it
    fractions = [(sc.build_city(seed).building_height > 0).mean() for seed in (1, 2, 3)]
    assert abs(np.mean(fractions) - 169 * WIDTH_M**2 / SIDE_M**2) < 0.01  # 0.2817 expected


def test_heights_follow_rayleigh_15_m_clipped_to_6_and_70_m():
    rng = np.random.default_rng(2024)
    h = np.concatenate([lattice_boxes(rng, SPEC)[:, 4] for _ in range(20)])  # 3380 buildings
    assert h.min() == 6.0 and h.max() <= 70.0
    # The atom at 6 m holds P(R < 6) = 1 - exp(-36 / 450), within 3 standard errors.
    p6 = 1.0 - math.exp(-(6.0**2) / (2 * 15.0**2))
    assert abs((h == 6.0).mean() - p6) < 3 * math.sqrt(p6 * (1 - p6) / h.size)
    # Above it, the Rayleigh law conditioned on 6 < R <= 70 (KS test).
    inner = h[(h > 6.0) & (h < 70.0)]
    r = stats.rayleigh(scale=15.0)
    lo, hi = r.cdf(6.0), r.cdf(70.0)
    assert stats.kstest(inner, lambda x: (r.cdf(x) - lo) / (hi - lo)).pvalue > 0.01


def test_the_raster_and_its_boxes_turn_into_each_other(city):
    boxes = city.buildings()
    assert np.array_equal(rasterise(boxes, 2.0, city.building_height.shape), city.building_height)
    # Runs of one height merge: an L of two heights, and two touching blocks of one height.
    h = np.zeros((6, 5))
    h[0:3, 0:2] = 10.0
    h[3:6, 0:4] = 10.0
    h[1:2, 3:5] = 4.0
    b = raster_boxes(h, 2.0)
    assert len(b) == 3 and np.array_equal(rasterise(b, 2.0, h.shape), h)
    with pytest.raises(InvalidInputError, match="finite heights >= 0"):
        raster_boxes(np.array([[1.0, np.nan]]), 2.0)


def test_the_scenario_city_is_the_builders_and_the_layout_keys_are_checked():
    s = sc.city_scenario(4)
    assert np.array_equal(rasterise(s.city(), 2.0, (300, 300)), sc.build_city(4).building_height)
    with pytest.raises(ScenarioError, match='buildings.jitter_m applies to layout = "lattice" only'):
        Scenario.paper().replace(buildings={"source": "p1410", "jitter_m": 2.0})
    with pytest.raises(ScenarioError, match="buildings.layout"):
        Scenario.paper().replace(buildings={"source": "p1410", "layout": "grid"})


# -- sites ---------------------------------------------------------------------------------------------------------


def test_sites_lie_within_40_m_of_their_anchors_on_rooftops_at_max_25_m_or_roof_plus_3_m():
    on_a_roof = 0
    for seed in range(1, 9):
        c = sc.build_city(seed) if seed <= 2 else None
        s = sc.city_scenario(seed)
        rng = np.random.default_rng(seed)
        lattice_boxes(rng, s.buildings.spec)
        xy = np.array([(ax * 600 + rng.uniform(-40, 40), ay * 600 + rng.uniform(-40, 40)) for ax, ay in sc.ANCHORS])
        cells = network_cells(sc.city_scenario(seed, xy))
        anchors = np.array(sc.ANCHORS) * 600.0
        assert np.abs(cells.site_xy_m - anchors).max() <= 40.0
        h = rasterise(s.city(), 2.0, (300, 300))
        roof = h[(xy[:, 0] // 2).astype(int), (xy[:, 1] // 2).astype(int)]
        assert np.array_equal(cells.height_m, np.maximum(25.0, roof + 3.0))
        on_a_roof += int((roof + 3.0 > 25.0).sum())
        if c is not None:
            assert np.array_equal(c.bs_xyz, np.column_stack([xy, cells.height_m]))
    assert on_a_roof > 0  # the rule's second branch is met


def test_listed_positions_and_rooftops_are_checked():
    with pytest.raises(ScenarioError, match='layout = "positions" needs network.site_positions_m'):
        Scenario.paper().replace(network={"layout": "positions"})
    with pytest.raises(ScenarioError, match="site_positions_m is read only with layout"):
        Scenario.paper().replace(network={"site_positions_m": [[0.0, 0.0]]})
    with pytest.raises(ScenarioError, match='mount = "rooftop" needs a \\[buildings\\] section'):
        Scenario.paper().replace(network={"mount": "rooftop"})


# -- antenna and path loss -----------------------------------------------------------------------------------------


def test_the_vertical_omni_pattern_at_five_angles_and_any_azimuth():
    ant = Scenario.packaged("skymap").antenna
    assert ant.model == "vertical-omni" and ant.electrical_tilt_deg == 12.0
    # 8 - min(12 ((theta - 90 - 12) / 65)^2, 30) by hand.
    expected = {102.0: 8.0, 90.0: 7.591005917159763, 60.0: 2.9898224852070996, 150.0: 1.456094674556212,
                0.0: -21.549822485207102}  # fmt: skip
    for theta, g in expected.items():
        for phi in (0.0, 75.0, -180.0):
            assert ant.gain_dbi(theta, phi) == pytest.approx(g, abs=1e-12)


def test_the_float64_kernel_and_the_numpy_oracle_agree_on_the_vertical_omni_pattern():
    s = Scenario.paper().replace(
        antenna={"model": "vertical-omni"}, carrier={"frequency_ghz": 2.0}, area={"cells": (9, 7)},
        ue={"altitude_m": 60.0},
    )  # fmt: skip
    assert prepare(s).kernel == "exact"  # the float32 kernel is not asked to cover this model
    ref, serving = sinr_map_numpy(s)
    m = compute(s)
    assert np.abs(m.sinr_db - ref).max() < 1e-9 and np.array_equal(m.serving_cell, serving)


def test_uma_av_path_loss_at_five_distances_as_tr_36777_gives_it():
    # TR 36.777 Table B-2, UMa-AV at 2 GHz and 60 m: LOS 28 + 22 log d + 20 log fc, NLOS
    # -17.5 + (46 - 7 log h) log d + 20 log(40 pi fc / 3), by hand.
    expected = {10.0: (56.020599913279625, 54.51531334664279), 50.0: (71.39794000867204, 77.96781283576439),
                100.0: (78.02059991327963, 88.06825459395728), 300.0: (88.5172675171122, 104.0770760214111),
                800.0: (97.88857962710239, 118.369579868536)}  # fmt: skip
    for d, (los, nlos) in expected.items():
        assert pathloss.pathloss_db(pathloss.UMA_AV, True, d, d, 60.0, 25.0, 2.0) == pytest.approx(los, abs=1e-9)
        assert pathloss.pathloss_db(pathloss.UMA_AV, False, d, d, 60.0, 25.0, 2.0) == pytest.approx(nlos, abs=1e-9)


def _one_link(tmp_path, floor: str, min_distance_m: float = 0.0):
    """A site at 130 m, a 145 m tower between it and the UAV 20 m away at 150 m: an NLOS link of 28.3 m."""
    (tmp_path / "tower.csv").write_text("x0_m,y0_m,x1_m,y1_m,height_m\n8,-5,12,5,145\n")
    s = Scenario.from_dict({
        "network": {"layout": "positions", "site_positions_m": [[0.0, 0.0]], "bs_height_m": 130.0},
        "carrier": {"frequency_ghz": 2.0}, "antenna": {"model": "isotropic"}, "ue": {"altitude_m": 150.0},
        "propagation": {"los": "buildings", "nlos_floor": floor, "min_distance_m": min_distance_m},
        "buildings": {"source": "file", "file": str(tmp_path / "tower.csv")},
        "area": {"origin_m": [15.0, -5.0], "cells": [1, 1]},
    })  # fmt: skip
    p_mw, los = prepare(s).powers([[0, 0]])
    return 46.0 - 10 * math.log10(p_mw[0, 0]), bool(los[0, 0])


def test_the_nlos_floor_raises_uma_av_nlos_to_its_los_where_it_is_below(tmp_path):
    d = math.hypot(20.0, 20.0)
    los_db = 28 + 22 * math.log10(d) + 20 * math.log10(2.0)
    nlos_db = -17.5 + (46 - 7 * math.log10(150.0)) * math.log10(d) + 20 * math.log10(40 * math.pi * 2.0 / 3)
    assert nlos_db < los_db  # here TR 36.777's UMa-AV NLOS lies below its LOS
    loss, los = _one_link(tmp_path, "none")
    assert not los and loss == pytest.approx(nlos_db, abs=1e-9)
    loss, _ = _one_link(tmp_path, "los")
    assert loss == pytest.approx(los_db, abs=1e-9)
    loss, _ = _one_link(tmp_path, "none", min_distance_m=100.0)  # d3 counted as 100 m
    assert loss == pytest.approx(88.06825459395728 + (7 * math.log10(60.0) - 7 * math.log10(150.0)) * 2, abs=1e-9)


def test_the_city_powers_are_the_kernels_with_the_stated_shadowing(city):
    mean = city.rsrp_mean_dbm
    assert mean is not None
    # The shadow field, drawn again from the city's stream: buildings, sites' jitter, then the fields.
    rng = np.random.default_rng(1)
    lattice_boxes(rng, SPEC)
    rng.uniform(size=6)
    fields = np.moveaxis(gaussian_fields((61, 61, 9), (3.0, 3.0, 1.2), 3, rho=0.5, seed=rng), 0, -1)
    z = city.zs_m[None, None, :, None]
    sigma = np.where(city.los, 4.64 * np.exp(-0.0066 * z), 6.0)  # TR 36.777 Table B-3, UMa-AV
    assert np.abs(city.rsrp_true_dbm - mean - sigma * fields).max() < 1e-9
    assert city.los.any() and (~city.los).any()
    p = 10 ** (city.rsrp_true_dbm / 10)
    noise_mw = 10 ** ((-174 + 70 + 7) / 10)
    expected = 10 * np.log10(p.max(axis=-1) / (p.sum(axis=-1) - p.max(axis=-1) + noise_mw))
    assert np.abs(city.sinr_true_db - expected).max() < 1e-9


# -- the shadow fields ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def fields():
    """20 draws of the city's three site fields, default and periodic."""
    default = [gaussian_fields((61, 61, 9), (3.0, 3.0, 1.2), 3, rho=0.5, seed=s) for s in range(20)]
    periodic = [gaussian_fields((61, 61, 9), (3.0, 3.0, 1.2), 3, rho=0.5, periodic=True, seed=s) for s in range(20)]
    return np.array(default), np.array(periodic)


def test_the_shadowing_std_by_height_follows_tr_36777_for_los_and_nlos_links(city, fields):
    """Over 20 fields, each link's shadowing (sigma(LOS, h) times the field, as above) has TR 36.777's std."""
    default, _ = fields
    sites = np.moveaxis(default, 1, -1)  # draws x (i, j, k, site)
    for k, z in enumerate(city.zs_m):
        for state, sigma in ((True, 4.64 * math.exp(-0.0066 * z)), (False, 6.0)):
            links = city.los[:, :, k] == state
            if links.sum() < 500:  # few NLOS links high up: too few for a standard error
                continue
            shadow = np.where(state, 4.64 * np.exp(-0.0066 * z), 6.0) * sites[:, :, :, k][:, links]
            assert _within_3_se(np.sqrt((shadow**2).mean(axis=1)), sigma), (z, state)


def _within_3_se(values, expected):
    values = np.asarray(values)
    return abs(values.mean() - expected) <= 3 * values.std(ddof=1) / math.sqrt(values.size)


def test_the_field_has_unit_variance_and_gaussian_correlation_at_0_50_and_150_m(fields):
    default, _ = fields
    f = default[:, 0]  # one site's field, 20 draws
    # The filtered white field's correlation at d cells is exp(-d^2 / (4 sigma^2)): 1, 0.499 at 5 cells, 0.002 at 15.
    for lag in (0, 5, 15):
        expected = math.exp(-(lag**2) / (4 * 3.0**2))
        along_x = [(g[: g.shape[0] - lag] * g[lag:]).mean() for g in f]
        along_y = [(g[:, : g.shape[1] - lag] * g[:, lag:]).mean() for g in f]
        assert _within_3_se(along_x, expected) and _within_3_se(along_y, expected), lag
    # Vertically 1.2 layers of 15 m: 0.84 at 15 m, 0.50 at 30 m.
    for lag in (1, 2):
        assert _within_3_se([(g[..., :-lag] * g[..., lag:]).mean() for g in f], math.exp(-(lag**2) / (4 * 1.2**2)))


def test_two_sites_fields_correlate_at_one_half(fields):
    default, _ = fields
    for a, b in ((0, 1), (0, 2), (1, 2)):
        rho = np.mean([(d[a] * d[b]).mean() for d in default])
        assert abs(rho - 0.5) < 0.05


def test_the_periodic_compat_field_wraps_around_and_the_default_does_not(fields):
    default, periodic = fields

    def corr(draws, a, b):
        return np.mean([np.corrcoef(d[0][a].ravel(), d[0][b].ravel())[0, 1] for d in draws])

    x0, x600 = (0, Ellipsis), (-1, Ellipsis)  # x = 0 m against x = 600 m: neighbours once wrapped (0.97)
    z30, z150 = (Ellipsis, 0), (Ellipsis, -1)  # 30 m against 150 m: one layer apart once wrapped (0.84)
    assert corr(periodic, x0, x600) > 0.95 and abs(corr(default, x0, x600)) < 0.1
    assert corr(periodic, z30, z150) > 0.75 and abs(corr(default, z30, z150)) < 0.1
    compat = sc.build_city(1, compat="skymap-code")
    assert compat.compat == "skymap-code" and "compat skymap-code" in repr(compat)


def test_the_compat_city_tests_los_as_the_code_marching_120_points_and_moves_those_links_path_loss():
    exact, code = sc.build_city(2), sc.build_city(2, compat="skymap-code")
    assert np.array_equal(exact.building_height, code.building_height) and np.array_equal(exact.bs_xyz, code.bs_xyz)
    assert not (exact.los & ~code.los).any()  # a marched point inside a building blocks the exact test too
    flipped = np.argwhere(exact.los != code.los)
    assert len(flipped) > 100
    t = np.linspace(0.02, 0.98, 120)
    h = code.building_height
    for i, j, k, s in flipped[:: max(1, len(flipped) // 40)]:
        bx, by, bz = code.bs_xyz[s]
        px, py, pz = code.xs_m[i], code.xs_m[j], code.zs_m[k]
        ax, ay = ((bx + (px - bx) * t) // 2).astype(int), ((by + (py - by) * t) // 2).astype(int)
        assert not (bz + (pz - bz) * t < h[ax, ay]).any()  # all 120 points clear: LOS for the code
        d = max(math.dist((bx, by, bz), (px, py, pz)), 10.0)
        los_db = 28 + 22 * math.log10(d) + 20 * math.log10(2.0)
        nlos_db = max(los_db, -17.5 + (46 - 7 * math.log10(pz)) * math.log10(d) + 20 * math.log10(80 * math.pi / 3))
        assert code.rsrp_mean_dbm[i, j, k, s] - exact.rsrp_mean_dbm[i, j, k, s] == pytest.approx(nlos_db - los_db)


# -- airspace, samples, files --------------------------------------------------------------------------------------


def test_the_valid_airspace_is_more_than_3_m_above_the_roof_below_and_99_2_to_99_5_percent_free(city):
    h = city.building_height
    ii = np.minimum((city.xs_m // 2).astype(int), 299)  # the pixel under each grid point (x = 600 m: off the raster)
    on = city.xs_m < 600.0
    roof = np.where(on[:, None] & on[None, :], h[ii][:, ii], 0.0)
    assert np.array_equal(city.valid, city.zs_m[None, None, :] > roof[:, :, None] + 3.0)
    assert city.xs_m[0] == 0.0 and city.xs_m[-1] == 600.0 and city.zs_m.tolist() == list(range(30, 151, 15))
    for seed in (1, 2, 3):
        assert 99.2 <= round(100 * sc.build_city(seed).free_share, 1) <= 99.5


def test_samples_are_2_percent_of_the_valid_points_with_2_db_noise(city):
    s = sc.sample(city, seed=3)
    assert s.flat.size == round(0.02 * city.valid.sum()) and np.unique(s.flat).size == s.flat.size
    assert city.valid.ravel()[s.flat].all()
    i, rest = np.divmod(s.flat, 61 * 9)
    j, k = np.divmod(rest, 9)
    noise = s.rsrp_dbm - city.rsrp_true_dbm[i, j, k]
    assert abs(noise.std() - 2.0) < 3 * 2.0 / math.sqrt(2 * noise.size) and abs(noise.mean()) < 0.2
    assert np.array_equal(sc.sample(city, seed=3).flat, s.flat)


def test_compat_samples_draw_as_the_code_points_from_the_seed_and_noise_on_from_the_citys_stream():
    city = sc.build_city(1, compat="skymap-code")
    s = sc.sample(city, seed=301, compat="skymap-code")
    points = np.flatnonzero(city.valid.ravel())
    assert np.array_equal(s.flat, np.random.default_rng(301).choice(points, int(0.02 * points.size), replace=False))
    rng = np.random.default_rng(1)  # the city's stream: buildings, the sites' jitter, four fields, then the noise
    lattice_boxes(rng, SPEC)
    rng.uniform(size=6)
    for _ in range(4):
        rng.standard_normal((61, 61, 9))
    noise = 2.0 * rng.standard_normal((s.flat.size, 3))
    assert np.abs(s.rsrp_dbm - city.rsrp_true_dbm.reshape(-1, 3)[s.flat] - noise).max() < 1e-9
    with pytest.raises(InvalidInputError, match="continues a built city's generator"):
        sc.sample(dataclasses.replace(city, stream=None), compat="skymap-code")


def test_a_city_file_round_trips(city, tmp_path):
    s = sc.sample(city, seed=0)
    pairs = np.array([[0, 5], [7, 9]])
    full = dataclasses.replace(city, sample_flat=s.flat, sample_rsrp_dbm=s.rsrp_dbm, pairs=pairs)
    full.save(tmp_path / "city.npz")
    with np.load(tmp_path / "city.npz") as f:
        assert sorted(f.files) == sorted(sc.ARRAYS + sc.OPTIONAL_ARRAYS)
    back = sc.load(tmp_path / "city.npz")
    for name in ("building_height", "bs_xyz", "xs_m", "zs_m", "valid", "rsrp_true_dbm", "los", "sinr_true_db"):
        assert np.array_equal(getattr(back, name), getattr(city, name)), name
    assert back.building_res_m == 2.0 and np.array_equal(back.pairs, pairs)
    assert np.array_equal(back.sample_flat, s.flat) and np.array_equal(back.sample_rsrp_dbm, s.rsrp_dbm)
    assert "from a file" in repr(back) and back.rsrp_mean_dbm is None


def _arrays(city):
    return {
        "building_height": city.building_height, "building_res_m": np.array(2.0), "bs_xyz": city.bs_xyz,
        "xs_m": city.xs_m, "zs_m": city.zs_m, "valid": city.valid, "rsrp_true_dbm": city.rsrp_true_dbm,
    }  # fmt: skip


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda a: a.pop("valid"), "lacks the array valid"),
        (lambda a: a.update(rsrp_true_dbm=a["rsrp_true_dbm"][..., :2].copy()), "rsrp_true_dbm has the shape"),
        (lambda a: a.update(valid=a["valid"][:, :, :3].copy()), "valid is a boolean array of shape"),
        (lambda a: a.update(bs_xyz=a["bs_xyz"][:, :2].copy()), "bs_xyz holds one row"),
        (lambda a: a.update(xs_m=a["xs_m"][::-1].copy()), "xs_m is an ascending axis"),
        (lambda a: a.update(building_height=np.zeros(5)), "building_height is a 2-D raster"),
        (lambda a: a.update(building_res_m=np.array(-1.0)), "building_res_m is one number"),
        (lambda a: a["rsrp_true_dbm"].__setitem__((0, 0, 0, 0), np.nan), "rsrp_true_dbm holds values that are not"),
        (lambda a: a.update(sample_flat=np.array([1, 2])), "sample_flat and sample_rsrp_dbm come together"),
        (lambda a: a.update(sample_flat=np.array([-1]), sample_rsrp_dbm=np.zeros((1, 3))), "sample_flat holds flat"),
        (lambda a: a.update(pairs=np.array([1, 2, 3])), "pairs holds one row of 2 node indices"),
    ],
)
def test_each_defect_of_a_city_file_is_refused_in_one_sentence(city, tmp_path, change, message):
    arrays = {k: np.array(v, copy=True) for k, v in _arrays(city).items()}
    change(arrays)
    np.savez(tmp_path / "bad.npz", **arrays)
    with pytest.raises(InvalidInputError, match=message) as err:
        sc.load(tmp_path / "bad.npz")
    assert str(err.value).count(". ") == 0 and str(err.value).endswith(".")


def test_a_file_that_is_not_a_city_is_refused(tmp_path):
    (tmp_path / "x.npz").write_text("not a zip")
    with pytest.raises(InvalidInputError, match="not a city file"):
        sc.load(tmp_path / "x.npz")
    with pytest.raises(InvalidInputError, match="no such city file"):
        sc.load(tmp_path / "none.npz")
    with pytest.raises(InvalidInputError, match="unknown compat"):
        sc.build_city(1, compat="skymap")


def test_buildings_roof_is_half_open_as_a_raster_pixel():
    b = Buildings(np.array([[2.0, 2.0, 4.0, 4.0, 9.0]]))
    assert b.roof_at([2.0, 3.9, 4.0, 1.9], [2.0, 3.9, 3.0, 3.0]).tolist() == [9.0, 9.0, 0.0, 0.0]


def test_the_vertical_omni_antenna_is_summarised_as_omni_in_azimuth():
    from skyroute.radio import Scenario

    text = Scenario.packaged("skymap").antenna.summary()
    assert "omni in azimuth" in text and "phi_3dB" not in text and "FBR" not in text
    assert "phi_3dB 65 deg, FBR 30 dB" in Scenario.paper().antenna.summary()
