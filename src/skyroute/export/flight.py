"""The flight to export: waypoints on the Earth with the quality along them, and the plan document.

:func:`flight_document` is what ``skyroute plan --json`` writes: the
trajectory with the map's frame, the flight height and the SINR and outage
of every state. :func:`build_flight` turns a trajectory (with its map) or
such a document into a :class:`Flight`, the one input of every format.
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

from .._damage import DAMAGED
from .._memory import check_file_size
from ..config import MAX_FLIGHT_BYTES
from ..errors import InvalidInputError
from ..geo import GeoFrame
from ..metrics import Trajectory
from ..qmap import QualityMap
from ..route import altitudes_of
from ..rules import FlightRules
from ..volume import QualityVolume
from . import waypoints as wp
from .zones import FlightZone, Zone, flight_zones, optional_number, zones_of

__all__ = ["Flight", "FlightPlan", "flight_document", "build_flight", "read_flight_document"]

FORMAT = "skyroute-flight-1"


@dataclass(frozen=True, eq=False)
class FlightPlan:
    """What a plan document holds: the grid states with their quality, in a geo frame."""

    cells: np.ndarray  # (K + 1, 2), or (K + 1, 3) through a volume
    points_m: np.ndarray  # (K + 1, 2) metres, or (K + 1, 3) with the altitude
    outage: np.ndarray
    sinr_db: np.ndarray
    resolution_m: float
    origin_m: tuple[float, float]
    frame: GeoFrame | None
    height_m: float | None
    speed_mps: float
    alpha: float
    metrics: dict = field(default_factory=dict)
    zones: tuple[Zone, ...] = ()
    min_altitude_m: float | None = None  # the floor and the ceiling of the flight rules planned with
    max_altitude_m: float | None = None


@dataclass(frozen=True, eq=False)
class Flight:
    """A flight ready for a ground station.

    Attributes
    ----------
    x_m, y_m : ndarray
        Waypoints in the map frame, metres.
    lat, lon : ndarray
        The same waypoints in WGS84 degrees.
    alt_m : ndarray
        Each waypoint's height above the take-off point, metres (one value
        repeated for a flight of one height).
    sinr_db : ndarray
        SINR of the waypoint's cell, dB (NaN where the map has none).
    outage : ndarray of bool
        Whether the waypoint's cell is in outage.
    t_s : ndarray
        Time at each waypoint from the start, s.
    stretches_m : list of ndarray
        The parts of the polyline flown in outage, ``(K, 3)`` each: x, y in
        the map frame and the height, metres.
    frame : GeoFrame
    speed_mps : float
    states : int
        States of the grid path.
    length_m, grid_length_m : float
        Length of the flown polyline, and of the grid path.
    outage_m : float
        Outage flown along the polyline: exact over the cells it crosses for a
        flight of one height, by the half-step rule of the states for a 3-D
        flight.
    smoothed : bool
    metrics : dict
        The grid path's metrics.
    zones : tuple of FlightZone
        The map's no-fly zones, each with its distance from the flight's area
        and whether the route's ground track enters it (:mod:`.zones`).
    """

    x_m: np.ndarray
    y_m: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    alt_m: np.ndarray
    sinr_db: np.ndarray
    outage: np.ndarray
    t_s: np.ndarray
    stretches_m: list[np.ndarray]
    frame: GeoFrame
    speed_mps: float
    states: int
    length_m: float
    grid_length_m: float
    outage_m: float
    smoothed: bool
    metrics: dict
    zones: tuple[FlightZone, ...] = ()

    @property
    def n_waypoints(self) -> int:
        return int(self.x_m.size)

    @property
    def saved_m(self) -> float:
        """Metres the waypoints save against the grid path."""
        return self.grid_length_m - self.length_m

    @property
    def height_m(self) -> float | None:
        """The flight's one height, or None when it changes altitude."""
        return float(self.alt_m[0]) if np.all(self.alt_m == self.alt_m[0]) else None

    def stretches_latlon(self) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """The outage stretches as ``(lat, lon, alt_m)`` arrays."""
        return [(*self.frame.to_latlon(s[:, 0], s[:, 1]), s[:, 2]) for s in self.stretches_m]

    def properties(self) -> dict:
        """The flight's numbers, JSON-ready (for GeoJSON properties and reports)."""
        return {
            **{k: v for k, v in self.metrics.items() if isinstance(v, int | float | str)},
            "states": self.states,
            "waypoints": self.n_waypoints,
            "smoothed": self.smoothed,
            "flown_length_m": self.length_m,
            "flown_outage_m": self.outage_m,
            "saved_m": self.saved_m,
            **(
                {"alt_m": self.height_m}
                if self.height_m is not None
                else {"min_alt_m": float(self.alt_m.min()), "max_alt_m": float(self.alt_m.max())}
            ),
            "speed_mps": self.speed_mps,
        }


