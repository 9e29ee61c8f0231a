"""The rules every measurement row passes, whatever file it came from, each stated once.

A reader turns its file into a raw table (the columns of `COLUMNS`, NaN where
a value is missing) and hands it to :func:`clean`, which drops what cannot be
used, counting each dropped row under the first rule it fails, and marks the
rows logged on the ground.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidInputError

__all__ = [
    "GROUND_HEIGHT_M",
    "NEAR_LAUNCH_M",
    "RANGES",
    "STATIONARY_M",
    "STATIONARY_WINDOW_S",
    "Piece",
    "Range",
    "alt_from_name",
    "clean",
    "ground_rows",
]


@dataclass(frozen=True)
class Range:
    """The values a column may physically take; a row outside is dropped, counted as "with LABEL out of range"."""

    column: str
    label: str
    low: float
    high: float
    source: str


#: The physical ranges, each once, with where it comes from. The 3GPP reporting ranges are NR's
#: (TS 38.133 section 10.1), which contain LTE's (TS 36.133 section 9.1: RSRP -140 to -44 dBm, its
#: extended range -156 to -31 dBm; RSRQ -19.5 to -3 dB, extended -34 to 2.5 dB).
RANGES: tuple[Range, ...] = (
    Range("rsrp_dbm", "RSRP", -156.0, -31.0, "3GPP TS 38.133 Table 10.1.6.1-1, SS-RSRP reporting range for L3"),
    Range("rsrq_db", "RSRQ", -43.0, 20.0, "3GPP TS 38.133 Table 10.1.11.1-1, SS-RSRQ reporting range"),
    Range(
        "sinr_db",
        "SINR",
        -30.0,
        50.0,
        "a plausibility bound, wider than the SS-SINR reporting range of -23 to 40 dB (3GPP TS 38.133 "
        "Table 10.1.16.1-1), since drive-test tools report SINR they estimate themselves",
    ),
    Range("pci", "PCI", 0.0, 1007.0, "3GPP TS 38.211 section 7.4.2.1: 1008 NR cell identities (LTE has 504)"),
)

#: The metrics of the serving cell: a row with none of them (and no neighbour) measures nothing.
METRICS = ("rsrp_dbm", "rsrq_db", "sinr_db", "rssi_dbm")

#: A row is stationary when it lies in a stretch of STATIONARY_WINDOW_S, within the log, over which the vehicle stayed
#: within STATIONARY_M of where the stretch began (0.3 m/s: below any survey flight's speed, above a standing GNSS
#: receiver's drift). A log that starts or ends in flight has no such stretch at its ends.
STATIONARY_M = 3.0
STATIONARY_WINDOW_S = 10.0
#: ... and on the ground when it is stationary this close to the launch point (the first position) or the landing
#: point (the last): a take-off, landing or battery swap, or a vertical climb over the pad.
NEAR_LAUNCH_M = 20.0
#: A flight log with its own altitude: a row below this height above the take-off point is on the ground.
GROUND_HEIGHT_M = 1.0

# A file name's altitude: "60m.csv", "flight_62.5m_north.csv" (one number followed by "m", standing alone).
_ALT_IN_NAME = re.compile(r"(?<![0-9A-Za-z.])(\d+(?:\.\d+)?)\s?m(?![0-9A-Za-z])")


def alt_from_name(path: Path) -> float:
    """The altitude in `path`'s name (``60m.csv``: 60.0), or one sentence saying the name holds none or several.

    >>> alt_from_name(Path("logs/60m.csv")), alt_from_name(Path("north_62.5m.csv"))
    (60.0, 62.5)
    """
    found = _ALT_IN_NAME.findall(path.stem)
    if len(found) != 1:
        what = "no altitude" if not found else f"{len(found)} altitudes ({', '.join(f + ' m' for f in found)})"
        raise InvalidInputError(f"{path}: its name holds {what}; name a file by its altitude (60m.csv) or give alt_m.")
    return float(found[0])


@dataclass
class Piece:
    """One file read: its raw rows, neighbours, what its reader already dropped and said.

    ``table`` holds columns of `COLUMNS` and ``_row``, each row's number in the file's
    samples, which ``neighbours`` (``row``, ``pci``, ``rsrp_dbm``, ``rsrq_db``) refer to.
    ``alt_per_file`` says that the altitude is the file's, not measured row by row.
    """

    source: str
    table: Any
    neighbours: Any = None
    dropped: dict[str, int] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    alt_per_file: bool = False


def count(dropped: dict[str, int], reason: str, n: int) -> None:
    """Add `n` rows dropped for `reason` (nothing when `n` is 0)."""
    if n:
        dropped[reason] = dropped.get(reason, 0) + int(n)


def apply_altitude(piece: Piece, alt_m: float | None) -> None:
    """Give every row the file's altitude `alt_m`, or check that the rows have their own."""
    table = piece.table
    has = "alt_m" in table.columns
    if alt_m is None:
        if not has:
            raise InvalidInputError(
                f"{piece.source}: its rows have no altitude; give alt_m, or alt_from_name for files named like 60m.csv."
            )
        return
    if not (math.isfinite(alt_m) and alt_m >= 0.0):
        raise InvalidInputError(f"the altitude must be 0 m or more above ground, got {alt_m!r}.")
    if has:
        own = table["alt_m"].to_numpy(dtype=float, na_value=np.nan)
        own = own[np.isfinite(own)]
        if own.size and np.abs(own - alt_m).max() > 0.5:
            raise InvalidInputError(
                f"{piece.source}: its rows' own altitudes ({own.min():g} to {own.max():g} m) disagree with the "
                f"file's altitude of {alt_m:g} m; leave out alt_m and alt_from_name to keep them."
            )
    table["alt_m"] = float(alt_m)
    piece.alt_per_file = True


