"""No-fly zones read from files: GeoJSON, an ED-269 UASZoneList, a GeoPackage or a Shapefile.

A zone is an area in WGS 84 (a polygon or a multipolygon, holes kept, or a
circle) with a floor and a ceiling. What a file may say, and how each field
is read (``docs/airspace.md``, "Zones from files"):

- GeoJSON (RFC 7946, WGS 84 lon/lat; a ``crs`` member of the 2008 draft is
  reprojected): a FeatureCollection (or one Feature) of Polygon and
  MultiPolygon features, or Points with a ``radius_m`` property (a circle,
  which GeoJSON lacks). Properties: ``name`` (or ``identifier``), ``reason``,
  and the limits, either ``lower_m`` / ``upper_m`` in metres or ED-269's
  ``lowerLimit`` / ``upperLimit`` in ``uomDimensions`` (``M`` or ``FT``),
  each above the datum of ``lowerVerticalReference`` /
  ``upperVerticalReference`` (``AGL``, the default, or ``AMSL``).
- ED-269 (EUROCAE ED-269, a ``UASZoneList``): ``features`` whose
  ``geometry`` is a list of zone volumes, each with its ``horizontalProjection``
  (a Polygon, or a Circle of ``center`` [lon, lat] and ``radius`` in metres)
  and its limits; each volume is a zone.
- GeoPackage and Shapefile (pyogrio): one layer of polygons with the same
  fields as GeoJSON's properties, reprojected from the layer's CRS.

A missing limit is no limit: no floor (from the ground) or no ceiling.
Heights above the WGS 84 ellipsoid (``WGS84``) are refused: they differ from
AMSL by the geoid's undulation, and skyroute has no geoid model.
"""

from __future__ import annotations

import json
import math
import os
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._damage import DAMAGED
from .._memory import check_file_size
from ..config import MAX_SITES_BYTES
from ..errors import InvalidInputError, MissingExtraError, extra_module, shown
from ..rules import _finite

__all__ = ["REFERENCES", "UNITS", "Airspace", "Zone", "read"]

#: ED-269's units of a limit (``uomDimensions``), as metres per unit.
UNITS: dict[str, float] = {"M": 1.0, "FT": 0.3048}

#: The datums a limit may be above (``lowerVerticalReference``, ``upperVerticalReference``), and what each is.
REFERENCES: dict[str, str] = {
    "AGL": "above the ground",
    "AMSL": "above mean sea level (needs the ground's elevation, ground_amsl_m)",
}

#: Suffixes read as JSON (GeoJSON or ED-269), and those read through pyogrio.
JSON_SUFFIXES = (".geojson", ".json")
OGR_SUFFIXES = (".gpkg", ".shp")

#: A circle's polygon (kept as its geometry for figures and pages): vertices a quarter circle.
_CIRCLE_QUAD_SEGS = 16


def _shapely():
    return extra_module("shapely", "geo", "no-fly zones need")


