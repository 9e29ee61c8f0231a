"""Exports and the airspace: zones in .plan, KML and GeoJSON, the floor and ceiling, the plan JSON's per-state fields,
and GeoTIFF's blocked and learned bands."""

import dataclasses
import json
import math
import xml.etree.ElementTree as ET

import geojson
import numpy as np
import pymap3d.vincenty as vincenty
import pytest
import rasterio
from conftest import run_cli as run
from scipy.special import ndtr
from test_export import check_qgc_plan

import skyroute
from skyroute import QualityMap, QualityVolume, export
from skyroute.export import waypoints as wp
from skyroute.geo import GeoFrame
from skyroute.obstacles import Obstacle
from skyroute.rules import FlightRules

ANCHOR = GeoFrame.at(47.3977, 8.5456)
KML = {"k": "http://www.opengis.net/kml/2.2"}


def _info(**given):
    return {"geometry": None, "circle": None, "lower_m": None, "upper_m": None, "reason": None, "source": "test",
            **given}  # fmt: skip


def _lonlat(points_m):
    """[lon, lat] of map-frame points (x, y), as the zone readers write a GeoJSON ring."""
    xy = np.asarray(points_m, dtype=float)
    lat, lon = ANCHOR.to_latlon(xy[:, 0], xy[:, 1])
    return [[float(lo), float(la)] for la, lo in zip(lat, lon, strict=True)]


def _box(i0, i1, j0, j1, shape=(40, 20)):
    m = np.zeros(shape, bool)
    m[i0:i1, j0:j1] = True
    return m


SCHOOL_OUTER = [(200, 60), (260, 60), (260, 120), (200, 120), (200, 60)]
SCHOOL_HOLE = [(220, 80), (220, 100), (240, 100), (240, 80), (220, 80)]
HELIPAD = (320.0, 100.0, 30.0)  # centre x, y and radius, m


def _zoned_map():
    """40 x 20 cells of 10 m, open sky, four zones beside the row j = 2 that the flight follows.

    "tower": cells x 100..140, y 80..120 (55 m from the route); "school": a polygon x 200..260, y 60..120
    with a hole x 220..240, y 80..100; "helipad": a circle of 30 m about (320, 100) (45 m away);
    "far": cells x 100..110, y 180..190 (155 m away).
    """
    qm = QualityMap.from_sinr(np.full((40, 20), 4.0), 10.0, metadata={"height_m": 100.0}).with_frame(ANCHOR)
    school_cells = _box(20, 26, 6, 12)
    school_cells[22:24, 8:10] = False
    lat, lon = ANCHOR.to_latlon(HELIPAD[0], HELIPAD[1])
    circle = {"lat": float(lat), "lon": float(lon), "radius_m": HELIPAD[2]}
    zones = [
        Obstacle.from_mask(_box(10, 14, 8, 12), "tower", "zone", _info(reason="crane")),
        Obstacle.from_mask(
            school_cells,
            "school",
            "zone",
            _info(
                geometry={"type": "Polygon", "coordinates": [_lonlat(SCHOOL_OUTER), _lonlat(SCHOOL_HOLE)]},
                upper_m=150.0,
            ),
        ),  # fmt: skip
        Obstacle.from_mask(_box(29, 36, 7, 14), "helipad", "zone", _info(circle=circle)),
        Obstacle.from_mask(_box(10, 11, 18, 19), "far", "zone", _info()),
    ]
    for z in zones:
        qm = qm.with_blocked(z)
    return qm


def _straight_flight(qm, **kwargs):
    t = skyroute.evaluate(qm, [(i, 2) for i in range(qm.shape[0])])
    return t, export.build_flight(export.plan_of(qm, t, **kwargs))


def _corners(ring_lonlat):
    return {(round(p[0], 10), round(p[1], 10)) for p in ring_lonlat}


# -- QGroundControl geofence ---------------------------------------------------------------------------------------


