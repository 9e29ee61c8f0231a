"""Learned maps (skyroute.learn) on synthetic fields of known covariance, and the learned layers of maps and volumes.

The fields are Gaussian random fields drawn by gstools' SRF (exponential
covariance, anisotropic in 3-D), sampled sparsely with Gaussian noise, with
fixed seeds; every band below is stated with what it checks.
"""

from __future__ import annotations

import dataclasses
import math
import sys

import numpy as np
import pandas as pd
import pytest
from scipy.special import ndtr, ndtri

from skyroute import QualityMap
from skyroute.errors import InvalidInputError, InvalidMapError, MissingExtraError
from skyroute.learn import Covariance, LearnedMap, _kernel, learn
from skyroute.measurements import Measurements
from skyroute.volume import QualityVolume

gs = pytest.importorskip("gstools")

VAR, L_H, L_V, NOISE_SD = 9.0, 60.0, 30.0, 1.0
ALTITUDES = (20.0, 60.0, 100.0)
SEEDS = (0, 1, 2)


def _field(seed: int):
    return gs.SRF(gs.Exponential(dim=3, var=VAR, len_scale=[L_H, L_H, L_V]), seed=seed)


def _campaign(seed: int, n: int = 1500, extent_m: float = 600.0):
    """`n` noisy samples of field `seed` at three altitudes; 1000 held-out points, their truth and a measurement."""
    rng = np.random.default_rng(100 + seed)
    srf = _field(seed)

    def draw(k):
        x, y, z = rng.uniform(0, extent_m, k), rng.uniform(0, extent_m, k), rng.choice(ALTITUDES, k)
        truth = srf((x, y, z))
        return x, y, z, truth, truth + rng.normal(0.0, NOISE_SD, k)

    x, y, z, _, measured = draw(n)
    table = pd.DataFrame({"x_m": x, "y_m": y, "alt_m": z, "sinr_db": measured})
    return Measurements(table), draw(1000)


@pytest.fixture(scope="module")
def fitted():
    """For each seed: the kriging map, the kNN map, and the held-out points."""
    out = []
    for seed in SEEDS:
        meas, test = _campaign(seed)
        out.append((learn(meas, method="kriging", seed=seed), learn(meas, method="knn"), test))
    return out


def test_the_kernel_correlations_are_gstools_models():
    h = np.linspace(0.0, 4.0, 41)
    models = {
        "Exponential": gs.Exponential(dim=3),
        "Gaussian": gs.Gaussian(dim=3),
        "Matern32": gs.Matern(dim=3, nu=1.5),
    }
    for code, name in enumerate(_kernel.MODELS):
        ours = np.array([_kernel._correlation(float(v), code) for v in h])
        np.testing.assert_allclose(ours, models[name].cor(h), rtol=1e-12, atol=1e-15)


def test_kriging_recovers_the_field_better_than_knn(fitted):
    ratios = []
    for krig, knn, (x, y, z, truth, _) in fitted:
        oracle = dataclasses.replace(krig, covariance=Covariance("Exponential", VAR, NOISE_SD**2, L_H, L_V))
        oracle._prepare()
        rmse_k, rmse_n, rmse_o = (np.sqrt(np.mean((m.predict(x, y, z)[0] - truth) ** 2)) for m in (krig, knn, oracle))
        ratios.append(rmse_k / rmse_n)
        # With its fitted covariance, kriging is within 2 % of kriging with the true one (the best linear predictor).
        assert rmse_k < 1.02 * rmse_o
    # Samples some 27 m apart on each layer: the best linear predictor itself gains about 5 % on kNN here.
    assert max(ratios) < 0.98


def test_intervals_cover_at_their_nominal_rate(fitted):
    hits = {0.5: [], 0.9: []}
    hits_latent = {0.5: [], 0.9: []}
    for krig, _, (x, y, z, truth, measured) in fitted:
        mean, std_measured = krig.predict(x, y, z, measured=True)
        _, std_latent = krig.predict(x, y, z)
        assert (std_measured > std_latent).all()
        for level in hits:
            half = ndtri(0.5 + level / 2)
            hits[level].append(np.abs(measured - mean) <= half * std_measured)
            hits_latent[level].append(np.abs(truth - mean) <= half * std_latent)
    # 3000 held-out points: the binomial standard error is under 1 %, the band allows for the fitted covariance.
    for level, band in ((0.5, 0.06), (0.9, 0.04)):
        assert abs(np.concatenate(hits[level]).mean() - level) < band, level
        assert abs(np.concatenate(hits_latent[level]).mean() - level) < band, level


