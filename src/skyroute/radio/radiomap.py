"""`compute`: the aerial SINR map of a scenario, and the `RadioMap` it returns."""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from .._atomic import atomic_path
from .._memory import check_allocation
from ..errors import ScenarioError
from ..obstacles import Obstacle, Obstacles
from ..rules import ROOF_CLEARANCE_M, WALL_CLEARANCE_M
from . import _fast, _kernel, antenna, fading, pathloss
from ._renamed import warn_renamed
from .buildings import BuildingTables
from .layout import wrap_shifts
from .noise import noise_power_dbm
from .scenario import Scenario
from .shadowing import unit_fields
from .sites import network_cells

# OpenMP workers that spin between parallel bands cost CPU the map never uses (measured on 2 shared cores:
# median 1.05 CPU s passive against 1.18 s with the default policy, five paired runs of the pinned map in 16
# bands, libgomp, 2 threads; a single band, without progress, costs the same either way). The runtime reads this
# when Numba first loads it, at the first parallel call; a value the user set is kept.
os.environ.setdefault("OMP_WAIT_POLICY", "passive")

__all__ = ["MapInputs", "RadioMap", "Tile", "compute", "compute_all", "describe", "prepare"]

# Output bytes per grid point: SINR (8), serving cell (2, or 4 past 32767 cells), received power (8); the
# kernels write into the full arrays, so nothing is held twice.
_BYTES_PER_POINT = 20
# With a progress callback the map is filled in about this many bands (none shorter than _MIN_BAND_ROWS): few
# enough that the threads seldom wait between bands, many enough to show progress. Without one, a single band.
_PROGRESS_BANDS = 16
_MIN_BAND_ROWS = 64


