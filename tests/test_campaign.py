"""Simulated measurement campaigns: the rows sample the truth they return, seeded, and read back as logs."""

import math

import numpy as np
import pytest
from conftest import run_cli as run

from skyroute.errors import InvalidInputError
from skyroute.experiments.campaign import Shadowing, perturbed, resource_elements, simulate, track, write_logs
from skyroute.radio import Scenario, compute
from skyroute.radio.sites import network_cells, read_sites

pytest.importorskip("pandas")

#: A small piece of the paper's area: 20 x 20 cells of 10 m.
SMALL = Scenario.paper().replace(area={"origin_m": (900.0, -1000.0), "cells": (20, 20)})


@pytest.fixture(scope="module")
def quiet_campaign():
    """No measurement noise: each row is its cell's true value."""
    return simulate(SMALL, altitudes_m=(30.0, 60.0), spacing_m=40.0, noise_db=0.0, seed=3)


def test_rows_without_noise_are_the_true_map_at_their_cells(quiet_campaign):
    meas, truth = quiet_campaign
    t = meas.table
    x, y, a = (t[c].to_numpy(float) for c in ("x_m", "y_m", "alt_m"))
    np.testing.assert_array_equal(t["sinr_db"].to_numpy(float), truth.at(x, y, a))
    np.testing.assert_array_equal(t["rsrp_dbm"].to_numpy(float), truth.at(x, y, a, "rsrp_dbm"))
    # The true map is the scenario's own, with its stated shadow fading on and the campaign's seed.
    on = {"shadow_fading": True, "shadow_decorrelation_m": 50.0, "shadow_std_db": 6.0, "seed": 3,
          "shadow_vertical_decorrelation_m": 50.0}  # fmt: skip
    rm = compute(SMALL.replace(propagation=on), altitude_m=60.0)
    np.testing.assert_allclose(truth.sinr_db[:, :, 1], rm.sinr_db)
    assert truth.scenario.propagation == SMALL.replace(propagation=on).propagation
    assert not np.allclose(rm.sinr_db, compute(SMALL, altitude_m=60.0).sinr_db, atol=0.5)
    # RSRP is the serving cell's power per resource element: the bandwidth's less 10 log10(1200) at 20 MHz.
    np.testing.assert_allclose(truth.rsrp_dbm[:, :, 1], rm.rsrp_dbm - 10 * math.log10(1200))
    assert resource_elements(20.0) == 1200
    assert truth.shadow_std_db == {30.0: 6.0, 60.0: 6.0}


def test_shadowing_left_to_the_model_is_tr_36777s():
    _, truth = simulate(SMALL, altitudes_m=(60.0,), spacing_m=40.0, seed=3, shadowing=Shadowing(None), neighbours=0)
    assert truth.shadow_std_db[60.0] == pytest.approx(4.64 * math.exp(-0.0066 * 60.0))  # TR 36.777 Table B-3, LOS
    assert truth.scenario.propagation.shadow_std_db is None


@pytest.mark.parametrize("exact", [False, True])
def test_stated_shadowing_moves_each_cells_power_by_sigma_times_its_unit_field(exact):
    """Each cell's received power with shadowing is the plain one less sigma times its site's unit field (dB)."""
    from skyroute.radio.radiomap import prepare
    from skyroute.radio.shadowing import unit_fields

    on = SMALL.replace(propagation={"shadow_fading": True, "shadow_std_db": 6.0, "shadow_decorrelation_m": 50.0,
                                    "shadow_vertical_decorrelation_m": 40.0, "seed": 5})  # fmt: skip
    cells = np.array([(i, j) for i in range(0, 20, 3) for j in range(0, 20, 4)])
    shadow_mw, _ = prepare(on, altitude_m=65.0, exact=exact).powers(cells)
    plain_mw, _ = prepare(SMALL, altitude_m=65.0, exact=exact).powers(cells)
    unit = unit_fields(19, (20, 20), 10.0, 50.0, 5, altitude_m=65.0, vertical_decorrelation_m=40.0)
    site = network_cells(SMALL).site_of_cell()
    expected = -6.0 * unit[site][:, cells[:, 0], cells[:, 1]].T
    np.testing.assert_allclose(10 * np.log10(shadow_mw / plain_mw), expected, atol=1e-3)


