"""Reading measurements: every format's round trip, the drive-test sample, ULog flights, and each bad input counted."""

from __future__ import annotations

import csv
import math
import re
import shutil
from datetime import UTC, datetime

import numpy as np
import pandas as pd
import pytest
from conftest import DATA, ROOT
from ulog_writer import GLOBAL_POSITION, GPS_POSITION, HOME_POSITION, write_ulog

from skyroute import InvalidInputError
from skyroute.geo import GeoFrame
from skyroute.measurements import COLUMNS, FORMAT_NAMES, FORMATS, RANGES, Measurements, read, write

SAMPLE = DATA / "measurements" / "60m.csv"
DOC = (ROOT / "docs" / "measurements.md").read_text()


# -- the documentation is the declarations --------------------------------------------------


def _doc_rows(heading: str) -> list[str]:
    """The rows of the first table after the line `heading` in docs/measurements.md."""
    after = DOC[DOC.index(heading) :]
    lines = after.splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("|"))
    rows = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        rows.append(line)
    return rows


def test_the_documented_schema_is_columns():
    assert _doc_rows("## The tidy table") == [f"| `{c.name}` | {c.dtype} | {c.help} |" for c in COLUMNS]


def test_the_documented_ranges_and_formats_are_the_registries():
    assert _doc_rows("The physical ranges are one table") == [
        f"| `{r.column}` | {r.low:g} | {r.high:g} | {r.source} |" for r in RANGES
    ]
    assert _doc_rows("The\nformats are one list") == [f"| `{f.name}` | {f.help} |" for f in FORMATS]
    assert "## Learning a map" in DOC


def test_the_issue_ranges():
    ranges = {r.column: (r.low, r.high) for r in RANGES}
    assert ranges["rsrp_dbm"] == (-156.0, -31.0)
    assert ranges["rsrq_db"] == (-43.0, 20.0)
    assert ranges["sinr_db"] == (-30.0, 50.0)


# -- tidy CSV and Parquet: round trips ----------------------------------------------------------


def _table(n: int = 6) -> Measurements:
    t0 = pd.Timestamp("2024-05-14T10:00:00.123456789Z")
    table = pd.DataFrame(
        {
            "time": pd.Series([t0 + pd.Timedelta(seconds=1.5 * k) for k in range(n)]).astype("datetime64[ns, UTC]"),
            "lat": 48.15 + np.arange(n) * 1.234567e-4,
            "lon": 11.58 - np.arange(n) * 9.87654321e-5,
            "alt_m": np.linspace(30.0, 31.0 / 3.0 + 30, n),
            "rsrp_dbm": -80.0 - np.arange(n) / 7.0,
            "rsrq_db": [-9.5, np.nan, -10.25, -11.0, -8.0, -7.5][:n],
            "sinr_db": np.linspace(-3.3, 12.1, n),
            "pci": pd.array([101, 101, None, 205, 205, 17][:n], dtype="Int64"),
            "cell_id": pd.array([12345601, 12345601, None, 12345702, 12345702, 2**35 + 1][:n], dtype="Int64"),
            "ground": [True, False, False, False, False, True][:n],
        }
    )
    neighbours = pd.DataFrame(
        {
            "row": np.array([0, 0, 2, 3, 3, 3], dtype=np.int64),
            "pci": pd.array([205, 17, 101, 101, 17, 33], dtype="Int64"),
            "rsrp_dbm": [-90.5, -95.0, -88.0, -91.0, -99.5, -101.0],
            "rsrq_db": [-12.0, np.nan, -13.5, -14.0, -15.0, np.nan],
        }
    )
    return Measurements(table, neighbours)


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_the_tidy_files_round_trip(tmp_path, suffix):
    meas = _table()
    back = read(write(meas, tmp_path / f"m{suffix}"))
    pd.testing.assert_frame_equal(back.table, meas.table)
    pd.testing.assert_frame_equal(back.neighbours, meas.neighbours)
    assert back.dropped == {} and back.sources == (str(tmp_path / f"m{suffix}"),)
    assert back.summary() == "6 rows kept (2 rows of them on the ground, left out of learning)."