@dataclass(frozen=True)
class Zone:
    """One no-fly zone: an area in WGS 84 between a floor and a ceiling.

    Attributes
    ----------
    name : str
        What a message calls it.
    geometry : shapely Polygon or MultiPolygon
        The area in WGS 84 (x = lon, y = lat, degrees); a circle's is a polygon of it.
    lower_m, upper_m : float or None
        Floor and ceiling in metres above `lower_ref` / `upper_ref`; None: none.
    lower_ref, upper_ref : str
        The datum of each limit, a key of :data:`REFERENCES`.
    circle : tuple of float or None
        ``(lat, lon, radius_m)`` when the zone is a circle.
    reason : str or None
        Why it is closed, as the file says.
    source : str
        The file's name (and the feature's place in it).
    repaired : bool
        Whether its polygon was invalid (self-intersecting) and repaired with
        shapely's ``make_valid``.
    """

    name: str
    geometry: Any
    lower_m: float | None = None
    upper_m: float | None = None
    lower_ref: str = "AGL"
    upper_ref: str = "AGL"
    circle: tuple[float, float, float] | None = None
    reason: str | None = None
    source: str = ""
    repaired: bool = False

    def __post_init__(self) -> None:
        for ref in (self.lower_ref, self.upper_ref):
            if ref not in REFERENCES:
                raise InvalidInputError(
                    f"the zone {self.name!r}: unknown vertical reference {ref!r}; use {' or '.join(REFERENCES)}."
                )
        for value, what in ((self.lower_m, "lower"), (self.upper_m, "upper")):
            if value is not None and not math.isfinite(value):
                raise InvalidInputError(f"the zone {self.name!r}: its {what} limit must be a finite number of metres.")
        if (
            self.lower_m is not None
            and self.upper_m is not None
            and self.lower_ref == self.upper_ref
            and self.upper_m < self.lower_m
        ):
            raise InvalidInputError(
                f"the zone {self.name!r}: its upper limit {self.upper_m:g} m is below its lower limit "
                f"{self.lower_m:g} m ({self.lower_ref})."
            )

    @classmethod
    def circle_at(cls, name: str, lat: float, lon: float, radius_m: float, **limits) -> Zone:
        """A circular zone of `radius_m` metres around the WGS 84 point ``(lat, lon)``."""
        from ..geo import GeoFrame, check_latlon

        la, lo = check_latlon(lat, lon, f"the centre of the zone {name!r}")
        try:
            r = float(radius_m)
        except (TypeError, ValueError):
            r = math.nan
        if not (math.isfinite(r) and r > 0):
            raise InvalidInputError(f"the zone {name!r}: its radius_m must be a positive number of metres.")
        if abs(la) == 90.0:  # its azimuthal equidistant frame needs an east and a north
            raise InvalidInputError(f"the zone {name!r}: a circle's centre cannot be a pole.")
        shapely = _shapely()
        local = GeoFrame.at(la, lo)  # distances from the centre are true in its azimuthal equidistant frame
        disc = shapely.Point(0.0, 0.0).buffer(r, quad_segs=_CIRCLE_QUAD_SEGS)
        geometry = shapely.transform(disc, lambda xy: _lonlat(local, xy))
        return cls(name, geometry, circle=(la, lo, r), **limits)

    def limits_agl(self, ground_amsl_m: float | None) -> tuple[float, float]:
        """Floor and ceiling above the ground, metres (-inf / inf where none); AMSL needs `ground_amsl_m`."""
        lo = self._agl(self.lower_m, self.lower_ref, ground_amsl_m, -math.inf)
        hi = self._agl(self.upper_m, self.upper_ref, ground_amsl_m, math.inf)
        if hi < lo:
            raise InvalidInputError(
                f"the zone {self.name!r}: its upper limit ({hi:g} m above the ground) is below its lower limit "
                f"({lo:g} m)."
            )
        return lo, hi

    def _agl(self, value: float | None, ref: str, ground_amsl_m: float | None, none: float) -> float:
        if value is None:
            return none
        if ref == "AGL":
            return value
        if ground_amsl_m is None:
            raise InvalidInputError(
                f"the zone {self.name!r} has limits above mean sea level (AMSL), which need the ground's elevation; "
                "give it (ground_amsl_m), or limits above the ground (AGL)."
            )
        return value - float(ground_amsl_m)

    def limits_text(self) -> str:
        """Its floor and ceiling as a sentence says them: "0 to 120 m AGL", "from 50 m AMSL"."""
        lo = None if self.lower_m is None else f"{self.lower_m:g} m {self.lower_ref}"
        hi = None if self.upper_m is None else f"{self.upper_m:g} m {self.upper_ref}"
        if lo is None and hi is None:
            return "every height"
        if hi is None:
            return f"from {lo} up"
        if lo is None:
            return f"up to {hi}"
        if self.lower_ref == self.upper_ref:
            return f"{self.lower_m:g} to {self.upper_m:g} m {self.lower_ref}"
        return f"{lo} to {hi}"

    def __repr__(self) -> str:
        shape = "circle" if self.circle is not None else self.geometry.geom_type
        return f"Zone({self.name!r}, {shape}, {self.limits_text()})"