def test_fitted_length_scales_and_nugget_are_near_the_truth(fitted):
    cov = [krig.covariance for krig, _, _ in fitted]
    assert all(c.model == "Exponential" and c.vertical_fitted for c in cov)
    # One realisation on 600 m holds ten horizontal length scales: its own scale varies by some 30 %.
    assert 0.7 < np.median([c.length_h_m for c in cov]) / L_H < 1.5
    assert 0.6 < np.median([c.length_v_m for c in cov]) / L_V < 1.6
    assert 0.5 < np.median([c.nugget for c in cov]) / NOISE_SD**2 < 2.0
    assert 0.6 < np.median([c.var for c in cov]) / VAR < 1.5


@pytest.mark.parametrize("offsets_db", [(0.0, 0.0, 0.0, 0.0), (2.0, -2.0, 1.0, 0.0)])
def test_vertical_length_scale_from_tracks_that_never_pass_above_each_other(offsets_db):
    """Each layer flies its own lines (shifted 12.5 m a layer): no pair lies within 15 degrees of the vertical.

    The cross-layer pairs still give the vertical length scale (25 m here; the
    pairs-above-each-other estimate had none and kept the horizontal 60 m), and
    a level that differs layer to layer (an offset of each layer's residuals)
    does not read as no vertical correlation.
    """
    from skyroute.learn._fit import fit_covariance

    rng = np.random.default_rng(0)
    srf = gs.SRF(gs.Exponential(dim=3, var=VAR, len_scale=[L_H, L_H, 25.0]), seed=4)
    along = np.arange(5.0, 600.0, 10.0)
    parts = [(along, np.full(along.size, 25.0 + 50.0 * n + 12.5 * k), np.full(along.size, 20.0 * (k + 1)))
             for k in range(4) for n in range(12)]  # fmt: skip
    x, y, z = (np.concatenate([p[i] for p in parts]) for i in range(3))
    values = srf((x, y, z), mesh_type="unstructured") + rng.normal(0.0, NOISE_SD, x.size)
    values += np.asarray(offsets_db)[np.round(z / 20.0).astype(int) - 1]
    cov = fit_covariance(x, y, z, values, seed=0)
    assert cov.vertical_fitted
    assert 15.0 < cov.length_v_m < 40.0, cov


def test_held_length_scales_are_kept():
    meas, _ = _campaign(0, n=600)
    lm = learn(meas, length_scales_m=(45.0, 15.0))
    assert (lm.covariance.length_h_m, lm.covariance.length_v_m) == (45.0, 15.0)


def test_far_from_the_data_the_prediction_is_the_altitude_trend():
    meas, _ = _campaign(1, n=800, extent_m=300.0)
    lm = learn(meas, trend="altitude")
    table = meas.table
    layer_means = table.groupby("alt_m")["sinr_db"].mean()
    alts = np.array([20.0, 40.0, 60.0, 100.0, 150.0])
    mean, std = lm.predict(np.full(5, 50_000.0), np.full(5, 50_000.0), alts)
    expected = np.interp(alts, layer_means.index.to_numpy(), layer_means.to_numpy())
    np.testing.assert_allclose(mean, expected, atol=1e-9)
    np.testing.assert_allclose(std, math.sqrt(lm.covariance.var), rtol=1e-9)
    _, std_m = lm.predict(np.full(5, 50_000.0), np.full(5, 50_000.0), alts, measured=True)
    np.testing.assert_allclose(std_m, math.sqrt(lm.covariance.var + lm.covariance.nugget), rtol=1e-9)


