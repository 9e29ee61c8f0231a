"""Kriging each cell's residual in units of its link's shadowing sd (``learn(..., scaled_residuals=True)``).

The oracle is the kriging equations written out in NumPy on a tiny case
(every sample a neighbour, so the local system is the global one), with the
shadowing's sd taken from TR 36.777 Table B-3 as stated there and the LOS
state from the radio kernel at the map's cells: nothing of the learner's
own scaling code.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from skyroute.errors import InvalidInputError
from skyroute.learn import learn
from skyroute.measurements import Measurements
from skyroute.radio import Scenario, prepare

LAYERS_M = (60.0, 90.0)
N_SAMPLES = 40  # a layer


def _table_b3_uma_av(los: np.ndarray, h_m: float) -> np.ndarray:
    """TR 36.777 Table B-3, UMa-AV above 22.5 m: 4.64 exp(-0.0066 h) dB in LOS, 6 dB in NLOS."""
    return np.where(los, 4.64 * math.exp(-0.0066 * h_m), 6.0)


@pytest.fixture(scope="module")
def case():
    """The ``skymap`` scenario's site 0; seeded samples at the map's cells on two layers, with LOS and NLOS links."""
    sc = Scenario.packaged("skymap")
    rng = np.random.default_rng(7)
    rows, sigma = [], []
    for h in LAYERS_M:
        ij = rng.choice(61, size=(N_SAMPLES, 2))
        mw, los = prepare(sc, altitude_m=h).powers(ij)
        sd = _table_b3_uma_av(los[:, 0], h)
        # Cell centres: x = -5 + (i + 0.5) 10 m (the scenario's area).
        x, y = 10.0 * ij[:, 0], 10.0 * ij[:, 1]
        value = 10 * np.log10(mw[:, 0]) + 1.5 + sd * rng.standard_normal(N_SAMPLES) + rng.normal(0, 1.0, N_SAMPLES)
        rows.append(pd.DataFrame({"x_m": x, "y_m": y, "alt_m": h, "pci": 0, "rsrp_dbm": value}))
        sigma.append(sd)
    table = pd.concat(rows, ignore_index=True)
    sigma = np.concatenate(sigma)
    assert (sigma == 6.0).any() and (sigma < 6.0).any()  # both LOS states, or the scaling is a constant
    kw = {"by": "pci", "trend": "scenario", "scenario": sc, "model": "Exponential", "neighbours": len(table)}
    scaled = learn(Measurements(table), "rsrp_dbm", scaled_residuals=True, **kw).cell(0)
    plain = learn(Measurements(table), "rsrp_dbm", **kw).cell(0)
    return sc, table, sigma, scaled, plain


def _reference(lm, table, sigma, x0, y0, z0, sigma0, nugget_db=None):
    """Simple kriging of r_i / sigma_i with nugget nugget_db / sigma_i^2, then sigma0 u_hat and sigma0 sd_u.

    `nugget_db` (dB^2) defaults to the one whose mean over `table`'s samples is the fitted scaled nugget.
    """
    c = lm.covariance
    xyz = table[["x_m", "y_m", "alt_m"]].to_numpy(float)
    scale = np.array([c.length_h_m, c.length_h_m, c.length_v_m])
    u = (table["rsrp_dbm"].to_numpy(float) - lm.trend(*xyz.T)) / sigma
    nugget_db = c.nugget / np.mean(1.0 / sigma**2) if nugget_db is None else nugget_db
    h = np.sqrt((((xyz[:, None, :] - xyz[None, :, :]) / scale) ** 2).sum(axis=2))
    cov = c.var * np.exp(-h) + np.diag(nugget_db / sigma**2)
    q = np.column_stack([x0, y0, z0])
    k = c.var * np.exp(-np.sqrt((((q[:, None, :] - xyz[None, :, :]) / scale) ** 2).sum(axis=2)))
    w = np.linalg.solve(cov, k.T)  # one column a query
    mean = lm.trend(x0, y0, z0) + sigma0 * (w.T @ u)
    var = sigma0**2 * (c.var - np.einsum("qi,iq->q", k, w))
    return mean, np.sqrt(np.maximum(var, 0.0)), nugget_db


def test_scaled_kriging_is_the_kriging_equations_of_the_scaled_residuals(case):
    sc, table, sigma, lm, _ = case
    rng = np.random.default_rng(11)
    h = LAYERS_M[1]
    ij = rng.choice(61, size=(25, 2))
    _, los = prepare(sc, altitude_m=h).powers(ij)
    sigma0 = _table_b3_uma_av(los[:, 0], h)
    x0, y0, z0 = 10.0 * ij[:, 0], 10.0 * ij[:, 1], np.full(len(ij), h)
    mean, std = lm.predict(x0, y0, z0)
    ref_mean, ref_std, nugget_db = _reference(lm, table, sigma, x0, y0, z0, sigma0)
    np.testing.assert_allclose(lm.trend.shadow_std(x0, y0, z0), sigma0, rtol=1e-12)
    np.testing.assert_allclose(mean, ref_mean, rtol=0, atol=1e-6)
    np.testing.assert_allclose(std, ref_std, rtol=0, atol=1e-6)
    # A measured value adds the nugget in dB^2, the same at every point.
    assert lm.nugget_db == pytest.approx(nugget_db, rel=1e-12)
    _, std_measured = lm.predict(x0, y0, z0, measured=True)
    np.testing.assert_allclose(std_measured, np.sqrt(ref_std**2 + nugget_db), rtol=0, atol=1e-6)


def test_scaled_kriging_differs_from_plain_kriging_where_los_and_nlos_mix(case):
    _, table, _, scaled, plain = case
    x, y, z = (table[c].to_numpy(float) + d for c, d in (("x_m", 20.0), ("y_m", 20.0), ("alt_m", 0.0)))
    s_mean, s_std = scaled.predict(x, y, z)
    p_mean, p_std = plain.predict(x, y, z)
    assert np.abs(s_std - p_std).max() > 0.1
    assert np.abs(s_mean - p_mean).max() > 0.01


def test_scaled_loo_residuals_are_in_db(case):
    _, table, sigma, lm, _ = case
    loo = lm.loo_residuals()
    # Sample 0 left out: the reference's prediction from the others at its place, in dB.
    rest = table.iloc[1:].reset_index(drop=True)
    x0, y0, z0 = (table[c].to_numpy(float)[:1] for c in ("x_m", "y_m", "alt_m"))
    ref_mean, _, _ = _reference(lm, rest, sigma[1:], x0, y0, z0, sigma[:1], nugget_db=lm.nugget_db)
    assert loo[0] == pytest.approx(table["rsrp_dbm"].iloc[0] - ref_mean[0], abs=1e-6)


@pytest.mark.parametrize(
    "kwargs",
    [{"trend": "altitude", "by": "pci"}, {"trend": "scenario"}, {"method": "knn", "trend": "scenario", "by": "pci"}],
)
def test_scaled_residuals_need_the_scenario_trend_by_cell(case, kwargs):
    sc, table, _, _, _ = case
    with pytest.raises(InvalidInputError, match="scaled_residuals=True .* needs method='kriging'"):
        learn(Measurements(table), "rsrp_dbm", scenario=sc, scaled_residuals=True, **kwargs)
