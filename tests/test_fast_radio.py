"""The float32 radio kernel (skyroute.radio._fast) against the float64 kernel and the NumPy oracle."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy_radio import sinr_map_numpy

from skyroute.radio import Scenario, compute
from skyroute.radio import _fast as fast
from skyroute.radio._kernel import _into_central_cluster
from skyroute.radio.layout import hex19_sites, wrap_shifts
from skyroute.radio.radiomap import prepare

TOL_DB = fast.FAST_TOLERANCE_DB


def _af_direct(cos_theta, elements, spacing, etilt_deg):
    """|sum_m w_m exp(j 2 pi (m - 1) d_V cos(theta))|^2 with the weights of TR 38.901 section 7.3."""
    k = np.arange(elements)
    w = np.exp(-2j * np.pi * k * spacing * np.cos(np.radians(90.0 + etilt_deg))) / np.sqrt(elements)
    return np.abs(np.exp(2j * np.pi * k[None, :] * spacing * cos_theta[:, None]) @ w) ** 2


def _table_lookup(tab, c):
    """The kernel's read of the table: linear interpolation on the grid ``linspace(-1, 1, size)``."""
    u = (c + 1.0) * (tab.size - 1) / 2.0
    k = np.minimum(u.astype(np.int64), tab.size - 2)
    w = u - k
    return tab[k] + w * (tab[k + 1].astype(float) - tab[k])


@pytest.mark.parametrize(
    ("elements", "spacing", "etilt"), [(10, 0.5, 12.0), (8, 0.8, 3.0), (4, 0.5, -5.0), (16, 0.7, 0.0)]
)
def test_column_table_agrees_with_the_weighted_sum(elements, spacing, etilt):
    tab = fast.column_table(elements, spacing, math.cos(math.radians(90.0 + etilt)))
    c = np.random.default_rng(elements).uniform(-1.0, 1.0, 400_000)
    exact = _af_direct(c, elements, spacing, etilt)
    got = _table_lookup(tab, c)
    # Everywhere, nulls included: linear interpolation with the peak's curvature (the largest), and float32 storage.
    h = 2.0 / (tab.size - 1)
    curvature = (math.pi * spacing) ** 2 * 2 * elements * (elements**2 - 1) / 3
    assert np.max(np.abs(got - exact)) < h**2 / 8 * curvature + 1.2e-7 * elements
    strong = exact > 1e-3 * elements  # within 30 dB of the peak: the stated bound in dB
    assert np.max(np.abs(10 * np.log10(got[strong] / exact[strong]))) < TOL_DB


def test_arithmetic_helpers_are_accurate():
    rng = np.random.default_rng(3)
    y = rng.normal(size=200_000).astype(np.float32) * rng.choice([1e-3, 1.0, 1e3], 200_000).astype(np.float32)
    x = rng.normal(size=200_000).astype(np.float32)
    got = np.array([fast._atan2_rad(a, b) for a, b in zip(y[:5000], x[:5000], strict=True)])
    assert np.max(np.abs(got - np.arctan2(y[:5000].astype(float), x[:5000]))) < 1e-6
    v = rng.uniform(-30.0, 30.0, 100_000).astype(np.float32)
    v = 10.0 ** v.astype(float)
    vf = v.astype(np.float32)
    out = np.empty_like(vf)
    fast._ln_into(vf, out, np.empty(vf.size, np.int32), np.empty_like(vf))
    assert np.max(np.abs(out - np.log(vf.astype(float)))) < 1e-5  # absolute, ln up to 69
    e = rng.uniform(-120.0, 120.0, 100_000).astype(np.float32)
    parts = [fast._exp2_parts(v) for v in e[:20_000]]
    out = np.array([f * np.array(b, dtype=np.int32).view(np.float32) for f, b in parts], dtype=float)
    assert np.max(np.abs(out / np.exp2(e[:20_000].astype(float)) - 1.0)) < 1e-6


@pytest.mark.parametrize("wrap", [True, False])
def test_candidate_copies_hold_every_nearest_copy(wrap):
    isd = 500.0
    sites = hex19_sites(isd)
    shifts = wrap_shifts(isd, wrap)
    cand = fast._candidate_copies(sites, shifts)
    if wrap:
        assert cand[0] == [0] and max(len(k) for k in cand) < 7  # something is pruned
    rng = np.random.default_rng(1)
    pts = rng.uniform(-6000, 6000, (3000, 2))
    for p in pts:
        q = np.array(_into_central_cluster(p[0], p[1], shifts))
        for s in range(sites.shape[0]):
            d2 = (((sites[s] + shifts) - q) ** 2).sum(axis=1)
            assert int(np.argmin(d2)) in cand[s]


