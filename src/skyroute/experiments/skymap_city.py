"""The SKYMAP benchmark's city, rebuilt with skyroute's radio stack (docs/skymap.md, "The city").

A city is the packaged scenario ``skymap`` (``scenarios/skymap.toml``: the
lattice P.1410 buildings rasterised at 2 m, three rooftop sites, the
vertical-only pattern, UMa-AV with its NLOS floored at LOS) drawn for a
seed, plus what the scenario does not hold: the sites' jitter and the 3-D
correlated shadowing (:func:`~skyroute.radio.shadowing.gaussian_fields`,
one field a site, inter-site correlation 0.5). The mean powers come from
the map kernel (:meth:`~skyroute.radio.radiomap.MapInputs.powers`), each
link's LOS from the exact segment test against the buildings' boxes.

One generator seeded with the city's seed draws, in the SKYMAP code's
order, the buildings (:func:`~skyroute.radio.buildings.lattice_boxes`), the
sites' jitter and the shadow fields (the common one, then each site's).
With ``compat="skymap-code"`` the shadow field wraps around, as the code's
filter does, and each link's LOS is the code's (:func:`marched_los`); by
default the field is drawn padded and cropped, so that it does not wrap,
and LOS is the exact segment test.

A city travels as an ``.npz`` (:meth:`SkymapCity.save`, :func:`load`), the
``--city FILE.npz`` layout: `ARRAYS`, and optionally `OPTIONAL_ARRAYS`.

Examples
--------
>>> city = build_city(1)  # doctest: +SKIP
>>> city  # doctest: +SKIP
SkymapCity(seed 1, 169 buildings, 3 sites, 61 x 61 x 9 points, 99.2 % free, outage 13.9 %)
"""

from __future__ import annotations

import math
import os
import zipfile
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from .._atomic import atomic_path
from ..errors import InvalidInputError
from ..radio import pathloss
from ..radio.buildings import (
    Buildings,
    lattice_boxes,
    line_of_sight,
    raster_boxes,
    raster_height_at,
    rasterise,
)
from ..radio.noise import noise_power_dbm
from ..radio.radiomap import prepare
from ..radio.scenario import Scenario
from ..radio.shadowing import gaussian_fields
from ..radio.sites import network_cells

__all__ = [
    "SkymapCity", "Samples", "build_city", "city_scenario", "sample", "load", "sinr_db", "ARRAYS", "OPTIONAL_ARRAYS",
    "COMPATS",
]  # fmt: skip

#: The sites' nominal positions as shares of the side, and their jitter (+-, m along x and y).
ANCHORS = ((0.2, 0.25), (0.75, 0.3), (0.45, 0.8))
SITE_JITTER_M = 40.0
#: The shadowing's Gaussian filter, cells along x, y and layers (~50 m horizontally, ~30 m vertically).
SHADOW_SIGMA_CELLS = (3.0, 3.0, 1.2)
#: The correlation of two sites' shadowing at one point.
SITE_CORRELATION = 0.5
#: Valid airspace: more than this above the roof below (the SKYMAP rule: no wall clearance).
ROOF_CLEARANCE_M = 3.0
#: The compatibility switches: "skymap-code", the code's periodic shadow field and its marched LOS.
COMPATS = ("skymap-code",)
#: The SKYMAP code's LOS test: this many points of each segment, evenly from 2 % to 98 % of it, on the raster.
MARCH_POINTS = 120
MARCH_SPAN = (0.02, 0.98)

#: The arrays of a city file, each required.
ARRAYS = ("building_height", "building_res_m", "bs_xyz", "xs_m", "zs_m", "valid", "rsrp_true_dbm")
#: The optional arrays: a fixed measurement set (flat index, per-site power) and node pairs.
OPTIONAL_ARRAYS = ("sample_flat", "sample_rsrp_dbm", "pairs")