def test_a_tidy_file_in_a_map_frame_round_trips(tmp_path):
    table = pd.DataFrame({"x_m": [0.0, 12.5], "y_m": [3.0, -4.0], "alt_m": [60.0, 60.0], "sinr_db": [1.0, 2.0]})
    meas = Measurements(table)
    for suffix in (".csv", ".parquet"):
        back = read(write(meas, tmp_path / f"xy{suffix}"))
        pd.testing.assert_frame_equal(back.table, table)
        assert back.neighbours is None
        x, y = back.xy_m()
        assert x.tolist() == [0.0, 12.5] and y.tolist() == [3.0, -4.0]


def test_write_refuses_another_suffix(tmp_path):
    with pytest.raises(InvalidInputError, match="written as .csv or .parquet"):
        write(_table(), tmp_path / "m.json")
    assert not (tmp_path / "m.json").exists()


# -- the drive-test sample ----------------------------------------------------------------------------


def _sample_rows():
    with open(SAMPLE, newline="") as f:
        return list(csv.DictReader(f))


def _when(text: str) -> float:
    return datetime.strptime(text, "%Y-%m-%d %H:%M:%S.%f").replace(tzinfo=UTC).timestamp()


def test_the_drive_test_sample_joins_each_sample_to_the_nearest_fix():
    meas = read(SAMPLE, alt_from_name=True)
    rows = _sample_rows()
    fixes = [(_when(r["Time"]), float(r["Latitude"]), float(r["Longitude"])) for r in rows if r["Latitude"]]
    samples = [r for r in rows if r["RSRP (LTE pcell)"]]
    assert len(rows) == 225 and len(fixes) == 110 and len(samples) == 115  # as the sample's README says
    expected = []
    for r in samples:
        t = _when(r["Time"])
        if r["Latitude"]:
            expected.append((t, float(r["Latitude"]), float(r["Longitude"]), r))
            continue
        dt, lat, lon = min((abs(ft - t), la, lo) for ft, la, lo in fixes)
        if dt <= 1.0:
            expected.append((t, lat, lon, r))
    assert len(expected) == 111 == len(meas)
    assert meas.dropped == {"without a position within 1 s": 4}
    table = meas.table
    got_t = (table["time"] - pd.Timestamp(0, tz="UTC")) / pd.Timedelta(seconds=1)
    np.testing.assert_allclose(got_t, [e[0] for e in expected], atol=1e-6)
    assert table["lat"].tolist() == [e[1] for e in expected]
    assert table["lon"].tolist() == [e[2] for e in expected]
    assert table["rsrp_dbm"].tolist() == [float(e[3]["RSRP (LTE pcell)"]) for e in expected]
    assert table["sinr_db"].tolist() == [float(e[3]["RS SNR"]) for e in expected]
    assert table["pci"].tolist() == [int(e[3]["PCI (LTE pcell)"]) for e in expected]
    assert table["cell_id"].tolist() == [int(e[3]["Cell identification"]) for e in expected]
    assert (table["alt_m"] == 60.0).all()
    # The neighbours, block by block, of the rows kept.
    want = [
        (k, int(e[3][f"PCI (LTE detected) - {b}"]), float(e[3][f"RSRP (LTE detected) - {b}"]))
        for k, e in enumerate(expected)
        for b in range(1, 13)
        if e[3][f"PCI (LTE detected) - {b}"]
    ]
    nb = meas.neighbours
    assert list(zip(nb["row"], nb["pci"], nb["rsrp_dbm"], strict=True)) == want
    assert nb.groupby("row").size().max() == 12