@dataclass(frozen=True)
class Airspace:
    """The zones read from one file or more, in order.

    Attributes
    ----------
    zones : tuple of Zone
    sources : tuple of str
        The files they came from.
    """

    zones: tuple[Zone, ...]
    sources: tuple[str, ...] = ()

    def __len__(self) -> int:
        return len(self.zones)

    def __iter__(self):
        return iter(self.zones)

    def __add__(self, other: Airspace) -> Airspace:
        return Airspace(self.zones + other.zones, self.sources + other.sources)

    @property
    def notes(self) -> tuple[str, ...]:
        """What reading them changed: the polygons repaired."""
        return tuple(
            f"the zone {z.name!r} ({z.source}) was self-intersecting; it was repaired with make_valid "
            "(its area is where the ring encloses, the crossing split into parts)."
            for z in self.zones
            if z.repaired
        )

    def __repr__(self) -> str:
        names = ", ".join(repr(z.name) for z in self.zones[:3]) + (", ..." if len(self.zones) > 3 else "")
        return f"Airspace({len(self.zones)} zone{'' if len(self.zones) == 1 else 's'}: {names})"


def _lonlat(frame, xy):
    """`xy` (an (n, 2) array of map-frame metres of `frame`) as WGS 84 lon/lat."""
    import numpy as np

    lat, lon = frame.to_latlon(xy[:, 0], xy[:, 1])
    return np.column_stack([lon, lat])


# -- Reading -----------------------------------------------------------------------------------------------


def read(path: str | os.PathLike) -> Airspace:
    """The no-fly zones of a GeoJSON, ED-269, GeoPackage or Shapefile file.

    Raises
    ------
    InvalidInputError
        On a file that is not one of these, is empty, or holds a zone that
        cannot be used (one sentence naming the file and the zone).
    MissingExtraError
        A GeoPackage or a Shapefile without pyogrio, or no shapely.

    Examples
    --------
    >>> import json, pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "zones.geojson"
    >>> pad = {"type": "Feature", "geometry": {"type": "Point", "coordinates": [11.0, 48.0]},
    ...        "properties": {"name": "helipad", "radius_m": 150, "upperLimit": 400, "uomDimensions": "FT"}}
    >>> _ = path.write_text(json.dumps({"type": "FeatureCollection", "features": [pad]}))
    >>> read(path).zones
    (Zone('helipad', circle, up to 121.92 m AGL),)
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in JSON_SUFFIXES + OGR_SUFFIXES:
        raise InvalidInputError(f"{p}: not a zones file skyroute reads; use {', '.join(JSON_SUFFIXES + OGR_SUFFIXES)}.")
    if not p.is_file():
        raise InvalidInputError(f"{p}: no such zones file.")
    check_file_size(p, MAX_SITES_BYTES, "a zones file", InvalidInputError)
    zones = _read_json(p) if suffix in JSON_SUFFIXES else _read_ogr(p)
    if not zones:
        raise InvalidInputError(f"{p}: the file holds no zones.")
    return Airspace(tuple(zones), (p.name,))


def _read_json(p: Path) -> list[Zone]:
    try:
        text = p.read_text(encoding="utf-8")
    except DAMAGED:
        raise InvalidInputError(f"{p}: not a readable text file (GeoJSON is UTF-8 JSON).") from None
    if not text.strip():
        raise InvalidInputError(f"{p}: the file is empty.")
    try:
        doc = json.loads(text, parse_constant=_not_json)
    except DAMAGED:
        raise InvalidInputError(f"{p}: not GeoJSON (the file is not JSON).") from None
    if not isinstance(doc, dict):
        raise InvalidInputError(f"{p}: not GeoJSON (a FeatureCollection or a Feature) nor an ED-269 UASZoneList.")
    if doc.get("type") == "Feature":
        features = [doc]
    elif isinstance(doc.get("features"), list):
        features = doc["features"]
    else:
        raise InvalidInputError(f"{p}: not GeoJSON (a FeatureCollection or a Feature) nor an ED-269 UASZoneList.")
    crs = _json_crs(p, doc)
    zones: list[Zone] = []
    for n, feature in enumerate(features):
        where = f"{p}: feature {n}"
        if not isinstance(feature, dict):
            raise InvalidInputError(f"{where} is not an object.")
        if isinstance(feature.get("geometry"), list):  # ED-269: a feature's geometry is a list of volumes
            zones.extend(_ed269_zones(p, n, feature))
        elif feature.get("type") == "Feature":
            zones.append(_geojson_zone(p, n, feature, crs))
        else:
            raise InvalidInputError(f"{where} is neither a GeoJSON Feature nor an ED-269 zone.")
    return zones


def _not_json(word: str):
    """Python's json reads NaN and Infinity, which JSON (RFC 8259) does not have: refuse them."""
    raise ValueError(f"{word} is not JSON")


