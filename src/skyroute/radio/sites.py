"""Networks as lists of cells: the hex19 layout, a sites file, listed positions, and an OpenCelliD import.

The map kernel reads one table of cells grouped by site (:class:`Cells`).
``layout = "hex19"`` builds it from the layout and the scenario's values;
``layout = "sites"`` reads it from a CSV file, one row per cell:

=====================  ==============================================================
column                 meaning
=====================  ==============================================================
``site``               the site's name; rows of one site share its position
``lat``, ``lon``       WGS84 degrees (the area needs ``anchor`` or ``crs``), or
``x_m``, ``y_m``       metres of the map frame
``height_m``           antenna height above ground, m
``azimuth_deg``        boresight, degrees clockwise from north (the map's y axis)
``mechanical_tilt_deg`` downtilt of the panel, degrees (positive: down)
``electrical_tilt_deg`` the pattern's tilt below the horizon, degrees (for the
                       models with one; ignored by the others)
``tx_power_dbm``       transmit power over the bandwidth, dBm
``antenna_preset``     optional: a preset of :data:`.antenna.PRESETS` for this cell
                       (default: the scenario's pattern)
``cell``               optional: the cell's name (default ``site:k``)
=====================  ==============================================================

Azimuths in the file are compass bearings because operators' data are; the
kernel counts angles counterclockwise from east (TR 38.901's global
coordinate system), ``90 - azimuth``.
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._memory import read_csv_rows
from ..config import MAX_SITES_BYTES
from ..errors import InvalidInputError, ScenarioError
from ..geo import GeoFrame
from . import antenna
from .layout import LAYOUTS

__all__ = [
    "Cells", "SITE_COLUMNS", "network_cells", "read_sites", "write_sites", "hex19_cells", "positions_cells",
    "on_rooftops",
]  # fmt: skip

#: The required columns of a sites file (besides lat, lon or x_m, y_m).
SITE_COLUMNS = ("site", "height_m", "azimuth_deg", "mechanical_tilt_deg", "electrical_tilt_deg", "tx_power_dbm")
_NUMERIC = SITE_COLUMNS[1:]


@dataclass(frozen=True, eq=False)
class Cells:
    """The cells of a network, grouped by site.

    Attributes
    ----------
    site_names : tuple of str
    site_xy_m : ndarray, shape (S, 2)
        Site positions in the map frame, metres.
    site_first : ndarray of int64, shape (S + 1,)
        Cells of site s are ``site_first[s]:site_first[s + 1]``.
    names : tuple of str
        Cell names; a map's serving-cell index is a position in this list.
    boresight_deg : ndarray, shape (C,)
        Counterclockwise from east (x), degrees.
    mechanical_tilt_deg, electrical_tilt_deg, tx_power_dbm, height_m : ndarray, shape (C,)
    preset : tuple of (str or None)
        Each cell's antenna preset; None for the scenario's pattern.
    """

    site_names: tuple[str, ...]
    site_xy_m: np.ndarray
    site_first: np.ndarray
    names: tuple[str, ...]
    boresight_deg: np.ndarray
    mechanical_tilt_deg: np.ndarray
    electrical_tilt_deg: np.ndarray
    tx_power_dbm: np.ndarray
    height_m: np.ndarray
    preset: tuple[str | None, ...]

    @property
    def n_cells(self) -> int:
        return len(self.names)

    def site_of_cell(self) -> np.ndarray:
        """The site index of each cell."""
        return np.repeat(np.arange(len(self.site_names)), np.diff(self.site_first))

    def kernel_tables(self, ant) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The kernel's ``(cell_f, cell_pattern, patterns)`` for the scenario antenna `ant`.

        ``cell_f[c]`` = boresight, mechanical tilt, electrical tilt, power,
        height and the column's steering ``cos(90 + electrical tilt)`` (as the
        kernel needs it); ``patterns`` one row a distinct :class:`.antenna.Pattern`.
        """
        steer = np.array([math.cos(math.radians(90.0 + t)) for t in self.electrical_tilt_deg])
        cell_f = np.column_stack(
            [self.boresight_deg, self.mechanical_tilt_deg, self.electrical_tilt_deg, self.tx_power_dbm, self.height_m,
             steer]
        )  # fmt: skip
        rows: dict[tuple, int] = {}
        index = np.empty(self.n_cells, dtype=np.int64)
        for c in range(self.n_cells):
            etilt = float(self.electrical_tilt_deg[c])
            pattern = ant.pattern(etilt, self.preset[c])
            # One index per pattern and electrical tilt (a column steers by it): the kernel compares indices only.
            index[c] = rows.setdefault((*antenna.encode_pattern(pattern), etilt), len(rows))
        width = antenna.PATTERN_WIDTH
        table = np.array([key[:width] for key in rows], dtype=float).reshape(len(rows), width)
        return np.ascontiguousarray(cell_f), index, table


