"""Buildings: boxes, a seeded ITU-R P.1410 city, the exact segment test of line of sight, and the cells they block.

A building is a box ``[x0, x1] x [y0, y1] x [0, h]`` in metres of the map
frame (:class:`Buildings`, one row ``x0, y0, x1, y1, height_m`` each). A link
is in line of sight when the straight 3-D segment from the BS antenna to the
UAV passes through no box (``los = "buildings"`` in a scenario); the test
(`segment_blocked`) is the slab method, exact: it clips the segment's
parameter interval to each pair of faces in turn.

The P.1410 city (:func:`p1410_city`) follows the statistical model of
ITU-R P.1410 (alpha: the share of the area built on, beta: buildings per
km^2, gamma: the scale of the Rayleigh distribution of heights) in one of two
layouts. ``"clusters"`` is the SNARM city as Zeng et al. describe it (IEEE
TWC 2021, Section VI): square buildings of side ``sqrt(alpha / beta)`` on a
square lattice in each of ``clusters x clusters`` square clusters separated
by roads, the first clusters holding one building fewer when the count does
not divide. ``"lattice"`` is the SKYMAP benchmark's city as its code (2025)
places it: with ``n = beta x area``, ``floor(sqrt(n))`` buildings a side at
the pitch ``side / sqrt(n)`` (so a strip by the far x and y edges stays
empty when n is not a square), each centre jittered by ``U(-3, 3)`` m along x
and y and each side ``sqrt(alpha / beta) x U(0.8, 1.2)``, the two apart.
Heights are Rayleigh-distributed and clipped in both.

A height raster (``height[a, b]``, metres, pixel ``(a, b)`` covering
``[a r, (a + 1) r) x [b r, (b + 1) r)``) is the other form of a city:
:func:`rasterise` writes one from buildings, :func:`raster_boxes` turns one
back into boxes (runs of equal height merged), and :func:`raster_height_at`
reads it at points.

The same buildings block the cells a flight may not enter
(:func:`blocked_cells`, ``docs/airspace.md``): a cell, taken at its centre
``(x, y)`` and its layer's altitude ``z``, is blocked when ``(x, y)`` lies
within ``wall_clearance_m`` horizontally of a building's footprint (on it,
or at most that far from its edge) and ``z < roof + roof_clearance_m``.
"""

from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .._atomic import write_text
from .._checks import check_cost
from .._damage import DAMAGED
from .._memory import check_file_size, read_csv_rows
from ..config import MAX_SITES_BYTES
from ..errors import InvalidInputError, ScenarioError
from ..obstacles import Obstacle
from ..rules import ROOF_CLEARANCE_M, WALL_CLEARANCE_M
from ._renamed import warn_renamed

__all__ = [
    "Buildings", "CitySpec", "p1410_city", "lattice_boxes", "rasterise", "raster_boxes", "raster_height_at",
    "read_buildings", "segment_blocked", "line_of_sight", "blocked_cells", "COLUMNS",
]  # fmt: skip

#: The P.1410 city's layouts (see the module's text).
CITY_LAYOUTS = ("clusters", "lattice")

#: Columns of a buildings CSV file.
COLUMNS = ("x0_m", "y0_m", "x1_m", "y1_m", "height_m")


class BuildingTables(NamedTuple):
    """The arrays of :class:`Buildings` as the compiled LOS test reads them, passed as one argument."""

    boxes: np.ndarray
    poly_xy: np.ndarray
    poly_start: np.ndarray
    poly_h: np.ndarray
    grid: np.ndarray
    grid_items: np.ndarray


