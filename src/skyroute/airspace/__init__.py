"""Airspace zones from files, rasterised onto maps and volumes as blocked cells.

:func:`read` reads no-fly zones (GeoJSON, an ED-269 ``UASZoneList``, and a
GeoPackage or a Shapefile where pyogrio is installed) into an
:class:`Airspace`; :func:`apply` blocks the cells of a map or a volume that
each zone touches, between its floor and its ceiling, and returns what it did
as an :class:`AirspaceReport`. ``docs/airspace.md`` ("Zones from files")
states the rules.

Examples
--------
>>> import numpy as np
>>> from skyroute import QualityMap
>>> from skyroute.geo import GeoFrame
>>> zones = Airspace((Zone.circle_at("pad", lat=48.0, lon=11.0, radius_m=25.0),))
>>> qm = QualityMap.from_outage(np.zeros((10, 10), bool), 10.0, origin_m=(-50.0, -50.0), frame=GeoFrame.at(48.0, 11.0))
>>> blocked, report = apply(qm, zones)
>>> int(blocked.blocked.sum()), blocked.obstacles.names_at((5, 5))
(32, ['pad'])
"""

from __future__ import annotations

from ._raster import AirspaceReport, Placement, apply
from ._zones import REFERENCES, UNITS, Airspace, Zone, read

__all__ = ["REFERENCES", "UNITS", "Airspace", "AirspaceReport", "Placement", "Zone", "apply", "read"]