def hex19_cells(network, ant) -> Cells:
    """The 19-site, 57-cell layout as cells: site s, sector k is cell ``3 s + k``."""
    xy = LAYOUTS["hex19"](network.isd_m)
    n = xy.shape[0]
    k = len(network.sector_boresights_deg)
    etilt = float(ant.electrical_tilt_deg or 0.0)
    return Cells(
        site_names=tuple(str(s) for s in range(n)),
        site_xy_m=xy,
        site_first=np.arange(0, k * n + 1, k, dtype=np.int64),
        names=tuple(f"{s}:{j}" for s in range(n) for j in range(k)),
        boresight_deg=np.tile(np.array(network.sector_boresights_deg, dtype=float), n),
        mechanical_tilt_deg=np.full(k * n, float(ant.mechanical_tilt_deg)),
        electrical_tilt_deg=np.full(k * n, etilt),
        tx_power_dbm=np.full(k * n, float(network.tx_power_dbm)),
        height_m=np.full(k * n, float(network.bs_height_m)),
        preset=(None,) * (k * n),
    )


def positions_cells(network, ant) -> Cells:
    """One cell a site at the listed ``site_positions_m`` (``layout = "positions"``), boresight along x.

    Examples
    --------
    >>> from skyroute.radio.scenario import Scenario
    >>> s = Scenario.paper().replace(network={"layout": "positions", "site_positions_m": [[0, 0], [300, 50]]})
    >>> c = positions_cells(s.network, s.antenna)
    >>> c.names, c.site_xy_m.tolist(), c.height_m.tolist()
    (('0:0', '1:0'), [[0.0, 0.0], [300.0, 50.0]], [25.0, 25.0])
    """
    xy = np.array(network.site_positions_m, dtype=np.float64).reshape(-1, 2)
    n = xy.shape[0]
    return Cells(
        site_names=tuple(str(s) for s in range(n)),
        site_xy_m=xy,
        site_first=np.arange(n + 1, dtype=np.int64),
        names=tuple(f"{s}:0" for s in range(n)),
        boresight_deg=np.zeros(n),
        mechanical_tilt_deg=np.full(n, float(ant.mechanical_tilt_deg)),
        electrical_tilt_deg=np.full(n, float(ant.electrical_tilt_deg or 0.0)),
        tx_power_dbm=np.full(n, float(network.tx_power_dbm)),
        height_m=np.full(n, float(network.bs_height_m)),
        preset=(None,) * n,
    )


def on_rooftops(cells: Cells, buildings, roof_clearance_m: float) -> Cells:
    """`cells` with each antenna at ``max(its height, roof under its site + roof_clearance_m)``.

    `buildings` is a :class:`~skyroute.radio.buildings.Buildings` (the roof:
    :meth:`~skyroute.radio.buildings.Buildings.roof_at`, 0 m on open ground).

    Examples
    --------
    >>> from skyroute.radio.buildings import Buildings
    >>> from skyroute.radio.scenario import Scenario
    >>> s = Scenario.paper().replace(network={"layout": "positions", "site_positions_m": [[5, 5], [50, 5]]})
    >>> tower = Buildings(np.array([[0.0, 0.0, 10.0, 10.0, 40.0]]))
    >>> on_rooftops(positions_cells(s.network, s.antenna), tower, 3.0).height_m.tolist()
    [43.0, 25.0]
    """
    from dataclasses import replace

    roof = buildings.roof_at(cells.site_xy_m[:, 0], cells.site_xy_m[:, 1])
    lowest = np.repeat(roof + float(roof_clearance_m), np.diff(cells.site_first))
    return replace(cells, height_m=np.maximum(cells.height_m, lowest))


def network_cells(scenario) -> Cells:
    """The cells of a scenario's network: its layout, its sites file or its listed positions, mounted as it says."""
    net = scenario.network
    if net.layout == "sites":
        assert net.sites_file is not None
        cells = read_sites(net.sites_file, scenario.area.frame)
    elif net.layout == "positions":
        cells = positions_cells(net, scenario.antenna)
    else:
        cells = hex19_cells(net, scenario.antenna)
    if net.mount == "rooftop":
        cells = on_rooftops(cells, scenario.city(), net.roof_clearance_m)
    return cells


