"""Quality maps learned from measurements, with their uncertainty: `learn` and `LearnedMap`.

`learn` fits a map of one quantity (``sinr_db``, ``rsrp_dbm``, ...) to the
samples of a :class:`~skyroute.measurements.Measurements` table:

- ``method="kriging"``: regression kriging. A trend (a constant, the mean of
  each altitude layer, or the scenario's radio model corrected by least
  squares) plus simple kriging of the residuals with an anisotropic 3-D
  covariance whose horizontal and vertical length scales are fitted
  separately (gstools), a nugget for measurement noise and fast fading, and
  local neighbourhoods found by a KD-tree in the anisotropic metric. Far from
  the data the prediction falls back to the trend, its standard deviation to
  the residuals' full one.
- ``method="knn"``: the baseline, inverse-distance-weighted k nearest
  neighbours in a 3-D metric whose vertical metres count `z_scale` times;
  its standard deviation is the neighbours' weighted spread, its outage
  probability the weighted share of neighbours below the threshold.

With ``by="pci"`` (``quantity="rsrp_dbm"``) each cell's received power is
learned apart, from the serving rows and the neighbour table, and
:meth:`LearnedMap.sinr` combines them into the SINR by Monte Carlo over
their joint predictive distribution (the residuals' cross-cell correlation).

Two standard deviations, and which is which: ``predict(...)`` gives by
default the standard deviation of the *latent* value (the map: what the
quantity is there on average over fast fading and measurement noise);
``measured=True`` adds the nugget, the spread of a new *measured* value
there. ``outage_probability`` takes the same switch. The fitted nugget
lumps measurement noise with fast fading and the small-scale structure of
the map that the samples are too far apart to resolve; with a known
measurement noise (``noise_db=``) only that noise is a measurement's own,
and the rest of the nugget stays in the latent standard deviation, the one
the outage probability of the true map uses.

Needs the ``learn`` extra (gstools for kriging, pandas for the table).

Examples
--------
>>> import numpy as np, pandas as pd
>>> from skyroute.measurements import Measurements
>>> rng = np.random.default_rng(0)
>>> x, y = rng.uniform(0, 500, 400), rng.uniform(0, 500, 400)
>>> table = pd.DataFrame({"x_m": x, "y_m": y, "alt_m": 60.0, "sinr_db": 5 + x / 100 + rng.normal(0, 1, 400)})
>>> lm = learn(Measurements(table), method="knn")
>>> mean, std = lm.predict([250.0], [250.0], [60.0])
>>> bool(abs(mean[0] - 7.5) < 1.0)
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from ._fit import Covariance, fit_covariance
from ._trend import TRENDS, ScenarioTrend, Trend, design_effect, make_trend

__all__ = ["METHODS", "TRENDS", "Covariance", "Kriging", "LatticeMap", "LearnedMap", "learn"]

#: The learning methods, each with what it is.
METHODS = {
    "kriging": "regression kriging: a trend plus local simple kriging of its residuals (anisotropic 3-D covariance)",
    "knn": "inverse-distance-weighted k nearest neighbours (the baseline)",
}
#: Neighbours of each prediction: kriging's local systems, and the kNN baseline's.
KRIGING_NEIGHBOURS = 32
KNN_NEIGHBOURS = 8
#: The most nodes a prediction lattice may have (two float64 arrays: 320 MB at this size).
LATTICE_MAX_NODES = 20_000_000
#: Points predicted in one batch (bounds the neighbour tables' memory).
_BATCH = 65536
#: Quantities with a physical range, as `skyroute.measurements` reads them.
QUANTITIES = ("sinr_db", "rsrp_dbm", "rsrq_db", "rssi_dbm")


def _positions(meas) -> tuple[np.ndarray, np.ndarray]:
    """East and north, metres: the reader's map frame (``xy_m``), else ``x_m``/``y_m``, else lat/lon in its frame."""
    if hasattr(meas, "xy_m"):
        xy = meas.xy_m()
        if isinstance(xy, np.ndarray) and xy.ndim == 2 and xy.shape[1] == 2:
            return xy[:, 0].astype(float), xy[:, 1].astype(float)
        x, y = xy
        return np.asarray(x, float), np.asarray(y, float)
    cols = meas.table.columns
    if "x_m" in cols and "y_m" in cols:
        return meas.values("x_m"), meas.values("y_m")
    if meas.frame is None:
        raise InvalidInputError("measurements in latitude and longitude need a map frame to learn in (meas.frame).")
    x, y = meas.frame.from_latlon(meas.values("lat"), meas.values("lon"))
    return np.asarray(x, float), np.asarray(y, float)


def gaussian_below(mean: np.ndarray, std: np.ndarray, threshold: float) -> np.ndarray:
    """``P(X < threshold)`` for Gaussian X of `mean` and `std` (a step where std is 0)."""
    from scipy.special import ndtr

    safe = np.where(std > 0, std, 1.0)
    return np.where(std > 0, ndtr((threshold - mean) / safe), (mean < threshold).astype(float))


