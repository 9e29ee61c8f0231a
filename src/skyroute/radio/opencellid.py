"""A sites file from an OpenCelliD export (``cell_towers.csv``), with its assumptions stated.

OpenCelliD lists cells with an estimated position (from crowd-sourced
measurements) and identifiers: ``radio, mcc, net, area, cell, unit, lon,
lat, range, samples, changeable, created, updated, averageSignal``. It has
no antenna height, azimuth, tilt or power, so the importer fills them in:

- cells are grouped into sites: LTE cells by operator and eNodeB
  (``cell >> 8``, the E-UTRAN cell identity's eNB part, TS 36.413), other
  cells by operator and position (within `site_radius_m` of a site's first
  cell); a site's position is the mean of its cells' positions;
- the n cells of a site get the azimuths ``360 k / n`` degrees, k in the
  order of their cell identities (a three-sector site: 0, 120, 240);
- every cell gets the same height, tilts and power (defaults: the paper's
  scenario, 25 m, no mechanical tilt, 6 degrees electrical, 46 dBm).

Distances are measured in a local azimuthal equidistant frame at the box's
centre (:mod:`skyroute.geo`).
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._atomic import atomic_path
from .._memory import check_file_size
from ..config import MAX_SITES_BYTES
from ..errors import InvalidInputError
from ..geo import GeoFrame, check_latlon

__all__ = ["CellAssumptions", "ImportReport", "from_opencellid", "OPENCELLID_COLUMNS"]

#: Columns of an OpenCelliD export, in their order (exports come with or without this header).
OPENCELLID_COLUMNS = ("radio", "mcc", "net", "area", "cell", "unit", "lon", "lat", "range", "samples", "changeable",
                      "created", "updated", "averageSignal")  # fmt: skip
RADIOS = ("GSM", "UMTS", "CDMA", "LTE", "NR")


@dataclass(frozen=True)
class CellAssumptions:
    """What the importer gives every cell, since OpenCelliD has none of it."""

    height_m: float = 25.0
    mechanical_tilt_deg: float = 0.0
    electrical_tilt_deg: float = 6.0
    tx_power_dbm: float = 46.0
    site_radius_m: float = 50.0


@dataclass(frozen=True)
class ImportReport:
    """What an import read and wrote.

    `in_box` counts the cells inside the box, `cells` those of the
    technologies asked for, and `left_out` the others, by technology
    (``{"UMTS": 2}``); `skipped` counts the unreadable rows.
    """

    rows: int
    in_box: int
    cells: int
    sites: int
    skipped: int
    left_out: dict[str, int] = field(default_factory=dict)

    def left_out_text(self, kept: tuple[str, ...]) -> str:
        """``2 GSM/UMTS cells left out; --radio GSM,UMTS,LTE,NR to keep them`` ('' when none was).

        >>> ImportReport(9, 9, 9, 3, 0, {"UMTS": 1, "GSM": 1}).left_out_text(("LTE", "NR"))
        '2 GSM/UMTS cells left out; --radio GSM,UMTS,LTE,NR to keep them'
        """
        n = sum(self.left_out.values())
        if not n:
            return ""
        names = [r for r in RADIOS if r in self.left_out]
        every = [r for r in RADIOS if r in self.left_out or r in {k.upper() for k in kept}]
        them = "it" if n == 1 else "them"
        return f"{n:,} {'/'.join(names)} cell{'' if n == 1 else 's'} left out; --radio {','.join(every)} to keep {them}"


def _check_box(box) -> tuple[float, float, float, float]:
    try:
        south, west, north, east = (float(v) for v in box)
    except (TypeError, ValueError):
        raise InvalidInputError(f"the box must be SOUTH WEST NORTH EAST in degrees, got {box!r}.") from None
    check_latlon(south, west, "the box's south-west corner")
    check_latlon(north, east, "the box's north-east corner")
    if not (south < north and west < east):
        raise InvalidInputError("the box must have SOUTH < NORTH and WEST < EAST.")
    return south, west, north, east


def _rows(path: Path):
    with open(path, encoding="utf-8", newline="") as f:
        reader = csv.reader(f)
        for k, row in enumerate(reader):
            if k == 0 and row and row[0].strip().lower() == "radio":
                continue  # the header
            yield k + 1, row


def from_opencellid(
    path: str | os.PathLike,
    out: str | os.PathLike,
    box,
    *,
    radios: tuple[str, ...] = ("LTE", "NR"),
    assumptions: CellAssumptions | None = None,
) -> ImportReport:
    """Write a sites file (:mod:`.sites`, in lat, lon) of the cells of an OpenCelliD export inside `box`.

    Parameters
    ----------
    path : path-like
        The OpenCelliD CSV.
    out : path-like
        The sites file to write (atomically).
    box : (south, west, north, east)
        Degrees.
    radios : tuple of str
        Technologies to keep.
    assumptions : CellAssumptions, optional

    Raises
    ------
    InvalidInputError
        An unreadable file, a bad box, or no cell inside it.
    """
    south, west, north, east = _check_box(box)
    kept_radios = tuple(r.upper() for r in radios)
    unknown = [r for r in kept_radios if r not in RADIOS]
    if unknown:
        raise InvalidInputError(f"unknown radio {unknown[0]!r}; OpenCelliD has {', '.join(RADIOS)}.")
    a = assumptions or CellAssumptions()
    p = Path(path)
    if not p.is_file():
        raise InvalidInputError(f"{p}: no such OpenCelliD file.")
    check_file_size(p, MAX_SITES_BYTES, "an OpenCelliD export", InvalidInputError)
    cells = []
    left_out: dict[str, int] = {}
    n_rows = skipped = 0
    try:
        for _, row in _rows(p):
            n_rows += 1
            if len(row) < 8:
                skipped += 1
                continue
            radio = row[0].strip().upper()
            if radio not in RADIOS:
                skipped += 1  # not a technology of OpenCelliD's: a damaged row
                continue
            try:
                mcc, net, area, cell = (int(v) for v in row[1:5])
                lon, lat = float(row[6]), float(row[7])
            except ValueError:
                skipped += 1
                continue
            if not (south <= lat <= north and west <= lon <= east):
                continue
            if radio in kept_radios:
                cells.append((radio, mcc, net, area, cell, lat, lon, row[9].strip() if len(row) > 9 else ""))
            else:
                left_out[radio] = left_out.get(radio, 0) + 1
    except UnicodeDecodeError:
        raise InvalidInputError(f"{p}: not a text file in UTF-8, so not an OpenCelliD CSV.") from None
    except csv.Error as err:
        raise InvalidInputError(f"{p}: not a readable CSV ({err}).") from None
    if not cells:
        others = ImportReport(n_rows, 0, 0, 0, skipped, left_out).left_out_text(kept_radios)
        raise InvalidInputError(
            f"{p}: none of its {n_rows:,} rows is a {'/'.join(kept_radios)} cell inside the box "
            f"{south:g}, {west:g} to {north:g}, {east:g}" + (f" ({others})." if others else ".")
        )
    frame = GeoFrame.at((south + north) / 2, (west + east) / 2)
    x, y = frame.from_latlon(np.array([c[5] for c in cells]), np.array([c[6] for c in cells]))
    sites = _group(cells, x, y, a.site_radius_m)
    _write(out, cells, sites, x, y, frame, a)
    return ImportReport(
        rows=n_rows,
        in_box=len(cells) + sum(left_out.values()),
        cells=len(cells),
        sites=len(sites),
        skipped=skipped,
        left_out=left_out,
    )


def _group(cells, x, y, radius_m: float) -> list[list[int]]:
    """Cells of each site, sites in order of their first cell."""
    sites: list[list[int]] = []
    by_enb: dict[tuple, int] = {}
    # Non-LTE sites by operator and a grid of `radius_m` squares, so that a cell is compared only
    # with the sites whose first cell lies in its square or the eight around it.
    by_square: dict[tuple, list[int]] = {}
    for k, (radio, mcc, net, _area, cell, *_rest) in enumerate(cells):
        if radio == "LTE":
            key = (mcc, net, cell >> 8)
            if key not in by_enb:
                by_enb[key] = len(sites)
                sites.append([])
            sites[by_enb[key]].append(k)
            continue
        sx, sy = int(math.floor(x[k] / radius_m)), int(math.floor(y[k] / radius_m))
        near = [
            s
            for dx in (-1, 0, 1)
            for dy in (-1, 0, 1)
            for s in by_square.get((radio, mcc, net, sx + dx, sy + dy), ())
            if math.hypot(x[k] - x[sites[s][0]], y[k] - y[sites[s][0]]) <= radius_m
        ]
        if near:
            sites[min(near)].append(k)  # the earliest such site, as a scan in file order would pick
        else:
            by_square.setdefault((radio, mcc, net, sx, sy), []).append(len(sites))
            sites.append([k])
    return sites


def _write(out, cells, sites, x, y, frame: GeoFrame, a: CellAssumptions) -> None:
    columns = ["site", "cell", "lat", "lon", "height_m", "azimuth_deg", "mechanical_tilt_deg", "electrical_tilt_deg",
               "tx_power_dbm", "radio", "mcc", "net", "area", "cell_id", "samples"]  # fmt: skip
    with atomic_path(out) as tmp, open(tmp, "w", encoding="utf-8", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(columns)
        centre_x = np.array([np.mean(x[members]) for members in sites])
        centre_y = np.array([np.mean(y[members]) for members in sites])
        site_lat, site_lon = frame.to_latlon(centre_x, centre_y)
        for s, members in enumerate(sites):
            lat, lon = site_lat[s], site_lon[s]
            ordered = sorted(members, key=lambda k: cells[k][4])
            for k_in_site, k in enumerate(ordered):
                radio, mcc, net, area, cell, _lat, _lon, samples = cells[k]
                azimuth = 360.0 * k_in_site / len(ordered)
                w.writerow([f"s{s}", f"{radio}-{mcc}-{net}-{cell}", f"{float(lat):.7f}", f"{float(lon):.7f}",
                            a.height_m, azimuth, a.mechanical_tilt_deg, a.electrical_tilt_deg, a.tx_power_dbm,
                            radio, mcc, net, area, cell, samples])  # fmt: skip