def test_the_drive_test_sample_marks_the_pad_and_the_landing_as_ground():
    meas = read(SAMPLE, alt_from_name=True)
    t = ((meas.table["time"] - pd.Timestamp("2024-05-14T10:00:00Z")) / pd.Timedelta(seconds=1)).to_numpy()
    ground = meas.table["ground"].to_numpy()
    # Before take-off and after landing: on the ground.
    assert ground[t < 20.0].all() and ground[t > 100.0].all()
    # Moving, away from the pad and the landing point: in flight.
    assert not ground[(t > 22.0) & (t < 98.0)].any()
    assert meas.ground_count == int(ground.sum()) and len(meas.flying()) == len(meas) - meas.ground_count
    assert not meas.flying().table["ground"].any()
    assert meas.summary() == (
        f"4 rows without a position within 1 s; 111 rows kept ({meas.ground_count} rows of them on the ground, "
        "left out of learning)."
    )
    # SINR on the pad is far above the flight's, as in real campaigns: the rows the learner must not see.
    sinr = meas.values("sinr_db")
    assert np.median(sinr[ground]) > np.median(sinr[~ground]) + 10.0


def test_alt_m_gives_the_altitude_and_no_altitude_is_refused(tmp_path):
    assert (read(SAMPLE, alt_m=25.0).table["alt_m"] == 25.0).all()
    copy = tmp_path / "sample.csv"
    shutil.copy(SAMPLE, copy)
    with pytest.raises(InvalidInputError, match=re.escape(f"{copy}: its rows have no altitude; give alt_m")):
        read(copy)
    with pytest.raises(InvalidInputError, match="its name holds no altitude"):
        read(copy, alt_from_name=True)
    with pytest.raises(InvalidInputError, match="not both"):
        read(SAMPLE, alt_m=60.0, alt_from_name=True)


def test_the_time_tolerance_is_the_stated_one():
    assert read(SAMPLE, alt_m=60.0, time_tolerance_s=1.5).dropped == {"without a position within 1.5 s": 3}
    assert read(SAMPLE, alt_m=60.0, time_tolerance_s=3.0).dropped == {}
    with pytest.raises(InvalidInputError, match="time tolerance"):
        read(SAMPLE, alt_m=60.0, time_tolerance_s=0.0)


def _drive_test(path, rows: list[dict]):
    cols = ["Time", "Latitude", "Longitude", "RSRP (LTE pcell)", "RS SNR", "PCI (LTE detected) - 1",
            "RSRP (LTE detected) - 1"]  # fmt: skip
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, cols, restval="")
        w.writeheader()
        w.writerows(rows)
    return path


def test_a_sample_before_the_first_fix_or_after_the_last_is_never_extrapolated(tmp_path):
    path = _drive_test(
        tmp_path / "30m.csv",
        [
            {"Time": "10:00:00.000", "Latitude": "48.1", "Longitude": "11.5"},
            {"Time": "10:00:00.900", "RSRP (LTE pcell)": "-80"},
            {"Time": "10:00:01.000", "Latitude": "48.1001", "Longitude": "11.5"},
            {"Time": "10:00:02.500", "RSRP (LTE pcell)": "-81"},
            {"Time": "09:59:58.000", "RSRP (LTE pcell)": "-82"},
        ],
    )
    meas = read(path, alt_from_name=True)
    assert meas.table["rsrp_dbm"].tolist() == [-80.0]
    assert meas.table["lat"].tolist() == [48.1001]
    assert meas.dropped == {"without a position within 1 s": 2}
    assert meas.table["time"].iloc[0] == pd.Timestamp("1970-01-01T10:00:00.9Z")  # a time of day alone


def test_a_drive_test_export_with_a_byte_order_mark_and_tabs(tmp_path):
    text = SAMPLE.read_text().replace(",", "\t")
    path = tmp_path / "60m.txt"
    path.write_bytes(b"\xef\xbb\xbf" + text.encode())
    meas = read(path, alt_from_name=True)
    pd.testing.assert_frame_equal(meas.table, read(SAMPLE, alt_from_name=True).table)
    with pytest.raises(InvalidInputError, match="not a drive-test export: it needs the columns Time, Latitude"):
        read(write(_table(), tmp_path / "tidy.csv"), fmt="drive-test")


