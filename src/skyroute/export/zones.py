"""The no-fly zones that go out with a flight: their outlines on the Earth, and where the route runs past them.

A grid's zones are its obstacles of kind ``"zone"`` (:mod:`skyroute.obstacles`).
Each goes out with the shape it was made from:

- a circle (``info["circle"]``: ``lat``, ``lon``, ``radius_m``) as a circle
  where the format has one (QGroundControl's geofence circles; a GeoJSON
  Point with a ``radius_m`` property) and as a polygon of
  `CIRCLE_VERTICES` vertices inscribed in it where it has none (KML);
- a polygon (``info["geometry"]``, a GeoJSON Polygon or MultiPolygon in
  WGS 84) as that polygon, holes included;
- any other zone (cells given as a mask) as the outline of its cells, in the
  map frame, turned into latitude and longitude with the map's geo frame.
  Through a volume the outline is that of every layer's cells together.

A flight carries each zone as a :class:`FlightZone`: the zone, its distance
from the flight's area (the bounding box of the flown route) and whether the
route's ground track enters its fence shape (the zone with its holes filled).
The exports write the zones within ``ExportOptions.zone_margin_m`` of the
area; ``.plan`` writes as exclusion fences those the track does not enter
(a QGroundControl fence has no altitude limits and no holes, so a zone that
the route flies over, under or through a hole of would be breached), and
:func:`notes` says which zones were left out and why.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..errors import InvalidInputError, extra_module
from ..geo import GeoFrame
from ..obstacles import KINDS

__all__ = ["CIRCLE_VERTICES", "FlightZone", "Zone", "fenced", "flight_zones", "in_area", "notes", "zones_of"]

#: Vertices of the polygon that stands for a circle in a format without circles.
CIRCLE_VERTICES = 64


def _shapely():
    extra_module("shapely.geometry", "geo", "exporting no-fly zones needs")  # the geometry types the exports build
    return extra_module("shapely", "geo", "exporting no-fly zones needs")


@dataclass(frozen=True)
class Zone:
    """A no-fly zone as a flight document keeps it (JSON-ready).

    Attributes
    ----------
    name : str
    shape : {"circle", "polygons", "cells"}
        What `coordinates` hold: a circle's centre ``[lon, lat]``; MultiPolygon
        coordinates in WGS 84 ``[lon, lat]``; MultiPolygon coordinates of the
        zone's cells in the map frame ``[x_m, y_m]``.
    coordinates : list
    radius_m : float or None
        A circle's radius, metres.
    lower_m, upper_m : float or None
        The zone's floor and ceiling above ground, metres (None: unbounded).
    reason : str or None
    """

    name: str
    shape: str
    coordinates: Any
    radius_m: float | None = None
    lower_m: float | None = None
    upper_m: float | None = None
    reason: str | None = None

    def to_dict(self) -> dict:
        """The document's entry (its fields by name), which :meth:`from_dict` reads back."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: Any) -> Zone:
        """The zone of a flight document's entry; ValueError (or KeyError, TypeError) on anything else."""
        shape = data["shape"]
        if shape not in ("circle", "polygons", "cells"):
            raise ValueError("unknown zone shape")
        radius = optional_number(data["radius_m"])
        if shape == "circle":
            centre = [float(v) for v in data["coordinates"]]
            if len(centre) != 2 or radius is None or not radius > 0:
                raise ValueError("bad circle")
            coordinates: Any = centre
        else:
            coordinates = [
                [[[float(p[0]), float(p[1])] for p in ring] for ring in poly] for poly in data["coordinates"]
            ]
            if not coordinates or any(not poly or any(len(ring) < 4 for ring in poly) for poly in coordinates):
                raise ValueError("bad polygons")
        reason = data["reason"]
        return cls(
            name=str(data["name"]),
            shape=shape,
            coordinates=coordinates,
            radius_m=radius,
            lower_m=optional_number(data["lower_m"]),
            upper_m=optional_number(data["upper_m"]),
            reason=None if reason is None else str(reason),
        )


def optional_number(value) -> float | None:
    """A finite number as a float, None as None; ValueError (or TypeError) on anything else."""
    if value is None:
        return None
    if isinstance(value, bool) or not math.isfinite(float(value)):
        raise ValueError("not a finite number")
    return float(value)


