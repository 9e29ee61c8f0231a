"""Flights out: the mission formats against their readers' rules, waypoints and smoothing, GeoTIFF maps."""

import csv
import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import geojson
import numpy as np
import pytest
import rasterio
from conftest import run_cli as run
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from pymavlink import mavwp
from rasterio.transform import Affine

import skyroute
from skyroute import QualityMap, export
from skyroute.export import waypoints as wp
from skyroute.geo import GeoFrame

DATA = Path(__file__).parent / "data" / "flight"
ANCHOR = GeoFrame.at(47.3977, 8.5456)


def _flight(**kwargs):
    sinr = np.full((12, 10), 4.0)
    sinr[4:8, 0:8] = -9.0
    qm = QualityMap.from_sinr(sinr, 10.0, metadata={"height_m": 100.0}).with_frame(ANCHOR)
    t = skyroute.plan(qm, (0, 0), (11, 3), alpha=kwargs.pop("alpha", 1.0))
    return qm, t, export.build_flight(export.plan_of(qm, t), qm=qm, **kwargs)


def test_plan_file_matches_the_golden_file():
    _, _, flight = _flight()
    text = export.render(flight, "plan", export.ExportOptions(takeoff=True, land=True))
    assert json.loads(text) == json.loads((DATA / "golden.plan").read_text())


# QGroundControl's loader (PlanMasterController, MissionController::_loadJsonMissionFileV2,
# MissionItem::load): required keys and their JSON types.
_PLAN_KEYS = {"fileType": str, "version": int, "groundStation": str, "mission": dict, "geoFence": dict,
              "rallyPoints": dict}  # fmt: skip
_MISSION_KEYS = {"version": int, "firmwareType": int, "vehicleType": int, "cruiseSpeed": float, "hoverSpeed": float,
                 "plannedHomePosition": list, "items": list}  # fmt: skip
_ITEM_KEYS = {"type": str, "autoContinue": bool, "command": int, "frame": int, "params": list, "doJumpId": int,
              "Altitude": float, "AltitudeMode": int}  # fmt: skip


def check_qgc_plan(doc: dict, firmware: str = "px4") -> list[dict]:
    """Assert QGroundControl's rules for a ``.plan`` document; return its mission items."""
    for keys, obj in ((_PLAN_KEYS, doc), (_MISSION_KEYS, doc["mission"])):
        for key, kind in keys.items():
            assert isinstance(obj[key], kind) and not isinstance(obj[key], bool) or kind is bool, key
    assert doc["fileType"] == "Plan" and doc["version"] == 1 and doc["mission"]["version"] == 2
    assert doc["mission"]["firmwareType"] == {"px4": 12, "ardupilot": 3}[firmware]
    _check_geofence(doc["geoFence"])
    assert doc["rallyPoints"] == {"points": [], "version": 2}
    assert len(doc["mission"]["plannedHomePosition"]) == 3
    items = doc["mission"]["items"]
    for k, item in enumerate(items):
        for key, kind in _ITEM_KEYS.items():
            assert isinstance(item[key], kind), key
        assert item["type"] == "SimpleItem" and item["doJumpId"] == k + 1 and item["autoContinue"] is True
        assert item["AltitudeMode"] == 1 and len(item["params"]) == 7
    return items


def _check_geofence(fence: dict) -> None:
    """QGroundControl's GeoFenceController::load (version 2), QGCFencePolygon and QGCFenceCircle (version 1)."""
    assert set(fence) == {"circles", "polygons", "version"} and fence["version"] == 2
    for polygon in fence["polygons"]:
        assert set(polygon) == {"inclusion", "polygon", "version"} and polygon["version"] == 1
        assert isinstance(polygon["inclusion"], bool)
        vertices = polygon["polygon"]
        assert len(vertices) >= 3 and vertices[0] != vertices[-1]  # three vertices at least, the ring not closed
        for lat, lon in vertices:
            assert isinstance(lat, float) and isinstance(lon, float) and abs(lat) <= 90 and abs(lon) <= 180
    for circle in fence["circles"]:
        assert set(circle) == {"circle", "inclusion", "version"} and circle["version"] == 1
        assert isinstance(circle["inclusion"], bool) and set(circle["circle"]) == {"center", "radius"}
        lat, lon = circle["circle"]["center"]
        assert abs(lat) <= 90 and abs(lon) <= 180
        assert isinstance(circle["circle"]["radius"], float) and circle["circle"]["radius"] > 0