def _json_crs(p: Path, doc: dict) -> str | None:
    """The CRS a GeoJSON of the 2008 draft names (None: WGS 84 lon/lat, as RFC 7946 says)."""
    crs = doc.get("crs")
    if crs is None:
        return None
    try:
        name = str(crs["properties"]["name"])
    except (KeyError, TypeError):
        raise InvalidInputError(f"{p}: its crs member must name a CRS, as {{'type': 'name', ...}}.") from None
    if name.upper().replace("::", ":").endswith(("CRS84", "OGC:1.3:CRS84", "EPSG:4326")):
        return None  # WGS 84; GeoJSON's axis order is lon/lat whatever the name says
    return name


def _text(props: dict, *keys: str) -> str | None:
    for key in keys:
        value = props.get(key)
        if isinstance(value, list):  # ED-269's reason is a list of codes
            value = ", ".join(str(v) for v in value) if value else None
        if value is not None and str(value).strip():
            return str(value).strip()
    return None


def _number(where: str, props: dict, key: str) -> float | None:
    value = props.get(key)
    if value is None:
        return None
    try:
        return _finite(f"{where}: {key}", value)
    except OverflowError:  # an integer past a float's range
        raise InvalidInputError(f"{where}: {key} must be a finite number, got {shown(value)}.") from None


def _reference(where: str, props: dict, key: str) -> str:
    ref = props.get(key, "AGL")
    if ref is None:
        return "AGL"
    ref = str(ref).strip().upper()
    if ref == "WGS84":
        raise InvalidInputError(
            f"{where}: {key} WGS84 (above the ellipsoid) differs from AMSL by the geoid's undulation, and skyroute "
            "has no geoid model; give the limit above the ground (AGL) or mean sea level (AMSL)."
        )
    if ref not in REFERENCES:
        raise InvalidInputError(f"{where}: unknown {key} {ref!r}; use {' or '.join(REFERENCES)}.")
    return ref


def _limits(where: str, props: dict) -> dict[str, Any]:
    """The floor and ceiling a feature's (or an ED-269 volume's) fields give, in metres, and their datums."""
    out: dict[str, Any] = {}
    factor = None
    for side in ("lower", "upper"):
        metres = _number(where, props, f"{side}_m")
        given = _number(where, props, f"{side}Limit")
        if metres is not None and given is not None:
            raise InvalidInputError(f"{where}: give {side}_m (metres) or {side}Limit (in uomDimensions), not both.")
        if given is not None:
            if factor is None:
                unit = props.get("uomDimensions")
                if unit is None:
                    raise InvalidInputError(
                        f"{where}: {side}Limit needs its unit, uomDimensions ({' or '.join(UNITS)})."
                    )
                key = str(unit).strip().upper()
                if key not in UNITS:
                    raise InvalidInputError(f"{where}: unknown uomDimensions {unit!r}; use {' or '.join(UNITS)}.")
                factor = UNITS[key]
            metres = given * factor
        out[f"{side}_m"] = metres
        out[f"{side}_ref"] = _reference(where, props, f"{side}VerticalReference")
    return out


def _made(where: str, make, name: str, *args, **kwargs) -> Zone:
    """The zone ``make(name, ...)`` builds, its refusal said with the feature's place in the file."""
    try:
        return make(name, *args, **kwargs)
    except InvalidInputError as err:
        text = str(err)
        prefix = f"the zone {name!r}: "
        raise InvalidInputError(f"{where}: {text[len(prefix) :] if text.startswith(prefix) else text}") from None