@dataclass(frozen=True, eq=False)
class Buildings:
    """Buildings standing on the ground: axis-aligned boxes, and prisms over polygon footprints.

    ``boxes[b] = (x0, y0, x1, y1, height_m)``. Footprint k is the simple
    polygon ``poly_xy[poly_start[k]:poly_start[k + 1]]`` (its outer ring,
    vertices in order, not closed), of height ``poly_h[k]``.
    """

    boxes: np.ndarray
    poly_xy: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    poly_start: np.ndarray = field(default_factory=lambda: np.zeros(1, dtype=np.int64))
    poly_h: np.ndarray = field(default_factory=lambda: np.zeros(0))
    grid: np.ndarray = field(init=False, repr=False)  # the boxes' spatial index (:func:`box_grid`)
    grid_items: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        b = np.asarray(self.boxes, dtype=np.float64).reshape(-1, 5)
        if not np.isfinite(b).all():
            raise ScenarioError("building coordinates and heights must be finite numbers.")
        if ((b[:, 2] <= b[:, 0]) | (b[:, 3] <= b[:, 1])).any():
            raise ScenarioError("a building needs x1 > x0 and y1 > y0.")
        xy = np.ascontiguousarray(np.asarray(self.poly_xy, dtype=np.float64).reshape(-1, 2))
        start = np.ascontiguousarray(np.asarray(self.poly_start, dtype=np.int64).ravel())
        h = np.ascontiguousarray(np.asarray(self.poly_h, dtype=np.float64).ravel())
        if start.size != h.size + 1 or start[0] != 0 or start[-1] != xy.shape[0] or (np.diff(start) < 3).any():
            raise ScenarioError("a building footprint needs at least 3 vertices.")
        if not (np.isfinite(xy).all() and np.isfinite(h).all()):
            raise ScenarioError("building coordinates and heights must be finite numbers.")
        if (b[:, 4] < 0).any() or (h < 0).any():
            raise ScenarioError("building heights must be >= 0 m.")
        object.__setattr__(self, "boxes", np.ascontiguousarray(b))
        object.__setattr__(self, "poly_xy", xy)
        object.__setattr__(self, "poly_start", start)
        object.__setattr__(self, "poly_h", h)
        grid, items = box_grid(b)
        object.__setattr__(self, "grid", grid)
        object.__setattr__(self, "grid_items", items)

    def __len__(self) -> int:
        return int(self.boxes.shape[0] + self.poly_h.size)

    def __repr__(self) -> str:
        return f"Buildings({self.boxes.shape[0]} boxes, {self.poly_h.size} footprints)"

    @property
    def tables(self) -> BuildingTables:
        """What the kernels read, as one bundle: boxes, footprint vertices, their starts, heights, the boxes' grid."""
        return BuildingTables(self.boxes, self.poly_xy, self.poly_start, self.poly_h, self.grid, self.grid_items)

    def line_of_sight(self, a_m, b_m) -> np.ndarray:
        """Per pair of points (rows of `a_m`, `b_m`, ``(K, 3)`` metres): whether the segment clears all buildings."""
        return line_of_sight(self, a_m, b_m)

    def obstacle(
        self, x_m, y_m, altitude_m, *, roof_clearance_m: float = ROOF_CLEARANCE_M,
        wall_clearance_m: float = WALL_CLEARANCE_M,
    ) -> Obstacle:  # fmt: skip
        """The cells these buildings block (:func:`blocked_cells`) as one obstacle named "buildings"."""
        roof, wall = check_clearances(roof_clearance_m, wall_clearance_m)
        mask = blocked_cells(self, x_m, y_m, altitude_m, roof_clearance_m=roof, wall_clearance_m=wall)
        return Obstacle.from_mask(mask, "buildings", "building", {"roof_clearance_m": roof, "wall_clearance_m": wall})

    def block(self, grid, *, roof_clearance_m: float = ROOF_CLEARANCE_M, wall_clearance_m: float = WALL_CLEARANCE_M):
        """`grid` (a QualityMap made at a height, or a QualityVolume) with the cells these buildings block.

        The buildings are in metres of the grid's frame; a map's altitude is
        its ``metadata["height_m"]`` (a map of a radio map has it).

        Examples
        --------
        >>> import numpy as np
        >>> from skyroute import QualityVolume
        >>> qv = QualityVolume.from_outage(np.zeros((6, 4, 2), bool), 10.0, [20.0, 60.0])
        >>> tower = Buildings(np.array([[20.0, 10.0, 30.0, 20.0, 50.0]]))  # 10 m x 10 m, 50 m tall
        >>> blocked = tower.block(qv, wall_clearance_m=0.0).blocked
        >>> np.argwhere(blocked).tolist()  # the cell under it, up to 50 + 3 m: the layer at 20 m, not the one at 60 m
        [[2, 1, 0]]
        """
        n, m = grid.shape[:2]
        x = grid.origin_m[0] + (np.arange(n) + 0.5) * grid.resolution_m
        y = grid.origin_m[1] + (np.arange(m) + 0.5) * grid.resolution_m
        if len(grid.shape) == 3:
            altitude = grid.altitudes_m
        elif "height_m" in grid.metadata:
            altitude = float(grid.metadata["height_m"])
        else:
            raise InvalidInputError(
                "the map has no height (metadata height_m), so its cells cannot be told from the buildings' roofs; "
                "give a map of a radio map or a volume."
            )
        ob = self.obstacle(x, y, altitude, roof_clearance_m=roof_clearance_m, wall_clearance_m=wall_clearance_m)
        return grid.with_blocked(ob)

    def save(self, path: str | os.PathLike) -> None:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(COLUMNS)
        for row in self.boxes:
            w.writerow([f"{v:.3f}" for v in row])
        write_text(path, buf.getvalue())

    def roof_at(self, x_m, y_m) -> np.ndarray:
        """The height of the roof over each point (``x_m``, ``y_m`` of one shape), m; 0 where none stands.

        A box holds its lower edges and not its upper ones (``x0 <= x < x1``),
        as a raster's pixel does, so that a city and its raster agree.

        Examples
        --------
        >>> Buildings(np.array([[0.0, 0.0, 10.0, 10.0, 20.0]])).roof_at([5.0, 10.0], [0.0, 5.0]).tolist()
        [20.0, 0.0]
        """
        x = np.asarray(x_m, dtype=np.float64)
        y = np.asarray(y_m, dtype=np.float64)
        out = np.zeros(np.broadcast(x, y).shape)
        for x0, y0, x1, y1, h in self.boxes:
            inside = (x >= x0) & (x < x1) & (y >= y0) & (y < y1)
            out = np.where(inside, np.maximum(out, h), out)
        flat_x, flat_y = np.broadcast_to(x, out.shape).ravel(), np.broadcast_to(y, out.shape).ravel()
        flat = out.ravel()
        for k, h in enumerate(self.poly_h):
            a, b = int(self.poly_start[k]), int(self.poly_start[k + 1])
            for p in range(flat.size):
                if _inside(self.poly_xy, a, b, flat_x[p], flat_y[p]):
                    flat[p] = max(flat[p], h)
        return flat.reshape(out.shape)

    @property
    def coverage(self) -> float:
        """The built-on area, m^2."""
        b = self.boxes
        area = float(((b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])).sum())
        for k in range(self.poly_h.size):
            x, y = self.poly_xy[self.poly_start[k] : self.poly_start[k + 1]].T
            area += 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))
        return area


