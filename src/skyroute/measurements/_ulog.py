"""PX4 ULog flight logs (read with pyulog) joined on time to the modem log flown with them.

The vehicle's position is the topic ``vehicle_global_position`` (``lat``, ``lon`` in
degrees, ``alt`` in metres above mean sea level). The altitude above ground is
``alt`` minus the ground's: `ground_amsl_m` when given, else the home position's
(topic ``home_position``), else the first valid fix's. UTC comes from the GNSS
receiver's ``time_utc_usec`` (topic ``vehicle_gps_position`` or ``sensor_gps``).

The modem log is a CSV with a ``time`` column and metric columns named as in
`COLUMNS` (``rsrp_dbm``, ``sinr_db``, ``pci``...; neighbour blocks as in a tidy
file). Its times are UTC (ISO 8601), or numbers: seconds on the flight log's clock
(its timestamps, from boot). ``clock_offset_s`` is added to them first. Each modem
row takes the fix nearest in time within the tolerance. A row lower than
`GROUND_HEIGHT_M` above the ground is marked as on the ground.
"""

from __future__ import annotations

import contextlib
import io
import os
from pathlib import Path

import numpy as np

from ..errors import InvalidInputError
from . import learn_extra, pandas
from ._clean import GROUND_HEIGHT_M, Piece, count, seconds
from ._tidy import tidy_piece
from ._values import floats, parsing, read_text_table

__all__ = ["MAGIC", "MODEM_SUFFIX", "modem_log_of", "read_ulog"]

#: The first bytes of a ULog file (the PX4 "ULog File Format": the magic, before the version byte).
MAGIC = b"ULog\x01\x12\x35"
#: The modem log beside a flight log ``NAME.ulg``: ``NAME.modem.csv``.
MODEM_SUFFIX = ".modem.csv"
_TOPICS = ("vehicle_global_position", "home_position", "vehicle_gps_position", "sensor_gps")


def modem_log_of(path: Path) -> Path:
    """The modem log that sits beside the flight log `path`."""
    return path.with_name(path.stem + MODEM_SUFFIX)


def _parse(path: Path):
    ULog = learn_extra("pyulog").ULog
    ULogException = learn_extra("pyulog.exceptions").ULogException

    # pyulog prints what it finds wrong in a file on standard output: a reader says it in its own sentence.
    with open(os.devnull, "w") as sink, contextlib.redirect_stdout(sink), contextlib.redirect_stderr(io.StringIO()):
        try:
            # Opened here, so that it is closed when pyulog gives up on it.
            with parsing(path, "ULog flight log"), open(path, "rb") as f:
                return ULog(f, message_name_filter_list=list(_TOPICS), disable_str_exceptions=True)
        except ULogException as err:
            raise InvalidInputError(f"{path}: not a readable ULog flight log ({err}).") from None


def _topic(log, name: str):
    """The fields of the first instance of topic `name` as arrays, or None if the log has none."""
    for d in log.data_list:
        if d.name == name and d.multi_id == 0:
            return d.data
    return None