def test_shadow_fields_decorrelate_with_height_as_stated():
    """Across many seeded fields, two heights correlate as exp(-dz / d_v), nodes and between them."""
    from skyroute.radio.shadowing import unit_fields

    heights = (0.0, 20.0, 25.0, 60.0, 100.0)
    f = [
        unit_fields(400, (6, 6), 10.0, 30.0, 11, altitude_m=h, vertical_decorrelation_m=50.0)[:, 0, 0] for h in heights
    ]
    expected = np.exp(-np.abs(np.subtract.outer(heights, heights)) / 50.0)
    # 400 independent fields: a correlation's standard error is at most 0.05; the seed is fixed.
    np.testing.assert_allclose(np.corrcoef(f), expected, atol=0.12)
    assert np.allclose(np.std(f, axis=1), 1.0, atol=0.1)
    flat = [unit_fields(3, (6, 6), 10.0, 30.0, 11, altitude_m=h) for h in heights]
    assert all((g == flat[0]).all() for g in flat)  # no vertical decorrelation: one field at every height


def test_rsrq_and_neighbours_obey_the_serving_cell(quiet_campaign):
    meas, _ = quiet_campaign
    t = meas.table
    # RSRQ = N_RB RSRP / RSSI and the RSSI holds the serving cell's whole power: at most -10 log10(12) dB.
    assert (t["rsrq_db"].to_numpy(float) <= -10 * math.log10(12) + 1e-9).all()
    nb = meas.neighbours
    assert nb is not None and len(nb) == 6 * len(t)
    serving = t["rsrp_dbm"].to_numpy(float)[nb["row"].to_numpy()]
    assert (nb["rsrp_dbm"].to_numpy(float) <= serving + 1e-9).all()
    assert (nb["pci"].to_numpy(int) != t["pci"].to_numpy(int)[nb["row"].to_numpy()]).all()


def test_noise_has_the_stated_spread_and_the_seed_repeats():
    a, truth = simulate(SMALL, altitudes_m=(60.0,), spacing_m=20.0, noise_db=2.0, seed=1, neighbours=0)
    b, _ = simulate(SMALL, altitudes_m=(60.0,), spacing_m=20.0, noise_db=2.0, seed=1, neighbours=0)
    c, _ = simulate(SMALL, altitudes_m=(60.0,), spacing_m=20.0, noise_db=2.0, seed=2, neighbours=0)
    assert a.table.equals(b.table)
    assert not np.allclose(a.values("sinr_db"), c.values("sinr_db"))
    t = a.table
    err = t["sinr_db"].to_numpy(float) - truth.at(t["x_m"], t["y_m"], t["alt_m"])
    assert len(err) == 200 and 1.7 < err.std() < 2.3 and abs(err.mean()) < 0.3
    assert a.neighbours is None


def test_lawnmower_lines_are_spacing_apart_and_random_tracks_stay_inside():
    pts = track(SMALL, "lawnmower", spacing_m=50.0, sample_every_m=20.0)
    ys = np.unique(pts[:, 1])
    np.testing.assert_allclose(ys, -1000.0 + np.array([25.0, 75.0, 125.0, 175.0]))
    assert len(pts) == 4 * 10 and pts[0, 0] < pts[9, 0] and pts[10, 0] > pts[19, 0]  # a serpentine
    rnd = track(SMALL, "random", spacing_m=50.0, seed=4)
    assert ((rnd[:, 0] >= 900.0) & (rnd[:, 0] <= 1100.0) & (rnd[:, 1] >= -1000.0) & (rnd[:, 1] <= -800.0)).all()
    np.testing.assert_array_equal(rnd, track(SMALL, "random", spacing_m=50.0, seed=4))
    with pytest.raises(InvalidInputError, match="lawnmower"):
        track(SMALL, "zigzag")


def test_logs_read_back_as_measurements(tmp_path, quiet_campaign):
    from skyroute.measurements import read

    meas, _ = quiet_campaign
    paths = write_logs(meas, tmp_path)
    assert [p.name for p in paths] == ["30m.csv", "60m.csv"]
    back = read(tmp_path)
    assert len(back) == len(meas)
    np.testing.assert_allclose(np.sort(back.values("sinr_db")), np.sort(meas.values("sinr_db")))
    assert back.neighbours is not None and len(back.neighbours) == len(meas.neighbours)