@dataclass(frozen=True)
class CitySpec:
    """The parameters of a P.1410 city (see the module's text), as a scenario's [buildings] section states them.

    `built_fraction`, `beta_per_km2` and `gamma_m` are P.1410's alpha, beta
    and gamma; heights are clipped to ``[min_height_m, max_height_m]``;
    `clusters` and `road_m` shape the ``"clusters"`` layout, `jitter_m` and
    `size_spread` the ``"lattice"`` one; with `raster_m` each box's sides
    move down to the edges of pixels of that size over ``[0, side_m]^2``
    (the city as its height raster holds it, :func:`rasterise`).
    """

    side_m: float = 2000.0
    built_fraction: float = 0.3
    beta_per_km2: float = 300.0
    gamma_m: float = 50.0
    min_height_m: float = 0.0
    max_height_m: float = 90.0
    layout: str = "clusters"
    clusters: int = 3
    road_m: float = 20.0
    jitter_m: float = 3.0
    size_spread: float = 0.2
    raster_m: float | None = None


_SPEC_KEYS = frozenset(CitySpec.__dataclass_fields__)


def p1410_city(spec: CitySpec | None = None, *, seed: int = 0, alpha: float | None = None, **keys) -> Buildings:
    """A seeded P.1410 city over ``[0, side_m]^2`` (see the module's text).

    `spec` holds the parameters (:class:`CitySpec`, its defaults without
    one); any of its fields may be given as a keyword instead, over it.
    ``alpha=`` is the old name of ``built_fraction=`` (a warning).

    With the defaults: 1200 buildings of side 31.6 m, 3 x 3 clusters of
    653.3 m, a 12 x 12 lattice at 53.64 m in each, the first six clusters
    with 133 buildings and the last three with 134.

    Examples
    --------
    >>> city = p1410_city(seed=1)
    >>> len(city), round(float(city.boxes[0, 2] - city.boxes[0, 0]), 2), float(city.boxes[:, 4].max()) <= 90.0
    (1200, 31.62, True)
    >>> skymap = p1410_city(side_m=600.0, beta_per_km2=500.0, gamma_m=15.0, layout="lattice", raster_m=2.0)
    >>> len(skymap), bool((skymap.boxes[:, :4] % 2.0 == 0.0).all())
    (169, True)
    """
    if alpha is not None:
        warn_renamed("p1410_city(alpha=...)", "built_fraction=...")
        keys["built_fraction"] = alpha
    unknown = sorted(set(keys) - _SPEC_KEYS)
    if unknown:
        raise ScenarioError(f"p1410_city has no parameter {unknown[0]!r}; its parameters are: {', '.join(_SPEC_KEYS)}.")
    sp = replace(spec or CitySpec(), **keys)
    if sp.layout not in CITY_LAYOUTS:
        raise ScenarioError(f"unknown city layout {sp.layout!r}; the layouts are: {', '.join(CITY_LAYOUTS)}.")
    if sp.layout == "lattice":
        return Buildings(_on_raster(lattice_boxes(np.random.default_rng(seed), sp), sp.raster_m, sp.side_m))
    area_km2 = (sp.side_m / 1000.0) ** 2
    n = int(round(sp.beta_per_km2 * area_km2))
    side = 1000.0 * math.sqrt(sp.built_fraction * area_km2 / n)
    clusters = sp.clusters
    n_clusters = clusters * clusters
    per = math.ceil(n / n_clusters)
    counts = [per] * n_clusters
    for k in range(per * n_clusters - n):  # the first clusters hold one fewer
        counts[k] -= 1
    size = (sp.side_m - (clusters - 1) * sp.road_m) / clusters
    centres = np.arange(clusters) * (size + sp.road_m) + size / 2
    heights = np.clip(np.random.default_rng(seed).rayleigh(sp.gamma_m, n), sp.min_height_m, sp.max_height_m)
    boxes: list[tuple[float, ...]] = []
    for ci in range(clusters):
        for cj in range(clusters):
            count = counts[ci * clusters + cj]
            per_row = math.ceil(math.sqrt(count))
            offsets = np.linspace(-(size - 2 * side) / 2, (size - 2 * side) / 2, per_row)
            for k in range(count):  # row-major: x along a row, then the next y
                x, y = centres[ci] + offsets[k % per_row], centres[cj] + offsets[k // per_row]
                boxes.append((x - side / 2, y - side / 2, x + side / 2, y + side / 2, heights[len(boxes)]))
    return Buildings(_on_raster(np.array(boxes).reshape(-1, 5), sp.raster_m, sp.side_m))


def lattice_boxes(rng: np.random.Generator, spec: CitySpec) -> np.ndarray:
    """The boxes of the lattice layout (the module's text), ``(B, 5)``, drawn from `rng`; `spec`'s raster aside.

    With ``n = round(beta x area)``: ``k = floor(sqrt(n))`` buildings a side
    at the pitch ``side_m / sqrt(n)``, building (i, j) centred at ``((i +
    1/2) pitch, (j + 1/2) pitch)`` plus ``U(-jitter_m, jitter_m)`` on each
    axis, sides ``sqrt(alpha / beta) x U(1 - size_spread, 1 + size_spread)``
    apart, height ``Rayleigh(gamma_m)`` clipped to ``[min_height_m,
    max_height_m]``. Each building draws x, y, its two sides and its height in
    that order, i (along x) outer and j inner: the SKYMAP code's order, so
    that one generator gives its city.

    Examples
    --------
    >>> b = lattice_boxes(np.random.default_rng(0), CitySpec(side_m=600.0, beta_per_km2=500.0, layout="lattice"))
    >>> b.shape, round(600.0 / math.sqrt(180), 2)  # 13 x 13 at a 44.72 m pitch
    ((169, 5), 44.72)
    """
    area_km2 = (spec.side_m / 1000.0) ** 2
    n = int(round(spec.beta_per_km2 * area_km2))
    k = math.isqrt(n)
    pitch = spec.side_m / math.sqrt(n)
    width = 1000.0 * math.sqrt(spec.built_fraction / spec.beta_per_km2)
    lo, hi = 1.0 - spec.size_spread, 1.0 + spec.size_spread
    out = np.empty((k * k, 5))
    for i in range(k):
        for j in range(k):
            cx = (i + 0.5) * pitch + rng.uniform(-spec.jitter_m, spec.jitter_m)
            cy = (j + 0.5) * pitch + rng.uniform(-spec.jitter_m, spec.jitter_m)
            wx = width * rng.uniform(lo, hi)
            wy = width * rng.uniform(lo, hi)
            h = min(max(float(rng.rayleigh(spec.gamma_m)), spec.min_height_m), spec.max_height_m)
            out[i * k + j] = (cx - wx / 2, cy - wy / 2, cx + wx / 2, cy + wy / 2, h)
    return out


def _on_raster(boxes: np.ndarray, raster_m: float | None, side_m: float) -> np.ndarray:
    """`boxes` with their sides moved down to multiples of `raster_m`, cut to ``[0, side_m]``; empty ones dropped."""
    if raster_m is None:
        return boxes
    r = float(raster_m)
    out = boxes.copy()
    edge = math.floor(side_m / r + 1e-9) * r
    out[:, :4] = np.clip(np.floor(out[:, :4] / r) * r, 0.0, edge)
    keep = (out[:, 2] > out[:, 0]) & (out[:, 3] > out[:, 1])
    return out[keep]


def rasterise(buildings: Buildings, resolution_m: float, shape: tuple[int, int]) -> np.ndarray:
    """The buildings' height raster, ``shape`` pixels of `resolution_m` from the origin, m (0: ground).

    A pixel takes the height of the tallest building over its centre
    (a box holding its lower edges, as :meth:`Buildings.roof_at`).

    Examples
    --------
    >>> b = Buildings(np.array([[2.0, 0.0, 6.0, 2.0, 9.0]]))
    >>> rasterise(b, 2.0, (4, 2)).tolist()
    [[0.0, 0.0], [9.0, 0.0], [9.0, 0.0], [0.0, 0.0]]
    """
    r = float(resolution_m)
    if not (math.isfinite(r) and r > 0):
        raise InvalidInputError(f"a raster's resolution must be a positive number of metres, got {resolution_m!r}.")
    nx, ny = int(shape[0]), int(shape[1])
    out = np.zeros((nx, ny))
    for x0, y0, x1, y1, h in buildings.boxes:
        # Pixel a's centre (a + 1/2) r lies in [x0, x1) for a from ceil(x0 / r - 1/2) to ceil(x1 / r - 1/2) - 1.
        a0, a1 = (min(max(math.ceil(v / r - 0.5), 0), nx) for v in (x0, x1))
        b0, b1 = (min(max(math.ceil(v / r - 0.5), 0), ny) for v in (y0, y1))
        if a0 < a1 and b0 < b1:
            np.maximum(out[a0:a1, b0:b1], h, out=out[a0:a1, b0:b1])
    if buildings.poly_h.size:
        centres_x, centres_y = (np.arange(nx) + 0.5) * r, (np.arange(ny) + 0.5) * r
        gx, gy = np.meshgrid(centres_x, centres_y, indexing="ij")
        only = Buildings(np.zeros((0, 5)), buildings.poly_xy, buildings.poly_start, buildings.poly_h)
        out = np.maximum(out, only.roof_at(gx, gy))
    return out


def raster_boxes(height_m, resolution_m: float) -> Buildings:
    """The boxes of a height raster (pixel ``(a, b)`` over ``[a r, (a + 1) r) x [b r, (b + 1) r)``; 0: ground).

    Runs of pixels of one height along y become strips, and equal strips in
    consecutive rows along x one box, so that a rectangle of one height is
    one box and the raster's buildings keep their count.

    Raises
    ------
    InvalidInputError
        A raster that is not 2-D, holds a value that is not a finite number
        >= 0, or a resolution that is not positive.

    Examples
    --------
    >>> h = np.array([[0.0, 5.0, 5.0], [0.0, 5.0, 5.0], [7.0, 0.0, 0.0]])
    >>> raster_boxes(h, 2.0).boxes.tolist()
    [[0.0, 2.0, 4.0, 6.0, 5.0], [4.0, 0.0, 6.0, 2.0, 7.0]]
    """
    h = np.asarray(height_m, dtype=np.float64)
    r = float(resolution_m)
    if h.ndim != 2:
        raise InvalidInputError(f"a height raster is a 2-D array, not one of shape {h.shape}.")
    if not (np.isfinite(h).all() and (h >= 0).all()):
        raise InvalidInputError("a height raster holds finite heights >= 0 m only (0: the ground).")
    if not (math.isfinite(r) and r > 0):
        raise InvalidInputError(f"a raster's resolution must be a positive number of metres, got {resolution_m!r}.")
    boxes: list[tuple[float, ...]] = []
    open_: dict[tuple[int, int, float], int] = {}  # a strip (b0, b1, height) -> the row along x it starts at
    for a in range(h.shape[0] + 1):
        strips: set[tuple[int, int, float]] = set()
        if a < h.shape[0]:
            row = h[a]
            change = np.flatnonzero(np.diff(row)) + 1
            starts = np.concatenate(([0], change))
            stops = np.concatenate((change, [row.size]))
            strips = {(int(b0), int(b1), float(row[b0])) for b0, b1 in zip(starts, stops, strict=True) if row[b0] > 0}
        for key in sorted(set(open_) - strips):
            b0, b1, height = key
            boxes.append((open_.pop(key) * r, b0 * r, a * r, b1 * r, height))
        for key in strips:
            open_.setdefault(key, a)
    order = sorted(boxes)
    return Buildings(np.array(order).reshape(-1, 5))


def raster_height_at(height_m: np.ndarray, resolution_m: float, x_m, y_m) -> np.ndarray:
    """The raster's height at points (the pixel holding each; 0 outside the raster), m.

    Examples
    --------
    >>> raster_height_at(np.array([[0.0, 4.0]]), 2.0, [1.0, 1.0, 5.0], [2.0, 1.9, 2.0]).tolist()
    [4.0, 0.0, 0.0]
    """
    h = np.asarray(height_m, dtype=np.float64)
    ia = np.floor(np.asarray(x_m, dtype=np.float64) / resolution_m).astype(np.int64)
    ib = np.floor(np.asarray(y_m, dtype=np.float64) / resolution_m).astype(np.int64)
    inside = (ia >= 0) & (ia < h.shape[0]) & (ib >= 0) & (ib < h.shape[1])
    return np.where(inside, h[np.clip(ia, 0, h.shape[0] - 1), np.clip(ib, 0, h.shape[1] - 1)], 0.0)


def read_buildings(path: str | os.PathLike, frame=None) -> Buildings:
    """Read buildings: a CSV of boxes (``x0_m, y0_m, x1_m, y1_m, height_m``, metres of the map frame), or GeoJSON.

    A GeoJSON file (``.geojson`` / ``.json``, RFC 7946: WGS84 lon/lat) holds
    Polygon or MultiPolygon features, each with a ``height_m`` (or ``height``)
    property in metres; their outer rings become footprints, in the map frame
    through `frame` (:class:`~skyroute.geo.GeoFrame`, required). Holes are
    not kept: a courtyard counts as built.
    """
    p = Path(path)
    if p.suffix.lower() in (".geojson", ".json"):
        return _read_geojson(p, frame)
    rows = read_csv_rows(p, MAX_SITES_BYTES, "a buildings CSV", ScenarioError)
    if not rows or any(c not in rows[0] for c in COLUMNS):
        raise ScenarioError(f"{p}: a buildings CSV needs the columns {', '.join(COLUMNS)} and one row a building.")
    values = []
    for n, row in enumerate(rows, start=2):
        try:
            values.append([float(row[c]) for c in COLUMNS])
        except (TypeError, ValueError):
            raise ScenarioError(f"{p}:{n}: a value is not a number.") from None
    try:
        return Buildings(np.array(values))
    except ScenarioError as err:
        raise ScenarioError(f"{p}: {err}") from None


def _read_geojson(p: Path, frame) -> Buildings:
    import json

    if frame is None:
        raise ScenarioError(
            f"{p}: GeoJSON footprints are in lon/lat; the area needs a geo frame ([area] anchor or crs)."
        )
    if not p.is_file():
        raise ScenarioError(f"{p}: no such buildings file.")
    check_file_size(p, MAX_SITES_BYTES, "a buildings file", ScenarioError)
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except DAMAGED:
        raise ScenarioError(f"{p}: not a readable GeoJSON file.") from None
    features = doc.get("features") if isinstance(doc, dict) else None
    if not isinstance(features, list) or not features:
        raise ScenarioError(f"{p}: a buildings GeoJSON is a FeatureCollection of Polygon footprints.")
    rings, heights = [], []
    for n, feat in enumerate(features):
        try:
            geom, props = feat["geometry"], feat.get("properties") or {}
            height = float(props["height_m"] if "height_m" in props else props["height"])
            parts = [geom["coordinates"]] if geom["type"] == "Polygon" else list(geom["coordinates"])
            if geom["type"] not in ("Polygon", "MultiPolygon"):
                raise ValueError
            for part in parts:
                ring = np.asarray(part[0], dtype=np.float64)[:, :2]
                if ring.shape[0] > 1 and np.array_equal(ring[0], ring[-1]):
                    ring = ring[:-1]
                x, y = frame.from_latlon(ring[:, 1], ring[:, 0])
                rings.append(np.column_stack([x, y]))
                heights.append(height)
        except DAMAGED:
            raise ScenarioError(
                f"{p}: feature {n} is not a Polygon or MultiPolygon with a height_m (or height) in metres."
            ) from None
    start = np.concatenate(([0], np.cumsum([r.shape[0] for r in rings])))
    try:
        return Buildings(np.zeros((0, 5)), np.concatenate(rings), start, np.array(heights))
    except ScenarioError as err:
        raise ScenarioError(f"{p}: {err}") from None


def check_clearances(roof_clearance_m, wall_clearance_m) -> tuple[float, float]:
    """The clearances as floats, each a finite number >= 0 of metres, or raise naming the one that is not."""
    return check_cost("roof_clearance_m", roof_clearance_m), check_cost("wall_clearance_m", wall_clearance_m)


def blocked_cells(
    buildings: Buildings, x_m, y_m, altitude_m, *, roof_clearance_m: float = ROOF_CLEARANCE_M,
    wall_clearance_m: float = WALL_CLEARANCE_M,
) -> np.ndarray:  # fmt: skip
    """The cells of a grid that `buildings` block, with their clearances (the rule of the module's text).

    Parameters
    ----------
    buildings : Buildings
    x_m, y_m : array_like of float, shapes (N,) and (M,)
        The cells' centres along i and along j, ascending, metres of the
        buildings' frame.
    altitude_m : float or array_like of float, shape (K,)
        The altitude of a map (one layer), or of each layer of a volume, m
        above the ground on which the buildings stand.
    roof_clearance_m, wall_clearance_m : float
        How far above a roof, and how far out from a footprint, a cell is
        still blocked, m (>= 0).

    Returns
    -------
    ndarray of bool, shape (N, M) for one altitude, (N, M, K) for several

    Notes
    -----
    Cell centres: a footprint narrower than a cell may fall between centres.
    With ``wall_clearance_m >= resolution / sqrt(2)`` every cell whose square
    a footprint touches is blocked (each point of a square lies within that
    distance of its centre). The work is one window of the grid per
    building, so memory stays that of the result.

    Examples
    --------
    >>> b = Buildings(np.array([[0.0, 0.0, 10.0, 10.0, 20.0]]))
    >>> centres = np.arange(-15.0, 30.0, 10.0)  # cells of 10 m from -20 m to 30 m
    >>> blocked_cells(b, centres, centres, 10.0).astype(int)  # the corner cells' centres lie 7.07 m out
    array([[0, 0, 0, 0, 0],
           [0, 0, 1, 0, 0],
           [0, 1, 1, 1, 0],
           [0, 0, 1, 0, 0],
           [0, 0, 0, 0, 0]])
    >>> blocked_cells(b, centres, centres, [10.0, 23.0], wall_clearance_m=0.0).sum(axis=(0, 1)).tolist()
    [1, 0]
    """
    roof, wall = check_clearances(roof_clearance_m, wall_clearance_m)
    x = np.asarray(x_m, dtype=np.float64).ravel()
    y = np.asarray(y_m, dtype=np.float64).ravel()
    one_layer = np.ndim(altitude_m) == 0
    z = np.atleast_1d(np.asarray(altitude_m, dtype=np.float64))
    out = np.zeros((x.size, y.size, z.size), dtype=bool)
    for x0, y0, x1, y1, h in buildings.boxes:
        (i0, j0), (i1, j1) = _window(x, y, x0 - wall, y0 - wall, x1 + wall, y1 + wall)
        low = z < h + roof
        if i0 >= i1 or j0 >= j1 or not low.any():
            continue
        dx = np.maximum(np.maximum(x0 - x[i0:i1], x[i0:i1] - x1), 0.0)
        dy = np.maximum(np.maximum(y0 - y[j0:j1], y[j0:j1] - y1), 0.0)
        near = np.hypot(dx[:, None], dy[None, :]) <= wall
        out[i0:i1, j0:j1, :] |= near[:, :, None] & low[None, None, :]
    xy, start = buildings.poly_xy, buildings.poly_start
    for k, h in enumerate(buildings.poly_h):
        ring = xy[start[k] : start[k + 1]]
        low = z < h + roof
        (i0, j0), (i1, j1) = _window(x, y, *(ring.min(axis=0) - wall), *(ring.max(axis=0) + wall))
        if i0 >= i1 or j0 >= j1 or not low.any():
            continue
        near = np.empty((i1 - i0, j1 - j0), dtype=np.bool_)
        _near_footprint(xy, int(start[k]), int(start[k + 1]), x[i0:i1], y[j0:j1], wall, near)
        out[i0:i1, j0:j1, :] |= near[:, :, None] & low[None, None, :]
    return out[:, :, 0] if one_layer else out


def _window(x, y, x_lo, y_lo, x_hi, y_hi) -> tuple[tuple[int, int], tuple[int, int]]:
    """The first and past-the-last cells whose centres lie in the closed rectangle ``[x_lo, x_hi] x [y_lo, y_hi]``."""
    first = int(np.searchsorted(x, x_lo, "left")), int(np.searchsorted(y, y_lo, "left"))
    past = int(np.searchsorted(x, x_hi, "right")), int(np.searchsorted(y, y_hi, "right"))
    return first, past


@njit(cache=True)
def _near_footprint(xy, a, b, xs, ys, clearance, out):
    """``out[p, q]``: whether (xs[p], ys[q]) lies inside the polygon ``xy[a:b]`` or within `clearance` of an edge."""
    c2 = clearance * clearance
    for p in range(xs.size):
        for q in range(ys.size):
            px, py = xs[p], ys[q]
            near = _inside(xy, a, b, px, py)
            j = b - 1
            for i in range(a, b):
                if near:
                    break
                ex, ey = xy[i, 0] - xy[j, 0], xy[i, 1] - xy[j, 1]
                length2 = ex * ex + ey * ey
                t = 0.0 if length2 == 0.0 else ((px - xy[j, 0]) * ex + (py - xy[j, 1]) * ey) / length2
                t = min(max(t, 0.0), 1.0)
                qx, qy = xy[j, 0] + t * ex - px, xy[j, 1] + t * ey - py
                near = qx * qx + qy * qy <= c2
                j = i
            out[p, q] = near


@njit(cache=True, inline="always")
def _clip(lo, hi, p, d, t0, t1):
    """The segment's parameter interval [t0, t1] clipped to the slab lo <= p + t d <= hi (t0 > t1: empty)."""
    if d == 0.0:
        if p <= lo or p >= hi:  # in the slab's plane or outside it: not inside the box
            return 1.0, 0.0
        return t0, t1
    a = (lo - p) / d
    b = (hi - p) / d
    if a > b:
        a, b = b, a
    return max(t0, a), min(t1, b)


@njit(cache=True, inline="always")
def _inside(xy, a, b, px, py):
    """Whether (px, py) lies inside the polygon ``xy[a:b]`` (even-odd rule)."""
    inside = False
    j = b - 1
    for i in range(a, b):
        xi, yi, xj, yj = xy[i, 0], xy[i, 1], xy[j, 0], xy[j, 1]
        if (yi > py) != (yj > py) and px < xi + (py - yi) * (xj - xi) / (yj - yi):
            inside = not inside
        j = i
    return inside


@njit(cache=True, inline="always")
def _crosses(x0, y0, x1, y1, ex0, ey0, ex1, ey1):
    """Whether the segments (x0, y0)-(x1, y1) and (ex0, ey0)-(ex1, ey1) cross at one point inside both."""
    d1 = (ex1 - ex0) * (y0 - ey0) - (ey1 - ey0) * (x0 - ex0)
    d2 = (ex1 - ex0) * (y1 - ey0) - (ey1 - ey0) * (x1 - ex0)
    d3 = (x1 - x0) * (ey0 - y0) - (y1 - y0) * (ex0 - x0)
    d4 = (x1 - x0) * (ey1 - y0) - (y1 - y0) * (ex1 - x0)
    return d1 * d2 < 0.0 and d3 * d4 < 0.0


@njit(cache=True)
def _footprint_blocked(poly_xy, poly_start, poly_h, ax, ay, az, bx, by, bz):
    """Whether the segment passes through a prism over a footprint.

    The part of the segment below the roof (z < h) is one sub-segment, z being
    linear; it enters the prism's inside when one of its ends lies inside the
    footprint or it crosses an edge of it.
    """
    dx, dy, dz = bx - ax, by - ay, bz - az
    for k in range(poly_h.size):
        t0, t1 = _clip(0.0, poly_h[k], az, dz, 0.0, 1.0)
        if t0 >= t1:
            continue
        x0, y0, x1, y1 = ax + t0 * dx, ay + t0 * dy, ax + t1 * dx, ay + t1 * dy
        a, b = poly_start[k], poly_start[k + 1]
        if _inside(poly_xy, a, b, x0, y0) or _inside(poly_xy, a, b, x1, y1):
            return True
        j = b - 1
        for i in range(a, b):
            if _crosses(x0, y0, x1, y1, poly_xy[j, 0], poly_xy[j, 1], poly_xy[i, 0], poly_xy[i, 1]):
                return True
            j = i
    return False


#: Header of a box grid: origin x, origin y, cell side, cells along x, cells along y; then each cell's tallest box.
_GRID_HEADER = 5
#: Boxes are registered in every cell their footprint comes within this share of a cell of, so that rounding in
#: the walk cannot step past a box.
_GRID_MARGIN = 1e-6


def box_grid(
    boxes: np.ndarray, *, boxes_per_cell: float = 2.0, max_cells: int = 1 << 20
) -> tuple[np.ndarray, np.ndarray]:
    """A uniform grid over the boxes' footprints: ``(grid, items)`` for :func:`segment_blocked`.

    ``grid`` = origin x, origin y, cell side (m), cells along x and y, then
    the height of the tallest box of each cell (row-major, x first);
    ``items`` = the CSR offsets of the cells' box lists, then the lists.
    About `boxes_per_cell` boxes' worth of area a cell. No boxes: an empty grid.
    """
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 5)
    if b.shape[0] == 0:
        return np.zeros(_GRID_HEADER), np.zeros(1, dtype=np.int64)
    x0, y0 = float(b[:, 0].min()), float(b[:, 1].min())
    w = max(float(b[:, 2].max()) - x0, 1e-9)
    h = max(float(b[:, 3].max()) - y0, 1e-9)
    side = max(math.sqrt(w * h * boxes_per_cell / b.shape[0]), math.sqrt(w * h / max_cells), 1e-9)
    nx, ny = max(1, math.ceil(w / side)), max(1, math.ceil(h / side))
    pad = _GRID_MARGIN * side
    lo_i = np.clip(np.floor((b[:, 0] - pad - x0) / side).astype(np.int64), 0, nx - 1)
    hi_i = np.clip(np.floor((b[:, 2] + pad - x0) / side).astype(np.int64), 0, nx - 1)
    lo_j = np.clip(np.floor((b[:, 1] - pad - y0) / side).astype(np.int64), 0, ny - 1)
    hi_j = np.clip(np.floor((b[:, 3] + pad - y0) / side).astype(np.int64), 0, ny - 1)
    cells: list[list[int]] = [[] for _ in range(nx * ny)]
    for k in range(b.shape[0]):
        for i in range(lo_i[k], hi_i[k] + 1):
            for j in range(lo_j[k], hi_j[k] + 1):
                cells[j * nx + i].append(k)
    hmax = np.array([max((b[k, 4] for k in c), default=-np.inf) for c in cells])
    starts = np.concatenate(([0], np.cumsum([len(c) for c in cells])))
    items = np.concatenate([starts + (nx * ny + 1), np.array([k for c in cells for k in c], dtype=np.int64)])
    grid = np.concatenate(([x0, y0, side, float(nx), float(ny)], hmax))
    return grid, items.astype(np.int64)


