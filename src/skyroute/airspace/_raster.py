"""Zones onto a map or a volume: the cells each zone touches, between its floor and its ceiling, blocked.

The rule (``docs/airspace.md``, "Zones from files"): a cell is blocked when
its closed square (edges included) meets the zone's closed area (its
boundary included), so that a zone thinner than a cell still blocks every
cell it crosses, and a zone's edge on a cell line blocks the cells on both
sides. A circle is tested exactly (the distance from its centre to the
cell's square is at most its radius); a polygon is projected into the map
frame (its edges first cut into pieces of at most 5e-4 degrees, so that an
edge that is straight in lon/lat, as RFC 7946 reads it, stays within
micrometres of the projected one) and tested with shapely.

On a volume, layer ``k`` at altitude ``z`` is blocked where
``lower_m <= z <= upper_m`` (metres above the ground; no floor, no ceiling:
unbounded). A map made at a height (``metadata["height_m"]``) is a layer at
that height; a map without one takes every zone whole, and the report says so.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from .._text import plural
from ..errors import InvalidInputError
from ..obstacles import Obstacle, Obstacles
from ._zones import Airspace, Zone, _shapely

__all__ = ["AirspaceReport", "Placement", "apply", "disc_cells", "shape_cells"]

#: Longest piece, in degrees, of a zone's edge before it is projected into the map frame.
_EDGE_DEG = 5e-4


@dataclass(frozen=True)
class Placement:
    """What one zone blocks on a grid.

    Attributes
    ----------
    name : str
    cells : int
        Cells blocked (over every layer, on a volume).
    ground_cells : int
        Cells ``(i, j)`` blocked at one height or more.
    heights_m : tuple of float or None
        The altitudes blocked: the volume's layers, the map's height; None
        on a map of no height (the zone is applied whole).
    limits : str
        The zone's floor and ceiling as its file gives them.
    """

    name: str
    cells: int
    ground_cells: int
    heights_m: tuple[float, ...] | None
    limits: str

    def line(self) -> str:
        """One line: "the no-fly zone 'helipad' blocks 1,234 cells (at 60 m; up to 120 m AGL)"."""
        if self.heights_m is None:
            where = "applied whole"
        elif len(self.heights_m) == 1:
            where = f"at {self.heights_m[0]:g} m"
        else:
            where = f"on {plural(len(self.heights_m), 'layer')}, {self.heights_m[0]:g} to {self.heights_m[-1]:g} m"
        many = self.heights_m is not None and len(self.heights_m) > 1
        ground = f", {plural(self.ground_cells, 'ground cell')}" if many else ""
        return f"the no-fly zone {self.name!r} blocks {plural(self.cells, 'cell')}{ground} ({where}; {self.limits})"


@dataclass(frozen=True)
class AirspaceReport:
    """What :func:`apply` did: each zone placed, the zones that block nothing, and what else it must say.

    Attributes
    ----------
    placed : tuple of Placement
        The zones that block cells, in order.
    warnings : tuple of str
        The zones that block nothing (outside the map, or above or below its heights).
    notes : tuple of str
        What the caller must know: a map of no height took every zone whole, a polygon was repaired.
    """

    placed: tuple[Placement, ...]
    warnings: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    @property
    def cells(self) -> int:
        return sum(p.cells for p in self.placed)

    def lines(self) -> list[str]:
        """Every line a command prints: the placements, then the notes, then the warnings."""
        return [p.line() for p in self.placed] + list(self.notes) + [f"warning: {w}" for w in self.warnings]


def apply(grid, airspace: Airspace, *, ground_amsl_m: float | None = None):
    """`grid` (a map or a volume) with the cells of each zone of `airspace` blocked, and the report of it.

    Parameters
    ----------
    grid : QualityMap or QualityVolume
        It needs a geo frame (``grid.frame``).
    airspace : Airspace
        The zones (:func:`skyroute.airspace.read`).
    ground_amsl_m : float, optional
        The ground's elevation above mean sea level, metres: AMSL limits are
        refused without it.

    Returns
    -------
    grid, AirspaceReport
        The grid with one :class:`~skyroute.obstacles.Obstacle` (kind
        ``"zone"``) added a zone that blocks a cell, and what was done.

    Raises
    ------
    InvalidInputError
        No geo frame; an AMSL limit without `ground_amsl_m`; a ceiling below
        a floor once both are above the ground.
    """
    from ..qmap import require_frame
    from ..volume import QualityVolume

    frame = require_frame(grid.frame, "placing no-fly zones on a map")
    if ground_amsl_m is not None and not math.isfinite(float(ground_amsl_m)):
        raise InvalidInputError(f"ground_amsl_m must be a finite number of metres, got {ground_amsl_m!r}.")
    limits = [zone.limits_agl(ground_amsl_m) for zone in airspace]  # every refusal before any work
    if isinstance(grid, QualityVolume):
        heights: np.ndarray | None = np.asarray(grid.altitudes_m, dtype=float)
    else:
        height = grid.metadata.get("height_m")
        heights = None if height is None else np.array([float(height)])
    items: list[Obstacle] = []
    placed: list[Placement] = []
    warnings: list[str] = []
    for zone, (lo, hi) in zip(airspace, limits, strict=True):
        ground = _footprint(grid, frame, zone)
        if not ground.any():
            warnings.append(
                f"the no-fly zone {zone.name!r} ({zone.source}) lies entirely outside the map; it blocks nothing."
            )
            continue
        at = None if heights is None else (heights >= lo) & (heights <= hi)
        if heights is not None and at is not None and not at.any():
            said = ", ".join(f"{h:g}" for h in heights)
            warnings.append(
                f"the no-fly zone {zone.name!r} ({zone.limits_text()}) lies above or below the map's "
                f"{'layers' if isinstance(grid, QualityVolume) else 'height'} ({said} m); it blocks nothing."
            )
            continue
        cells = ground if grid.outage.ndim == 2 or at is None else ground[:, :, None] & at[None, None, :]
        items.append(Obstacle.from_mask(cells, zone.name, "zone", _info(grid, frame, zone, lo, hi)))
        kept = None if heights is None or at is None else tuple(float(h) for h in heights[at])
        placed.append(Placement(zone.name, int(cells.sum()), int(ground.sum()), kept, zone.limits_text()))
    held = {ob.name for ob in grid.obstacles.items} if grid.obstacles is not None else set()
    names = [p.name for p in placed]
    for name in dict.fromkeys(names):
        if name in held or names.count(name) > 1:
            warnings.append(f"the map holds more than one obstacle named {name!r}; a message naming it may mean any.")
    notes = list(airspace.notes)
    if heights is None and placed:
        notes.insert(
            0,
            "the map has no height (metadata height_m), so each zone is applied whole, whatever its floor and ceiling.",
        )
    if items:
        grid = grid.with_blocked(Obstacles.of(grid.shape, items))
    return grid, AirspaceReport(tuple(placed), tuple(warnings), tuple(notes))


def _info(grid, frame, zone: Zone, lo: float, hi: float) -> dict:
    """The facts an obstacle keeps of its zone (the convention of ``skyroute.obstacles``), JSON-ready."""
    shapely = _shapely()
    circle = None
    if zone.circle is not None:
        lat, lon, radius = zone.circle
        circle = {"lat": lat, "lon": lon, "radius_m": radius}
        area = math.pi * radius**2
    else:
        area = float(_in_frame(frame, zone.geometry).area)
    return {
        "geometry": json.loads(shapely.to_geojson(zone.geometry)),
        "circle": circle,
        "lower_m": None if math.isinf(lo) else lo,
        "upper_m": None if math.isinf(hi) else hi,
        "limits": zone.limits_text(),
        "reason": zone.reason,
        "source": zone.source,
        "area_m2": area,
    }


def _in_frame(frame, geometry):
    """`geometry` (WGS 84 lon/lat) in the map frame's metres, its edges cut short first."""
    shapely = _shapely()

    def project(lonlat: np.ndarray) -> np.ndarray:
        x, y = frame.from_latlon(lonlat[:, 1], lonlat[:, 0])
        return np.column_stack([x, y])

    return shapely.transform(shapely.segmentize(geometry, _EDGE_DEG), project)


