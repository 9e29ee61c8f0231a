"""GeoTIFF maps (rasterio, the ``geo`` extra): SINR in, SINR, serving cell and outage out, and the named layers.

Besides the band read as the map's values, a skyroute GeoTIFF may hold bands
named (by their band description) as in `LAYER_BANDS`: a learned map's
``mean`` and ``std``, the ``outage_probability`` of a soft map, and the
``blocked`` cells (1 blocked, 0 free); the reader returns them as `layers`.

A GeoTIFF's rows run from north to south and its columns from west to
east; skyroute's ``array[i, j]`` has i east and j north from the lower-left
corner, so ``array = band[::-1, :].T`` for a north-up raster (and
``band.T`` for a south-up one). Only north-up (or south-up) transforms with
square pixels describe a skyroute grid: a rotated or sheared one is refused.
"""

from __future__ import annotations

import base64
import binascii
import contextlib
import json
import math
import os
import sys
import warnings
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from .._atomic import atomic_path
from .._memory import check_allocation
from ..errors import InvalidMapError, extra_module
from ..geo import GeoFrame
from ..obstacles import Obstacles

#: Band names of the GeoTIFF that ``skyroute map`` writes, in band order.
BANDS = ("sinr_db", "serving_cell", "outage")
#: Bands read, when present, as layers of the map beside its values.
LAYER_BANDS = ("mean", "std", "outage_probability", "blocked")
_PIXEL_RTOL = 1e-9


def _rasterio():
    return extra_module("rasterio", "geo", "GeoTIFF maps need")


@dataclass(frozen=True, eq=False)
class GeoRaster:
    """A GeoTIFF band in skyroute's frame.

    ``values[i, j]`` (NaN where the raster has no data), the cell side and
    lower-left corner in metres of its CRS, the frame, the no-data mask and
    the file's tags.
    """

    values: np.ndarray
    nodata: np.ndarray
    resolution_m: float
    origin_m: tuple[float, float]
    frame: GeoFrame | None
    tags: dict = field(default_factory=dict)
    serving_cell: np.ndarray | None = None
    layers: dict = field(default_factory=dict)
    band_names: tuple[str, ...] = ()


def read_geotiff(path: str | os.PathLike, band: int | None = None) -> GeoRaster:
    """Read one band of a GeoTIFF (default: the ``sinr_db`` band, else band 1)."""
    rasterio = _rasterio()
    # GDAL's messages about a damaged file may not be UTF-8; rasterio's logger then reports an
    # exception of its own on standard error (through sys.unraisablehook, or sys.excepthook when its
    # callback prints the error), which says nothing to a user: keep it quiet here.
    hooks = sys.unraisablehook, sys.excepthook
    sys.unraisablehook, sys.excepthook = _ignore, _ignore
    try:
        with warnings.catch_warnings(), _libtiff_stderr_closed():
            warnings.simplefilter("error", rasterio.errors.NotGeoreferencedWarning)
            with rasterio.open(path) as src:
                return _read(src, band)
    except rasterio.errors.NotGeoreferencedWarning:
        raise InvalidMapError("the raster is not geo-referenced (it has no transform); skyroute needs one.") from None
    except rasterio.errors.RasterioError:
        raise InvalidMapError("not a readable GeoTIFF (damaged, truncated or of another kind).") from None
    finally:
        sys.unraisablehook, sys.excepthook = hooks


def _ignore(*_what) -> None:
    return None