@pytest.fixture(scope="module")
def scenario_case():
    """The paper's scenario on 40 x 40 cells; the truth is its SINR at 60 m, 3 dB up, plus a field; data in the west."""
    from skyroute.radio import Scenario, compute

    sc = Scenario.paper().replace(area={"cells": (40, 40)})
    rm = compute(sc, altitude_m=60.0)
    gx, gy = np.meshgrid(rm.x_m, rm.y_m, indexing="ij")
    srf = gs.SRF(gs.Exponential(dim=2, var=4.0, len_scale=30.0), seed=5)
    truth = rm.sinr_db + 3.0 + srf((gx.ravel(), gy.ravel())).reshape(gx.shape)
    rng = np.random.default_rng(5)
    west = gx.ravel() < rm.x_m[10]
    pick = rng.choice(np.flatnonzero(west), 250, replace=False)
    table = pd.DataFrame(
        {"x_m": gx.ravel()[pick], "y_m": gy.ravel()[pick], "alt_m": 60.0,
         "sinr_db": truth.ravel()[pick] + rng.normal(0, 1.0, pick.size)}
    )  # fmt: skip
    east = gx.ravel() > rm.x_m[30]
    return sc, Measurements(table), gx.ravel()[east], gy.ravel()[east], truth.ravel()[east], rm.sinr_db.ravel()[east]


def test_the_scenario_trend_corrects_the_physics_and_falls_back_to_it(scenario_case):
    sc, meas, x, y, truth, physics = scenario_case
    lm = learn(meas, trend="scenario", scenario=sc)
    a, b = lm.trend.coef
    assert 0.8 < b < 1.2 and 1.0 < a + (b - 1.0) * physics.mean() < 5.0  # the 3 dB offset, learned
    mean, std = lm.predict(x, y, np.full(x.size, 60.0))
    # Over 200 m from every sample: close to the corrected physics, with a wide interval ...
    sd = math.sqrt(lm.covariance.var)
    assert np.abs(mean - lm.trend(x, y, np.full(x.size, 60.0))).max() < 0.15 * sd
    assert std.min() > 0.9 * sd
    # ... and in the limit, exactly it.
    far = np.array([1e5]), np.array([1e5]), np.array([60.0])
    np.testing.assert_allclose(lm.predict(*far)[0], lm.trend(*far), atol=1e-12)
    np.testing.assert_allclose(lm.predict(*far)[1], sd, rtol=1e-12)
    flat = learn(meas, trend="none")
    rmse_scenario = np.sqrt(np.mean((mean - truth) ** 2))
    rmse_flat = np.sqrt(np.mean((flat.predict(x, y, np.full(x.size, 60.0))[0] - truth) ** 2))
    assert rmse_scenario < 0.7 * rmse_flat


def test_the_scenario_trend_learns_a_bias_per_metre_of_height_and_holds_it_beyond_the_flown_heights():
    """The truth is the physics, 2 dB up, plus 0.03 dB per metre above 60 m and a field: the trend learns both."""
    from skyroute.radio import Scenario, compute

    sc = Scenario.paper().replace(area={"cells": (30, 30)})
    rng = np.random.default_rng(3)
    parts = []
    for k, alt in enumerate((40.0, 80.0)):
        rm = compute(sc, altitude_m=alt)
        gx, gy = np.meshgrid(rm.x_m, rm.y_m, indexing="ij")
        pick = rng.choice(gx.size, 300, replace=False)
        field = gs.SRF(gs.Exponential(dim=2, var=1.0, len_scale=30.0), seed=20 + k)(
            (gx.ravel()[pick], gy.ravel()[pick])
        )
        truth = rm.sinr_db.ravel()[pick] + 2.0 + 0.03 * (alt - 60.0) + field
        parts.append(pd.DataFrame({"x_m": gx.ravel()[pick], "y_m": gy.ravel()[pick], "alt_m": alt,
                                   "sinr_db": truth + rng.normal(0.0, 0.5, pick.size)}))  # fmt: skip
    lm = learn(Measurements(pd.concat(parts, ignore_index=True)), trend="scenario", scenario=sc)
    t = lm.trend
    assert t.height_slope == pytest.approx(0.03, abs=0.01)
    assert 0.8 < t.coef[1] < 1.2
    x, y = np.array([100.0, -150.0]), np.array([50.0, 120.0])
    # Beyond the flown heights the bias is the outermost layer's: 0.03 dB/m x (80 m - 60 m), not extrapolated.
    for alt, expected in ((200.0, 80.0), (10.0, 40.0)):
        z = np.full(2, alt)
        bias = t(x, y, z) - (t.coef[0] + t.coef[1] * t.physics(x, y, z))
        np.testing.assert_allclose(bias, t.height_slope * (expected - 60.0), atol=1e-9)
    assert "dB per 100 m of height" in t.describe()


