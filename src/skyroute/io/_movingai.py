"""MovingAI grid benchmark files (Sturtevant, IEEE TCIAIG 4(2), 2012).

A ``.map`` has four header lines (``type octile``, ``height H``, ``width W``,
``map``) and then H rows of W characters, the first row at the top. A
``.scen`` lists problems with x the column and y the row counted from the top.
Both are converted to skyroute's frame: cell ``(i, j) = (x, H - 1 - y)``.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .._memory import check_allocation
from ..errors import InvalidMapError

# Terrain letters of the benchmark: '.' and 'G' are passable ground, 'S'
# (swamp) is passable too; '@', 'O' (out of bounds), 'T' (trees) and 'W'
# (water, not passable from ground) are blocked for an octile agent.
_PASSABLE = frozenset(".GS")
_BLOCKED = frozenset("@OTW")


class MovingAIProblem(NamedTuple):
    """One benchmark problem, in the map's ``(i, j)`` frame."""

    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float


def _header_int(line: str, key: str, path: Path) -> int:
    parts = line.split()
    if len(parts) != 2 or parts[0] != key or not parts[1].isdigit():
        raise InvalidMapError(f"{path}: expected a header line '{key} N', found {line!r}.")
    return int(parts[1])


def read_movingai_map(path: str | os.PathLike) -> np.ndarray:
    """Read a MovingAI ``.map`` file as a blocked mask.

    Parameters
    ----------
    path : str or path-like
        The ``.map`` file.

    Returns
    -------
    blocked : ndarray of bool, shape (W, H)
        ``blocked[i, j]`` is True where the terrain is impassable; ``i`` is the
        column and ``j`` counts rows from the bottom.
    """
    path = Path(path)
    with open(path, encoding="ascii", errors="replace") as f:
        lines = f.read().splitlines()
    if len(lines) < 4 or not lines[0].startswith("type"):
        raise InvalidMapError(f"{path}: not a MovingAI map (no 'type' header line).")
    height = _header_int(lines[1], "height", path)
    width = _header_int(lines[2], "width", path)
    if lines[3].strip() != "map":
        raise InvalidMapError(f"{path}: expected the line 'map' after the header.")
    check_allocation((width, height), 1.0, f"{path}: a map")
    rows = lines[4 : 4 + height]
    if len(rows) != height:
        raise InvalidMapError(f"{path}: the header says {height} rows, the file has {len(rows)}.")
    blocked = np.empty((width, height), dtype=bool)
    for y, row in enumerate(rows):
        if len(row) != width:
            raise InvalidMapError(f"{path}: row {y} has {len(row)} characters, the header says {width}.")
        unknown = set(row) - _PASSABLE - _BLOCKED
        if unknown:
            raise InvalidMapError(f"{path}: row {y} has unknown terrain {sorted(unknown)!r}.")
        chars = np.frombuffer(row.encode("ascii"), dtype=np.uint8)
        free = (chars == ord(".")) | (chars == ord("G")) | (chars == ord("S"))
        blocked[:, height - 1 - y] = ~free
    return blocked


def read_movingai_scen(path: str | os.PathLike) -> list[MovingAIProblem]:
    """Read a MovingAI ``.scen`` file.

    Parameters
    ----------
    path : str or path-like
        The scenario file (``version 1``, nine tab-separated fields a line).

    Returns
    -------
    problems : list of MovingAIProblem
        ``(start, goal, optimal_length)`` with start and goal as ``(i, j)``
        cells of the map frame. A length of 0 with ``start != goal`` marks an
        unreachable goal.
    """
    path = Path(path)
    with open(path, encoding="ascii", errors="replace") as f:
        lines = f.read().splitlines()
    if not lines or not lines[0].lower().startswith("version"):
        raise InvalidMapError(f"{path}: not a MovingAI scenario (no 'version' line).")
    problems: list[MovingAIProblem] = []
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        fields = line.split("\t")
        if len(fields) == 1 and problems:
            break  # some published files end with free text (a citation) after the problems
        if len(fields) != 9:
            raise InvalidMapError(f"{path}:{n}: expected 9 tab-separated fields, found {len(fields)}.")
        try:
            height = int(fields[3])
            sx, sy, gx, gy = (int(v) for v in fields[4:8])
            length = float(fields[8])
        except ValueError:
            raise InvalidMapError(f"{path}:{n}: a field is not a number.") from None
        problems.append(MovingAIProblem((sx, height - 1 - sy), (gx, height - 1 - gy), length))
    return problems
