"""GeoJSON (RFC 7946): the route, one point a waypoint, the outage stretches and the no-fly zones.

Positions are [lon, lat, alt]. Each no-fly zone near the flight
(:mod:`.zones`) is a feature with the property ``"layer": "no-fly"``: a
Polygon or MultiPolygon (holes kept) in [lon, lat], or, for a circle, a
Point at its centre with a ``radius_m`` property (GeoJSON has no circle; the
zone readers take that form back); its ``name``, ``lower_m``, ``upper_m``
and ``reason``, and ``entered``, whether the route's ground track crosses it.
"""

from __future__ import annotations

import json
import math
from typing import TYPE_CHECKING

from .options import ExportOptions

if TYPE_CHECKING:
    from .flight import Flight

SUFFIXES = (".geojson",)

#: What the page's download button says.
LABEL = "GeoJSON"
MEDIA_TYPE = "application/geo+json"  # RFC 7946, section 12


def _position(lat: float, lon: float, alt: float) -> list[float]:
    return [round(float(lon), 9), round(float(lat), 9), round(float(alt), 3)]


def feature_collection(flight: Flight) -> dict:
    route = [_position(la, lo, al) for la, lo, al in zip(flight.lat, flight.lon, flight.alt_m, strict=True)]
    features: list[dict] = [
        {
            "type": "Feature",
            "geometry": {"type": "LineString", "coordinates": route},
            "properties": {"kind": "route", **flight.properties()},
        }
    ]
    for k in range(flight.n_waypoints):
        sinr = float(flight.sinr_db[k])
        features.append(
            {
                "type": "Feature",
                "geometry": {"type": "Point", "coordinates": route[k]},
                "properties": {
                    "kind": "waypoint",
                    "seq": k,
                    "sinr_db": None if math.isnan(sinr) else sinr,
                    "outage": bool(flight.outage[k]),
                    "t_s": float(flight.t_s[k]),
                },
            }
        )
    stretches = [
        [_position(la, lo, al) for la, lo, al in zip(lat, lon, alt, strict=True)]
        for lat, lon, alt in flight.stretches_latlon()
    ]
    features.append(
        {
            "type": "Feature",
            "geometry": {"type": "MultiLineString", "coordinates": stretches},
            "properties": {"kind": "outage", "outage_m": flight.outage_m},
        }
    )
    return {"type": "FeatureCollection", "features": features}


def zone_features(flight: Flight, options: ExportOptions) -> list[dict]:
    """The features of the no-fly zones near the flight, as the module's text says."""
    from .zones import in_area

    out = []
    for z in in_area(flight.zones, options.zone_margin_m):
        if z.circle is not None:
            lat, lon, radius = z.circle
            geometry: dict = {"type": "Point", "coordinates": [round(lon, 9), round(lat, 9)]}
        else:
            polys = [[[[round(p[0], 9), round(p[1], 9)] for p in ring] for ring in poly] for poly in z.polygons]
            geometry = (
                {"type": "Polygon", "coordinates": polys[0]}
                if len(polys) == 1
                else {"type": "MultiPolygon", "coordinates": polys}
            )
        properties = {
            "layer": "no-fly",
            "kind": "zone",
            "name": z.zone.name,
            **({"radius_m": z.circle[2]} if z.circle is not None else {}),
            "lower_m": z.zone.lower_m,
            "upper_m": z.zone.upper_m,
            "reason": z.zone.reason,
            "entered": z.entered,
        }
        out.append({"type": "Feature", "geometry": geometry, "properties": properties})
    return out


def render(flight: Flight, options: ExportOptions) -> str:
    doc = feature_collection(flight)
    doc["features"].extend(zone_features(flight, options))
    return json.dumps(doc, indent=1) + "\n"
