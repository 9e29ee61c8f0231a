"""Every reader turns damaged input into its own skyroute error: one sentence that names the file.

Hypothesis feeds each reader random bytes and valid files damaged at random:
cut short, bits flipped, bytes overwritten or inserted, and header edits that
rewrite a field the format parses (a ``.npy`` header's dtype, shape or
fortran_order, also inside an ``.npz``, whose members may be dropped or
renamed; a TIFF tag's type, count or value; a CSV column name or value; a TOML
key or value; a JSON field; a MovingAI header line). The property: the only
exception that escapes is the reader's own :class:`skyroute.SkyrouteError`
subclass, its message is one line that names the file, and no warning escapes
nor anything reaches standard error. Each damage it has found is pinned in
``KNOWN_DAMAGE``.

The default run replays the deterministic profile's examples (tests/conftest.py);
before a release, ``pytest -m fuzz --hypothesis-profile=explore`` runs 20 000
a reader (CONTRIBUTING.md, "Fuzzing before a release").
"""

from __future__ import annotations

import functools
import io
import json
import re
import struct
import warnings
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from conftest import DATA, MOVINGAI, ROOT
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ulog_writer import GLOBAL_POSITION, GPS_POSITION, HOME_POSITION, ulog_bytes

import skyroute
from skyroute import InvalidInputError, InvalidMapError, QualityMap, ScenarioError, SkyrouteError
from skyroute.airspace import read as read_zones
from skyroute.experiments import read_pairs
from skyroute.export import flight_document, read_flight_document
from skyroute.geo import GeoFrame
from skyroute.io import read_movingai_scen
from skyroute.measurements import Measurements
from skyroute.measurements import read as read_measurements
from skyroute.measurements import write as write_measurements
from skyroute.qmap import load_grid
from skyroute.radio import Scenario
from skyroute.radio.buildings import Buildings, read_buildings
from skyroute.radio.opencellid import from_opencellid
from skyroute.radio.sites import read_sites
from skyroute.volume import QualityVolume

pytestmark = pytest.mark.fuzz

_QM = QualityMap.from_sinr(np.linspace(-10.0, 10.0, 30).reshape(6, 5), resolution_m=10.0)
_FRAME = GeoFrame.at(48.0, 11.0)


def _load_grid(path: Path):
    """A map file as the CLI reads it (`load_grid`): a volume if it is one, else a map."""
    return load_grid(path)


# -- the seeds: one valid file of each kind -------------------------------------------------


def _saved(save: Callable[[Path], object], path: Path) -> bytes:
    save(path)
    return path.read_bytes()


def _measurements() -> Measurements:
    import pandas as pd

    table = pd.DataFrame(
        {
            "time": pd.to_datetime(
                ["2024-05-14T10:00:00Z", "2024-05-14T10:00:01.5Z", "2024-05-14T10:00:03Z"], format="ISO8601"
            ),
            "lat": [48.15, 48.1501, 48.1502],
            "lon": [11.58, 11.58, 11.5801],
            "alt_m": [60.0, 60.0, 60.0],
            "rsrp_dbm": [-80.5, -81.0, -79.25],
            "sinr_db": [5.0, 4.5, -2.0],
            "pci": pd.array([101, 101, 205], dtype="Int64"),
        }
    )
    neighbours = pd.DataFrame(
        {
            "row": [0, 0, 2],
            "pci": pd.array([205, 17, 101], dtype="Int64"),
            "rsrp_dbm": [-90.0, -95.5, -88.0],
            "rsrq_db": [-12.0, float("nan"), -13.5],
        }  # fmt: skip
    )
    return Measurements(table, neighbours)


#: The modem log beside the fuzzed flight log (valid: the flight log is what is damaged).
_MODEM = b"time,sinr_db,rsrp_dbm\n2024-05-14T10:00:01Z,5,-80\n2024-05-14T10:00:03Z,4,-81\n"


def _flight_log() -> bytes:
    utc0, boot0 = 1_715_680_800_000_000, 5_000_000
    fixes = [(boot0 + k * 500_000, 48.15 + k * 1e-5, 11.58, 520.0 + 20 * k) for k in range(10)]
    return ulog_bytes(
        {
            "vehicle_global_position": (GLOBAL_POSITION, fixes),
            "home_position": (HOME_POSITION, [(boot0, 48.15, 11.58, 520.0, True)]),
            "vehicle_gps_position": (
                GPS_POSITION,
                [(boot0 + k * 1_000_000, utc0 + k * 1_000_000, 3) for k in range(5)],
            ),
        }
    )