def test_knn_gives_the_weighted_mean_spread_and_share_below():
    table = pd.DataFrame(
        {"x_m": [0.0, 10.0, 30.0], "y_m": 0.0, "alt_m": [60.0, 60.0, 65.0], "sinr_db": [-5.0, 1.0, 4.0]}
    )
    lm = learn(Measurements(table), method="knn", neighbours=3, z_scale=2.0)
    d = np.array([5.0, 5.0, math.hypot(25.0, 10.0)])
    w = 1 / d**2
    v = np.array([-5.0, 1.0, 4.0])
    mean, std = lm.predict([5.0], [0.0], [60.0])
    expected = (w * v).sum() / w.sum()
    assert mean[0] == pytest.approx(expected)
    assert std[0] == pytest.approx(math.sqrt((w * (v - expected) ** 2).sum() / w.sum()))
    assert lm.outage_probability([5.0], [0.0], [60.0], -3.0)[0] == pytest.approx(w[0] / w.sum())


def test_outage_probability_is_the_gaussian_tail(fitted):
    krig, _, (x, y, z, _, _) = fitted[0]
    mean, std = krig.predict(x[:50], y[:50], z[:50], measured=True)
    p = krig.outage_probability(x[:50], y[:50], z[:50], -1.0, measured=True)
    np.testing.assert_allclose(p, ndtr((-1.0 - mean) / std), rtol=1e-12)


def test_volume_and_map_carry_the_layers_and_survive_npz(fitted, tmp_path):
    krig = fitted[0][0]
    qv = krig.to_volume(50.0, [60.0, 20.0], -1.0, extent=(0.0, 300.0, 0.0, 200.0))
    assert qv.shape == (6, 4, 2) and list(qv.altitudes_m) == [20.0, 60.0]
    cx, cy = 25.0 + 50.0 * np.arange(6), 25.0 + 50.0 * np.arange(4)
    gx, gy = np.meshgrid(cx, cy, indexing="ij")
    mean, std = krig.predict(gx, gy, np.full(gx.shape, 60.0))
    np.testing.assert_allclose(qv.mean[:, :, 1], mean)
    np.testing.assert_allclose(qv.std[:, :, 1], std)
    np.testing.assert_allclose(qv.outage_probability[:, :, 1], ndtr((-1.0 - mean) / std))
    qv.save(tmp_path / "v.npz")
    back = QualityVolume.load(tmp_path / "v.npz")
    for name in ("mean", "std", "outage_probability", "outage", "altitudes_m"):
        np.testing.assert_array_equal(getattr(back, name), getattr(qv, name))
    assert back.threshold_db == -1.0 and back.metadata["method"] == "kriging"
    layer = back.layer(1)
    np.testing.assert_array_equal(layer.mean, qv.mean[:, :, 1])
    qm = krig.to_map(60.0, 50.0, -1.0, extent=(0.0, 300.0, 0.0, 200.0))
    np.testing.assert_allclose(qm.mean, mean)
    qm.save(tmp_path / "m.npz")
    again = QualityMap.load(tmp_path / "m.npz")
    for name in ("mean", "std", "outage_probability", "outage"):
        np.testing.assert_array_equal(getattr(again, name), getattr(qm, name))
    assert again.threshold_db == -1.0 and again.is_weighted


def test_at_risk_thresholds_the_quantile():
    rng = np.random.default_rng(3)
    mean, std = rng.normal(0, 4, (5, 4, 2)), rng.uniform(0.5, 3, (5, 4, 2))
    p = ndtr((-3.0 - mean) / std)
    qv = QualityVolume.from_probability(p, 10.0, [30.0, 90.0], mean=mean, std=std, threshold_db=-3.0)
    for q in (0.05, 0.1, 0.5, 0.9):
        risky = qv.at_risk(q)
        # Outage where the q-quantile falls below the threshold, i.e. where P(value < threshold) > q.
        np.testing.assert_array_equal(risky.outage, p > q)
        np.testing.assert_array_equal(qv.layer(1).at_risk(q).outage, (p > q)[:, :, 1])
    assert qv.at_risk(0.1).outage.sum() >= qv.at_risk(0.5).outage.sum()
    with pytest.raises(InvalidInputError, match="strictly between 0 and 1"):
        qv.at_risk(1.0)
    plain = QualityVolume.from_probability(p, 10.0, [30.0, 90.0])
    with pytest.raises(InvalidInputError, match="mean and std"):
        plain.at_risk(0.1)
    with pytest.raises(InvalidMapError, match="both its mean and its std"):
        QualityMap.from_probability(p[:, :, 0], mean=mean[:, :, 0])