@pytest.mark.parametrize("firmware", ["px4", "ardupilot"])
def test_plan_file_follows_qgroundcontrols_rules(firmware):
    _, _, flight = _flight()
    doc = json.loads(export.render(flight, "plan", export.ExportOptions(firmware=firmware)))
    items = check_qgc_plan(doc, firmware)
    assert doc["geoFence"] == {"circles": [], "polygons": [], "version": 2}  # a map without zones: no fence
    home = doc["mission"]["plannedHomePosition"]
    assert home[:2] == [flight.lat[0], flight.lon[0]]
    assert len(items) == flight.n_waypoints
    for k, item in enumerate(items):
        assert item["command"] == 16 and item["frame"] == 3 and item["params"][3] is None
        assert item["params"][4:] == [flight.lat[k], flight.lon[k], 100.0]


def test_wpl_reads_back_with_pymavlink(tmp_path):
    _, _, flight = _flight()
    path = tmp_path / "f.waypoints"
    export.write(flight, path)
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(path)) == flight.n_waypoints + 1
    home = loader.wp(0)
    assert home.frame == 0 and home.current == 1
    for k in range(flight.n_waypoints):
        w = loader.wp(k + 1)
        assert w.command == 16 and w.frame == 3 and w.z == pytest.approx(100.0)
        assert abs(w.x - flight.lat[k]) < 1e-8 and abs(w.y - flight.lon[k]) < 1e-8


def test_geojson_is_valid_and_east_is_a_larger_longitude(tmp_path):
    _, _, flight = _flight()
    doc = geojson.loads(export.render(flight, "geojson"))
    assert doc.is_valid, doc.errors()
    kinds = [f["properties"]["kind"] for f in doc["features"]]
    assert kinds == ["route"] + ["waypoint"] * flight.n_waypoints + ["outage"]
    route = doc["features"][0]["geometry"]["coordinates"]
    assert all(len(p) == 3 and p[2] == 100.0 for p in route)
    qm = QualityMap.from_outage(np.zeros((12, 3), bool), 10.0).with_frame(ANCHOR)
    due_east = export.build_flight(export.plan_of(qm, skyroute.plan(qm, (0, 1), (11, 1))), alt_m=50.0)
    line = geojson.loads(export.render(due_east, "geojson"))["features"][0]["geometry"]["coordinates"]
    assert len(line) == 2 and line[1][0] > line[0][0] and line[1][1] == pytest.approx(line[0][1], abs=1e-6)
    outage = doc["features"][-1]
    assert outage["geometry"]["type"] == "MultiLineString" and outage["properties"]["outage_m"] > 0


def test_kml_route_and_outage_stretches():
    _, _, flight = _flight()
    root = ET.fromstring(export.render(flight, "kml"))
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    lines = root.findall(".//k:LineString", ns)
    assert len(lines) == 1 + len(flight.stretches_m)
    assert all(line.find("k:altitudeMode", ns).text == "relativeToGround" for line in lines)
    first = lines[0].find("k:coordinates", ns).text.split()[0].split(",")
    assert float(first[0]) == pytest.approx(flight.lon[0]) and float(first[1]) == pytest.approx(flight.lat[0])
    assert [p.find("k:styleUrl", ns).text for p in root.findall(".//k:Placemark", ns)] == ["#route", "#outage"]


def test_csv_columns_and_times():
    _, t, flight = _flight()
    rows = list(csv.DictReader(export.render(flight, "csv").splitlines()))
    assert list(rows[0]) == ["seq", "lat", "lon", "alt_m", "x_m", "y_m", "sinr_db", "outage", "t_s"]
    assert float(rows[-1]["t_s"]) == pytest.approx(t.flight_s, abs=1e-3)
    assert [int(r["outage"]) for r in rows] == flight.outage.astype(int).tolist()


def test_turns_keep_the_grid_polyline_and_its_outage_exactly():
    qm, t, flight = _flight()
    assert flight.n_waypoints < t.n_states and flight.length_m == pytest.approx(t.length_m, abs=1e-9)
    assert flight.outage_m == pytest.approx(t.outage_m, abs=1e-9)


def _almost_all_outage():
    mask = np.ones((16, 16), bool)
    mask[3, 3] = False
    return mask