def _read_flight_log(path: Path):
    modem = path.with_name("modem.csv")
    modem.write_bytes(_MODEM)
    return read_measurements(path, modem=modem)


def _zones_geojson() -> bytes:
    """A zones GeoJSON of each kind: a circle with ED-269's limits, a polygon with a hole and skyroute's."""
    ring = [[11.0, 48.0], [11.01, 48.0], [11.01, 48.01], [11.0, 48.01], [11.0, 48.0]]
    hole = [[11.002, 48.002], [11.002, 48.004], [11.004, 48.004], [11.004, 48.002], [11.002, 48.002]]
    features = [
        {"type": "Feature", "geometry": {"type": "Point", "coordinates": [11.0, 48.0]},
         "properties": {"name": "pad", "radius_m": 150, "upperLimit": 400, "uomDimensions": "FT"}},
        {"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [ring, hole]},
         "properties": {"name": "yard", "lower_m": 0, "upper_m": 120, "reason": "test"}},
    ]  # fmt: skip
    return json.dumps({"type": "FeatureCollection", "features": features}).encode()


def _seed_files(d: Path) -> dict[str, bytes]:
    framed = _QM.with_frame(_FRAME).with_serving_cells(np.arange(30, dtype=np.int32).reshape(6, 5) % 3)
    volume = QualityVolume.from_sinr(np.linspace(-10.0, 10.0, 60).reshape(6, 5, 2), 10.0, [30.0, 60.0], -3.0)
    doc = flight_document(framed, skyroute.plan(framed, (0, 0), (5, 4)))
    square = [[11.0, 48.0], [11.001, 48.0], [11.001, 48.001], [11.0, 48.001], [11.0, 48.0]]
    geojson = {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "properties": {"height_m": 20},
                "geometry": {"type": "Polygon", "coordinates": [square]},
            }
        ],
    }
    return {
        "npz": _saved(framed.save, d / "a.npz"),
        "volume": _saved(volume.save, d / "v.npz"),
        "npy": _saved(lambda p: np.save(p, np.linspace(-10.0, 10.0, 30).reshape(6, 5)), d / "a.npy"),
        "npy-mask": _saved(lambda p: np.save(p, np.eye(6, 5, dtype=bool)), d / "m.npy"),
        "csv": _saved(_QM.save, d / "a.csv"),
        "csv-matrix": b"1,2,3\n-4,5,-6\n7,-8,9\n",
        "tif": _saved(framed.save, d / "a.tif"),
        "map": b"type octile\nheight 2\nwidth 3\nmap\n@..\n..T\n",
        "scen": b"".join((MOVINGAI / "arena.map.scen").read_bytes().splitlines(keepends=True)[:8]),
        "toml": (ROOT / "scenarios" / "paper.toml").read_bytes(),
        "pairs": b"name,source_i,source_j,destination_i,destination_j\np1,0,0,5,4\np2,1,1,4,3\n",
        "flight": json.dumps(doc).encode(),
        "sites": (
            b"site,x_m,y_m,height_m,azimuth_deg,mechanical_tilt_deg,electrical_tilt_deg,tx_power_dbm,antenna_preset\n"
            b"a,0,0,25,60,0,6,46,\na,0,0,25,180,0,6,46,36.814\n"
        ),
        "buildings": _saved(Buildings(np.array([[0.0, 0.0, 10.0, 20.0, 15.0]])).save, d / "b.csv"),
        "buildings-geojson": json.dumps(geojson).encode(),
        "zones-geojson": _zones_geojson(),
        "zones-ed269": (DATA / "airspace" / "ed269.json").read_bytes(),
        "opencellid": (ROOT / "tests" / "data" / "opencellid" / "cell_towers.csv").read_bytes(),
        "measurements-csv": _saved(lambda p: write_measurements(_measurements(), p), d / "m.csv"),
        "measurements-parquet": _saved(lambda p: write_measurements(_measurements(), p), d / "m.parquet"),
        "measurements-drive-test": b"".join(
            (DATA / "measurements" / "60m.csv").read_bytes().splitlines(keepends=True)[:40]
        ),
        "measurements-ulog": _flight_log(),
    }


# -- damage -----------------------------------------------------------------------------------