def sinr_db(rsrp_dbm: np.ndarray, noise_dbm: float) -> np.ndarray:
    """Best-server SINR, dB, of per-site powers (the last axis, dBm): ``P_best / (sum of the others + N)``.

    Examples
    --------
    >>> round(float(sinr_db(np.array([-60.0, -70.0]), -200.0)), 9)
    10.0
    """
    p = 10.0 ** (np.asarray(rsrp_dbm, dtype=np.float64) / 10.0)
    best = p.max(axis=-1)
    return 10.0 * np.log10(best / (p.sum(axis=-1) - best + 10.0 ** (noise_dbm / 10.0)))


class Samples(NamedTuple):
    """Measurements: flat point indices ``(i * nx + j) * nz + k``, and each site's measured power there, dBm."""

    flat: np.ndarray
    rsrp_dbm: np.ndarray


@dataclass(frozen=True, eq=False)
class SkymapCity:
    """One SKYMAP city: buildings, sites, the grid, and the true per-site powers with shadowing.

    Attributes
    ----------
    building_height : ndarray, shape (A, B)
        The height raster, m (pixel ``(a, b)`` over ``[a r, (a + 1) r) x [b r, (b + 1) r)``).
    building_res_m : float
        The raster's pixel, m (2).
    bs_xyz : ndarray, shape (S, 3)
        The sites' antennas, m.
    xs_m, zs_m : ndarray
        The grid's axis along x and y (0, 10, ..., 600 m) and its altitudes (30, 45, ..., 150 m).
    valid : ndarray of bool, shape (N, N, K)
        The airspace: more than `ROOF_CLEARANCE_M` above the roof below.
    rsrp_true_dbm : ndarray, shape (N, N, K, S)
        Each site's received power with shadowing, dBm.
    los : ndarray of bool, shape (N, N, K, S)
        Each link's line of sight, by the exact segment test against the raster's boxes (with
        ``compat="skymap-code"``: the code's, :func:`marched_los`).
    sinr_true_db : ndarray, shape (N, N, K)
        The best server's SINR, dB.
    noise_dbm : float
        The noise power, dBm (-174 + 70 + 7).
    rsrp_mean_dbm : ndarray, shape (N, N, K, S), or None
        The powers without shadowing (None for a city read from a file).
    sample_flat, sample_rsrp_dbm, pairs : ndarray or None
        A city file's fixed measurement set and node pairs.
    seed : int or None
    compat : str or None
    stream : dict or None
        The state of the city's generator after its last draw (the SKYMAP
        code draws its measurement noise on from there: :func:`sample`).
    """

    building_height: np.ndarray
    building_res_m: float
    bs_xyz: np.ndarray
    xs_m: np.ndarray
    zs_m: np.ndarray
    valid: np.ndarray
    rsrp_true_dbm: np.ndarray
    los: np.ndarray
    sinr_true_db: np.ndarray
    noise_dbm: float
    rsrp_mean_dbm: np.ndarray | None = None
    sample_flat: np.ndarray | None = None
    sample_rsrp_dbm: np.ndarray | None = None
    pairs: np.ndarray | None = None
    seed: int | None = None
    compat: str | None = None
    stream: dict | None = field(default=None, repr=False)  # the generator's state after the city's draws

    def __repr__(self) -> str:
        n, _, k, s = self.rsrp_true_dbm.shape
        seed = f"seed {self.seed}" if self.seed is not None else "from a file"
        compat = f", compat {self.compat}" if self.compat else ""
        return (
            f"SkymapCity({seed}{compat}, {len(self.buildings())} buildings, {s} sites, {n} x {n} x {k} points, "
            f"{100 * self.free_share:.1f} % free, outage {100 * self.outage_share():.1f} %)"
        )

    @property
    def shape(self) -> tuple[int, int, int]:
        """The grid's points along x, y and altitude."""
        n, m, k = self.valid.shape
        return int(n), int(m), int(k)

    @property
    def n_sites(self) -> int:
        return int(self.bs_xyz.shape[0])

    @property
    def free_share(self) -> float:
        """The share of the grid's points in the valid airspace."""
        return float(self.valid.mean())

    def outage_share(self, threshold_db: float = 0.0) -> float:
        """The share of valid points whose true SINR is below `threshold_db`."""
        return float((self.sinr_true_db[self.valid] < threshold_db).mean())

    def buildings(self) -> Buildings:
        """The raster's buildings as boxes (:func:`~skyroute.radio.buildings.raster_boxes`)."""
        return raster_boxes(self.building_height, self.building_res_m)

    def save(self, path: str | os.PathLike) -> None:
        """Write the city as an ``.npz`` of `ARRAYS` (and the optional arrays it holds), whole or not at all."""
        arrays: dict[str, Any] = {
            "building_height": self.building_height,
            "building_res_m": np.array(float(self.building_res_m)),
            "bs_xyz": self.bs_xyz,
            "xs_m": self.xs_m,
            "zs_m": self.zs_m,
            "valid": self.valid,
            "rsrp_true_dbm": self.rsrp_true_dbm,
        }
        for name in OPTIONAL_ARRAYS:
            if getattr(self, name) is not None:
                arrays[name] = getattr(self, name)
        with atomic_path(path) as tmp, open(tmp, "wb") as f:
            np.savez_compressed(f, **arrays)