def _threshold(threshold_db) -> float:
    try:
        t = float(threshold_db)
    except (TypeError, ValueError):
        t = math.nan
    if not math.isfinite(t):
        raise InvalidInputError(f"the threshold must be a finite number of dB, got {threshold_db!r}.")
    return t


def _points(x_m, y_m, alt_m) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple]:
    try:
        x, y, z = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x_m, y_m, alt_m)))
    except ValueError:
        raise InvalidInputError("x_m, y_m and alt_m must have one shape (or broadcast to one).") from None
    if not (np.isfinite(x).all() and np.isfinite(y).all() and np.isfinite(z).all()):
        raise InvalidInputError("the points to predict at must be finite numbers of metres.")
    return x.ravel(), y.ravel(), z.ravel(), x.shape


@dataclass(frozen=True)
class Kriging:
    """Kriging's own settings, bundled: :func:`learn` takes them as ``kriging=Kriging(...)`` or as flat keywords.

    Attributes
    ----------
    length_scales_m : (float, float) or None
        Hold the horizontal and vertical length scales, metres, instead of fitting them.
    model : str
        The covariance family: ``"Exponential"`` (default), ``"Gaussian"``, ``"Matern32"`` or ``"auto"``.
    noise_db : float or None
        The known measurement noise's standard deviation, dB (see :func:`learn`).
    scaled_residuals : bool
        Krige the residuals divided by the scenario's shadowing standard deviation of each link (see
        :func:`learn`).
    """

    length_scales_m: tuple[float, float] | None = None
    model: str = "Exponential"
    noise_db: float | None = None
    scaled_residuals: bool = False


def _kriging(kriging: Kriging | None, flat: dict[str, Any]) -> Kriging:
    """`kriging`, or the flat keywords that differ from the defaults; never both (one place for each setting)."""
    defaults = Kriging()
    given = {name: value for name, value in flat.items() if value != getattr(defaults, name)}
    if kriging is None:
        return Kriging(**given)
    if not isinstance(kriging, Kriging):
        raise InvalidInputError(f"kriging= takes a skyroute.learn.Kriging, got {type(kriging).__name__}.")
    if given:
        raise InvalidInputError(
            f"{', '.join(sorted(given))} given both as a keyword and in kriging=; give each setting once."
        )
    return kriging


@dataclass(frozen=True)
class LearnOptions:
    """How :func:`learn` fits one quantity, checked once there (see its parameters)."""

    method: str
    trend: str
    scenario: Any
    seed: int
    neighbours: int
    z_scale: float
    length_scales_m: tuple[float, float] | None
    model: str = "Exponential"
    noise_db: float | None = None
    scaled_residuals: bool = False