def _state_sinr(grid: QualityMap | QualityVolume, cells: np.ndarray) -> np.ndarray:
    if grid.sinr_db is None:
        return np.full(cells.shape[0], np.nan)
    return grid.sinr_db[tuple(cells.T)]


def flight_document(
    grid: QualityMap | QualityVolume, t: Trajectory, source: str | None = None, rules: FlightRules | None = None
) -> dict:
    """The plan's JSON document: the trajectory, the map's frame and height, and each state's quality.

    Per state: ``sinr_db`` and ``outage``; on a grid with a geo frame its
    ``lat`` and ``lon`` (WGS 84 degrees, the cell centre), and through a
    volume its ``alt_m``; where the grid keeps outage probabilities,
    ``outage_probability``; on a learned grid, the ``mean`` and ``std`` of its
    quantity (named in ``map.quantity``, such as ``sinr_db``). ``zones``
    lists the grid's no-fly zones (:class:`~skyroute.export.zones.Zone`), and
    ``rules`` the floor and ceiling of `rules`, which an export of the
    document keeps (``docs/airspace.md``).

    Through a volume the cells are ``(i, j, k)``, the waypoints carry their
    altitude and the document lists the volume's layers (``height_m`` null).
    """
    sinr = _state_sinr(grid, t.cells)
    altitudes = altitudes_of(grid)
    at = tuple(t.cells.T)
    layers = {"altitudes_m": altitudes.tolist()} if altitudes is not None else {}
    learned = grid.mean is not None and grid.std is not None
    quantity = {"quantity": str(grid.metadata.get("quantity", "sinr_db"))} if learned else {}
    states: dict[str, list] = {}
    if grid.frame is not None:
        lat, lon = grid.frame.to_latlon(t.waypoints_m[:, 0], t.waypoints_m[:, 1])
        states["lat"] = np.atleast_1d(lat).tolist()
        states["lon"] = np.atleast_1d(lon).tolist()
    if t.waypoints_m.shape[1] == 3:
        states["alt_m"] = t.waypoints_m[:, 2].tolist()
    if grid.outage_probability is not None:
        states["outage_probability"] = grid.outage_probability[at].tolist()
    if learned:
        assert grid.mean is not None and grid.std is not None
        states["mean"] = grid.mean[at].tolist()
        states["std"] = grid.std[at].tolist()
    floor_ceiling = rules if rules is not None else FlightRules()
    return {
        "format": FORMAT,
        "map": {
            "source": source,
            "shape": list(grid.shape),
            "resolution_m": grid.resolution_m,
            "origin_m": list(grid.origin_m),
            "threshold_db": grid.threshold_db,
            **layers,
            **quantity,
        },
        "frame": grid.frame.to_dict() if grid.frame is not None else None,
        "height_m": _height_of(grid),
        **t.to_dict(),
        "sinr_db": [None if math.isnan(v) else float(v) for v in sinr],
        "outage": grid.outage[at].tolist(),
        **states,
        "zones": [z.to_dict() for z in zones_of(grid)],
        "rules": {"min_altitude_m": floor_ceiling.min_altitude_m, "max_altitude_m": floor_ceiling.max_altitude_m},
    }


def _height_of(grid: QualityMap | QualityVolume) -> float | None:
    """The map's one flight height, if known; None through a volume."""
    if altitudes_of(grid) is not None:
        return None
    h = grid.metadata.get("height_m")
    return float(h) if isinstance(h, int | float) else None