def _geojson_zone(p: Path, n: int, feature: dict, crs: str | None) -> Zone:
    props = feature.get("properties") or {}
    if not isinstance(props, dict):
        raise InvalidInputError(f"{p}: feature {n}: its properties must be an object.")
    name = _text(props, "name", "identifier") or f"zone {n + 1}"
    where = f"{p}: feature {n} ({name!r})"
    limits = _limits(where, props)
    reason = _text(props, "reason")
    source = f"{p.name} #{n}"
    geom = feature.get("geometry")
    if not isinstance(geom, dict):
        raise InvalidInputError(f"{where} has no geometry.")
    kind = geom.get("type")
    if kind == "Point":
        radius = _number(where, props, "radius_m")
        if radius is None:
            raise InvalidInputError(f"{where} is a Point without radius_m; a circular zone needs its radius in metres.")
        lon, lat = _point(where, geom.get("coordinates"), crs)
        return _made(where, Zone.circle_at, name, lat, lon, radius, reason=reason, source=source, **limits)
    if kind not in ("Polygon", "MultiPolygon"):
        raise InvalidInputError(f"{where} is a {kind}; a zone is a Polygon, a MultiPolygon, or a Point with radius_m.")
    return _area_zone(where, name, _shape(where, geom), crs, reason=reason, source=source, **limits)


def _shape(where: str, geom: dict):
    """The shapely geometry of a GeoJSON Polygon or MultiPolygon `geom`, or one sentence."""
    shapely = _shapely()
    try:
        with warnings.catch_warnings():  # a coordinate past a float (1e999): refused by _in_wgs84, not warned
            warnings.simplefilter("ignore", RuntimeWarning)
            return shapely.geometry.shape(geom)
    except (*DAMAGED, shapely.errors.GEOSException, AttributeError):
        raise InvalidInputError(
            f"{where}: its {geom.get('type')} coordinates are not rings of [lon, lat] positions."
        ) from None


def _area_zone(where: str, name: str, shape, crs: str | None, **fields) -> Zone:
    """The zone of the polygonal `shape` (in `crs`; None: WGS 84), made valid and said so."""
    shape, repaired = _valid(where, _in_wgs84(where, shape, crs))
    return _made(where, Zone, name, shape, repaired=repaired, **fields)


def _point(where: str, coords, crs: str | None) -> tuple[float, float]:
    shapely = _shapely()
    try:
        x, y = float(coords[0]), float(coords[1])
    except (*DAMAGED, AttributeError):
        raise InvalidInputError(f"{where}: a Point's coordinates are [lon, lat].") from None
    with warnings.catch_warnings():  # as in _shape
        warnings.simplefilter("ignore", RuntimeWarning)
        point = shapely.Point(x, y)
    point = _in_wgs84(where, point, crs)
    return point.x, point.y


def _in_wgs84(where: str, shape, crs: str | None):
    """`shape` in WGS 84 lon/lat: reprojected from `crs` (None: it is already), and checked to be on the Earth."""
    import numpy as np

    shapely = _shapely()
    if crs is not None:
        from ..geo import _transformers

        to_wgs84, _ = _transformers(crs)
        shape = shapely.transform(shape, lambda xy: np.column_stack(to_wgs84.transform(xy[:, 0], xy[:, 1])))
    xy = shapely.get_coordinates(shape)
    lon, lat = xy[:, 0], xy[:, 1]
    if xy.size == 0 or not (np.isfinite(xy).all() and (np.abs(lat) <= 90.0).all() and (np.abs(lon) <= 180.0).all()):
        raise InvalidInputError(
            f"{where}: its coordinates are not WGS 84 longitudes and latitudes"
            + (" once reprojected." if crs is not None else " (GeoJSON is lon/lat, RFC 7946).")
        )
    return shape


