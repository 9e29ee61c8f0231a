"""The quality map: a grid of cells, each served or in outage.

The grid and its coordinates are those of ``docs/planning.md``: stored as
``array[i, j]`` with ``i`` along x (east) and ``j`` along y (north), the origin
at the lower-left corner, square cells of side `resolution_m`. A cell is in
outage when its SINR is below the threshold (``sinr_db < threshold_db``).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._atomic import atomic_path
from ._damage import DAMAGED, open_npy, open_npz
from .errors import InvalidInputError, InvalidMapError, shown
from .geo import GeoFrame
from .grid import cell_cost_per_m
from .obstacles import Obstacles, with_obstacles

__all__ = ["DEFAULT_THRESHOLD_DB", "MAP_FORMATS", "MapFormat", "QualityMap", "load_grid", "save_grid"]

#: The paper's SINR threshold (section 5): -3 dB.
DEFAULT_THRESHOLD_DB = -3.0

_FORMAT = "skyroute-quality-map-1"
GEOTIFF_SUFFIXES = (".tif", ".tiff")
#: What becomes of a GeoTIFF's no-data cells.
NODATA_POLICIES = ("outage", "error")


def _check_resolution(resolution_m: float) -> float:
    try:
        res = float(resolution_m)
    except (TypeError, ValueError):
        raise InvalidMapError(f"resolution_m must be a number, got {shown(resolution_m)}.") from None
    if not math.isfinite(res) or res <= 0:
        raise InvalidMapError(f"resolution_m must be a positive number of metres, got {shown(resolution_m)}.")
    return res


def _check_origin(origin_m) -> tuple[float, float]:
    try:
        x0, y0 = (float(v) for v in origin_m)
    except (TypeError, ValueError):
        raise InvalidMapError(f"origin_m must be a pair (x, y) in metres, got {shown(origin_m)}.") from None
    if not (math.isfinite(x0) and math.isfinite(y0)):
        raise InvalidMapError(f"origin_m must be finite, got {shown(origin_m)}.")
    return x0, y0


def _check_grid(array: np.ndarray, what: str) -> None:
    if array.ndim != 2:
        raise InvalidMapError(f"{what} must be a 2-D grid, got an array of shape {array.shape}.")
    if array.shape[0] == 0 or array.shape[1] == 0:
        raise InvalidMapError(f"{what} is empty (shape {array.shape}).")


@dataclass(frozen=True, eq=False)
class QualityMap:
    """An N x M grid of served and outage cells.

    Build one with :meth:`from_sinr`, :meth:`from_outage` or :meth:`load`
    rather than directly.

    Attributes
    ----------
    outage : ndarray of bool, shape (N, M)
        True where the cell is in outage.
    resolution_m : float
        Side of a cell, metres.
    origin_m : tuple of float
        ``(x, y)`` of the grid's lower-left corner, metres.
    sinr_db : ndarray of float64 or None
        The SINR of each cell in dB, where the map came from one.
    threshold_db : float or None
        The threshold that made `outage` from `sinr_db`.
    frame : GeoFrame or None
        Where the metric frame lies on the Earth, if known (:mod:`skyroute.geo`).
    outage_probability : ndarray of float or None
        Each cell's probability of outage under shadow fading,
        ``Phi((threshold - SINR) / sigma)`` (:meth:`from_sinr` with `sigma_db`).
    cost_per_m : ndarray of float or None
        A cost per metre flown of each cell, >= 1, that replaces the outage
        model (:meth:`from_cost`).
    serving_cell : ndarray of int or None
        Each cell's serving cell, where the map came from a radio map; plans
        on it count their handovers.
    mean, std : ndarray of float or None
        A learned map's mean and standard deviation of its quantity in each
        cell (:meth:`from_probability`; :func:`skyroute.learn.learn`).
    obstacles : Obstacles or None
        The cells no flight may enter and what blocks them
        (:meth:`with_blocked`; :mod:`skyroute.obstacles`); `blocked` is their mask.

    Examples
    --------
    >>> import numpy as np
    >>> qm = QualityMap.from_sinr(np.array([[0.0, -5.0], [2.0, -3.0]]), resolution_m=10.0)
    >>> qm.outage
    array([[False,  True],
           [False, False]])
    >>> qm.center_of(1, 0)
    (15.0, 5.0)
    """

    outage: np.ndarray
    resolution_m: float = 10.0
    origin_m: tuple[float, float] = (0.0, 0.0)
    sinr_db: np.ndarray | None = None
    threshold_db: float | None = None
    metadata: dict = field(default_factory=dict)
    frame: GeoFrame | None = None
    outage_probability: np.ndarray | None = None
    cost_per_m: np.ndarray | None = None
    serving_cell: np.ndarray | None = None
    mean: np.ndarray | None = None
    std: np.ndarray | None = None
    obstacles: Obstacles | None = None

    def with_serving_cells(self, serving_cell) -> QualityMap:
        """The same map with each cell's serving cell (integers of the map's shape)."""
        s = np.asarray(serving_cell)
        if s.shape != self.shape or not np.issubdtype(s.dtype, np.integer):
            raise InvalidMapError(f"the serving cells must be integers of the map's shape {self.shape}.")
        return dataclasses.replace(self, serving_cell=s.astype(np.int32))

    # -- construction -----------------------------------------------------
    @classmethod
    def from_sinr(
        cls,
        sinr_db,
        resolution_m: float = 10.0,
        threshold_db: float = DEFAULT_THRESHOLD_DB,
        origin_m=(0.0, 0.0),
        metadata: dict | None = None,
        frame: GeoFrame | None = None,
        unknown=None,
        sigma_db: float | None = None,
        blocked=None,
    ) -> QualityMap:
        """Threshold a SINR map in dB: a cell is in outage when ``sinr_db < threshold_db``.

        `unknown` (a boolean mask, optional) marks cells with no SINR (a
        raster's no-data): they are outage, and NaN in `sinr_db`.
        `sigma_db` (shadow fading's standard deviation, dB) keeps each cell's
        outage probability ``Phi((threshold - SINR) / sigma)``, which the
        planner then charges (``docs/planning.md``); 0 is the binary map.
        `blocked` (optional) marks cells no flight may enter, as
        :meth:`with_blocked` takes them.

        Raises
        ------
        InvalidMapError
            If the array is not a non-empty 2-D grid of finite numbers (outside `unknown`).
        """
        try:
            sinr = np.array(sinr_db, dtype=np.float64)
        except (TypeError, ValueError):
            raise InvalidMapError("the SINR map must be a numeric 2-D array.") from None
        _check_grid(sinr, "the SINR map")
        missing = np.zeros(sinr.shape, dtype=bool) if unknown is None else np.asarray(unknown, dtype=bool)
        if missing.shape != sinr.shape:
            raise InvalidMapError(f"the no-data mask has shape {missing.shape}, the SINR map {sinr.shape}.")
        if missing.all():
            raise InvalidMapError("the SINR map has no data at all (every cell is no-data).")
        sinr[missing] = np.nan
        bad = ~np.isfinite(sinr) & ~missing
        if bad.any():
            i, j = np.argwhere(bad)[0]
            raise InvalidMapError(
                f"the SINR map has {int(bad.sum())} NaN or infinite values; the first is at cell ({i}, {j})."
            )
        threshold = float(threshold_db)
        if not math.isfinite(threshold):
            raise InvalidMapError(f"threshold_db must be finite, got {shown(threshold_db)}.")
        probability = None
        meta = dict(metadata or {})
        if sigma_db is not None:
            probability = outage_probability(sinr, threshold, sigma_db)
            probability[missing] = 1.0
            meta["sigma_db"] = float(sigma_db)
        return cls(
            outage_probability=probability,
            outage=(sinr < threshold) | missing,
            resolution_m=_check_resolution(resolution_m),
            origin_m=_check_origin(origin_m),
            sinr_db=sinr,
            threshold_db=threshold,
            metadata=meta,
            frame=frame,
            obstacles=with_obstacles(None, sinr.shape, blocked),
        )

    @classmethod
    def from_outage(
        cls, mask, resolution_m: float = 10.0, origin_m=(0.0, 0.0), metadata=None, frame: GeoFrame | None = None
    ) -> QualityMap:
        """Wrap a ready binary map: True (or non-zero) marks an outage cell."""
        array = np.asarray(mask)
        if array.dtype != bool:
            if not np.issubdtype(array.dtype, np.number):
                raise InvalidMapError("the outage mask must be a boolean or numeric 2-D array.")
            array = array != 0
        _check_grid(array, "the outage mask")
        return cls(
            outage=np.array(array, dtype=bool),
            resolution_m=_check_resolution(resolution_m),
            origin_m=_check_origin(origin_m),
            metadata=dict(metadata or {}),
            frame=frame,
        )

    @classmethod
    def from_probability(
        cls, probability, resolution_m: float = 10.0, origin_m=(0.0, 0.0), metadata=None, frame: GeoFrame | None = None,
        *, mean=None, std=None, threshold_db: float | None = None,
    ) -> QualityMap:  # fmt: skip
        """A soft map of given outage probabilities in [0, 1] (a fading map, a measured one...).

        The planner charges ``c = 1 + (alpha - 1) p`` per metre; the binary
        outage mask (for the outage metrics and binary planners) is ``p > 0.5``.
        A learned map also keeps each cell's `mean` and `std` of its quantity
        and the `threshold_db` of `probability` (:meth:`at_risk` needs them).
        """
        try:
            p = np.array(probability, dtype=np.float64)
        except (TypeError, ValueError):
            raise InvalidMapError("the outage probabilities must be a numeric 2-D array.") from None
        _check_grid(p, "the outage probabilities")
        if not np.isfinite(p).all() or p.min() < 0.0 or p.max() > 1.0:
            raise InvalidMapError("outage probabilities must be finite numbers between 0 and 1.")
        meta = {**(metadata or {}), "probability": "given"}
        mean_, std_, threshold = check_learned(mean, std, threshold_db, p.shape)
        return cls(
            outage=p > 0.5,
            outage_probability=p,
            resolution_m=_check_resolution(resolution_m),
            origin_m=_check_origin(origin_m),
            metadata=meta,
            frame=frame,
            mean=mean_,
            std=std_,
            threshold_db=threshold,
        )

    def at_risk(self, q: float) -> QualityMap:
        """The binary map of the `q`-quantile: outage where ``mean + z_q std < threshold`` (``plan --risk q``).

        ``z_q`` is the standard normal quantile, so ``q = 0.1`` routes on the
        pessimistic value (exceeded with probability 0.9). Needs the mean
        and std layers of a learned map.

        Examples
        --------
        >>> import numpy as np
        >>> qm = QualityMap.from_probability(np.full((1, 2), 0.3), mean=np.array([[0.0, -1.0]]),
        ...                                  std=np.array([[2.0, 2.0]]), threshold_db=-3.0)
        >>> qm.at_risk(0.5).outage.tolist(), qm.at_risk(0.1).outage.tolist()
        ([[False, False]], [[False, True]])
        """
        quantile = risk_quantile(self, q)
        meta = {**self.metadata, "risk_q": float(q)}
        meta.pop("probability", None)
        assert self.threshold_db is not None
        return QualityMap.from_sinr(
            quantile, self.resolution_m, self.threshold_db, self.origin_m, meta, self.frame, blocked=self.obstacles
        )

    @classmethod
    def from_cost(
        cls, cost_per_m, resolution_m: float = 10.0, origin_m=(0.0, 0.0), metadata=None, frame: GeoFrame | None = None
    ) -> QualityMap:
        """A map of any cost per metre flown, >= 1 in every cell (a rate, a risk, noise...).

        The planner's step cost is then ``l (c(u) + c(v)) / 2``; the map has no
        outage cells, so the outage metrics are 0.

        Raises
        ------
        InvalidMapError
            If the array is not a 2-D grid of finite numbers >= 1.
        """
        try:
            cost = np.array(cost_per_m, dtype=np.float64)
        except (TypeError, ValueError):
            raise InvalidMapError("the cost map must be a numeric 2-D array.") from None
        _check_grid(cost, "the cost map")
        if not np.isfinite(cost).all():
            raise InvalidMapError(f"the cost map has {int((~np.isfinite(cost)).sum())} NaN or infinite values.")
        if cost.min() < 1.0:
            i, j = np.unravel_index(int(np.argmin(cost)), cost.shape)
            raise InvalidMapError(
                f"a cost map must be at least 1 per metre everywhere (the length itself); cell ({i}, {j}) has "
                f"{cost.min():g}."
            )
        return cls(
            outage=np.zeros(cost.shape, dtype=bool),
            resolution_m=_check_resolution(resolution_m),
            origin_m=_check_origin(origin_m),
            metadata=dict(metadata or {}),
            frame=frame,
            cost_per_m=cost,
        )

    @property
    def is_weighted(self) -> bool:
        """True when cells cost by a probability or a cost map, not by the binary outage."""
        return self.outage_probability is not None or self.cost_per_m is not None

    def cell_cost_per_m(self, alpha: float) -> np.ndarray | None:
        """Each cell's cost per metre, the cost map or ``1 + (alpha - 1) p``; None for the binary model."""
        return cell_cost_per_m(alpha, self.outage_probability, self.cost_per_m)

    @property
    def blocked(self) -> np.ndarray | None:
        """Cells no flight may enter (the `~skyroute.grid.Grid` slot); None: none."""
        return None if self.obstacles is None else self.obstacles.mask

    def with_blocked(self, blocked, name: str = "blocked cells", kind: str = "cells") -> QualityMap:
        """The same map with more cells no flight may enter.

        `blocked` is a boolean mask of the map's shape (its cells are called
        `name` in messages), an :class:`~skyroute.obstacles.Obstacle` or
        :class:`~skyroute.obstacles.Obstacles`; they add to those the map has.

        Examples
        --------
        >>> import numpy as np
        >>> qm = QualityMap.from_outage(np.zeros((3, 3), bool)).with_blocked(np.eye(3, dtype=bool), name="wall")
        >>> int(qm.blocked.sum()), qm.obstacles.names_at((1, 1))
        (3, ['wall'])
        """
        return dataclasses.replace(self, obstacles=with_obstacles(self.obstacles, self.shape, blocked, name, kind))

    def with_frame(self, frame: GeoFrame | None) -> QualityMap:
        """The same map in the geo frame `frame` (None: without one)."""
        return dataclasses.replace(self, frame=frame)

    def require_frame(self, why: str) -> GeoFrame:
        """The map's geo frame; raise, naming the options that add one, if it has none."""
        return require_frame(self.frame, why)

    def __repr__(self) -> str:
        """One line: shape, resolution, threshold, outage share and what else the map holds (not its arrays)."""
        n, m = self.shape
        threshold = "outage given" if self.threshold_db is None else f"threshold {self.threshold_db:g} dB"
        extras = [
            name
            for name, present in (
                ("outage probability", self.outage_probability is not None),
                ("serving cells", self.serving_cell is not None),
                ("geo frame", self.frame is not None),
            )
            if present
        ]
        if self.obstacles is not None:
            extras.append(f"{self.obstacles.n_blocked} cells blocked")
        return (
            f"QualityMap({n} x {m} cells of {self.resolution_m:g} m, {threshold}, "
            f"outage {100 * self.outage_share:.1f} %" + "".join(f", {e}" for e in extras) + ")"
        )

    # -- geometry ---------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        """``(N, M)``: cells along x and along y."""
        return self.outage.shape

    @property
    def extent_m(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` of the grid, metres."""
        x0, y0 = self.origin_m
        n, m = self.shape
        return x0, x0 + n * self.resolution_m, y0, y0 + m * self.resolution_m

    @property
    def outage_share(self) -> float:
        """Fraction of cells in outage, 0 to 1."""
        return float(self.outage.mean())

    def cell_of(self, x_m: float, y_m: float) -> tuple[int, int]:
        """The cell ``(i, j)`` that holds the point ``(x_m, y_m)``.

        Raises
        ------
        InvalidInputError
            If the point lies outside the map.
        """
        x_lo, x_hi, y_lo, y_hi = self.extent_m
        if not self._holds(x_m, y_m):
            raise InvalidInputError(
                f"the point ({x_m:g}, {y_m:g}) m lies outside the map, which spans "
                f"x {x_lo:g} to {x_hi:g} m and y {y_lo:g} to {y_hi:g} m."
            )
        i = min(int((x_m - x_lo) // self.resolution_m), self.shape[0] - 1)
        j = min(int((y_m - y_lo) // self.resolution_m), self.shape[1] - 1)
        return i, j

    def check_cell(self, cell, name: str = "cell") -> tuple[int, int]:
        """Return `cell` as a pair of ints, or raise if it is not inside the map."""
        try:
            i, j = cell
            if (isinstance(i, float) or isinstance(j, float)) and not (float(i).is_integer() and float(j).is_integer()):
                raise ValueError
            i, j = int(i), int(j)
        except (TypeError, ValueError):
            raise InvalidInputError(f"the {name} must be a cell (i, j) of two integers, got {cell!r}.") from None
        n, m = self.shape
        if not (0 <= i < n and 0 <= j < m):
            raise InvalidInputError(
                f"the {name} ({i}, {j}) is outside the map, whose cells are (0..{n - 1}, 0..{m - 1})."
            )
        return i, j

    def cell_of_latlon(self, lat: float, lon: float) -> tuple[int, int]:
        """The cell that holds the WGS84 point ``(lat, lon)``; the map needs a geo frame.

        Raises
        ------
        InvalidInputError
            If the point lies outside the map: the message gives the map's
            span in latitude and longitude, and asks whether the two were
            swapped when the swapped point lies inside.
        """
        frame = self.require_frame("a point in latitude and longitude")
        x, y = (float(v) for v in frame.from_latlon(lat, lon))
        if self._holds(x, y):
            return self.cell_of(x, y)
        x_lo, x_hi, y_lo, y_hi = self.extent_m
        lats, lons = frame.to_latlon([x_lo, x_hi, x_hi, x_lo], [y_lo, y_lo, y_hi, y_hi])
        swapped = ""
        if -90.0 <= lon <= 90.0:
            sx, sy = (float(v) for v in frame.from_latlon(lon, lat))
            if self._holds(sx, sy):
                swapped = f"; did you swap latitude and longitude? ({lon:g}, {lat:g}) lies inside"
        raise InvalidInputError(
            f"the point ({lat:g}, {lon:g}) (lat, lon), at ({x:.0f}, {y:.0f}) m of the map frame, lies outside the "
            f"map, which spans latitude {lats.min():.5f} to {lats.max():.5f} and longitude {lons.min():.5f} to "
            f"{lons.max():.5f}{swapped}."
        )

    def _holds(self, x_m: float, y_m: float) -> bool:
        x_lo, x_hi, y_lo, y_hi = self.extent_m
        return bool(x_lo <= x_m < x_hi and y_lo <= y_m < y_hi)

    def center_of(self, i: int, j: int) -> tuple[float, float]:
        """Centre ``(x, y)`` in metres of cell ``(i, j)``."""
        i, j = self.check_cell((i, j))
        x0, y0 = self.origin_m
        return x0 + (i + 0.5) * self.resolution_m, y0 + (j + 0.5) * self.resolution_m

    # -- files ------------------------------------------------------------
    @classmethod
    def load(
        cls,
        path: str | os.PathLike,
        threshold_db: float | None = None,
        resolution_m: float | None = None,
        *,
        band: int | None = None,
        nodata: str | None = None,
        frame: GeoFrame | None = None,
        sigma_db: float | None = None,
    ) -> QualityMap:
        """Read a 2-D map file; the format follows the suffix (:data:`MAP_FORMATS`).

        :func:`load_grid` with the same arguments, for a file that holds a
        map of one height; see there for the formats and the options.

        Raises
        ------
        InvalidMapError
            If the file is unreadable, of an unknown format, or a volume.
        """
        grid = load_grid(
            path, threshold_db=threshold_db, resolution_m=resolution_m, band=band, nodata=nodata, frame=frame,
            sigma_db=sigma_db,
        )  # fmt: skip
        if not isinstance(grid, QualityMap):
            raise InvalidMapError(f"{path}: a volume (a map of several heights), not a map of one height.")
        return grid

    def save(self, path: str | os.PathLike) -> None:
        """Write the map; the format follows the suffix (``.npz``, ``.npy``, ``.csv``, ``.tif``).

        ``.npz`` keeps everything (mask, SINR, threshold, resolution, origin,
        metadata). ``.npy`` keeps the SINR array if there is one, else the
        mask. ``.csv`` writes ``x_m,y_m,sinr_db`` rows and needs SINR values.
        ``.tif`` needs the map's geo frame. The file is written to a
        temporary name and renamed when complete.
        """
        save_grid(self, path)


# -- Map files: one registry of formats by suffix -----------------------------------------------------

#: The options of :func:`load_grid` that a format may take, with what they mean (for its refusals).
LOAD_OPTIONS = {
    "threshold_db": "a SINR threshold",
    "resolution_m": "a cell size",
    "band": "a raster band",
    "nodata": "a no-data policy",
}


@dataclass(frozen=True)
class MapFormat:
    """One map file format: its suffixes, its reader and writer, and the load options its reader takes.

    `read` is ``read(path, options) -> QualityMap | QualityVolume`` (`options`
    the given load options by name); `write` is ``write(grid, path)``, None
    for a format skyroute only reads. `why` says, in a refusal, why an
    option it does not take does not apply.
    """

    name: str
    suffixes: tuple[str, ...]
    read: Callable[[Path, dict], Any]
    write: Callable[[Any, Path], None] | None
    takes: tuple[str, ...]
    why: str


def _read_npz(path: Path, options: dict):
    from .volume import QualityVolume, is_volume_format

    threshold_db = options.get("threshold_db")
    with open_npz(path) as data:
        if is_volume_format(data):
            return QualityVolume._from_npz(data, threshold_db=threshold_db)
        qm = _npz_map(path, data, threshold_db)
        obstacles = Obstacles.from_npz(data, qm.shape)
        if obstacles is not None:
            qm = dataclasses.replace(qm, obstacles=obstacles)
        # A radio map's, or a quality map's kept from one.
        return qm.with_serving_cells(data["serving_cell"]) if "serving_cell" in data.files else qm


def _npz_map(path: Path, data, threshold_db: float | None) -> QualityMap:
    """A quality map, or a radio map written by ``skyroute map``, from the open `data`."""
    from .io import is_radio_npz, read_radio_npz

    keys = set(data.files)
    meta: dict = {"source": str(path)}
    if "outage" in keys:
        meta.update(json.loads(str(data["metadata"])) if "metadata" in keys else {})
        res = float(data["resolution_m"])
        origin = tuple(float(v) for v in data["origin_m"])
        frame = GeoFrame.from_dict(json.loads(str(data["frame"]))) if "frame" in keys else None
        if "cost_per_m" in keys:
            return QualityMap.from_cost(data["cost_per_m"], res, origin, meta, frame)
        if "outage_probability" in keys and meta.get("probability") == "given":
            return QualityMap.from_probability(
                data["outage_probability"], res, origin, meta, frame, **learned_npz(data)
            )
        if "outage_probability" in keys and "sinr_db" not in keys:
            raise InvalidMapError(f"{path}: an outage probability needs the SINR it came from.")
        if "sinr_db" in keys:
            stored = float(data["threshold_db"])
            # A soft map's probabilities are made again from its SINR and sigma.
            sigma = float(meta.get("sigma_db", math.nan)) if "outage_probability" in keys else None
            return QualityMap.from_sinr(
                data["sinr_db"], res, stored if threshold_db is None else threshold_db, origin, meta, frame,
                sigma_db=sigma,
            )  # fmt: skip
        return QualityMap.from_outage(data["outage"], res, origin, meta, frame)
    if is_radio_npz(keys):
        radio = read_radio_npz(path, data)
        stored = radio.scenario.get("quality", {}).get("threshold_db", DEFAULT_THRESHOLD_DB)
        if radio.scenario:
            meta["scenario"] = radio.scenario
        if radio.height_m is not None:
            meta["height_m"] = radio.height_m
        return QualityMap.from_sinr(
            radio.sinr_db,
            radio.resolution_m,
            stored if threshold_db is None else threshold_db,
            radio.origin_m,
            meta,
            _scenario_frame(radio.scenario.get("area", {})),
        )
    raise InvalidMapError(f"{path}: the .npz holds neither a quality map nor a radio map.")


def _write_npz(grid, path: Path) -> None:
    from .volume import QualityVolume

    if isinstance(grid, QualityVolume):
        grid.save(path)
        return
    arrays = npz_arrays(_FORMAT, grid)
    for name in ("serving_cell", "outage_probability", "cost_per_m"):
        if getattr(grid, name) is not None:
            arrays[name] = getattr(grid, name)
    arrays.update(learned_arrays(grid))
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        np.savez_compressed(f, **arrays)


def _read_npy(path: Path, options: dict) -> QualityMap:
    array = np.array(open_npy(path))
    res = options.get("resolution_m", 10.0)
    meta = {"source": str(path)}
    if array.dtype == bool:
        return QualityMap.from_outage(array, resolution_m=res, metadata=meta)
    return QualityMap.from_sinr(
        array, resolution_m=res, threshold_db=options.get("threshold_db", DEFAULT_THRESHOLD_DB), metadata=meta
    )


def _write_npy(qm: QualityMap, path: Path) -> None:
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        np.save(f, qm.sinr_db if qm.sinr_db is not None else qm.outage)


def _read_csv(path: Path, options: dict) -> QualityMap:
    from .io import read_csv_grid

    sinr, file_res, origin = read_csv_grid(path)
    given = options.get("resolution_m")
    return QualityMap.from_sinr(
        sinr,
        resolution_m=given if given is not None else file_res if file_res is not None else 10.0,
        threshold_db=options.get("threshold_db", DEFAULT_THRESHOLD_DB),
        origin_m=origin or (0.0, 0.0),
        metadata={"source": str(path)},
    )


def _write_csv(qm: QualityMap, path: Path) -> None:
    from .io import write_csv_points

    if qm.sinr_db is None:
        raise InvalidMapError(
            f"{path}: a CSV map holds SINR values and this map has only an outage mask; save it as .npz or .npy."
        )
    write_csv_points(path, qm.sinr_db, qm.resolution_m, qm.origin_m)


def _read_movingai(path: Path, options: dict) -> QualityMap:
    from .io import read_movingai_map

    # The benchmark's impassable terrain is a wall, never crossed at a price: blocked cells, not outage.
    blocked = read_movingai_map(path)
    qm = QualityMap.from_outage(
        np.zeros_like(blocked), resolution_m=options.get("resolution_m", 1.0), metadata={"source": str(path)}
    )
    return qm.with_blocked(blocked, name=path.name, kind="cells")


def _read_geotiff(path: Path, options: dict) -> QualityMap:
    from .io import OBSTACLES_TAG, obstacles_of, read_geotiff

    raster = read_geotiff(path, options.get("band"))
    count = int(raster.nodata.sum())
    if count and options.get("nodata") == "error":
        raise InvalidMapError(f"{path}: {count:,} cells have no data (the no-data policy 'outage' makes them outage).")
    stored = raster.tags.get("threshold_db")
    threshold = options.get("threshold_db", DEFAULT_THRESHOLD_DB if stored is None else float(stored))
    meta: dict = {"source": str(path), "nodata_cells": count}
    if "height_m" in raster.tags:
        meta["height_m"] = float(raster.tags["height_m"])
    if "scenario" in raster.tags:
        meta["scenario"] = json.loads(raster.tags["scenario"])
    layers = raster.layers
    if "sinr_db" not in raster.band_names and options.get("band") is None and "outage_probability" in layers:
        # A map of probabilities (a learned or a fading map): its bands are the map, with no SINR.
        learned = json.loads(raster.tags.get("learned", "{}"))
        if not isinstance(learned, dict):
            raise InvalidMapError("its 'learned' tag is damaged.")
        meta.update(learned)
        qm = QualityMap.from_probability(
            layers["outage_probability"], raster.resolution_m, raster.origin_m, meta, raster.frame,
            mean=layers.get("mean"), std=layers.get("std"), threshold_db=None if stored is None else float(stored),
        )  # fmt: skip
    else:
        sigma = float(raster.tags["sigma_db"]) if "sigma_db" in raster.tags else None
        qm = QualityMap.from_sinr(
            raster.values, raster.resolution_m, threshold, raster.origin_m, meta, raster.frame, unknown=raster.nodata,
            sigma_db=sigma,
        )  # fmt: skip
    if "blocked" in layers:
        band = layers["blocked"]
        if not np.isin(band, (0.0, 1.0)).all():
            raise InvalidMapError("its blocked band holds values other than 0 and 1.")
        qm = dataclasses.replace(qm, obstacles=obstacles_of(band == 1.0, raster.tags.get(OBSTACLES_TAG)))
    return qm if raster.serving_cell is None else qm.with_serving_cells(raster.serving_cell)


def _write_geotiff(qm: QualityMap, path: Path) -> None:
    """Bands: ``sinr_db`` (if any), a learned map's ``mean`` and ``std``, the ``outage_probability`` of a soft map,
    ``outage``, and ``blocked`` (1 where no flight may go) with the obstacles in a tag."""
    from .io import OBSTACLES_TAG, obstacles_tag, write_geotiff

    frame = qm.require_frame("a GeoTIFF")
    bands: dict[str, np.ndarray] = {}
    if qm.sinr_db is not None:
        bands["sinr_db"] = qm.sinr_db
    if qm.mean is not None and qm.std is not None:
        bands["mean"], bands["std"] = qm.mean, qm.std
    if qm.outage_probability is not None:
        bands["outage_probability"] = qm.outage_probability
    bands["outage"] = qm.outage.astype(float)
    tags = {"quantity": "SINR", "unit": "dB"}
    if qm.threshold_db is not None:
        tags["threshold_db"] = repr(qm.threshold_db)
    if qm.mean is not None:
        learned = {k: qm.metadata[k] for k in ("quantity", "method") if k in qm.metadata}
        tags["learned"] = json.dumps(learned)
        quantity = str(learned.get("quantity", "sinr_db"))
        tags["quantity"], tags["unit"] = quantity, "dBm" if quantity.endswith("_dbm") else "dB"
    elif qm.sinr_db is not None and isinstance(qm.metadata.get("sigma_db"), int | float):
        tags["sigma_db"] = repr(float(qm.metadata["sigma_db"]))  # the probabilities are made again from it on load
    if isinstance(qm.metadata.get("height_m"), int | float):
        tags["height_m"] = repr(float(qm.metadata["height_m"]))
    if qm.obstacles is not None:
        bands["blocked"] = qm.obstacles.mask.astype(float)
        tags[OBSTACLES_TAG] = obstacles_tag(qm.obstacles)
    write_geotiff(path, bands, qm.resolution_m, qm.origin_m, frame, tags)


#: Every map file format, by suffix: the one list that :func:`load_grid`, :meth:`QualityMap.save`,
#: the help texts and the "use ..." of an unknown suffix read.
MAP_FORMATS: tuple[MapFormat, ...] = (
    MapFormat(
        "skyroute .npz",
        (".npz",),
        _read_npz,
        _write_npz,
        ("threshold_db",),
        "the file carries its own cell size and has no raster bands or no-data cells",
    ),  # fmt: skip
    MapFormat(
        ".npy array",
        (".npy",),
        _read_npy,
        _write_npy,
        ("threshold_db", "resolution_m"),
        "the array has no raster band and no no-data cells",
    ),  # fmt: skip
    MapFormat(
        "CSV",
        (".csv",),
        _read_csv,
        _write_csv,
        ("threshold_db", "resolution_m"),
        "the table has no raster band and no no-data cells",
    ),  # fmt: skip
    MapFormat(
        "GeoTIFF",
        GEOTIFF_SUFFIXES,
        _read_geotiff,
        _write_geotiff,
        ("threshold_db", "band", "nodata"),
        "the raster carries its cell size",
    ),  # fmt: skip
    MapFormat(
        "MovingAI .map",
        (".map",),
        _read_movingai,
        None,
        ("resolution_m",),
        "the file holds only blocked and free cells",
    ),  # fmt: skip
)


def map_suffixes(*, writable: bool = False) -> tuple[str, ...]:
    """Every suffix of a map file skyroute reads (`writable`: writes), in :data:`MAP_FORMATS` order."""
    return tuple(s for f in MAP_FORMATS if f.write is not None or not writable for s in f.suffixes)


def _format_of(path: Path, *, writable: bool = False) -> MapFormat:
    suffix = path.suffix.lower()
    for fmt in MAP_FORMATS:
        if suffix in fmt.suffixes and (fmt.write is not None or not writable):
            return fmt
    use = ", ".join(map_suffixes(writable=writable))
    raise InvalidMapError(f"{path}: unknown map format {suffix!r}; use {use}.")


def load_grid(
    path: str | os.PathLike,
    *,
    threshold_db: float | None = None,
    resolution_m: float | None = None,
    band: int | None = None,
    nodata: str | None = None,
    frame: GeoFrame | None = None,
    sigma_db: float | None = None,
):
    """Read a map file: a :class:`QualityMap`, or a :class:`~skyroute.QualityVolume` if the file holds one.

    The format follows the suffix (:data:`MAP_FORMATS`); an option that the
    file's format cannot take is refused by name, never dropped.

    Parameters
    ----------
    path : str or path-like
        ``.npz`` (skyroute's own map or volume, or a radio map written by
        ``skyroute map``), ``.npy`` (a bool outage mask or a float SINR
        array, ``array[i, j]``), ``.csv`` (a plain SINR matrix, north row
        first, or ``x_m,y_m,sinr_db`` rows), a GeoTIFF (``.tif``: SINR in dB
        in any projected CRS, north up) or a MovingAI ``.map`` (its
        impassable terrain as blocked cells named after the file, 1 m cells).
    threshold_db : float, optional
        Threshold of a map or volume of SINR values; default: the file's
        own, else -3 dB. Refused for a file of outage only.
    resolution_m : float, optional
        Cell side for the formats that carry none (``.npy``, a CSV matrix,
        ``.map``); default 10 m (1 m for ``.map``).
    band : int, optional
        GeoTIFF band holding the SINR (default: the one named ``sinr_db``, else 1).
    nodata : {"outage", "error"}, optional
        GeoTIFF no-data cells become outage (the default; their count is in
        ``metadata["nodata_cells"]``), or are refused.
    frame : GeoFrame, optional
        The geo frame, in place of the file's.
    sigma_db : float, optional
        Soft outage: each cell's outage probability under shadow fading of
        this standard deviation, at the map's threshold
        (:meth:`QualityMap.from_sinr`). Needs SINR values.

    Raises
    ------
    InvalidMapError
        One sentence naming the file: missing, damaged, of an unknown format,
        or an option its format or content cannot take.

    Examples
    --------
    >>> import tempfile, os
    >>> path = os.path.join(tempfile.mkdtemp(), "m.npz")
    >>> QualityMap.from_sinr(np.array([[0.0, -5.0], [2.0, -3.0]])).save(path)
    >>> load_grid(path, threshold_db=1.0).outage.sum()
    np.int64(3)
    >>> load_grid(path, band=2)
    Traceback (most recent call last):
    ...
    skyroute.errors.InvalidMapError: ...m.npz: a raster band does not apply to a skyroute .npz (band); the file carries its own cell size and has no raster bands or no-data cells.
    """  # noqa: E501
    path = Path(path)
    if nodata is not None and nodata not in NODATA_POLICIES:
        raise InvalidInputError(
            f"unknown no-data policy {nodata!r} (nodata); choose one of: {', '.join(NODATA_POLICIES)}."
        )
    if not path.is_file():
        raise InvalidMapError(f"{path}: no such map file.")
    fmt = _format_of(path)
    given = {
        k: v
        for k, v in (("threshold_db", threshold_db), ("resolution_m", resolution_m), ("band", band), ("nodata", nodata))
        if v is not None
    }
    for name in given:
        if name not in fmt.takes:
            raise InvalidMapError(f"{path}: {LOAD_OPTIONS[name]} does not apply to a {fmt.name} ({name}); {fmt.why}.")
    try:
        grid = fmt.read(path, given)
    except (InvalidMapError, InvalidInputError) as err:
        # InvalidInputError: a value read from the file (a frame, a CRS) that is out of range.
        if isinstance(err, InvalidMapError) and str(path) in str(err):
            raise
        raise InvalidMapError(f"{path}: {err}") from None
    except DAMAGED:
        # Truncated, damaged or foreign content that the format's reader could not parse.
        raise InvalidMapError(
            f"{path}: not a readable {path.suffix.lower()} map (the file is damaged, truncated or of another kind)."
        ) from None
    if threshold_db is not None and grid.sinr_db is None:
        raise InvalidMapError(f"{path}: a SINR threshold (threshold_db) needs SINR values, and the file holds none.")
    if sigma_db is not None:
        grid = _with_sigma(path, grid, sigma_db)
    return grid if frame is None else dataclasses.replace(grid, frame=frame)


def _with_sigma(path: Path, grid, sigma_db: float):
    """`grid` with each cell's outage probability under shadow fading of `sigma_db`, at its own threshold."""
    if grid.sinr_db is None or grid.threshold_db is None:
        raise InvalidMapError(f"{path}: a soft outage (sigma_db) needs SINR values, and the file holds none.")
    if getattr(grid, "cost_per_m", None) is not None:
        raise InvalidMapError(f"{path}: a soft outage (sigma_db) does not apply to a cost map.")
    try:
        p = outage_probability(grid.sinr_db, grid.threshold_db, sigma_db)
    except InvalidMapError as err:
        raise InvalidMapError(f"{path}: {err}") from None
    p[np.isnan(grid.sinr_db)] = 1.0  # no-data cells are outage
    return dataclasses.replace(grid, outage_probability=p, metadata={**grid.metadata, "sigma_db": float(sigma_db)})


def save_grid(grid, path: str | os.PathLike) -> None:
    """Write a map or a volume; the format follows the suffix (:data:`MAP_FORMATS`); a volume is an ``.npz``."""
    from .volume import QualityVolume

    path = Path(path)
    fmt = _format_of(path, writable=True)
    if isinstance(grid, QualityVolume) and fmt.suffixes != (".npz",):
        raise InvalidMapError(f"{path}: a volume is written as .npz, not {path.suffix.lower()}.")
    assert fmt.write is not None
    fmt.write(grid, path)


def _scenario_frame(area: dict) -> GeoFrame | None:
    """The geo frame of a scenario's ``[area]`` (``anchor`` or ``crs``), if it has one."""
    if area.get("anchor") is not None:
        return GeoFrame.at(*area["anchor"])
    if area.get("crs") is not None:
        return GeoFrame.of_crs(area["crs"])
    return None


def outage_probability(sinr_db: np.ndarray, threshold_db: float, sigma_db) -> np.ndarray:
    """``Phi((threshold - SINR) / sigma)``: the chance that shadow fading of `sigma_db` puts a cell in outage.

    ``sigma_db = 0`` gives the binary outage (1 below the threshold, else 0).

    Examples
    --------
    >>> outage_probability(np.array([-3.0, 0.0]), -3.0, 3.0).round(4)
    array([0.5   , 0.1587])
    """
    from scipy.special import ndtr

    try:
        sigma = float(sigma_db)
    except (TypeError, ValueError):
        raise InvalidMapError(f"sigma_db must be a number of dB, got {shown(sigma_db)}.") from None
    if not (math.isfinite(sigma) and sigma >= 0):
        raise InvalidMapError(f"sigma_db must be a finite number of dB >= 0, got {shown(sigma_db)}.")
    if sigma == 0.0:
        return (sinr_db < threshold_db).astype(np.float64)
    return ndtr((threshold_db - sinr_db) / sigma)


def require_frame(frame: GeoFrame | None, why: str) -> GeoFrame:
    """`frame`, or raise naming the options that give a map or a volume one."""
    if frame is None:
        raise InvalidInputError(
            f"{why} needs the map's geo frame, and this map has none; give it one (anchor or crs), or an [area] "
            "anchor or crs in the scenario."
        )
    return frame


def npz_arrays(fmt: str, grid) -> dict[str, Any]:
    """The ``.npz`` arrays a map and a volume share: format, outage, grid, metadata, SINR, frame."""
    arrays: dict[str, Any] = {
        "format": np.array(fmt),
        "outage": grid.outage,
        "resolution_m": np.array(grid.resolution_m),
        "origin_m": np.array(grid.origin_m),
        "metadata": np.array(json.dumps(grid.metadata, default=str)),
    }
    if grid.sinr_db is not None:
        arrays["sinr_db"] = grid.sinr_db
        arrays["threshold_db"] = np.array(grid.threshold_db)
    if grid.frame is not None:
        arrays["frame"] = np.array(json.dumps(grid.frame.to_dict()))
    if grid.obstacles is not None:
        arrays.update(grid.obstacles.npz_arrays())
    return arrays


def check_learned(mean, std, threshold_db, shape) -> tuple[np.ndarray | None, np.ndarray | None, float | None]:
    """A learned grid's mean and std layers (both or neither, finite, std >= 0, of `shape`) and threshold."""
    if (mean is None) != (std is None):
        raise InvalidMapError("a learned map needs both its mean and its std layers, or neither.")
    threshold = None if threshold_db is None else float(threshold_db)
    if threshold is not None and not math.isfinite(threshold):
        raise InvalidMapError(f"threshold_db must be finite, got {shown(threshold_db)}.")
    if mean is None:
        return None, None, threshold
    try:
        m, s = np.array(mean, dtype=np.float64), np.array(std, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidMapError("the mean and std layers must be numeric arrays.") from None
    if m.shape != tuple(shape) or s.shape != tuple(shape):
        raise InvalidMapError(f"the mean and std layers must have the grid's shape {tuple(shape)}.")
    if not (np.isfinite(m).all() and np.isfinite(s).all()) or (s < 0).any():
        raise InvalidMapError("the mean and std layers must be finite, and the std >= 0.")
    return m, s, threshold


def learned_arrays(grid) -> dict[str, Any]:
    """The ``.npz`` arrays of a learned map's or volume's layers (none for other grids)."""
    if grid.mean is None:
        return {}
    arrays = {"mean": grid.mean, "std": grid.std, "outage_probability": grid.outage_probability}
    if grid.threshold_db is not None:
        arrays["threshold_db"] = np.array(grid.threshold_db)
    return arrays


def learned_npz(data) -> dict[str, Any]:
    """The keyword arguments of `from_probability` that the ``.npz`` `data` holds (mean, std, threshold)."""
    keys = set(data.files)
    out: dict[str, Any] = {}
    if "mean" in keys or "std" in keys:
        out["mean"] = data["mean"] if "mean" in keys else None
        out["std"] = data["std"] if "std" in keys else None
    if "threshold_db" in keys:
        out["threshold_db"] = float(data["threshold_db"])
    return out


def risk_quantile(grid, q: float) -> np.ndarray:
    """``mean + z_q std``, the `q`-quantile of a learned grid's quantity (z_q the standard normal quantile)."""
    from scipy.special import ndtri

    try:
        qf = float(q)
    except (TypeError, ValueError):
        raise InvalidInputError(f"the risk level must be a number between 0 and 1, got {shown(q)}.") from None
    if not 0.0 < qf < 1.0:
        raise InvalidInputError(f"the risk level must lie strictly between 0 and 1, got {shown(q)}.")
    if grid.mean is None or grid.std is None or grid.threshold_db is None:
        raise InvalidInputError(
            "risk needs a learned map's mean and std layers and its threshold (skyroute learn); this map has none."
        )
    return grid.mean + float(ndtri(qf)) * grid.std
