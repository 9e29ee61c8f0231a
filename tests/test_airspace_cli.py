"""skyroute airspace add/show, --no-fly on the commands that read a map, and map --no-fly: outputs and refusals."""

import json
from pathlib import Path

import numpy as np
import pytest
from conftest import run_cli as run

from skyroute import QualityMap, QualityVolume
from skyroute.geo import GeoFrame

ROOT = Path(__file__).resolve().parents[1]
FRAME = GeoFrame.at(48.0, 11.0)
ED269 = ROOT / "tests" / "data" / "airspace" / "ed269.json"
HELIPAD = ROOT / "tests" / "data" / "airspace" / "helipad.geojson"


def lonlat(points_m):
    lat, lon = FRAME.to_latlon([p[0] for p in points_m], [p[1] for p in points_m])
    return [[float(a), float(b)] for a, b in zip(lon, lat, strict=True)]


def zones_file(path, *zones):
    """A GeoJSON of `zones`, each (name, x0, y0, x1, y1 in map metres, properties)."""
    features = [
        {"type": "Feature", "properties": {"name": name, **props},
         "geometry": {"type": "Polygon", "coordinates": [lonlat([(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)])]}}
        for name, x0, y0, x1, y1, props in zones
    ]  # fmt: skip
    path.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    return path


@pytest.fixture
def anchored(tmp_path):
    """10 x 10 served cells of 10 m, origin (-50, -50) m, anchored at 48 N 11 E (the zones of ed269.json)."""
    path = tmp_path / "map.npz"
    QualityMap.from_outage(np.zeros((10, 10), bool), 10.0, origin_m=(-50.0, -50.0), frame=FRAME).save(path)
    return path


def test_add_then_show_round_trip(capsys, tmp_path, anchored):
    out = tmp_path / "zoned.npz"
    code, said, err = run(capsys, "airspace", "add", anchored, "--zones", ED269, "--out", out, "--ground-amsl-m", 400)
    assert code == 0, err
    lines = said.splitlines()
    assert lines[:3] == [
        "the no-fly zone 'clinic' blocks 12 cells (applied whole; 0 to 120 m AGL)",
        "the no-fly zone 'stadium #1' blocks 32 cells (applied whole; 0 to 121.92 m AGL)",
        "the no-fly zone 'stadium #2' blocks 9 cells (applied whole; 457.2 to 609.6 m AMSL)",
    ]
    assert lines[3].startswith("the map has no height (metadata height_m), so each zone is applied whole")
    assert lines[-1] == f"wrote {out}: 48 of 100 cells blocked"  # the clinic and the circle share 5 cells
    qm = QualityMap.load(out)
    assert [ob.name for ob in qm.obstacles.items] == ["clinic", "stadium #1", "stadium #2"]
    assert qm.obstacles.items[2].info["lower_m"] == pytest.approx(57.2)
    code, said, err = run(capsys, "airspace", "show", out)
    assert code == 0, err
    rows = {line.split("│")[1].strip(): [c.strip() for c in line.split("│")[2:-1]] for line in said.splitlines()
            if line.startswith("│")}  # fmt: skip
    assert rows["clinic"] == ["zone", "12", "1,200 m²", "600 m²", "0 m AGL", "120 m AGL", "SENSITIVE, EMERGENCY"]
    assert rows["stadium #1"][:3] == ["zone", "32", "3,200 m²"] and rows["stadium #1"][4:6] == [
        "0 m AGL",
        "121.92 m AGL",
    ]
    assert rows["stadium #2"][4:6] == ["57.2 m AGL", "209.6 m AGL"]
    assert said.splitlines()[-1] == "48 of 100 cells blocked (48.0 %)"


def test_show_a_map_without_blocked_cells(capsys, anchored):
    code, said, _ = run(capsys, "airspace", "show", anchored)
    assert code == 0 and said == f"{anchored}: no blocked cells.\n"