@contextlib.contextmanager
def _libtiff_stderr_closed() -> Iterator[None]:
    """Send what C code writes to file descriptor 2 to the null device while a GeoTIFF is read.

    libtiff reports some damage through its own handler, not GDAL's, straight to file descriptor
    2 ("_tiffSeekProc: Invalid argument." for a BigTIFF offset past 2**63); the reader's own
    sentence says it instead. Descriptor 2 is the process's: readers run before any other thread
    writes (the CLI, and ``skyroute serve`` before it serves).
    """
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError):  # no descriptor 2, or a closed sys.stderr: nothing to guard
        yield
        return
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def _read(src, band: int | None) -> GeoRaster:
    descriptions = list(src.descriptions or ())
    if band is None:
        band = descriptions.index("sinr_db") + 1 if "sinr_db" in descriptions else 1
    if not 1 <= band <= src.count:
        raise InvalidMapError(f"there is no band {band}; the file has {src.count}.")
    t = src.transform
    if t.b != 0 or t.d != 0:
        raise InvalidMapError("the raster is rotated or sheared; skyroute needs a north-up grid (reproject it first).")
    if t.a <= 0 or not math.isclose(abs(t.e), t.a, rel_tol=_PIXEL_RTOL):
        raise InvalidMapError(
            f"the raster's pixels are {t.a:g} x {abs(t.e):g}; skyroute needs square pixels with columns running east."
        )
    named = [name for name in LAYER_BANDS if name in descriptions]
    check_allocation((src.height, src.width), 8 * (1 + len(named)) + 1, "a map")
    data = src.read(band, masked=True).astype(np.float64)
    values = np.ma.filled(data, np.nan)
    nodata = np.ma.getmaskarray(data) | ~np.isfinite(values)
    values[nodata] = np.nan
    res = float(t.a)
    height = src.height
    if t.e < 0:  # north-up: row 0 is the northern edge
        values, nodata = values[::-1, :].T, nodata[::-1, :].T
        origin = (float(t.c), float(t.f + t.e * height))
    else:
        values, nodata = values.T, nodata.T
        origin = (float(t.c), float(t.f))
    tags = dict(src.tags())
    frame = None
    if "skyroute_frame" in tags:
        frame = GeoFrame.from_dict(json.loads(tags["skyroute_frame"]))
    elif src.crs is not None:
        frame = GeoFrame.of_crs(src.crs.to_wkt())
    serving = None
    if "serving_cell" in descriptions:
        # skyroute's own band of serving cells, turned like the values (no data: -1, unknown).
        band_s = np.ma.filled(src.read(descriptions.index("serving_cell") + 1, masked=True).astype(np.float64), -1.0)
        turned = np.nan_to_num(band_s[::-1, :].T if t.e < 0 else band_s.T, nan=-1.0, posinf=-2.0, neginf=-2.0)
        if not ((turned >= -1) & (turned <= np.iinfo(np.int32).max) & (turned == np.floor(turned))).all():
            # A damaged band: refused here, before a cast to integers that would make up cell numbers.
            raise InvalidMapError("the serving_cell band holds values that are not cell numbers (whole, from -1).")
        serving = np.ascontiguousarray(turned).astype(np.int32)
    layers = {}
    for name in named:
        # Like the values: no data reads as NaN, which the map's constructors refuse by name.
        raw = np.ma.filled(src.read(descriptions.index(name) + 1, masked=True).astype(np.float64), np.nan)
        layers[name] = np.ascontiguousarray(raw[::-1, :].T if t.e < 0 else raw.T)
    return GeoRaster(
        np.ascontiguousarray(values), np.ascontiguousarray(nodata), res, origin, frame, tags, serving, layers,
        tuple(str(d) for d in descriptions if d is not None),
    )  # fmt: skip


def write_geotiff(
    path: str | os.PathLike,
    bands: dict[str, np.ndarray],
    resolution_m: float,
    origin_m: tuple[float, float],
    frame: GeoFrame,
    tags: dict[str, str],
) -> None:
    """Write ``array[i, j]`` bands (float64) as one north-up GeoTIFF in the frame's CRS, atomically."""
    rasterio = _rasterio()
    from affine import Affine

    first = next(iter(bands.values()))
    n, m = first.shape
    x0, y0 = origin_m
    transform = Affine(resolution_m, 0.0, x0, 0.0, -resolution_m, y0 + m * resolution_m)  # north-up
    profile = {
        "driver": "GTiff",
        "width": n,
        "height": m,
        "count": len(bands),
        "dtype": "float64",
        "crs": rasterio.crs.CRS.from_wkt(frame.wkt()),
        "transform": transform,
        "compress": "deflate",
    }
    with atomic_path(path) as tmp, rasterio.open(tmp, "w", **profile) as dst:
        for k, (name, array) in enumerate(bands.items(), start=1):
            dst.write(np.asarray(array, dtype=np.float64)[:, ::-1].T, k)
            dst.set_band_description(k, name)
        dst.update_tags(skyroute_frame=json.dumps(frame.to_dict()), **tags)


#: The tag that keeps a map's obstacles (names, kinds, facts and cells) beside its ``blocked`` band.
OBSTACLES_TAG = "skyroute_obstacles"


def obstacles_tag(obstacles: Obstacles) -> str:
    """The text of `OBSTACLES_TAG`: the ``.npz`` form of `obstacles` (:meth:`Obstacles.npz_arrays`), the cells packed
    to bits in base 64."""
    arrays = obstacles.npz_arrays()
    cells = np.asarray(arrays["blocked_cells"], dtype=bool)
    packed = base64.b64encode(np.packbits(cells).tobytes()).decode("ascii")
    return json.dumps({"items": json.loads(str(arrays["blocked_items"])), "n_cells": int(cells.size), "cells": packed})


class _Arrays(dict):
    """A dict read as an open ``.npz`` (its keys are its `files`), for :meth:`Obstacles.from_npz`."""

    @property
    def files(self) -> list[str]:
        return list(self)


def obstacles_of(mask: np.ndarray, tag: str | None) -> Obstacles:
    """The obstacles of a ``blocked`` band `mask` and its `OBSTACLES_TAG` text (None: one obstacle, the mask)."""
    if tag is None:
        return Obstacles.from_mask(mask)
    try:
        kept = json.loads(tag)
        n = int(kept["n_cells"])
        raw = np.frombuffer(base64.b64decode(kept["cells"], validate=True), dtype=np.uint8)
        if n < 0 or raw.size != (n + 7) // 8:
            raise ValueError("cell count")
        cells = np.unpackbits(raw)[:n].astype(bool)
        data = _Arrays(blocked=mask, blocked_items=np.array(json.dumps(kept["items"])), blocked_cells=cells)
    except (KeyError, TypeError, ValueError, binascii.Error):
        raise InvalidMapError("its blocked band's obstacles are damaged.") from None
    out = Obstacles.from_npz(data, mask.shape)
    assert out is not None
    return out
