"""Flights out: QGroundControl ``.plan``, MAVLink WPL, GeoJSON, KML and CSV.

One module a format, each with ``SUFFIXES`` and ``render(flight, options) ->
str``; `FORMATS` lists them. :func:`write` validates nothing itself: callers
check the output path before the work (``skyroute._atomic.check_output``).

Examples
--------
>>> import numpy as np, skyroute
>>> from skyroute.geo import GeoFrame
>>> qm = skyroute.QualityMap.from_outage(np.zeros((5, 5), bool)).with_frame(GeoFrame.at(48.0, 11.0))
>>> t = skyroute.plan(qm, (0, 0), (4, 2))
>>> flight = build_flight(plan_of(qm, t), alt_m=100.0)
>>> flight.states, flight.n_waypoints
(5, 3)
>>> render(flight, "wpl").splitlines()[0]
'QGC WPL 110'
"""

from __future__ import annotations

import os
from types import ModuleType

from .._atomic import write_text
from ..errors import InvalidInputError
from . import csv, geojson, kml, qgc, wpl
from .flight import Flight, FlightPlan, build_flight, flight_document, plan_of, read_flight_document
from .options import FIRMWARES, ExportOptions

__all__ = [
    "FORMATS",
    "ExportOptions",
    "FIRMWARES",
    "Flight",
    "FlightPlan",
    "build_flight",
    "flight_document",
    "format_of",
    "plan_of",
    "read_flight_document",
    "render",
    "suffixes",
    "write",
]

#: Formats by name, each a module with SUFFIXES and render().
FORMATS: dict[str, ModuleType] = {"plan": qgc, "wpl": wpl, "geojson": geojson, "kml": kml, "csv": csv}


def suffixes() -> tuple[str, ...]:
    """Every suffix an export may have."""
    return tuple(s for module in FORMATS.values() for s in module.SUFFIXES)


def format_of(path: str | os.PathLike, fmt: str | None = None) -> str:
    """The format to write: `fmt` if given (checked against the suffix), else the one the suffix names."""
    suffix = os.path.splitext(str(path))[1].lower()
    if fmt is not None:
        if fmt not in FORMATS:
            raise InvalidInputError(f"unknown export format {fmt!r}; choose one of: {', '.join(FORMATS)}.")
        if str(path) != "-" and suffix not in FORMATS[fmt].SUFFIXES:
            named = " or ".join(FORMATS[fmt].SUFFIXES)
            raise InvalidInputError(f"{path}: a {fmt} export is named {named}, not {suffix or 'without a suffix'}.")
        return fmt
    for name, module in FORMATS.items():
        if suffix in module.SUFFIXES:
            return name
    raise InvalidInputError(
        f"{path}: cannot tell the export format from {suffix or 'no suffix'!r}; use one of {', '.join(suffixes())}."
    )


def render(flight: Flight, fmt: str, options: ExportOptions | None = None) -> str:
    """The text of `flight` in format `fmt` (a key of `FORMATS`)."""
    if fmt not in FORMATS:
        raise InvalidInputError(f"unknown export format {fmt!r}; choose one of: {', '.join(FORMATS)}.")
    return FORMATS[fmt].render(flight, options or ExportOptions())


def write(flight: Flight, path: str | os.PathLike, fmt: str | None = None, options: ExportOptions | None = None) -> str:
    """Write `flight` to `path` atomically (``-``: standard output); returns the format written."""
    name = format_of(path, fmt)
    write_text(path, render(flight, name, options))
    return name