def city_scenario(seed: int, positions_m=None) -> Scenario:
    """The packaged ``skymap`` scenario with its buildings' seed `seed` (and the sites at `positions_m`)."""
    scenario = Scenario.packaged("skymap").replace(buildings={"seed": int(seed)})
    if positions_m is not None:
        scenario = scenario.replace(network={"site_positions_m": [list(map(float, p)) for p in positions_m]})
    return scenario


def build_city(seed: int, *, compat: str | None = None) -> SkymapCity:
    """The SKYMAP city of `seed` (see the module's text); ``compat="skymap-code"``: the code's field and LOS.

    Examples
    --------
    >>> city = build_city(3)  # doctest: +SKIP
    >>> city.rsrp_true_dbm.shape, city.bs_xyz.shape  # doctest: +SKIP
    ((61, 61, 9, 3), (3, 3))
    """
    if compat is not None and compat not in COMPATS:
        raise InvalidInputError(f"unknown compat {compat!r}; the switches are: {', '.join(COMPATS)}.")
    base = city_scenario(seed)
    b = base.buildings
    assert b.raster_m is not None
    rng = np.random.default_rng(int(seed))
    # The buildings come first in the generator's stream; the scenario's city draws the same from the same seed.
    lattice_boxes(rng, b.spec)
    positions = []
    for ax, ay in ANCHORS:
        x = ax * b.side_m + rng.uniform(-SITE_JITTER_M, SITE_JITTER_M)
        y = ay * b.side_m + rng.uniform(-SITE_JITTER_M, SITE_JITTER_M)
        positions.append((x, y))
    scenario = city_scenario(seed, positions)
    city = scenario.city()
    assert city is not None
    pixels = math.floor(b.side_m / b.raster_m + 1e-9)
    height = rasterise(city, b.raster_m, (pixels, pixels))
    cells = network_cells(scenario)
    bs_xyz = np.column_stack([cells.site_xy_m, cells.height_m])
    area = scenario.area
    xs = area.origin_m[0] + (np.arange(area.cells[0]) + 0.5) * area.resolution_m
    zs = np.array(scenario.ue.altitudes_m)
    n, k, s = xs.size, zs.size, bs_xyz.shape[0]
    ij = np.stack(np.meshgrid(np.arange(n), np.arange(n), indexing="ij"), axis=-1).reshape(-1, 2)
    mean_mw = np.empty((n, n, k, s))
    los = np.empty((n, n, k, s), dtype=bool)
    for layer, z in enumerate(zs):
        p_mw, l_k = prepare(scenario, altitude_m=float(z)).powers(ij)
        mean_mw[:, :, layer] = p_mw.reshape(n, n, s)
        los[:, :, layer] = l_k.reshape(n, n, s)
    mean_dbm = 10.0 * np.log10(mean_mw)
    if compat == "skymap-code":
        los = _as_marched(scenario, height, float(b.raster_m), bs_xyz, xs, zs, los, mean_dbm)
    fields = gaussian_fields(
        (n, n, k), SHADOW_SIGMA_CELLS, s, rho=SITE_CORRELATION, periodic=compat == "skymap-code", seed=rng
    )
    sigma = _shadow_std_db(scenario, los, zs)
    rsrp = mean_dbm + sigma * np.moveaxis(fields, 0, -1)
    noise = noise_power_dbm(scenario.carrier.bandwidth_mhz, scenario.ue.noise_figure_db)
    return SkymapCity(
        building_height=height, building_res_m=float(b.raster_m), bs_xyz=bs_xyz, xs_m=xs, zs_m=zs,
        valid=valid_airspace(height, float(b.raster_m), xs, zs), rsrp_true_dbm=rsrp, los=los,
        sinr_true_db=sinr_db(rsrp, noise), noise_dbm=float(noise), rsrp_mean_dbm=mean_dbm, seed=int(seed),
        compat=compat, stream=dict(rng.bit_generator.state),
    )  # fmt: skip


