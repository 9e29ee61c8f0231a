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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._atomic import atomic_path
from ._damage import DAMAGED, open_npy, open_npz
from .errors import InvalidInputError, InvalidMapError, shown
from .geo import GeoFrame

__all__ = ["QualityMap", "DEFAULT_THRESHOLD_DB"]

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
    ) -> QualityMap:
        """Threshold a SINR map in dB: a cell is in outage when ``sinr_db < threshold_db``.

        `unknown` (a boolean mask, optional) marks cells with no SINR (a
        raster's no-data): they are outage, and NaN in `sinr_db`.
        `sigma_db` (shadow fading's standard deviation, dB) keeps each cell's
        outage probability ``Phi((threshold - SINR) / sigma)``, which the
        planner then charges (``docs/planning.md``); 0 is the binary map.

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
        return QualityMap.from_sinr(quantile, self.resolution_m, self.threshold_db, self.origin_m, meta, self.frame)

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
        if self.cost_per_m is not None:
            return self.cost_per_m
        if self.outage_probability is not None:
            return 1.0 + (alpha - 1.0) * self.outage_probability
        return None

    def with_frame(self, frame: GeoFrame | None) -> QualityMap:
        """The same map in the geo frame `frame` (None: without one)."""
        return dataclasses.replace(self, frame=frame)

    def require_frame(self, why: str) -> GeoFrame:
        """The map's geo frame; raise, naming the options that add one, if it has none."""
        return require_frame(self.frame, why)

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
        nodata: str = "outage",
    ) -> QualityMap:
        """Read a map file; the format follows the suffix.

        Parameters
        ----------
        path : str or path-like
            ``.npz`` (skyroute's own, or a radio map written by ``skyroute map``),
            ``.npy`` (a bool outage mask or a float SINR array, ``array[i, j]``),
            ``.csv`` (a plain SINR matrix, north row first, or ``x_m,y_m,sinr_db``
            rows), a MovingAI ``.map`` (blocked terrain is outage, 1 m cells), or a
            GeoTIFF (``.tif``: SINR in dB in any projected CRS, north up).
        threshold_db : float, optional
            Threshold for maps that hold SINR; default: the file's own, else -3 dB.
        resolution_m : float, optional
            Cell side for formats that carry none (``.npy``, a plain CSV
            matrix); default 10 m.
        band : int, optional
            GeoTIFF band holding the SINR (default: the one named ``sinr_db``, else 1).
        nodata : {"outage", "error"}
            GeoTIFF no-data cells become outage (their count is in
            ``metadata["nodata_cells"]``), or are refused.
        """
        path = Path(path)
        if nodata not in NODATA_POLICIES:
            raise InvalidInputError(f"unknown no-data policy {nodata!r}; choose one of: {', '.join(NODATA_POLICIES)}.")
        if not path.is_file():
            raise InvalidMapError(f"{path}: no such map file.")
        suffix = path.suffix.lower()
        try:
            if suffix in GEOTIFF_SUFFIXES:
                return cls._load_geotiff(path, threshold_db, band, nodata)
            return cls._load_by_suffix(path, suffix, threshold_db, resolution_m)
        except (InvalidMapError, InvalidInputError) as err:
            # InvalidInputError: a value read from the file (a frame, a CRS) that is out of range.
            if isinstance(err, InvalidMapError) and str(path) in str(err):
                raise
            raise InvalidMapError(f"{path}: {err}") from None
        except DAMAGED:
            # Truncated, damaged or foreign content that the format's reader could not parse.
            raise InvalidMapError(
                f"{path}: not a readable {suffix} map (the file is damaged, truncated or of another kind)."
            ) from None

    @classmethod
    def _load_by_suffix(
        cls, path: Path, suffix: str, threshold_db: float | None, resolution_m: float | None
    ) -> QualityMap:
        from . import io as _io

        res = 10.0 if resolution_m is None else resolution_m
        if suffix == ".map":
            return cls.from_outage(
                _io.read_movingai_map(path),
                resolution_m=1.0 if resolution_m is None else resolution_m,
                metadata={"source": str(path)},
            )
        if suffix == ".csv":
            sinr, file_res, origin = _io.read_csv_grid(path)
            return cls.from_sinr(
                sinr,
                resolution_m=file_res if file_res is not None and resolution_m is None else res,
                threshold_db=DEFAULT_THRESHOLD_DB if threshold_db is None else threshold_db,
                origin_m=origin or (0.0, 0.0),
                metadata={"source": str(path)},
            )
        if suffix == ".npy":
            return cls._load_npy(path, res, threshold_db)
        if suffix == ".npz":
            return cls._load_npz(path, threshold_db)
        raise InvalidMapError(f"{path}: unknown map format {suffix!r}; use .npz, .npy, .csv, .tif or .map.")

    @classmethod
    def _load_geotiff(cls, path: Path, threshold_db: float | None, band: int | None, nodata: str) -> QualityMap:
        from .io import read_geotiff

        raster = read_geotiff(path, band)
        count = int(raster.nodata.sum())
        if count and nodata == "error":
            raise InvalidMapError(f"{path}: {count:,} cells have no data (use --nodata outage to make them outage).")
        stored = raster.tags.get("threshold_db")
        threshold = float(stored) if threshold_db is None and stored is not None else threshold_db
        meta: dict = {"source": str(path), "nodata_cells": count}
        if "height_m" in raster.tags:
            meta["height_m"] = float(raster.tags["height_m"])
        if "scenario" in raster.tags:
            meta["scenario"] = json.loads(raster.tags["scenario"])
        qm = cls.from_sinr(
            raster.values,
            raster.resolution_m,
            DEFAULT_THRESHOLD_DB if threshold is None else threshold,
            raster.origin_m,
            meta,
            raster.frame,
            unknown=raster.nodata,
        )
        if raster.serving_cell is not None:
            qm = qm.with_serving_cells(raster.serving_cell)
        return qm

    @classmethod
    def _load_npy(cls, path: Path, res: float, threshold_db: float | None) -> QualityMap:
        array = np.array(open_npy(path))
        meta = {"source": str(path)}
        if array.dtype == bool:
            return cls.from_outage(array, resolution_m=res, metadata=meta)
        return cls.from_sinr(
            array,
            resolution_m=res,
            threshold_db=DEFAULT_THRESHOLD_DB if threshold_db is None else threshold_db,
            metadata=meta,
        )

    @classmethod
    def _load_npz(cls, path: Path, threshold_db: float | None) -> QualityMap:
        with open_npz(path) as data:
            qm = cls._npz_map(path, data, threshold_db)
            # A radio map's, or a quality map's kept from one.
            return qm.with_serving_cells(data["serving_cell"]) if "serving_cell" in data.files else qm

    @classmethod
    def _npz_map(cls, path: Path, data, threshold_db: float | None) -> QualityMap:
        """A quality map, or a radio map written by ``skyroute map``, from the open `data`."""
        keys = set(data.files)
        meta: dict = {"source": str(path)}
        if "outage" in keys:
            meta.update(json.loads(str(data["metadata"])) if "metadata" in keys else {})
            res = float(data["resolution_m"])
            origin = tuple(float(v) for v in data["origin_m"])
            frame = GeoFrame.from_dict(json.loads(str(data["frame"]))) if "frame" in keys else None
            if "cost_per_m" in keys:
                return cls.from_cost(data["cost_per_m"], res, origin, meta, frame)
            if "outage_probability" in keys and meta.get("probability") == "given":
                return cls.from_probability(data["outage_probability"], res, origin, meta, frame, **learned_npz(data))
            if "outage_probability" in keys and "sinr_db" not in keys:
                raise InvalidMapError(f"{path}: an outage probability needs the SINR it came from.")
            if "sinr_db" in keys:
                stored = float(data["threshold_db"])
                # A soft map's probabilities are made again from its SINR and sigma.
                sigma = float(meta.get("sigma_db", math.nan)) if "outage_probability" in keys else None
                return cls.from_sinr(
                    data["sinr_db"], res, stored if threshold_db is None else threshold_db, origin, meta, frame,
                    sigma_db=sigma,
                )  # fmt: skip
            return cls.from_outage(data["outage"], res, origin, meta, frame)
        if {"sinr_db", "x_m", "y_m"} <= keys:
            # A radio map written by `skyroute map`: cell centres on regular axes.
            x, y = np.asarray(data["x_m"], float), np.asarray(data["y_m"], float)
            if x.size < 2 or y.size < 2:
                raise InvalidMapError(f"{path}: a radio map needs at least 2 x 2 cells.")
            res = float(x[1] - x[0])
            scenario = json.loads(str(data["scenario"])) if "scenario" in keys else {}
            stored = scenario.get("quality", {}).get("threshold_db", DEFAULT_THRESHOLD_DB)
            if "scenario" in keys:
                meta["scenario"] = scenario
            if "height_m" in keys:
                meta["height_m"] = float(data["height_m"])
            return cls.from_sinr(
                data["sinr_db"],
                res,
                stored if threshold_db is None else threshold_db,
                (float(x[0]) - res / 2, float(y[0]) - res / 2),
                meta,
                _scenario_frame(scenario.get("area", {})),
            )
        raise InvalidMapError(f"{path}: the .npz holds neither a quality map nor a radio map.")

    def save(self, path: str | os.PathLike) -> None:
        """Write the map; the format follows the suffix (``.npz``, ``.npy``, ``.csv``).

        ``.npz`` keeps everything (mask, SINR, threshold, resolution, origin,
        metadata). ``.npy`` keeps the SINR array if there is one, else the
        mask. ``.csv`` writes ``x_m,y_m,sinr_db`` rows and needs SINR values.
        The file is written to a temporary name and renamed when complete.
        """
        from . import io as _io

        path = Path(path)
        suffix = path.suffix.lower()
        if suffix == ".npz":
            arrays = npz_arrays(_FORMAT, self)
            if self.serving_cell is not None:
                arrays["serving_cell"] = self.serving_cell
            if self.outage_probability is not None:
                arrays["outage_probability"] = self.outage_probability
            if self.cost_per_m is not None:
                arrays["cost_per_m"] = self.cost_per_m
            arrays.update(learned_arrays(self))
            with atomic_path(path) as tmp, open(tmp, "wb") as f:
                np.savez_compressed(f, **arrays)
        elif suffix == ".npy":
            with atomic_path(path) as tmp, open(tmp, "wb") as f:
                np.save(f, self.sinr_db if self.sinr_db is not None else self.outage)
        elif suffix in GEOTIFF_SUFFIXES:
            from .io import write_geotiff

            frame = self.require_frame("a GeoTIFF")
            bands = {"outage": self.outage.astype(float)}
            if self.sinr_db is not None:
                bands = {"sinr_db": self.sinr_db, **bands}
            tags = {"quantity": "SINR", "unit": "dB"}
            if self.threshold_db is not None:
                tags["threshold_db"] = repr(self.threshold_db)
            write_geotiff(path, bands, self.resolution_m, self.origin_m, frame, tags)
        elif suffix == ".csv":
            if self.sinr_db is None:
                raise InvalidMapError(
                    f"{path}: a CSV map holds SINR values and this map has only an outage mask; "
                    "save it as .npz or .npy."
                )
            _io.write_csv_points(path, self.sinr_db, self.resolution_m, self.origin_m)
        else:
            raise InvalidMapError(f"{path}: unknown map format {suffix!r}; use .npz, .npy, .csv or .tif.")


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
            f"{why} needs the map's geo frame, and this map has none; give --anchor LAT LON or --crs CODE "
            "(or [area] anchor / crs in the scenario)."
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
            "planning at a risk level needs a learned map's mean and std layers and threshold (skyroute learn)."
        )
    return grid.mean + float(ndtri(qf)) * grid.std