def _cells_campaign(seed: int = 7, n: int = 1200):
    """Three cells on two sites, 1 and 2 co-sited (one shared shadowing field), serving rows and a neighbour table."""
    rng = np.random.default_rng(seed)
    x, y, z = rng.uniform(0, 600, n), rng.uniform(0, 600, n), rng.choice([30.0, 90.0], n)
    model = gs.Exponential(dim=3, var=6.0, len_scale=[80.0, 80.0, 40.0])
    shared, own3 = gs.SRF(model, seed=seed)((x, y, z)), gs.SRF(model, seed=seed + 1)((x, y, z))
    mine = [gs.SRF(gs.Exponential(dim=3, var=1.0, len_scale=[80.0, 80.0, 40.0]), seed=seed + 2 + c)((x, y, z))
            for c in range(2)]  # fmt: skip
    d_a, d_b = np.hypot(x - 100.0, y - 300.0) + 20.0, np.hypot(x - 550.0, y - 300.0) + 20.0
    power = np.column_stack([
        -60.0 - 20 * np.log10(d_a) + shared + mine[0],
        -62.0 - 20 * np.log10(d_a) + shared + mine[1],
        -58.0 - 20 * np.log10(d_b) + own3,
    ]) + rng.normal(0.0, 1.0, (n, 3))  # fmt: skip
    pcis = np.array([11, 12, 20])
    serving = power.argmax(axis=1)
    table = pd.DataFrame({"x_m": x, "y_m": y, "alt_m": z, "rsrp_dbm": power[np.arange(n), serving],
                          "pci": pd.array(pcis[serving], dtype="Int64")})  # fmt: skip
    rows, cols = np.nonzero(np.arange(3)[None, :] != serving[:, None])
    neighbours = pd.DataFrame({"row": rows, "pci": pcis[cols], "rsrp_dbm": power[rows, cols]})
    return Measurements(table, neighbours)


@pytest.fixture(scope="module")
def per_cell():
    return learn(_cells_campaign(), "rsrp_dbm", by="pci", seed=4)


def test_per_cell_learns_each_cell_from_serving_rows_and_neighbours(per_cell):
    assert sorted(per_cell.cells) == [11, 12, 20]
    assert all(c.n_samples == 1200 for c in per_cell.cells.values())
    corr = per_cell.cell_correlation
    # Cells 11 and 12 share their shadowing: their errors are correlated, cell 20's far less.
    assert corr[0, 1] > 0.4 and corr[0, 1] > abs(corr[0, 2]) + 0.2
    with pytest.raises(InvalidInputError, match="per cell"):
        per_cell.predict([0.0], [0.0], [30.0])


def test_per_cell_sinr_is_the_joint_monte_carlo(per_cell):
    x, y, z = np.array([320.0, 330.0, 100.0, 500.0]), np.array([300.0, 250.0, 300.0, 300.0]), np.full(4, 30.0)
    noise = -120.0
    mean, std, p = per_cell.sinr(x, y, z, 3.0, noise_dbm=noise, draws=4000)
    mu = np.column_stack([per_cell.cell(c).predict(x, y, z)[0] for c in (11, 12, 20)])
    sd = np.column_stack([per_cell.cell(c).predict(x, y, z)[1] for c in (11, 12, 20)])

    def direct(corr, draws=200_000):
        rng = np.random.default_rng(99)  # an independent stream
        z_ = rng.multivariate_normal(np.zeros(3), corr, size=draws)
        mw = 10 ** ((mu[:, None, :] + sd[:, None, :] * z_[None]) / 10)
        s = mw.max(axis=2)
        sinr_db = 10 * np.log10(s / (mw.sum(axis=2) - s + 10 ** (noise / 10)))
        return sinr_db.mean(axis=1), (sinr_db < 3.0).mean(axis=1)

    joint_mean, joint_p = direct(per_cell.cell_correlation)
    # 4000 draws: a standard error of at most 0.008 on p; 0.03 is four of them.
    np.testing.assert_allclose(p, joint_p, atol=0.03)
    np.testing.assert_allclose(mean, joint_mean, atol=0.15)
    _, independent_p = direct(np.eye(3))
    assert np.abs(joint_p - independent_p).max() > 0.05  # the correlation matters here, and is used
    again = per_cell.sinr(x, y, z, 3.0, noise_dbm=noise, draws=4000)
    np.testing.assert_array_equal(again[2], p)  # seeded