def test_plan_geofence_holds_the_zones_near_the_flight_as_exclusions():
    qm = _zoned_map()
    _, flight = _straight_flight(qm)
    doc = json.loads(export.render(flight, "plan"))
    check_qgc_plan(doc)
    fence = doc["geoFence"]
    lat, lon = (float(v) for v in ANCHOR.to_latlon(HELIPAD[0], HELIPAD[1]))
    assert fence["circles"] == [{"circle": {"center": [lat, lon], "radius": 30.0}, "inclusion": False, "version": 1}]
    tower, school, far = fence["polygons"]
    assert all(p["inclusion"] is False and p["version"] == 1 for p in fence["polygons"])
    # QGroundControl's vertices are [lat, lon], the ring not closed; the tower's are its cells' corners.
    tower_corners = _lonlat([(100, 80), (140, 80), (140, 120), (100, 120)])
    assert len(tower["polygon"]) == 4 and _corners([[p[1], p[0]] for p in tower["polygon"]]) == _corners(tower_corners)
    # The school's fence is its outer ring: a fence has no holes.
    assert [[p[1], p[0]] for p in school["polygon"]] == _lonlat(SCHOOL_OUTER)[:-1]
    assert _corners([[p[1], p[0]] for p in far["polygon"]]) == _corners(_lonlat([(100, 180), (110, 180), (110, 190),
                                                                                 (100, 190)]))  # fmt: skip
    said = export.notes(flight, "plan")
    assert said == ["the no-fly zone 'school' is fenced by its outer ring: a QGroundControl fence has no holes."]


def test_zones_beyond_the_margin_are_left_out_and_counted():
    qm = _zoned_map()
    _, flight = _straight_flight(qm)
    options = export.ExportOptions(zone_margin_m=100.0)
    doc = json.loads(export.render(flight, "plan", options))
    assert len(doc["geoFence"]["polygons"]) == 2 and len(doc["geoFence"]["circles"]) == 1  # "far" (155 m) left out
    assert export.notes(flight, "plan", options)[0].startswith(
        "1 no-fly zone farther than 100 m from the flight's area"
    )
    tight = export.ExportOptions(zone_margin_m=50.0)  # the helipad (45 m) stays, the tower (55 m) goes
    doc = json.loads(export.render(flight, "plan", tight))
    assert len(doc["geoFence"]["polygons"]) == 1 and len(doc["geoFence"]["circles"]) == 1
    assert "('tower', 'far')" in export.notes(flight, "plan", tight)[0]
    assert "2 no-fly zones farther" in export.notes(flight, "geojson", tight)[0]
    gaps = {z.zone.name: z.gap_m for z in flight.zones}
    assert gaps == pytest.approx({"tower": 55.0, "school": 35.0, "helipad": 45.0, "far": 155.0}, abs=1e-6)
    with pytest.raises(skyroute.InvalidInputError, match="zone_margin_m"):
        export.ExportOptions(zone_margin_m=-1.0)


def test_a_zone_the_flight_passes_over_is_left_out_of_the_fence_and_said():
    outage = np.zeros((14, 8, 2), bool)
    qv = QualityVolume.from_outage(outage, 10.0, [40.0, 80.0], frame=ANCHOR)
    low = np.zeros(qv.shape, bool)
    low[5:8, :, 0] = True  # a zone from the ground to 50 m, across the whole width
    qv = qv.with_blocked(Obstacle.from_mask(low, "hangar", "zone", _info(lower_m=0.0, upper_m=50.0)))
    t = skyroute.plan(qv, (0, 3, 1), (13, 3, 1))
    assert set(t.cells[:, 2].tolist()) == {1}  # at 80 m, over the zone
    flight = export.build_flight(export.plan_of(qv, t))
    (zone,) = flight.zones
    assert zone.entered and zone.gap_m == 0.0
    doc = json.loads(export.render(flight, "plan"))
    check_qgc_plan(doc)
    assert doc["geoFence"] == {"circles": [], "polygons": [], "version": 2}
    assert "'hangar' is left out of the geofence" in export.notes(flight, "plan")[0]
    features = [f for f in json.loads(export.render(flight, "geojson"))["features"] if f["properties"].get("layer")]
    assert [(f["properties"]["name"], f["properties"]["entered"], f["properties"]["upper_m"]) for f in features] == [
        ("hangar", True, 50.0)
    ]
    # Its outline is that of its cells on every layer: x 50..80 m, y 0..80 m.
    assert _corners(features[0]["geometry"]["coordinates"][0]) == _corners(
        [[round(a, 9), round(b, 9)] for a, b in _lonlat([(50, 0), (80, 0), (80, 80), (50, 80)])]
    )