def test_drive_test_logs_read_back_with_their_altitude_from_the_name(tmp_path):
    from skyroute.measurements import read

    s = SMALL.replace(area={"anchor": (48.1, 11.5)})
    meas, _ = simulate(s, altitudes_m=(60.0,), spacing_m=50.0, noise_db=0.0, seed=0, neighbours=2)
    (path,) = write_logs(meas, tmp_path, "drive-test")
    back = read(path, alt_from_name=True)
    assert len(back) == len(meas) and np.allclose(back.values("alt_m"), 60.0)
    np.testing.assert_allclose(back.values("sinr_db"), meas.values("sinr_db"), atol=0.05)
    with pytest.raises(InvalidInputError, match="anchor or crs"):
        write_logs(simulate(SMALL, altitudes_m=(60.0,), spacing_m=50.0)[0], tmp_path / "b", "drive-test")


def test_perturbed_scenario_moves_powers_and_tilts_within_bounds(tmp_path):
    s = perturbed(SMALL, tmp_path / "sites.csv", power_db=3.0, tilt_deg=2.0, seed=0)
    base, moved = network_cells(SMALL), read_sites(tmp_path / "sites.csv")
    dp = moved.tx_power_dbm - base.tx_power_dbm
    dt = moved.electrical_tilt_deg - base.electrical_tilt_deg
    assert np.abs(dp).max() <= 3.0 and np.abs(dt).max() <= 2.0 and np.abs(dp).max() > 1.0
    site = base.site_of_cell()
    assert all(np.ptp(dp[site == k]) < 1e-9 for k in range(len(base.site_names)))  # one power shift a site
    assert s.network.layout == "sites" and not s.propagation.shadow_fading


def test_campaign_command_writes_logs_and_the_truth(capsys, tmp_path):
    from skyroute import QualityVolume

    scen = tmp_path / "small.toml"
    scen.write_text("[area]\norigin_m = [900.0, -1000.0]\ncells = [20, 20]\n")
    code, out, err = run(capsys, "campaign", "--scenario", scen, "--altitudes", "30,60", "--spacing-m", "50",
                         "--out", tmp_path / "logs")  # fmt: skip
    assert code == 0, err
    assert "160 rows at 2 altitudes" in out and "decorrelation 50 m" in out
    qv = QualityVolume.load(tmp_path / "logs" / "truth.npz")
    assert qv.shape == (20, 20, 2) and (tmp_path / "logs" / "60m.csv").is_file()
    stated = ("--shadow-db", "4", "--vertical-decorrelation-m", "30")
    code, out, err = run(capsys, "campaign", "--scenario", scen, "--altitudes", "30,60", "--spacing-m", "50",
                         *stated, "--out", tmp_path / "logs4")  # fmt: skip
    assert code == 0, err
    assert "shadow fading 30 m 4.0 dB, 60 m 4.0 dB, decorrelation 50 m across, 30 m in height" in out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--altitudes", "20,x"), "--altitudes takes metres"),
        (("--altitudes", "20,20"), "different altitudes"),
        (("--pattern", "zigzag"), "--pattern is one of lawnmower, random"),
        (("--noise-db", "-1"), "measurement noise must be 0 dB or more"),
        (("--spacing-m", "0"), "spacing must be a positive"),
        (("--layout", "drive-test"), "give the scenario [area] anchor"),
        (("--layout", "kml"), "--layout is one of tidy, drive-test"),
        (("--shadow-db", "-1"), "standard deviation must be 0 to 30 dB"),
        (("--vertical-decorrelation-m", "0"), "vertical decorrelation must be 0 to 10 000 m"),
    ],
)
def test_campaign_command_refuses_bad_input_in_one_sentence(capsys, tmp_path, args, message):
    code, _, err = run(capsys, "campaign", "--scenario", "paper", "--out", tmp_path / "logs", *args)
    assert code == 1 and message in err and "Traceback" not in err
    assert not (tmp_path / "logs").exists() or not any((tmp_path / "logs").iterdir())
