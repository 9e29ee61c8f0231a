"""The quality volume: K layers at ascending altitudes over one N x M grid.

Cell ``(i, j, k)`` is cell ``(i, j)`` of the grid (``docs/planning.md``) at
altitude ``altitudes_m[k]``. Each cell has a cost per metre flown
(``weight``: 1 served, alpha in outage; see :mod:`skyroute.search._volume`),
and where known its SINR and serving cell. A :class:`~skyroute.QualityMap`
is the one-layer case (:meth:`QualityVolume.from_map`).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._atomic import atomic_path
from ._damage import DAMAGED, NpzArrays, open_npz
from .errors import InvalidMapError, shown
from .geo import GeoFrame
from .grid import cell_cost_per_m
from .obstacles import Obstacles, with_obstacles
from .qmap import (
    DEFAULT_THRESHOLD_DB,
    QualityMap,
    _check_origin,
    _check_resolution,
    check_learned,
    learned_arrays,
    learned_npz,
    npz_arrays,
    outage_probability,
    risk_quantile,
)
from .rules import ROOF_CLEARANCE_M, WALL_CLEARANCE_M

__all__ = ["QualityVolume"]

_FORMAT = "skyroute-quality-volume-1"


def _check_altitudes(altitudes_m, k: int) -> np.ndarray:
    try:
        alt = np.array(altitudes_m, dtype=np.float64).ravel()
    except (TypeError, ValueError):
        raise InvalidMapError(f"altitudes_m must be numbers of metres, got {shown(altitudes_m)}.") from None
    if alt.size != k:
        raise InvalidMapError(f"the volume has {k} layers but {alt.size} altitudes.")
    if not np.isfinite(alt).all():
        raise InvalidMapError("the altitudes must be finite numbers of metres.")
    if alt.size > 1 and not (np.diff(alt) > 0).all():
        raise InvalidMapError(f"the altitudes must ascend strictly, got {alt.tolist()}.")
    return alt


def _check_volume(array: np.ndarray, what: str) -> None:
    if array.ndim != 3 or 0 in array.shape:
        raise InvalidMapError(f"{what} must be a non-empty N x M x K array, got shape {array.shape}.")


@dataclass(frozen=True, eq=False)
class QualityVolume:
    """An N x M x K volume of served and outage cells at `altitudes_m`.

    Build one with :meth:`from_outage`, :meth:`from_sinr`,
    :meth:`from_radio_maps`, :meth:`from_map` or :meth:`load`.

    Attributes
    ----------
    outage : ndarray of bool, shape (N, M, K)
    altitudes_m : ndarray of float, shape (K,)
        Ascending layer altitudes, metres.
    resolution_m : float
    origin_m : tuple of float
    sinr_db : ndarray or None
        SINR of each cell, dB, where the volume came from one.
    serving_cell : ndarray of int or None
        The serving cell of each cell (-1 unknown), where known.
    threshold_db : float or None
    frame : GeoFrame or None
    outage_probability : ndarray of float or None
        Each cell's outage probability, where the volume keeps one.
    mean, std : ndarray of float or None
        A learned volume's mean and standard deviation of its quantity in
        each cell (:meth:`from_probability`; :func:`skyroute.learn.learn`).

    Examples
    --------
    >>> import numpy as np
    >>> qv = QualityVolume.from_outage(np.zeros((4, 3, 2), bool), 10.0, [60.0, 120.0])
    >>> qv.shape, qv.layer(1).shape
    ((4, 3, 2), (4, 3))
    """

    outage: np.ndarray
    altitudes_m: np.ndarray
    resolution_m: float = 10.0
    origin_m: tuple[float, float] = (0.0, 0.0)
    sinr_db: np.ndarray | None = None
    serving_cell: np.ndarray | None = None
    threshold_db: float | None = None
    frame: GeoFrame | None = None
    metadata: dict = field(default_factory=dict)
    outage_probability: np.ndarray | None = None
    mean: np.ndarray | None = None
    std: np.ndarray | None = None
    obstacles: Obstacles | None = None

    def cell_cost_per_m(self, alpha: float) -> np.ndarray | None:
        """``1 + (alpha - 1) p`` where the volume keeps outage probabilities; None for the binary model."""
        return cell_cost_per_m(alpha, self.outage_probability)

    @property
    def blocked(self) -> np.ndarray | None:
        """Cells no flight may enter (the `~skyroute.grid.Grid` slot); None: none."""
        return None if self.obstacles is None else self.obstacles.mask

    def with_blocked(self, blocked, name: str = "blocked cells", kind: str = "cells") -> QualityVolume:
        """The same volume with more cells no flight may enter, as :meth:`QualityMap.with_blocked` takes them."""
        return dataclasses.replace(self, obstacles=with_obstacles(self.obstacles, self.shape, blocked, name, kind))

    @classmethod
    def from_outage(
        cls, mask, resolution_m: float = 10.0, altitudes_m=(0.0,), origin_m=(0.0, 0.0), *, serving_cell=None,
        frame: GeoFrame | None = None,
    ) -> QualityVolume:  # fmt: skip
        """Wrap a boolean N x M x K outage mask."""
        array = np.asarray(mask)
        if array.dtype != bool:
            if not np.issubdtype(array.dtype, np.number) or not np.isfinite(array).all():
                raise InvalidMapError("the outage mask must be a boolean or finite numeric N x M x K array.")
            array = array != 0
        _check_volume(array, "the outage mask")
        return cls(
            outage=np.array(array, dtype=bool),
            altitudes_m=_check_altitudes(altitudes_m, array.shape[2]),
            resolution_m=_check_resolution(resolution_m),
            origin_m=_check_origin(origin_m),
            serving_cell=_check_serving(serving_cell, array.shape),
            frame=frame,
        )

    @classmethod
    def from_sinr(
        cls, sinr_db, resolution_m: float = 10.0, altitudes_m=(0.0,), threshold_db: float = DEFAULT_THRESHOLD_DB,
        origin_m=(0.0, 0.0), *, serving_cell=None, frame: GeoFrame | None = None, metadata: dict | None = None,
        sigma_db: float | None = None, blocked=None,
    ) -> QualityVolume:  # fmt: skip
        """Threshold an N x M x K SINR volume in dB: outage where ``sinr_db < threshold_db``.

        With `sigma_db` each cell keeps its outage probability under shadow
        fading, as :meth:`QualityMap.from_sinr` does; `blocked` marks cells no
        flight may enter, as :meth:`with_blocked` takes them.
        """
        try:
            sinr = np.array(sinr_db, dtype=np.float64)
        except (TypeError, ValueError):
            raise InvalidMapError("the SINR volume must be a numeric N x M x K array.") from None
        _check_volume(sinr, "the SINR volume")
        if not np.isfinite(sinr).all():
            raise InvalidMapError(f"the SINR volume has {int((~np.isfinite(sinr)).sum())} NaN or infinite values.")
        threshold = float(threshold_db)
        if not math.isfinite(threshold):
            raise InvalidMapError(f"threshold_db must be finite, got {shown(threshold_db)}.")
        meta = dict(metadata or {})
        probability = None
        if sigma_db is not None:
            probability = outage_probability(sinr, threshold, sigma_db)
            meta["sigma_db"] = float(sigma_db)
        return cls(
            outage_probability=probability,
            outage=sinr < threshold,
            altitudes_m=_check_altitudes(altitudes_m, sinr.shape[2]),
            resolution_m=_check_resolution(resolution_m),
            origin_m=_check_origin(origin_m),
            sinr_db=sinr,
            serving_cell=_check_serving(serving_cell, sinr.shape),
            threshold_db=threshold,
            frame=frame,
            metadata=meta,
            obstacles=with_obstacles(None, sinr.shape, blocked),
        )

    @classmethod
    def from_probability(
        cls, probability, resolution_m: float = 10.0, altitudes_m=(0.0,), origin_m=(0.0, 0.0), *, mean=None,
        std=None, threshold_db: float | None = None, frame: GeoFrame | None = None, metadata: dict | None = None,
        serving_cell=None,
    ) -> QualityVolume:  # fmt: skip
        """A soft volume of given outage probabilities in [0, 1], as :meth:`QualityMap.from_probability` makes a map.

        The binary outage is ``p > 0.5``; a learned volume also keeps each
        cell's `mean` and `std` and the `threshold_db` of `probability`.

        Examples
        --------
        >>> import numpy as np
        >>> from scipy.special import ndtr
        >>> mean, std = np.array([0.0, -2.0]).reshape(1, 2, 1), np.ones((1, 2, 1))
        >>> qv = QualityVolume.from_probability(ndtr(-1.0 - mean), 10.0, [60.0], mean=mean, std=std, threshold_db=-1.0)
        >>> qv.outage[0, :, 0].tolist(), qv.at_risk(0.1).outage[0, :, 0].tolist()
        ([False, True], [True, True])
        """
        try:
            p = np.array(probability, dtype=np.float64)
        except (TypeError, ValueError):
            raise InvalidMapError("the outage probabilities must be a numeric N x M x K array.") from None
        _check_volume(p, "the outage probabilities")
        if not np.isfinite(p).all() or p.min() < 0.0 or p.max() > 1.0:
            raise InvalidMapError("outage probabilities must be finite numbers between 0 and 1.")
        mean_, std_, threshold = check_learned(mean, std, threshold_db, p.shape)
        return cls(
            outage=p > 0.5,
            outage_probability=p,
            altitudes_m=_check_altitudes(altitudes_m, p.shape[2]),
            resolution_m=_check_resolution(resolution_m),
            origin_m=_check_origin(origin_m),
            serving_cell=_check_serving(serving_cell, p.shape),
            threshold_db=threshold,
            frame=frame,
            metadata={**(metadata or {}), "probability": "given"},
            mean=mean_,
            std=std_,
        )

    def at_risk(self, q: float) -> QualityVolume:
        """The binary volume of the `q`-quantile: outage where ``mean + z_q std < threshold`` (``plan --risk q``)."""
        meta = {**self.metadata, "risk_q": float(q)}
        meta.pop("probability", None)
        quantile = risk_quantile(self, q)
        assert self.threshold_db is not None
        return QualityVolume.from_sinr(
            quantile, self.resolution_m, self.altitudes_m, self.threshold_db, self.origin_m,
            serving_cell=self.serving_cell, frame=self.frame, metadata=meta, blocked=self.obstacles,
        )  # fmt: skip

    @classmethod
    def from_radio_maps(
        cls, maps, threshold_db: float | None = None, *, buildings: bool = True,
        roof_clearance_m: float = ROOF_CLEARANCE_M, wall_clearance_m: float = WALL_CLEARANCE_M,
    ) -> QualityVolume:  # fmt: skip
        """Stack :class:`~skyroute.radio.RadioMap` s of one area at several heights (any order).

        With `buildings` (the default), the scenario's buildings (its
        ``[buildings]`` section, whatever its LOS model) block the cells they
        stand in, out to `wall_clearance_m` from their footprints and up to
        `roof_clearance_m` above their roofs
        (:func:`skyroute.radio.buildings.blocked_cells`), as one obstacle
        named "buildings"; none is added where they block no cell.
        """
        maps = sorted(maps, key=lambda r: r.altitude_m)
        if not maps:
            raise InvalidMapError("a volume needs at least one radio map.")
        first = maps[0]
        for r in maps[1:]:
            if r.sinr_db.shape != first.sinr_db.shape or r.origin_m != first.origin_m:
                raise InvalidMapError("the radio maps of a volume must cover one area on one grid.")
        t = first.scenario.quality.threshold_db if threshold_db is None else threshold_db
        altitudes = [r.altitude_m for r in maps]
        city = first.scenario.city() if buildings else None
        blocked = None
        if city is not None:
            blocked = city.obstacle(
                first.x_m, first.y_m, altitudes, roof_clearance_m=roof_clearance_m, wall_clearance_m=wall_clearance_m
            )
            blocked = blocked if blocked.n_cells else None
        return cls.from_sinr(
            np.stack([r.sinr_db for r in maps], axis=2),
            first.resolution_m,
            altitudes,
            t,
            first.origin_m,
            serving_cell=np.stack([r.serving_cell for r in maps], axis=2),
            frame=first.scenario.area.frame,
            metadata={"scenario": first.scenario.to_dict()},
            blocked=blocked,
        )

    @classmethod
    def from_map(cls, qm: QualityMap, altitude_m: float = 0.0) -> QualityVolume:
        """The one-layer volume of a quality map."""
        p = qm.outage_probability
        return cls(
            outage_probability=None if p is None else p[:, :, None].copy(),
            outage=qm.outage[:, :, None].copy(),
            altitudes_m=np.array([float(altitude_m)]),
            resolution_m=qm.resolution_m,
            origin_m=qm.origin_m,
            sinr_db=None if qm.sinr_db is None else qm.sinr_db[:, :, None].copy(),
            threshold_db=qm.threshold_db,
            frame=qm.frame,
            serving_cell=None if qm.serving_cell is None else qm.serving_cell[:, :, None].copy(),
            metadata=dict(qm.metadata) if qm.mean is not None else {},
            mean=None if qm.mean is None else qm.mean[:, :, None].copy(),
            std=None if qm.std is None else qm.std[:, :, None].copy(),
            obstacles=None if qm.obstacles is None else qm.obstacles.lifted(1),
        )

    def __repr__(self) -> str:
        """One line: shape, resolution, altitudes, threshold and outage share (not the arrays)."""
        n, m, k = self.shape
        alt = self.altitudes_m
        alts = ", ".join(f"{a:g}" for a in alt) if k <= 6 else f"{alt[0]:g} to {alt[-1]:g}"
        layers = f"{k} altitude{'s' if k != 1 else ''} ({alts} m)"
        threshold = "outage given" if self.threshold_db is None else f"threshold {self.threshold_db:g} dB"
        blocked = "" if self.obstacles is None else f", {self.obstacles.n_blocked} cells blocked"
        return (
            f"QualityVolume({n} x {m} cells of {self.resolution_m:g} m at {layers}, {threshold}, "
            f"outage {100 * float(self.outage.mean()):.1f} %{blocked})"
        )

    @property
    def shape(self) -> tuple[int, int, int]:
        return self.outage.shape

    def layer(self, k: int) -> QualityMap:
        """Layer `k` as a :class:`~skyroute.QualityMap`."""
        meta = {"height_m": float(self.altitudes_m[k])}
        if self.sinr_db is not None:
            assert self.threshold_db is not None
            qm = QualityMap.from_sinr(
                self.sinr_db[:, :, k], self.resolution_m, self.threshold_db, self.origin_m, meta, self.frame
            )
        else:
            qm = QualityMap.from_outage(self.outage[:, :, k], self.resolution_m, self.origin_m, meta, self.frame)
        if self.outage_probability is not None:
            qm = dataclasses.replace(qm, outage_probability=self.outage_probability[:, :, k].copy())
        if self.mean is not None and self.std is not None:
            qm = dataclasses.replace(
                qm, mean=self.mean[:, :, k].copy(), std=self.std[:, :, k].copy(), threshold_db=self.threshold_db,
                metadata={**self.metadata, **qm.metadata},
            )  # fmt: skip
        if self.obstacles is not None:
            qm = dataclasses.replace(qm, obstacles=self.obstacles.layer(k))
        return qm if self.serving_cell is None else qm.with_serving_cells(self.serving_cell[:, :, k])

    def check_cell(self, cell, name: str = "cell") -> tuple[int, int, int]:
        """Return `cell` as three ints inside the volume, or raise naming it."""
        from .errors import InvalidInputError

        try:
            i, j, k = (int(v) for v in cell)
            if any(float(v) != int(v) for v in cell):
                raise ValueError
        except (TypeError, ValueError):
            raise InvalidInputError(f"the {name} must be a cell (i, j, k) of three integers, got {cell!r}.") from None
        n, m, nk = self.shape
        if not (0 <= i < n and 0 <= j < m):
            raise InvalidInputError(
                f"the {name} ({i}, {j}, {k}) is outside the grid, whose cells are (0..{n - 1}, 0..{m - 1})."
            )
        if not 0 <= k < nk:
            raise InvalidInputError(f"the {name}'s layer {k} is outside the volume, whose layers are 0..{nk - 1}.")
        return i, j, k

    def layer_at(self, altitude_m: float) -> int:
        """The layer whose altitude is `altitude_m` (to 1 mm); raise, listing the layers, if none is."""
        from .errors import InvalidInputError

        near = np.flatnonzero(np.abs(self.altitudes_m - float(altitude_m)) < 1e-3)
        if near.size == 0:
            raise InvalidInputError(
                f"no layer at {altitude_m:g} m; the layers are at {', '.join(f'{a:g}' for a in self.altitudes_m)} m."
            )
        return int(near[0])

    def cell_of(self, x_m: float, y_m: float, altitude_m: float) -> tuple[int, int, int]:
        """The cell holding ``(x_m, y_m)`` at the layer whose altitude is `altitude_m`."""
        i, j = QualityMap.from_outage(self.outage[:, :, 0], self.resolution_m, self.origin_m).cell_of(x_m, y_m)
        return i, j, self.layer_at(altitude_m)

    def save(self, path: str | os.PathLike) -> None:
        """Write an ``.npz`` with every array and the metadata."""
        arrays = npz_arrays(_FORMAT, self)
        arrays["altitudes_m"] = self.altitudes_m
        if self.serving_cell is not None:
            arrays["serving_cell"] = self.serving_cell
        if self.metadata.get("probability") == "given":
            arrays["outage_probability"] = self.outage_probability
        arrays.update(learned_arrays(self))
        with atomic_path(path) as tmp, open(tmp, "wb") as f:
            np.savez_compressed(f, **arrays)

    @classmethod
    def load(cls, path: str | os.PathLike, *, threshold_db: float | None = None) -> QualityVolume:
        """Read a volume written by :meth:`save` (``skyroute map --heights``); `threshold_db` in place of its own.

        :func:`skyroute.qmap.load_grid` reads a map or a volume, whichever the file holds, with every load option.
        """
        p = Path(path)
        if not p.is_file():
            raise InvalidMapError(f"{p}: no such volume file.")
        try:
            with open_npz(p, "volume") as data:
                return cls._from_npz(data, threshold_db=threshold_db)
        except InvalidMapError as err:
            raise InvalidMapError(str(err) if str(p) in str(err) else f"{p}: {err}") from None
        except DAMAGED:
            raise InvalidMapError(f"{p}: not a readable volume (damaged, truncated or of another kind).") from None

    @classmethod
    def _from_npz(cls, data: NpzArrays, *, threshold_db: float | None = None) -> QualityVolume:
        qv = cls._npz_volume(data, threshold_db=threshold_db)
        obstacles = Obstacles.from_npz(data, qv.shape)
        return qv if obstacles is None else dataclasses.replace(qv, obstacles=obstacles)

    @classmethod
    def _npz_volume(cls, data: NpzArrays, *, threshold_db: float | None = None) -> QualityVolume:
        if not is_volume_format(data):
            raise InvalidMapError("not a skyroute volume.")
        frame = GeoFrame.from_dict(json.loads(str(data["frame"]))) if "frame" in data.files else None
        serving = data["serving_cell"] if "serving_cell" in data.files else None
        res, altitudes = float(data["resolution_m"]), data["altitudes_m"]
        origin = tuple(float(v) for v in data["origin_m"])
        if "outage_probability" in data.files:
            meta = json.loads(str(data["metadata"]))
            if not isinstance(meta, dict) or meta.get("probability") != "given":
                raise InvalidMapError("its outage probabilities come without the metadata that says they are given.")
            return cls.from_probability(
                data["outage_probability"], res, altitudes, origin, serving_cell=serving, frame=frame, metadata=meta,
                **learned_npz(data),
            )  # fmt: skip
        if "sinr_db" in data.files:
            meta = json.loads(str(data["metadata"]))
            if not isinstance(meta, dict):
                raise InvalidMapError("its metadata is not a JSON object.")
            threshold = float(data["threshold_db"]) if threshold_db is None else threshold_db
            return cls.from_sinr(
                data["sinr_db"], res, altitudes, threshold, origin, serving_cell=serving, frame=frame,
                metadata=meta, sigma_db=meta.get("sigma_db"),
            )  # fmt: skip
        return cls.from_outage(data["outage"], res, altitudes, origin, serving_cell=serving, frame=frame)


def is_volume_format(data: NpzArrays) -> bool:
    """True when the open ``.npz`` `data` is a volume written by :meth:`QualityVolume.save`."""
    return "format" in data.files and str(data["format"]) == _FORMAT


def _check_serving(serving, shape) -> np.ndarray | None:
    if serving is None:
        return None
    s = np.asarray(serving)
    if s.shape != tuple(shape) or not np.issubdtype(s.dtype, np.integer):
        raise InvalidMapError(f"the serving cells must be integers of the volume's shape {tuple(shape)}.")
    return s.astype(np.int32)


def is_volume_file(path: str | os.PathLike) -> bool:
    """True if `path` is an ``.npz`` written by :meth:`QualityVolume.save` (False for anything unreadable)."""
    p = Path(path)
    if p.suffix.lower() != ".npz" or not p.is_file():
        return False
    try:
        with open_npz(p) as data:
            return is_volume_format(data)
    except InvalidMapError:
        return False
