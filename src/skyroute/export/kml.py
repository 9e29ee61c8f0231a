"""KML 2.2: the route at its height above ground, the outage stretches in a style of their own."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import TYPE_CHECKING

from .options import ExportOptions

if TYPE_CHECKING:
    from .flight import Flight

SUFFIXES = (".kml",)

#: What the page's download button says.
LABEL = "KML"
MEDIA_TYPE = "application/vnd.google-earth.kml+xml"  # OGC KML 2.2, annex C
_NS = "http://www.opengis.net/kml/2.2"
# KML colours are aabbggrr.
_STYLES = {"route": "ff00aa00", "outage": "ff0000ff"}


def _coordinates(lat, lon, alt) -> str:
    return " ".join(f"{lo:.9f},{la:.9f},{al:.3f}" for la, lo, al in zip(lat, lon, alt, strict=True))


def _line(parent: ET.Element, lat, lon, alt) -> None:
    line = ET.SubElement(parent, "LineString")
    ET.SubElement(line, "altitudeMode").text = "relativeToGround"
    ET.SubElement(line, "coordinates").text = _coordinates(lat, lon, alt)


def render(flight: Flight, options: ExportOptions) -> str:
    ET.register_namespace("", _NS)
    kml = ET.Element("kml", xmlns=_NS)
    doc = ET.SubElement(kml, "Document")
    ET.SubElement(doc, "name").text = "skyroute flight"
    for name, colour in _STYLES.items():
        style = ET.SubElement(doc, "Style", id=name)
        line_style = ET.SubElement(style, "LineStyle")
        ET.SubElement(line_style, "color").text = colour
        ET.SubElement(line_style, "width").text = "4" if name == "outage" else "3"
    route = ET.SubElement(doc, "Placemark")
    ET.SubElement(
        route, "name"
    ).text = f"route: {flight.length_m:.0f} m, {flight.outage_m:.0f} m in outage, {flight.n_waypoints} waypoints"
    ET.SubElement(route, "styleUrl").text = "#route"
    _line(route, flight.lat, flight.lon, flight.alt_m)
    stretches = flight.stretches_latlon()
    if stretches:
        outage = ET.SubElement(doc, "Placemark")
        ET.SubElement(outage, "name").text = f"outage: {len(stretches)} stretches"
        ET.SubElement(outage, "styleUrl").text = "#outage"
        multi = ET.SubElement(outage, "MultiGeometry")
        for lat, lon, alt in stretches:
            _line(multi, lat, lon, alt)
    ET.indent(kml)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(kml, encoding="unicode") + "\n"