def read_flight_document(path: str | os.PathLike) -> FlightPlan:
    """Read a plan document written by ``skyroute plan --json``; one sentence on anything else."""
    path = Path(path)
    if not path.is_file():
        raise InvalidInputError(f"{path}: no such flight file.")
    check_file_size(path, MAX_FLIGHT_BYTES, "a flight document", InvalidInputError)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except OSError as err:
        raise InvalidInputError(f"{path}: cannot read the flight ({err.strerror}).") from None
    except DAMAGED:
        raise InvalidInputError(f"{path}: not a JSON flight written by skyroute plan --json.") from None
    try:
        return _plan_of(doc)
    except InvalidInputError as err:
        raise InvalidInputError(f"{path}: {err}") from None
    except DAMAGED:
        raise InvalidInputError(
            f"{path}: not a flight written by skyroute plan --json (damaged or other JSON)."
        ) from None


def _plan_of(doc: Any) -> FlightPlan:
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise ValueError("no format")
    cells = np.array(doc["cells"], dtype=np.int64)
    points = np.array(doc["waypoints_m"], dtype=float)
    n = cells.shape[0]
    if cells.ndim != 2 or cells.shape[1] not in (2, 3) or n == 0 or points.shape != cells.shape:
        raise ValueError("bad cells")
    outage = np.array(doc["outage"], dtype=bool)
    sinr = np.array([np.nan if v is None else float(v) for v in doc["sinr_db"]], dtype=float)
    if outage.shape != (n,) or sinr.shape != (n,) or not np.isfinite(points).all():
        raise ValueError("bad states")
    frame = GeoFrame.from_dict(doc["frame"]) if doc.get("frame") is not None else None
    height = doc.get("height_m")
    inputs = doc["inputs"]
    alpha = math.inf if inputs["alpha"] == "inf" else float(inputs["alpha"])
    zones = tuple(Zone.from_dict(z) for z in doc.get("zones", []))
    rules = doc.get("rules") or {}
    if not isinstance(rules, dict):
        raise ValueError("bad rules")
    floor, ceiling = (optional_number(rules.get(k)) for k in ("min_altitude_m", "max_altitude_m"))
    return FlightPlan(
        cells=cells,
        points_m=points,
        outage=outage,
        sinr_db=sinr,
        resolution_m=float(doc["map"]["resolution_m"]),
        origin_m=(float(doc["map"]["origin_m"][0]), float(doc["map"]["origin_m"][1])),
        frame=frame,
        height_m=None if height is None else float(height),
        speed_mps=float(inputs["speed_mps"]),
        alpha=alpha,
        metrics=dict(doc["metrics"]),
        zones=zones,
        min_altitude_m=floor,
        max_altitude_m=ceiling,
    )


def plan_of(grid: QualityMap | QualityVolume, t: Trajectory, rules: FlightRules | None = None) -> FlightPlan:
    """The :class:`FlightPlan` of a trajectory on its map or volume, with its zones and the floor and ceiling of
    `rules`."""
    return FlightPlan(
        cells=t.cells,
        points_m=t.waypoints_m,
        outage=grid.outage[tuple(t.cells.T)],
        sinr_db=_state_sinr(grid, t.cells),
        resolution_m=grid.resolution_m,
        origin_m=grid.origin_m,
        frame=grid.frame,
        height_m=_height_of(grid),
        speed_mps=t.speed_mps,
        alpha=t.alpha,
        metrics={**t.metrics(), "n_states": t.n_states},
        zones=zones_of(grid),
        min_altitude_m=None if rules is None else rules.min_altitude_m,
        max_altitude_m=None if rules is None else rules.max_altitude_m,
    )


