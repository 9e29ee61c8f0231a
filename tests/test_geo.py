"""The geo frame: conversions against independent routes, frames in files, points in degrees."""

import math

import numpy as np
import pymap3d.vincenty as vincenty
import pyproj
import pytest
from conftest import run_cli as run
from hypothesis import given, settings
from hypothesis import strategies as st

from skyroute import InvalidInputError, QualityMap
from skyroute.geo import GeoFrame


@settings(max_examples=60, deadline=None)
@given(
    lat0=st.floats(-80, 80),
    lon0=st.floats(-179, 179),
    distance_m=st.floats(0, 20_000),
    azimuth_deg=st.floats(0, 360, exclude_max=True),
)
def test_anchor_frame_agrees_with_a_geodesic_from_the_anchor_to_a_centimetre(lat0, lon0, distance_m, azimuth_deg):
    # Azimuthal equidistant: the point at (x, y) lies at geodesic distance hypot(x, y) on bearing atan2(x, y).
    a = math.radians(azimuth_deg)
    x, y = distance_m * math.sin(a), distance_m * math.cos(a)
    lat, lon = GeoFrame.at(lat0, lon0).to_latlon(x, y)
    ref_lat, ref_lon = vincenty.vreckon(lat0, lon0, distance_m, azimuth_deg)
    ref_lon = (float(ref_lon) + 180.0) % 360.0 - 180.0
    gap_m, _ = vincenty.vdist(float(lat), float(lon), float(ref_lat), ref_lon)
    assert float(gap_m) < 0.01


@settings(max_examples=40, deadline=None)
@given(x=st.floats(-20_000, 20_000), y=st.floats(-20_000, 20_000), lat0=st.floats(-70, 70), lon0=st.floats(-170, 170))
def test_anchor_frame_round_trips_to_a_millimetre(x, y, lat0, lon0):
    f = GeoFrame.at(lat0, lon0)
    back = f.from_latlon(*f.to_latlon(x, y))
    assert abs(float(back[0]) - x) < 1e-3 and abs(float(back[1]) - y) < 1e-3


def test_crs_frame_agrees_with_a_second_pyproj_pipeline():
    utm = pyproj.Proj("+proj=utm +zone=32 +ellps=WGS84 +units=m")
    rng = np.random.default_rng(3)
    e = 690_000 + rng.uniform(-20_000, 20_000, 50)
    n = 5_334_000 + rng.uniform(-20_000, 20_000, 50)
    lat, lon = GeoFrame.of_crs("EPSG:32632").to_latlon(e, n)
    ref_lon, ref_lat = utm(e, n, inverse=True)
    gap_m, _ = vincenty.vdist(lat, lon, ref_lat, ref_lon)
    assert np.max(gap_m) < 0.01


def test_east_is_a_larger_longitude_and_north_a_larger_latitude():
    f = GeoFrame.at(52.5, 13.4)
    lat_e, lon_e = f.to_latlon(500.0, 0.0)
    lat_n, lon_n = f.to_latlon(0.0, 500.0)
    assert lon_e > 13.4 and abs(lat_e - 52.5) < 1e-4 and lat_n > 52.5 and abs(lon_n - 13.4) < 1e-9


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: GeoFrame.at(91.0, 0.0), "latitude of the anchor must be between -90 and 90"),
        (lambda: GeoFrame.at(10.0, 200.0), "longitude of the anchor must be between -180 and 180"),
        (lambda: GeoFrame.of_crs("EPSG:999999"), "unknown CRS"),
        (lambda: GeoFrame.of_crs("EPSG:4326"), "is not projected"),
        (lambda: GeoFrame.at(0, 0).from_latlon(95.0, 0.0), "latitude of the point must be between"),
    ],
)
def test_bad_frames_and_points_are_one_sentence(make, message):
    with pytest.raises(InvalidInputError, match=message):
        make()


def test_the_frame_travels_in_npz(tmp_path):
    qm = QualityMap.from_outage(np.zeros((4, 3), bool), 10.0, (5.0, -5.0)).with_frame(GeoFrame.at(48.0, 11.0))
    qm.save(tmp_path / "m.npz")
    assert QualityMap.load(tmp_path / "m.npz").frame == GeoFrame.at(48.0, 11.0)
    crs = qm.with_frame(GeoFrame.of_crs("EPSG:32632"))
    crs.save(tmp_path / "c.npz")
    assert QualityMap.load(tmp_path / "c.npz").frame == GeoFrame(crs="EPSG:32632")


def test_a_point_in_degrees_lands_in_its_cell():
    f = GeoFrame.at(48.0, 11.0)
    qm = QualityMap.from_outage(np.zeros((10, 10), bool), 10.0, (0.0, 0.0)).with_frame(f)
    lat, lon = f.to_latlon(35.0, 72.0)
    assert qm.cell_of_latlon(float(lat), float(lon)) == (3, 7)


def _framed_map(tmp_path, frame=True):
    sinr = np.full((20, 20), 5.0)
    sinr[8:12, 2:18] = -10.0
    qm = QualityMap.from_sinr(sinr, 10.0, origin_m=(0.0, 0.0), metadata={"height_m": 120.0})
    if frame:
        qm = qm.with_frame(GeoFrame.at(48.0, 11.0))
    path = tmp_path / "m.npz"
    qm.save(path)
    return path, qm


def test_plan_geo_from_and_to(capsys, tmp_path):
    path, qm = _framed_map(tmp_path)
    lat0, lon0 = qm.frame.to_latlon(5.0, 5.0)
    lat1, lon1 = qm.frame.to_latlon(195.0, 195.0)
    out = tmp_path / "f.json"
    code, _, err = run(capsys, "plan", path, "--geo", "--from", lat0, lon0, "--to", lat1, lon1, "--json", out)
    assert code == 0, err
    import json

    doc = json.loads(out.read_text())
    assert doc["cells"][0] == [0, 0] and doc["cells"][-1] == [19, 19]
    assert doc["frame"] == {"anchor": [48.0, 11.0]} and doc["height_m"] == 120.0
    assert len(doc["sinr_db"]) == len(doc["cells"]) and doc["sinr_db"][0] == 5.0


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (("--crs", "EPSG:999999", "--geo", "--from", 48, 11, "--to", 48, 11), "unknown CRS"),
        (("--geo", "--from", 95, 11, "--to", 48, 11), "latitude of the point must be between -90 and 90"),
        (("--geo", "--from", 48.5, 11, "--to", 48, 11), "lies outside the map"),
    ],
)
def test_bad_geo_points_are_one_sentence_and_write_nothing(capsys, tmp_path, extra, message):
    path, _ = _framed_map(tmp_path)
    out = tmp_path / "f.plan"
    code, _, err = run(capsys, "plan", path, *extra, "--export", out)
    assert code == 1 and message in err and err.count("\n") == 1 and "Traceback" not in err
    assert not out.exists()


def test_geo_points_on_a_frameless_map_name_the_option(capsys, tmp_path):
    path, _ = _framed_map(tmp_path, frame=False)
    code, _, err = run(capsys, "plan", path, "--geo", "--from", 48, 11, "--to", 48, 11)
    assert code == 1 and "(--anchor or --crs)" in err
