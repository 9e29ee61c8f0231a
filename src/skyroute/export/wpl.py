"""MAVLink plain-text missions, ``QGC WPL 110`` (tab-separated; line 0 is the home position)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .options import (
    MAV_CMD_NAV_LAND,
    MAV_CMD_NAV_TAKEOFF,
    MAV_CMD_NAV_WAYPOINT,
    MAV_FRAME_GLOBAL,
    MAV_FRAME_GLOBAL_RELATIVE_ALT,
    ExportOptions,
)

if TYPE_CHECKING:
    from .flight import Flight

SUFFIXES = (".waypoints", ".txt")

#: What the page's download button says.
LABEL = "WPL"
MEDIA_TYPE = "text/plain"


def _line(seq: int, current: int, frame: int, command: int, lat: float, lon: float, alt: float) -> str:
    # INDEX CURRENT_WP COORD_FRAME COMMAND PARAM1..4 LAT LON ALT AUTOCONTINUE; 1e-8 degree is about a millimetre.
    return "\t".join([str(seq), str(current), str(frame), str(command), "0", "0", "0", "0",
                      f"{lat:.8f}", f"{lon:.8f}", f"{alt:.3f}", "1"])  # fmt: skip


def render(flight: Flight, options: ExportOptions) -> str:
    lat = [float(v) for v in flight.lat]
    lon = [float(v) for v in flight.lon]
    alt = [float(v) for v in flight.alt_m]
    lines = ["QGC WPL 110", _line(0, 1, MAV_FRAME_GLOBAL, MAV_CMD_NAV_WAYPOINT, lat[0], lon[0], options.home_amsl_m)]
    frame = MAV_FRAME_GLOBAL_RELATIVE_ALT
    if options.takeoff:
        lines.append(_line(len(lines) - 1, 0, frame, MAV_CMD_NAV_TAKEOFF, lat[0], lon[0], alt[0]))
    for la, lo, al in zip(lat, lon, alt, strict=True):
        lines.append(_line(len(lines) - 1, 0, frame, MAV_CMD_NAV_WAYPOINT, la, lo, al))
    if options.land:
        lines.append(_line(len(lines) - 1, 0, MAV_FRAME_GLOBAL_RELATIVE_ALT, MAV_CMD_NAV_LAND, lat[-1], lon[-1], 0.0))
    return "\n".join(lines) + "\n"