def _valid(where: str, shape) -> tuple[Any, bool]:
    """`shape` as a valid polygonal geometry, and whether it had to be repaired (``make_valid``)."""
    shapely = _shapely()
    repaired = not shape.is_valid
    if repaired:
        shape = shapely.make_valid(shape, method="structure", keep_collapsed=False)
    if shape.is_empty or shape.area <= 0.0 or shape.geom_type not in ("Polygon", "MultiPolygon"):
        raise InvalidInputError(f"{where}: its polygon encloses no area.")
    return shape, repaired


def _ed269_zones(p: Path, n: int, feature: dict) -> list[Zone]:
    """The zones of an ED-269 feature: one a volume of its ``geometry`` list."""
    base = _text(feature, "name", "identifier") or f"zone {n + 1}"
    reason = _text(feature, "reason")
    volumes = feature["geometry"]
    if not volumes:
        raise InvalidInputError(f"{p}: feature {n} ({base!r}) has no geometry.")
    zones = []
    for k, volume in enumerate(volumes):
        name = base if len(volumes) == 1 else f"{base} #{k + 1}"
        where = f"{p}: feature {n} ({name!r})"
        if not isinstance(volume, dict) or not isinstance(volume.get("horizontalProjection"), dict):
            raise InvalidInputError(f"{where}: a volume of an ED-269 zone needs its horizontalProjection.")
        limits = _limits(where, volume)
        proj = volume["horizontalProjection"]
        source = f"{p.name} #{n}" + ("" if len(volumes) == 1 else f".{k}")
        kind = proj.get("type")
        if kind == "Circle":
            centre, radius = proj.get("center"), _number(where, proj, "radius")
            if radius is None:
                raise InvalidInputError(f"{where}: an ED-269 Circle needs its radius in metres.")
            lon, lat = _point(where, centre, None)
            zones.append(_made(where, Zone.circle_at, name, lat, lon, radius, reason=reason, source=source, **limits))
            continue
        if kind not in ("Polygon", "MultiPolygon"):
            raise InvalidInputError(f"{where}: its horizontalProjection is a {kind}; ED-269's are Polygon and Circle.")
        zones.append(_area_zone(where, name, _shape(where, proj), None, reason=reason, source=source, **limits))
    return zones


def _read_ogr(p: Path) -> list[Zone]:
    """The zones of the first layer of a GeoPackage or a Shapefile (pyogrio), reprojected to WGS 84."""
    try:
        import pyogrio.raw
        from pyogrio.errors import DataSourceError
    except ImportError:
        raise MissingExtraError(
            f"{p}: reading a GeoPackage or a Shapefile needs pyogrio, which is not installed: "
            "pip install 'skyroute[geo]'; or give the zones as GeoJSON."
        ) from None
    shapely = _shapely()
    try:
        meta, _, wkb, columns = pyogrio.raw.read(p)
    except (DataSourceError, *DAMAGED):
        raise InvalidInputError(
            f"{p}: not a readable {'GeoPackage' if p.suffix.lower() == '.gpkg' else 'Shapefile'}."
        ) from None
    crs = meta.get("crs")
    if crs is not None and _json_crs(p, {"crs": {"properties": {"name": crs}}}) is None:
        crs = None
    fields = [str(f) for f in meta.get("fields", [])]
    zones = []
    for n, blob in enumerate(wkb if wkb is not None else []):
        props = {f: _plain(col[n]) for f, col in zip(fields, columns, strict=True)}
        name = _text(props, "name", "identifier") or f"zone {n + 1}"
        where = f"{p}: feature {n} ({name!r})"
        if blob is None:
            raise InvalidInputError(f"{where} has no geometry.")
        shape = shapely.from_wkb(blob)
        if shape.geom_type not in ("Polygon", "MultiPolygon"):
            raise InvalidInputError(f"{where} is a {shape.geom_type}; a zone of a {p.suffix} layer is a polygon.")
        limits = _limits(where, props)
        zones.append(
            _area_zone(where, name, shape, crs, reason=_text(props, "reason"), source=f"{p.name} #{n}", **limits)
        )
    return zones


def _plain(value):
    """A field's value as JSON would hold it (numpy scalars as Python's; an empty number as None)."""
    if hasattr(value, "item"):
        value = value.item()
    if isinstance(value, float) and math.isnan(value):
        return None
    return value
