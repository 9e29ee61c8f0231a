"""The geo frame of a map: where its metres lie on the Earth.

A map's frame is metric, ``x`` east and ``y`` north (``docs/planning.md``).
A :class:`GeoFrame` ties it to WGS84 in one of two ways:

- an *anchor*: the map frame's (0, 0) m is the WGS84 point ``(lat, lon)``,
  and the frame is the azimuthal equidistant projection centred there
  (``+proj=aeqd +lat_0=LAT +lon_0=LON +x_0=0 +y_0=0 +ellps=WGS84 +units=m``):
  distances and bearings from the anchor are true;
- a projected *CRS* (an EPSG code such as ``"EPSG:32632"``, or WKT) whose
  easting and northing, in metres, are the map frame.

Every conversion goes through pyproj (the ``geo`` extra).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import InvalidInputError, MissingExtraError, extra_module

__all__ = ["GeoFrame", "check_latlon"]


def _pyproj():
    return extra_module("pyproj", "geo", "geographic coordinates need")


def check_latlon(lat, lon, what: str = "the point") -> tuple[float, float]:
    """Return ``(lat, lon)`` as floats in degrees, or raise if they are not a WGS84 position."""
    try:
        la, lo = float(lat), float(lon)
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"{what} must be a latitude and a longitude in degrees, got {lat!r}, {lon!r}."
        ) from None
    if not (math.isfinite(la) and -90.0 <= la <= 90.0):
        raise InvalidInputError(f"the latitude of {what} must be between -90 and 90 degrees, got {lat!r}.")
    if not (math.isfinite(lo) and -180.0 <= lo <= 180.0):
        raise InvalidInputError(f"the longitude of {what} must be between -180 and 180 degrees, got {lon!r}.")
    return la, lo


@functools.lru_cache(maxsize=32)
def _transformers(crs_text: str):
    pyproj = _pyproj()
    try:
        crs = pyproj.CRS.from_user_input(crs_text)
    except pyproj.exceptions.CRSError:
        raise InvalidInputError(f"unknown CRS {crs_text[:80]!r}.") from None
    wgs84 = pyproj.CRS.from_epsg(4326)
    return (
        pyproj.Transformer.from_crs(crs, wgs84, always_xy=True),
        pyproj.Transformer.from_crs(wgs84, crs, always_xy=True),
    )


@dataclass(frozen=True)
class GeoFrame:
    """Where a map's metric frame lies on the Earth: an anchor, or a projected CRS.

    Build one with :meth:`at` or :meth:`of_crs`, which check their input.

    Attributes
    ----------
    anchor : tuple of float or None
        ``(lat, lon)`` in degrees (WGS84) of the map frame's (0, 0) m.
    crs : str or None
        A projected CRS (``"EPSG:..."`` or WKT) whose easting and northing are
        the map frame, when there is no anchor.

    Examples
    --------
    >>> f = GeoFrame.at(48.0, 11.0)
    >>> lat, lon = f.to_latlon(1000.0, 0.0)
    >>> round(float(lat), 4), float(lon) > 11.0
    (48.0, True)
    """

    anchor: tuple[float, float] | None = None
    crs: str | None = None

    @classmethod
    def at(cls, lat: float, lon: float) -> GeoFrame:
        """The frame whose (0, 0) m is the WGS84 point ``(lat, lon)`` (azimuthal equidistant)."""
        la, lo = check_latlon(lat, lon, "the anchor")
        if abs(la) == 90.0:
            raise InvalidInputError("the anchor cannot be a pole, where east and north are not defined.")
        return cls(anchor=(la, lo))

    @classmethod
    def of_crs(cls, crs: str) -> GeoFrame:
        """The frame of a projected CRS in metres (``"EPSG:32632"``, or WKT)."""
        pyproj = _pyproj()
        text = str(crs).strip()
        try:
            parsed = pyproj.CRS.from_user_input(text)
        except pyproj.exceptions.CRSError:
            raise InvalidInputError(
                f"unknown CRS {text[:80]!r}; give an EPSG code such as 'EPSG:32632', or WKT."
            ) from None
        if not parsed.is_projected:
            raise InvalidInputError(
                f"the CRS {parsed.name!r} is not projected (its axes are degrees); the map frame needs metres, "
                "so give a projected CRS such as a UTM zone, or an anchor."
            )
        units = {axis.unit_name for axis in parsed.axis_info}
        if units - {"metre", "meter"}:
            raise InvalidInputError(f"the CRS {parsed.name!r} is not in metres (its axes are in {', '.join(units)}).")
        return cls(crs=text)

    @classmethod
    def from_dict(cls, data: Any) -> GeoFrame:
        """Read the form :meth:`to_dict` writes; raise on anything else."""
        if not isinstance(data, dict):
            raise InvalidInputError("a geo frame must be a table with 'anchor' or 'crs'.")
        if ("anchor" in data) == ("crs" in data):
            raise InvalidInputError("a geo frame has either an 'anchor' [lat, lon] or a 'crs', not both or neither.")
        if "anchor" in data:
            try:
                lat, lon = data["anchor"]
            except (TypeError, ValueError):
                raise InvalidInputError(f"the anchor must be [lat, lon] in degrees, got {data['anchor']!r}.") from None
            return cls.at(lat, lon)
        try:
            return cls.of_crs(data["crs"])
        except MissingExtraError:
            return cls(crs=str(data["crs"]))  # kept as written; checked when first used

    def to_dict(self) -> dict:
        """``{"anchor": [lat, lon]}`` or ``{"crs": ...}``, JSON-ready."""
        if self.anchor is not None:
            return {"anchor": [self.anchor[0], self.anchor[1]]}
        return {"crs": self.crs}

    @property
    def proj_text(self) -> str:
        """The frame's CRS as pyproj reads it."""
        if self.anchor is not None:
            lat, lon = self.anchor
            return f"+proj=aeqd +lat_0={lat!r} +lon_0={lon!r} +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs"
        assert self.crs is not None
        return self.crs

    def wkt(self) -> str:
        """The frame's CRS as WKT (for GeoTIFF)."""
        return _pyproj().CRS.from_user_input(self.proj_text).to_wkt()

    def to_latlon(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        """WGS84 ``(lat, lon)`` in degrees of map-frame points ``(x_m, y_m)``."""
        inverse, _ = _transformers(self.proj_text)
        lon, lat = inverse.transform(np.asarray(x_m, dtype=float), np.asarray(y_m, dtype=float))
        return np.asarray(lat, dtype=float), np.asarray(lon, dtype=float)

    def from_latlon(self, lat, lon) -> tuple[np.ndarray, np.ndarray]:
        """Map-frame ``(x_m, y_m)`` of WGS84 points; raise if a point is not a WGS84 position."""
        lat_a = np.atleast_1d(np.asarray(lat, dtype=float))
        lon_a = np.atleast_1d(np.asarray(lon, dtype=float))
        for la, lo in zip(lat_a.ravel(), lon_a.ravel(), strict=True):
            check_latlon(float(la), float(lo))
        _, forward = _transformers(self.proj_text)
        x, y = forward.transform(lon_a, lat_a)
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        if not (np.isfinite(x).all() and np.isfinite(y).all()):
            raise InvalidInputError("a point lies where the map's projection is not defined.")
        return x.reshape(np.shape(lat)), y.reshape(np.shape(lat))