@njit(cache=True, inline="always")
def _box_blocked(boxes, k, ax, ay, az, dx, dy, dz):
    """Whether the segment ``a + t d``, t in [0, 1], passes through the inside of box k (the slab method)."""
    t0, t1 = _clip(boxes[k, 0], boxes[k, 2], ax, dx, 0.0, 1.0)
    if t0 >= t1:
        return False
    t0, t1 = _clip(boxes[k, 1], boxes[k, 3], ay, dy, t0, t1)
    if t0 >= t1:
        return False
    t0, t1 = _clip(0.0, boxes[k, 4], az, dz, t0, t1)
    return t0 < t1


@njit(cache=True)
def _grid_blocked(boxes, grid, items, ax, ay, az, bx, by, bz):
    """Whether the segment passes through a box, visiting only the grid cells under it (a 2-D DDA walk).

    A cell is skipped when the segment stays at or above its tallest box
    over the stretch of it above the cell (z is linear in t, so the stretch's
    ends decide); each box is tested exactly, as :func:`_boxes_blocked`.
    """
    nx = int(grid[3])
    ny = int(grid[4])
    if nx == 0:
        return False
    gx, gy, side = grid[0], grid[1], grid[2]
    dx, dy, dz = bx - ax, by - ay, bz - az
    # The stretch of t over the grid's rectangle.
    t0, t1 = _clip(gx - side, gx + (nx + 1) * side, ax, dx, 0.0, 1.0)
    t0, t1 = _clip(gy - side, gy + (ny + 1) * side, ay, dy, t0, t1)
    if t0 > t1:
        return False
    px = ax + t0 * dx
    py = ay + t0 * dy
    i: int = min(max(int(math.floor((px - gx) / side)), 0), nx - 1)
    j: int = min(max(int(math.floor((py - gy) / side)), 0), ny - 1)
    step_i = 1 if dx > 0.0 else -1
    step_j = 1 if dy > 0.0 else -1
    inf = math.inf
    # t at the next cell boundary along x and y, and t per cell.
    if dx != 0.0:
        t_next_i = (gx + (i + (1 if dx > 0.0 else 0)) * side - ax) / dx
        dt_i = side / abs(dx)
    else:
        t_next_i, dt_i = inf, inf
    if dy != 0.0:
        t_next_j = (gy + (j + (1 if dy > 0.0 else 0)) * side - ay) / dy
        dt_j = side / abs(dy)
    else:
        t_next_j, dt_j = inf, inf
    t = t0
    while True:
        t_out = min(t_next_i, t_next_j, t1)
        c = j * nx + i
        # Lowest point of the segment over this cell, with a little slack on both ends of the stretch.
        slack = 1e-9
        z_lo = min(az + max(t - slack, 0.0) * dz, az + min(t_out + slack, 1.0) * dz)
        if z_lo < grid[_GRID_HEADER + c] + 1e-9 * (1.0 + abs(grid[_GRID_HEADER + c])):
            for q in range(items[c], items[c + 1]):
                if _box_blocked(boxes, items[q], ax, ay, az, dx, dy, dz):
                    return True
        if t_out >= t1:
            return False
        if t_next_i < t_next_j:
            i += step_i
            t = t_next_i
            t_next_i += dt_i
            if i < 0 or i >= nx:
                return False
        else:
            j += step_j
            t = t_next_j
            t_next_j += dt_j
            if j < 0 or j >= ny:
                return False