def build_flight(
    plan: FlightPlan, *, qm: QualityMap | None = None, smooth: bool = False, alt_m: float | None = None
) -> Flight:
    """The :class:`Flight` of a plan: its turns, or with `smooth` its pulled string (which needs the map `qm`).

    The pulled string never crosses a blocked cell of `qm` (nor, at
    ``alpha = inf``, an outage cell). Every waypoint, and so every leg
    between the take-off and the landing, lies between the plan's floor and
    ceiling (``min_altitude_m``, ``max_altitude_m``), or the flight is refused.

    Raises
    ------
    InvalidInputError
        No geo frame, no flight height (give `alt_m`), `smooth` without the
        map, or a waypoint below the floor or above the ceiling.
    """
    if plan.frame is None:
        raise InvalidInputError(
            "exporting a flight needs the map's geo frame, and this map has none; give it one (anchor or crs), or "
            "an [area] anchor or crs in the scenario."
        )
    if qm is not None:
        plan = _on_map(plan, qm)
    if plan.cells.shape[1] == 3:
        return _flight_3d(plan, smooth=smooth, alt_m=alt_m)
    alt = plan.height_m if alt_m is None else float(alt_m)
    if alt is None or not (math.isfinite(alt) and alt >= 0):
        raise InvalidInputError(
            "the flight height is unknown (the map came from no radio scenario); give it with alt_m."
            if alt is None
            else f"the flight height must be a number of metres >= 0, got {alt_m!r}."
        )
    check_floor_ceiling(plan, np.array([alt]), "alt_m" if alt_m is not None else "the map's height")
    if smooth:
        if qm is None:
            raise InvalidInputError("smooth needs the map the flight was planned on (qm).")
        blocked = qm.outage.copy() if math.isinf(plan.alpha) else np.zeros(qm.shape, dtype=bool)
        if qm.blocked is not None:
            blocked |= qm.blocked  # no leg cuts through a no-fly zone, a building or given blocked cells
        keep = wp.smooth(qm, plan.cells, blocked)
    else:
        keep = wp.turns(plan.cells)
    points = plan.points_m[keep]
    stretches: list[np.ndarray] = []
    outage_m = 0.0
    if points.shape[0] > 1:
        spacing = plan.resolution_m / 4.0
        if smooth:
            assert qm is not None
            samples = wp.samples_on(qm, points)
            flags = wp.outage_flags(qm, samples)
        else:
            # The turns fly the grid polyline, whose pieces lie in a step's first cell up to its middle and
            # in the next cell after it (the module text of .waypoints): the states' flags are the pieces'.
            samples = wp.sample_polyline(plan.points_m, spacing, plan.resolution_m, plan.origin_m)
            flags = plan.outage[samples.leg + (samples.frac >= 0.5)]
        flat = wp.outage_stretches(points if smooth else plan.points_m, samples, flags)
        stretches = [np.column_stack([s, np.full(s.shape[0], alt)]) for s in flat]
        outage_m = float(samples.length_m[flags].sum())
    return _flight(plan, keep, np.full(keep.size, float(alt)), stretches, outage_m, smooth)


def _flight(plan: FlightPlan, keep: np.ndarray, alt_m: np.ndarray, stretches, outage_m: float, smooth: bool) -> Flight:
    """The :class:`Flight` of the states `keep` of `plan`, flown at `alt_m`."""
    assert plan.frame is not None
    points = plan.points_m[keep]
    arc = np.concatenate(([0.0], np.cumsum(np.sqrt((np.diff(points, axis=0) ** 2).sum(axis=1)))))  # 3-D on a volume
    lat, lon = plan.frame.to_latlon(points[:, 0], points[:, 1])
    zones = flight_zones(plan.zones, plan.frame, points[:, :2])
    return Flight(
        x_m=points[:, 0].copy(),
        y_m=points[:, 1].copy(),
        lat=np.atleast_1d(lat),
        lon=np.atleast_1d(lon),
        alt_m=alt_m,
        sinr_db=plan.sinr_db[keep],
        outage=plan.outage[keep],
        t_s=arc / plan.speed_mps,
        stretches_m=stretches,
        frame=plan.frame,
        speed_mps=plan.speed_mps,
        states=int(plan.cells.shape[0]),
        length_m=float(arc[-1]),
        grid_length_m=_length_m(plan.points_m),
        outage_m=outage_m,
        smoothed=bool(smooth),
        metrics=dict(plan.metrics),
        zones=zones,
    )