def _window(grid, bounds: tuple[float, float, float, float]) -> tuple[int, int, int, int] | None:
    """The cell ranges ``i0, i1, j0, j1`` (inclusive) whose closed squares may meet `bounds` (x0, y0, x1, y1)."""
    n, m = grid.shape[:2]
    r = grid.resolution_m
    x0, y0 = grid.origin_m
    i0 = max(math.floor((bounds[0] - x0) / r) - 1, 0)
    i1 = min(math.floor((bounds[2] - x0) / r), n - 1)
    j0 = max(math.floor((bounds[1] - y0) / r) - 1, 0)
    j1 = min(math.floor((bounds[3] - y0) / r), m - 1)
    return None if i0 > i1 or j0 > j1 else (i0, i1, j0, j1)


def _footprint(grid, frame, zone: Zone) -> np.ndarray:
    """The cells ``(i, j)`` whose closed squares meet the zone's closed area."""
    if zone.circle is not None:
        lat, lon, radius = zone.circle
        cx, cy = (float(v) for v in frame.from_latlon(lat, lon))
        return disc_cells(grid, cx, cy, radius)
    return shape_cells(grid, _in_frame(frame, zone.geometry))


def disc_cells(grid, cx: float, cy: float, radius_m: float) -> np.ndarray:
    """The cells of `grid` whose closed squares meet the closed disc of `radius_m` at ``(cx, cy)`` (map frame, m)."""
    out = np.zeros(grid.shape[:2], dtype=bool)
    win = _window(grid, (cx - radius_m, cy - radius_m, cx + radius_m, cy + radius_m))
    if win is None:
        return out
    i0, i1, j0, j1 = win
    r = grid.resolution_m
    x0, y0 = grid.origin_m
    xa = x0 + np.arange(i0, i1 + 1) * r  # each cell's lower edge; its upper is one side on
    ya = y0 + np.arange(j0, j1 + 1) * r
    dx = np.maximum(np.maximum(xa - cx, cx - (xa + r)), 0.0)  # from the centre to the nearest point of the square
    dy = np.maximum(np.maximum(ya - cy, cy - (ya + r)), 0.0)
    out[i0 : i1 + 1, j0 : j1 + 1] = dx[:, None] ** 2 + dy[None, :] ** 2 <= radius_m**2
    return out


