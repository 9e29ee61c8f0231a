import io
import json
import warnings
import zipfile

import numpy as np
import pytest
from conftest import run_cli as run

from skyroute import QualityMap


def test_plan_on_a_saved_map_writes_json_and_png(capsys, tmp_path, map_file):
    code, out, err = run(
        capsys,
        "plan",
        map_file,
        "--from",
        5,
        5,
        "--to",
        55,
        5,
        "--alpha",
        "inf",
        "--json",
        tmp_path / "t.json",
        "--png",
        tmp_path / "t.png",
    )
    assert code == 0, err
    assert "QOR" in out and "0.00 %" in out
    doc = json.loads((tmp_path / "t.json").read_text())
    assert doc["inputs"]["alpha"] == "inf" and doc["metrics"]["qor_pct"] == 0.0
    assert doc["cells"][0] == [0, 0] and doc["cells"][-1] == [5, 0]
    assert (tmp_path / "t.png").read_bytes()[:4] == b"\x89PNG"


def test_plan_with_cells_and_options(capsys, map_file, tmp_path):
    code, out, _ = run(
        capsys,
        "plan",
        map_file,
        "--cells",
        "--from",
        0,
        0,
        "--to",
        5,
        0,
        "--algorithm",
        "dijkstra",
        "--model",
        "paper",
        "--alpha",
        "1.3",
        "--speed",
        5,
        "--json",
        tmp_path / "p.json",
    )
    assert code == 0
    doc = json.loads((tmp_path / "p.json").read_text())
    assert doc["inputs"]["model"] == "paper" and doc["inputs"]["speed_mps"] == 5.0


def test_plan_on_a_movingai_map(capsys, tmp_path):
    path = tmp_path / "m.map"
    path.write_text("type octile\nheight 3\nwidth 3\nmap\n...\n.@.\n...\n")
    code, out, _ = run(
        capsys, "plan", path, "--cells", "--from", 0, 0, "--to", 2, 2, "--alpha", "inf", "--no-corner-cutting"
    )
    assert code == 0 and "4.0 m" in out


@pytest.mark.parametrize(
    "args, message",
    [
        (["--from", 5, 5, "--to", 95, 5], "the point (95, 5) m lies outside the map"),
        (["--cells", "--from", 0, 0, "--to", 6, 0], "the destination (6, 0) is outside the map"),
        (["--cells", "--from", 3, 0, "--to", 5, 0, "--alpha", "inf"], "the source (3, 0) is in outage"),
        (["--from", 5, 5, "--to", 55, 5, "--alpha", "0.9"], "alpha must be at least 1"),
        (["--from", 5, 5, "--to", 55, 5, "--alpha", "nan"], "alpha must be a number >= 1 or 'inf', got NaN"),
        (["--from", 5, 5, "--to", 55, 5, "--alpha", "big"], "alpha must be a number >= 1 or 'inf', got 'big'"),
        (["--from", 5, 5, "--to", 55, 5, "--algorithm", "bfs"], "unknown algorithm 'bfs'"),
        (["--from", 5, 5, "--to", 55, 5, "--model", "x"], "unknown model 'x'"),
    ],
)
def test_bad_input_gets_one_sentence_and_exit_1(capsys, tmp_path, map_file, args, message):
    out_json = tmp_path / "never.json"
    code, _, err = run(capsys, "plan", map_file, *args, "--json", out_json)
    assert code == 1
    assert err.startswith("error: ") and message in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not out_json.exists()


def test_unreachable_destination_says_why(capsys, tmp_path):
    sinr = np.full((5, 5), 5.0)
    sinr[2, :] = -10.0
    path = tmp_path / "wall.npz"
    QualityMap.from_sinr(sinr).save(path)
    code, _, err = run(capsys, "plan", path, "--cells", "--from", 0, 0, "--to", 4, 4, "--alpha", "inf")
    assert code == 1 and "every path crosses outage; --alpha = inf forbids it" in err