def test_row_reduction_into_the_central_cluster_is_the_float64_kernels_bit_for_bit():
    isd = 500.0
    shifts = wrap_shifts(isd, True)
    padded = np.zeros((fast._MAX_SHIFTS, 2))
    padded[: shifts.shape[0]] = shifts
    rng = np.random.default_rng(7)
    for px in [0.0, -9995.0, 433.0127, 12_345.6, *rng.uniform(-30_000.0, 30_000.0, 6)]:
        # far points (several greedy steps), a grid of 10 m and hexagon boundaries (the sites' own lattice)
        y = np.concatenate([rng.uniform(-30_000.0, 30_000.0, 700), np.arange(-10_000.0, 10_000.0, 10.0)])
        y = np.concatenate([y, shifts[:, 1], 0.5 * shifts[:, 1]])
        qx, qy = np.empty(y.size), np.empty(y.size)
        fast._into_cluster_row(px, y, padded, qx, qy)
        ref = np.array([_into_central_cluster(px, v, shifts) for v in y])
        assert np.array_equal(qx, ref[:, 0]) and np.array_equal(qy, ref[:, 1])


@pytest.mark.parametrize("n_copies", [1, 2, 3, 4, 5, 7])
def test_nearest_copy_search_takes_the_float64_kernels_copy(n_copies):
    """Each branch of the search (one copy, the unrolled one padded to four, the general loop) against argmin."""
    isd = 500.0
    shifts = wrap_shifts(isd, True)
    rng = np.random.default_rng(n_copies)
    copies = shifts[np.sort(rng.choice(7, n_copies, replace=False))]
    site = hex19_sites(isd)[5]
    q = rng.uniform(-2000.0, 2000.0, (5000, 2))
    # exact ties: points on the bisector of two copies (mirror images through the site's x axis)
    q[:200, 1] = site[1] + 0.5 * (copies[0, 1] + copies[-1, 1])
    dx, dy = np.empty(q.shape[0], np.float32), np.empty(q.shape[0], np.float32)
    fast._nearest(q[:, 0].copy(), q[:, 1].copy(), site[0], site[1], copies, dx, dy)
    ex = q[:, 0, None] - site[0] - copies[None, :, 0]
    ey = q[:, 1, None] - site[1] - copies[None, :, 1]
    k = np.argmin(ex * ex + ey * ey, axis=1)  # the first of equals, as the kernels
    rows = np.arange(q.shape[0])
    assert np.array_equal(dx, ex[rows, k].astype(np.float32)) and np.array_equal(dy, ey[rows, k].astype(np.float32))


ORACLE_ANTENNAS = [
    {"model": "38.901-column"},
    {"model": "38.901-element"},
    {"model": "3gpp-extended"},
    {"model": "3gpp-extended", "sll_upper_db": -25.0, "combine": "capped", "cap_db": 28.0},
]


@pytest.mark.parametrize("antenna", ORACLE_ANTENNAS, ids=["column", "element", "extended", "extended-capped"])
def test_fast_kernel_agrees_with_the_numpy_implementation(antenna):
    s = Scenario.paper().replace(
        area={"cells": (23, 17), "origin_m": (-800.0, 100.0), "resolution_m": 25.0}, antenna=antenna
    )
    assert prepare(s).kernel == "fast"
    m = compute(s)
    ref, serving = sinr_map_numpy(s)
    assert np.max(np.abs(m.sinr_db - ref)) < TOL_DB
    assert np.array_equal(m.serving_cell, serving)


def _random_oracle_scenario(seed):
    """A scenario in the NumPy oracle's reach (UMa-AV, LOS, no shadowing or mechanical tilt), drawn from `seed`."""
    rng = np.random.default_rng(100 + seed)
    model = ["38.901-column", "38.901-element", "3gpp-extended"][seed % 3]
    antenna: dict = {"model": model}
    if model == "38.901-column":
        antenna |= {
            "elements": int(rng.integers(2, 17)),
            "spacing_wavelengths": float(rng.uniform(0.4, 0.9)),
            "electrical_tilt_deg": float(rng.uniform(-5.0, 20.0)),
        }
    elif model == "3gpp-extended":
        antenna |= {
            "g_max_dbi": float(rng.uniform(8.0, 20.0)),
            "phi_3db_deg": float(rng.uniform(30.0, 90.0)),
            "theta_3db_deg": float(rng.uniform(4.0, 20.0)),
            "electrical_tilt_deg": float(rng.uniform(0.0, 15.0)),
            "sll_upper_db": float(rng.uniform(-30.0, -12.0)),
            "sll_lower_db": float(rng.uniform(-30.0, -12.0)),
            "combine": ["additive", "capped"][int(rng.integers(2))],
            "cap_db": float(rng.uniform(20.0, 35.0)),
        }
    isd = float(rng.uniform(300.0, 900.0))
    res = float(rng.uniform(5.0, 60.0))
    n, m = (int(v) for v in rng.integers(9, 40, 2))
    origin = rng.uniform(-3 * isd, 2 * isd, 2)
    return Scenario.paper().replace(
        network={"isd_m": isd, "wrap_around": bool(rng.integers(2)), "bs_height_m": float(rng.uniform(10.0, 40.0))},
        antenna=antenna,
        ue={"altitude_m": float(rng.uniform(30.0, 300.0))},
        area={"cells": (n, m), "origin_m": tuple(float(v) for v in origin), "resolution_m": res},
        propagation={"interference_load": float(rng.uniform(0.2, 1.0))},
    )


