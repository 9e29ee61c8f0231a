"""Flights out: QGroundControl ``.plan``, MAVLink WPL, GeoJSON, KML and CSV.

One module a format, each with ``SUFFIXES`` (lower case, with the dot),
``LABEL`` (what a download button says), ``MEDIA_TYPE`` and ``render(flight,
options) -> str``; `FORMATS` lists them, and every help text, the web app's
downloads and their media types are read from it. The format modules import
no NumPy, and the flight's names load on first use, so that a command's
``--help`` reads `FORMATS` without them. :func:`write` validates nothing
itself: callers check the output path before the work
(``skyroute._atomic.check_output``).

Examples
--------
>>> import numpy as np, skyroute
>>> from skyroute.export import build_flight, plan_of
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

import importlib
import os
from types import ModuleType
from typing import TYPE_CHECKING

from .._atomic import write_text
from ..errors import InvalidInputError
from . import csv, geojson, kml, qgc, wpl
from .options import FIRMWARES, ExportOptions

if TYPE_CHECKING:  # loaded on first use (`__getattr__`): the flight needs NumPy and the planners' grids
    from .flight import Flight, FlightPlan, build_flight, flight_document, plan_of, read_flight_document

__all__ = [
    "FORMATS",
    "ExportOptions",
    "FIRMWARES",
    "Flight",
    "FlightPlan",
    "build_flight",
    "flight_document",
    "format_of",
    "notes",
    "plan_of",
    "read_flight_document",
    "render",
    "suffix_list",
    "suffixes",
    "write",
]

_FLIGHT_NAMES = ("Flight", "FlightPlan", "build_flight", "flight_document", "plan_of", "read_flight_document")


def __getattr__(name: str):
    if name in _FLIGHT_NAMES:
        value = getattr(importlib.import_module(".flight", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


#: Formats by name, each a module with SUFFIXES, LABEL, MEDIA_TYPE and render(): the one list of them.
FORMATS: dict[str, ModuleType] = {"plan": qgc, "wpl": wpl, "geojson": geojson, "kml": kml, "csv": csv}


def suffixes() -> tuple[str, ...]:
    """Every suffix an export may have."""
    return tuple(s for module in FORMATS.values() for s in module.SUFFIXES)


def suffix_list(names: bool = False) -> str:
    """The formats in words for a help text: ``.plan, .waypoints, ... or .csv`` (`names`: ``plan, wpl, ... or csv``).

    Examples
    --------
    >>> suffix_list(names=True)
    'plan, wpl, geojson, kml or csv'
    """
    words = list(FORMATS) if names else [module.SUFFIXES[0] for module in FORMATS.values()]
    return ", ".join(words[:-1]) + " or " + words[-1]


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


def notes(flight: Flight, fmt: str, options: ExportOptions | None = None) -> list[str]:
    """Sentences on what an export of `flight` in format `fmt` leaves out or writes otherwise (its no-fly zones)."""
    from .zones import notes as zone_notes

    return zone_notes(flight.zones, fmt, (options or ExportOptions()).zone_margin_m)


def write(flight: Flight, path: str | os.PathLike, fmt: str | None = None, options: ExportOptions | None = None) -> str:
    """Write `flight` to `path` atomically (``-``: standard output); returns the format written."""
    name = format_of(path, fmt)
    write_text(path, render(flight, name, options))
    return name