def test_add_on_a_volume_blocks_the_layers_between_floor_and_ceiling(capsys, tmp_path):
    path = tmp_path / "v.npz"
    QualityVolume.from_outage(np.zeros((10, 10, 3), bool), 10.0, (60.0, 100.0, 200.0), origin_m=(-50.0, -50.0),
                              frame=FRAME).save(path)  # fmt: skip
    code, said, err = run(capsys, "airspace", "add", path, "--zones", ED269, "--out", path, "--ground-amsl-m", 400)
    assert code == 0, err
    assert said.splitlines()[0] == (
        "the no-fly zone 'clinic' blocks 24 cells, 12 ground cells (on 2 layers, 60 to 100 m; 0 to 120 m AGL)"
    )
    qv = QualityVolume.load(path)
    assert [int(qv.blocked[:, :, k].sum()) for k in range(3)] == [48, 48, 9]  # 200 m: only the AMSL triangle


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--zones", ED269), "error: the zone 'stadium #2' has limits above mean sea level (AMSL), which need the "
         "ground's elevation; give it (--ground-amsl-m), or limits above the ground (AGL).\n"),
        (("--zones", "tests/data/airspace/none.geojson"),
         "error: tests/data/airspace/none.geojson: no such zones file.\n"),
        (("--zones", "README.md"),
         "error: README.md: not a zones file skyroute reads; use .geojson, .json, .gpkg, .shp.\n"),
    ],
)  # fmt: skip
def test_add_refuses_in_one_sentence_and_keeps_the_map(capsys, tmp_path, anchored, args, message):
    before = anchored.read_bytes()
    code, _, err = run(capsys, "airspace", "add", anchored, *args, "--out", anchored)
    assert code == 1 and err == message
    assert anchored.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["map.npz"]


def test_add_refuses_a_bad_file_and_writes_nothing(capsys, tmp_path, anchored):
    bad = zones_file(tmp_path / "z.geojson", ("z", 15, -35, 45, -15, {"lower_m": 120, "upper_m": 60}))
    code, _, err = run(capsys, "airspace", "add", anchored, "--zones", bad, "--out", tmp_path / "out.npz")
    assert (
        code == 1
        and err == f"error: {bad}: feature 0 ('z'): its upper limit 60 m is below its lower limit 120 m (AGL).\n"
    )
    assert not (tmp_path / "out.npz").exists()


def test_add_on_a_map_without_a_frame_names_the_options_that_give_one(capsys, tmp_path):
    path = tmp_path / "plain.npz"
    QualityMap.from_outage(np.zeros((10, 10), bool), 10.0, origin_m=(-50.0, -50.0)).save(path)
    code, _, err = run(capsys, "airspace", "add", path, "--zones", HELIPAD, "--out", tmp_path / "o.npz")
    assert code == 1 and err.startswith(
        "error: placing no-fly zones on a map needs the map's geo frame, and this map has none; give it one "
        "(--anchor or --crs)"
    )
    code, said, err = run(capsys, "airspace", "add", path, "--zones", HELIPAD, "--out", tmp_path / "o.npz",
                          "--anchor", 48.0, 11.0)  # fmt: skip
    assert code == 0, err
    assert QualityMap.load(tmp_path / "o.npz").frame == FRAME  # the frame given is kept with the zones


def test_ground_amsl_m_without_zones_is_refused(capsys, anchored):
    code, _, err = run(capsys, "plan", anchored, "--cells", "--from", 0, 0, "--to", 9, 9, "--ground-amsl-m", 300)
    assert code == 1
    assert err == "error: --ground-amsl-m places the AMSL limits of no-fly zones; give it with --no-fly.\n"


def test_plan_with_no_fly_goes_round_the_zone(capsys, tmp_path, walled):
    # 20 x 9 served cells of 10 m; a zone across the straight route from (0, 4) to (19, 4): x 85..115 m (cells
    # 8..11) and y 5..75 m (rows 0..7), which leaves the top row (j = 8) free to go round it.
    path, zones = walled
    code, _, err = run(capsys, "plan", path, "--cells", "--from", 0, 4, "--to", 19, 4, "--no-fly", zones,
                       "--json", tmp_path / "t.json")  # fmt: skip
    assert code == 0, err
    assert "the no-fly zone 'wall' blocks 32 cells (applied whole; every height)" in err
    cells = json.loads((tmp_path / "t.json").read_text())["cells"]
    assert cells[0] == [0, 4] and cells[-1] == [19, 4]
    assert not [c for c in cells if 8 <= c[0] <= 11 and c[1] <= 7]  # no cell of the zone
    assert [c[1] for c in cells if 8 <= c[0] <= 11] == [8, 8, 8, 8]  # across it on the free row


@pytest.fixture
def scenario(tmp_path):
    """The paper's scenario on the 10 x 10 cells of `anchored`'s map, with its anchor: where ed269.json's zones lie."""
    text = (ROOT / "scenarios" / "paper.toml").read_text()
    assert text.count("cells = [61, 61]") == 1 and text.count("origin_m = [800.0, -1100.0]") == 1
    path = tmp_path / "small.toml"
    path.write_text(
        text.replace("cells = [61, 61]", "cells = [10, 10]").replace(
            "origin_m = [800.0, -1100.0]", "origin_m = [-50.0, -50.0]\nanchor = [48.0, 11.0]"
        )
    )
    return path