def marched_los(height_m: np.ndarray, res_m: float, bs_xyz: np.ndarray, xs_m: np.ndarray, zs_m: np.ndarray):
    """Each link's LOS as the SKYMAP code tests it, ``(N, N, K, S)``: `MARCH_POINTS` points of the segment clear.

    A point at ``t`` of the segment (evenly from 2 % to 98 %) is blocked
    when it lies below the raster's height under it; a segment crossing a
    building's corner between two points is called clear, which the exact
    test (:func:`links_los`) is not.
    """
    t = np.linspace(*MARCH_SPAN, MARCH_POINTS)
    gx, gy = np.meshgrid(xs_m, xs_m, indexing="ij")
    out = np.empty((xs_m.size, xs_m.size, zs_m.size, bs_xyz.shape[0]), dtype=bool)
    for s, (bx, by, bz) in enumerate(bs_xyz):
        # The samples' heights under them do not depend on the layer; their own heights do.
        under = raster_height_at(height_m, res_m, bx + (gx[..., None] - bx) * t, by + (gy[..., None] - by) * t)
        for k, z in enumerate(zs_m):
            out[:, :, k, s] = ~((bz + (z - bz) * t) < under).any(axis=-1)
    return out


def _as_marched(scenario, height, res_m, bs_xyz, xs, zs, los, mean_dbm) -> np.ndarray:
    """The code's marched LOS, with `mean_dbm` (in place) moved to the other branch's path loss where it differs."""
    prop, fc = scenario.propagation, float(scenario.carrier.frequency_ghz)
    code = pathloss.SCENARIOS[prop.pathloss_model].code
    floor, min_d = prop.nlos_floor == "los", float(prop.min_distance_m)
    marched = marched_los(height, res_m, bs_xyz, xs, zs)
    for i, j, k, s in np.argwhere(marched != los):
        bx, by, bz = bs_xyz[s]
        d2d = math.hypot(xs[i] - bx, xs[j] - by)
        d3d = math.hypot(d2d, zs[k] - bz)
        args = (d2d, d3d, float(zs[k]), float(bz), fc, floor, min_d)
        was = pathloss.link_loss_db(code, bool(los[i, j, k, s]), *args)
        now = pathloss.link_loss_db(code, bool(marched[i, j, k, s]), *args)
        mean_dbm[i, j, k, s] += was - now
    return marched


def _shadow_std_db(scenario: Scenario, los: np.ndarray, zs_m: np.ndarray) -> np.ndarray:
    """The shadowing's standard deviation of each link, dB: TR 36.777 Table B-3's for its LOS state and height."""
    code = pathloss.SCENARIOS[scenario.propagation.pathloss_model].code
    on = np.array([pathloss.shadow_std_db(code, True, float(z)) for z in zs_m])
    off = np.array([pathloss.shadow_std_db(code, False, float(z)) for z in zs_m])
    return np.where(los, on[None, None, :, None], off[None, None, :, None])


def valid_airspace(height_m: np.ndarray, res_m: float, xs_m: np.ndarray, zs_m: np.ndarray) -> np.ndarray:
    """Points more than `ROOF_CLEARANCE_M` above the raster's roof below them, ``(N, N, K)``.

    Examples
    --------
    >>> h = np.zeros((10, 10)); h[0, 0] = 30.0
    >>> valid_airspace(h, 2.0, np.array([0.0, 10.0]), np.array([30.0, 45.0]))[:, 0].tolist()
    [[False, True], [True, True]]
    """
    gx, gy = np.meshgrid(xs_m, xs_m, indexing="ij")
    roof = raster_height_at(height_m, res_m, gx, gy)
    return np.asarray(zs_m)[None, None, :] > roof[:, :, None] + ROOF_CLEARANCE_M