# -- PX4 ULog flights -------------------------------------------------------------------------------

_UTC0_US = 1_715_680_800_000_000  # 2024-05-14T10:00:00Z
_BOOT0_US = 5_000_000  # the log's clock when the GNSS time is 10:00:00


def _flight(tmp_path, *, home: bool = True, gps: bool = True, name: str = "flight.ulg"):
    """A flight at 10 Hz for 60 s: 10 s on the pad at 520 m AMSL, a climb to 580 m, 40 s east, 520 m again."""
    rows = []
    for k in range(600):
        t = k / 10.0
        alt = 520.0 + 60.0 * min(max(t - 10.0, 0.0), 5.0) / 5.0 if t < 50 else 520.0 + max(0.0, 60.0 - 12 * (t - 50))
        rows.append((_BOOT0_US + k * 100_000, 48.15, 11.58 + 1e-5 * max(0.0, min(t, 50.0) - 15.0), alt))
    topics = {"vehicle_global_position": (GLOBAL_POSITION, rows)}
    if home:
        topics["home_position"] = (HOME_POSITION, [(_BOOT0_US + 50_000, 48.15, 11.58, 519.0, True)])
    if gps:
        topics["vehicle_gps_position"] = (
            GPS_POSITION,
            [(_BOOT0_US + k * 1_000_000, _UTC0_US + k * 1_000_000, 3) for k in range(60)],
        )
    return write_ulog(tmp_path / name, topics)


def _modem(path, times: list[str], sinr: list[float]):
    lines = ["time,sinr_db,rsrp_dbm,pci,neighbour_pci_1,neighbour_rsrp_dbm_1"]
    lines += [f"{t},{s},-85.5,7,8,-97" for t, s in zip(times, sinr, strict=True)]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_a_ulog_flight_takes_positions_and_altitude_above_home(tmp_path):
    flight = _flight(tmp_path)
    times = [(pd.Timestamp("2024-05-14T10:00:00Z") + pd.Timedelta(seconds=s)).isoformat() for s in
             (0, 5, 12, 20, 30, 45, 59, 62)]  # fmt: skip
    _modem(tmp_path / "flight.modem.csv", times, [20.0, 19.0, 8.0, 5.0, 4.0, 3.0, 18.0, 17.0])
    meas = read(flight)
    # 10:01:02 is 2.1 s after the last fix (10:00:59.9): dropped.
    assert meas.dropped == {"without a position within 1 s": 1}
    assert len(meas) == 7 and meas.sources == (str(flight),)
    # Above the home position (519 m AMSL), at the fix of the same instant.
    np.testing.assert_allclose(meas.values("alt_m"), [1.0, 1.0, 25.0, 61.0, 61.0, 61.0, 1.0], atol=1e-4)
    np.testing.assert_allclose(meas.values("lon"), [11.58, 11.58, 11.58, 11.58 + 5e-5, 11.58 + 15e-5, 11.58 + 30e-5,
                                                    11.58 + 35e-5])  # fmt: skip
    assert meas.table["time"].tolist() == [pd.Timestamp(t) for t in times[:7]]
    assert meas.neighbours["pci"].tolist() == [8] * 7
    # Below 1 m above home: none here, since home is 1 m under the pad. With the ground given as the pad's height:
    assert meas.ground_count == 0
    on_pad = read(flight, ground_amsl_m=520.0)
    np.testing.assert_allclose(on_pad.values("alt_m")[:3], [0.0, 0.0, 24.0], atol=1e-4)
    assert on_pad.table["ground"].tolist() == [True, True, False, False, False, False, True]


