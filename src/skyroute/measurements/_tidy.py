"""skyroute's own measurement files: the tidy table as CSV or Parquet, read and written.

A file holds the columns of `COLUMNS` that its rows have, by name, and the
neighbour measurements as numbered blocks beside them: ``neighbour_pci_1``,
``neighbour_rsrp_dbm_1``, ``neighbour_rsrq_db_1``, ``neighbour_pci_2``, ...
(as many as the row with the most neighbours needs; empty where a row has
fewer). CSV times are ISO 8601 in UTC (``2024-05-14T10:03:21.25Z``).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np

from .._atomic import atomic_path
from ..errors import InvalidInputError
from . import COLUMNS, Measurements, learn_extra, pandas
from ._clean import Piece, count
from ._values import flags, floats, integers, parsing, read_text_table, times

__all__ = [
    "NEIGHBOUR_FIELDS",
    "is_tidy",
    "iso_times",
    "neighbour_table",
    "read_csv",
    "read_parquet",
    "write_csv",
    "write_parquet",
]

#: The fields of a neighbour block, each a column ``neighbour_FIELD_K`` (K from 1).
NEIGHBOUR_FIELDS = ("pci", "rsrp_dbm", "rsrq_db")
_NEIGHBOUR = re.compile(r"^neighbour_(" + "|".join(NEIGHBOUR_FIELDS) + r")_([1-9]\d{0,3})$")
_DTYPES = {c.name: c.dtype for c in COLUMNS}


def is_tidy(columns: list[str], *, position: bool = True) -> bool:
    """Whether `columns` are a tidy file's: each one of `COLUMNS` or a neighbour block's, with a position."""
    names = set(columns)
    if len(names) != len(columns) or not all(c in _DTYPES or _NEIGHBOUR.match(c) for c in columns):
        return False
    return not position or {"lat", "lon"} <= names or {"x_m", "y_m"} <= names


def neighbour_table(rows: np.ndarray, blocks: list[tuple[np.ndarray, ...]], dropped: dict[str, int]):
    """The long neighbour table of numbered blocks, each ``(pci, has_pci, rsrp_dbm, rsrq_db)`` over `rows`.

    A block entry with a power or quality but no PCI cannot be told apart from another cell's:
    counted as "neighbour measurements without a PCI" and left out; an entry with neither is no entry.
    """
    pd = pandas()
    parts = []
    for pci, has_pci, rsrp, rsrq in blocks:
        measured = np.isfinite(rsrp) | np.isfinite(rsrq)
        count(dropped, "neighbour measurements without a PCI", int((measured & ~has_pci).sum()))
        take = measured & has_pci
        parts.append((rows[take], pci[take], rsrp[take], rsrq[take]))
    if not parts:
        return None
    row, pci, rsrp, rsrq = (np.concatenate(p) for p in zip(*parts, strict=True))
    order = np.argsort(row, kind="stable")
    return pd.DataFrame(
        {
            "row": row[order].astype(np.int64),
            "pci": pd.array(pci[order], dtype="Int64"),
            "rsrp_dbm": rsrp[order].astype(float),
            "rsrq_db": rsrq[order].astype(float),
        }
    )


def _blocks(columns: list[str]) -> list[int]:
    return sorted({int(m.group(2)) for c in columns if (m := _NEIGHBOUR.match(c))})


def tidy_piece(path: Path, cells: dict, what: str, *, position: bool = True) -> Piece:
    """A piece from a tidy file's columns, given as text cells (CSV) or values (Parquet)."""
    pd = pandas()
    columns = list(cells)
    if not is_tidy(columns, position=position):
        unknown = [c for c in columns if c not in _DTYPES and not _NEIGHBOUR.match(c)]
        raise InvalidInputError(
            f"{path}: not {what}: "
            + (f"unknown column(s) {', '.join(map(repr, unknown[:5]))}" if unknown else "no position columns")
            + " (see docs/measurements.md for the columns)."
        )
    n = len(next(iter(cells.values()))) if cells else 0
    dropped: dict[str, int] = {}
    bad_rows = np.zeros(n, dtype=bool)
    data: dict[str, Any] = {}
    for name in (c for c in _DTYPES if c in cells):
        values, bad = _convert(cells[name], _DTYPES[name])
        count(dropped, f"with an unreadable {name}", int((bad & ~bad_rows).sum()))
        bad_rows |= bad
        data[name] = values
    table = pd.DataFrame(data)
    table["_row"] = np.arange(n, dtype=np.int64)
    blocks = []
    for k in _blocks(columns):
        pci, has_pci, bad = _integers(cells.get(f"neighbour_pci_{k}"), n)
        rsrp, bad_p = _floats(cells.get(f"neighbour_rsrp_dbm_{k}"), n)
        rsrq, bad_q = _floats(cells.get(f"neighbour_rsrq_db_{k}"), n)
        bad = bad | bad_p | bad_q
        count(dropped, "with an unreadable neighbour measurement", int((bad & ~bad_rows).sum()))
        bad_rows |= bad
        blocks.append((pci, has_pci, rsrp, rsrq))
    keep = ~bad_rows
    neighbours = neighbour_table(np.flatnonzero(keep), [tuple(b[keep] for b in block) for block in blocks], dropped)
    return Piece(str(path), table[keep].reset_index(drop=True), neighbours, dropped)