def sample(
    city: SkymapCity, share: float = 0.02, noise_db: float = 2.0, seed: int = 0, *, compat: str | None = None
) -> Samples:
    """Measurements at `share` of the valid points, drawn without replacement, each site's power plus noise.

    The flat index of point (i, j, k) is ``(i * nx + j) * nz + k``; the
    powers are the true ones plus ``noise_db`` times a standard normal each.
    By default `seed` draws the points (``round(share x valid)``, sorted)
    and then the noise. ``compat="skymap-code"`` draws as the SKYMAP code
    does: ``int(share x valid)`` points in the generator's order from
    `seed` (its studies seed it with 300 + the city's seed), and the noise
    from the city's own generator where the city left it (`city.stream`).

    Examples
    --------
    >>> s = sample(build_city(1), seed=0)  # doctest: +SKIP
    >>> s.flat.size, s.rsrp_dbm.shape  # doctest: +SKIP
    (664, (664, 3))
    """
    if not 0.0 < share <= 1.0:
        raise InvalidInputError(f"the sampled share is a number in (0, 1], not {share!r}.")
    if compat is not None and compat not in COMPATS:
        raise InvalidInputError(f"unknown compat {compat!r}; the switches are: {', '.join(COMPATS)}.")
    rng = np.random.default_rng(int(seed))
    points = np.flatnonzero(city.valid.ravel())
    true_of = city.rsrp_true_dbm.reshape(-1, city.n_sites)
    if compat == "skymap-code":
        if city.stream is None:
            raise InvalidInputError("the code's measurement noise continues a built city's generator; build the city.")
        flat = rng.choice(points, size=max(1, int(share * points.size)), replace=False)
        noise = np.random.default_rng()
        noise.bit_generator.state = city.stream
        true = true_of[flat]
        return Samples(flat, true + float(noise_db) * noise.standard_normal(true.shape))
    count = max(1, int(round(share * points.size)))
    flat = np.sort(rng.choice(points, size=count, replace=False))
    true = true_of[flat]
    return Samples(flat, true + float(noise_db) * rng.standard_normal(true.shape))


