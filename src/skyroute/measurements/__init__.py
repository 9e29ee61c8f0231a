"""Measurements of link quality (drive-test and flight logs) as one tidy table: `Measurements`.

The columns, with their units, are declared once in `COLUMNS`; every reader
fills them and every learner reads them. Positions come as ``lat``/``lon``
(WGS 84, degrees) for real logs, or as ``x_m``/``y_m`` in a map's frame for a
simulated campaign; ``alt_m`` is above ground. Needs the ``learn`` extra
(pandas; pyarrow for Parquet, pyulog for flight logs).

`read` takes a file or a folder of any format of `FORMATS` (skyroute's tidy
CSV and Parquet, drive-test tool exports, PX4 ULog flight logs with their modem
logs), drops the rows it cannot use by the rules of ``_clean`` (`RANGES`, ...),
counting each, and marks the rows logged on the ground; `write` saves the table
as tidy CSV or Parquet. docs/measurements.md describes it all.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from .._text import plural
from ..errors import InvalidInputError, MissingExtraError

if TYPE_CHECKING:
    import pandas as pd

    from ..geo import GeoFrame

__all__ = [
    "COLUMNS",
    "FORMATS",
    "FORMAT_NAMES",
    "RANGES",
    "Column",
    "Format",
    "Measurements",
    "Range",
    "dropped_text",
    "formats_help",
    "pandas",
    "read",
    "write",
]


@dataclass(frozen=True)
class Column:
    """One column of the tidy table: its name (with its unit), dtype and meaning."""

    name: str
    dtype: str
    help: str
    required: bool = False


COLUMNS: tuple[Column, ...] = (
    Column("time", "datetime64[ns, UTC]", "time of the measurement (UTC)"),
    Column("lat", "float64", "latitude, WGS 84, degrees"),
    Column("lon", "float64", "longitude, WGS 84, degrees"),
    Column("x_m", "float64", "east in a map's frame, m (simulated campaigns; instead of lat/lon)"),
    Column("y_m", "float64", "north in a map's frame, m (simulated campaigns; instead of lat/lon)"),
    Column("alt_m", "float64", "altitude above ground, m", required=True),
    Column("rsrp_dbm", "float64", "reference signal received power of the serving cell, dBm"),
    Column("rsrq_db", "float64", "reference signal received quality of the serving cell, dB"),
    Column("sinr_db", "float64", "signal to interference and noise ratio (RS SINR/SNR), dB"),
    Column("rssi_dbm", "float64", "received signal strength indicator, dBm"),
    Column("pci", "Int64", "physical cell identity of the serving cell"),
    Column("cell_id", "Int64", "cell identity of the serving cell (ECI/NCI)"),
    Column("ground", "bool", "logged on the ground (take-off, landing, battery swap): left out of learning"),
)


def pandas():
    """The pandas module, or `MissingExtraError` naming the ``learn`` extra."""
    return learn_extra("pandas")


def learn_extra(module: str):
    """The module `module` of the ``learn`` extra (``"pyarrow.parquet"``), or `MissingExtraError` naming the extra."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:  # pragma: no cover - the test extra has it
        raise MissingExtraError(
            f"measurements need {module.split('.')[0]}; install the learn extra: pip install 'skyroute[learn]'."
        ) from None


