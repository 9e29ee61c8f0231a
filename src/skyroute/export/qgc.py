"""QGroundControl ``.plan`` files (JSON; QGroundControl's "Plan File Format", mission version 2).

The no-fly zones near the flight (:mod:`.zones`) go in the ``geoFence``
section (version 2) as exclusion fences: a polygon as
``{"inclusion": false, "polygon": [[lat, lon], ...], "version": 1}``, its
outer ring only and without the closing vertex (QGroundControl's
QGCFencePolygon), a circle as ``{"circle": {"center": [lat, lon], "radius":
r_m}, "inclusion": false, "version": 1}`` (QGCFenceCircle). A fence has no
altitude limits and no holes: a zone that the route's ground track enters
(flying over or under it, or through a hole) is left out, and said.
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

from .options import (
    MAV_CMD_NAV_LAND,
    MAV_CMD_NAV_TAKEOFF,
    MAV_CMD_NAV_WAYPOINT,
    MAV_FRAME_GLOBAL_RELATIVE_ALT,
    MAV_TYPE_QUADROTOR,
    ExportOptions,
)

if TYPE_CHECKING:
    from .flight import Flight

SUFFIXES = (".plan",)

#: What the page's download button says.
LABEL = ".plan"
MEDIA_TYPE = "application/json"  # QGroundControl's Plan File Format is JSON


def _item(jump_id: int, command: int, lat: float, lon: float, alt: float) -> dict:
    return {
        "AMSLAltAboveTerrain": None,
        "Altitude": alt,
        "AltitudeMode": 1,  # relative to home
        "autoContinue": True,
        "command": command,
        "doJumpId": jump_id,
        "frame": MAV_FRAME_GLOBAL_RELATIVE_ALT,
        "params": [0, 0, 0, None, lat, lon, alt],
        "type": "SimpleItem",
    }


def geofence(flight: Flight, options: ExportOptions) -> dict:
    """The ``geoFence`` section: an exclusion fence for each zone in the flight's area that its route keeps out of."""
    from .zones import fenced

    circles, polygons = [], []
    for z in fenced(flight.zones, options.zone_margin_m):
        if z.circle is not None:
            lat, lon, radius = z.circle
            circles.append({"circle": {"center": [lat, lon], "radius": radius}, "inclusion": False, "version": 1})
            continue
        for poly in z.polygons:
            ring = [[float(p[1]), float(p[0])] for p in poly[0]]
            if len(ring) > 1 and ring[0] == ring[-1]:
                ring = ring[:-1]  # QGroundControl's polygons are not closed
            polygons.append({"inclusion": False, "polygon": ring, "version": 1})
    return {"circles": circles, "polygons": polygons, "version": 2}


def plan_document(flight: Flight, options: ExportOptions) -> dict:
    """The ``.plan`` document of `flight`: one SimpleItem a waypoint, with optional take-off and landing, and the
    geofence of the zones near it."""
    lat = [float(v) for v in flight.lat]
    lon = [float(v) for v in flight.lon]
    alt = [float(v) for v in flight.alt_m]
    items = []
    if options.takeoff:
        items.append(_item(1, MAV_CMD_NAV_TAKEOFF, lat[0], lon[0], alt[0]))
    for la, lo, al in zip(lat, lon, alt, strict=True):
        items.append(_item(len(items) + 1, MAV_CMD_NAV_WAYPOINT, la, lo, al))
    if options.land:
        items.append(_item(len(items) + 1, MAV_CMD_NAV_LAND, lat[-1], lon[-1], 0.0))
    return {
        "fileType": "Plan",
        "geoFence": geofence(flight, options),
        "groundStation": "QGroundControl",
        "mission": {
            "cruiseSpeed": float(flight.speed_mps),
            "firmwareType": options.firmware_type,
            "globalPlanAltitudeMode": 1,
            "hoverSpeed": float(options.hover_speed_mps),
            "items": items,
            "plannedHomePosition": [lat[0], lon[0], float(options.home_amsl_m)],
            "vehicleType": MAV_TYPE_QUADROTOR,
            "version": 2,
        },
        "rallyPoints": {"points": [], "version": 2},
        "version": 1,
    }


def render(flight: Flight, options: ExportOptions) -> str:
    return json.dumps(plan_document(flight, options), indent=4) + "\n"
