"""A map file through the command line: one loader, every map option, on a map and on a volume."""

import json

import numpy as np
import pytest
from conftest import run_cli as run
from scipy.special import ndtr

from skyroute import QualityMap, QualityVolume


@pytest.fixture
def zero_threshold_map(tmp_path):
    """6 x 1 cells of 10 m, SINR 1 dB but one cell at -1 dB, saved with threshold 0 dB: one outage cell."""
    sinr = np.ones((6, 1))
    sinr[3, 0] = -1.0
    path = tmp_path / "zero.npz"
    QualityMap.from_sinr(sinr, resolution_m=10.0, threshold_db=0.0).save(path)
    return path


@pytest.fixture
def volume_file(tmp_path):
    """A volume of 6 x 5 cells at 30 and 60 m: an outage wall at i = 3 on both layers, SINR 5 dB elsewhere."""
    sinr = np.full((6, 5, 2), 5.0)
    sinr[3, :, :] = -10.0
    path = tmp_path / "v.npz"
    QualityVolume.from_sinr(sinr, 10.0, [30.0, 60.0]).save(path)
    return path


def _plan_json(capsys, tmp_path, *args):
    out = tmp_path / "t.json"
    code, _, err = run(capsys, "plan", *args, "--json", out)
    assert code == 0, err
    return json.loads(out.read_text())


def test_sigma_db_keeps_a_maps_zero_threshold(capsys, tmp_path, zero_threshold_map):
    # A 0 dB threshold is a threshold: the soft map is made at 0 dB, not at the default -3 dB.
    ends = ("--from", 0, 0, "--to", 5, 0, "--cells")
    binary = _plan_json(capsys, tmp_path, zero_threshold_map, *ends)
    soft = _plan_json(capsys, tmp_path, zero_threshold_map, *ends, "--sigma-db", 1)
    assert binary["metrics"]["qor_pct"] == pytest.approx(100 / 6)
    assert soft["metrics"]["qor_pct"] == pytest.approx(100 / 6)
    # At 0 dB a 1 dB cell's outage probability is Phi(-1), the -1 dB cell's Phi(1) (at -3 dB: Phi(-4), Phi(-2)).
    # Each 10 m step charges the mean of its two cells': 4 steps touch two 1 dB cells or one of each kind.
    p_served, p_outage = ndtr(-1.0), ndtr(1.0)
    expected_m = 10 * (3 * p_served + 2 * (p_served + p_outage) / 2)
    assert soft["metrics"]["expected_outage_m"] == pytest.approx(expected_m, rel=1e-12)


# Each option that `plan` takes for a map file, on a volume: applied (the test that follows) or refused
# with one sentence that names it. The library's answer is the same sentence, in its own names.
VOLUME_REFUSALS = [
    (("--max-qod", "0"), "--max-qod"),
    (("--max-qod-s", "0"), "--max-qod-s"),
    (("--max-outage-s", "0"), "--max-outage-s"),
    (("--max-outage-m", "0"), "--max-outage-m"),
    (("--max-qor-pct", "0"), "--max-qor-pct"),
    (("--model", "paper"), "model"),  # the library's sentence: "the paper's model is 2-D only"
    (("--resolution", "5"), "--resolution"),
    (("--band", "1"), "--band"),
    (("--nodata", "error"), "--nodata"),
]


@pytest.mark.parametrize("option, flag", VOLUME_REFUSALS, ids=[f for _, f in VOLUME_REFUSALS])
def test_plan_on_a_volume_refuses_what_it_cannot_apply(capsys, volume_file, option, flag):
    code, _, err = run(capsys, "plan", volume_file, "--from", 5, 5, 30, "--to", 55, 5, 30, *option)
    assert code == 1, err
    assert err.startswith("error: ") and err.count("\n") == 1 and flag in err, err


@pytest.mark.parametrize("option", [("--max-memory", "1"), ("--timeout", "0")], ids=["--max-memory", "--timeout"])
def test_plan_on_a_volume_keeps_to_its_limits(capsys, volume_file, option):
    # A search limit that the volume search cannot meet stops it with a sentence, as on a map.
    code, _, err = run(capsys, "plan", volume_file, "--from", 5, 5, 30, "--to", 55, 5, 30, "--alpha", 3, *option)
    assert code == 1 and err.startswith("error: ") and err.count("\n") == 1, err


def test_plan_on_a_volume_applies_threshold(capsys, tmp_path, volume_file):
    ends = ("--from", 5, 5, 30, "--to", 55, 5, 30, "--alpha", "inf")
    code, _, err = run(capsys, "plan", volume_file, *ends)
    assert code == 1 and "no path" in err.lower(), err  # the wall at i = 3 cuts every path at alpha = inf
    # At -20 dB the wall is served: the straight flight.
    doc = _plan_json(capsys, tmp_path, volume_file, *ends, "--threshold", -20)
    assert doc["metrics"]["length_m"] == 50.0 and doc["metrics"]["qor_pct"] == 0.0


def test_plan_on_a_volume_applies_no_corner_cutting(capsys, tmp_path):
    # One outage column at (1, 0): at alpha = inf the flight from (0, 0) to (2, 0) cuts its corner twice.
    sinr = np.full((4, 3, 2), 5.0)
    sinr[1, 0, :] = -10.0
    path = tmp_path / "corner.npz"
    QualityVolume.from_sinr(sinr, 10.0, [30.0, 60.0]).save(path)
    ends = ("--cells", "--from", 0, 0, 30, "--to", 2, 0, 30, "--alpha", "inf")
    cut = _plan_json(capsys, tmp_path, path, *ends)
    kept = _plan_json(capsys, tmp_path, path, *ends, "--no-corner-cutting")
    assert cut["metrics"]["length_m"] == pytest.approx(20 * 2**0.5) and kept["metrics"]["length_m"] == 40.0