@st.composite
def _bytes_damaged(draw, seed: bytes) -> bytes:
    """`seed` cut short, with bits flipped, bytes overwritten or inserted (1 to 4 times)."""
    data = bytearray(seed)
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["cut", "flip", "overwrite", "insert"]))
        at = draw(st.integers(0, max(len(data) - 1, 0)))
        if kind == "cut":
            data = data[:at]
        elif kind == "insert":
            data[at:at] = draw(st.binary(min_size=1, max_size=16))
        elif data and kind == "flip":
            data[at] ^= 1 << draw(st.integers(0, 7))
        elif data:
            data[at] = draw(st.integers(0, 255))
    return bytes(data)


#: Values a field of a text format may be edited to: other types, edges of ranges, non-numbers.
_TOKENS = (
    "", " ", "0", "-1", "1", "2", "-0", "1e400", "-1e400", "1e-400", "nan", "NaN", "inf", "-inf", "9" * 400, "9" * 5000,
    "0x10", "1_000", "true", "false", "null", "None", "[]", "{}", "[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]",
    "[" * 2000, "{" * 2000, '"', "'", '""', "\\", "\t", "\n", "#", "=", ",", ":", "\x00", "\ufeff", "é", "EPSG:0",
    "EPSG:4326", "1979-05-27", "2147483648", "-2147483649", "4294967296", "18446744073709551616", "1.5", "1e9",
    "height_m", "x_m", "sinr_db", "site", "radio", "LTE", "GSM", "format", "cells", "map", "type", "width", "height",
    "version", "inputs", "alpha",
)  # fmt: skip
_SEPARATORS = re.compile(r"([,\t \n=:\[\]{}\"']+)")


@functools.cache
def _fields(seed: bytes) -> tuple[tuple[str, ...], tuple[int, ...], tuple[int, ...]]:
    """`seed` cut at separators, the indices of its fields, and of those on its first line."""
    parts = tuple(_SEPARATORS.split(seed.decode("utf-8")))
    fields = tuple(k for k in range(0, len(parts), 2) if parts[k])
    newline = next((k for k in range(1, len(parts), 2) if "\n" in parts[k]), len(parts))
    return parts, fields, tuple(k for k in fields if k < newline) or fields


_TOKEN = st.sampled_from(_TOKENS)


@st.composite
def _text_edited(draw, seed: bytes) -> bytes:
    """`seed` with 1 to 3 of its fields (a CSV column name or value, a TOML key or value, a JSON field) rewritten.

    Half the edits fall in the first line, where CSV and MovingAI files keep their header.
    """
    original, fields, first_line = _fields(seed)
    parts = list(original)
    for _ in range(draw(st.integers(1, 3))):
        among = first_line if draw(st.booleans()) else fields
        k = among[draw(st.integers(0, len(among) - 1))]
        how = draw(st.integers(0, 2))
        if how == 0:
            parts[k] = draw(_TOKEN)
        elif how == 1:  # another field of the file: a column name twice, a key where a value was
            parts[k] = original[fields[draw(st.integers(0, len(fields) - 1))]]
        else:
            parts[k] = draw(st.text(max_size=12))
    return "".join(parts).encode("utf-8", "surrogatepass")


#: Values a .npy header field may be edited to: Python literals that are not what numpy expects.
_NPY_VALUES = (
    "',  '", "','", "'O'", "'V0'", "'S0'", "'<U0'", "'M8[ns]'", "'<c16'", "'|b1'", "'<i8'", "'>f4'", "'<f2'",
    "'f8,f8'", "'(2)f8'", "'<f8', (100000000,)", "('<f8', (100000000,))", "[('a', '<f8')]", "[('', '|V8')]",
    "{'names': ['a'], 'formats': ['<f8']}", "'<q16'", "(-1, 5)", "(6,)", "()", "(0, 5)", "(5, 6)", "(6, 5, 2)",
    "(99999999999, 99999999)", "(2**62, 2)", "(6.0, 5.0)", "(True, 5)", "1", "None", "True", "False", "0", "'x'",
    "((((((((((((1,),),),),),),),),),),)", "(" * 300, "[" * 300, "b'<f8'", "u'<f8'", "1j", "...", "-0",
)  # fmt: skip
_NPY_FIELD = re.compile(rb"'(descr|fortran_order|shape)': ('[^']*'|True|False|\([^)]*\))")


