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


def test_plan_on_a_volume_takes_the_total_and_length_bounds(capsys, tmp_path, volume_file):
    ends = ("--from", 5, 5, 30, "--to", 55, 5, 30)
    # The wall at i = 3 cuts every path: no flight is free of outage, and the sentence names the least.
    code, _, err = run(capsys, "plan", volume_file, *ends, "--max-outage-m", 0)
    assert code == 1 and "no path keeps the outage within 0 m; the least reachable is" in err, err
    doc = _plan_json(capsys, tmp_path, volume_file, *ends, "--max-length-pct", 0)
    assert doc["metrics"]["length_m"] == pytest.approx(50.0) and doc["inputs"]["model"] == "constrained"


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


# -- Every map format x every load option: applied, or refused by name ---------------------------------------------


def _format_files(d):
    """A small file of each map format of `MAP_FORMATS`, by its first suffix."""
    pytest.importorskip("rasterio")
    from skyroute.geo import GeoFrame

    sinr = np.array([[5.0, -5.0, 5.0], [5.0, 5.0, -5.0]])
    framed = QualityMap.from_sinr(sinr, resolution_m=10.0, frame=GeoFrame.at(48.0, 11.0))
    files = {}
    for suffix in (".npz", ".npy", ".csv", ".tif"):
        files[suffix] = d / f"m{suffix}"
        framed.save(files[suffix])
    files[".map"] = d / "m.map"
    files[".map"].write_text("type octile\nheight 2\nwidth 3\nmap\n.@.\n...\n")
    return files


#: What each load option does where it applies, on the grid that load_grid returns.
APPLIED = {
    "threshold_db": (-20.0, lambda g: g.threshold_db == -20.0 and not g.outage.any()),
    "resolution_m": (5.0, lambda g: g.resolution_m == 5.0),
    "band": (1, lambda g: g.sinr_db is not None),
    "nodata": ("error", lambda g: g.metadata.get("nodata_cells") == 0),
}


def test_every_map_format_applies_or_refuses_each_load_option(tmp_path):
    from skyroute.errors import InvalidMapError
    from skyroute.qmap import LOAD_OPTIONS, MAP_FORMATS, load_grid

    files = _format_files(tmp_path)
    assert set(APPLIED) == set(LOAD_OPTIONS)
    # An outage mask in a format that takes a threshold: the threshold is refused by what the file holds.
    np.save(tmp_path / "mask.npy", np.eye(2, dtype=bool))
    with pytest.raises(InvalidMapError, match=r"\(threshold_db\) needs SINR values"):
        load_grid(tmp_path / "mask.npy", threshold_db=0.0)
    for fmt in MAP_FORMATS:
        path = files[fmt.suffixes[0]]
        for name, (value, effect) in APPLIED.items():
            if name in fmt.takes:
                assert effect(load_grid(path, **{name: value})), (fmt.name, name)
            else:
                with pytest.raises(InvalidMapError, match=rf"does not apply to a .*\({name}\)") as err:
                    load_grid(path, **{name: value})
                assert str(path) in str(err.value) and "\n" not in str(err.value)


def test_load_grid_reads_a_volume_with_its_options(tmp_path, volume_file):
    from skyroute.qmap import load_grid

    qv = load_grid(volume_file, threshold_db=-20.0, sigma_db=1.0)
    assert isinstance(qv, QualityVolume) and qv.threshold_db == -20.0 and not qv.outage.any()
    assert qv.outage_probability is not None and qv.metadata["sigma_db"] == 1.0
    with pytest.raises(Exception, match=r"\(resolution_m\)"):
        load_grid(volume_file, resolution_m=5.0)


def test_unknown_map_suffixes_list_the_registry(tmp_path):
    from skyroute.errors import InvalidMapError
    from skyroute.qmap import map_suffixes

    (tmp_path / "m.bmp").write_bytes(b"BM")
    with pytest.raises(InvalidMapError, match="use " + ", ".join(map_suffixes()).replace(".", r"\.")):
        QualityMap.load(tmp_path / "m.bmp")
    with pytest.raises(InvalidMapError, match=r"use \.npz, \.npy, \.csv, \.tif, \.tiff\."):
        QualityMap.from_outage(np.zeros((2, 2), bool)).save(tmp_path / "m.map")


def test_pareto_takes_the_flight_rules_and_refuses_those_it_cannot_honour(capsys, tmp_path):
    import json

    from conftest import run_cli

    mask = np.zeros((8, 8), dtype=bool)
    mask[3, 1:7] = True
    QualityMap.from_outage(mask).save(tmp_path / "m.npz")
    args = ("pareto", tmp_path / "m.npz", "--cells", "--from", 0, 0, "--to", 7, 7, "--json", tmp_path / "f.json")
    code, _, err = run_cli(capsys, *args, "--no-corner-cutting")
    assert code == 0, err
    front = json.loads((tmp_path / "f.json").read_text())["front"]
    assert front and all(p["inputs"]["corner_cutting"] is False for p in front)
    code, _, err = run_cli(capsys, *args, "--neighbours", 4)
    assert code == 1 and "--neighbours is not honoured by the Pareto front" in err and err.count("\n") == 1
    code, _, err = run_cli(capsys, *args, "--climb-cost", 2)
    assert code == 1 and "--climb-cost applies to a volume, not to a map" in err