def zones_of(grid) -> tuple[Zone, ...]:
    """The no-fly zones of a map or a volume (its obstacles of kind ``"zone"``), in the order added."""
    obstacles = getattr(grid, "obstacles", None)
    if obstacles is None:
        return ()
    out = []
    for ob in obstacles.items:
        if ob.kind != "zone" or ob.n_cells == 0:
            continue
        info = ob.info or {}
        limits = {k: optional_number(info.get(k)) for k in ("lower_m", "upper_m")}
        reason = info.get("reason")
        common = {"name": ob.name, **limits, "reason": None if reason is None else str(reason)}
        circle, geometry = info.get("circle"), info.get("geometry")
        if circle is not None:
            zone = Zone(shape="circle", coordinates=[float(circle["lon"]), float(circle["lat"])],
                        radius_m=float(circle["radius_m"]), **common)  # fmt: skip
        elif geometry is not None and geometry.get("type") in ("Polygon", "MultiPolygon"):
            polys = [geometry["coordinates"]] if geometry["type"] == "Polygon" else geometry["coordinates"]
            coords = [[[[float(p[0]), float(p[1])] for p in ring] for ring in poly] for poly in polys]
            zone = Zone(shape="polygons", coordinates=coords, **common)
        else:
            cells = ob.cells if ob.cells.ndim == 2 else ob.cells.any(axis=2)
            zone = Zone(shape="cells", coordinates=_cell_outline(cells, ob.start[:2], grid), **common)
        out.append(zone)
    return tuple(out)


def _cell_outline(cells: np.ndarray, start, grid) -> list:
    """MultiPolygon coordinates, in the map frame, of the union of the True `cells` (a box at `start`)."""
    shapely = _shapely()
    from shapely.geometry.polygon import orient

    res = float(grid.resolution_m)
    x0, y0 = grid.origin_m
    ij = np.argwhere(cells) + np.asarray(start[:2])
    x, y = x0 + ij[:, 0] * res, y0 + ij[:, 1] * res
    # The cells tile the plane without overlap: a coverage, whose union is exact and fast.
    boxes = shapely.box(x, y, x + res, y + res)
    union = shapely.coverage_union_all(boxes).simplify(0.0)
    polys = list(union.geoms) if union.geom_type == "MultiPolygon" else [union]
    # RFC 7946's right-hand rule: outer rings counterclockwise, holes clockwise (east and north keep their sense).
    return [
        [[[float(x), float(y)] for x, y in ring.coords] for ring in (q.exterior, *q.interiors)]
        for q in (orient(p, sign=1.0) for p in sorted(polys, key=lambda p: p.bounds))
    ]


@dataclass(frozen=True)
class FlightZone:
    """A zone as an export writes it: its outline in WGS 84, and how the flight runs past it.

    Attributes
    ----------
    zone : Zone
    polygons : list
        MultiPolygon coordinates ``[lon, lat]``, outer ring first in each
        polygon, holes after it (a circle: its inscribed polygon of
        `CIRCLE_VERTICES` vertices).
    circle : tuple of float or None
        ``(lat, lon, radius_m)`` of a circular zone.
    gap_m : float
        Distance from the flight's area (the bounding box of the route) to the
        zone, metres; 0 where they touch.
    entered : bool
        The route's ground track enters the zone's fence shape (the zone with
        its holes filled; a circle's boundary counts as inside).
    """

    zone: Zone
    polygons: list
    circle: tuple[float, float, float] | None
    gap_m: float
    entered: bool

    @property
    def has_holes(self) -> bool:
        return any(len(poly) > 1 for poly in self.polygons) and self.circle is None

    @property
    def label(self) -> str:
        return KINDS["zone"].format(name=self.zone.name)


def flight_zones(zones, frame: GeoFrame, route_xy_m: np.ndarray) -> tuple[FlightZone, ...]:
    """Each zone of `zones` against the route `route_xy_m` (``(K, 2)`` map-frame metres) in `frame`."""
    if not zones:
        return ()
    shapely = _shapely()
    from shapely.geometry import LineString, MultiPolygon, Point, Polygon

    pts = np.asarray(route_xy_m, dtype=float)[:, :2]
    track = LineString(pts) if pts.shape[0] > 1 else Point(pts[0])
    area = track.envelope  # the flight's area: the route's bounding box (a segment or a point when it is flat)
    out = []
    for zone in zones:
        circle = None
        if zone.shape == "circle":
            lon, lat = zone.coordinates
            r = float(zone.radius_m)
            cx, cy = (float(np.ravel(v)[0]) for v in frame.from_latlon(lat, lon))
            circle = (float(lat), float(lon), r)
            gap = max(0.0, area.distance(Point(cx, cy)) - r)
            entered = track.distance(Point(cx, cy)) <= r
            polygons = [[_circle_ring(lat, lon, r)]]
        else:
            if zone.shape == "cells":
                polys_xy = zone.coordinates
                polygons = [[_ring_latlon(frame, ring) for ring in poly] for poly in polys_xy]
            else:
                polygons = zone.coordinates
                polys_xy = [[_ring_xy(frame, ring) for ring in poly] for poly in polygons]
            shape = MultiPolygon([Polygon(poly[0], poly[1:]) for poly in polys_xy])
            if not shape.is_valid:
                # A zone reader repairs or refuses such outlines; here one comes from an edited document.
                raise InvalidInputError(
                    f"the outline of {KINDS['zone'].format(name=zone.name)} is not a valid polygon "
                    f"({shapely.is_valid_reason(shape)}); skyroute's zone readers write valid ones."
                )
            fence = MultiPolygon([Polygon(poly[0]) for poly in polys_xy])
            gap = float(area.distance(shape))
            entered = bool(track.intersects(fence))
        out.append(FlightZone(zone, polygons, circle, float(gap), bool(entered)))
    return tuple(out)


