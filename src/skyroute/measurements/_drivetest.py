"""Drive-test tool exports: one row per logged event, most cells empty, positions and metrics on different rows.

The columns read (any others are left aside) are named in `DRIVE_TEST_COLUMNS` and
the neighbour blocks ``PCI (LTE detected) - K``, ``RSRP (LTE detected) - K``,
``RSRQ (LTE detected) - K`` (K from 1 to 12 or more). A row with a metric or a
neighbour is a sample; a row with a latitude and a longitude is a fix. A sample
without a position of its own takes the fix nearest in time when that is within
the tolerance, and is dropped, counted, when none is: positions are never
extrapolated (nor interpolated between fixes).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np

from .._atomic import atomic_path
from ..errors import InvalidInputError
from . import Measurements, pandas
from ._clean import Piece, count
from ._tidy import iso_times, neighbour_table
from ._values import floats, integers, read_text_table, times

__all__ = ["DRIVE_TEST_COLUMNS", "is_drive_test", "read_drive_test", "write_drive_test"]

#: The export's columns and the tidy columns they fill.
DRIVE_TEST_COLUMNS = {
    "Time": "time",
    "Latitude": "lat",
    "Longitude": "lon",
    "RSRP (LTE pcell)": "rsrp_dbm",
    "RSRQ (LTE pcell)": "rsrq_db",
    "RS SNR": "sinr_db",
    "PCI (LTE pcell)": "pci",
    "Cell identification": "cell_id",
}
_METRICS = ("RSRP (LTE pcell)", "RSRQ (LTE pcell)", "RS SNR", "PCI (LTE pcell)", "Cell identification")
_BLOCK = re.compile(r"^(PCI|RSRP|RSRQ) \(LTE detected\) - ([1-9]\d{0,2})$")


def is_drive_test(columns: list[str]) -> bool:
    """Whether `columns` are a drive-test export's: time, latitude, longitude and a metric or neighbour block."""
    names = set(columns)
    return {"Time", "Latitude", "Longitude"} <= names and any(
        c in names or _BLOCK.match(c) for c in (*_METRICS, *names)
    )


def read_drive_test(path: Path, options) -> Piece:
    """The samples of a drive-test export, each with the position nearest in time (``options.time_tolerance_s``)."""
    pd = pandas()
    frame = read_text_table(path, "drive-test export")
    if not is_drive_test(list(frame.columns)):
        raise InvalidInputError(
            f"{path}: not a drive-test export: it needs the columns Time, Latitude, Longitude and a metric "
            f"({', '.join(_METRICS)}) or a neighbour block."
        )
    n = len(frame)
    cell = {c: frame[c].to_numpy(dtype=object) if c in frame.columns else np.full(n, "", dtype=object)
            for c in DRIVE_TEST_COLUMNS}  # fmt: skip
    blocks: dict[int, dict[str, np.ndarray]] = {}
    for c in frame.columns:
        if m := _BLOCK.match(c):
            blocks.setdefault(int(m.group(2)), {})[m.group(1)] = frame[c].to_numpy(dtype=object)
    sample = np.zeros(n, dtype=bool)
    for cells in (*(cell[c] for c in _METRICS), *(v for b in blocks.values() for v in b.values())):
        sample |= np.asarray(cells, dtype=object) != ""
    lat, bad_lat = floats(cell["Latitude"])
    lon, bad_lon = floats(cell["Longitude"])
    when, bad_time = times(cell["Time"])
    fix = np.isfinite(lat) & np.isfinite(lon) & ~bad_lat & ~bad_lon

    dropped: dict[str, int] = {}
    bad = np.zeros(n, dtype=bool)
    data: dict[str, Any] = {}

    def unreadable(mask: np.ndarray, name: str) -> None:
        count(dropped, f"with an unreadable {name}", int((mask & sample & ~bad).sum()))
        bad[mask & sample] = True

    unreadable(bad_time, "time")
    unreadable(bad_lat | bad_lon, "position")
    for column in _METRICS:
        name = DRIVE_TEST_COLUMNS[column]
        if name in ("pci", "cell_id"):
            values, present, wrong = integers(cell[column])
            array = pd.array(values, dtype="Int64")
            array[~present] = pd.NA
            data[name] = array
        else:
            data[name], wrong = floats(cell[column])
        unreadable(wrong, name)
    nb = []
    for k in sorted(blocks):
        b = blocks[k]
        empty = np.full(n, "", dtype=object)
        pci, has_pci, wrong_pci = integers(b.get("PCI", empty))
        rsrp, wrong_p = floats(b.get("RSRP", empty))
        rsrq, wrong_q = floats(b.get("RSRQ", empty))
        unreadable(wrong_pci | wrong_p | wrong_q, "neighbour measurement")
        nb.append((pci, has_pci, rsrp, rsrq))

    # Each sample's position: its own, or the nearest fix in time within the tolerance.
    take = sample & ~bad
    rows = np.flatnonzero(take)
    own = fix[rows]
    s_lat, s_lon = np.where(own, lat[rows], np.nan), np.where(own, lon[rows], np.nan)
    stamps = when.dt.tz_localize(None).to_numpy()  # UTC, as datetime64[ns]
    fixes = np.flatnonzero(fix & when.notna().to_numpy())
    need = ~own & when.notna().to_numpy()[rows]
    far = np.zeros(rows.size, dtype=bool)
    if need.any() and fixes.size:
        tol = pd.Timedelta(seconds=options.time_tolerance_s)
        left = pd.DataFrame({"t": stamps[rows[need]], "k": np.flatnonzero(need)}).sort_values("t")
        right = pd.DataFrame({"t": stamps[fixes], "lat": lat[fixes], "lon": lon[fixes]}).sort_values("t")
        joined = pd.merge_asof(left, right, on="t", direction="nearest", tolerance=tol)
        k = joined["k"].to_numpy()
        s_lat[k], s_lon[k] = joined["lat"].to_numpy(dtype=float), joined["lon"].to_numpy(dtype=float)
        far[k] = joined["lat"].isna().to_numpy()
    elif need.any():
        far[need] = True
    count(dropped, f"without a position within {options.time_tolerance_s:g} s", int(far.sum()))
    keep = ~far
    rows = rows[keep]
    table = pd.DataFrame(
        {
            "time": when.iloc[rows].reset_index(drop=True),
            "lat": s_lat[keep],
            "lon": s_lon[keep],
            **{name: values[rows] for name, values in data.items()},
        }
    )
    table["_row"] = np.arange(rows.size, dtype=np.int64)
    neighbours = neighbour_table(np.arange(rows.size), [tuple(v[rows] for v in b) for b in nb], dropped)
    return Piece(str(path), table, neighbours, dropped)