@njit(cache=True)
def segment_blocked(tables, ax, ay, az, bx, by, bz):
    """Whether the segment from (ax, ay, az) to (bx, by, bz) passes through the inside of a building.

    `tables` is :attr:`Buildings.tables`, or a bundle with its fields
    among others (:class:`._kernel.RadioTables`). A segment that only grazes a face,
    an edge or a corner (the clipped interval of zero length) is not
    blocked. The boxes are looked up in their grid (:func:`box_grid`),
    footprints one by one.
    """
    if tables.poly_h.size and _footprint_blocked(
        tables.poly_xy, tables.poly_start, tables.poly_h, ax, ay, az, bx, by, bz
    ):
        return True
    return _grid_blocked(tables.boxes, tables.grid, tables.grid_items, ax, ay, az, bx, by, bz)


@njit(cache=True)
def _boxes_blocked(boxes, ax, ay, az, bx, by, bz):
    """The boxes' test without the grid: every box whose footprint's bounds meet the segment's (tests' oracle)."""
    dx, dy, dz = bx - ax, by - ay, bz - az
    lo_x, hi_x = min(ax, bx), max(ax, bx)
    lo_y, hi_y = min(ay, by), max(ay, by)
    for k in range(boxes.shape[0]):
        if boxes[k, 0] > hi_x or boxes[k, 2] < lo_x or boxes[k, 1] > hi_y or boxes[k, 3] < lo_y:
            continue
        if _box_blocked(boxes, k, ax, ay, az, dx, dy, dz):
            return True
    return False


@njit(cache=True, parallel=True)
def _line_of_sight(tables, a, b, out):
    for k in prange(a.shape[0]):
        out[k] = not segment_blocked(tables, a[k, 0], a[k, 1], a[k, 2], b[k, 0], b[k, 1], b[k, 2])


def line_of_sight(buildings: Buildings, a_m, b_m) -> np.ndarray:
    """For each row pair of `a_m`, `b_m` (``(K, 3)`` metres), whether the segment clears every building."""
    a = np.ascontiguousarray(np.asarray(a_m, dtype=np.float64).reshape(-1, 3))
    b = np.ascontiguousarray(np.asarray(b_m, dtype=np.float64).reshape(-1, 3))
    if a.shape != b.shape:
        raise ScenarioError("line_of_sight needs as many end points as start points.")
    out = np.empty(a.shape[0], dtype=np.bool_)
    _line_of_sight(buildings.tables, a, b, out)
    return out