def test_per_cell_volume_is_the_sinr():
    lm = learn(_cells_campaign(n=600), "rsrp_dbm", by="pci", method="knn")
    qv = lm.to_volume(100.0, [30.0], 0.0, extent=(0.0, 600.0, 0.0, 600.0))
    mean, std, p = lm.sinr(50.0 + 100.0 * np.arange(6), np.full(6, 50.0), np.full(6, 30.0), 0.0)
    np.testing.assert_allclose(qv.mean[:, 0, 0], mean)
    np.testing.assert_allclose(qv.outage_probability[:, 0, 0], p)


def test_cells_with_too_few_samples_are_counted_not_learned():
    meas = _cells_campaign(n=400)
    sparse = meas.neighbours[(meas.neighbours["pci"] != 20) | (meas.neighbours["row"] < 10)]
    served = int((meas.table["pci"].to_numpy() == 20).sum())
    listed = int((sparse["pci"] == 20).sum())
    lm = learn(
        Measurements(meas.table, sparse), "rsrp_dbm", by="pci", method="knn", min_cell_samples=served + listed + 1
    )
    assert sorted(lm.cells) == [11, 12] and lm.skipped_cells == {20: served + listed}
    assert "2 cells" in repr(lm)


def test_ground_rows_and_missing_values_are_left_out_and_counted():
    meas, _ = _campaign(0, n=300)
    table = meas.table.copy()
    table["ground"] = np.arange(len(table)) < 20
    table.loc[25:29, "sinr_db"] = np.nan
    lm = learn(Measurements(table), method="knn")
    assert lm.n_samples == 275
    assert lm.dropped == {"on the ground": 20, "without sinr_db or a position": 5}
    assert "275 samples" in repr(lm)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"method": "gp"}, "unknown method 'gp'"),
        ({"trend": "linear"}, "unknown trend 'linear'"),
        ({"trend": "scenario"}, "needs a scenario"),
        ({"by": "cell_id"}, "by 'pci'"),
        ({"model": "Cubic"}, "unknown covariance model 'Cubic'"),
        ({"quantity": "rsrq_db", "by": "pci"}, "each cell's rsrp_dbm"),
    ],
)
def test_bad_options_are_one_sentence(kwargs, message):
    meas, _ = _campaign(0, n=100)
    with pytest.raises(InvalidInputError, match=message):
        learn(meas, **kwargs)


def test_without_gstools_the_error_names_the_extra(monkeypatch):
    meas, _ = _campaign(0, n=100)
    monkeypatch.setitem(sys.modules, "gstools", None)
    with pytest.raises(MissingExtraError, match=r"skyroute\[learn\]"):
        learn(meas)
    assert isinstance(learn(meas, method="knn"), LearnedMap)  # the baseline needs no extra


def test_the_lattice_interpolates_kriging_and_is_exact_outside(fitted):
    krig = fitted[0][0]
    c = krig.covariance
    lattice = krig.on_lattice((c.length_h_m / 8, c.length_v_m / 8), extent=(0.0, 300.0, 0.0, 300.0))
    worst_mean, worst_std = lattice.error(points=500)
    # The latent mean has a cusp at each sample (exponential covariance): an eighth of a length scale keeps the
    # interpolation's largest error to a tenth of the field's standard deviation.
    assert worst_mean < 0.1 * math.sqrt(c.var) and worst_std < 0.1 * math.sqrt(c.var)
    x, y, z = np.array([150.0, 450.0]), np.array([150.0, 150.0]), np.array([60.0, 60.0])
    fast, exact = lattice.predict(x, y, z, measured=True), krig.predict(x, y, z, measured=True)
    np.testing.assert_allclose(fast[0][1], exact[0][1], rtol=1e-12)  # outside the lattice: exact kriging
    assert abs(fast[0][0] - exact[0][0]) < 0.1 * math.sqrt(c.var)
    p = lattice.outage_probability(x, y, z, -1.0, measured=True)
    np.testing.assert_allclose(p, ndtr((-1.0 - fast[0]) / fast[1]), rtol=1e-12)