def test_a_ulog_flight_without_home_uses_its_first_fix_and_a_clock_offset(tmp_path):
    flight = _flight(tmp_path, home=False)
    modem = _modem(tmp_path / "other.csv", ["2024-05-14T10:00:17Z"], [6.0])
    meas = read(flight, modem=modem)
    assert meas.values("alt_m").tolist() == pytest.approx([60.0])
    # The modem's clock 3 s ahead: 10:00:17 on it is 10:00:14 on the flight's, still climbing (48 m).
    late = read(flight, modem=modem, clock_offset_s=-3.0)
    assert late.values("alt_m").tolist() == pytest.approx([48.0])
    assert late.table["time"].tolist() == [pd.Timestamp("2024-05-14T10:00:14Z")]


def test_a_modem_log_in_seconds_of_the_flight_logs_clock(tmp_path):
    flight = _flight(tmp_path, gps=False)
    modem = _modem(tmp_path / "flight.modem.csv", ["17.0", "35.0"], [6.0, 5.0])  # boot seconds: log t = 12 s, 30 s
    meas = read(flight)
    assert meas.values("alt_m").tolist() == pytest.approx([25.0, 61.0])
    assert "time" not in meas.table.columns
    _modem(modem, ["2024-05-14T10:00:17Z"], [6.0])
    with pytest.raises(InvalidInputError, match="has no GNSS time"):
        read(flight)


def test_a_ulog_flight_without_its_modem_log_is_refused(tmp_path):
    flight = _flight(tmp_path)
    with pytest.raises(InvalidInputError, match=re.escape(f"{flight}: a flight log holds positions")):
        read(flight)
    _modem(tmp_path / "flight.modem.csv", ["2024-05-14T10:00:17Z"], [6.0])
    with pytest.raises(InvalidInputError, match="gives each row's altitude"):
        read(flight, alt_m=60.0)


# -- folders --------------------------------------------------------------------------------------


def test_a_folder_reads_every_known_file_and_says_what_it_left_out(tmp_path):
    shutil.copy(SAMPLE, tmp_path / "60m.csv")
    shutil.copy(SAMPLE, tmp_path / "100m.csv")
    (tmp_path / "notes.txt").write_text("a flight on a sunny day\n")
    _flight(tmp_path)
    _modem(tmp_path / "flight.modem.csv", ["2024-05-14T10:00:30Z"], [4.0])
    _modem(tmp_path / "lost.modem.csv", ["2024-05-14T10:00:30Z"], [4.0])
    meas = read(tmp_path, alt_from_name=True)
    flight = str(tmp_path / "flight.ulg")
    assert meas.sources == (str(tmp_path / "100m.csv"), str(tmp_path / "60m.csv"), flight)
    assert len(meas) == 223 and meas.dropped == {"without a position within 1 s": 8}
    assert sorted(set(meas.values("alt_m"))) == [60.0, pytest.approx(61.0), 100.0]  # the flight log keeps its own
    assert meas.neighbours["row"].max() < len(meas)
    assert meas.neighbours[meas.neighbours["row"] >= 111]["row"].min() == 111  # the second file's rows renumbered
    summary = meas.summary()
    assert f"{tmp_path / 'lost.modem.csv'}: a modem log without its flight log lost.ulg, left out" in summary
    assert f"{tmp_path / 'notes.txt'}: of no known format, left out" in summary


def test_a_folder_with_nothing_to_read_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("nothing\n")
    with pytest.raises(InvalidInputError, match="no measurement file in this folder"):
        read(tmp_path)
    with pytest.raises(InvalidInputError, match="no such file or folder"):
        read(tmp_path / "absent")


# -- bad input: each counted, with its reason ------------------------------------------------------------


def _tidy(path, header: str, *rows: str):
    path.write_text(header + "\n" + "".join(r + "\n" for r in rows))
    return path