@dataclass(frozen=True, eq=False)
class RadioMap:
    """The SINR a UAV sees at one height over the scenario's area.

    Attributes
    ----------
    sinr_db : ndarray of float64, shape (N, M)
        SINR of the serving cell, dB, ``array[i, j]`` with i along x.
    serving_cell : ndarray of int16, shape (N, M)
        Index of the strongest cell in :func:`~skyroute.radio.sites.network_cells`:
        ``3 * site + sector`` for hex19 (sites as
        :func:`~skyroute.radio.layout.hex19_sites`, sectors in boresight order),
        the cell's place in the sites file, grouped by site, otherwise.
    rsrp_dbm : ndarray of float64, shape (N, M)
        Received power of the serving cell over the whole bandwidth, dBm (the
        per-resource-element RSRP of 3GPP is this minus ``10 log10`` of the
        number of resource elements).
    x_m, y_m : ndarray of float64
        Cell centres along i and j, metres of the network frame.
    altitude_m : float
        UAV altitude, metres (``height_m`` still reads, with a warning).
    scenario : Scenario
        Everything that produced the map.
    outage_probability, outage_se : ndarray of float64, shape (N, M), or None
        With ``propagation.fading``: each point's outage probability under
        fading and its standard error (:mod:`skyroute.radio.fading`).
    """

    sinr_db: np.ndarray
    serving_cell: np.ndarray
    rsrp_dbm: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    altitude_m: float
    scenario: Scenario
    outage_probability: np.ndarray | None = None
    outage_se: np.ndarray | None = None

    def __repr__(self) -> str:
        """One line: points, resolution, altitude, the SINR's range and the outage share (not the arrays)."""
        n, m = self.sinr_db.shape
        fading = ", with fading" if self.outage_probability is not None else ""
        low, high = float(self.sinr_db.min()), float(self.sinr_db.max())
        return (
            f"RadioMap({n} x {m} points of {self.resolution_m:g} m at {self.altitude_m:g} m, SINR {low:.1f} to "
            f"{high:.1f} dB, outage {100 * self.outage_share():.1f} % below {self.scenario.quality.threshold_db:g} dB"
            f"{fading})"
        )

    @property
    def height_m(self) -> float:
        """Deprecated name of `altitude_m`."""
        warn_renamed("RadioMap.height_m", "RadioMap.altitude_m")
        return self.altitude_m

    @property
    def resolution_m(self) -> float:
        return self.scenario.area.resolution_m

    @property
    def origin_m(self) -> tuple[float, float]:
        x0, y0 = self.scenario.area.origin_m
        return float(x0), float(y0)

    def outage_share(self, threshold_db: float | None = None) -> float:
        """Fraction of points below the threshold (the scenario's by default)."""
        t = self.scenario.quality.threshold_db if threshold_db is None else threshold_db
        return float(np.mean(self.sinr_db < t))

    def summary(self) -> dict:
        """SINR percentiles (dB) and the outage share at the scenario's threshold."""
        p = np.percentile(self.sinr_db, [5, 50, 95])
        return {
            "height_m": self.altitude_m,
            "sinr_p5_db": float(p[0]),
            "sinr_p50_db": float(p[1]),
            "sinr_p95_db": float(p[2]),
            "sinr_min_db": float(self.sinr_db.min()),
            "sinr_max_db": float(self.sinr_db.max()),
            "threshold_db": self.scenario.quality.threshold_db,
            "outage_share": self.outage_share(),
        }

    def buildings_blocked(
        self, *, roof_clearance_m: float = ROOF_CLEARANCE_M, wall_clearance_m: float = WALL_CLEARANCE_M
    ) -> Obstacle | None:
        """The cells the scenario's buildings block at this map's altitude, with the clearances; None if none.

        See :func:`skyroute.radio.buildings.blocked_cells` (the rule) and
        :meth:`skyroute.QualityVolume.from_radio_maps` (a volume's).
        """
        city = self.scenario.city()
        if city is None:
            return None
        ob = city.obstacle(
            self.x_m, self.y_m, self.altitude_m, roof_clearance_m=roof_clearance_m, wall_clearance_m=wall_clearance_m
        )
        return ob if ob.n_cells else None

    def quality_map(
        self, threshold_db: float | None = None, *, buildings: bool = True,
        roof_clearance_m: float = ROOF_CLEARANCE_M, wall_clearance_m: float = WALL_CLEARANCE_M,
    ):  # fmt: skip
        """The planner's :class:`~skyroute.QualityMap` of this map; with `buildings`, its cells they block."""
        from ..qmap import QualityMap  # the map layer sits above the physics

        blocked = (
            self.buildings_blocked(roof_clearance_m=roof_clearance_m, wall_clearance_m=wall_clearance_m)
            if buildings
            else None
        )
        t = self.scenario.quality.threshold_db if threshold_db is None else threshold_db
        if self.outage_probability is not None:
            meta = {"scenario": self.scenario.to_dict(), "height_m": self.altitude_m, "fading": True}
            qm = QualityMap.from_probability(
                self.outage_probability, self.resolution_m, self.origin_m, meta, self.scenario.area.frame
            )
            return qm.with_serving_cells(self.serving_cell).with_blocked(blocked)
        return QualityMap.from_sinr(
            self.sinr_db,
            resolution_m=self.resolution_m,
            threshold_db=t,
            origin_m=self.origin_m,
            metadata={"scenario": self.scenario.to_dict(), "height_m": self.altitude_m},
            frame=self.scenario.area.frame,
            blocked=blocked,
        ).with_serving_cells(self.serving_cell)

    def save_geotiff(self, path: str | os.PathLike) -> None:
        """Write a GeoTIFF: bands ``sinr_db``, ``serving_cell`` and ``outage``, in the area's frame.

        Tags: quantity, unit, threshold_db, height_m and the resolved scenario (JSON).
        """
        from ..io import write_geotiff

        frame = self.scenario.area.frame
        if frame is None:
            raise ScenarioError(
                'a GeoTIFF needs the area\'s geo frame; add [area] anchor = [lat, lon] or crs = "EPSG:..." '
                "to the scenario."
            )
        threshold = self.scenario.quality.threshold_db
        bands = {"sinr_db": self.sinr_db, "serving_cell": self.serving_cell, "outage": self.sinr_db < threshold}
        tags = {
            "quantity": "SINR",
            "unit": "dB",
            "threshold_db": repr(float(threshold)),
            "height_m": repr(float(self.altitude_m)),
            "scenario": json.dumps(self.scenario.to_dict()),
        }
        write_geotiff(path, bands, self.resolution_m, self.origin_m, frame, tags)

    def _fading_arrays(self) -> dict[str, np.ndarray]:
        if self.outage_probability is None or self.outage_se is None:
            return {}
        return {"outage_probability": self.outage_probability, "outage_se": self.outage_se}

    def save(
        self, path: str | os.PathLike, *, buildings: bool = True, roof_clearance_m: float = ROOF_CLEARANCE_M,
        wall_clearance_m: float = WALL_CLEARANCE_M,
    ) -> None:  # fmt: skip
        """Write an ``.npz`` with the maps, the axes and the resolved scenario as JSON.

        With `buildings`, the cells they block (:meth:`buildings_blocked`) go
        with it, as a quality map keeps them, so that a plan on the file
        stays out of them.
        """
        scenario = self.scenario.to_dict()
        scenario["ue"]["altitude_m"] = self.altitude_m
        blocked = (
            self.buildings_blocked(roof_clearance_m=roof_clearance_m, wall_clearance_m=wall_clearance_m)
            if buildings
            else None
        )
        with atomic_path(path) as tmp, open(tmp, "wb") as f:
            arrays: dict[str, Any] = dict(
                sinr_db=self.sinr_db,
                serving_cell=self.serving_cell,
                rsrp_dbm=self.rsrp_dbm,
                x_m=self.x_m,
                y_m=self.y_m,
                height_m=np.array(self.altitude_m),
                scenario=np.array(json.dumps(scenario)),
            )
            arrays.update(self._fading_arrays())
            if blocked is not None:
                arrays.update(Obstacles.of(self.sinr_db.shape, [blocked]).npz_arrays())
            np.savez_compressed(f, **arrays)


