import json

import numpy as np
import pytest

from skyroute import InvalidInputError, InvalidMapError, QualityMap


def test_threshold_is_strict():
    qm = QualityMap.from_sinr([[-3.0, -3.0001], [5.0, -10.0]], threshold_db=-3.0)
    assert qm.outage.tolist() == [[False, True], [False, True]]


def test_nan_in_sinr_names_count_and_first_cell():
    sinr = np.zeros((4, 5))
    sinr[2, 3] = np.nan
    sinr[3, 0] = np.inf
    with pytest.raises(InvalidMapError, match=r"2 NaN or infinite values; the first is at cell \(2, 3\)"):
        QualityMap.from_sinr(sinr)


@pytest.mark.parametrize("bad", [np.zeros(3), np.zeros((0, 4)), np.zeros((2, 2, 2))])
def test_a_map_must_be_a_non_empty_grid(bad):
    with pytest.raises(InvalidMapError):
        QualityMap.from_sinr(bad)


def test_cell_and_centre_are_inverse():
    qm = QualityMap.from_outage(np.zeros((6, 4), bool), resolution_m=10.0, origin_m=(100.0, -50.0))
    assert qm.center_of(0, 0) == (105.0, -45.0)
    assert qm.cell_of(105.0, -45.0) == (0, 0)
    assert qm.cell_of(159.99, -10.01) == (5, 3)
    for i in range(6):
        for j in range(4):
            assert qm.cell_of(*qm.center_of(i, j)) == (i, j)
    with pytest.raises(InvalidInputError, match="outside the map, which spans x 100 to 160 m"):
        qm.cell_of(160.0, 0.0)


@pytest.mark.parametrize("suffix", [".npz", ".npy", ".csv"])
def test_save_and_load_round_trip(tmp_path, suffix):
    rng = np.random.default_rng(1)
    qm = QualityMap.from_sinr(
        rng.normal(-2, 4, (7, 5)),
        resolution_m=10.0,
        threshold_db=-3.0,
        origin_m=(0.0, 0.0) if suffix == ".npy" else (250.0, 40.0),
    )
    path = tmp_path / f"map{suffix}"
    qm.save(path)
    back = QualityMap.load(path)
    assert back.shape == qm.shape
    assert np.array_equal(back.outage, qm.outage)
    np.testing.assert_allclose(back.sinr_db, qm.sinr_db, rtol=1e-6, atol=1e-6)
    assert back.resolution_m == qm.resolution_m and back.origin_m == qm.origin_m
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary left behind


def test_npz_keeps_a_bare_outage_mask(tmp_path):
    qm = QualityMap.from_outage(np.eye(3, dtype=bool), resolution_m=5.0, metadata={"note": "x"})
    qm.save(tmp_path / "m.npz")
    back = QualityMap.load(tmp_path / "m.npz")
    assert back.sinr_db is None and back.metadata["note"] == "x" and np.array_equal(back.outage, qm.outage)


def test_plain_csv_matrix_is_read_north_row_first(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("1,2,3\n-9,-9,4\n")  # north row first
    qm = QualityMap.load(path, resolution_m=10.0)
    assert qm.shape == (3, 2)
    assert qm.sinr_db[:, 1].tolist() == [1.0, 2.0, 3.0]  # j = 1 is the northern row
    assert qm.outage[:, 0].tolist() == [True, True, False]


def test_csv_points_on_a_regular_grid(tmp_path):
    path = tmp_path / "p.csv"
    path.write_text("x_m,y_m,sinr_db\n15,5,1\n5,5,-4\n5,15,0\n15,15,2\n")
    qm = QualityMap.load(path)
    assert qm.shape == (2, 2) and qm.resolution_m == 10.0 and qm.origin_m == (0.0, 0.0)
    assert qm.sinr_db.tolist() == [[-4.0, 0.0], [1.0, 2.0]]


@pytest.mark.parametrize(
    "text, message",
    [
        ("", "empty"),
        ("1,2,3\n4,5\n", "ragged: line 2 has 2 values, line 1 has 3"),
        ("1,2\nx,4\n", "line 2, column 1 is not a number"),
        ("x_m,y_m,sinr_db\n5,5,1\n15,5,1\n5,15,1\n", "1 points of the 2 x 2 grid are missing"),
        ("x_m,y_m,sinr_db\n5,5,1\n12,5,1\n25,5,1\n5,15,1\n", "not on a regular grid"),
        ("lon,lat,v\n1,2,3\n", "must have the columns x_m,y_m,sinr_db"),
        ("1,nan\n2,3\n", "NaN or infinite"),
    ],
)
def test_bad_csv_files_are_refused(tmp_path, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(InvalidMapError) as info:
        QualityMap.load(path)
    assert message in str(info.value) and str(path) in str(info.value)


def test_a_csv_grid_too_large_for_memory_is_refused_before_allocating(tmp_path):
    path = tmp_path / "huge.csv"
    path.write_text("x_m,y_m,sinr_db\n0,0,1\n1,0,1\n0,1,1\n1e7,1e7,1\n")
    with pytest.raises(InvalidMapError, match=r"10000001 x 10000001 cells would need [0-9.]+ GiB"):
        QualityMap.load(path)


def test_a_movingai_header_too_large_for_memory_is_refused(tmp_path):
    path = tmp_path / "huge.map"
    path.write_text("type octile\nheight 9000000\nwidth 9000000\nmap\n...\n")
    with pytest.raises(InvalidMapError, match="9000000 x 9000000 cells would need"):
        QualityMap.load(path)


def test_unknown_and_missing_files(tmp_path):
    with pytest.raises(InvalidMapError, match="no such map file"):
        QualityMap.load(tmp_path / "nope.npz")
    (tmp_path / "m.bmp").write_bytes(b"BM")
    with pytest.raises(InvalidMapError, match="unknown map format '.bmp'"):
        QualityMap.load(tmp_path / "m.bmp")
    (tmp_path / "m.tif").write_bytes(b"II*")
    with pytest.raises(InvalidMapError, match="not a readable GeoTIFF"):
        QualityMap.load(tmp_path / "m.tif")
    (tmp_path / "m.npz").write_bytes(b"not a zip")
    with pytest.raises(InvalidMapError, match="not a readable .npz"):
        QualityMap.load(tmp_path / "m.npz")


def test_radio_map_npz_is_read_with_its_threshold(tmp_path):
    x = np.array([5.0, 15.0, 25.0])
    y = np.array([105.0, 115.0])
    sinr = np.array([[-4.0, 0.0], [1.0, -2.5], [3.0, -3.5]])
    scenario = {"quality": {"threshold_db": -2.0}}
    np.savez(
        tmp_path / "r.npz",
        sinr_db=sinr,
        x_m=x,
        y_m=y,
        serving_cell=np.zeros((3, 2), int),
        rsrp_dbm=sinr,
        scenario=np.array(json.dumps(scenario)),
    )
    qm = QualityMap.load(tmp_path / "r.npz")
    assert qm.origin_m == (0.0, 100.0) and qm.resolution_m == 10.0 and qm.threshold_db == -2.0
    assert qm.outage.tolist() == [[True, False], [False, True], [False, True]]
