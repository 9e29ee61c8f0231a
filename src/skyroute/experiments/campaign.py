"""Simulated measurement campaigns: fly a pattern over a scenario, log noisy samples, keep the truth.

A campaign turns a radio scenario into the logs a UAV with a modem on board
would bring back, so that the whole path from logs to a learned map to a
flight can be scored against a known truth:

- the scenario's shadow fading is switched on with stated numbers
  (:class:`Shadowing`: by default a standard deviation of 6 dB, an
  exponential horizontal decorrelation of 50 m, and a vertical one of 50 m:
  a field that decorrelates with height, :mod:`skyroute.radio.shadowing`),
  with the campaign's seed, so the truth is one realisation of the network;
  ``Shadowing(std_db=None)`` takes TR 36.777 Table B-3's value for the model
  and height instead, and ``vertical_decorrelation_m=None`` one 2-D field at
  every height;
- the UAV flies a pattern at each altitude (a serpentine ``"lawnmower"`` of
  lines `spacing_m` apart, or ``"random"`` straight tracks) and logs one row
  every `sample_every_m` along it, at the nearest map cell;
- each row carries the serving cell's SINR, RSRP (per resource element, as a
  modem reports it) and RSRQ with Gaussian measurement noise of `noise_db`
  (which stands for the fast fading a modem averages over too), the serving
  cell's PCI, and the `neighbours` strongest other cells' RSRP by PCI.

The truth (:class:`Truth`) is the noiseless map at every cell of every
altitude, as the volume a planner would fly on.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..config import CAMPAIGN_SHADOW_DECORRELATION_M, CAMPAIGN_SHADOW_STD_DB, CAMPAIGN_SHADOW_VERTICAL_DECORRELATION_M
from ..errors import InvalidInputError
from ..radio import Scenario
from ..radio.noise import noise_power_dbm
from ..radio.radiomap import compute, prepare
from ..radio.sites import Cells, network_cells, write_sites

if TYPE_CHECKING:
    from ..measurements import Measurements
    from ..volume import QualityVolume

__all__ = [
    "LOG_FORMATS",
    "PATTERNS",
    "SHADOWING_SETTINGS",
    "Shadowing",
    "Truth",
    "alt_file_name",
    "perturbed",
    "resource_elements",
    "shadowed",
    "simulate",
    "track",
    "write_logs",
]

#: Flight patterns a campaign flies, and what each is.
PATTERNS = {
    "lawnmower": "parallel lines along x, spacing_m apart, flown as a serpentine",
    "random": "straight tracks between seeded random points of the area, about as long in all as the lawnmower",
}

#: The layouts a campaign's logs are written in, and the reader's format name of each (None: by the suffix).
LOG_FORMATS: dict[str, str | None] = {"tidy": None, "drive-test": "drive-test"}

#: Where the campaign's clock starts (its rows' ``time``), UTC.
_EPOCH = np.datetime64("2026-01-01T08:00:00", "ns")
#: The UAV's ground speed while logging, m/s (the row times follow from it).
_SPEED_MPS = 10.0
#: Subcarriers of one resource block (TS 36.211), and the share of the channel the blocks fill.
_SUBCARRIERS = 12
_OCCUPIED = 0.9


def resource_elements(bandwidth_mhz: float) -> int:
    """Resource elements across the channel: 12 subcarriers per 180 kHz block, blocks filling 90 %.

    RSRP is the power of one resource element, so it is the cell's power
    over the bandwidth less ``10 log10`` of this number.

    >>> resource_elements(20.0)
    1200
    """
    blocks = max(1, round(bandwidth_mhz * 1000.0 * _OCCUPIED / 180.0))
    return _SUBCARRIERS * blocks


@dataclass(frozen=True, eq=False)
class Truth:
    """The true map of a simulated campaign, at every cell of every altitude.

    Attributes
    ----------
    sinr_db, rsrp_dbm : ndarray of float64, shape (N, M, K)
        SINR and the serving cell's RSRP (per resource element), dB and dBm;
        ``array[i, j, k]`` is cell (i, j) at ``altitudes_m[k]``.
    serving_cell : ndarray of int64, shape (N, M, K)
    x_m, y_m : ndarray of float64
        Cell centres along i and j, metres of the map frame.
    altitudes_m : tuple of float
    scenario : Scenario
        The scenario with its shadow fading switched on, as simulated.
    shadow_std_db : dict
        The shadow fading's standard deviation at each altitude, dB (the
        stated one, or TR 36.777's for the model and height).
    """

    sinr_db: np.ndarray
    rsrp_dbm: np.ndarray
    serving_cell: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    altitudes_m: tuple[float, ...]
    scenario: Scenario
    shadow_std_db: dict[float, float]

    @property
    def threshold_db(self) -> float:
        return float(self.scenario.quality.threshold_db)

    @property
    def resolution_m(self) -> float:
        return float(self.scenario.area.resolution_m)

    def layer_of(self, alt_m) -> np.ndarray:
        """The altitude index of each of `alt_m` (each must be one of the campaign's altitudes)."""
        alts = np.asarray(self.altitudes_m)
        a = np.atleast_1d(np.asarray(alt_m, dtype=float))
        k = np.abs(a[:, None] - alts[None, :]).argmin(axis=1)
        if not np.allclose(alts[k], a, atol=1e-6):
            raise InvalidInputError(f"the truth is known at {', '.join(f'{h:g}' for h in alts)} m only.")
        return k

    def cell_of(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        """The map cells (i, j) the points lie in, clipped to the area."""
        return _cells_of(self.scenario, x_m, y_m)

    def at(self, x_m, y_m, alt_m, quantity: str = "sinr_db") -> np.ndarray:
        """The true `quantity` at points of the area (their nearest cells) and campaign altitudes."""
        i, j = self.cell_of(x_m, y_m)
        k = self.layer_of(alt_m)
        return getattr(self, quantity)[i, j, np.broadcast_to(k, i.shape)]

    def points(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every cell centre of every altitude as flat ``x_m, y_m, alt_m`` arrays, in ``(i, j, k)`` order."""
        x, y, a = np.meshgrid(self.x_m, self.y_m, np.asarray(self.altitudes_m), indexing="ij")
        return x.ravel(), y.ravel(), a.ravel()

    def volume(self, threshold_db: float | None = None) -> QualityVolume:
        """The true :class:`~skyroute.QualityVolume` (binary outage at the threshold)."""
        from ..volume import QualityVolume

        area = self.scenario.area
        return QualityVolume.from_sinr(
            self.sinr_db, area.resolution_m, self.altitudes_m,
            self.threshold_db if threshold_db is None else threshold_db, area.origin_m, frame=area.frame,
        )  # fmt: skip


def _cells_of(scenario: Scenario, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
    area = scenario.area
    r, (x0, y0), (n, m) = float(area.resolution_m), area.origin_m, area.cells
    i = np.clip(np.floor((np.asarray(x_m, dtype=float) - x0) / r).astype(np.int64), 0, n - 1)
    j = np.clip(np.floor((np.asarray(y_m, dtype=float) - y0) / r).astype(np.int64), 0, m - 1)
    return i, j


@dataclass(frozen=True)
class Shadowing:
    """A campaign's shadow fading, stated (:mod:`skyroute.radio.shadowing`).

    Attributes
    ----------
    std_db : float or None
        Standard deviation, dB (default 6, issue 22's stated setting); None:
        TR 36.777 Table B-3's for the path-loss model and height.
    decorrelation_m : float
        Horizontal decorrelation distance, metres (default 50).
    vertical_decorrelation_m : float or None
        Vertical decorrelation distance, metres (default 50); None: one 2-D
        field at every height.
    """

    std_db: float | None = CAMPAIGN_SHADOW_STD_DB
    decorrelation_m: float = CAMPAIGN_SHADOW_DECORRELATION_M
    vertical_decorrelation_m: float | None = CAMPAIGN_SHADOW_VERTICAL_DECORRELATION_M

    def check(self) -> Shadowing:
        """Itself, or `InvalidInputError` naming the setting out of range."""
        sd = self.std_db
        if sd is not None and not (math.isfinite(sd) and 0 <= sd <= 30):
            raise InvalidInputError(f"the shadowing's standard deviation must be 0 to 30 dB, got {sd:g}.")
        for what, d in (("horizontal", self.decorrelation_m), ("vertical", self.vertical_decorrelation_m)):
            if d is not None and not (math.isfinite(d) and 0 < d <= 10_000):
                raise InvalidInputError(
                    f"the shadowing's {what} decorrelation must be 0 to 10 000 m (not 0), got {d:g}."
                )
        return self


#: Named shadowing settings the accuracy and planning benchmarks run under, each with where its numbers come from.
#: ``"issue"``: issue 22's stated 6 dB and 50 m. ``"3gpp-aerial"``: TR 36.777 Table B-3's standard deviation for
#: the path-loss model and height (UMa-AV LOS: ``4.64 exp(-0.0066 h)`` dB, 3.1 dB at 60 m) and TR 38.901
#: Table 7.5-6's decorrelation distance for UMa LOS (37 m); no 3GPP table gives a vertical one, so both keep 50 m.
SHADOWING_SETTINGS: dict[str, Shadowing] = {
    "issue": Shadowing(),
    "3gpp-aerial": Shadowing(std_db=None, decorrelation_m=37.0),
}


def shadowed(scenario: Scenario, *, shadowing: Shadowing | None = None, seed: int = 0) -> Scenario:
    """`scenario` with its shadow fading on as `shadowing` states (default :class:`Shadowing`), field seed `seed`."""
    sh = (shadowing or Shadowing()).check()
    return scenario.replace(
        propagation={
            "shadow_fading": True,
            "shadow_decorrelation_m": float(sh.decorrelation_m),
            "shadow_std_db": None if sh.std_db is None else float(sh.std_db),
            "shadow_vertical_decorrelation_m": None
            if sh.vertical_decorrelation_m is None
            else float(sh.vertical_decorrelation_m),
            "seed": int(seed),
        }
    )


def perturbed(
    scenario: Scenario, sites_path: str | os.PathLike, *, power_db: float = 3.0, tilt_deg: float = 2.0, seed: int = 0
) -> Scenario:
    """A scenario whose cells differ from `scenario`'s: the trend a learner is given when it is wrong.

    Each site's transmit power moves by a uniform draw in ``[-power_db,
    power_db]`` dB and each cell's electrical tilt by one in ``[-tilt_deg,
    tilt_deg]`` degrees (seeded). The cells are written as a sites file to
    `sites_path` (the scenario names it); shadow fading is off, as a
    planning scenario's is.
    """
    cells = network_cells(scenario)
    rng = np.random.default_rng([int(seed), 0x7E2D])
    n_sites = len(cells.site_names)
    site = cells.site_of_cell()
    power = cells.tx_power_dbm + rng.uniform(-power_db, power_db, n_sites)[site]
    tilt = cells.electrical_tilt_deg + rng.uniform(-tilt_deg, tilt_deg, cells.n_cells)
    moved = Cells(
        cells.site_names, cells.site_xy_m, cells.site_first, cells.names, cells.boresight_deg,
        cells.mechanical_tilt_deg, tilt, power, cells.height_m, cells.preset,
    )  # fmt: skip
    write_sites(sites_path, moved)
    data = scenario.to_dict()
    data["network"] = {"layout": "sites", "sites_file": str(Path(sites_path).resolve())}
    data["propagation"]["shadow_fading"] = False
    return Scenario.from_dict(data, "the perturbed scenario")


def track(
    scenario: Scenario, pattern: str = "lawnmower", *, spacing_m: float = 50.0, sample_every_m: float | None = None,
    seed: int = 0,
) -> np.ndarray:  # fmt: skip
    """The points a pattern logs over the scenario's area, in flight order: ``(P, 2)`` metres.

    The lawnmower's lines run along x at ``spacing_m / 2, 3 spacing_m / 2, ...``
    from the area's lower edge; ``"random"`` flies straight tracks between
    seeded random points of the area, as long in all as the lawnmower.
    Points are `sample_every_m` apart along the track (default: the map's
    resolution).
    """
    if pattern not in PATTERNS:
        raise InvalidInputError(f"--pattern is one of {', '.join(PATTERNS)}, got {pattern!r}.")
    area = scenario.area
    r = float(area.resolution_m)
    step = r if sample_every_m is None else float(sample_every_m)
    if not (math.isfinite(spacing_m) and spacing_m > 0):
        raise InvalidInputError(f"the spacing must be a positive number of metres, got {spacing_m:g}.")
    if not (math.isfinite(step) and step > 0):
        raise InvalidInputError(f"the sample spacing must be a positive number of metres, got {step:g}.")
    x0, y0 = area.origin_m
    width, height = area.cells[0] * r, area.cells[1] * r
    lines = np.arange(spacing_m / 2.0, height, spacing_m)
    if lines.size == 0:
        raise InvalidInputError(f"a spacing of {spacing_m:g} m leaves no line in an area {height:g} m across.")
    along = np.arange(step / 2.0, width, step)
    if pattern == "lawnmower":
        parts = []
        for n, y in enumerate(lines):
            xs = along if n % 2 == 0 else along[::-1]
            parts.append(np.column_stack([x0 + xs, np.full(xs.size, y0 + y)]))
        return np.concatenate(parts)
    rng = np.random.default_rng([int(seed), 0x7A5C])
    total = lines.size * width
    parts, flown = [], 0.0
    here = rng.uniform((0.0, 0.0), (width, height))
    while flown < total:
        there = rng.uniform((0.0, 0.0), (width, height))
        length = float(np.hypot(*(there - here)))
        s = np.arange(0.0, length, step)
        parts.append(here + (there - here) * (s / max(length, 1e-9))[:, None])
        flown += length
        here = there
    return np.concatenate(parts) + np.array([x0, y0])


def simulate(
    scenario: Scenario,
    *,
    altitudes_m,
    pattern: str = "lawnmower",
    spacing_m: float = 50.0,
    noise_db: float = 2.0,
    seed: int = 0,
    shadowing: Shadowing | None = None,
    sample_every_m: float | None = None,
    neighbours: int = 6,
) -> tuple[Measurements, Truth]:
    """Fly a measurement campaign over `scenario`: the logs and the true map they sample.

    Parameters
    ----------
    scenario : Scenario
        The network; its shadow fading is switched on here (see :func:`shadowed`).
    altitudes_m : sequence of float
        Heights above ground flown, one pass of the pattern each, metres.
    pattern, spacing_m, sample_every_m
        The flight pattern (:data:`PATTERNS`), its line spacing and the
        distance between logged rows along it, metres (:func:`track`).
    noise_db : float
        Standard deviation of the Gaussian error of each logged SINR, RSRP and RSRQ, dB.
    seed : int
        Seeds the shadow fields, the random tracks and the measurement noise.
    shadowing : Shadowing, optional
        The shadow fading's standard deviation and horizontal and vertical
        decorrelation (default: :class:`Shadowing`, 6 dB, 50 m, 50 m).
    neighbours : int
        Strongest non-serving cells logged per row (RSRP by PCI); 0 for none.

    Returns
    -------
    (Measurements, Truth)
        The rows (columns ``time``, ``x_m``, ``y_m``, ``alt_m``, ``rsrp_dbm``,
        ``rsrq_db``, ``sinr_db``, ``pci``, ``cell_id``; PCI and cell id are
        the cell's index in the network) with neighbour rows, and the truth.

    Examples
    --------
    >>> s = Scenario.paper().replace(area={"cells": (12, 12)})
    >>> meas, truth = simulate(s, altitudes_m=(60.0,), spacing_m=40.0, seed=1)
    >>> len(meas), truth.sinr_db.shape
    (36, (12, 12, 1))
    """
    from ..measurements import Measurements, pandas
    from ..radio.pathloss import SCENARIOS
    from ..radio.pathloss import shadow_std_db as model_std_db

    pd = pandas()
    alts = tuple(float(a) for a in np.atleast_1d(np.asarray(altitudes_m, dtype=float)))
    if not alts or not all(math.isfinite(a) and a > 0 for a in alts):
        raise InvalidInputError("the campaign's altitudes must be positive numbers of metres.")
    if len(set(alts)) != len(alts):
        raise InvalidInputError("each altitude is flown once; one is given twice.")
    if not (math.isfinite(noise_db) and noise_db >= 0):
        raise InvalidInputError(f"the measurement noise must be 0 dB or more, got {noise_db:g}.")
    if neighbours < 0:
        raise InvalidInputError(f"the number of neighbours logged must be 0 or more, got {neighbours}.")
    shadowing = (shadowing or Shadowing()).check()
    truth_scenario = shadowed(scenario, shadowing=shadowing, seed=seed)
    truth_scenario.replace(ue={"altitude_m": alts})  # every altitude in the path-loss model's range, or one sentence
    car, ue = truth_scenario.carrier, truth_scenario.ue
    re_db = 10.0 * math.log10(resource_elements(car.bandwidth_mhz))
    noise_mw = 10.0 ** (noise_power_dbm(car.bandwidth_mhz, ue.noise_figure_db) / 10.0)
    load = float(truth_scenario.propagation.interference_load)
    points = track(truth_scenario, pattern, spacing_m=spacing_m, sample_every_m=sample_every_m, seed=seed)
    rng = np.random.default_rng([int(seed), 0x5A3D])
    n, m = truth_scenario.area.cells
    shape = (n, m, len(alts))
    sinr, rsrp, serving = np.empty(shape), np.empty(shape), np.empty(shape, dtype=np.int64)
    tables: list[Any] = []
    neighbour_rows: list[tuple[int, int, float]] = []
    std: dict[float, float] = {}
    i, j = _cells_of(truth_scenario, points[:, 0], points[:, 1])
    dist = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    model = SCENARIOS[truth_scenario.propagation.pathloss_model].code
    start = _EPOCH
    for k, alt in enumerate(alts):
        rm = compute(truth_scenario, altitude_m=alt)
        sinr[:, :, k], serving[:, :, k] = rm.sinr_db, rm.serving_cell
        rsrp[:, :, k] = rm.rsrp_dbm - re_db
        std[alt] = float(model_std_db(model, True, alt)) if shadowing.std_db is None else float(shadowing.std_db)
        # Every cell's power at the rows' cells, with the same shadow fields as the map (the kernel's own sum).
        p_mw, _ = prepare(truth_scenario, altitude_m=alt).powers(np.column_stack([i, j]))
        total_mw = p_mw.sum(axis=1)
        best = serving[i, j, k]
        rssi_dbm = 10.0 * np.log10(load * total_mw + (1.0 - load) * p_mw[np.arange(i.size), best] + noise_mw)
        rsrp_k = rsrp[i, j, k]
        rows = i.size
        times = start + (dist / _SPEED_MPS * 1e9).astype("timedelta64[ns]")
        start = times[-1] + np.timedelta64(600, "s")  # ten minutes to climb to the next altitude
        table = pd.DataFrame(
            {
                "time": pd.to_datetime(times, utc=True),
                "x_m": rm.x_m[i],
                "y_m": rm.y_m[j],
                "alt_m": np.full(rows, alt),
                "rsrp_dbm": rsrp_k + rng.normal(0.0, noise_db, rows),
                # RSRQ = N_RB RSRP / RSSI (TS 36.214): the RE's power against the whole channel's, per block.
                "rsrq_db": rsrp_k
                + re_db
                - 10.0 * math.log10(_SUBCARRIERS)
                - rssi_dbm
                + rng.normal(0.0, noise_db, rows),
                "sinr_db": sinr[i, j, k] + rng.normal(0.0, noise_db, rows),
                "pci": pd.array(best, dtype="Int64"),
                "cell_id": pd.array(best, dtype="Int64"),
            }
        )
        offset = sum(int(len(t)) for t in tables)
        tables.append(table)
        if neighbours:
            order = np.argsort(-p_mw, axis=1)[:, : neighbours + 1]
            for r in range(rows):
                others = [c for c in order[r] if c != best[r]][:neighbours]
                for c in others:
                    neighbour_rows.append((offset + r, c, 10.0 * math.log10(p_mw[r, c]) - re_db))
    table = pd.concat(tables, ignore_index=True)
    neigh = None
    if neighbours:
        arr = np.array(neighbour_rows, dtype=float).reshape(-1, 3)
        neigh = pd.DataFrame(
            {
                "row": arr[:, 0].astype(np.int64),
                "pci": pd.array(arr[:, 1].astype(np.int64), dtype="Int64"),
                "rsrp_dbm": arr[:, 2] + rng.normal(0.0, noise_db, arr.shape[0]),
                "rsrq_db": np.full(arr.shape[0], np.nan),
            }
        )
    truth = Truth(sinr, rsrp, serving, rm.x_m, rm.y_m, alts, truth_scenario, std)
    return Measurements(table, neigh, (f"campaign:{pattern}:seed{seed}",), {}, truth_scenario.area.frame), truth


def alt_file_name(alt_m: float) -> str:
    """The log file of one altitude, as campaigns name them: ``60m.csv`` (``62.5m.csv``).

    >>> alt_file_name(60.0)
    '60m.csv'
    """
    return f"{alt_m:g}m.csv"


def write_logs(meas: Measurements, folder: str | os.PathLike, fmt: str = "tidy") -> list[Path]:
    """Write the rows one file per altitude, named by :func:`alt_file_name`; the paths written.

    ``fmt="tidy"``: skyroute's tidy CSV, its rows' columns and neighbours,
    ``alt_m`` kept, so each file reads back as it is. ``fmt="drive-test"``:
    the drive-test export layout (positions as latitude and longitude, so the
    scenario needs a geo frame; no altitude column: read it back with
    ``alt_from_name=True``). Both by :func:`skyroute.measurements.write`,
    each file whole or not at all.
    """
    from ..measurements import write

    if fmt not in LOG_FORMATS:
        raise InvalidInputError(f"the logs are written as {' or '.join(LOG_FORMATS)}, not {fmt!r}.")
    if fmt == "drive-test" and meas.frame is None:
        raise InvalidInputError(
            "the drive-test layout gives latitude and longitude; the scenario needs [area] anchor or crs."
        )
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    alt = meas.values("alt_m")
    return [write(meas.subset(alt == a), folder / alt_file_name(float(a)), LOG_FORMATS[fmt]) for a in np.unique(alt)]