@dataclass(frozen=True, eq=False)
class MapInputs:
    """Everything the radio kernel needs for the map of one scenario at one altitude, rows apart.

    :func:`compute` has :meth:`fill` write bands of rows into the full
    outputs of :meth:`empty`; a cluster runs :meth:`tile` on bands as tasks
    and joins them with :meth:`assemble` (:mod:`skyroute.experiments.cluster`).
    A point's value depends only on the point, so both give the same values.
    """

    scenario: Scenario
    altitude_m: float
    x_m: np.ndarray
    y_m: np.ndarray
    tables: _kernel.RadioTables
    params: _kernel.MapParams
    serving_dtype: np.dtype
    fast: _fast.FastTables | None = None  # the float32 kernel's tables, when the scenario is one it covers

    def __repr__(self) -> str:
        return (
            f"MapInputs({self.x_m.size} x {self.y_m.size} points at {self.altitude_m:g} m, "
            f"{self.tables.cell_f.shape[0]} cells, {self.kernel} kernel)"
        )

    @property
    def height_m(self) -> float:
        """Deprecated name of `altitude_m`."""
        warn_renamed("MapInputs.height_m", "MapInputs.altitude_m")
        return self.altitude_m

    @property
    def kernel(self) -> str:
        """Which kernel fills the map: ``"fast"`` (float32, :mod:`._fast`) or ``"exact"`` (float64)."""
        return "exact" if self.fast is None else "fast"

    @property
    def n_rows(self) -> int:
        return int(self.x_m.size)

    def empty(self, n_rows: int) -> Tile:
        """Uninitialised outputs for `n_rows` map rows (with fading, the outage arrays too)."""
        shape = (n_rows, self.y_m.size)
        tile = Tile(np.empty(shape), np.empty(shape, dtype=self.serving_dtype), np.empty(shape))
        if self.scenario.propagation.fading != "none":
            tile.outage_probability, tile.outage_se = np.empty(shape), np.empty(shape)
        return tile

    def fill(self, out: Tile, start: int, stop: int, first: int = 0) -> None:
        """Write map rows ``start:stop`` into `out`, whose row 0 is map row `first` (from :meth:`empty`)."""
        rows = np.array([start, stop, first])
        if self.fast is not None:
            _fast.fast_rows(self.x_m, self.y_m, rows, self.fast, out.sinr_db, out.serving_cell, out.rsrp_dbm)
        else:
            _kernel.sinr_rows(
                self.x_m, self.y_m, rows, self.tables, self.params, out.sinr_db, out.serving_cell, out.rsrp_dbm
            )
        prop = self.scenario.propagation
        if prop.fading != "none":
            draws = fading.FadingParams(
                k_linear=10.0 ** (prop.rician_k_db / 10.0),
                threshold_linear=10.0 ** (self.scenario.quality.threshold_db / 10.0),
                samples=int(prop.fading_samples),
            )
            fading.outage_rows(
                self.x_m, self.y_m, rows, self.tables, self.params, draws, out.outage_probability, out.outage_se
            )

    def tile(self, start: int, stop: int) -> Tile:
        """Map rows ``start:stop``: SINR, serving cell, received power and, with fading, the outage probability."""
        tile = self.empty(stop - start)
        self.fill(tile, start, stop, first=start)
        return tile

    def powers(self, cells) -> tuple[np.ndarray, np.ndarray]:
        """Each cell's mean received power (mW) and LOS at the map points `cells` (``(K, 2)`` indices): (K, C) each."""
        points = np.ascontiguousarray(np.asarray(cells, dtype=np.int64).reshape(-1, 2))
        return _kernel.powers_at(points, self.x_m, self.y_m, self.tables, self.params)

    def assemble(self, tiles: list[Tile]) -> RadioMap:
        """The :class:`RadioMap` of the row tiles `tiles`, in row order."""

        def joined(name):
            parts = [getattr(t, name) for t in tiles]
            return None if parts[0] is None else np.concatenate(parts)

        return self.finish(Tile(*(joined(f.name) for f in fields(Tile))))

    def finish(self, out: Tile) -> RadioMap:
        """The :class:`RadioMap` of the whole map's outputs `out` (refused where a SINR is not finite)."""
        if not np.isfinite(out.sinr_db).all():
            raise ScenarioError("the scenario gives no finite SINR somewhere (all received powers zero).")
        return RadioMap(
            out.sinr_db, out.serving_cell, out.rsrp_dbm, self.x_m, self.y_m, float(self.altitude_m), self.scenario,
            out.outage_probability, out.outage_se,
        )  # fmt: skip