# -- KML and GeoJSON layers ----------------------------------------------------------------------------------------


def test_kml_carries_the_zones_in_a_folder_of_their_own():
    qm = _zoned_map()
    _, flight = _straight_flight(qm)
    root = ET.fromstring(export.render(flight, "kml").split("\n", 1)[1])
    (folder,) = root.findall(".//k:Folder", KML)
    assert folder.find("k:name", KML).text == "No-fly zones"
    marks = folder.findall("k:Placemark", KML)
    assert [m.find("k:name", KML).text for m in marks] == ["tower", "school", "helipad", "far"]
    assert all(m.find("k:styleUrl", KML).text == "#no-fly" for m in marks)
    assert marks[0].find("k:description", KML).text == "from the ground up; crane"
    assert marks[1].find("k:description", KML).text == "from the ground to 150 m above ground"

    def ring(polygon, tag):
        text = polygon.find(f"k:{tag}/k:LinearRing/k:coordinates", KML).text
        return [[float(v) for v in c.split(",")] for c in text.split()]

    school = marks[1].find("k:Polygon", KML)
    assert np.allclose(ring(school, "outerBoundaryIs"), _lonlat(SCHOOL_OUTER), rtol=0, atol=1e-9)
    assert np.allclose(ring(school, "innerBoundaryIs"), _lonlat(SCHOOL_HOLE), rtol=0, atol=1e-9)
    # The circle: a closed ring of 64 vertices, each 30 m (a geodesic) from the centre.
    circle = ring(marks[2].find("k:Polygon", KML), "outerBoundaryIs")
    lat0, lon0 = (float(v) for v in ANCHOR.to_latlon(HELIPAD[0], HELIPAD[1]))
    assert len(circle) == 65 and circle[0] == circle[-1]
    for lon, lat in circle:
        assert vincenty.vdist(lat0, lon0, lat, lon)[0] == pytest.approx(30.0, abs=0.01)
    # The route's placemarks are as before the zones.
    assert [p.find("k:styleUrl", KML).text for p in root.findall("k:Document/k:Placemark", KML)] == ["#route"]
    assert export.notes(flight, "kml") == ["1 no-fly zone drawn as polygons of 64 vertices: KML has no circles."]


def test_kml_without_zones_has_no_folder():
    qm = QualityMap.from_outage(np.zeros((6, 6), bool), 10.0).with_frame(ANCHOR)
    flight = export.build_flight(export.plan_of(qm, skyroute.plan(qm, (0, 0), (5, 5))), alt_m=50.0)
    root = ET.fromstring(export.render(flight, "kml").split("\n", 1)[1])
    assert root.findall(".//k:Folder", KML) == [] and export.notes(flight, "kml") == []


