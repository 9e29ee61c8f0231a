"""CSV quality maps, as exported by radio planning tools.

Two layouts are read:

- a plain matrix of SINR values in dB, written as an image: the first row is
  the northern edge, the first column the western edge;
- rows ``x_m,y_m,sinr_db`` (a header line naming them first) of cell centres
  on a regular square grid, in any order.
"""

from __future__ import annotations

import csv
import os
from pathlib import Path

import numpy as np

from .._atomic import atomic_path
from .._memory import check_allocation
from ..config import GRID_REGULARITY_RTOL
from ..errors import InvalidMapError, shown

_POINT_COLUMNS = ("x_m", "y_m", "sinr_db")


def _rows(path: Path) -> list[list[str]]:
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = [r for r in csv.reader(f) if r and any(c.strip() for c in r)]
    except UnicodeDecodeError:
        raise InvalidMapError(f"{path}: not a text CSV file.") from None
    if not rows:
        raise InvalidMapError(f"{path}: the CSV file is empty.")
    return rows


def _floats(rows: list[list[str]], path: Path, first_line: int) -> np.ndarray:
    width = len(rows[0])
    for n, row in enumerate(rows):
        if len(row) != width:
            raise InvalidMapError(
                f"{path}: the CSV is ragged: line {first_line + n} has {len(row)} "
                f"values, line {first_line} has {width}."
            )
    try:
        return np.array(rows, dtype=np.float64)
    except ValueError:
        for n, row in enumerate(rows):
            for c, value in enumerate(row):
                try:
                    float(value)
                except ValueError:
                    raise InvalidMapError(
                        f"{path}: line {first_line + n}, column {c + 1} is not a number: {value!r}."
                    ) from None
        raise


def _grid_index(values: np.ndarray, axis: str, path: Path) -> tuple[np.ndarray, float, float]:
    """Integer positions of coordinates on a regular axis, its spacing and first centre."""
    if not np.isfinite(values).all():
        k = int(np.flatnonzero(~np.isfinite(values))[0])
        raise InvalidMapError(f"{path}: line {k + 2}: {axis} must be a finite number, got {values[k]:g}.")
    unique = np.unique(values)
    if unique.size < 2:
        raise InvalidMapError(f"{path}: {axis} takes a single value; the grid spacing is unknown.")
    spacing = float(np.min(np.diff(unique)))
    steps = (values - unique[0]) / spacing
    index = np.rint(steps)
    if np.max(np.abs(steps - index)) > GRID_REGULARITY_RTOL:
        raise InvalidMapError(f"{path}: the {axis} coordinates are not on a regular grid.")
    return index.astype(np.int64), spacing, float(unique[0])


def read_csv_grid(path: str | os.PathLike) -> tuple[np.ndarray, float | None, tuple[float, float] | None]:
    """Read a CSV SINR map.

    Parameters
    ----------
    path : str or path-like
        A plain matrix or an ``x_m,y_m,sinr_db`` point list (see the module
        docstring).

    Returns
    -------
    sinr_db : ndarray of float64, shape (N, M)
        In skyroute's ``array[i, j]`` frame.
    resolution_m : float or None
        The grid spacing in metres; None for a plain matrix, which carries none.
    origin_m : tuple of float or None
        The lower-left corner of the grid; None for a plain matrix.
    """
    path = Path(path)
    rows = _rows(path)
    header = [c.strip().lower() for c in rows[0]]
    if not any(ch.isalpha() for ch in "".join(header).replace("nan", "").replace("inf", "")):
        matrix = _floats(rows, path, 1)
        return np.ascontiguousarray(matrix[::-1, :].T), None, None
    if tuple(header) != _POINT_COLUMNS:
        raise InvalidMapError(
            f"{path}: a CSV with a header must have the columns x_m,y_m,sinr_db, found {shown(','.join(header))}."
        )
    if len(rows) < 2:
        raise InvalidMapError(f"{path}: the CSV has a header but no data rows.")
    data = _floats(rows[1:], path, 2)
    i, dx, x0 = _grid_index(data[:, 0], "x_m", path)
    j, dy, y0 = _grid_index(data[:, 1], "y_m", path)
    if abs(dx - dy) > GRID_REGULARITY_RTOL * max(dx, dy):
        raise InvalidMapError(f"{path}: cells must be square, found spacings {dx:g} m (x) and {dy:g} m (y).")
    shape = (int(i.max()) + 1, int(j.max()) + 1)
    check_allocation(shape, 9.0, f"{path}: the grid")
    sinr = np.full(shape, np.nan)
    count = np.zeros(shape, dtype=np.int32)
    np.add.at(count, (i, j), 1)
    if count.max() > 1:
        a, b = np.argwhere(count > 1)[0]
        raise InvalidMapError(f"{path}: the point x_m={x0 + a * dx:g}, y_m={y0 + b * dx:g} appears twice.")
    missing = int(np.count_nonzero(count == 0))
    if missing:
        raise InvalidMapError(f"{path}: {missing} points of the {shape[0]} x {shape[1]} grid are missing.")
    sinr[i, j] = data[:, 2]
    return sinr, dx, (x0 - dx / 2, y0 - dx / 2)


def write_csv_points(
    path: str | os.PathLike, sinr_db: np.ndarray, resolution_m: float, origin_m: tuple[float, float]
) -> None:
    """Write `sinr_db` (``array[i, j]``) as ``x_m,y_m,sinr_db`` rows of cell centres."""
    sinr_db = np.asarray(sinr_db, dtype=np.float64)
    n, m = sinr_db.shape
    x = origin_m[0] + (np.arange(n) + 0.5) * resolution_m
    y = origin_m[1] + (np.arange(m) + 0.5) * resolution_m
    xx, yy = np.meshgrid(x, y, indexing="ij")
    table = np.column_stack([xx.ravel(), yy.ravel(), sinr_db.ravel()])
    with atomic_path(path) as tmp:
        np.savetxt(tmp, table, delimiter=",", fmt="%.10g", header=",".join(_POINT_COLUMNS), comments="")
