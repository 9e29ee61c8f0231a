"""The hexagonal 19-site, 57-cell network and its wrap-around copies.

Angles are counterclockwise from the x axis (east), as TR 38.901's global
coordinate system. Sites: one at the origin, ring 1 at ISD on azimuths
30 + 60k degrees, ring 2 at 2 ISD on 30 + 60k and at sqrt(3) ISD on 60k
degrees. With this orientation the sector boresights 30, 150 and 270 degrees
point at neighbouring sites, as the clover-leaf tiling needs.

Wrap-around (ITU-R M.2101, Attachment 2): six copies of the 19-site cluster,
each shifted by a vector of length sqrt(19) ISD; every link uses the copy of
its site nearest the UAV, so that each site sees the same surroundings.
"""

from __future__ import annotations

import math

import numpy as np

#: Sector boresights of the clover-leaf layout, degrees.
DEFAULT_BORESIGHTS_DEG = (30.0, 150.0, 270.0)

# Cluster shifts in units of (sqrt(3) ISD, ISD); they are +-v1, +-v2, +-(v1 + v2)
# with v1 = (-1, -4) and v2 = (-1.5, 3.5), lattice vectors of the site grid.
_SHIFTS = ((-1.0, -4.0), (1.0, 4.0), (-1.5, 3.5), (1.5, -3.5), (-2.5, -0.5), (2.5, 0.5))


def hex19_sites(isd_m: float) -> np.ndarray:
    """Site positions ``(19, 2)`` in metres: centre, ring 1, ring 2.

    Examples
    --------
    >>> s = hex19_sites(500.0)
    >>> s.shape, s[0].tolist()
    ((19, 2), [0.0, 0.0])
    >>> round(float(np.hypot(*s[1])), 6), round(float(np.hypot(*s[7])), 6)
    (500.0, 1000.0)
    """
    sites = [(0.0, 0.0)]
    for k in range(6):
        a = math.radians(30.0 + 60.0 * k)
        sites.append((isd_m * math.cos(a), isd_m * math.sin(a)))
    for k in range(6):
        a = math.radians(30.0 + 60.0 * k)
        sites.append((2 * isd_m * math.cos(a), 2 * isd_m * math.sin(a)))
        b = math.radians(60.0 * k + 60.0)
        sites.append((math.sqrt(3) * isd_m * math.cos(b), math.sqrt(3) * isd_m * math.sin(b)))
    return np.array(sites)


#: Layouts by name: each maps the ISD (m) to the site positions.
LAYOUTS = {"hex19": hex19_sites}


def wrap_shifts(isd_m: float, wrap_around: bool) -> np.ndarray:
    """Shift vectors ``(K, 2)`` of the cluster copies, the unshifted one first."""
    shifts = [(0.0, 0.0)]
    if wrap_around:
        shifts += [(sx * math.sqrt(3) * isd_m, sy * isd_m) for sx, sy in _SHIFTS]
    return np.array(shifts)
