"""Readers and writers of map and benchmark formats.

These functions deal in plain arrays in skyroute's ``array[i, j]`` frame
(``i`` east, ``j`` north, origin at the lower-left corner); format-specific
conventions (row-major images, MovingAI's y-down rows) are converted here and
nowhere else. :meth:`skyroute.QualityMap.load` builds on them.
"""

from ._csv import read_csv_grid, write_csv_points
from ._geotiff import OBSTACLES_TAG, GeoRaster, obstacles_of, obstacles_tag, read_geotiff, write_geotiff
from ._movingai import MovingAIProblem, read_movingai_map, read_movingai_scen
from ._radionpz import RadioArrays, is_radio_npz, read_radio_npz, write_radio_npz

__all__ = [
    "OBSTACLES_TAG",
    "GeoRaster",
    "MovingAIProblem",
    "RadioArrays",
    "is_radio_npz",
    "obstacles_of",
    "obstacles_tag",
    "read_csv_grid",
    "read_movingai_map",
    "read_movingai_scen",
    "read_geotiff",
    "read_radio_npz",
    "write_csv_points",
    "write_geotiff",
    "write_radio_npz",
]