@st.composite
def _npy_edited(draw, seed: bytes) -> bytes:
    """A .npy file with its header's dtype, shape or fortran_order rewritten, in place or at another length."""
    version = seed[6]
    size_format = "<H" if version == 1 else "<I"
    start = 8 + struct.calcsize(size_format)
    header_length = struct.unpack(size_format, seed[8:start])[0]
    header, data = seed[start : start + header_length], seed[start + header_length :]
    fields = list(_NPY_FIELD.finditer(header))
    match = draw(st.sampled_from(fields))
    value = draw(
        st.one_of(st.sampled_from(_NPY_VALUES), st.text("'\",()[]{}<>|=0123456789fibuSUOVcmMq?: -eEjJ.", max_size=24))
    )
    value_bytes = value.encode("latin-1", "replace")
    old = match.group(2)
    if draw(st.booleans()):  # the same length, as an editor overwriting the dtype would leave it
        value_bytes = value_bytes[: len(old)].ljust(len(old))
    header = header[: match.start(2)] + value_bytes + header[match.end(2) :]
    if len(header) >= 256 ** struct.calcsize(size_format):
        header = header[: 256 ** struct.calcsize(size_format) - 1]
    return seed[:8] + struct.pack(size_format, len(header)) + header + data


@functools.cache
def _members(seed: bytes) -> tuple[tuple[str, bytes], ...]:
    with zipfile.ZipFile(io.BytesIO(seed)) as z:
        return tuple((info.filename, z.read(info)) for info in z.infolist())


@st.composite
def _npz_edited(draw, seed: bytes) -> bytes:
    """An .npz with one member's .npy header edited, or a member dropped or renamed."""
    members = dict(_members(seed))
    name = draw(st.sampled_from(sorted(members)))
    kind = draw(st.sampled_from(["header", "header", "drop", "rename"]))
    if kind == "header":
        members[name] = draw(_npy_edited(members[name]))
    elif kind == "drop":
        del members[name]
    else:
        members[draw(st.sampled_from([*sorted(members), "x.npy", "sinr_db", "outage.npy", "dir/format.npy"]))] = (
            members.pop(name)
        )
    out = io.BytesIO()
    compression = draw(st.sampled_from([zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED]))
    with zipfile.ZipFile(out, "w", compression) as z:
        for member, content in members.items():
            z.writestr(zipfile.ZipInfo(member, date_time=(2020, 1, 1, 0, 0, 0)), content, compression)
    return out.getvalue()


