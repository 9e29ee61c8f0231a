"""KML 2.2: the route at its height above ground, the outage stretches in a style of their own, the no-fly zones.

The no-fly zones near the flight (:mod:`.zones`) are a Folder "No-fly zones"
of Placemarks, one a zone, each a Polygon (MultiGeometry for several) on the
ground with its holes as inner boundaries; a circle is the polygon of
``CIRCLE_VERTICES`` vertices inscribed in it (KML has no circle). A zone's
limits and reason are its description.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import TYPE_CHECKING

from .._text import plural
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
_ZONE_COLOURS = ("ff0000cc", "550000cc")  # line, fill
ZONE_FOLDER = "No-fly zones"


def _coordinates(lat, lon, alt) -> str:
    return " ".join(f"{lo:.9f},{la:.9f},{al:.3f}" for la, lo, al in zip(lat, lon, alt, strict=True))


def _line(parent: ET.Element, lat, lon, alt) -> None:
    line = ET.SubElement(parent, "LineString")
    ET.SubElement(line, "altitudeMode").text = "relativeToGround"
    ET.SubElement(line, "coordinates").text = _coordinates(lat, lon, alt)


def _ring(parent: ET.Element, tag: str, ring) -> None:
    boundary = ET.SubElement(parent, tag)
    linear = ET.SubElement(boundary, "LinearRing")
    ET.SubElement(linear, "coordinates").text = " ".join(f"{p[0]:.9f},{p[1]:.9f}" for p in ring)


def _limits(zone) -> str:
    """The zone's heights in words: "from the ground up", "from 30 m to 120 m above ground", and its reason."""
    low = "the ground" if zone.lower_m is None else f"{zone.lower_m:g} m above ground"
    high = "up" if zone.upper_m is None else f"to {zone.upper_m:g} m above ground"
    return f"from {low} {high}" + (f"; {zone.reason}" if zone.reason else "")


def _zones(doc: ET.Element, flight: Flight, options: ExportOptions) -> None:
    from .zones import in_area

    near = in_area(flight.zones, options.zone_margin_m)
    if not near:
        return
    style = ET.SubElement(doc, "Style", id="no-fly")
    line, fill = _ZONE_COLOURS
    ET.SubElement(ET.SubElement(style, "LineStyle"), "color").text = line
    ET.SubElement(ET.SubElement(style, "PolyStyle"), "color").text = fill
    folder = ET.SubElement(doc, "Folder")
    ET.SubElement(folder, "name").text = ZONE_FOLDER
    for z in near:
        mark = ET.SubElement(folder, "Placemark")
        ET.SubElement(mark, "name").text = z.zone.name
        ET.SubElement(mark, "description").text = _limits(z.zone)
        ET.SubElement(mark, "styleUrl").text = "#no-fly"
        parent = ET.SubElement(mark, "MultiGeometry") if len(z.polygons) > 1 else mark
        for poly in z.polygons:
            polygon = ET.SubElement(parent, "Polygon")
            _ring(polygon, "outerBoundaryIs", poly[0])
            for hole in poly[1:]:
                _ring(polygon, "innerBoundaryIs", hole)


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
        ET.SubElement(outage, "name").text = f"outage: {plural(len(stretches), 'stretch', 'stretches')}"
        ET.SubElement(outage, "styleUrl").text = "#outage"
        multi = ET.SubElement(outage, "MultiGeometry")
        for lat, lon, alt in stretches:
            _line(multi, lat, lon, alt)
    _zones(doc, flight, options)
    ET.indent(kml)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(kml, encoding="unicode") + "\n"