def test_geojson_carries_the_zones_as_a_no_fly_layer():
    qm = _zoned_map()
    _, flight = _straight_flight(qm)
    text = export.render(flight, "geojson")
    checked = geojson.loads(text)
    assert checked.is_valid, checked.errors()
    doc = json.loads(text)  # geojson.loads rounds positions to 6 digits
    zones = [f for f in doc["features"] if f["properties"].get("layer") == "no-fly"]
    others = [f["properties"]["kind"] for f in doc["features"] if "layer" not in f["properties"]]
    assert others == ["route"] + ["waypoint"] * flight.n_waypoints + ["outage"]
    assert [f["properties"]["name"] for f in zones] == ["tower", "school", "helipad", "far"]
    tower, school, helipad, _ = zones
    assert tower["geometry"]["type"] == "Polygon" and tower["properties"]["reason"] == "crane"
    assert school["geometry"]["coordinates"] == [
        [[round(a, 9), round(b, 9)] for a, b in _lonlat(ring)] for ring in (SCHOOL_OUTER, SCHOOL_HOLE)
    ]
    assert school["properties"]["upper_m"] == 150.0 and school["properties"]["lower_m"] is None
    lat0, lon0 = (float(v) for v in ANCHOR.to_latlon(HELIPAD[0], HELIPAD[1]))
    assert helipad["geometry"] == {"type": "Point", "coordinates": [round(lon0, 9), round(lat0, 9)]}
    assert helipad["properties"]["radius_m"] == 30.0
    assert not any(f["properties"]["entered"] for f in zones)
    # The outline of cells runs counterclockwise (RFC 7946's right-hand rule).
    ring = np.array(tower["geometry"]["coordinates"][0])
    assert 0.5 * np.sum(ring[:-1, 0] * ring[1:, 1] - ring[1:, 0] * ring[:-1, 1]) > 0
    assert export.notes(flight, "csv") == ["4 no-fly zones near the flight not written: a csv file has no zones; "
                                           "a .plan fences those it can."]  # fmt: skip


# -- The plan document carries the zones, and the CLI says what the export leaves out --------------------------------


def test_plan_and_export_carry_the_zones_through_the_plan_document(capsys, tmp_path):
    path = tmp_path / "zoned.npz"
    _zoned_map().save(path)
    ends = ("--cells", "--from", 0, 2, "--to", 39, 2)
    code, out, err = run(capsys, "plan", path, *ends, "--json", tmp_path / "f.json", "--export", tmp_path / "f.plan")
    assert code == 0, err
    assert "'school' is fenced by its outer ring" in out
    direct = json.loads((tmp_path / "f.plan").read_text())
    assert len(direct["geoFence"]["polygons"]) == 3 and len(direct["geoFence"]["circles"]) == 1
    doc = json.loads((tmp_path / "f.json").read_text())
    assert [z["name"] for z in doc["zones"]] == ["tower", "school", "helipad", "far"]
    assert [z["shape"] for z in doc["zones"]] == ["cells", "polygons", "circle", "cells"]
    code, out, err = run(capsys, "export", tmp_path / "f.json", "--out", tmp_path / "g.plan")
    assert code == 0, err
    assert json.loads((tmp_path / "g.plan").read_text()) == direct and "fenced by its outer ring" in out
    doc["zones"][1]["coordinates"] = [[[[0.0, 0.0]]]]  # a ring of one point
    (tmp_path / "bad.json").write_text(json.dumps(doc))
    code, _, err = run(capsys, "export", tmp_path / "bad.json", "--out", tmp_path / "h.plan")
    assert code == 1 and "not a flight written by skyroute plan" in err and err.count("\n") == 1
    assert not (tmp_path / "h.plan").exists()


def test_a_plan_without_zones_keeps_an_empty_geofence(capsys, tmp_path, map_file):
    args = ("plan", map_file, "--cells", "--from", 0, 0, "--to", 5, 0, "--anchor", 48.0, 11.0, "--alt-m", 60)
    code, out, err = run(capsys, *args, "--export", tmp_path / "f.plan")
    assert code == 0, err
    doc = json.loads((tmp_path / "f.plan").read_text())
    assert doc["geoFence"] == {"circles": [], "polygons": [], "version": 2} and "no-fly" not in out


# -- The floor and the ceiling ----------------------------------------------------------------------------------