@st.composite
def _tiff_edited(draw, seed: bytes) -> bytes:
    """A TIFF with one tag of its first directory given another code, type, count or value."""
    order = "<" if seed[:2] == b"II" else ">"
    (ifd,) = struct.unpack(order + "I", seed[4:8])
    (n,) = struct.unpack(order + "H", seed[ifd : ifd + 2])
    entry = ifd + 2 + 12 * draw(st.integers(0, n - 1))
    data = bytearray(seed)
    field, fmt, at = draw(st.sampled_from([("tag", "H", 0), ("type", "H", 2), ("count", "I", 4), ("value", "I", 8)]))
    top = 2**16 - 1 if fmt == "H" else 2**32 - 1
    edges = [0, 1, 2, 3, 7, 12, 16, 17, 255, 256, 2**15, top // 2, top]
    new = draw(st.one_of(st.sampled_from(edges), st.integers(0, top)))
    if field == "type":
        new = draw(st.one_of(st.integers(0, 20), st.just(new)))
    struct.pack_into(order + fmt, data, entry + at, new)
    return bytes(data)


@dataclass(frozen=True)
class Reader:
    """A reader under test: its file suffix, the call, the one error it may raise, the edits its format invites."""

    suffix: str
    read: Callable[[Path], object]
    error: type[SkyrouteError]
    edited: Callable[[bytes], st.SearchStrategy[bytes]] = _text_edited


READERS = {
    "npz": Reader(".npz", _load_grid, InvalidMapError, _npz_edited),
    "volume": Reader(".npz", _load_grid, InvalidMapError, _npz_edited),
    "npy": Reader(".npy", _load_grid, InvalidMapError, _npy_edited),
    "npy-mask": Reader(".npy", _load_grid, InvalidMapError, _npy_edited),
    "csv": Reader(".csv", _load_grid, InvalidMapError),
    "csv-matrix": Reader(".csv", _load_grid, InvalidMapError),
    "tif": Reader(".tif", _load_grid, InvalidMapError, _tiff_edited),
    "map": Reader(".map", _load_grid, InvalidMapError),
    "scen": Reader(".scen", read_movingai_scen, InvalidMapError),
    "toml": Reader(".toml", Scenario.from_toml, ScenarioError),
    "pairs": Reader(".csv", lambda path: read_pairs(path, _QM), InvalidInputError),
    "flight": Reader(".json", read_flight_document, InvalidInputError),
    "sites": Reader(".csv", read_sites, ScenarioError),
    "buildings": Reader(".csv", read_buildings, ScenarioError),
    "buildings-geojson": Reader(".geojson", lambda path: read_buildings(path, _FRAME), ScenarioError),
    "zones-geojson": Reader(".geojson", read_zones, InvalidInputError),
    "zones-ed269": Reader(".json", read_zones, InvalidInputError),
    "opencellid": Reader(
        ".csv",
        lambda path: from_opencellid(path, path.with_name("out.csv"), (48.0, 11.0, 48.5, 12.0)),
        InvalidInputError,
    ),
    "measurements-csv": Reader(".csv", read_measurements, InvalidInputError),
    "measurements-parquet": Reader(".parquet", read_measurements, InvalidInputError, _bytes_damaged),
    "measurements-drive-test": Reader(".csv", lambda path: read_measurements(path, alt_m=60.0), InvalidInputError),
    "measurements-ulog": Reader(".ulg", _read_flight_log, InvalidInputError, _bytes_damaged),
}


@pytest.fixture(scope="module")
def seeds(tmp_path_factory):
    return _seed_files(tmp_path_factory.mktemp("seeds"))


def _damaged(reader: Reader, seed: bytes) -> st.SearchStrategy[bytes]:
    edited = reader.edited(seed)
    return st.one_of(st.binary(max_size=400), _bytes_damaged(seed), edited, edited.flatmap(_bytes_damaged))


def _reads_or_refuses(reader: Reader, path: Path, content: bytes, capfd=None) -> SkyrouteError | None:
    """Read `content` from `path`: it loads (None), or the reader's own error names the file (the error).

    No warning escapes; with `capfd`, nothing reaches standard error either (a library's own report).
    """
    path.write_bytes(content)
    refused = None
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            reader.read(path)
        except reader.error as err:
            assert str(path) in str(err), f"the message does not name the file: {err}"
            assert "\n" not in str(err), f"the message is not one line: {err!r}"
            refused = err
    if capfd is not None:
        assert capfd.readouterr().err == ""
    return refused


@pytest.mark.parametrize("kind", list(READERS))
def test_damaged_files_give_the_readers_own_error(kind, seeds, tmp_path, capfd):
    reader = READERS[kind]
    path = tmp_path / f"input{reader.suffix}"

    # The example count comes from the profile (tests/conftest.py): no max_examples here.
    @settings(suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
    @given(content=_damaged(reader, seeds[kind]))
    def check(content):
        _reads_or_refuses(reader, path, content, capfd)

    check()


def _npy_header_edit(seed: bytes, old: bytes, new: bytes) -> bytes:
    """`seed` (a .npy) with `old` replaced by `new` in its header, and the header's length stated again."""
    header_length = struct.unpack("<H", seed[8:10])[0]
    header = seed[10 : 10 + header_length].replace(old, new, 1)
    return seed[:8] + struct.pack("<H", len(header)) + header + seed[10 + header_length :]


def _npz_member_edit(seed: bytes, member: str, edit: Callable[[bytes], bytes], flag_bits: int = 0) -> bytes:
    """`seed` (an .npz) with `member` edited, and `flag_bits` set in its central directory entry."""
    with zipfile.ZipFile(io.BytesIO(seed)) as z:
        members = {info.filename: z.read(info) for info in z.infolist()}
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as z:
        for name, content in members.items():
            z.writestr(
                zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0)), edit(content) if name == member else content
            )
    data = bytearray(out.getvalue())
    entry = data.index(b"PK\x01\x02")  # the central directory: its entries name their member at offset 46
    while data[entry + 46 : entry + 46 + len(member)] != member.encode():
        entry = data.index(b"PK\x01\x02", entry + 4)
    struct.pack_into("<H", data, entry + 8, struct.unpack_from("<H", data, entry + 8)[0] | flag_bits)
    return bytes(data)