def _ring_xy(frame: GeoFrame, ring) -> list[tuple[float, float]]:
    lon = [p[0] for p in ring]
    lat = [p[1] for p in ring]
    try:
        x, y = frame.from_latlon(lat, lon)
    except InvalidInputError as err:
        raise InvalidInputError(f"a no-fly zone's outline is not in WGS 84: {err}") from None
    return list(zip(x.tolist(), y.tolist(), strict=True))


def _ring_latlon(frame: GeoFrame, ring) -> list[list[float]]:
    xy = np.asarray(ring, dtype=float)
    lat, lon = frame.to_latlon(xy[:, 0], xy[:, 1])
    return [[float(lo), float(la)] for la, lo in zip(np.atleast_1d(lat), np.atleast_1d(lon), strict=True)]


def _circle_ring(lat: float, lon: float, radius_m: float) -> list[list[float]]:
    """The closed ring ``[lon, lat]`` of the polygon of `CIRCLE_VERTICES` vertices inscribed in the circle."""
    local = GeoFrame.at(lat, lon)  # azimuthal equidistant about the centre: the radius is a ground distance
    angle = 2.0 * np.pi * np.arange(CIRCLE_VERTICES + 1) / CIRCLE_VERTICES
    angle[-1] = 0.0  # closed exactly
    la, lo = local.to_latlon(radius_m * np.sin(angle), radius_m * np.cos(angle))
    return [[float(b), float(a)] for a, b in zip(la, lo, strict=True)]


def in_area(flight_zones_: tuple[FlightZone, ...], margin_m: float) -> list[FlightZone]:
    """The zones within `margin_m` of the flight's area: those every export writes."""
    return [z for z in flight_zones_ if z.gap_m <= margin_m]


def fenced(flight_zones_: tuple[FlightZone, ...], margin_m: float) -> list[FlightZone]:
    """The zones a ``.plan`` writes as exclusion fences: in the area, and not entered by the route."""
    return [z for z in in_area(flight_zones_, margin_m) if not z.entered]


def notes(flight_zones_: tuple[FlightZone, ...], fmt: str, margin_m: float) -> list[str]:
    """Sentences on the zones an export of format `fmt` leaves out or writes otherwise than they are."""
    said = []
    far = [z for z in flight_zones_ if z.gap_m > margin_m]
    if far:
        names = ", ".join(repr(z.zone.name) for z in far)
        said.append(
            f"{_count(len(far))} farther than {margin_m:g} m from the flight's area left out ({names}); "
            "zone_margin_m sets that distance."
        )
    if fmt == "plan":
        for z in in_area(flight_zones_, margin_m):
            if z.entered:
                said.append(
                    f"{z.label} is left out of the geofence: the route's ground track crosses it (over or under "
                    "its limits, or through a hole), and a QGroundControl fence has neither."
                )
            elif z.has_holes:
                said.append(f"{z.label} is fenced by its outer ring: a QGroundControl fence has no holes.")
    if fmt in ("wpl", "csv") and in_area(flight_zones_, margin_m):
        n = len(in_area(flight_zones_, margin_m))
        said.append(f"{_count(n)} near the flight not written: a {fmt} file has no zones; a .plan fences those it can.")
    if fmt == "kml":
        circles = [z for z in in_area(flight_zones_, margin_m) if z.circle is not None]
        if circles:
            said.append(f"{_count(len(circles))} drawn as polygons of {CIRCLE_VERTICES} vertices: KML has no circles.")
    return said


def _count(n: int) -> str:
    return "1 no-fly zone" if n == 1 else f"{n} no-fly zones"