@settings(max_examples=60, deadline=None)
@given(
    mask=arrays(bool, st.tuples(st.integers(3, 16), st.integers(3, 16))),
    alpha=st.sampled_from([1.0, 2.0, 3.0, math.inf]),
)
# Long legs across outage: the case that showed the dense check's own sampling error.
@example(mask=_almost_all_outage(), alpha=1.0)
def test_smoothing_never_adds_outage_or_enters_a_forbidden_cell(mask, alpha):
    mask[0, 0] = mask[-1, -1] = False
    qm = QualityMap.from_outage(mask, 10.0).with_frame(ANCHOR)
    try:
        t = skyroute.plan(qm, (0, 0), (mask.shape[0] - 1, mask.shape[1] - 1), alpha=alpha)
    except skyroute.NoPathError:
        return
    flight = export.build_flight(export.plan_of(qm, t), qm=qm, smooth=True, alt_m=50.0)
    points = np.column_stack([flight.x_m, flight.y_m])
    assert flight.outage_m <= t.outage_m + 1e-9
    assert wp.flown_outage_m(qm, points) == pytest.approx(flight.outage_m, abs=1e-9)
    # Against an independent measure: dense midpoint samples along each leg. Each sample stands for
    # length / n, and only those next to a cell edge (at most two a cell crossed) can be misread.
    dense, slack = 0.0, 1e-9
    n = 20000
    for a, b in zip(points[:-1], points[1:], strict=True):
        s = (np.arange(n) + 0.5) / n
        xy = a + s[:, None] * (b - a)
        i = np.clip((xy[:, 0] // 10).astype(int), 0, mask.shape[0] - 1)
        j = np.clip((xy[:, 1] // 10).astype(int), 0, mask.shape[1] - 1)
        length = float(np.hypot(*(b - a)))
        dense += length * mask[i, j].mean()
        slack += (2 * (abs(b - a).sum() / 10 + 2)) * length / n
    assert dense <= t.outage_m + slack
    assert flight.length_m <= t.length_m + 1e-9 and flight.n_waypoints <= wp.turns(t.cells).size
    if math.isinf(alpha):
        # Dense samples along every leg (1/200 of a cell) meet no outage cell.
        for a, b in zip(points[:-1], points[1:], strict=True):
            s = np.linspace(0.0, 1.0, 200 * int(np.ceil(np.hypot(*(b - a)) / 10.0)) + 2)
            xy = a + s[:, None] * (b - a)
            i = np.clip((xy[:, 0] // 10).astype(int), 0, mask.shape[0] - 1)
            j = np.clip((xy[:, 1] // 10).astype(int), 0, mask.shape[1] - 1)
            assert not mask[i, j].any()


def test_smoothing_saves_metres_on_an_open_map():
    qm = QualityMap.from_outage(np.zeros((30, 30), bool), 10.0).with_frame(ANCHOR)
    t = skyroute.plan(qm, (0, 0), (29, 10))
    flight = export.build_flight(export.plan_of(qm, t), qm=qm, smooth=True, alt_m=50.0)
    assert flight.n_waypoints == 2 and flight.saved_m > 0
    assert flight.length_m == pytest.approx(math.hypot(290.0, 100.0))


def test_geotiff_written_by_skyroute_map_reads_back_as_the_same_quality_map(capsys, tmp_path):
    scenario = tmp_path / "s.toml"
    scenario.write_text("[area]\norigin_m = [800.0, -1100.0]\ncells = [16, 12]\nanchor = [48.137, 11.575]\n")
    code, _, err = run(capsys, "map", "--scenario", scenario, "--out", tmp_path / "m.tif", "--quiet")
    assert code == 0, err
    code, _, err = run(capsys, "map", "--scenario", scenario, "--out", tmp_path / "m.npz", "--quiet")
    assert code == 0, err
    tif, npz = QualityMap.load(tmp_path / "m.tif"), QualityMap.load(tmp_path / "m.npz")
    assert np.array_equal(tif.sinr_db, npz.sinr_db) and np.array_equal(tif.outage, npz.outage)
    assert (tif.resolution_m, tif.origin_m, tif.threshold_db) == (npz.resolution_m, npz.origin_m, npz.threshold_db)
    assert tif.frame == npz.frame == GeoFrame.at(48.137, 11.575) and tif.metadata["height_m"] == 200.0
    with rasterio.open(tmp_path / "m.tif") as src:
        assert src.descriptions == ("sinr_db", "serving_cell", "outage") and src.crs.is_projected
        assert src.tags()["unit"] == "dB" and float(src.tags()["threshold_db"]) == -3.0


def _raster(path, data, transform, crs="EPSG:32632", nodata=None):
    with rasterio.open(path, "w", driver="GTiff", width=data.shape[1], height=data.shape[0], count=1,
                       dtype="float64", crs=crs, transform=transform, nodata=nodata) as dst:  # fmt: skip
        dst.write(data, 1)


def test_a_foreign_geotiff_is_flipped_into_the_ij_frame_with_nodata_as_outage(tmp_path):
    data = np.arange(12.0).reshape(3, 4) - 5.0  # rows north to south
    data[0, 0] = -9999.0
    _raster(tmp_path / "r.tif", data, Affine(10.0, 0, 690_000.0, 0, -10.0, 5_334_030.0), nodata=-9999.0)
    qm = QualityMap.load(tmp_path / "r.tif")
    assert qm.shape == (4, 3) and qm.origin_m == (690_000.0, 5_334_000.0)
    assert qm.sinr_db[3, 0] == data[2, 3] and qm.sinr_db[0, 2] != qm.sinr_db[0, 2]  # the north-west cell: no data
    assert qm.outage[0, 2] and qm.metadata["nodata_cells"] == 1 and qm.frame == GeoFrame.of_crs(qm.frame.crs)
    with pytest.raises(skyroute.InvalidMapError, match="1 cells have no data"):
        QualityMap.load(tmp_path / "r.tif", nodata="error")


@pytest.mark.parametrize(
    ("transform", "data", "message"),
    [
        (Affine(10.0, 2.0, 690_000.0, 0, -10.0, 5_334_030.0), np.zeros((3, 4)), "rotated or sheared"),
        (Affine(10.0, 0, 690_000.0, 0, -10.0, 5_334_030.0), np.full((3, 4), -9999.0), "no data at all"),
        (Affine(10.0, 0, 690_000.0, 0, -5.0, 5_334_030.0), np.zeros((3, 4)), "square pixels"),
    ],
)
def test_bad_geotiffs_are_one_sentence(capsys, tmp_path, transform, data, message):
    _raster(tmp_path / "r.tif", data, transform, nodata=-9999.0)
    out = tmp_path / "f.plan"
    code, _, err = run(capsys, "plan", tmp_path / "r.tif", "--cells", "--from", 0, 0, "--to", 1, 1, "--export", out)
    assert code == 1 and message in err and err.count("\n") == 1 and not out.exists()


@pytest.mark.filterwarnings("ignore::rasterio.errors.NotGeoreferencedWarning")  # writing one, on purpose
def test_a_raster_without_a_transform_is_refused(tmp_path):
    with rasterio.open(tmp_path / "r.tif", "w", driver="GTiff", width=3, height=2, count=1, dtype="float64") as dst:
        dst.write(np.zeros((2, 3)), 1)
    with pytest.raises(skyroute.InvalidMapError, match="not geo-referenced"):
        QualityMap.load(tmp_path / "r.tif")


def test_exporting_a_frameless_map_names_the_option_and_writes_nothing(capsys, tmp_path, map_file):
    out = tmp_path / "f.plan"
    code, _, err = run(capsys, "plan", map_file, "--cells", "--from", 0, 0, "--to", 5, 0, "--export", out)
    assert code == 1 and "(--anchor or --crs)" in err and not out.exists()


def test_export_command_from_a_plan_document(capsys, tmp_path, map_file):
    doc = tmp_path / "f.json"
    args = ("plan", map_file, "--cells", "--from", 0, 0, "--to", 5, 0, "--anchor", 48.0, 11.0, "--json", doc)
    assert run(capsys, *args)[0] == 0
    code, out, err = run(capsys, "export", doc, "--out", tmp_path / "f.plan", "--alt-m", 80)
    assert code == 0, err
    assert "states ->" in out and json.loads((tmp_path / "f.plan").read_text())["mission"]["items"][0]["Altitude"] == 80
    code, _, err = run(capsys, "export", doc, "--out", tmp_path / "f.kml")
    assert code == 1 and "--alt-m" in err and not (tmp_path / "f.kml").exists()
    code, _, err = run(capsys, "export", doc, "--out", tmp_path / "g.kml", "--alt-m", 80, "--smooth")
    assert code == 1 and "--map" in err and not (tmp_path / "g.kml").exists()
    (tmp_path / "bad.json").write_text('{"format": "skyroute-flight-1", "cells": [[0, 0]]}')
    code, _, err = run(capsys, "export", tmp_path / "bad.json", "--out", tmp_path / "h.csv", "--alt-m", 80)
    assert code == 1 and "not a flight written by skyroute plan" in err and not (tmp_path / "h.csv").exists()


def test_export_to_standard_output_needs_a_format(capsys, tmp_path, map_file):
    doc = tmp_path / "f.json"
    args = ("plan", map_file, "--cells", "--from", 0, 0, "--to", 5, 0, "--anchor", 48.0, 11.0, "--json", doc)
    assert run(capsys, *args)[0] == 0
    code, out, err = run(capsys, "export", doc, "--out", "-", "--format", "geojson", "--alt-m", 50)
    assert code == 0, err
    assert geojson.loads(out).is_valid and "states ->" in err
    code, _, err = run(capsys, "export", doc, "--out", "-", "--alt-m", 50)
    assert code == 1 and "needs --format" in err


def _volume_with_a_hole():
    outage = np.zeros((14, 12, 3), dtype=bool)
    outage[6:9, :, 0] = True  # a band of outage across the lowest layer, none above
    outage[:, 5:7, 1] = True
    return skyroute.QualityVolume.from_outage(outage, 10.0, [40.0, 80.0, 120.0], frame=ANCHOR)


def test_a_flight_through_a_volume_exports_each_waypoint_at_its_altitude(capsys, tmp_path):
    qv = _volume_with_a_hole()
    t = skyroute.plan(qv, (0, 3, 0), (13, 3, 0), alpha=4.0, climb_cost=0.1)
    assert t.climb_m > 0  # the flight climbs over the band
    flight = export.build_flight(export.plan_of(qv, t))
    keep = wp.turns(t.cells)
    assert np.array_equal(flight.alt_m, qv.altitudes_m[t.cells[keep, 2]]) and flight.height_m is None
    assert flight.outage_m == pytest.approx(t.outage_m, abs=1e-9)  # the states' half-step rule
    assert flight.length_m == pytest.approx(t.length_m)  # turns keep the 3-D polyline
    assert flight.saved_m == pytest.approx(0.0, abs=1e-9)  # ... and save nothing against it, climbs counted
    doc = json.loads(export.render(flight, "plan", export.ExportOptions(takeoff=True)))
    items = doc["mission"]["items"]
    assert [it["Altitude"] for it in items[1:]] == pytest.approx(flight.alt_m.tolist())
    assert items[0]["Altitude"] == flight.alt_m[0]
    path = tmp_path / "f.waypoints"
    export.write(flight, path, "wpl")
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(path)) == flight.n_waypoints + 1
    assert [loader.wp(k).z for k in range(1, loader.count())] == pytest.approx(flight.alt_m.tolist(), abs=1e-3)
    gj = geojson.loads(export.render(flight, "geojson"))
    assert gj.is_valid
    route = gj["features"][0]["geometry"]["coordinates"]
    assert [p[2] for p in route] == pytest.approx(flight.alt_m.tolist())
    assert gj["features"][0]["properties"]["max_alt_m"] == 80.0
    rows = list(csv.DictReader(export.render(flight, "csv").splitlines()))
    assert [float(r["alt_m"]) for r in rows] == pytest.approx(flight.alt_m.tolist())
    kml = ET.fromstring(export.render(flight, "kml").split("\n", 1)[1])
    coords = kml.find(".//{http://www.opengis.net/kml/2.2}coordinates").text.split()
    assert [float(c.split(",")[2]) for c in coords] == pytest.approx(flight.alt_m.tolist())

    vol = tmp_path / "vol.npz"
    qv.save(vol)
    outputs = ("--json", tmp_path / "f.json", "--export", tmp_path / "f.plan")
    ends = ("--from", 0, 3, 40, "--to", 13, 3, 40)
    code, out, err = run(capsys, "plan", vol, "--cells", *ends, "--alpha", 4, "--climb-cost", 0.1, *outputs)
    assert code == 0, err
    assert "40 to 80 m" in out
    direct = json.loads((tmp_path / "f.plan").read_text())
    code, _, err = run(capsys, "export", tmp_path / "f.json", "--out", tmp_path / "g.plan")
    assert code == 0, err
    assert json.loads((tmp_path / "g.plan").read_text()) == direct
    for extra, message in [
        (("--smooth",), "--smooth shapes flights of one height"),
        (("--alt-m", 50), "carries its altitudes"),
    ]:
        code, _, err = run(capsys, "export", tmp_path / "f.json", "--out", tmp_path / "h.plan", *extra)
        assert code == 1 and message in err and err.count("\n") == 1 and not (tmp_path / "h.plan").exists()
    frameless = tmp_path / "bare.npz"
    skyroute.QualityVolume.from_outage(qv.outage, 10.0, qv.altitudes_m).save(frameless)
    code, _, err = run(capsys, "plan", frameless, "--cells", "--from", 0, 3, 40, "--to", 13, 3, 40, "--export",
                       tmp_path / "b.plan")  # fmt: skip
    assert code == 1 and "needs the map's geo frame" in err and not (tmp_path / "b.plan").exists()