@dataclass(frozen=True, eq=False)
class Measurements:
    """A tidy table of link-quality samples, with where it came from and what was left out.

    Attributes
    ----------
    table : pandas.DataFrame
        One row per sample, columns from `COLUMNS` (those a source lacks are absent).
    neighbours : pandas.DataFrame or None
        Neighbour-cell measurements as a long table: ``row`` (the index of the
        sample in `table`), ``pci``, ``rsrp_dbm``, ``rsrq_db``.
    sources : tuple of str
        The files read.
    dropped : dict
        Rows left out, by reason (``"without a position"``: 1203, ...).
        A reason starting with "neighbour" counts entries of `neighbours` instead.
    frame : Any
        The map frame of ``x_m``/``y_m`` (a :class:`skyroute.geo.GeoFrame`) or None; for
        positions in latitude and longitude, the frame `xy_m` projects to: when none is
        given, the local frame anchored at the rows' centroid (rounded to 1e-6 degrees).
    notes : tuple of str
        What reading found and did besides dropping rows (a swap of latitude and
        longitude undone, a file of no known format left out), one sentence each.
    """

    table: pd.DataFrame
    neighbours: pd.DataFrame | None = None
    sources: tuple[str, ...] = ()
    dropped: dict[str, int] = field(default_factory=dict)
    frame: Any = None
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        known = {c.name for c in COLUMNS}
        unknown = [c for c in self.table.columns if c not in known]
        if unknown:
            raise InvalidInputError(f"unknown measurement column(s) {', '.join(map(str, unknown))}.")
        if "alt_m" not in self.table.columns:
            raise InvalidInputError("measurements need an altitude (alt_m) for every row.")
        has_geo = {"lat", "lon"} <= set(self.table.columns)
        has_xy = {"x_m", "y_m"} <= set(self.table.columns)
        if not (has_geo or has_xy):
            raise InvalidInputError("measurements need a position: lat and lon, or x_m and y_m.")
        if self.frame is None and has_geo and not has_xy:
            lat = self.table["lat"].to_numpy(dtype=float, na_value=np.nan)
            lon = self.table["lon"].to_numpy(dtype=float, na_value=np.nan)
            ok = np.isfinite(lat) & np.isfinite(lon)
            if ok.any():
                from ..geo import GeoFrame

                # Frozen: the frame is set once, here, from the rows it was made with.
                centroid = round(float(lat[ok].mean()), 6), round(float(lon[ok].mean()), 6)
                object.__setattr__(self, "frame", GeoFrame.at(*centroid))

    def __len__(self) -> int:
        return len(self.table)

    def __repr__(self) -> str:
        metrics = [c for c in ("rsrp_dbm", "rsrq_db", "sinr_db", "rssi_dbm") if c in self.table.columns]
        alts = np.unique(np.round(self.table["alt_m"].to_numpy(dtype=float)))
        shown = ", ".join(f"{a:g}" for a in alts[:6]) + (", ..." if len(alts) > 6 else "")
        return f"Measurements({len(self)} rows, {', '.join(metrics) or 'no metrics'}, altitudes [{shown}] m)"

    def flying(self) -> Measurements:
        """The rows logged in flight (``ground`` False or absent): the ones a map is learned from."""
        if "ground" not in self.table.columns:
            return self
        keep = ~self.table["ground"].to_numpy(dtype=bool)
        return self.subset(keep)

    def subset(self, rows) -> Measurements:
        """The measurements of `rows` (a boolean mask or indices), neighbours kept for those rows."""
        pd = pandas()
        index = np.arange(len(self))[rows]
        table = self.table.iloc[index].reset_index(drop=True)
        neighbours = None
        if self.neighbours is not None:
            renumber = pd.Series(np.arange(len(index)), index=index)
            kept = self.neighbours[self.neighbours["row"].isin(index)].copy()
            kept["row"] = renumber.loc[kept["row"].to_numpy()].to_numpy()
            neighbours = kept.reset_index(drop=True)
        return replace(self, table=table, neighbours=neighbours, dropped=dict(self.dropped))

    def values(self, quantity: str) -> np.ndarray:
        """The column `quantity` as float64 (NaN where missing)."""
        if quantity not in self.table.columns:
            raise InvalidInputError(f"these measurements have no {quantity} column.")
        return self.table[quantity].to_numpy(dtype=float, na_value=np.nan)

    @property
    def ground_count(self) -> int:
        """How many rows were logged on the ground (marked, left out of `flying`)."""
        if "ground" not in self.table.columns:
            return 0
        return int(self.table["ground"].to_numpy(dtype=bool).sum())

    def summary(self) -> str:
        """One sentence: the rows dropped by reason, those kept, those on the ground, and the notes.

        Examples
        --------
        >>> import pandas as pd
        >>> m = Measurements(pd.DataFrame({"x_m": [0.0], "y_m": [0.0], "alt_m": [60.0], "sinr_db": [3.0]}),
        ...                  dropped={"without a position": 1203, "with RSRP out of range": 14})
        >>> m.summary()
        '1,203 rows without a position, 14 rows with RSRP out of range; 1 row kept.'
        """
        text = dropped_text(self.dropped)
        kept = f"{plural(len(self), 'row')} kept"
        ground = self.ground_count
        if ground:
            kept += f" ({plural(ground, 'row')} of them on the ground, left out of learning)"
        notes = "".join(f"; {n}" for n in self.notes)
        return f"{text + '; ' if text else ''}{kept}{notes}."

    def xy_m(self, frame: GeoFrame | None = None) -> tuple[np.ndarray, np.ndarray]:
        """East and north of every row, m: ``x_m``/``y_m`` as they are, or ``lat``/``lon`` projected.

        Parameters
        ----------
        frame : GeoFrame, optional
            The map frame to project to; by default `frame` (for latitude and longitude,
            the local frame at the rows' centroid that reading chose). Rows in a map frame
            are converted to another only through latitude and longitude (pyproj).

        Examples
        --------
        >>> import pandas as pd
        >>> m = Measurements(pd.DataFrame({"lat": [48.0, 48.001], "lon": [11.0, 11.0], "alt_m": [60.0, 60.0]}))
        >>> m.frame.anchor
        (48.0005, 11.0)
        >>> x, y = m.xy_m()
        >>> round(float(y[1] - y[0]), 1)
        111.2
        """
        columns = set(self.table.columns)
        if {"x_m", "y_m"} <= columns:
            x, y = self.values("x_m"), self.values("y_m")
            if frame is None or frame == self.frame:
                return x, y
            if self.frame is None:
                raise InvalidInputError(
                    "these measurements are in a map frame with no place on the Earth: they cannot be put in another."
                )
            lat, lon = self.frame.to_latlon(x, y)
            return frame.from_latlon(lat, lon)
        target = frame if frame is not None else self.frame
        if target is None:
            raise InvalidInputError("these measurements have no position to project (lat and lon are empty).")
        return target.from_latlon(self.values("lat"), self.values("lon"))


def dropped_text(dropped: dict[str, int]) -> str:
    """The counts of `dropped` as words: ``1,203 rows without a position, 14 rows with RSRP out of range``.

    >>> dropped_text({"neighbour measurements without a PCI": 2, "with an unreadable time": 1})
    '2 neighbour measurements without a PCI, 1 row with an unreadable time'
    """
    parts = []
    for reason, n in dropped.items():
        if reason.startswith("neighbour measurement"):
            rest = reason.removeprefix("neighbour measurements").removeprefix("neighbour measurement")
            parts.append(f"{plural(n, 'neighbour measurement')}{rest}")
        else:
            parts.append(f"{plural(n, 'row')} {reason}")
    return ", ".join(parts)


# The readers and writer import the table above: they come last.
from ._clean import RANGES, Range  # noqa: E402
from ._read import FORMAT_NAMES, FORMATS, Format, formats_help, read, write  # noqa: E402