def load(path: str | os.PathLike) -> SkymapCity:
    """Read a city file (the ``--city FILE.npz`` layout), each defect refused with one sentence.

    The links' LOS is computed again from the raster's boxes and the sites,
    and the SINR from the powers, with the scenario's noise.

    Raises
    ------
    InvalidInputError
        A file that is not an ``.npz`` of arrays, a missing array, an array
        of the wrong shape or kind, a value that is not finite.
    """
    p = Path(path)
    try:
        with np.load(p, allow_pickle=False) as f:
            data = {name: f[name] for name in f.files}
    except FileNotFoundError:
        raise InvalidInputError(f"{p}: no such city file.") from None
    except (OSError, ValueError, zipfile.BadZipFile, EOFError):
        raise InvalidInputError(f"{p}: not a city file (an .npz of the arrays {', '.join(ARRAYS)}).") from None
    if not isinstance(data, dict):
        raise InvalidInputError(f"{p}: not a city file (an .npz of the arrays {', '.join(ARRAYS)}).")
    missing = [name for name in ARRAYS if name not in data]
    if missing:
        raise InvalidInputError(f"{p}: the city file lacks the array {missing[0]} (it needs {', '.join(ARRAYS)}).")
    for name, a in data.items():
        if name in ("valid",):
            continue
        if a.dtype.kind not in "fiu" or (a.dtype.kind == "f" and not np.isfinite(a).all()):
            raise InvalidInputError(f"{p}: {name} holds values that are not finite numbers (NaN or infinite).")
    height = data["building_height"].astype(np.float64)
    res = data["building_res_m"]
    bs, xs, zs = (data[k].astype(np.float64) for k in ("bs_xyz", "xs_m", "zs_m"))
    valid, rsrp = data["valid"], data["rsrp_true_dbm"].astype(np.float64)

    def bad(text: str):
        return InvalidInputError(f"{p}: {text}")

    if height.ndim != 2 or (height < 0).any():
        raise bad(f"building_height is a 2-D raster of heights >= 0 m, not an array of shape {height.shape}.")
    if res.shape != () or not float(res) > 0:
        raise bad("building_res_m is one number of metres above 0.")
    if bs.ndim != 2 or bs.shape[1] != 3 or bs.shape[0] < 1:
        raise bad(f"bs_xyz holds one row (x, y, z) in metres a site, not an array of shape {bs.shape}.")
    for name, axis in (("xs_m", xs), ("zs_m", zs)):
        if axis.ndim != 1 or axis.size < 2 or not (np.diff(axis) > 0).all():
            raise bad(f"{name} is an ascending axis of at least 2 values, not an array of shape {axis.shape}.")
    n, k, s = xs.size, zs.size, bs.shape[0]
    if valid.shape != (n, n, k) or valid.dtype.kind not in "bui" or not np.isin(valid, (0, 1)).all():
        raise bad(f"valid is a boolean array of shape {(n, n, k)} (xs_m, xs_m, zs_m), not {valid.dtype} {valid.shape}.")
    if rsrp.shape != (n, n, k, s):
        raise bad(f"rsrp_true_dbm has the shape {(n, n, k, s)} (xs_m, xs_m, zs_m, sites), not {rsrp.shape}.")
    extra: dict[str, np.ndarray | None] = {name: data.get(name) for name in OPTIONAL_ARRAYS}
    flat, measured = extra["sample_flat"], extra["sample_rsrp_dbm"]
    if (flat is None) != (measured is None):
        raise bad("sample_flat and sample_rsrp_dbm come together (the points, and each site's power at them).")
    if flat is not None and measured is not None:
        if flat.ndim != 1 or flat.dtype.kind not in "iu" or ((flat < 0) | (flat >= n * n * k)).any():
            raise bad(f"sample_flat holds flat point indices (i * nx + j) * nz + k from 0 to {n * n * k - 1}.")
        if measured.shape != (flat.size, s):
            raise bad(f"sample_rsrp_dbm has the shape {(flat.size, s)} (samples, sites), not {measured.shape}.")
    pairs = extra["pairs"]
    if pairs is not None and (
        pairs.ndim != 2 or pairs.shape[1] != 2 or pairs.dtype.kind not in "iu" or (pairs < 0).any()
    ):
        raise bad(f"pairs holds one row of 2 node indices >= 0 a pair, not an array of shape {pairs.shape}.")
    scenario = Scenario.packaged("skymap")
    noise = noise_power_dbm(scenario.carrier.bandwidth_mhz, scenario.ue.noise_figure_db)
    city = SkymapCity(
        building_height=height, building_res_m=float(res), bs_xyz=bs, xs_m=xs, zs_m=zs, valid=valid.astype(bool),
        rsrp_true_dbm=rsrp, los=np.zeros((n, n, k, s), dtype=bool), sinr_true_db=sinr_db(rsrp, noise),
        noise_dbm=float(noise), sample_flat=flat, sample_rsrp_dbm=measured, pairs=pairs,
    )  # fmt: skip
    return replace(city, los=links_los(city.buildings(), bs, xs, zs))


def links_los(buildings: Buildings, bs_xyz: np.ndarray, xs_m: np.ndarray, zs_m: np.ndarray) -> np.ndarray:
    """Each link's line of sight from each site to each grid point, ``(N, N, K, S)`` (the exact segment test)."""
    gx, gy, gz = np.meshgrid(xs_m, xs_m, zs_m, indexing="ij")
    points = np.column_stack([gx.ravel(), gy.ravel(), gz.ravel()])
    out = np.empty((*gx.shape, bs_xyz.shape[0]), dtype=bool)
    for s, site in enumerate(bs_xyz):
        out[..., s] = line_of_sight(buildings, np.broadcast_to(site, points.shape), points).reshape(gx.shape)
    return out