@dataclass(eq=False)
class Tile:
    """The outputs of a band of map rows (see :meth:`MapInputs.tile`)."""

    sinr_db: np.ndarray
    serving_cell: np.ndarray
    rsrp_dbm: np.ndarray
    outage_probability: np.ndarray | None = None
    outage_se: np.ndarray | None = None


def _buildings_for_kernel(scenario: Scenario) -> tuple[BuildingTables, float]:
    """The boxes the LOS test reads (none unless ``los = "buildings"``), and the factor on the ray's heights.

    ``compat = "snarm-code"`` reproduces two defects of the published SNARM
    code (docs/snarm.md): it compares building heights in metres with ray
    heights in kilometres, so any building under the ray blocks it (the
    factor 0.001), and it looks its 1/101 km raster of buildings up at
    1/100 km, which moves every building out from the origin by 1 %.
    """
    from .buildings import Buildings

    if scenario.propagation.los != "buildings":
        return Buildings(np.zeros((0, 5))).tables, 1.0
    city = scenario.city()
    assert city is not None
    if scenario.buildings.compat == "snarm-code":
        boxes = city.boxes.copy()
        boxes[:, :4] *= 1.01
        return Buildings(boxes, city.poly_xy * 1.01, city.poly_start, city.poly_h).tables, 0.001
    return city.tables, 1.0


def prepare(
    scenario: Scenario, *, altitude_m: float | None = None, exact: bool = False, height_m: float | None = None
) -> MapInputs:
    """The kernel's inputs for `scenario`'s map at `altitude_m` (required when it lists several).

    The kernel is chosen here, once per map: the float32 kernel of
    :mod:`._fast` (within ``1e-4`` dB of the float64 one) when it covers the
    scenario (its antenna model's ``fast_kernel``, no ``min_distance_m``,
    :func:`._fast.plan`) and `exact` is false, the float64 kernel otherwise.
    ``height_m=`` is the old name of `altitude_m` (a warning).
    """
    altitude_m = _renamed_altitude(altitude_m, height_m, "prepare")
    altitudes = scenario.ue.altitudes_m
    if altitude_m is None:
        if len(altitudes) != 1:
            raise ScenarioError(f"the scenario lists {len(altitudes)} altitudes; choose one with altitude_m.")
        altitude_m = altitudes[0]
    else:
        scenario = scenario.replace(ue={"altitude_m": float(altitude_m)})
    net, car, ant, ue, prop, area = (
        scenario.network,
        scenario.carrier,
        scenario.antenna,
        scenario.ue,
        scenario.propagation,
        scenario.area,
    )
    n, m = area.cells
    cells = network_cells(scenario)
    n_sites = cells.site_xy_m.shape[0]
    # The outputs (with fading its two float64 outage arrays too), and with shadow fading one float32 field a site.
    per_point = _BYTES_PER_POINT + (16 if prop.fading != "none" else 0) + (4 * n_sites if prop.shadow_fading else 0)
    check_allocation((n, m), per_point, "a radio map")
    x = area.origin_m[0] + (np.arange(n) + 0.5) * area.resolution_m
    y = area.origin_m[1] + (np.arange(m) + 0.5) * area.resolution_m
    shifts = wrap_shifts(net.isd_m, net.wrap_around)
    if prop.shadow_fading:
        sf = unit_fields(
            n_sites, (n, m), area.resolution_m, prop.shadow_decorrelation_m, prop.seed,
            altitude_m=float(altitude_m), vertical_decorrelation_m=prop.shadow_vertical_decorrelation_m,
        )  # fmt: skip
    else:
        sf = np.zeros((1, 1, 1), dtype=np.float32)
    noise_mw = 10.0 ** (noise_power_dbm(car.bandwidth_mhz, ue.noise_figure_db) / 10.0) if prop.noise else 0.0
    boxes, z_scale = _buildings_for_kernel(scenario)
    params = _kernel.MapParams(
        altitude_m=float(altitude_m),
        frequency_ghz=float(car.frequency_ghz),
        ue_gain_dbi=float(ue.antenna_gain_dbi),
        noise_mw=float(noise_mw),
        load=float(prop.interference_load),
        pathloss_code=pathloss.SCENARIOS[prop.pathloss_model].code,
        los_mode=_kernel.LOS_MODES[prop.los],
        seed=int(prop.seed),
        shadow_fading=bool(prop.shadow_fading),
        shadow_std_db=-1.0 if prop.shadow_std_db is None else float(prop.shadow_std_db),
        antenna_model=ant.kernel_model,
        elements=int(ant.elements or 1),
        spacing_wavelengths=float(ant.spacing_wavelengths or 0.5),
        ray_z_scale=z_scale,
        nlos_floor=prop.nlos_floor == "los",
        min_distance_m=float(prop.min_distance_m),
    )
    cell_f, cell_pattern, patterns = cells.kernel_tables(ant)
    tables = _kernel.RadioTables(
        site_xy=cells.site_xy_m, site_first=cells.site_first, cell_f=cell_f, cell_pattern=cell_pattern,
        patterns=patterns, shifts=shifts, sf_unit=sf, **boxes._asdict(),
    )  # fmt: skip
    dtype = np.dtype(np.int16 if cells.n_cells < 2**15 else np.int32)
    # The float32 kernel covers the antenna models checked against it, and no floor on the distance.
    covered = antenna.MODELS[ant.model].fast_kernel and params.min_distance_m == 0.0
    fast = None if exact or not covered else _fast.plan(params, tables)
    return MapInputs(scenario, float(altitude_m), x, y, tables, params, dtype, fast)