@pytest.mark.parametrize(
    ("rows", "reason", "n"),
    [
        (["2024-05-14T10:00:09Z,,11.5,60,-80,5"], "without a position", 1),
        (["2024-05-14T10:00:09Z,48.1,11.5,60,nan,", "2024-05-14T10:00:08Z,48.1,11.5,60,,"],
         "without a measurement (every metric empty or NaN)", 2),
        (["2024-05-14T10:00:09Z,48.1,11.5,60,-157,5"], "with RSRP out of range", 1),
        (["2024-05-14T10:00:09Z,48.1,11.5,60,-30,5"], "with RSRP out of range", 1),
        (["2024-05-14T10:00:09Z,48.1,11.5,60,-80,50.5", "2024-05-14T10:00:08Z,48.1,11.5,60,-80,-31"],
         "with SINR out of range", 2),
        (["2024-05-14T10:00:01Z,48.1,11.5,60,-81,6"], "at a time already seen in the file (merged into the first)", 1),
        (["2024-05-14T10:00:09Z,48.1,11.5,60,-80dBm,5"], "with an unreadable rsrp_dbm", 1),
        (["2024-05-14T10:00:09Z,48.1,11.5,60,inf,5"], "with an unreadable rsrp_dbm", 1),
        (["yesterday,48.1,11.5,60,-80,5"], "with an unreadable time", 1),
        (["2024-05-14T10:00:09Z,48.1,11.5,,-80,5"], "without an altitude", 1),
        (["2024-05-14T10:00:09Z,48.1,191.5,60,-80,5"], "with a position off the Earth (|lat| > 90 or |lon| > 180)", 1),
    ],
)  # fmt: skip
def test_each_bad_row_is_dropped_and_counted(tmp_path, rows, reason, n):
    good = ["2024-05-14T10:00:01Z,48.1,11.5,60,-80,5", "2024-05-14T10:00:02Z,48.1001,11.5,60,-81,6"]
    path = _tidy(tmp_path / "m.csv", "time,lat,lon,alt_m,rsrp_dbm,sinr_db", *good, *rows)
    meas = read(path)
    assert meas.dropped == {reason: n}
    assert len(meas) == 2
    assert meas.summary() == f"{n} row{'s' if n > 1 else ''} {reason}; 2 rows kept."


def test_rows_at_the_same_time_are_merged_value_by_value(tmp_path):
    path = _tidy(tmp_path / "m.csv", "time,lat,lon,alt_m,rsrp_dbm,sinr_db,neighbour_pci_1,neighbour_rsrp_dbm_1",
                 "2024-05-14T10:00:01Z,48.1,11.5,60,-80,,3,-90", "2024-05-14T10:00:01Z,48.1,11.5,60,-70,7,4,-95",
                 "2024-05-14T10:00:02Z,48.1,11.5,60,-80,5,,")  # fmt: skip
    meas = read(path)
    assert meas.dropped == {"at a time already seen in the file (merged into the first)": 1}
    assert meas.values("rsrp_dbm").tolist() == [-80.0, -80.0] and meas.values("sinr_db").tolist() == [7.0, 5.0]
    assert list(zip(meas.neighbours["row"], meas.neighbours["pci"], strict=True)) == [(0, 3), (0, 4)]


def test_neighbour_entries_are_checked_and_counted_apart(tmp_path):
    path = _tidy(tmp_path / "m.csv", "x_m,y_m,alt_m,sinr_db,neighbour_pci_1,neighbour_rsrp_dbm_1,neighbour_pci_2,"
                 "neighbour_rsrp_dbm_2", "0,0,60,5,3,-200,4,-90", "1,0,60,5,,-90,,")  # fmt: skip
    meas = read(path)
    assert meas.dropped == {"neighbour measurements without a PCI": 1,
                            "neighbour measurements with RSRP out of range": 1}  # fmt: skip
    assert meas.neighbours["pci"].tolist() == [4]
    assert meas.summary().startswith("1 neighbour measurement without a PCI, 1 neighbour measurement with RSRP")