@pytest.mark.parametrize(
    "name, content, message",
    [
        ("empty.csv", "", "the CSV file is empty"),
        ("ragged.csv", "1,2,3\n4,5\n", "the CSV is ragged"),
        ("huge.map", "type octile\nheight 9000000\nwidth 9000000\nmap\n", "cells would need"),
    ],
)
def test_bad_map_files(capsys, tmp_path, name, content, message):
    path = tmp_path / name
    path.write_text(content)
    code, _, err = run(capsys, "plan", path, "--cells", "--from", 0, 0, "--to", 1, 1)
    assert code == 1 and message in err and "Traceback" not in err


def _npy_with_bad_dtype(array) -> bytes:
    """A .npy of `array` whose header's dtype '<f8' is overwritten by ',  ' (same length), as an editor might."""
    buf = io.BytesIO()
    np.save(buf, np.asarray(array, dtype="<f8"))
    return buf.getvalue().replace(b"'<f8'", b"',  '", 1)


def _npz_with_member(path, member: str, content: bytes) -> None:
    """Rewrite the .npz at `path` with `member` replaced by `content`."""
    with zipfile.ZipFile(path) as z:
        members = {info.filename: z.read(info) for info in z.infolist()}
    members[member] = content
    with zipfile.ZipFile(path, "w") as z:
        for name, data in members.items():
            z.writestr(name, data)


def _damaged_npy(tmp_path):
    path = tmp_path / "damaged.npy"
    path.write_bytes(_npy_with_bad_dtype(np.zeros((6, 5))))
    return path, "damaged.npy: not a readable .npy file"


def _damaged_npz(tmp_path):
    path = tmp_path / "damaged.npz"
    QualityMap.from_sinr(np.zeros((6, 5))).save(path)
    _npz_with_member(path, "sinr_db.npy", _npy_with_bad_dtype(np.zeros((6, 5))))
    return path, "damaged.npz: its array 'sinr_db' is damaged or truncated"


def _damaged_volume(tmp_path):
    from skyroute import QualityVolume

    path = tmp_path / "volume.npz"
    QualityVolume.from_sinr(np.zeros((6, 5, 2)), 10.0, [30.0, 60.0]).save(path)
    _npz_with_member(path, "sinr_db.npy", _npy_with_bad_dtype(np.zeros((6, 5, 2))))
    return path, "volume.npz: its array 'sinr_db' is damaged or truncated"


def _damaged_geotiff_band(tmp_path):
    pytest.importorskip("rasterio")
    from skyroute.geo import GeoFrame
    from skyroute.io import write_geotiff

    path = tmp_path / "damaged.tif"
    serving = np.full((6, 5), 1e30)  # a band of cell numbers, overwritten with values no cell has
    bands = {"sinr_db": np.zeros((6, 5)), "serving_cell": serving, "outage": np.zeros((6, 5))}
    write_geotiff(path, bands, 10.0, (0.0, 0.0), GeoFrame.at(48.0, 11.0), {})
    return path, "damaged.tif: the serving_cell band holds values that are not cell numbers"


