"""CSV waypoints: seq, lat, lon, alt_m, x_m, y_m, sinr_db, outage, t_s."""

from __future__ import annotations

import csv
import io
import math
from typing import TYPE_CHECKING

from .options import ExportOptions

if TYPE_CHECKING:
    from .flight import Flight

SUFFIXES = (".csv",)

#: What the page's download button says.
LABEL = "CSV"
MEDIA_TYPE = "text/csv"  # RFC 4180, section 3
COLUMNS = ("seq", "lat", "lon", "alt_m", "x_m", "y_m", "sinr_db", "outage", "t_s")


def render(flight: Flight, options: ExportOptions) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(COLUMNS)
    for k in range(flight.n_waypoints):
        sinr = float(flight.sinr_db[k])
        writer.writerow(
            [
                k,
                f"{flight.lat[k]:.9f}",
                f"{flight.lon[k]:.9f}",
                f"{flight.alt_m[k]:.3f}",
                f"{flight.x_m[k]:.3f}",
                f"{flight.y_m[k]:.3f}",
                "" if math.isnan(sinr) else f"{sinr:.3f}",
                int(flight.outage[k]),
                f"{flight.t_s[k]:.3f}",
            ]
        )
    return out.getvalue()