def read_sites(path: str | os.PathLike, frame: GeoFrame | None = None) -> Cells:
    """Read a sites file (see the module's text); rows with lat/lon need `frame`.

    Raises
    ------
    ScenarioError
        An unreadable file, a missing column, a value that is not a number or
        out of range, or positions in degrees without a frame; the message
        names the row and the column.
    """
    p = Path(path)
    rows = read_csv_rows(p, MAX_SITES_BYTES, "a sites CSV", ScenarioError)
    if not rows:
        raise ScenarioError(f"{p}: the sites file lists no cells.")
    header = set(rows[0])
    missing = [c for c in SITE_COLUMNS if c not in header]
    geo, metric = {"lat", "lon"} <= header, {"x_m", "y_m"} <= header
    if not (geo or metric):
        missing.append("lat, lon (or x_m, y_m)")
    if missing:
        raise ScenarioError(
            f"{p}: the sites file lacks the column{'s' if len(missing) > 1 else ''} {', '.join(missing)}."
        )
    if geo and frame is None and not metric:
        raise ScenarioError(
            f'{p}: the sites are given in lat, lon; add [area] anchor = [lat, lon] or crs = "EPSG:..." to the scenario.'
        )
    values = {c: np.array([_number(p, k, r, c) for k, r in enumerate(rows)]) for c in _NUMERIC}
    if metric:
        x = np.array([_number(p, k, r, "x_m") for k, r in enumerate(rows)])
        y = np.array([_number(p, k, r, "y_m") for k, r in enumerate(rows)])
    else:
        assert frame is not None
        lat = np.array([_number(p, k, r, "lat") for k, r in enumerate(rows)])
        lon = np.array([_number(p, k, r, "lon") for k, r in enumerate(rows)])
        try:
            x, y = frame.from_latlon(lat, lon)
        except InvalidInputError as err:
            raise ScenarioError(f"{p}: {err}") from None
    _check_ranges(p, values)
    presets = [(r.get("antenna_preset") or "").strip() or None for r in rows]
    for k, name in enumerate(presets):
        if name is not None and name not in antenna.PRESETS:
            known = ", ".join(antenna.PRESETS)
            raise ScenarioError(f"{p}: row {k + 2}: unknown antenna_preset {name!r}; the presets are: {known}.")
    # Group rows by site, sites in order of first appearance and cells in file order within a site.
    site_of = [str(r["site"]).strip() for r in rows]
    if any(not s for s in site_of):
        raise ScenarioError(f"{p}: row {site_of.index('') + 2}: the site has no name.")
    rows_of: dict[str, list[int]] = {}
    for k, name in enumerate(site_of):
        rows_of.setdefault(name, []).append(k)
    names = list(rows_of)
    order = [k for name in names for k in rows_of[name]]
    site_xy = np.empty((len(names), 2))
    for s, name in enumerate(names):
        members = rows_of[name]
        pos = np.column_stack([x[members], y[members]])
        if np.ptp(pos, axis=0).max() > 1.0:
            raise ScenarioError(f"{p}: the cells of site {name!r} are more than 1 m apart; one site, one position.")
        site_xy[s] = pos[0]
    counts = np.array([len(rows_of[n]) for n in names])
    cell_names = [(rows[k].get("cell") or "").strip() or f"{site_of[k]}:{k}" for k in order]
    o = np.array(order)
    return Cells(
        site_names=tuple(names),
        site_xy_m=site_xy,
        site_first=np.concatenate(([0], np.cumsum(counts))).astype(np.int64),
        names=tuple(cell_names),
        boresight_deg=90.0 - values["azimuth_deg"][o],
        mechanical_tilt_deg=values["mechanical_tilt_deg"][o],
        electrical_tilt_deg=values["electrical_tilt_deg"][o],
        tx_power_dbm=values["tx_power_dbm"][o],
        height_m=values["height_m"][o],
        preset=tuple(presets[k] for k in order),
    )


def _number(path: Path, k: int, row: dict, column: str) -> float:
    text = row.get(column)
    try:
        value = float(text) if text is not None else math.nan
    except ValueError:
        raise ScenarioError(f"{path}: row {k + 2}: {column} must be a number, got {text!r}.") from None
    if not math.isfinite(value):
        raise ScenarioError(f"{path}: row {k + 2}: {column} must be a finite number, got {text!r}.")
    return value


_RANGES = {
    "height_m": (0.0, 500.0),
    "azimuth_deg": (-360.0, 360.0),
    "mechanical_tilt_deg": (-90.0, 90.0),
    "electrical_tilt_deg": (-90.0, 90.0),
    "tx_power_dbm": (-50.0, 80.0),
}


def _check_ranges(path: Path, values: dict[str, np.ndarray]) -> None:
    for column, (lo, hi) in _RANGES.items():
        bad = np.flatnonzero(
            (values[column] < lo) | (values[column] > hi) | ((column == "height_m") & (values[column] <= 0))
        )
        if bad.size:
            k = int(bad[0])
            raise ScenarioError(
                f"{path}: row {k + 2}: {column} {values[column][k]:g} is outside {lo:g} to {hi:g}"
                + (" (and must be above 0)." if column == "height_m" else ".")
            )


def write_sites(path: str | os.PathLike, cells: Cells) -> None:
    """Write `cells` as a sites file in metres of the map frame (``x_m``, ``y_m``)."""
    from .._atomic import atomic_path

    site = cells.site_of_cell()
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["site", "cell", "x_m", "y_m", *SITE_COLUMNS[1:], "antenna_preset"])
        for c in range(cells.n_cells):
            s = site[c]
            w.writerow(
                [
                    cells.site_names[s],
                    cells.names[c],
                    repr(float(cells.site_xy_m[s, 0])),
                    repr(float(cells.site_xy_m[s, 1])),
                    repr(float(cells.height_m[c])),
                    repr(float((90.0 - cells.boresight_deg[c]) % 360.0)),
                    repr(float(cells.mechanical_tilt_deg[c])),
                    repr(float(cells.electrical_tilt_deg[c])),
                    repr(float(cells.tx_power_dbm[c])),
                    cells.preset[c] or "",
                ]
            )