@pytest.mark.parametrize(
    "damaged", [_damaged_npy, _damaged_npz, _damaged_volume, _damaged_geotiff_band], ids=lambda f: f.__name__[9:]
)
def test_plan_on_a_damaged_map_file_gets_one_sentence_and_exit_1(capsys, tmp_path, damaged):
    path, message = damaged(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy's warnings about the damaged data must not reach the user either
        code, out, err = run(capsys, "plan", path, "--cells", "--from", 0, 0, "--to", 5, 4)
    assert code == 1 and out == ""
    assert err.startswith("error: ") and message in err and err.count("\n") == 1, err


def test_a_geotiff_whose_metadata_is_not_utf8_prints_nothing_of_gdals(capfd, tmp_path):
    pytest.importorskip("rasterio")
    from skyroute.cli import main
    from skyroute.geo import GeoFrame

    path = tmp_path / "m.tif"
    QualityMap.from_sinr(np.zeros((6, 5))).with_frame(GeoFrame.at(48.0, 11.0)).save(path)
    data = path.read_bytes()
    assert data.count(b"<GDALMetadata>") == 1
    # GDAL reports the damaged metadata in a message that is not UTF-8, which rasterio fails to decode.
    path.write_bytes(data.replace(b"<GDALMetadata>", b"<GDAL\x97etadata>"))
    code = main(["plan", str(path), "--cells", "--from", "0", "0", "--to", "5", "4"])
    assert code == 0 and capfd.readouterr().err == ""


def test_a_geotiff_turned_bigtiff_by_one_bit_prints_nothing_of_libtiffs(capfd, tmp_path):
    pytest.importorskip("rasterio")
    from skyroute.cli import main
    from skyroute.geo import GeoFrame

    path = tmp_path / "m.tif"
    QualityMap.from_sinr(np.zeros((6, 5))).with_frame(GeoFrame.at(48.0, 11.0)).save(path)
    data = path.read_bytes()
    assert data[:4] == b"II*\x00"
    # 42 -> 43: a BigTIFF, whose first directory offset is then read from bytes past 2**63.
    path.write_bytes(b"II+\x00" + data[4:])
    code = main(["plan", str(path), "--cells", "--from", "0", "0", "--to", "5", "4"])
    err = capfd.readouterr().err
    assert (
        code == 1 and err.startswith("error: ") and "m.tif: not a readable GeoTIFF" in err and err.count("\n") == 1
    ), err


def test_export_of_a_damaged_flight_and_map_of_a_damaged_scenario_get_one_sentence(capsys, tmp_path, map_file):
    doc = tmp_path / "flight.json"
    code, _, err = run(capsys, "plan", map_file, "--cells", "--from", 0, 0, "--to", 5, 4, "--json", doc)
    assert code == 0, err
    # A number too large for a float, and nesting deeper than Python's recursion limit.
    doc.write_text(doc.read_text().replace('"speed_mps": 10.0', '"speed_mps": ' + "9" * 400))
    code, out, err = run(capsys, "export", doc, "--out", tmp_path / "f.kml", "--alt-m", 80)
    assert code == 1 and "flight.json: not a flight written by skyroute plan --json" in err and err.count("\n") == 1
    scenario = tmp_path / "deep.toml"
    scenario.write_text("[ue]\naltitude_m = " + "[" * 3000 + "]" * 3000 + "\n")
    code, out, err = run(capsys, "map", "--scenario", scenario, "--out", tmp_path / "m.npz")
    assert code == 1 and "deep.toml: not a TOML scenario (its arrays or tables are nested too deeply)" in err
    assert err.count("\n") == 1 and not (tmp_path / "m.npz").exists()


def test_nan_in_a_sinr_map(capsys, tmp_path):
    sinr = np.zeros((4, 4))
    sinr[1, 2] = np.nan
    np.save(tmp_path / "nan.npy", sinr)
    code, _, err = run(capsys, "plan", tmp_path / "nan.npy", "--cells", "--from", 0, 0, "--to", 3, 3)
    assert code == 1 and "1 NaN or infinite values; the first is at cell (1, 2)" in err


def test_same_source_and_destination_is_not_an_error(capsys, map_file):
    code, out, _ = run(capsys, "plan", map_file, "--cells", "--from", 2, 2, "--to", 2, 2)
    assert code == 0 and "0.0 m" in out


def test_map_writes_npz_png_and_summary(capsys, tmp_path):
    toml = tmp_path / "s.toml"
    toml.write_text("[area]\ncells = [12, 9]\n[ue]\naltitude_m = [100.0, 200.0]\n")
    code, out, err = run(capsys, "map", "--scenario", toml, "--out", tmp_path / "m.npz", "--png", tmp_path / "m.png")
    assert code == 0, err
    for h in ("100", "200"):
        data = np.load(tmp_path / f"m_h{h}m.npz")
        assert data["sinr_db"].shape == (12, 9) and float(data["height_m"]) == float(h)
        assert (tmp_path / f"m_h{h}m.png").exists()
    assert "outage < -3 dB" in out and "3gpp-extended" in out and "peak 18.0 dBi" in out


@pytest.mark.parametrize(
    "toml, message",
    [
        ("[network]\nisd = 1\n", "unknown key 'network.isd'"),
        ("[ue]\naltitude_m = 301\n", "outside the UMa-AV model's range"),
        ("[antenna]\nelements = 0\n", "antenna.elements"),
        ("[network]\nisd_m = -1\n", "network.isd_m"),
    ],
)
def test_map_with_a_bad_scenario_writes_nothing(capsys, tmp_path, toml, message):
    path = tmp_path / "bad.toml"
    path.write_text(toml)
    code, _, err = run(capsys, "map", "--scenario", path, "--out", tmp_path / "m.npz")
    assert code == 1 and message in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == [path]


def test_version_prints_the_package_version(capsys):
    import skyroute

    code, out, _ = run(capsys, "--version")
    assert code == 0 and out.strip() == f"skyroute {skyroute.__version__}"


def test_antenna_prints_the_pattern_and_draws_its_cuts(capsys, tmp_path):
    code, out, err = run(capsys, "antenna", "--png", tmp_path / "pattern.png")
    assert code == 0, err
    assert "3gpp-extended (kathrein-742215)" in out and "18.00 dBi" in out
    assert "65.0 deg" in out and "6.2 deg" in out and "30.0 dB" in out
    assert (tmp_path / "pattern.png").read_bytes()[:4] == b"\x89PNG"


def test_antenna_of_a_scenario_file_and_a_bad_output(capsys, tmp_path):
    toml = tmp_path / "capped.toml"
    toml.write_text("[antenna]\ncombine = 'capped'\ncap_db = 25.0\n")
    code, out, _ = run(capsys, "antenna", "--scenario", toml)
    assert code == 0 and "capped at 25 dB" in out
    code, _, err = run(capsys, "antenna", "--png", tmp_path / "pattern.txt")
    assert code == 1 and "--png must name a .png" in err and not (tmp_path / "pattern.txt").exists()


def test_scenario_list_and_show_round_trip(capsys, tmp_path):
    from skyroute.radio import Scenario
    from skyroute.radio.scenario import packaged_scenarios

    code, out, _ = run(capsys, "scenario", "list")
    assert code == 0 and [line.split("\t")[0] for line in out.splitlines()] == packaged_scenarios()
    assert "paper" in packaged_scenarios() and "paper-wraparound" in packaged_scenarios()
    code, out, _ = run(capsys, "scenario", "show", "paper")
    assert code == 0 and out.startswith("# The paper's scenario")
    mine = tmp_path / "my.toml"
    mine.write_text(out)
    assert Scenario.from_toml(mine) == Scenario.paper()
    wrapped = Scenario.packaged("paper-wraparound")
    assert wrapped == Scenario.paper().replace(network={"wrap_around": True}, area={"origin_m": (-305.0, -305.0)})
    code, _, err = run(capsys, "scenario", "show", "nope")
    assert code == 1 and "no scenario named 'nope' is shipped; the packaged ones are: paper" in err


def test_map_takes_a_shipped_scenario_by_name(capsys, tmp_path):
    code, out, _ = run(capsys, "map", "--scenario", "paper-wraparound", "--out", tmp_path / "w.npz")
    assert code == 0 and "wrap-around on" in out


def _commands():
    import typer.main

    from skyroute.cli import app

    def walk(command, path=()):
        yield path, command
        for name, sub in getattr(command, "commands", {}).items():
            yield from walk(sub, path + (name,))

    return list(walk(typer.main.get_command(app)))


@pytest.mark.parametrize("path", [p for p, _ in _commands()], ids=lambda p: " ".join(p) or "skyroute")
def test_help_shows_what_to_type(capsys, monkeypatch, path):
    monkeypatch.setenv("COLUMNS", "160")
    code, out, _ = run(capsys, *path, "--help")
    assert code == 0
    # A flag takes no value, and no option shows a bare Python type for its value.
    assert (
        "<bool>" not in out and "<float" not in out and "<int>" not in out and "<str>" not in out.split("Options")[-1]
    )
    if path in (("plan",), ("pareto",)):
        assert "X Y" in out