def test_an_exported_mission_keeps_between_the_floor_and_the_ceiling():
    qm = QualityMap.from_sinr(np.full((8, 8), 4.0), 10.0, metadata={"height_m": 100.0}).with_frame(ANCHOR)
    t = skyroute.plan(qm, (0, 0), (7, 5))
    rules = FlightRules(min_altitude_m=30.0, max_altitude_m=120.0)
    plan = export.plan_of(qm, t, rules=rules)
    for alt in (30.0, 100.0, 120.0):
        assert (export.build_flight(plan, alt_m=alt).alt_m == alt).all()
    assert (export.build_flight(plan).alt_m == 100.0).all()  # the map's height
    with pytest.raises(
        skyroute.InvalidInputError, match=r"150 m \(alt_m\), above the ceiling of 120 m \(max_altitude_m\)"
    ):
        export.build_flight(plan, alt_m=150.0)
    with pytest.raises(skyroute.InvalidInputError, match=r"20 m \(alt_m\), below the floor of 30 m \(min_altitude_m\)"):
        export.build_flight(plan, alt_m=20.0)
    high = export.plan_of(qm, t, rules=FlightRules(max_altitude_m=90.0))
    with pytest.raises(skyroute.InvalidInputError, match=r"100 m \(the map's height\), above the ceiling of 90 m"):
        export.build_flight(high)


def test_a_volume_mission_above_the_ceiling_is_refused_and_writes_nothing(capsys, tmp_path):
    qv = QualityVolume.from_outage(np.zeros((10, 6, 3), bool), 10.0, [40.0, 80.0, 120.0], frame=ANCHOR)
    vol = tmp_path / "vol.npz"
    qv.save(vol)
    ends = ("--cells", "--from", 0, 2, 40, "--to", 9, 2, 80)
    code, _, err = run(capsys, "plan", vol, *ends, "--max-altitude-m", 80, "--json", tmp_path / "f.json",
                       "--export", tmp_path / "f.plan")  # fmt: skip
    assert code == 0, err
    doc = json.loads((tmp_path / "f.json").read_text())
    assert doc["rules"] == {"min_altitude_m": None, "max_altitude_m": 80.0}
    assert max(it["Altitude"] for it in json.loads((tmp_path / "f.plan").read_text())["mission"]["items"]) <= 80.0
    doc["rules"]["max_altitude_m"] = 60.0
    (tmp_path / "low.json").write_text(json.dumps(doc))
    code, _, err = run(capsys, "export", tmp_path / "low.json", "--out", tmp_path / "g.plan")
    assert code == 1 and err.count("\n") == 1 and not (tmp_path / "g.plan").exists()
    assert "above the ceiling of 60 m (max_altitude_m)" in err and "the volume's layers" in err
    doc["rules"] = {"min_altitude_m": 50.0, "max_altitude_m": None}
    (tmp_path / "floor.json").write_text(json.dumps(doc))
    code, _, err = run(capsys, "export", tmp_path / "floor.json", "--out", tmp_path / "g.kml")
    assert code == 1 and "40 m (the volume's layers it flies), below the floor of 50 m" in err
    assert not (tmp_path / "g.kml").exists()


# -- The pulled string keeps out of blocked cells ----------------------------------------------------------------