def test_swapped_latitude_and_longitude_are_swapped_back_and_said(tmp_path):
    path = _tidy(tmp_path / "m.csv", "lat,lon,alt_m,sinr_db", "-122.4194,37.7749,60,5", "-122.4195,37.7750,60,6")
    meas = read(path)
    assert meas.values("lat").tolist() == [37.7749, 37.775] and meas.values("lon").tolist() == [-122.4194, -122.4195]
    assert meas.notes == (f"{path}: its latitudes and longitudes were swapped (latitudes past 90 degrees); "
                          "read swapped back",)  # fmt: skip
    assert "swapped back" in meas.summary()


def test_a_file_with_nothing_usable_is_one_sentence_naming_it(tmp_path):
    path = _tidy(tmp_path / "m.csv", "lat,lon,alt_m,rsrp_dbm", ",,60,-80", "48.1,11.5,60,-20")
    with pytest.raises(InvalidInputError) as err:
        read(path)
    assert str(err.value) == f"{path}: nothing usable (1 row without a position, 1 row with RSRP out of range)."


def test_a_file_whose_columns_match_no_format_is_refused(tmp_path):
    path = _tidy(tmp_path / "m.csv", "when,where,what", "1,2,3")
    with pytest.raises(InvalidInputError) as err:
        read(path)
    assert str(err.value) == (
        f"{path}: its columns (when, where, what) match no measurement format; the formats are "
        f"{', '.join(FORMAT_NAMES)} (docs/measurements.md)."
    )
    with pytest.raises(InvalidInputError, match="unknown column"):
        read(path, fmt="csv")
    with pytest.raises(InvalidInputError, match="unknown measurement format 'kml'; choose one of ulog, parquet"):
        read(path, fmt="kml")
    binary = tmp_path / "m.bin"
    binary.write_bytes(b"\x00\x01\x02\xff")
    with pytest.raises(InvalidInputError, match="its content matches no measurement format"):
        read(binary)


def test_a_damaged_file_is_one_sentence(tmp_path):
    parquet = tmp_path / "m.parquet"
    write(_table(), parquet)
    parquet.write_bytes(parquet.read_bytes()[:200])
    with pytest.raises(InvalidInputError, match=re.escape(f"{parquet}: not a readable Parquet file")):
        read(parquet)
    text = tmp_path / "m.csv"
    text.write_bytes(b"lat,lon,alt_m,sinr_db\n\xff\xfe,1,2,3\n")
    with pytest.raises(InvalidInputError, match="not a text file in UTF-8"):
        read(text)
    flight = _flight(tmp_path)
    _modem(tmp_path / "flight.modem.csv", ["2024-05-14T10:00:17Z"], [6.0])
    flight.write_bytes(flight.read_bytes()[:20])
    with pytest.raises(InvalidInputError, match=re.escape(f"{flight}: the flight log has no vehicle_global_position")):
        read(flight)


def test_a_file_with_its_own_altitudes_keeps_them_unless_they_disagree(tmp_path):
    path = _tidy(tmp_path / "60m.csv", "x_m,y_m,alt_m,sinr_db", "0,0,60,5", "1,0,60,6")
    assert read(path, alt_from_name=True).values("alt_m").tolist() == [60.0, 60.0]
    with pytest.raises(
        InvalidInputError, match=r"own altitudes \(60 to 60 m\) disagree with the file's altitude of 80"
    ):
        read(path, alt_m=80.0)


# -- coordinates ---------------------------------------------------------------------------------------


def _haversine_m(lat0, lon0, lat1, lon1) -> float:
    r = 6_371_008.8  # the mean Earth radius (IUGG)
    p0, p1 = math.radians(lat0), math.radians(lat1)
    a = math.sin((p1 - p0) / 2) ** 2 + math.cos(p0) * math.cos(p1) * math.sin(math.radians(lon1 - lon0) / 2) ** 2
    return 2 * r * math.asin(math.sqrt(a))