def _floats(cells, n: int) -> tuple[np.ndarray, np.ndarray]:
    if cells is None:
        return np.full(n, np.nan), np.zeros(n, dtype=bool)
    if _is_text(cells):
        return floats(cells)
    return np.asarray(pandas().Series(cells).astype("float64"), dtype=float), np.zeros(n, dtype=bool)


def _integers(cells, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if cells is None:
        return np.zeros(n, dtype=np.int64), np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    if _is_text(cells):
        return integers(cells)
    values = pandas().Series(cells).astype("Float64")
    return integers(np.where(values.isna(), "", values.astype(str)))


def _is_text(cells) -> bool:
    return isinstance(cells, np.ndarray) and cells.dtype == object


def _convert(cells, dtype: str):
    """Values of one column of `COLUMNS` from text cells or typed values, and the unreadable cells."""
    pd = pandas()
    if not _is_text(cells):
        series = pd.Series(cells)
        if dtype.startswith("datetime"):
            if not isinstance(series.dtype, pd.DatetimeTZDtype) and not pd.api.types.is_datetime64_dtype(series):
                raise ValueError(f"a time column of type {series.dtype}")
            values = pd.to_datetime(series, utc=True).astype("datetime64[ns, UTC]")
            return values, np.zeros(len(series), dtype=bool)
        if dtype == "bool":
            return series.fillna(False).astype(bool).to_numpy(), np.zeros(len(series), dtype=bool)
        cells = np.where(series.isna(), "", series.astype(str)).astype(object)
    if dtype.startswith("datetime"):
        return times(cells)
    if dtype == "bool":
        return flags(cells)
    if dtype == "Int64":
        values, present, bad = integers(cells)
        array = pd.array(values, dtype="Int64")
        array[~present] = pd.NA
        return array, bad
    return floats(cells)


def read_csv(path: Path, options) -> Piece:
    """A tidy CSV (its columns in docs/measurements.md)."""
    frame = read_text_table(path, "skyroute measurements CSV")
    return tidy_piece(path, {c: frame[c].to_numpy(dtype=object) for c in frame.columns}, "a skyroute measurements CSV")


def read_parquet(path: Path, options) -> Piece:
    """A tidy Parquet file (the same columns as the CSV, typed)."""
    pq = learn_extra("pyarrow.parquet")
    with parsing(path, "Parquet file"):
        frame = pq.read_table(path).to_pandas()
        cells = {str(c): frame[c].to_numpy() for c in frame.columns}
        if any(v.dtype == object for v in cells.values()):
            cells = {c: frame[c] for c in frame.columns}
        return tidy_piece(path, cells, "a skyroute measurements Parquet file")


def wide(meas: Measurements):
    """The table with its neighbours as numbered blocks, as a tidy file holds it."""
    pd = pandas()
    table = meas.table[[c.name for c in COLUMNS if c.name in meas.table.columns]].copy()
    nb = meas.neighbours
    if nb is not None and len(nb):
        numbered = nb.assign(k=nb.groupby("row").cumcount().to_numpy() + 1)
        blocks = {}
        for k in range(1, int(numbered["k"].max()) + 1):
            block = numbered[numbered["k"] == k].set_index("row")
            for name in NEIGHBOUR_FIELDS:
                blocks[f"neighbour_{name}_{k}"] = block[name].reindex(range(len(table))).reset_index(drop=True)
        table = pd.concat([table.reset_index(drop=True), pd.DataFrame(blocks)], axis=1)
    return table


def iso_times(times) -> np.ndarray:
    """UTC times as ISO 8601 text (``2024-05-14T10:03:21.25Z``, as precise as they are; empty for none)."""
    stamps = times.astype("datetime64[ns, UTC]").dt.tz_localize(None).to_numpy()
    text = np.char.add(np.datetime_as_string(stamps, unit="auto").astype(str), "Z")
    return np.where(times.isna().to_numpy(), "", text)


def write_csv(meas: Measurements, target: Path) -> None:
    """Write `meas` as skyroute's tidy CSV, whole or not at all."""
    table = wide(meas)
    if "time" in table.columns:
        table["time"] = iso_times(table["time"])
    with atomic_path(target) as tmp:
        table.to_csv(tmp, index=False, lineterminator="\n")


def write_parquet(meas: Measurements, target: Path) -> None:
    """Write `meas` as skyroute's tidy Parquet, whole or not at all."""
    learn_extra("pyarrow")
    table = wide(meas)
    with atomic_path(target) as tmp:
        table.to_parquet(tmp, index=False, engine="pyarrow")