def test_map_with_no_fly_writes_the_zones_with_the_map(capsys, tmp_path, scenario):
    out = tmp_path / "m.npz"
    code, said, err = run(capsys, "map", "--scenario", scenario, "--out", out, "--no-fly", ED269, "--ground-amsl-m",
                          400)  # fmt: skip
    assert code == 0, err
    # The paper's map is at 200 m: above the clinic and the stadium's circle, inside its AMSL triangle.
    assert "the no-fly zone 'stadium #2' blocks 9 cells (at 200 m; 457.2 to 609.6 m AMSL)" in said
    assert "warning: the no-fly zone 'clinic' (0 to 120 m AGL) lies above or below the map's height (200 m)" in said
    qm = QualityMap.load(out)
    assert [ob.name for ob in qm.obstacles.items] == ["stadium #2"] and qm.sinr_db is not None
    assert qm.metadata["height_m"] == 200.0 and qm.serving_cell is not None
    code, _, err = run(capsys, "map", "--scenario", scenario, "--out", tmp_path / "m.tif", "--no-fly", ED269)
    assert (
        code == 1
        and err
        == f"error: {tmp_path / 'm.tif'}: a map keeps its no-fly zones' cells in .npz; write .npz with --no-fly.\n"
    )
    code, _, err = run(capsys, "map", "--out", tmp_path / "p.npz", "--no-fly", HELIPAD)
    assert code == 1 and err.startswith("error: --no-fly places zones by latitude and longitude, and the scenario's")


@pytest.fixture
def walled(tmp_path):
    """20 x 9 served cells of 10 m, and a zones file of 'wall', x 85..115 m and y 5..75 m: cells 8..11 x 0..7."""
    path = tmp_path / "m.npz"
    QualityMap.from_outage(np.zeros((20, 9), bool), 10.0, frame=FRAME).save(path)
    return path, zones_file(tmp_path / "z.geojson", ("wall", 85, 5, 115, 75, {}))


def test_sweep_with_no_fly_plans_round_the_zone(capsys, tmp_path, walled):
    path, zones = walled
    pairs = tmp_path / "pairs.csv"
    pairs.write_text("name,source_i,source_j,destination_i,destination_j\np,0,4,19,4\n")
    code, _, err = run(capsys, "sweep", "--map", path, "--pairs", pairs, "--alphas", "1", "--models", "additive",
                       "--algorithms", "astar", "--out", tmp_path / "s", "--no-fly", zones)  # fmt: skip
    assert code == 0, err
    assert "the no-fly zone 'wall' blocks 32 cells (applied whole; every height)" in err
    rows = (tmp_path / "s" / "metrics.csv").read_text().splitlines()
    length_m = float(rows[1].split(",")[rows[0].split(",").index("length_m")])
    assert length_m > 190.0  # the straight 19 cells would cross the zone


def test_serve_loads_the_map_with_its_zones(capsys, walled):
    from skyroute.cli._mapoptions import GridOptions
    from skyroute.cli._serve import load_source

    path, zones = walled
    source = load_source(str(path), grid=GridOptions(zone_files=(zones,)))
    assert int(source.qm.blocked.sum()) == 32 and source.qm.obstacles.names_at((9, 4)) == ["wall"]
    assert "the no-fly zone 'wall' blocks 32 cells" in capsys.readouterr().err


def test_a_sweep_resumes_only_over_the_same_zones(capsys, tmp_path, walled):
    path, zones = walled
    pairs = tmp_path / "pairs.csv"
    pairs.write_text("name,source_i,source_j,destination_i,destination_j\np,0,4,19,4\n")
    common = ("sweep", "--map", path, "--pairs", pairs, "--alphas", "1", "--models", "additive", "--algorithms",
              "astar", "--out", tmp_path / "s", "--quiet")  # fmt: skip
    code, _, err = run(capsys, *common, "--no-fly", zones)
    assert code == 0, err
    code, said, err = run(capsys, *common, "--no-fly", zones, "--resume")
    assert code == 0 and "every one done earlier" in said, err
    code, _, err = run(capsys, *common, "--resume")  # without the zone: other blocked cells, other flights
    assert code == 1 and "started with other inputs" in err


def test_map_of_several_heights_with_no_fly_writes_a_volume_with_the_zones(capsys, tmp_path, scenario):
    out = tmp_path / "v.npz"
    code, said, err = run(capsys, "map", "--scenario", scenario, "--heights", "60,200", "--out", out,
                          "--no-fly", ED269, "--ground-amsl-m", 400)  # fmt: skip
    assert code == 0, err
    assert "the no-fly zone 'clinic' blocks 12 cells (at 60 m; 0 to 120 m AGL)" in said
    qv = QualityVolume.load(out)
    assert [int(qv.blocked[:, :, k].sum()) for k in range(2)] == [48, 9]  # at 200 m: only the AMSL triangle