def test_a_volume_with_damaged_layers_is_refused_naming_the_file(tmp_path):
    mean, std = np.zeros((3, 2, 1)), np.ones((3, 2, 1))
    qv = QualityVolume.from_probability(ndtr(-1.0 - mean), 10.0, [60.0], mean=mean, std=std, threshold_db=-1.0)
    path = tmp_path / "v.npz"
    qv.save(path)
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    for key, bad in (("std", -std), ("mean", np.zeros((2, 2, 1))), ("outage_probability", np.full((3, 2, 1), 1.5))):
        damaged = tmp_path / f"{key}.npz"
        np.savez(damaged, **{**arrays, key: bad})
        with pytest.raises(InvalidMapError, match=str(damaged)):
            QualityVolume.load(damaged)
    alone = tmp_path / "alone.npz"
    np.savez(alone, **{k: v for k, v in arrays.items() if k != "std"})
    with pytest.raises(InvalidMapError, match="both its mean and its std"):
        QualityVolume.load(alone)


def _unresolved_campaign(seed: int, noise_sd: float, micro_sd: float, n: int = 1500):
    """Field `seed` plus white small-scale structure of `micro_sd` (part of the truth), measured with `noise_sd`."""
    rng = np.random.default_rng(200 + seed)
    srf = _field(seed)

    def draw(k):
        x, y, z = rng.uniform(0, 600.0, k), rng.uniform(0, 600.0, k), rng.choice(ALTITUDES, k)
        truth = srf((x, y, z)) + rng.normal(0.0, micro_sd, k)
        return x, y, z, truth, truth + rng.normal(0.0, noise_sd, k)

    x, y, z, _, measured = draw(n)
    return Measurements(pd.DataFrame({"x_m": x, "y_m": y, "alt_m": z, "sinr_db": measured})), draw(1000)


def test_a_known_noise_keeps_the_rest_of_the_nugget_in_the_latent_std():
    # The nugget (noise 1 dB and 2 dB of structure finer than the samples' spacing) is 5 dB^2; only 1 dB^2 of it
    # is the measurement's. Without noise_db the latent std leaves the 4 dB^2 out and under-covers the truth.
    meas, (x, y, z, truth, measured) = _unresolved_campaign(0, noise_sd=1.0, micro_sd=2.0)
    lumped = learn(meas, seed=0)
    known = learn(meas, seed=0, noise_db=1.0)
    assert known.noise_db == 1.0 and "noise sd 1.00" in repr(known)
    nugget = known.covariance.nugget
    assert 3.5 < nugget < 6.5  # the fitted nugget holds both parts
    _, kriging_sd = lumped.predict(x, y, z)
    mean, latent = known.predict(x, y, z)
    _, as_measured = known.predict(x, y, z, measured=True)
    # The two fits start the nugget apart (at 0 and at 1 dB^2) and land within 1e-6 of each other.
    np.testing.assert_allclose(latent**2, kriging_sd**2 + nugget - 1.0, rtol=1e-4)
    np.testing.assert_allclose(as_measured**2, latent**2 + 1.0, rtol=1e-9)

    def cover(sd):
        return float(np.mean(np.abs(truth - mean) <= ndtri(0.95) * sd))

    # 1000 points: a 90 % coverage's standard error is under 0.01; the bands are several of them wide.
    assert cover(kriging_sd) < 0.8
    assert 0.86 < cover(latent) < 0.94
    assert 0.86 < float(np.mean(np.abs(measured - mean) <= ndtri(0.95) * as_measured)) < 0.94
    # The outage probability of the true map uses the latent std.
    p = known.outage_probability(x, y, z, 0.0)
    np.testing.assert_allclose(p, ndtr((0.0 - mean) / latent), atol=1e-12)