def _swap_if_swapped(piece: Piece) -> None:
    """Latitude and longitude swapped: latitudes past 90 degrees with every longitude within 90: swapped back, said."""
    table = piece.table
    lat = table["lat"].to_numpy(dtype=float, na_value=np.nan)
    lon = table["lon"].to_numpy(dtype=float, na_value=np.nan)
    both = np.isfinite(lat) & np.isfinite(lon)
    if both.any() and (np.abs(lat[both]) > 90.0).any() and (np.abs(lon[both]) <= 90.0).all():
        table["lat"], table["lon"] = lon, lat
        piece.notes.append(f"{piece.source}: its latitudes and longitudes were swapped (latitudes past 90 degrees); "
                           "read swapped back")  # fmt: skip


def clean(piece: Piece) -> None:
    """Drop the rows of `piece` that cannot be used, each counted under the first rule it fails; mark ground rows.

    The rules, in order: a position (lat and lon within their ranges, or x_m and y_m),
    an altitude, a measurement (a serving-cell metric or a neighbour), every value
    within `RANGES`, a time not already seen in the file (rows at the same time are
    merged into the first, value by value).
    """
    table = piece.table
    dropped = piece.dropped
    keep = np.ones(len(table), dtype=bool)

    def drop(mask: np.ndarray, reason: str) -> None:
        newly = mask & keep
        count(dropped, reason, int(newly.sum()))
        keep[newly] = False

    if {"lat", "lon"} <= set(table.columns):
        _swap_if_swapped(piece)
        lat = table["lat"].to_numpy(dtype=float, na_value=np.nan)
        lon = table["lon"].to_numpy(dtype=float, na_value=np.nan)
        drop(~(np.isfinite(lat) & np.isfinite(lon)), "without a position")
        drop((np.abs(lat) > 90.0) | (np.abs(lon) > 180.0), "with a position off the Earth (|lat| > 90 or |lon| > 180)")
    else:
        x = table["x_m"].to_numpy(dtype=float, na_value=np.nan)
        y = table["y_m"].to_numpy(dtype=float, na_value=np.nan)
        drop(~(np.isfinite(x) & np.isfinite(y)), "without a position")
    alt = table["alt_m"].to_numpy(dtype=float, na_value=np.nan)
    drop(~np.isfinite(alt), "without an altitude")
    drop(alt < -100.0, "with an altitude below -100 m")
    neighbours = piece.neighbours
    if neighbours is not None and len(neighbours):
        neighbours = _clean_neighbours(neighbours, dropped)
        has_neighbour = np.isin(table["_row"].to_numpy(), neighbours["row"].to_numpy())
    else:
        has_neighbour = np.zeros(len(table), dtype=bool)
    metrics = [c for c in METRICS if c in table.columns]
    measured = has_neighbour.copy()
    for c in metrics:
        measured |= np.isfinite(table[c].to_numpy(dtype=float, na_value=np.nan))
    drop(~measured, "without a measurement (every metric empty or NaN)")
    for r in RANGES:
        if r.column in table.columns:
            v = table[r.column].to_numpy(dtype=float, na_value=np.nan)
            drop(np.isfinite(v) & ((v < r.low) | (v > r.high)), f"with {r.label} out of range")
    table = table[keep]
    if "time" in table.columns:
        table, joined = _merge_same_times(table, dropped)
        if neighbours is not None and joined:
            neighbours = neighbours.assign(row=neighbours["row"].map(lambda r: joined.get(r, r)))
    if neighbours is not None:
        neighbours = neighbours[neighbours["row"].isin(table["_row"])].reset_index(drop=True)
    piece.table, piece.neighbours = table.reset_index(drop=True), neighbours
    if piece.alt_per_file:
        _mark_ground(piece)