def _near_tie(powers_mw):
    """Points whose two strongest cells are within the tolerance of each other (either may serve)."""
    top = np.sort(powers_mw, axis=1)[:, -2:]
    return 10 * np.log10(top[:, 1] / top[:, 0]) < 2 * TOL_DB


def _check_against(m, ref_sinr, ref_serving, exact_inputs):
    assert np.max(np.abs(m.sinr_db - ref_sinr)) < TOL_DB
    threshold = m.scenario.quality.threshold_db
    clear = np.abs(ref_sinr - threshold) > 1e-3
    assert np.array_equal((m.sinr_db < threshold)[clear], (ref_sinr < threshold)[clear])
    differ = np.argwhere(m.serving_cell != ref_serving)
    if differ.size:
        p, _ = exact_inputs.powers(differ)
        assert _near_tie(p).all()


@pytest.mark.parametrize("seed", range(10))
def test_fast_kernel_on_random_scenarios_agrees_with_the_numpy_implementation(seed):
    s = _random_oracle_scenario(seed)
    inputs = prepare(s)
    assert inputs.kernel == "fast"
    m = compute(s)
    ref, serving = sinr_map_numpy(s)
    _check_against(m, ref, serving, prepare(s, exact=True))


def _random_any_scenario(seed):
    """Any scenario the fast kernel covers: path-loss model, antenna, shadowing, heights, wrap-around."""
    rng = np.random.default_rng(200 + seed)
    s = _random_oracle_scenario(seed)
    pl = ["UMa-AV", "UMi-AV", "RMa-AV"][seed % 3]
    model = ["isotropic", "36.814-3d", "38.901-column", "3gpp-extended", "38.901-element"][seed % 5]
    antenna = {"model": model}
    if model == "36.814-3d":
        antenna["electrical_tilt_deg"] = float(rng.uniform(0.0, 15.0))
    return s.replace(
        antenna=antenna,
        propagation={"pathloss_model": pl, "shadow_fading": bool(seed % 2), "seed": seed},
        ue={"altitude_m": float(rng.uniform(40.0, 300.0))},
    )


@pytest.mark.parametrize("seed", range(10))
def test_fast_kernel_on_random_scenarios_agrees_with_the_float64_kernel(seed):
    s = _random_any_scenario(seed)
    assert prepare(s).kernel == "fast"
    exact = prepare(s, exact=True)
    ref = compute(s, exact=True)
    m = compute(s)
    _check_against(m, ref.sinr_db, ref.serving_cell, exact)
    assert np.max(np.abs(m.rsrp_dbm - ref.rsrp_dbm)) < TOL_DB


@pytest.mark.parametrize(
    "change",
    [
        {"propagation": {"los": "probabilistic"}},
        {"ue": {"altitude_m": 15.0}},  # the terrestrial formulas
        {"antenna": {"mechanical_tilt_deg": 4.0}},
    ],
    ids=["probabilistic-los", "terrestrial", "mechanical-tilt"],
)
def test_scenarios_beyond_the_fast_kernel_run_in_the_float64_kernel(change):
    s = Scenario.paper().replace(area={"cells": (5, 4)}, **change)
    assert prepare(s).kernel == "exact"
    assert prepare(Scenario.paper()).kernel == "fast"
    assert prepare(Scenario.paper(), exact=True).kernel == "exact"


def test_path_loss_lines_are_read_off_the_formulas():
    from skyroute.radio import pathloss as pl

    for code in (pl.UMA_AV, pl.UMI_AV, pl.RMA_AV):
        a1, b1, a2, b2 = fast._lines(code, 120.0, 25.0, 2.0)
        for d in (50.0, 300.0, 4000.0):
            lg = math.log10(d)
            assert max(a1 + b1 * lg, a2 + b2 * lg) == pytest.approx(pl.pathloss_db(code, True, d, d, 120.0, 25.0, 2.0))


def test_map_threads_and_exact_options(capsys, tmp_path):
    import numba
    from conftest import run_cli

    toml = tmp_path / "s.toml"
    toml.write_text("[area]\ncells = [14, 11]\n[network]\nwrap_around = true\n")
    code, _, err = run_cli(capsys, "map", "--scenario", toml, "--out", tmp_path / "a.npz", "--threads", "1")
    assert code == 0, err
    assert numba.get_num_threads() == 1
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    code, _, err = run_cli(capsys, "map", "--scenario", toml, "--out", tmp_path / "b.npz")
    assert code == 0, err
    code, _, err = run_cli(capsys, "map", "--scenario", toml, "--out", tmp_path / "c.npz", "--exact")
    assert code == 0, err
    a, b, c = (np.load(tmp_path / f"{k}.npz")["sinr_db"] for k in "abc")
    assert np.array_equal(a, b)  # the threads share the rows, not the values
    assert 0 < np.max(np.abs(a - c)) < TOL_DB  # the float32 kernel by default, the float64 one with --exact
    code, _, err = run_cli(capsys, "map", "--scenario", toml, "--out", tmp_path / "d.npz", "--threads", "0")
    assert code == 1 and "--threads 0: choose 1 to" in err and "Traceback" not in err
    assert not (tmp_path / "d.npz").exists()