def test_a_known_noise_is_the_least_nugget():
    meas, _ = _campaign(0)  # noise 1 dB; stated as 3 dB, the nugget cannot fit below 9 dB^2
    lm = learn(meas, seed=0, noise_db=3.0)
    assert lm.covariance.nugget >= 9.0 - 1e-6
    _, latent = lm.predict([300.0], [300.0], [60.0])
    _, lattice_latent = lm.on_lattice().predict([300.0], [300.0], [60.0])
    assert abs(lattice_latent[0] - latent[0]) < 0.2  # the lattice adds the same share of the nugget


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"noise_db": -1.0}, "noise_db must be 0 dB or more"),
        ({"noise_db": "loud"}, "noise_db must be 0 dB or more"),
        ({"noise_db": 1.0, "method": "knn"}, "noise_db= is kriging's"),
    ],
)
def test_bad_noise_options_are_one_sentence(kwargs, message):
    meas, _ = _campaign(0, n=100)
    with pytest.raises(InvalidInputError, match=message):
        learn(meas, **kwargs)


@pytest.fixture(scope="module")
def scenario_cells():
    """A small campaign over the paper scenario (300 m square, 1 dB shadowing, 1 dB noise) and its per-cell map."""
    from skyroute.experiments.campaign import Shadowing, simulate
    from skyroute.radio import Scenario

    s = Scenario.paper().replace(area={"cells": (30, 30)})
    meas, truth = simulate(
        s, altitudes_m=(60.0,), spacing_m=20.0, noise_db=1.0, seed=3, shadowing=Shadowing(std_db=1.0), neighbours=4
    )
    return s, meas, truth, learn(meas, "rsrp_dbm", by="pci", trend="scenario", scenario=s, noise_db=1.0)


def test_per_cell_scenario_trend_is_each_cells_own_power(scenario_cells):
    from skyroute.experiments.campaign import resource_elements

    s, meas, truth, lm = scenario_cells
    re_db = 10 * math.log10(resource_elements(s.carrier.bandwidth_mhz))
    for pci, cell in lm.cells.items():
        t = cell.trend
        assert t.cells == (pci,)
        # The physics is exact here: the learned correction is the per-resource-element scale; the slope is held.
        assert t.coef[1] == 1.0
        xyz = cell._xyz
        shift = t(*xyz.T) - t.physics(*xyz.T)
        assert abs(float(np.mean(shift)) + re_db) < 1.5
    rest = lm.background.cells
    assert set(rest) | set(lm.cells) == set(range(57)) and not set(rest) & set(lm.cells)


def test_per_cell_scenario_sinr_counts_the_cells_never_logged(scenario_cells):
    _, _, truth, lm = scenario_cells
    x, y, z = truth.points()
    mean, _, _ = lm.sinr(x, y, z, truth.threshold_db)
    bias = float(np.mean(mean - truth.sinr_db.ravel()))
    without = dataclasses.replace(lm, background=None)
    optimistic = float(np.mean(without.sinr(x, y, z, truth.threshold_db)[0] - truth.sinr_db.ravel()))
    assert abs(bias) < 1.0
    assert optimistic > bias + 1.0  # left out, the cells nobody logged would not interfere at all


def test_per_cell_scenario_trend_refuses_pcis_outside_the_network(scenario_cells):
    s, meas, _, _ = scenario_cells
    table = meas.table.copy()
    table["pci"] = table["pci"] + 100
    with pytest.raises(InvalidInputError, match="PCI 1.. is not a cell of the scenario's network"):
        learn(Measurements(table, None), "rsrp_dbm", by="pci", trend="scenario", scenario=s)


def test_kriging_settings_are_one_object_or_flat_keywords_never_both():
    meas, _ = _campaign(0, n=300)
    from skyroute.learn import Kriging

    flat = learn(meas, seed=0, noise_db=1.5, length_scales_m=(60.0, 30.0))
    bundled = learn(meas, seed=0, kriging=Kriging(noise_db=1.5, length_scales_m=(60.0, 30.0)))
    assert flat.covariance == bundled.covariance and bundled.noise_db == 1.5
    with pytest.raises(InvalidInputError, match="noise_db given both as a keyword and in kriging="):
        learn(meas, noise_db=1.0, kriging=Kriging(model="Gaussian"))
    with pytest.raises(InvalidInputError, match="kriging= takes a skyroute.learn.Kriging"):
        learn(meas, kriging={"noise_db": 1.0})