def _clean_neighbours(neighbours, dropped: dict[str, int]):
    """The neighbour measurements within `RANGES` with a PCI and a power or quality; the others counted."""
    keep = np.ones(len(neighbours), dtype=bool)
    for r in RANGES:
        if r.column in neighbours.columns:
            v = neighbours[r.column].to_numpy(dtype=float, na_value=np.nan)
            bad = keep & np.isfinite(v) & ((v < r.low) | (v > r.high))
            count(dropped, f"neighbour measurements with {r.label} out of range", int(bad.sum()))
            keep &= ~bad
    return neighbours[keep].reset_index(drop=True)


def _merge_same_times(table, dropped: dict[str, int]) -> tuple[object, dict[int, int]]:
    """Rows at a time already seen in the file, merged into the first (its values kept where both have one).

    Returns the table and, for each merged row's number, the number of the row it joined
    (whose neighbours its neighbours join).
    """
    times = table["time"]
    dated = times.notna().to_numpy()
    dup = dated & times.duplicated(keep="first").to_numpy()
    n = int(dup.sum())
    if not n:
        return table, {}
    count(dropped, "at a time already seen in the file (merged into the first)", n)
    first = table[dated].groupby("time", sort=False)["_row"].transform("first")
    joined = {int(a): int(b) for a, b in zip(table["_row"][dated][dup[dated]], first[dup[dated]], strict=True)}
    merged = table[dated].groupby("time", sort=False, as_index=False).first()
    # groupby().first() turns an all-NaN column's dtype to object: each column gets its own back.
    merged = merged.astype({c: table[c].dtype for c in merged.columns})
    return _pd().concat([merged, table[~dated]], ignore_index=True)[table.columns], joined


def ground_rows(t_s: np.ndarray, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    """Rows logged on the ground: stationary (`STATIONARY_M` over `STATIONARY_WINDOW_S`) near the launch or landing.

    `t_s` are seconds (any origin), `x_m`, `y_m` metres east and north; rows need not be
    in time order. The launch point is the earliest row's position, the landing point the
    latest's (`NEAR_LAUNCH_M`).

    >>> t = np.arange(60.0)
    >>> x = np.concatenate([np.zeros(20), np.arange(1, 21) * 10.0, np.full(20, 200.0)])
    >>> np.flatnonzero(ground_rows(t, x, np.zeros(60))).tolist() == [*range(20), *range(39, 60)]
    True
    """
    n = t_s.size
    if n == 0:
        return np.zeros(0, dtype=bool)
    order = np.argsort(t_s, kind="stable")
    ts, xs, ys = t_s[order], x_m[order], y_m[order]

    # The stretches that start at each row: within the log, and still at each quarter of their length.
    still_from = ts + STATIONARY_WINDOW_S <= ts[-1]
    for part in (0.25, 0.5, 0.75, 1.0):
        dt = part * STATIONARY_WINDOW_S
        still_from &= np.hypot(np.interp(ts + dt, ts, xs) - xs, np.interp(ts + dt, ts, ys) - ys) < STATIONARY_M
    # A row is stationary when a still stretch that started at most one window before it covers it.
    starts = np.concatenate([[0], np.cumsum(still_from)])
    first = np.searchsorted(ts, ts - STATIONARY_WINDOW_S, side="left")
    last = np.searchsorted(ts, ts, side="right")
    stationary = starts[last] - starts[first] > 0
    near = np.minimum(np.hypot(xs - xs[0], ys - ys[0]), np.hypot(xs - xs[-1], ys - ys[-1])) <= NEAR_LAUNCH_M
    out = np.empty(n, dtype=bool)
    out[order] = stationary & near
    return out


def _mark_ground(piece: Piece) -> None:
    """Mark the rows of a file flown at one altitude that were logged on the ground (by its positions and times)."""
    table = piece.table
    if "time" not in table.columns or not len(table):
        piece.notes.append(f"{piece.source}: no times, so its rows on the ground could not be looked for")
        return
    times = table["time"]
    dated = times.notna().to_numpy()
    t_s = seconds(times[dated])
    if {"x_m", "y_m"} <= set(table.columns):
        x = table["x_m"].to_numpy(dtype=float)[dated]
        y = table["y_m"].to_numpy(dtype=float)[dated]
    else:
        from ..geo import GeoFrame

        lat = table["lat"].to_numpy(dtype=float)[dated]
        lon = table["lon"].to_numpy(dtype=float)[dated]
        x, y = GeoFrame.at(float(lat[0]), float(lon[0])).from_latlon(lat, lon) if lat.size else (lat, lon)
    ground = np.zeros(len(table), dtype=bool)
    ground[dated] = ground_rows(t_s, np.asarray(x), np.asarray(y))
    if "ground" in table.columns:
        ground |= table["ground"].to_numpy(dtype=bool, na_value=False)
    table["ground"] = ground


def seconds(times) -> np.ndarray:
    """Seconds since 1970 (UTC) of a pandas series of UTC times, whatever its resolution."""
    pd = _pd()
    return ((times - pd.Timestamp(0, tz="UTC")) / pd.Timedelta(seconds=1)).to_numpy(dtype=float)


def _pd():
    from . import pandas

    return pandas()