def write_drive_test(meas: Measurements, target: Path) -> None:
    """Write `meas` in the drive-test export layout: per sample, a fix row, then a row of its metrics and neighbours.

    The layout has no altitude (a file is named by its altitude, ``60m.csv``) and no RSSI,
    so rows at one altitude only are written, and ``rssi_dbm`` and ``ground`` are not.
    Positions in a map frame are written as the latitude and longitude of `meas.frame`.
    """
    pd = pandas()
    table = meas.table
    if "time" not in table.columns or table["time"].isna().any():
        raise InvalidInputError("the drive-test layout joins positions and metrics on time; every row needs a time.")
    alts = np.unique(meas.values("alt_m"))
    if alts.size > 1:
        raise InvalidInputError(
            f"the drive-test layout holds one altitude a file (in its name); these rows are at {alts.size} altitudes."
        )
    if {"lat", "lon"} <= set(table.columns):
        lat, lon = meas.values("lat"), meas.values("lon")
    elif meas.frame is not None:
        lat, lon = meas.frame.to_latlon(meas.values("x_m"), meas.values("y_m"))
    else:
        raise InvalidInputError(
            "the drive-test layout gives positions in latitude and longitude; these rows have none."
        )
    n = len(table)
    nb = meas.neighbours
    blocks = int(nb.groupby("row").size().max()) if nb is not None and len(nb) else 0
    columns = ["Time", "Latitude", "Longitude", *_METRICS]
    columns += [f"{q} (LTE detected) - {k}" for k in range(1, blocks + 1) for q in ("PCI", "RSRP", "RSRQ")]
    out = pd.DataFrame("", index=range(2 * n), columns=columns, dtype=object)
    stamps = iso_times(table["time"])
    out.loc[0::2, "Time"] = stamps
    out.loc[0::2, "Latitude"] = [repr(float(v)) for v in lat]
    out.loc[0::2, "Longitude"] = [repr(float(v)) for v in lon]
    out.loc[1::2, "Time"] = stamps
    by_name = {name: column for column, name in DRIVE_TEST_COLUMNS.items()}
    for name in ("rsrp_dbm", "rsrq_db", "sinr_db", "pci", "cell_id"):
        if name in table.columns:
            out.loc[1::2, by_name[name]] = _texts(table[name])
    if nb is not None and blocks:
        k = nb.groupby("row").cumcount().to_numpy() + 1
        rows = 2 * nb["row"].to_numpy() + 1
        for q, name in (("PCI", "pci"), ("RSRP", "rsrp_dbm"), ("RSRQ", "rsrq_db")):
            text = _texts(nb[name])
            for b in range(1, blocks + 1):
                at = k == b
                out.loc[rows[at], f"{q} (LTE detected) - {b}"] = text[at]
    with atomic_path(target) as tmp:
        out.to_csv(tmp, index=False, lineterminator="\n")


def _texts(values) -> np.ndarray:
    """Each value as a CSV cell: exact (repr) for floats, empty where missing."""
    missing = values.isna().to_numpy()
    if values.dtype.kind == "f":
        text = np.array([repr(float(v)) for v in values.to_numpy(dtype=float)], dtype=object)
    else:
        text = np.array([str(v) for v in values.to_numpy(dtype=object)], dtype=object)
    text[missing] = ""
    return text
