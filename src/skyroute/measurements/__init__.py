"""Measurements of link quality (drive-test and flight logs) as one tidy table: `Measurements`.

The columns, with their units, are declared once in `COLUMNS`; every reader
fills them and every learner reads them. Positions come as ``lat``/``lon``
(WGS 84, degrees) for real logs, or as ``x_m``/``y_m`` in a map's frame for a
simulated campaign; ``alt_m`` is above ground. Needs the ``learn`` extra
(pandas).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InvalidInputError, MissingExtraError

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["COLUMNS", "Column", "Measurements", "pandas"]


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
    try:
        import pandas as pd
    except ImportError:  # pragma: no cover - the test extra has it
        raise MissingExtraError(
            "reading measurements needs pandas; install the learn extra: pip install 'skyroute[learn]'."
        ) from None
    return pd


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
    frame : Any
        The map frame of ``x_m``/``y_m`` (a :class:`skyroute.geo.GeoFrame`) or None.
    """

    table: pd.DataFrame
    neighbours: pd.DataFrame | None = None
    sources: tuple[str, ...] = ()
    dropped: dict[str, int] = field(default_factory=dict)
    frame: Any = None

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
        return Measurements(table, neighbours, self.sources, dict(self.dropped), self.frame)

    def values(self, quantity: str) -> np.ndarray:
        """The column `quantity` as float64 (NaN where missing)."""
        if quantity not in self.table.columns:
            raise InvalidInputError(f"these measurements have no {quantity} column.")
        return self.table[quantity].to_numpy(dtype=float, na_value=np.nan)