def test_xy_m_projects_to_a_local_frame_at_the_centroid_or_to_a_given_one():
    meas = read(SAMPLE, alt_from_name=True)
    lat, lon = meas.values("lat"), meas.values("lon")
    assert meas.frame.anchor == (round(lat.mean(), 6), round(lon.mean(), 6))
    x, y = meas.xy_m()
    # Distances from the anchor are true in its azimuthal equidistant frame: against the haversine within 0.5 %.
    for k in (0, 40, 110):
        d = _haversine_m(*meas.frame.anchor, lat[k], lon[k])
        assert math.hypot(x[k], y[k]) == pytest.approx(d, rel=5e-3)
    other = GeoFrame.at(48.15, 11.58)
    x2, y2 = meas.xy_m(other)
    assert abs(x2[0]) < 1.0 and abs(y2[0]) < 1.0  # the first sample is on the pad at the other frame's anchor
    assert x2.max() == pytest.approx(600.0, abs=3.0)  # and the flight 600 m east of it
    assert meas.subset(np.arange(5)).frame == meas.frame  # a subset keeps its frame


def test_xy_m_of_a_map_frame_goes_through_latitude_and_longitude():
    frame = GeoFrame.at(48.0, 11.0)
    meas = Measurements(pd.DataFrame({"x_m": [100.0], "y_m": [-50.0], "alt_m": [60.0]}), frame=frame)
    x, y = meas.xy_m(GeoFrame.at(48.0, 11.0))
    assert (x.tolist(), y.tolist()) == ([100.0], [-50.0])
    lat, lon = frame.to_latlon(100.0, -50.0)
    there = GeoFrame.at(float(lat), float(lon))
    x, y = meas.xy_m(there)
    assert abs(float(x[0])) < 1e-6 and abs(float(y[0])) < 1e-6
    with pytest.raises(InvalidInputError, match="no place on the Earth"):
        Measurements(pd.DataFrame({"x_m": [1.0], "y_m": [2.0], "alt_m": [60.0]})).xy_m(there)


# -- the drive-test layout written -------------------------------------------------------------------------


def test_the_drive_test_layout_round_trips(tmp_path):
    meas = _table().subset([1, 2, 3, 4])  # moving rows: none on the ground
    table = meas.table.drop(columns="ground").assign(alt_m=60.0)
    meas = Measurements(table, meas.neighbours)
    path = write(meas, tmp_path / "60m.csv", fmt="drive-test")
    rows = _sample_rows_of(path)
    assert len(rows) == 8 and all(bool(r["Latitude"]) != bool(r["RS SNR"]) for r in rows)  # fixes and samples apart
    back = read(path, alt_from_name=True)
    assert not back.table["ground"].any()
    pd.testing.assert_frame_equal(back.table.drop(columns="ground"), table)
    pd.testing.assert_frame_equal(back.neighbours, meas.neighbours)
    with pytest.raises(InvalidInputError, match="one altitude a file"):
        write(_table(), tmp_path / "x.csv", fmt="drive-test")
    with pytest.raises(InvalidInputError, match="a drive-test file is named .csv"):
        write(meas, tmp_path / "x.parquet", fmt="drive-test")
    with pytest.raises(InvalidInputError, match="unknown format to write 'ulog'"):
        write(meas, tmp_path / "x.ulg", fmt="ulog")


def _sample_rows_of(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_a_log_that_starts_and_ends_in_flight_has_no_ground_rows():
    from skyroute.measurements._clean import ground_rows

    t = np.arange(0.0, 100.0)
    x = 10.0 * t  # moving from the first row to the last
    assert not ground_rows(t, x, np.zeros_like(t)).any()
    # A hover of 30 s over the first position, then away: the hover's rows are on the ground (a climb over the pad).
    x = np.concatenate([np.zeros(30), 10.0 * np.arange(1, 71)])
    assert np.flatnonzero(ground_rows(t, x, np.zeros_like(t))).tolist() == list(range(30))