def read_ulog(path: Path, options) -> Piece:
    """The modem log's rows at the flight log's positions, altitudes above ground."""
    pd = pandas()
    modem = Path(options.modem) if options.modem is not None else modem_log_of(path)
    if not modem.is_file():
        raise InvalidInputError(
            f"{path}: a flight log holds positions, not link quality; give its modem log (modem=, a CSV with time "
            f"and metrics) or put it beside it as {modem.name}."
        )
    log = _parse(path)
    with parsing(path, "ULog flight log"):
        position = _topic(log, "vehicle_global_position")
        if position is None or not {"timestamp", "lat", "lon", "alt"} <= set(position):
            raise InvalidInputError(f"{path}: the flight log has no vehicle_global_position, so no positions.")
        t_us = np.asarray(position["timestamp"], dtype=np.float64)
        lat = np.asarray(position["lat"], dtype=float)
        lon = np.asarray(position["lon"], dtype=float)
        amsl = np.asarray(position["alt"], dtype=float)
        home = _topic(log, "home_position") or {}
        home_alt = np.asarray(home.get("alt", []), dtype=float)
        home_ok = np.asarray(home.get("valid_alt", np.ones(home_alt.size)), dtype=bool)
        gps = _topic(log, "vehicle_gps_position") or _topic(log, "sensor_gps") or {}
        utc = np.asarray(gps.get("time_utc_usec", []), dtype=np.float64)
        stamp = np.asarray(gps.get("timestamp", np.zeros(utc.size)), dtype=np.float64)
        if home_ok.size != home_alt.size or stamp.size != utc.size:
            raise ValueError("topic fields of different lengths")
    valid = np.isfinite(lat) & np.isfinite(lon) & np.isfinite(amsl) & (np.abs(lat) <= 90) & (np.abs(lon) <= 180)
    valid &= np.isfinite(t_us)
    if not valid.any():
        raise InvalidInputError(f"{path}: the flight log has no valid position fix.")
    t_us, lat, lon, amsl = t_us[valid], lat[valid], lon[valid], amsl[valid]
    if options.ground_amsl_m is not None:
        ground_m = float(options.ground_amsl_m)
    else:
        ok = np.isfinite(home_alt) & home_ok
        ground_m = float(home_alt[np.flatnonzero(ok)[0]]) if ok.any() else float(amsl[np.argmin(t_us)])
    known = utc > 0
    utc_offset_s = float(np.median(utc[known] - stamp[known])) / 1e6 if known.any() else None

    piece = _modem_piece(modem)
    frame = piece.table
    dropped = piece.dropped
    log_s = frame.pop("_log_s").to_numpy(dtype=float) + options.clock_offset_s
    if "time" in frame.columns:
        if utc_offset_s is None:
            raise InvalidInputError(
                f"{path}: the flight log has no GNSS time (time_utc_usec) to put the UTC times of its modem log "
                f"{modem.name} on its clock; give the modem log's times as seconds on the flight log's clock."
            )
        log_s = log_s - utc_offset_s
    fixes = pd.DataFrame({"s": t_us / 1e6, "lat": lat, "lon": lon, "amsl": amsl}).sort_values("s")
    order = np.argsort(log_s, kind="stable")
    dated = np.isfinite(log_s[order])
    rows = pd.DataFrame({"s": log_s[order][dated], "k": order[dated]})
    joined = pd.merge_asof(rows, fixes, on="s", direction="nearest", tolerance=options.time_tolerance_s)
    n = len(frame)
    at = np.full((n, 3), np.nan)
    k = joined["k"].to_numpy()
    at[k] = joined[["lat", "lon", "amsl"]].to_numpy(dtype=float)
    far = ~np.isfinite(at[:, 0])
    count(dropped, f"without a position within {options.time_tolerance_s:g} s", int(far.sum()))
    frame["lat"], frame["lon"], frame["alt_m"] = at[:, 0], at[:, 1], at[:, 2] - ground_m
    if utc_offset_s is not None:
        frame["time"] = pd.to_datetime((log_s + utc_offset_s) * 1e9, utc=True).astype("datetime64[ns, UTC]")
    frame["ground"] = frame["alt_m"].to_numpy(dtype=float) < GROUND_HEIGHT_M
    keep = ~far
    neighbours = piece.neighbours
    if neighbours is not None:
        neighbours = neighbours[neighbours["row"].isin(frame["_row"][keep])]
    return Piece(str(path), frame[keep].reset_index(drop=True), neighbours, dropped, piece.notes)


def _modem_piece(modem: Path) -> Piece:
    """The modem log's rows, with ``_log_s`` (their time as seconds: UTC since 1970, or on the log's clock)."""
    frame = read_text_table(modem, "modem log")
    if "time" not in frame.columns:
        raise InvalidInputError(
            f"{modem}: a modem log needs a time column (UTC, or seconds on the flight log's clock)."
        )
    raw = frame["time"].to_numpy(dtype=object)
    clock_s, bad = floats(raw)
    numeric = not bad.any() and np.isfinite(clock_s).any()
    cells = {c: frame[c].to_numpy(dtype=object) for c in frame.columns if not (numeric and c == "time")}
    forbidden = [c for c in ("lat", "lon", "x_m", "y_m", "alt_m", "ground") if c in cells]
    if forbidden:
        raise InvalidInputError(f"{modem}: a modem log holds no {', '.join(forbidden)}; the flight log gives them.")
    piece = tidy_piece(modem, cells, "a modem log (time and metric columns)", position=False)
    table = piece.table
    if numeric:
        table["_log_s"] = clock_s[table["_row"].to_numpy()]
    else:
        table["_log_s"] = seconds(table["time"])
    return piece