def _renamed_altitude(altitude_m: float | None, height_m: float | None, function: str) -> float | None:
    """`altitude_m`, or the value given under its old keyword name ``height_m`` (with a warning)."""
    if height_m is None:
        return altitude_m
    if altitude_m is not None:
        raise ScenarioError(f"{function}: height_m is the old name of altitude_m; give only altitude_m.")
    warn_renamed(f"{function}(height_m=...)", "altitude_m=...", stacklevel=4)
    return height_m


def compute(
    scenario: Scenario,
    *,
    altitude_m: float | None = None,
    progress: Callable[[int, int], None] | None = None,
    exact: bool = False,
    height_m: float | None = None,
) -> RadioMap:
    """Compute the SINR map of `scenario` at one UAV altitude.

    Parameters
    ----------
    scenario : Scenario
    altitude_m : float, optional
        The UAV altitude; required when the scenario lists several
        (``height_m=``, its old name, still works with a warning).
    progress : callable, optional
        Called as ``progress(rows_done, rows_total)`` after each band of rows (about 16 bands).
    exact : bool
        Always use the float64 kernel. By default a scenario the float32
        kernel covers (LOS on every link, aerial heights, no mechanical tilt:
        :func:`._fast.plan`) runs there, with SINR and received power within
        ``1e-4`` dB of the float64 values.

    Returns
    -------
    RadioMap

    Examples
    --------
    >>> s = Scenario.paper().replace(area={"cells": (4, 3)})
    >>> m = compute(s)
    >>> m.sinr_db.shape, m.serving_cell.dtype.name
    ((4, 3), 'int16')
    """
    inputs = prepare(scenario, altitude_m=_renamed_altitude(altitude_m, height_m, "compute"), exact=exact)
    n = inputs.n_rows
    out = inputs.empty(n)
    band = max(1, n) if progress is None else max(_MIN_BAND_ROWS, -(-n // _PROGRESS_BANDS))
    for start in range(0, n, band):
        stop = min(n, start + band)
        inputs.fill(out, start, stop)
        if progress is not None:
            progress(stop, n)
    return inputs.finish(out)


def compute_all(
    scenario: Scenario, progress: Callable[[int, int], None] | None = None, exact: bool = False
) -> list[RadioMap]:
    """One :class:`RadioMap` per UAV altitude of the scenario, in its order."""
    return [compute(scenario, altitude_m=h, progress=progress, exact=exact) for h in scenario.ue.altitudes_m]


def describe(scenario: Scenario) -> list[tuple[str, str]]:
    """The scenario as (parameter, value) rows, for reports."""
    rows = []
    for section, values in scenario.to_dict().items():
        for key, value in values.items():
            rows.append((f"{section}.{key}", json.dumps(value) if not isinstance(value, str) else value))
    return rows