def shape_cells(grid, shape) -> np.ndarray:
    """The cells of `grid` whose closed squares meet the closed polygonal `shape` (map frame, m)."""
    shapely = _shapely()
    out = np.zeros(grid.shape[:2], dtype=bool)
    win = _window(grid, shape.bounds)
    if win is None:
        return out
    i0, i1, j0, j1 = win
    r = grid.resolution_m
    x0, y0 = grid.origin_m
    shapely.prepare(shape)
    ii, jj = np.meshgrid(np.arange(i0, i1 + 1), np.arange(j0, j1 + 1), indexing="ij")
    # A cell whose centre is inside is blocked; the others only where the boundary passes through their square:
    # those within the box of a piece of the boundary (pieces of at most two cells) are tested exactly.
    inside = shapely.contains_xy(shape, x0 + (ii + 0.5) * r, y0 + (jj + 0.5) * r)
    near = np.zeros_like(inside)
    for ring in shapely.get_parts(shapely.segmentize(shape.boundary, 2.0 * r)):
        xy = shapely.get_coordinates(ring)
        lo, hi = np.minimum(xy[:-1], xy[1:]), np.maximum(xy[:-1], xy[1:])
        ia = np.floor((lo[:, 0] - x0) / r).astype(np.int64) - 1 - i0
        ib = np.floor((hi[:, 0] - x0) / r).astype(np.int64) - i0
        ja = np.floor((lo[:, 1] - y0) / r).astype(np.int64) - 1 - j0
        jb = np.floor((hi[:, 1] - y0) / r).astype(np.int64) - j0
        for a, b, c, d in zip(ia, ib, ja, jb, strict=True):
            near[max(a, 0) : max(b + 1, 0), max(c, 0) : max(d + 1, 0)] = True
    test = near & ~inside
    boxes = shapely.box(x0 + ii[test] * r, y0 + jj[test] * r, x0 + (ii[test] + 1) * r, y0 + (jj[test] + 1) * r)
    inside[test] = shapely.intersects(shape, boxes)
    out[i0 : i1 + 1, j0 : j1 + 1] = inside
    return out