#: Damage the fuzz test found, each pinned: (reader, the damaged file from the seeds, what the message says).
KNOWN_DAMAGE = {
    "npy dtype not Python": ("npy", lambda s: s["npy"].replace(b"'<f8'", b"',  '", 1), "not a readable .npy file"),
    "npy shape past 64 bits": (
        "npy",
        lambda s: _npy_header_edit(s["npy"], b"(6, 5)", b"(99999999999, 99999999)"),
        "the header says 99999999999 x 99999999 values of 8 bytes, but the file holds 240 bytes",
    ),
    "npz member dtype not Python": (
        "npz",
        lambda s: _npz_member_edit(s["npz"], "sinr_db.npy", lambda m: m.replace(b"'<f8'", b"',  '", 1)),
        "its array 'sinr_db' is damaged or truncated",
    ),
    "npz member flagged encrypted": (
        "npz",
        lambda s: _npz_member_edit(s["npz"], "sinr_db.npy", lambda m: m, flag_bits=0x1),
        "its array 'sinr_db' is damaged or truncated",
    ),
    "volume metadata not an object": (
        "volume",
        lambda s: _npz_member_edit(s["volume"], "metadata.npy", lambda m: io_npy(np.array("[1, 2]"))),
        "its metadata is not a JSON object",
    ),
    "csv coordinate infinite": (
        "csv",
        lambda s: s["csv"].replace(b"\n5,", b"\ninf,", 1),
        "x_m must be a finite number, got inf",
    ),
    "csv header quoted across lines": (
        "csv",
        lambda s: s["csv"].replace(b"x_m", b'"x_m', 1),
        "a CSV with a header must have the columns x_m,y_m,sinr_db, found '",
    ),
    "flight number past a float": (
        "flight",
        lambda s: s["flight"].replace(b'"speed_mps": 10.0', b'"speed_mps": ' + b"9" * 400),
        "not a flight written by skyroute plan --json",
    ),
    "flight number past Python's digits": (
        "flight",
        lambda s: s["flight"].replace(b'"speed_mps": 10.0', b'"speed_mps": ' + b"9" * 5000),
        "not a JSON flight written by skyroute plan --json",
    ),
    "geojson nested too deeply": (
        "buildings-geojson",
        lambda s: s["buildings-geojson"].replace(
            b'"properties"', b'"x": ' + b"[" * 5000 + b"]" * 5000 + b', "properties"'
        ),
        "not a readable GeoJSON file",
    ),
    "zones coordinate NaN": (
        "zones-geojson",
        lambda s: s["zones-geojson"].replace(b"[11.01, 48.0]", b"[NaN, 48.0]", 1),
        "not GeoJSON (the file is not JSON)",
    ),
    "zones coordinate past a float": (
        "zones-geojson",
        lambda s: s["zones-geojson"].replace(b"[11.01, 48.0]", b"[1e999, 48.0]", 1),
        "its coordinates are not WGS 84 longitudes and latitudes",
    ),
    "zones limit past a float": (
        "zones-geojson",
        lambda s: s["zones-geojson"].replace(b'"upper_m": 120', b'"upper_m": 1' + b"0" * 400, 1),
        "upper_m must be a finite number",
    ),
    "toml nested too deeply": (
        "toml",
        lambda s: s["toml"] + b"\nextra = " + b"[" * 5000 + b"]" * 5000 + b"\n",
        "its arrays or tables are nested too deeply",
    ),
}


def io_npy(array) -> bytes:
    buf = io.BytesIO()
    np.save(buf, array)
    return buf.getvalue()


@pytest.mark.parametrize("case", list(KNOWN_DAMAGE))
def test_known_damage_gives_the_readers_own_error(case, seeds, tmp_path):
    kind, damage, message = KNOWN_DAMAGE[case]
    reader = READERS[kind]
    path = tmp_path / f"input{reader.suffix}"
    content = damage(seeds)
    assert content != seeds[kind]
    refused = _reads_or_refuses(reader, path, content)
    assert refused is not None and message in str(refused), refused


def test_every_seed_reads(seeds, tmp_path):
    """The seeds are valid files, so that each damage starts from something the reader accepts."""
    for kind, reader in READERS.items():
        path = tmp_path / kind / f"input{reader.suffix}"
        path.parent.mkdir()
        path.write_bytes(seeds[kind])
        reader.read(path)


def test_a_binary_scenario_and_pairs_file_get_one_sentence(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_bytes(b"\xff\xfe\x00binary")
    with pytest.raises(SkyrouteError, match="not a text file in UTF-8"):
        Scenario.from_toml(bad)
    pairs = tmp_path / "pairs.csv"
    pairs.write_bytes(b"name,\xff\xfe\n")
    with pytest.raises(SkyrouteError, match="not a text file in UTF-8"):
        read_pairs(pairs, _QM)
