"""The ``.npz`` of a radio map (``skyroute map --out FILE.npz``): its writer and its reader, side by side.

The file holds the SINR map in dB (``array[i, j]``), the serving cell and
RSRP of each cell, the cell-centre axes ``x_m`` and ``y_m``, the UE height
and the resolved scenario as JSON; a fading map adds ``outage_probability``
and its standard error ``outage_se``.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._atomic import atomic_path
from ..errors import InvalidMapError

#: The arrays that make an ``.npz`` a radio map.
RADIO_NPZ_KEYS = frozenset({"sinr_db", "x_m", "y_m"})


@dataclass(frozen=True)
class RadioArrays:
    """What a radio map's ``.npz`` holds, in plain arrays, for the planner's map."""

    sinr_db: np.ndarray
    resolution_m: float
    origin_m: tuple[float, float]
    scenario: dict  # the resolved scenario ({} when the file has none)
    height_m: float | None
    serving_cell: np.ndarray | None


def write_radio_npz(path: str | os.PathLike, arrays: dict[str, Any], scenario: dict) -> None:
    """Write a radio map's arrays and its resolved `scenario` (as JSON) atomically."""
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        np.savez_compressed(f, **arrays, scenario=np.array(json.dumps(scenario)))


def is_radio_npz(keys) -> bool:
    """True when the ``.npz`` members `keys` are a radio map's."""
    return set(keys) >= RADIO_NPZ_KEYS


def read_radio_npz(path, data) -> RadioArrays:
    """The arrays of the open radio map `data` (a :class:`skyroute._damage.NpzArrays` of `path`)."""
    keys = set(data.files)
    x, y = np.asarray(data["x_m"], float), np.asarray(data["y_m"], float)
    if x.size < 2 or y.size < 2:
        raise InvalidMapError(f"{path}: a radio map needs at least 2 x 2 cells.")
    res = float(x[1] - x[0])
    scenario = json.loads(str(data["scenario"])) if "scenario" in keys else {}
    return RadioArrays(
        sinr_db=data["sinr_db"],
        resolution_m=res,
        origin_m=(float(x[0]) - res / 2, float(y[0]) - res / 2),
        scenario=scenario,
        height_m=float(data["height_m"]) if "height_m" in keys else None,
        serving_cell=data["serving_cell"] if "serving_cell" in keys else None,
    )