def test_smoothing_never_cuts_through_a_blocked_cell():
    qm = QualityMap.from_sinr(np.full((12, 12), 4.0), 10.0).with_frame(ANCHOR)
    qm = qm.with_blocked(_box(3, 9, 3, 9, (12, 12)), name="yard", kind="zone")
    # Round the yard: east along j = 1, then north along i = 10; the pulled string would cut the corner.
    cells = [(i, 1) for i in range(11)] + [(10, j) for j in range(2, 12)]
    t = skyroute.evaluate(qm, cells)
    open_sky = dataclasses.replace(qm, obstacles=None)
    cut = export.build_flight(export.plan_of(open_sky, t), qm=open_sky, smooth=True, alt_m=50.0)
    assert cut.n_waypoints == 2  # without the yard, the string is pulled straight across it
    flight = export.build_flight(export.plan_of(qm, t), qm=qm, smooth=True, alt_m=50.0)
    assert flight.n_waypoints == 3 and flight.length_m == pytest.approx(t.length_m)
    blocked = qm.blocked
    points = np.column_stack([flight.x_m, flight.y_m])
    for a, b in zip(points[:-1], points[1:], strict=True):
        s = np.linspace(0.0, 1.0, 4001)
        xy = a + s[:, None] * (b - a)
        assert not blocked[(xy[:, 0] // 10).astype(int), (xy[:, 1] // 10).astype(int)].any()
    assert wp.turns(t.cells).size >= flight.n_waypoints


# -- The plan document's per-state fields ------------------------------------------------------------------------


def test_plan_json_gives_each_state_its_latitude_and_longitude():
    qm = QualityMap.from_sinr(np.full((30, 20), 4.0), 10.0, origin_m=(-100.0, 50.0)).with_frame(ANCHOR)
    t = skyroute.plan(qm, (0, 0), (29, 17))
    doc = export.flight_document(qm, t)
    assert {k: doc[k] for k in t.to_dict()} == json.loads(json.dumps(t.to_dict()))  # the existing fields, unchanged
    assert len(doc["lat"]) == len(doc["lon"]) == t.n_states and "alt_m" not in doc
    # Against a geodesic from the anchor (the frame is azimuthal equidistant): a centimetre is 1e-7 degree.
    for (x, y), lat, lon in zip(t.waypoints_m, doc["lat"], doc["lon"], strict=True):
        ref_lat, ref_lon = vincenty.vreckon(47.3977, 8.5456, math.hypot(x, y), math.degrees(math.atan2(x, y)))
        assert abs(lat - float(ref_lat)) < 2e-7 and abs(lon - float(ref_lon)) < 2e-7
    bare = export.flight_document(QualityMap.from_outage(np.zeros((5, 5), bool)), skyroute.plan(
        QualityMap.from_outage(np.zeros((5, 5), bool)), (0, 0), (4, 4)))  # fmt: skip
    assert "lat" not in bare and "mean" not in bare and bare["zones"] == []


def test_plan_json_through_a_volume_gives_each_state_its_altitude():
    outage = np.zeros((14, 12, 3), dtype=bool)
    outage[6:9, :, 0] = True
    qv = QualityVolume.from_outage(outage, 10.0, [40.0, 80.0, 120.0], frame=ANCHOR)
    t = skyroute.plan(qv, (0, 3, 0), (13, 3, 0), alpha=4.0, climb_cost=0.1)
    doc = export.flight_document(qv, t)
    assert doc["alt_m"] == qv.altitudes_m[t.cells[:, 2]].tolist() and len(set(doc["alt_m"])) == 2
    assert len(doc["lat"]) == t.n_states


def _learned_map():
    rng = np.random.default_rng(7)
    mean = rng.normal(0.0, 6.0, (9, 7))
    std = rng.uniform(0.5, 4.0, (9, 7))
    p = ndtr((-3.0 - mean) / std)
    meta = {"quantity": "sinr_db", "method": "kriging", "height_m": 60.0}
    return QualityMap.from_probability(p, 10.0, (0.0, 0.0), meta, ANCHOR, mean=mean, std=std, threshold_db=-3.0)


def test_plan_json_on_a_learned_map_gives_each_state_its_mean_std_and_outage_probability(capsys, tmp_path):
    qm = _learned_map()
    path = tmp_path / "learned.npz"
    qm.save(path)
    code, _, err = run(capsys, "plan", path, "--cells", "--from", 0, 0, "--to", 8, 6, "--alpha", 9,
                       "--json", tmp_path / "f.json")  # fmt: skip
    assert code == 0, err
    doc = json.loads((tmp_path / "f.json").read_text())
    at = tuple(np.array(doc["cells"]).T)
    assert doc["map"]["quantity"] == "sinr_db"
    assert doc["mean"] == qm.mean[at].tolist() and doc["std"] == qm.std[at].tolist()
    assert doc["outage_probability"] == qm.outage_probability[at].tolist()
    # The probability is that of the mean and std: P(SINR < threshold).
    assert np.allclose(doc["outage_probability"], ndtr((-3.0 - np.array(doc["mean"])) / np.array(doc["std"])))
    qv = QualityVolume.from_map(qm)
    t = skyroute.plan(qv, (0, 0, 0), (8, 6, 0), alpha=9.0)
    vdoc = export.flight_document(qv, t)
    assert vdoc["mean"] == qv.mean[tuple(t.cells.T)].tolist() and vdoc["alt_m"] == [0.0] * t.n_states


# -- GeoTIFF bands ---------------------------------------------------------------------------------------------


def test_geotiff_keeps_the_blocked_cells_and_what_blocks_them(tmp_path):
    qm = _zoned_map()
    qm.save(tmp_path / "z.tif")
    back = QualityMap.load(tmp_path / "z.tif")
    assert np.array_equal(back.blocked, qm.blocked) and np.array_equal(back.sinr_db, qm.sinr_db)
    assert [(o.name, o.kind, o.start, o.info) for o in back.obstacles.items] == [
        (o.name, o.kind, o.start, o.info) for o in qm.obstacles.items
    ]
    assert all(np.array_equal(a.cells, b.cells) for a, b in zip(back.obstacles.items, qm.obstacles.items, strict=True))
    assert back.metadata["height_m"] == 100.0
    with rasterio.open(tmp_path / "z.tif") as src:
        assert src.descriptions == ("sinr_db", "outage", "blocked")
        band = src.read(3)
    assert set(np.unique(band).tolist()) == {0.0, 1.0}
    assert np.array_equal(band[::-1, :].T == 1.0, qm.blocked)  # north row first, as a GeoTIFF is
    # The same flight from the GeoTIFF as from the map, zones included.
    _, a = _straight_flight(qm)
    _, b = _straight_flight(back)
    assert export.render(a, "plan") == export.render(b, "plan")


def test_geotiff_keeps_a_learned_maps_layers(tmp_path):
    qm = _learned_map()
    qm.save(tmp_path / "l.tif")
    back = QualityMap.load(tmp_path / "l.tif")
    for name in ("mean", "std", "outage_probability"):
        assert np.array_equal(getattr(back, name), getattr(qm, name)), name
    assert back.threshold_db == -3.0 and back.metadata["quantity"] == "sinr_db" and back.metadata["method"] == "kriging"
    assert np.array_equal(back.at_risk(0.1).outage, qm.at_risk(0.1).outage)
    with rasterio.open(tmp_path / "l.tif") as src:
        assert src.descriptions == ("mean", "std", "outage_probability", "outage")
        assert src.tags()["quantity"] == "sinr_db" and src.tags()["unit"] == "dB"
    a, b = (skyroute.plan(m, (0, 0), (8, 6), alpha=9.0) for m in (qm, back))
    assert np.array_equal(a.cells, b.cells) and a.cost == b.cost


def test_a_soft_geotiff_makes_its_probabilities_again(tmp_path):
    sinr = np.linspace(-9.0, 6.0, 35).reshape(7, 5)
    qm = QualityMap.from_sinr(sinr, 10.0, sigma_db=3.0, frame=ANCHOR)
    qm.save(tmp_path / "s.tif")
    back = QualityMap.load(tmp_path / "s.tif")
    assert np.array_equal(back.outage_probability, qm.outage_probability) and back.metadata["sigma_db"] == 3.0


def test_a_damaged_blocked_band_or_tag_is_one_sentence(tmp_path):
    _zoned_map().save(tmp_path / "z.tif")
    with rasterio.open(tmp_path / "z.tif", "r+") as dst:
        dst.update_tags(skyroute_obstacles='{"items": [], "n_cells": 3, "cells": "!!"}')
    with pytest.raises(skyroute.InvalidMapError, match=r"z\.tif: its blocked band's obstacles are damaged\.$"):
        QualityMap.load(tmp_path / "z.tif")
    _zoned_map().save(tmp_path / "y.tif")
    with rasterio.open(tmp_path / "y.tif", "r+") as dst:
        band = dst.read(3)
        band[0, 0] = 0.5
        dst.write(band, 3)
    with pytest.raises(skyroute.InvalidMapError, match=r"y\.tif: its blocked band holds values other than 0 and 1\."):
        QualityMap.load(tmp_path / "y.tif")


_JUNK = [None, "x", [], {}, -1, 1e400, True, [[[[1.0]]]], [[[["a", 1.0]]]], [0.0, 91.0]]


@pytest.mark.parametrize("field", ["name", "shape", "coordinates", "radius_m", "lower_m", "upper_m", "reason"])
def test_a_damaged_zone_in_a_plan_document_is_one_sentence(tmp_path, field):
    qm = _zoned_map()
    t, _ = _straight_flight(qm)
    doc = export.flight_document(qm, t)
    for k, junk in enumerate(_JUNK):
        for zone in range(len(doc["zones"])):
            bad = json.loads(json.dumps(doc))
            bad["zones"][zone][field] = junk
            path = tmp_path / f"{k}-{zone}.json"
            path.write_text(json.dumps(bad))
            try:
                export.build_flight(export.read_flight_document(path))
            except skyroute.InvalidInputError as err:
                assert str(err).count("\n") == 0 and str(err).endswith("."), str(err)
    for junk in _JUNK:
        bad = {**doc, "rules": junk}
        (tmp_path / "rules.json").write_text(json.dumps(bad))
        try:
            export.build_flight(export.read_flight_document(tmp_path / "rules.json"))
        except skyroute.InvalidInputError as err:
            assert str(err).count("\n") == 0 and str(err).endswith("."), str(err)
    bowtie = json.loads(json.dumps(doc))
    bowtie["zones"][1]["coordinates"] = [[_lonlat([(200, 60), (260, 120), (260, 60), (200, 120), (200, 60)])]]
    (tmp_path / "bowtie.json").write_text(json.dumps(bowtie))
    with pytest.raises(skyroute.InvalidInputError, match="the no-fly zone 'school' is not a valid polygon"):
        export.build_flight(export.read_flight_document(tmp_path / "bowtie.json"))


def test_a_flight_exported_on_a_map_with_more_zones_carries_them_or_is_refused_if_it_enters_one():
    """A plan made before zones were added (``export --map M --no-fly Z``): the map's zones join it; one it enters
    refuses the mission, with the zone named, since a geofence would stop the vehicle on it."""
    bare = QualityMap.from_sinr(np.full((40, 20), 4.0), 10.0, metadata={"height_m": 100.0}).with_frame(ANCHOR)
    t = skyroute.evaluate(bare, [(i, 2) for i in range(bare.shape[0])])
    plan = export.plan_of(bare, t)
    assert plan.zones == ()
    zoned = _zoned_map()
    flight = export.build_flight(plan, qm=zoned)
    assert sorted(z.zone.name for z in flight.zones) == ["far", "helipad", "school", "tower"]
    doc = json.loads(export.render(flight, "plan"))
    assert len(doc["geoFence"]["polygons"]) + len(doc["geoFence"]["circles"]) > 0
    crossing = zoned.with_blocked(_box(5, 6, 0, 5), name="fence", kind="zone")
    with pytest.raises(skyroute.InvalidInputError) as err:
        export.build_flight(plan, qm=crossing)
    assert str(err.value) == (
        "the flight enters the no-fly zone 'fence' at cell (5, 2), which no flight may enter; plan it again on this "
        "map."
    )
