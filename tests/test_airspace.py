"""skyroute.airspace: zones read from files and rasterised onto maps and volumes, against hand-computed cells.

Every map here is 10 x 10 cells of 10 m whose frame is anchored at 48 N 11 E
(azimuthal equidistant: distances from the anchor are true) with its origin at
(-50, -50) m, so cell i spans x from -50 + 10 i to -40 + 10 i m. A zone is
written in lon/lat from corners in map metres; the corners lie 5 m inside
cells, so that the cells a zone touches do not hang on rounding.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from skyroute import QualityMap, QualityVolume
from skyroute.airspace import Airspace, Zone, apply, read
from skyroute.airspace._raster import disc_cells, shape_cells
from skyroute.errors import InvalidInputError
from skyroute.geo import GeoFrame

FRAME = GeoFrame.at(48.0, 11.0)
DATA = Path(__file__).resolve().parent / "data" / "airspace"


def served_map(height_m=None, frame=FRAME, shape=(10, 10)):
    meta = {} if height_m is None else {"height_m": height_m}
    return QualityMap.from_outage(np.zeros(shape, bool), 10.0, origin_m=(-50.0, -50.0), metadata=meta, frame=frame)


def served_volume(altitudes_m):
    return QualityVolume.from_outage(
        np.zeros((10, 10, len(altitudes_m)), bool), 10.0, altitudes_m, origin_m=(-50.0, -50.0), frame=FRAME
    )


def lonlat(points_m, frame=FRAME):
    """Map-frame (x, y) metres as GeoJSON [lon, lat] positions."""
    lat, lon = frame.to_latlon([p[0] for p in points_m], [p[1] for p in points_m])
    return [[float(a), float(b)] for a, b in zip(lon, lat, strict=True)]


def box_ring(x0, y0, x1, y1):
    return lonlat([(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)])


def feature(geometry, **props):
    return {"type": "Feature", "properties": props, "geometry": geometry}


def polygon(*rings):
    return {"type": "Polygon", "coordinates": list(rings)}


def write_zones(tmp_path, *features, name="zones.geojson", **extra):
    path = tmp_path / name
    path.write_text(json.dumps({"type": "FeatureCollection", "features": list(features), **extra}))
    return path


def cells(*blocks, shape=(10, 10)):
    """The hand-computed mask: the union of (i0, i1, j0, j1) blocks, inclusive."""
    out = np.zeros(shape, bool)
    for i0, i1, j0, j1 in blocks:
        out[i0 : i1 + 1, j0 : j1 + 1] = True
    return out


def blocked_by(tmp_path, *features, grid=None, **kw):
    grid = served_map() if grid is None else grid
    out, report = apply(grid, read(write_zones(tmp_path, *features)), **kw)
    return out, report


# -- Rasterisation: hand-computed cells ----------------------------------------------------------------------


def test_a_square_blocks_the_cells_it_covers(tmp_path):
    # x 15..45 m: cells 6..9; y -35..-15 m: cells 1..3.
    out, report = blocked_by(tmp_path, feature(polygon(box_ring(15, -35, 45, -15)), name="square"))
    assert np.array_equal(out.blocked, cells((6, 9, 1, 3)))
    assert out.obstacles.names_at((6, 1)) == ["square"] and out.obstacles.items[0].kind == "zone"
    assert [p.cells for p in report.placed] == [12]


def test_a_polygon_with_a_hole_leaves_the_cells_inside_the_hole_free(tmp_path):
    # Outer ring x, y -45..25 (cells 0..7); hole -25..5: the cells wholly inside it (x, y -20..0: cells 3..4) are
    # free, and the cells its edge crosses (2 and 5) are blocked, the hole's ring being the zone's boundary.
    ring = box_ring(-45, -45, 25, 25)
    hole = box_ring(-25, -25, 5, 5)[::-1]
    out, _ = blocked_by(tmp_path, feature(polygon(ring, hole), name="yard"))
    expected = cells((0, 7, 0, 7))
    expected[3:5, 3:5] = False
    assert np.array_equal(out.blocked, expected)


def test_a_multipolygon_blocks_each_part(tmp_path):
    geometry = {"type": "MultiPolygon", "coordinates": [[box_ring(-45, -45, -35, -35)], [box_ring(35, 35, 45, 45)]]}
    out, _ = blocked_by(tmp_path, feature(geometry, name="two"))
    assert np.array_equal(out.blocked, cells((0, 1, 0, 1), (8, 9, 8, 9)))


def test_a_zone_one_metre_wide_blocks_every_cell_it_crosses(tmp_path):
    # x 22..23 m lies inside the cells of column 7 (x 20..30); y -45..45: rows 0..9. Thinner than a cell: blocks.
    out, _ = blocked_by(tmp_path, feature(polygon(box_ring(22, -45, 23, 45)), name="strip"))
    assert np.array_equal(out.blocked, cells((7, 7, 0, 9)))


def test_a_zone_smaller_than_a_cell_blocks_the_cell_it_lies_in(tmp_path):
    out, _ = blocked_by(tmp_path, feature(polygon(box_ring(2, 2, 3, 3)), name="mast"))
    assert np.array_equal(out.blocked, cells((5, 5, 5, 5)))


def test_a_thin_diagonal_zone_blocks_the_cells_its_line_crosses(tmp_path):
    # A sliver along the line from (-45, -42) to (45, -12) (y = -27 + x / 3), 0.2 m thick: exactly the cells that
    # line crosses, found by hand from where it meets each column's edges.
    a, b = (-45.0, -42.0), (45.0, -12.0)
    ring = lonlat([a, b, (b[0], b[1] + 0.2), (a[0], a[1] + 0.2), a])
    out, _ = blocked_by(tmp_path, feature(polygon(ring), name="wire"))
    # Column i spans x from max(-45, -50 + 10 i) to min(45, -40 + 10 i); the sliver there spans y from the line at
    # its left edge to 0.2 m above the line at its right edge.
    expected = np.zeros((10, 10), bool)
    for i in range(10):
        y_in, y_out = -27 + max(-45, -50 + 10 * i) / 3, -27 + min(45, -40 + 10 * i) / 3 + 0.2
        for j in range(10):
            expected[i, j] = -50 + 10 * j <= y_out and y_in <= -40 + 10 * j
    assert np.array_equal(out.blocked, expected)
    assert expected.sum() == 13  # 10 columns, 3 of which the line crosses a row line in (y = -40, -30, -20)


def test_a_zone_across_the_map_edge_blocks_the_cells_inside_the_map(tmp_path):
    # x -75..-15 (cells 0..3 inside the map), y 15..75 (cells 6..9 inside).
    out, report = blocked_by(tmp_path, feature(polygon(box_ring(-75, 15, -15, 75)), name="edge"))
    assert np.array_equal(out.blocked, cells((0, 3, 6, 9)))
    assert not report.warnings


def test_a_zone_outside_the_map_is_a_warning_not_an_error(tmp_path):
    out, report = blocked_by(
        tmp_path, feature(polygon(box_ring(200, 200, 300, 300)), name="far"),
        feature(polygon(box_ring(-45, -45, -35, -35)), name="near"),
    )  # fmt: skip
    assert np.array_equal(out.blocked, cells((0, 1, 0, 1)))
    assert [p.name for p in report.placed] == ["near"]
    assert report.warnings == (
        "the no-fly zone 'far' (zones.geojson #0) lies entirely outside the map; it blocks nothing.",
    )
    alone, report = blocked_by(tmp_path, feature(polygon(box_ring(200, 200, 300, 300)), name="far"))
    assert alone.blocked is None and report.placed == ()


def test_the_rule_is_closed_squares_against_the_closed_zone():
    # In the map frame, without projection: a square whose edges lie on cell lines touches the cells beyond them.
    grid = served_map()
    assert np.array_equal(shape_cells(grid, shapely.box(-30.0, -30.0, -10.0, -10.0)), cells((1, 4, 1, 4)))
    # A vertex on a cell corner touches the four cells around it: (0, 0) is the corner of cells 4 and 5 both ways.
    triangle = shapely.Polygon([(0.0, 0.0), (5.0, 5.0), (5.0, 0.0)])
    assert np.array_equal(shape_cells(grid, triangle), cells((4, 5, 4, 5)))
    away = shapely.Polygon([(1.0, 1.0), (5.0, 5.0), (5.0, 1.0)])  # the same, 1 m off the corner: one cell
    assert np.array_equal(shape_cells(grid, away), cells((5, 5, 5, 5)))
    # A disc touching a cell's edge at one point blocks it: radius 15 around (5, 5) reaches x = -10, the edge of
    # cell 3, and so on each side; cells 4..6 both ways are within it, (3, 4) is 15.8 m away.
    disc = disc_cells(grid, 5.0, 5.0, 15.0)
    assert disc[3, 5] and disc[7, 5] and disc[5, 3] and disc[5, 7] and not disc[3, 4] and disc.sum() == 3 * 3 + 4


def test_a_circle_blocks_the_cells_within_its_radius(tmp_path):
    # A 25 m circle at the anchor (0, 0): cells 2..7 along each axis, whose nearest points lie 0, 10 or 20 m away;
    # the four corner cells, 20 m away on both axes (28.3 m), are outside.
    out, report = blocked_by(tmp_path, feature({"type": "Point", "coordinates": [11.0, 48.0]}, name="pad", radius_m=25))
    expected = cells((2, 7, 2, 7))
    for i, j in ((2, 2), (2, 7), (7, 2), (7, 7)):
        expected[i, j] = False
    assert np.array_equal(out.blocked, expected) and expected.sum() == 32
    info = out.obstacles.items[0].info
    assert info["circle"] == {"lat": 48.0, "lon": 11.0, "radius_m": 25.0}
    assert math.isclose(info["area_m2"], math.pi * 25**2)
    # Its geometry, for figures and pages, is a polygon in WGS 84 within a few cm of the circle.
    ring = np.array(info["geometry"]["coordinates"][0])
    x, y = FRAME.from_latlon(ring[:, 1], ring[:, 0])
    assert info["geometry"]["type"] == "Polygon" and np.allclose(np.hypot(x, y), 25.0, atol=0.01)


def test_an_obstacle_keeps_its_zone_in_wgs84_and_its_limits(tmp_path):
    ring = box_ring(15, -35, 45, -15)
    out, _ = blocked_by(
        tmp_path, feature(polygon(ring), name="school", reason="sensitive", lower_m=0, upper_m=120),
        grid=served_map(height_m=60.0),
    )  # fmt: skip
    info = out.obstacles.items[0].info
    assert info["geometry"]["type"] == "Polygon"
    assert np.allclose(info["geometry"]["coordinates"][0], ring)
    assert (info["lower_m"], info["upper_m"], info["reason"], info["circle"]) == (0.0, 120.0, "sensitive", None)
    assert info["source"] == "zones.geojson #0"
    assert math.isclose(info["area_m2"], 600.0, rel_tol=1e-6)


# -- Heights: a volume's layers, a map's height ---------------------------------------------------------------


def test_a_volume_blocks_the_layers_between_floor_and_ceiling(tmp_path):
    vol = served_volume([30.0, 60.0, 90.0, 120.0, 150.0])
    square = polygon(box_ring(15, -35, 45, -15))
    out, report = blocked_by(
        tmp_path, feature(square, name="band", lower_m=60, upper_m=120),
        feature(polygon(box_ring(-45, -45, -35, -35)), name="low", upper_m=30),
        grid=vol,
    )  # fmt: skip
    band = out.obstacles.items[0].mask(vol.shape)
    assert [bool(band[:, :, k].any()) for k in range(5)] == [False, True, True, True, False]  # 60 <= z <= 120
    assert np.array_equal(band[:, :, 2], cells((6, 9, 1, 3)))
    low = out.obstacles.items[1].mask(vol.shape)
    assert [bool(low[:, :, k].any()) for k in range(5)] == [True, False, False, False, False]
    assert report.placed[0].heights_m == (60.0, 90.0, 120.0) and report.placed[0].cells == 36
    assert (
        report.lines()[0]
        == "the no-fly zone 'band' blocks 36 cells, 12 ground cells (on 3 layers, 60 to 120 m; 60 to 120 m AGL)"
    )


def test_a_zone_between_two_layers_blocks_nothing_and_says_so(tmp_path):
    vol = served_volume([30.0, 60.0])
    out, report = blocked_by(
        tmp_path, feature(polygon(box_ring(15, -35, 45, -15)), name="gap", lower_m=35, upper_m=55), grid=vol
    )
    assert out.blocked is None
    assert report.warnings == (
        "the no-fly zone 'gap' (35 to 55 m AGL) lies above or below the map's layers (30, 60 m); it blocks nothing.",
    )


def test_a_map_made_at_a_height_takes_the_zones_at_that_height(tmp_path):
    zones = (
        feature(polygon(box_ring(15, -35, 45, -15)), name="under", upper_m=120),
        feature(polygon(box_ring(-45, -45, -35, -35)), name="over", lower_m=150),
    )
    out, report = blocked_by(tmp_path, *zones, grid=served_map(height_m=120.0))
    assert np.array_equal(out.blocked, cells((6, 9, 1, 3)))  # the ceiling is inclusive: 120 <= 120
    assert [p.name for p in report.placed] == ["under"] and len(report.warnings) == 1
    assert "'over'" in report.warnings[0] and "height (120 m)" in report.warnings[0]
    assert not report.notes


def test_a_map_of_no_height_applies_every_zone_whole_and_says_so(tmp_path):
    zones = (
        feature(polygon(box_ring(15, -35, 45, -15)), name="under", upper_m=120),
        feature(polygon(box_ring(-45, -45, -35, -35)), name="over", lower_m=150),
    )
    out, report = blocked_by(tmp_path, *zones)
    assert np.array_equal(out.blocked, cells((6, 9, 1, 3), (0, 1, 0, 1)))
    assert report.notes[0].startswith("the map has no height (metadata height_m), so each zone is applied whole")
    assert report.placed[0].heights_m is None and "applied whole" in report.lines()[0]


def test_amsl_limits_take_the_grounds_elevation(tmp_path):
    vol = served_volume([30.0, 60.0, 90.0, 120.0, 150.0])
    zone = feature(
        polygon(box_ring(15, -35, 45, -15)), name="tma", lowerLimit=400, upperLimit=500, uomDimensions="M",
        lowerVerticalReference="AMSL", upperVerticalReference="AMSL",
    )  # fmt: skip
    # 400 and 500 m AMSL over ground at 340 m AMSL: 60 to 160 m above it.
    out, _ = blocked_by(tmp_path, zone, grid=vol, ground_amsl_m=340.0)
    band = out.obstacles.items[0].mask(vol.shape)
    assert [bool(band[:, :, k].any()) for k in range(5)] == [False, True, True, True, True]
    assert (out.obstacles.items[0].info["lower_m"], out.obstacles.items[0].info["upper_m"]) == (60.0, 160.0)
    with pytest.raises(InvalidInputError) as err:
        blocked_by(tmp_path, zone, grid=vol)
    assert str(err.value) == (
        "the zone 'tma' has limits above mean sea level (AMSL), which need the ground's elevation; give it "
        "(ground_amsl_m), or limits above the ground (AGL)."
    )


def test_feet_are_converted_and_a_ceiling_in_feet_is_inclusive(tmp_path):
    vol = served_volume([120.0, 121.92, 150.0])
    zone = feature(polygon(box_ring(15, -35, 45, -15)), name="ft", upperLimit=400, uomDimensions="FT")
    out, _ = blocked_by(tmp_path, zone, grid=vol)
    band = out.obstacles.items[0].mask(vol.shape)
    assert [bool(band[:, :, k].any()) for k in range(3)] == [True, True, False]  # 400 ft = 121.92 m


# -- ED-269, other CRSs, GeoPackage ---------------------------------------------------------------------------


def test_an_ed269_zone_list_is_read_volume_by_volume():
    airspace = read(f"{DATA}/ed269.json")
    assert [z.name for z in airspace] == ["clinic", "stadium #1", "stadium #2"]
    clinic, circle, tma = airspace.zones
    assert (clinic.lower_m, clinic.upper_m, clinic.reason) == (0.0, 120.0, "SENSITIVE, EMERGENCY")
    assert circle.circle == (48.0, 11.0, 25.0) and math.isclose(circle.upper_m, 121.92)
    assert (tma.lower_ref, tma.upper_ref) == ("AMSL", "AMSL") and math.isclose(tma.lower_m, 457.2)
    vol = served_volume([60.0, 100.0, 200.0])
    out, report = apply(vol, airspace, ground_amsl_m=400.0)  # the triangle: 57.2 to 209.6 m above the ground
    masks = {ob.name: ob.mask(vol.shape) for ob in out.obstacles.items}
    assert np.array_equal(masks["clinic"][:, :, 0], cells((1, 4, 1, 3))) and not masks["clinic"][:, :, 2].any()
    assert masks["stadium #1"][:, :, 1].sum() == 32 and not masks["stadium #1"][:, :, 2].any()
    # The triangle (15, -45), (45, -45), (45, -25): by hand, cell (6, 0), (7, 0..1), (8, 0..2), (9, 0..2).
    triangle = np.zeros((10, 10), bool)
    triangle[6, 0] = triangle[7, :2] = triangle[8, :3] = triangle[9, :3] = True
    assert all(np.array_equal(masks["stadium #2"][:, :, k], triangle) for k in range(3))
    assert len(report.placed) == 3


def test_a_zone_in_another_crs_is_reprojected(tmp_path):
    # A map in UTM 32N and a GeoJSON of the 2008 draft whose crs is UTM 32N: the same cells as the metres say.
    utm = GeoFrame.of_crs("EPSG:32632")
    grid = QualityMap.from_outage(np.zeros((10, 10), bool), 10.0, origin_m=(650_000.0, 5_300_000.0), frame=utm)
    ring = [[650_015.0, 5_300_015.0], [650_045.0, 5_300_015.0], [650_045.0, 5_300_035.0], [650_015.0, 5_300_035.0],
            [650_015.0, 5_300_015.0]]  # fmt: skip
    crs = {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32632"}}
    path = write_zones(tmp_path, feature(polygon(ring), name="utm"), crs=crs)
    zone = read(path).zones[0]
    assert 10.9 < zone.geometry.centroid.x < 11.1 and 47.8 < zone.geometry.centroid.y < 47.9  # lon/lat now
    out, _ = apply(grid, read(path))
    assert np.array_equal(out.blocked, cells((1, 4, 1, 3)))


def test_a_geopackage_layer_is_read_and_reprojected(tmp_path):
    raw = pytest.importorskip("pyogrio.raw")
    utm = GeoFrame.of_crs("EPSG:32632")
    grid = QualityMap.from_outage(np.zeros((10, 10), bool), 10.0, origin_m=(650_000.0, 5_300_000.0), frame=utm)
    square = shapely.box(650_015.0, 5_300_015.0, 650_045.0, 5_300_035.0)
    path = tmp_path / "zones.gpkg"
    raw.write(  # pyogrio's own writer: no geopandas needed
        path, geometry=np.array([shapely.to_wkb(square)], dtype=object),
        field_data=[np.array(["depot"], dtype=object), np.array([90.0])], fields=["name", "upper_m"],
        geometry_type="Polygon", crs="EPSG:32632", driver="GPKG",
    )  # fmt: skip
    airspace = read(path)
    assert [(z.name, z.upper_m) for z in airspace] == [("depot", 90.0)]
    out, _ = apply(grid, airspace)
    assert np.array_equal(out.blocked, cells((1, 4, 1, 3)))


def test_the_zones_are_kept_with_the_map_file(tmp_path):
    out, _ = blocked_by(tmp_path, feature({"type": "Point", "coordinates": [11.0, 48.0]}, name="pad", radius_m=25))
    out.save(tmp_path / "m.npz")
    back = QualityMap.load(tmp_path / "m.npz")
    assert np.array_equal(back.blocked, out.blocked)
    assert back.obstacles.items[0].info == json.loads(json.dumps(out.obstacles.items[0].info))


def test_reprs_are_short():
    zone = Zone.circle_at("pad", 48.0, 11.0, 150.0, upper_m=120.0)
    assert repr(zone) == "Zone('pad', circle, up to 120 m AGL)"
    assert repr(Airspace((zone, zone))) == "Airspace(2 zones: 'pad', 'pad')"
    assert repr(read(f"{DATA}/helipad.geojson")) == "Airspace(1 zone: 'helipad')"


# -- Bad input: one sentence each -----------------------------------------------------------------------------

SQUARE = polygon(box_ring(15, -35, 45, -15))


def test_a_self_intersecting_polygon_is_repaired_and_said(tmp_path):
    bowtie = lonlat([(-45, -45), (45, 45), (45, -45), (-45, 45), (-45, -45)])
    airspace = read(write_zones(tmp_path, feature(polygon(bowtie), name="bowtie")))
    assert airspace.zones[0].repaired and airspace.zones[0].geometry.geom_type == "MultiPolygon"
    out, report = apply(served_map(height_m=100.0), airspace)
    assert report.notes == (
        "the zone 'bowtie' (zones.geojson #0) was self-intersecting; it was repaired with make_valid (its area is "
        "where the ring encloses, the crossing split into parts).",
    )
    # The two triangles meeting at (0, 0): the cells along both diagonals and between them, left and right.
    assert out.blocked[0, 5] and out.blocked[9, 5] and not out.blocked[5, 0] and not out.blocked[5, 9]


@pytest.mark.parametrize(
    ("props", "geometry", "message"),
    [
        ({"name": "z", "lower_m": 120, "upper_m": 60}, SQUARE,
         "feature 0 ('z'): its upper limit 60 m is below its lower limit 120 m (AGL)."),
        ({"name": "z", "upperLimit": 100, "uomDimensions": "KM"}, SQUARE,
         "feature 0 ('z'): unknown uomDimensions 'KM'; use M or FT."),
        ({"name": "z", "upperLimit": 100}, SQUARE,
         "feature 0 ('z'): upperLimit needs its unit, uomDimensions (M or FT)."),
        ({"name": "z", "upper_m": 100, "upperVerticalReference": "QNH"}, SQUARE,
         "feature 0 ('z'): unknown upperVerticalReference 'QNH'; use AGL or AMSL."),
        ({"name": "z", "upper_m": 100, "upperVerticalReference": "WGS84"}, SQUARE,
         "feature 0 ('z'): upperVerticalReference WGS84 (above the ellipsoid) differs from AMSL by the geoid's "
         "undulation, and skyroute has no geoid model; give the limit above the ground (AGL) or mean sea level "
         "(AMSL)."),
        ({"name": "z", "upper_m": 100, "upperLimit": 100, "uomDimensions": "M"}, SQUARE,
         "feature 0 ('z'): give upper_m (metres) or upperLimit (in uomDimensions), not both."),
        ({"name": "z", "upper_m": "high"}, SQUARE, "feature 0 ('z'): upper_m must be a number, got 'high'."),
        ({"name": "z"}, {"type": "Point", "coordinates": [11.0, 48.0]},
         "feature 0 ('z') is a Point without radius_m; a circular zone needs its radius in metres."),
        ({"name": "z", "radius_m": -5}, {"type": "Point", "coordinates": [11.0, 48.0]},
         "feature 0 ('z'): its radius_m must be a positive number of metres."),
        ({"name": "z"}, {"type": "LineString", "coordinates": [[11.0, 48.0], [11.1, 48.1]]},
         "feature 0 ('z') is a LineString; a zone is a Polygon, a MultiPolygon, or a Point with radius_m."),
        ({"name": "z"}, None, "feature 0 ('z') has no geometry."),
        ({"name": "z"}, {"type": "Polygon", "coordinates": [[[48.0, 11.0], [48.0, 200.0], [49.0, 11.0], [48.0, 11.0]]]},
         "feature 0 ('z'): its coordinates are not WGS 84 longitudes and latitudes (GeoJSON is lon/lat, RFC 7946)."),
        ({"name": "z"}, {"type": "Polygon", "coordinates": [[[11.0, 48.0], [11.1, 48.0], [11.2, 48.0], [11.0, 48.0]]]},
         "feature 0 ('z'): its polygon encloses no area."),
        ({"name": "z"}, {"type": "Polygon", "coordinates": "ring"},
         "feature 0 ('z'): its Polygon coordinates are not rings of [lon, lat] positions."),
    ],
)  # fmt: skip
def test_a_bad_zone_is_one_sentence(tmp_path, props, geometry, message):
    path = write_zones(tmp_path, feature(geometry, **props))
    with pytest.raises(InvalidInputError) as err:
        read(path)
    assert str(err.value) == f"{path}: {message}"


@pytest.mark.parametrize(
    ("name", "content", "message"),
    [
        ("z.geojson", "", "the file is empty."),
        ("z.geojson", "   \n", "the file is empty."),
        ("z.geojson", "<kml></kml>", "not GeoJSON (the file is not JSON)."),
        ("z.geojson", '{"type": "Topology"}',
         "not GeoJSON (a FeatureCollection or a Feature) nor an ED-269 UASZoneList."),
        ("z.geojson", "[1, 2]", "not GeoJSON (a FeatureCollection or a Feature) nor an ED-269 UASZoneList."),
        ("z.geojson", '{"type": "FeatureCollection", "features": []}', "the file holds no zones."),
        ("z.geojson", '{"features": [{"type": "Polygon"}]}',
         "feature 0 is neither a GeoJSON Feature nor an ED-269 zone."),
        ("z.json", '{"features": [{"name": "e", "geometry": [{"horizontalProjection": {"type": "Circle", '
         '"center": [11, 48]}}]}]}', "feature 0 ('e'): an ED-269 Circle needs its radius in metres."),
        ("z.json", '{"features": [{"name": "e", "geometry": [{"uomDimensions": "M"}]}]}',
         "feature 0 ('e'): a volume of an ED-269 zone needs its horizontalProjection."),
        ("z.kml", "<kml></kml>", "not a zones file skyroute reads; use .geojson, .json, .gpkg, .shp."),
        ("z.gpkg", "not a database", "not a readable GeoPackage."),
        ("z.geojson", b"\xff\xfe\x00", "not a readable text file (GeoJSON is UTF-8 JSON)."),
    ],
)  # fmt: skip
def test_a_bad_file_is_one_sentence(tmp_path, name, content, message):
    path = tmp_path / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    with pytest.raises(InvalidInputError) as err:
        read(path)
    assert str(err.value) == f"{path}: {message}"


def test_a_missing_file_and_a_map_without_a_frame_are_one_sentence(tmp_path):
    with pytest.raises(InvalidInputError, match=r"no such zones file\.$"):
        read(tmp_path / "none.geojson")
    with pytest.raises(InvalidInputError) as err:
        apply(served_map(frame=None), read(f"{DATA}/helipad.geojson"))
    assert str(err.value).startswith(
        "placing no-fly zones on a map needs the map's geo frame, and this map has none; give it one (anchor or crs)"
    )


def test_upper_below_lower_once_both_are_above_the_ground(tmp_path):
    zone = feature(SQUARE, name="mixed", lower_m=100, upper_m=420, upperVerticalReference="AMSL")
    airspace = read(write_zones(tmp_path, zone))  # AGL against AMSL: not comparable until the ground is known
    with pytest.raises(InvalidInputError) as err:
        apply(served_map(), airspace, ground_amsl_m=340.0)
    assert str(err.value) == (
        "the zone 'mixed': its upper limit (80 m above the ground) is below its lower limit (100 m)."
    )


def test_a_name_held_twice_is_a_warning(tmp_path):
    zone = feature(polygon(box_ring(15, -35, 45, -15)), name="school")
    once, _ = blocked_by(tmp_path, zone)
    twice, report = apply(once, read(write_zones(tmp_path, zone)))
    assert [ob.name for ob in twice.obstacles.items] == ["school", "school"]
    assert report.warnings == (
        "the map holds more than one obstacle named 'school'; a message naming it may mean any.",
    )
    _, report = blocked_by(tmp_path, zone, feature(polygon(box_ring(-45, -45, -35, -35)), name="school"))
    assert len(report.warnings) == 1
