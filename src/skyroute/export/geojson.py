"""GeoJSON (RFC 7946): the route, one point a waypoint, and the outage stretches; positions [lon, lat, alt]."""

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


def render(flight: Flight, options: ExportOptions) -> str:
    return json.dumps(feature_collection(flight), indent=1) + "\n"