@dataclass(eq=False)
class LearnedMap:
    """A map of `quantity` learned from samples: its mean, standard deviation and outage probability anywhere.

    Build one with :func:`learn`. Positions are metres east and north in the
    measurements' frame (`frame`), altitudes metres above ground.

    Attributes
    ----------
    quantity : str
    method : str
        ``"kriging"`` or ``"knn"``.
    trend : Trend
        The fitted trend (``trend.name``: ``"none"``, ``"altitude"``, ``"scenario"``).
    covariance : Covariance or None
        The fitted residual covariance (kriging).
    n_samples : int
        The samples it learned from.
    dropped : dict
        Samples left out, by reason (ground rows, no value of the quantity).
    cells : dict or None
        With ``by="pci"``: each cell's own LearnedMap, by PCI.
    cell_correlation : ndarray or None
        With ``by="pci"``: the correlation of the cells' residuals, in the order of `cells`.
    background : Trend or None
        With ``by="pci"`` and ``trend="scenario"``: the summed power (dBm, on the logs' scale) of the
        scenario's cells not learned (never logged, or too few samples), which :meth:`sinr` counts as
        interference.
    noise_db : float or None
        The known measurement noise's standard deviation, dB (``learn(noise_db=...)``): of the nugget, only
        its square is a measured value's own; None: the whole nugget is.
    scaled : bool
        The residuals were kriged divided by the trend's shadowing standard deviation of each link
        (``learn(scaled_residuals=True)``): `covariance` is then that of the unit-variance field, its
        nugget the scaled samples' mean one, and :attr:`nugget_db` the nugget in dB^2.
    """

    quantity: str
    method: str
    trend: Trend
    covariance: Covariance | None
    n_samples: int
    dropped: dict[str, int]
    frame: Any = None
    seed: int = 0
    neighbours: int = KRIGING_NEIGHBOURS
    z_scale: float = 1.0
    cells: dict[int, LearnedMap] | None = None
    cell_correlation: np.ndarray | None = None
    skipped_cells: dict[int, int] = field(default_factory=dict)
    background: Trend | None = None
    noise_db: float | None = None
    scaled: bool = False
    _xyz: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)), repr=False)
    _values: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    _scaled: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)), repr=False)
    _residual: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    _tree: Any = field(default=None, repr=False)
    _shadow: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    _nugget: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)

    def __repr__(self) -> str:
        if self.cells is not None:
            return (
                f"LearnedMap({self.quantity} of {len(self.cells)} cells by PCI, {self.method}, "
                f"{self.n_samples} samples)"
            )
        text = f"LearnedMap({self.quantity}, {self.method}, trend {self.trend.name}, {self.n_samples} samples"
        c = self.covariance
        if c is not None:
            text += (
                f", {c.model} L_h {c.length_h_m:.0f} m L_v {c.length_v_m:.0f} m, sd {math.sqrt(c.var):.2f}, "
                f"nugget sd {math.sqrt(c.nugget):.2f}"
            )
            if self.noise_db is not None:
                text += f", noise sd {self.noise_db:.2f}"
            if self.scaled:
                text += ", residuals scaled by the shadowing's sd"
        return text + ")"

    # -- construction -------------------------------------------------------
    def _prepare(self) -> None:
        """Scale the samples to the metric and build the KD-tree."""
        from scipy.spatial import cKDTree

        if self.covariance is not None:
            lh, lv = self.covariance.length_h_m, self.covariance.length_v_m
            self._scaled = self._xyz / np.array([lh, lh, lv])
            self._residual = self._values - self.trend(self._xyz[:, 0], self._xyz[:, 1], self._xyz[:, 2])
            self._shadow = self._shadow_at(*self._xyz.T)
            self._residual = self._residual / self._shadow
            # A noise of one size in dB is (noise / sigma_i)^2 on sample i's scaled residual.
            self._nugget = self.nugget_db / self._shadow**2
        else:
            self._scaled = self._xyz * np.array([1.0, 1.0, self.z_scale])
        self._tree = cKDTree(self._scaled)

    def _shadow_at(self, x, y, z) -> np.ndarray:
        """The factor of the kriged residual at the points: the trend's shadowing sd when scaled, else 1."""
        if not self.scaled:
            return np.ones(np.size(x))
        t = self.trend
        assert isinstance(t, ScenarioTrend)
        return np.asarray(t.shadow_std(x, y, z), float).ravel()

    @property
    def nugget_db(self) -> float:
        """The nugget in dB^2: the covariance's own, or with scaled residuals the noise in dB it stands for.

        Scaled, sample `i`'s nugget is ``nugget_db / sigma_i^2``, and
        `nugget_db` is the one whose mean over the samples is the fitted
        nugget of the scaled residuals: ``nugget / mean(1 / sigma_i^2)``.
        """
        c = self.covariance
        if c is None:
            return 0.0
        if not self.scaled:
            return c.nugget
        return c.nugget / float(np.mean(self._shadow**-2.0))

    # -- prediction ---------------------------------------------------------
    def added_variance(self, measured: bool) -> float:
        """What the nugget adds to the kriging variance: of the latent value, or of a measured one (dB^2).

        Without a known noise the nugget is all a measurement's own (the
        latent value adds nothing). With ``noise_db``, the nugget beyond the
        noise's variance is small-scale structure of the map, unresolved
        between the samples: the latent value keeps it, and a measured
        value adds the noise (never less than the nugget).
        """
        if self.covariance is None:
            return 0.0
        nugget = self.nugget_db
        if self.noise_db is None:
            return nugget if measured else 0.0
        noise = self.noise_db**2
        return max(nugget, noise) if measured else max(nugget - noise, 0.0)

    def _require_single(self, what: str) -> None:
        if self.cells is not None:
            raise InvalidInputError(
                f"this map learned each cell apart (by PCI); {what} is per cell: use .cell(pci), or .sinr(...)."
            )

    def _scale(self, x, y, z) -> np.ndarray:
        pts = np.column_stack([x, y, z])
        if self.covariance is not None:
            lh, lv = self.covariance.length_h_m, self.covariance.length_v_m
            return pts / np.array([lh, lh, lv])
        return pts * np.array([1.0, 1.0, self.z_scale])

    def _run(self, x, y, z, threshold: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Mean, latent variance (kriging) or spread (kNN), and kNN's share below `threshold`, batch by batch."""
        from . import _kernel

        n = x.size
        mean, second, below = np.empty(n), np.empty(n), np.full(n, np.nan)
        k = min(self.neighbours, len(self._values))
        for start in range(0, n, _BATCH):
            stop = min(n, start + _BATCH)
            q = self._scale(x[start:stop], y[start:stop], z[start:stop])
            dist, idx = self._tree.query(q, k=k, workers=-1)
            dist, idx = dist.reshape(len(q), k), idx.reshape(len(q), k).astype(np.int64)
            if self.covariance is None:
                _kernel.knn(self._values, dist, idx, 2.0, threshold, mean[start:stop], second[start:stop],
                            below[start:stop])  # fmt: skip
            else:
                c = self.covariance
                m, v = np.empty(len(q)), np.empty(len(q))
                _kernel.krige(self._scaled, self._residual, q, idx, c.code, c.var, self._nugget, m, v)
                sd = self._shadow_at(x[start:stop], y[start:stop], z[start:stop])
                mean[start:stop] = sd * m + self.trend(x[start:stop], y[start:stop], z[start:stop])
                second[start:stop] = sd**2 * v
        return mean, second, below

    def loo_residuals(self) -> np.ndarray:
        """Each sample's value minus its leave-one-out prediction (the sample itself left out of its neighbours).

        Kriging's prediction is its latent mean, so the residual holds the
        nugget too.
        """
        from . import _kernel

        self._require_single("loo_residuals")
        n = len(self._values)
        k = min(self.neighbours, n - 1)
        if k < 1:
            raise InvalidInputError("leave-one-out residuals need at least 2 samples.")
        out = np.empty(n)
        for start in range(0, n, _BATCH):
            stop = min(n, start + _BATCH)
            q = self._scaled[start:stop]
            dist, idx = self._tree.query(q, k=k + 1, workers=-1)
            own = idx == np.arange(start, stop)[:, None]
            own[~own.any(axis=1), -1] = True  # a sample shadowed by duplicates drops its farthest neighbour instead
            keep = np.argsort(own, axis=1, kind="stable")[:, :k]
            dist, idx = np.take_along_axis(dist, keep, 1), np.take_along_axis(idx, keep, 1).astype(np.int64)
            if self.covariance is None:
                mean, spread, below = np.empty(len(q)), np.empty(len(q)), np.empty(len(q))
                _kernel.knn(self._values, dist, idx, 2.0, 0.0, mean, spread, below)
                out[start:stop] = self._values[start:stop] - mean
            else:
                c = self.covariance
                m, v = np.empty(len(q)), np.empty(len(q))
                _kernel.krige(self._scaled, self._residual, q, idx, c.code, c.var, self._nugget, m, v)
                out[start:stop] = (self._residual[start:stop] - m) * self._shadow[start:stop]
        return out

    def predict(self, x_m, y_m, alt_m, *, measured: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """The mean and standard deviation of the quantity at the points (arrays of the points' shape).

        Parameters
        ----------
        x_m, y_m, alt_m : array_like
            Metres east and north in the map's frame, and above ground.
        measured : bool
            False (default): the standard deviation of the latent value, the
            map's own uncertainty. True: of a new measured value there, the
            nugget (noise and fast fading) added. kNN has one spread for both.
        """
        mean, std, _ = self.predict_all(x_m, y_m, alt_m, None, measured=measured)
        return mean, std

    def outage_probability(self, x_m, y_m, alt_m, threshold_db: float, *, measured: bool = False) -> np.ndarray:
        """P(quantity < `threshold_db`) at the points, from the Gaussian predictive distribution.

        kNN: the distance-weighted share of its neighbours below the threshold.
        A per-cell map gives the SINR's outage probability (:meth:`sinr`).
        """
        if self.cells is not None:
            return self.sinr(x_m, y_m, alt_m, _threshold(threshold_db), measured=measured)[2]
        p = self.predict_all(x_m, y_m, alt_m, threshold_db, measured=measured)[2]
        assert p is not None
        return p

    def predict_all(self, x_m, y_m, alt_m, threshold_db: float | None, *, measured: bool = False):
        """Mean, standard deviation and (with a threshold) outage probability in one pass; see :meth:`predict`."""
        self._require_single("predict")
        t = math.nan if threshold_db is None else _threshold(threshold_db)
        x, y, z, shape = _points(x_m, y_m, alt_m)
        mean, second, below = self._run(x, y, z, t)
        p: np.ndarray | None = None
        if self.covariance is None:
            std, p = second, (below if threshold_db is not None else None)
        else:
            std = np.sqrt(second + self.added_variance(measured))
            if threshold_db is not None:
                p = gaussian_below(mean, std, t)
        return mean.reshape(shape), std.reshape(shape), None if p is None else p.reshape(shape)

    def on_lattice(self, spacing_m: tuple[float, float] | None = None, extent=None, alt_range_m=None) -> LatticeMap:
        """A fast copy of this kriging map: its residual mean and latent variance on a lattice, interpolated.

        The trend stays exact at every point; the kriged residual and its
        variance are predicted exactly at the lattice nodes and trilinear in
        between; points outside the lattice are predicted exactly.

        Parameters
        ----------
        spacing_m : (float, float), optional
            Horizontal and vertical node spacing (default: a sixth of each
            fitted length scale).
        extent : (x_min, x_max, y_min, y_max), optional
            Default: the samples' bounding box.
        alt_range_m : (float, float), optional
            Default: the samples' altitudes.
        """
        self._require_single("on_lattice")
        if self.covariance is None:
            raise InvalidInputError("on_lattice interpolates kriging; kNN predicts fast as it is.")
        c = self.covariance
        sh, sv = (c.length_h_m / 6.0, c.length_v_m / 6.0) if spacing_m is None else (float(v) for v in spacing_m)
        if not (sh > 0 and sv > 0 and math.isfinite(sh) and math.isfinite(sv)):
            raise InvalidInputError(f"the lattice spacing must be two positive numbers of metres, got {spacing_m!r}.")
        x0, x1, y0, y1 = self.extent_m() if extent is None else (float(v) for v in extent)
        z0, z1 = (
            (float(self._xyz[:, 2].min()), float(self._xyz[:, 2].max()))
            if alt_range_m is None
            else (float(v) for v in alt_range_m)
        )
        axes = [np.linspace(lo, hi, max(2, math.ceil((hi - lo) / d) + 1)) for lo, hi, d in
                ((x0, x1, sh), (y0, y1, sh), (z0, z1, sv))]  # fmt: skip
        nodes = math.prod(a.size for a in axes)
        if nodes > LATTICE_MAX_NODES:
            raise InvalidInputError(
                f"the lattice would have {nodes:,} nodes (more than {LATTICE_MAX_NODES:,}); give a coarser spacing_m "
                "or a smaller extent."
            )
        gx, gy, gz = np.meshgrid(*axes, indexing="ij")
        x, y, z = gx.ravel(), gy.ravel(), gz.ravel()
        mean, var, _ = self._run(x, y, z, math.nan)
        residual = (mean - self.trend(x, y, z)).reshape(gx.shape)
        step = np.array([a[1] - a[0] for a in axes])
        origin = np.array([a[0] for a in axes])
        return LatticeMap(self, origin, step, residual, var.reshape(gx.shape),
                          (x0, x1, y0, y1, z0, z1))  # fmt: skip

    # -- per cell -----------------------------------------------------------
    def cell(self, pci: int) -> LearnedMap:
        """The learned received power of cell `pci` (a map learned ``by="pci"``)."""
        if self.cells is None:
            raise InvalidInputError("this map was not learned by cell; learn(..., by='pci') learns each cell.")
        if int(pci) not in self.cells:
            raise InvalidInputError(f"no cell with PCI {pci}; the cells are {', '.join(map(str, self.cells))}.")
        return self.cells[int(pci)]

    def sinr(self, x_m, y_m, alt_m, threshold_db: float | None = None, *, noise_dbm: float | None = None,
             draws: int = 256, measured: bool = False, seed: int | None = None):  # fmt: skip
        """The SINR of the per-cell powers: mean, standard deviation and ``P(SINR < threshold_db)``.

        See :func:`skyroute.learn._cells.sinr` for the model (the strongest
        cell serves, the others interfere, noise `noise_dbm` per resource
        element).
        """
        from ._cells import sinr

        if self.cells is None:
            raise InvalidInputError("sinr(...) combines per-cell powers; learn(..., quantity='rsrp_dbm', by='pci').")
        return sinr(self, x_m, y_m, alt_m, threshold_db, noise_dbm=noise_dbm, draws=draws, measured=measured,
                    seed=self.seed if seed is None else seed)  # fmt: skip

    # -- grids --------------------------------------------------------------
    def extent_m(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` of the samples, metres."""
        xyz = self._xyz if self.cells is None else np.concatenate([c._xyz for c in self.cells.values()])
        return float(xyz[:, 0].min()), float(xyz[:, 0].max()), float(xyz[:, 1].min()), float(xyz[:, 1].max())

    def _grid(self, resolution_m: float, extent) -> tuple[np.ndarray, np.ndarray, tuple[float, float]]:
        res = float(resolution_m)
        if not (math.isfinite(res) and res > 0):
            raise InvalidInputError(f"the resolution must be a positive number of metres, got {resolution_m!r}.")
        x0, x1, y0, y1 = self.extent_m() if extent is None else (float(v) for v in extent)
        if not (x1 > x0 and y1 > y0):
            raise InvalidInputError("the extent must be (x_min, x_max, y_min, y_max) with each max above its min.")
        n, m = max(1, math.ceil((x1 - x0) / res - 1e-9)), max(1, math.ceil((y1 - y0) / res - 1e-9))
        return x0 + (np.arange(n) + 0.5) * res, y0 + (np.arange(m) + 0.5) * res, (x0, y0)

    def _layers(self, xs, ys, alt_m: float, threshold: float, measured: bool):
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        gz = np.full(gx.shape, float(alt_m))
        if self.cells is not None:
            return self.sinr(gx, gy, gz, threshold, measured=measured)
        return self.predict_all(gx, gy, gz, threshold, measured=measured)

    def _metadata(self) -> dict:
        meta: dict[str, Any] = {"learned": repr(self), "quantity": self.quantity, "method": self.method}
        if self.covariance is not None:
            c = self.covariance
            meta["covariance"] = {"model": c.model, "var": c.var, "nugget": c.nugget, "length_h_m": c.length_h_m,
                                  "length_v_m": c.length_v_m}  # fmt: skip
        if self.noise_db is not None:
            meta["noise_db"] = self.noise_db
        return meta

    def to_volume(self, resolution_m: float, altitudes_m, threshold_db: float, extent=None, *,
                  measured: bool = False):  # fmt: skip
        """A :class:`~skyroute.QualityVolume`: soft outage P(quantity < `threshold_db`), and mean and std layers.

        `extent` is ``(x_min, x_max, y_min, y_max)`` in metres (default: the
        samples' bounding box); every cell centre is predicted exactly (no
        interpolation). A per-cell map gives the SINR's layers.
        """
        from ..volume import QualityVolume

        alts = np.sort(np.asarray(altitudes_m, dtype=float).ravel())
        xs, ys, origin = self._grid(resolution_m, extent)
        layers = [self._layers(xs, ys, a, float(threshold_db), measured) for a in alts]
        mean, std, p = (np.stack([lay[i] for lay in layers], axis=2) for i in range(3))
        return QualityVolume.from_probability(
            np.clip(p, 0.0, 1.0), float(resolution_m), alts, origin, mean=mean, std=std,
            threshold_db=float(threshold_db), frame=self.frame, metadata=self._metadata(),
        )  # fmt: skip

    def to_map(self, alt_m: float, resolution_m: float, threshold_db: float, extent=None, *,
               measured: bool = False):  # fmt: skip
        """A :class:`~skyroute.QualityMap` at altitude `alt_m`, as :meth:`to_volume` makes each layer."""
        from ..qmap import QualityMap

        xs, ys, origin = self._grid(resolution_m, extent)
        mean, std, p = self._layers(xs, ys, float(alt_m), float(threshold_db), measured)
        meta = {**self._metadata(), "height_m": float(alt_m)}
        return QualityMap.from_probability(
            np.clip(p, 0.0, 1.0), float(resolution_m), origin, meta, self.frame, mean=mean, std=std,
            threshold_db=float(threshold_db),
        )  # fmt: skip


@dataclass(eq=False)
class LatticeMap:
    """A kriging map made fast: the kriged residual and its latent variance on a lattice, trilinear in between.

    Made by :meth:`LearnedMap.on_lattice`; `predict` and
    `outage_probability` as the map's. The interpolation error is measured,
    not bounded a priori: `error` (:meth:`error`) compares it with exact
    kriging at seeded points inside the lattice.
    """

    base: LearnedMap
    origin: np.ndarray
    step: np.ndarray
    residual: np.ndarray
    variance: np.ndarray
    box: tuple[float, float, float, float, float, float]

    def __repr__(self) -> str:
        n = self.residual.shape
        return (
            f"LatticeMap({n[0]} x {n[1]} x {n[2]} nodes, {self.step[0]:.1f} m x {self.step[2]:.1f} m, of {self.base!r})"
        )

    def predict_all(self, x_m, y_m, alt_m, threshold_db: float | None, *, measured: bool = False):
        """Mean, standard deviation and (with a threshold) outage probability, as :meth:`LearnedMap.predict_all`."""
        from . import _kernel

        x, y, z, shape = _points(x_m, y_m, alt_m)
        res, var, inside = np.empty(x.size), np.empty(x.size), np.empty(x.size, dtype=np.bool_)
        _kernel.trilinear_pair(self.residual, self.variance, self.origin, self.step, np.asarray(self.box, float),
                               x, y, z, res, var, inside)  # fmt: skip
        mean = self.base.trend(x, y, z)
        if not inside.all():
            out = ~inside
            m_out, v_out, _ = self.base._run(x[out], y[out], z[out], math.nan)
            res[out] = m_out - mean[out]
            var[out] = v_out
        mean += res
        std = np.sqrt(np.maximum(var, 0.0) + self.base.added_variance(measured))
        p = None
        if threshold_db is not None:
            p = gaussian_below(mean, std, _threshold(threshold_db)).reshape(shape)
        return mean.reshape(shape), std.reshape(shape), p

    def predict(self, x_m, y_m, alt_m, *, measured: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """The mean and standard deviation, as :meth:`LearnedMap.predict`."""
        mean, std, _ = self.predict_all(x_m, y_m, alt_m, None, measured=measured)
        return mean, std

    def outage_probability(self, x_m, y_m, alt_m, threshold_db: float, *, measured: bool = False) -> np.ndarray:
        """P(quantity < `threshold_db`), as :meth:`LearnedMap.outage_probability`."""
        p = self.predict_all(x_m, y_m, alt_m, threshold_db, measured=measured)[2]
        assert p is not None
        return p

    def error(self, points: int = 2000, seed: int = 0) -> tuple[float, float]:
        """The largest difference from exact kriging of the mean and of the std, dB, at seeded points inside."""
        rng = np.random.default_rng(seed)
        x0, x1, y0, y1, z0, z1 = self.box
        x, y, z = rng.uniform(x0, x1, points), rng.uniform(y0, y1, points), rng.uniform(z0, z1, points)
        m_fast, s_fast = self.predict(x, y, z)
        m_exact, s_exact = self.base.predict(x, y, z)
        return float(np.abs(m_fast - m_exact).max()), float(np.abs(s_fast - s_exact).max())


def learn(
    meas,
    quantity: str = "sinr_db",
    *,
    method: str = "kriging",
    trend: str = "none",
    scenario=None,
    by: str | None = None,
    seed: int = 0,
    neighbours: int | None = None,
    z_scale: float = 1.0,
    length_scales_m: tuple[float, float] | None = None,
    model: str = "Exponential",
    min_cell_samples: int = 30,
    noise_db: float | None = None,
    scaled_residuals: bool = False,
    kriging: Kriging | None = None,
) -> LearnedMap:
    """Learn the map of `quantity` from the measurements `meas` (its rows in flight).

    Parameters
    ----------
    meas : Measurements
    quantity : str
        A column of the table: ``sinr_db``, ``rsrp_dbm``, ``rsrq_db``, ``rssi_dbm``.
    method : {"kriging", "knn"}
        See `METHODS`.
    trend : {"none", "altitude", "scenario"}
        What kriging takes the residuals of: the mean, each altitude
        layer's mean, or `scenario`'s predicted quantity (corrected by least
        squares). kNN ignores it.
    scenario : skyroute.radio.Scenario, optional
        The network's radio model, for ``trend="scenario"``.
    by : {None, "pci"}
        ``"pci"``: learn each cell's power apart (``quantity="rsrp_dbm"``).
        With ``trend="scenario"`` each cell's trend is its own power in the
        scenario (a log's PCI is the cell's index in the scenario's network,
        as ``skyroute campaign`` writes it), and the cells not learned
        interfere at the scenario's power in :meth:`LearnedMap.sinr`.
    seed : int
        Seeds the variogram's sample draw and the SINR's Monte Carlo.
    neighbours : int, optional
        Neighbours of each prediction (default 32 for kriging, 8 for kNN).
    z_scale : float
        kNN: how many horizontal metres one vertical metre counts as.
    length_scales_m : (float, float), optional
        Kriging: hold the horizontal and vertical length scales (metres)
        instead of fitting them.
    model : str
        Kriging: the covariance family, ``"Exponential"`` (default, the
        standard model of shadowing), ``"Gaussian"``, ``"Matern32"``, or
        ``"auto"`` (the best fit of the three).
    min_cell_samples : int
        ``by="pci"``: cells with fewer samples are left out (counted in
        ``skipped_cells``).
    noise_db : float, optional
        Kriging: the measurement noise's standard deviation, dB, when it is
        known (a modem's stated accuracy, or the spread of repeated
        measurements at one point). The nugget is fitted no lower than its
        square; a measured value's spread adds the noise, and the rest of
        the nugget (small-scale structure between the samples) stays in the
        latent standard deviation. None (default): the whole nugget is
        noise, as before.
    scaled_residuals : bool
        Kriging with ``trend="scenario"`` and ``by="pci"``: shadowing is
        ``sigma(x) u(x)``, a unit-variance field `u` times the link's
        standard deviation, which the scenario states (in TR 36.777 wider in
        NLOS than in LOS, and narrowing with height in LOS). True: krige `u`
        from each residual divided by its link's ``sigma_i``
        (:meth:`~._trend.ScenarioTrend.shadow_std`), each sample's nugget
        ``nugget_db / sigma_i^2`` (a noise of one size in dB), and predict
        ``sigma(x) u_hat(x)`` with standard deviation ``sigma(x) sd_u(x)``:
        the map is as uncertain as the physics says where LOS and NLOS mix,
        rather than one stationary variance everywhere. False (default):
        the residuals as they are.
    kriging : Kriging, optional
        `length_scales_m`, `model`, `noise_db` and `scaled_residuals` in one
        object (each setting given once: here or as its keyword).

    Raises
    ------
    InvalidInputError
        An unknown method, trend, quantity or grouping, or too few samples.
    MissingExtraError
        Kriging without gstools (the ``learn`` extra).
    """
    if method not in METHODS:
        raise InvalidInputError(f"unknown method {method!r}; choose one of: {', '.join(METHODS)}.")
    if trend not in TRENDS:
        raise InvalidInputError(f"unknown trend {trend!r}; choose one of: {', '.join(TRENDS)}.")
    if by not in (None, "pci"):
        raise InvalidInputError(f"learn groups by 'pci' or not at all, not by {by!r}.")
    if not (math.isfinite(float(z_scale)) and float(z_scale) > 0):
        raise InvalidInputError(f"z_scale must be a positive number, got {z_scale!r}.")
    settings = _kriging(kriging, {"length_scales_m": length_scales_m, "model": model, "noise_db": noise_db,
                                  "scaled_residuals": scaled_residuals})  # fmt: skip
    length_scales_m, model, noise_db = settings.length_scales_m, settings.model, settings.noise_db
    scaled_residuals = bool(settings.scaled_residuals)
    if scaled_residuals and not (method == "kriging" and trend == "scenario" and by == "pci"):
        raise InvalidInputError(
            "scaled_residuals=True divides each cell's residuals by its link's shadowing sd, which the scenario "
            "states: it needs method='kriging', trend='scenario' and by='pci'."
        )
    if noise_db is not None:
        if method != "kriging":
            raise InvalidInputError("noise_db= is kriging's: kNN's spread is its neighbours' and holds the noise.")
        try:
            noise_db = float(noise_db)
        except (TypeError, ValueError):
            noise_db = math.nan
        if not (math.isfinite(noise_db) and noise_db >= 0):
            raise InvalidInputError(f"noise_db must be 0 dB or more, got {noise_db!r}.")
    k = (KRIGING_NEIGHBOURS if method == "kriging" else KNN_NEIGHBOURS) if neighbours is None else int(neighbours)
    if k < 1:
        raise InvalidInputError(f"neighbours must be at least 1, got {neighbours!r}.")
    flying = meas.flying()
    dropped = {}
    if len(flying) < len(meas):
        dropped["on the ground"] = len(meas) - len(flying)
    x, y = _positions(flying)
    z = flying.values("alt_m")
    options = LearnOptions(method, trend, scenario, seed, k, float(z_scale), length_scales_m, model, noise_db,
                           scaled_residuals)  # fmt: skip
    if by == "pci":
        from ._cells import learn_cells

        if quantity != "rsrp_dbm":
            raise InvalidInputError(f"learning by cell learns each cell's rsrp_dbm, not {quantity}.")
        return learn_cells(flying, x, y, z, dropped, options, frame=flying.frame, min_samples=int(min_cell_samples))
    values = flying.values(quantity)
    return fit_samples(x, y, z, values, quantity, dropped, options, frame=flying.frame)


def fit_samples(x, y, z, values, quantity, dropped, options: LearnOptions, *, frame=None, cell: int | None = None,
                powers=None) -> LearnedMap:  # fmt: skip
    """Learn from sample arrays (the samples with a NaN value are left out and counted).

    `cell` (with `powers`, a shared :class:`~._trend.CellPowers`): the scenario trend is that cell's power.
    """
    method, trend, scenario, seed = options.method, options.trend, options.scenario, options.seed
    neighbours, z_scale, length_scales_m, model, noise_db = (
        options.neighbours,
        options.z_scale,
        options.length_scales_m,
        options.model,
        options.noise_db,
    )
    x, y, z, values = (np.asarray(v, float) for v in (x, y, z, values))
    ok = np.isfinite(values) & np.isfinite(x) & np.isfinite(y) & np.isfinite(z)
    dropped = dict(dropped)
    if (~ok).any():
        dropped[f"without {quantity} or a position"] = int((~ok).sum())
    x, y, z, values = x[ok], y[ok], z[ok], values[ok]
    if values.size < 2:
        raise InvalidInputError(f"learning {quantity} needs at least 2 samples with a value; there are {values.size}.")
    xyz = np.column_stack([x, y, z])
    if method == "knn":
        t = Trend().fit(x, y, z, values)
        lm = LearnedMap(quantity, method, t, None, values.size, dropped, frame, seed, neighbours, z_scale,
                        _xyz=xyz, _values=values)  # fmt: skip
    else:
        t = make_trend(trend, scenario, quantity, cell=cell, powers=powers).fit(x, y, z, values)
        scaled = bool(options.scaled_residuals)
        if scaled and not isinstance(t, ScenarioTrend):
            raise InvalidInputError("scaled_residuals=True needs the scenario trend of one cell (by='pci').")
        # Scaled: the residuals are kriged in units of each link's shadowing sd (see learn's scaled_residuals).
        sd = t.shadow_std(x, y, z) if isinstance(t, ScenarioTrend) and scaled else np.ones(values.size)
        floor = 0.0 if noise_db is None else noise_db**2 * float(np.mean(sd**-2.0))
        fit: dict[str, Any] = {"seed": seed, "model": model, "length_scales_m": length_scales_m, "min_nugget": floor}
        cov = fit_covariance(x, y, z, (values - t(x, y, z)) / sd, **fit)
        if isinstance(t, ScenarioTrend):
            # Regression kriging's second pass: the slope's prior weighed against samples that are not independent.
            t.fit(x, y, z, values, design_effect=design_effect(xyz, cov.correlation, seed))
            cov = fit_covariance(x, y, z, (values - t(x, y, z)) / sd, **fit)
        lm = LearnedMap(quantity, method, t, cov, values.size, dropped, frame, seed, neighbours, z_scale,
                        noise_db=noise_db, scaled=scaled, _xyz=xyz, _values=values)  # fmt: skip
    lm._prepare()
    return lm