def _on_map(plan: FlightPlan, qm: QualityMap) -> FlightPlan:
    """`plan` with the zones of the map `qm` it is exported on; refused if it enters one of `qm`'s blocked cells.

    A plan made before a zone was added (``export --map M --no-fly Z``) may
    cross it: a mission that a geofence would stop is refused, not written.
    """
    if qm.obstacles is None:
        return plan
    if plan.cells.shape[1] == 2 and (plan.cells < np.array(qm.shape)).all():
        hit = qm.obstacles.mask[plan.cells[:, 0], plan.cells[:, 1]]
        if hit.any():
            cell = tuple(int(v) for v in plan.cells[int(np.argmax(hit))])
            labels = qm.obstacles.labels_at(cell)
            raise InvalidInputError(
                f"the flight enters {' and '.join(labels)} at cell {cell}, which no flight may enter; plan it again "
                "on this map."
            )
    known = {z.name for z in plan.zones}
    extra = tuple(z for z in zones_of(qm) if z.name not in known)
    return dataclasses.replace(plan, zones=plan.zones + extra) if extra else plan


def _length_m(points_m: np.ndarray) -> float:
    """Length of a polyline of 2-D or 3-D points, metres (through a volume the climbs count, as the flight's do)."""
    return float(np.sqrt((np.diff(points_m, axis=0) ** 2).sum(axis=1)).sum()) if len(points_m) > 1 else 0.0


def check_floor_ceiling(plan: FlightPlan, alt_m: np.ndarray, given: str) -> None:
    """Refuse a mission with a waypoint (`alt_m`, from `given`) below the plan's floor or above its ceiling.

    The legs between the take-off and the landing join waypoints in straight
    lines, so they keep between the floor and the ceiling when the waypoints do.
    """
    low, high = float(np.min(alt_m)), float(np.max(alt_m))
    floor, ceiling = plan.min_altitude_m, plan.max_altitude_m
    if floor is not None and low < floor:
        raise InvalidInputError(
            f"the mission would fly at {low:g} m ({given}), below the floor of {floor:g} m (min_altitude_m); "
            "every leg between the take-off and the landing keeps at or above it."
        )
    if ceiling is not None and high > ceiling:
        raise InvalidInputError(
            f"the mission would fly at {high:g} m ({given}), above the ceiling of {ceiling:g} m (max_altitude_m); "
            "no leg of it may go higher."
        )


def _flight_3d(plan: FlightPlan, *, smooth: bool, alt_m: float | None) -> Flight:
    """A flight through a volume: its turns in 3-D, each waypoint at its layer's altitude.

    Outage follows the states' half-step rule, as the plan's metrics do: the
    first half of a step is flown in the cell it leaves, the second in the
    cell it enters.
    """
    if alt_m is not None:
        raise InvalidInputError("a flight through a volume carries its altitudes; alt_m applies to one height.")
    if smooth:
        raise InvalidInputError("smooth shapes flights of one height; a flight through a volume keeps its turns.")
    if not (plan.points_m[:, 2] >= 0).all():
        raise InvalidInputError("the flight's altitudes must be >= 0 m above the take-off point.")
    check_floor_ceiling(plan, plan.points_m[:, 2], "the volume's layers it flies")
    keep = wp.turns(plan.cells)
    pts = plan.points_m
    stretches: list[np.ndarray] = []
    outage_m = 0.0
    run: list[np.ndarray] = []
    for a in range(pts.shape[0] - 1):
        mid = 0.5 * (pts[a] + pts[a + 1])
        for (p, q), flag in (((pts[a], mid), plan.outage[a]), ((mid, pts[a + 1]), plan.outage[a + 1])):
            if flag:
                outage_m += float(np.sqrt(((q - p) ** 2).sum()))
                run = [*run, q] if run else [p, q]
            elif run:
                stretches.append(np.array(run))
                run = []
    if run:
        stretches.append(np.array(run))
    return _flight(plan, keep, plan.points_m[keep, 2].copy(), stretches, outage_m, False)
