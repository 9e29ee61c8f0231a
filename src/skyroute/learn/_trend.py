"""The trends a learned map is the residual of: none (a constant), a per-altitude mean, or the scenario's physics."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InvalidInputError

#: Altitudes within this many metres of each other are one layer of a campaign (GPS noise on a flight at "60 m").
ALTITUDE_BIN_M = 5.0


def altitude_layers(alt_m: np.ndarray) -> np.ndarray:
    """The layer key of each altitude: ``round(alt / ALTITUDE_BIN_M)``."""
    return np.round(np.asarray(alt_m, dtype=float) / ALTITUDE_BIN_M).astype(np.int64)


@dataclass(eq=False)
class Trend:
    """A trend: ``fit`` on the samples, then ``__call__`` anywhere. This base is the constant (``trend="none"``)."""

    name: str = "none"
    mean: float = 0.0

    def fit(self, x_m, y_m, alt_m, values) -> Trend:
        self.mean = float(np.mean(values))
        return self

    def __call__(self, x_m, y_m, alt_m) -> np.ndarray:
        return np.full(np.shape(x_m), self.mean)

    def describe(self) -> str:
        return f"the mean {self.mean:.2f}"


@dataclass(eq=False)
class AltitudeTrend(Trend):
    """The mean of each altitude layer, linear in altitude between layers and constant beyond the outermost."""

    name: str = "altitude"
    alt_m: np.ndarray = field(default_factory=lambda: np.zeros(0))
    means: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def fit(self, x_m, y_m, alt_m, values) -> AltitudeTrend:
        keys = altitude_layers(alt_m)
        uniq, inverse = np.unique(keys, return_inverse=True)
        count = np.bincount(inverse)
        self.alt_m = np.bincount(inverse, weights=np.asarray(alt_m, float)) / count
        self.means = np.bincount(inverse, weights=np.asarray(values, float)) / count
        self.mean = float(np.mean(values))
        return self

    def __call__(self, x_m, y_m, alt_m) -> np.ndarray:
        return np.interp(np.asarray(alt_m, float), self.alt_m, self.means)

    def describe(self) -> str:
        return f"the mean of each of {self.alt_m.size} altitude layers"


#: The prior standard deviation of the physics' slope about 1 (a Bayesian linear regression's, flat on the level).
SLOPE_PRIOR_SD = 0.2
#: The prior standard deviation of the physics' bias per metre of height, dB/m, about 0: 2 dB over 40 m.
HEIGHT_SLOPE_PRIOR_SD = 0.05
#: What the scenario predicts for each quantity: the RadioMap attribute.
SCENARIO_QUANTITIES = {"sinr_db": "sinr_db", "rsrp_dbm": "rsrp_dbm"}


@dataclass(eq=False)
class CellPowers:
    """Each cell's received power in the scenario's radio model, dBm over the channel, on its map grid.

    One table per altitude, computed once and shared by the per-cell trends
    of one map (``learn(..., by="pci", trend="scenario")``). A cell is
    known by its index in the scenario's network (as a campaign's PCI).
    """

    scenario: Any
    _tables: dict = field(default_factory=dict)
    _los: dict = field(default_factory=dict)

    @property
    def n_cells(self) -> int:
        from ..radio.sites import network_cells

        return int(network_cells(self.scenario).n_cells)

    def grid(self, height_m: float, cells) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(x_m, y_m, dbm)``: the summed power of `cells` (indices) at every map cell at `height_m`."""
        from ..radio.radiomap import prepare

        if height_m not in self._tables:
            inputs = prepare(self.scenario, altitude_m=height_m)
            n, m = inputs.x_m.size, inputs.y_m.size
            ij = np.stack(np.meshgrid(np.arange(n), np.arange(m), indexing="ij"), axis=-1).reshape(-1, 2)
            mw, los = inputs.powers(ij)
            self._tables[height_m] = (inputs.x_m, inputs.y_m, mw.reshape(n, m, -1))
            self._los[height_m] = los.reshape(n, m, -1)
        x, y, mw = self._tables[height_m]
        total = mw[:, :, np.asarray(cells, dtype=np.int64)].sum(axis=2)
        return x, y, 10.0 * np.log10(np.maximum(total, 1e-300))

    def shadow_grid(self, height_m: float, cell: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(x_m, y_m, sd_db)``: the shadowing's standard deviation of `cell`'s link at every map cell, dB.

        The scenario's own model: its stated ``shadow_std_db``, else TR 36.777
        Table B-3's for the path-loss model, the link's LOS state and the
        height (as the radio kernel draws it).
        """
        from ..radio import pathloss

        x, y, _ = self.grid(height_m, (cell,))
        prop = self.scenario.propagation
        if prop.shadow_std_db is not None:
            return x, y, np.full((x.size, y.size), float(prop.shadow_std_db))
        code = pathloss.SCENARIOS[prop.pathloss_model].code
        on, off = (pathloss.shadow_std_db(code, los, float(height_m)) for los in (True, False))
        return x, y, np.where(self._los[height_m][:, :, int(cell)], on, off)


@dataclass(eq=False)
class ScenarioTrend(Trend):
    """``a + b s(x, y, alt) + c (alt' - alt_0)``, `s` the scenario's quantity (its radio map, bilinear in x, y,
    linear in height).

    `a`, `b` and `c` are the posterior mean of a Bayesian linear regression:
    a flat prior on `a`, ``N(1, SLOPE_PRIOR_SD^2)`` on `b`, and
    ``N(0, HEIGHT_SLOPE_PRIOR_SD^2)`` on `c`, the physics' bias per metre of
    height (a path-loss model's height gain is the least certain of its
    parts over UAV heights). ``alt'`` is the altitude held within the
    samples' range (the bias is constant beyond the outermost layers, never
    extrapolated); ``alt_0`` the samples' mean altitude.

    The radio maps are computed at the samples' altitude layers (at most
    `max_heights` of them, else that many heights spread over their range)
    and at any height outside their range that a prediction asks for, once
    each; linear in height between them (computing the model's own map at a
    held-out 60 m layer instead of interpolating 20 and 100 m changed the
    learned map's RMSE there by 0.02 dB on a simulated campaign). Outside the
    scenario's area a point takes the value of the nearest edge cell.

    With `cells` (indices into the scenario's network, and `powers` their
    shared :class:`CellPowers`), `s` is the summed received power of those
    cells, dBm, instead: one cell's power for a per-cell map. Its slope is
    held at 1 (``slope_prior_sd=0``): a cell's model errs in its level (its
    power, cable losses) and in its pattern, not in a scale of its path
    loss; over an area a few hundred metres across a cell's power spans a
    few dB only, and a neighbour is logged where it is strong, which would
    pull a fitted slope below 1.
    """

    name: str = "scenario"
    scenario: Any = None
    quantity: str = "sinr_db"
    coef: np.ndarray = field(default_factory=lambda: np.array([0.0, 1.0]))
    height_slope: float = 0.0
    height_range_m: tuple[float, float] = (0.0, 0.0)
    _alt0: float = 0.0
    _layers: dict = field(default_factory=dict)
    max_heights: int = 12
    cells: tuple[int, ...] | None = None
    powers: CellPowers | None = None
    slope_prior_sd: float = SLOPE_PRIOR_SD
    _sigma_layers: dict = field(default_factory=dict)

    def physics(self, x_m, y_m, alt_m) -> np.ndarray:
        """The scenario's own value of the quantity at the points (no correction)."""
        return _between_layers(self._layers, self._layer, x_m, y_m, alt_m)

    def shadow_std(self, x_m, y_m, alt_m) -> np.ndarray:
        """The shadowing's standard deviation of the cell's link at the points, dB, as the scenario models it.

        Its stated ``shadow_std_db``, else TR 36.777 Table B-3's for the
        link's LOS state (the scenario's LOS test, on its map grid) and the
        height: in UMa-AV 4.64 exp(-0.0066 h) dB in LOS, 6 dB in NLOS.
        Bilinear in x, y between the map's cells and linear in height
        between the heights computed, as :meth:`physics`. Defined for one
        cell's power (``cells`` of one index).

        Examples
        --------
        >>> from skyroute.radio import Scenario
        >>> t = make_trend("scenario", Scenario.packaged("skymap"), "rsrp_dbm", cell=0)
        >>> sd = t.shadow_std([120.0], [150.0], [150.0])  # above the site: LOS
        >>> round(float(sd[0]), 2)
        1.72
        """
        if self.cells is None or len(self.cells) != 1:
            raise InvalidInputError(
                "the shadowing's standard deviation is a link's: the scenario trend of one cell's power has it."
            )
        for h in self._layers:  # the heights of the physics' own layers (the samples'), then any outside them
            self._sigma_layer(h)
        return _between_layers(self._sigma_layers, self._sigma_layer, x_m, y_m, alt_m)

    def _powers(self) -> CellPowers:
        if self.powers is None:
            self.powers = CellPowers(self.scenario)
        return self.powers

    def _layer(self, height_m: float):
        from ..radio import compute

        if height_m not in self._layers:
            if self.cells is not None:
                xs, ys, values = self._powers().grid(height_m, self.cells)
            else:
                rm = compute(self.scenario, altitude_m=height_m)
                xs, ys = rm.x_m, rm.y_m
                values = np.asarray(getattr(rm, SCENARIO_QUANTITIES[self.quantity]), float)
            self._layers[height_m] = _bilinear(xs, ys, values)
        return self._layers[height_m]

    def _sigma_layer(self, height_m: float):
        if height_m not in self._sigma_layers:
            assert self.cells is not None
            self._sigma_layers[height_m] = _bilinear(*self._powers().shadow_grid(height_m, self.cells[0]))
        return self._sigma_layers[height_m]

    def fit(self, x_m, y_m, alt_m, values, design_effect: float = 1.0) -> ScenarioTrend:
        """Fit `a` and `b`; `design_effect` (>= 1) is how many times the residuals' correlation inflates the
        variance of the least-squares slope over independent samples' (:func:`design_effect`)."""
        if self.quantity not in SCENARIO_QUANTITIES:
            raise InvalidInputError(
                f"the scenario trend predicts {' and '.join(SCENARIO_QUANTITIES)}, not {self.quantity}; "
                "use trend='altitude' or 'none'."
            )
        keys = np.unique(altitude_layers(alt_m)) * ALTITUDE_BIN_M
        if keys.size > self.max_heights:
            keys = np.linspace(keys.min(), keys.max(), self.max_heights)
        for h in keys:
            self._layer(float(max(h, 1.0)))
        s = self.physics(x_m, y_m, alt_m)
        v = np.asarray(values, float)
        # The data correct the physics' level (a flat prior) and slope (a prior of 1 +- SLOPE_PRIOR_SD): where the
        # physics varies little over the samples, its slope stays near 1 rather than being fitted to the residual.
        h = np.asarray(alt_m, float)
        self.height_range_m = (float(h.min()), float(h.max()))
        sc, vc, hc = s - s.mean(), v - v.mean(), h - h.mean()
        ss = float(sc @ sc)
        # The residual variance of least squares on both regressors (the level's flat prior: centred ones).
        design = np.column_stack([sc, hc])
        fitted = design @ np.linalg.lstsq(design, vc, rcond=None)[0]
        noise_var = float(np.mean((vc - fitted) ** 2))
        sigma2 = max(noise_var, 1e-12) * max(float(design_effect), 1.0)
        if self.slope_prior_sd > 0:
            xtx = np.array([[ss, float(sc @ hc)], [float(sc @ hc), float(hc @ hc)]]) / sigma2
            xtx += np.diag([1.0 / self.slope_prior_sd**2, 1.0 / HEIGHT_SLOPE_PRIOR_SD**2])
            rhs = np.array([float(sc @ vc), float(hc @ vc)]) / sigma2 + np.array([1.0 / self.slope_prior_sd**2, 0.0])
            b, c = np.linalg.solve(xtx, rhs)
        else:  # the slope held at 1: the height's bias alone, on the physics' residual
            b = 1.0
            c = float(hc @ (vc - sc)) / sigma2 / (float(hc @ hc) / sigma2 + 1.0 / HEIGHT_SLOPE_PRIOR_SD**2)
        self.height_slope = float(c)
        self._alt0 = float(h.mean())
        self.coef = np.array([v.mean() - b * s.mean(), b])
        self.mean = float(np.mean(values))
        return self

    def __call__(self, x_m, y_m, alt_m) -> np.ndarray:
        out = self.coef[0] + self.coef[1] * self.physics(x_m, y_m, alt_m)
        if self.height_slope != 0.0:
            lo, hi = self.height_range_m
            out = out + self.height_slope * (np.clip(np.asarray(alt_m, float), lo, hi) - self._alt0)
        return out

    def describe(self) -> str:
        text = f"{self.coef[0]:+.2f} + {self.coef[1]:.3f} x the scenario's {self.quantity}"
        if self.height_slope != 0.0:
            text += f" {self.height_slope * 100:+.2f} dB per 100 m of height"
        return text


def _bilinear(xs: np.ndarray, ys: np.ndarray, values: np.ndarray):
    """``f(xy)``: `values` on the grid `xs` x `ys`, bilinear inside, the nearest edge cell's value outside."""
    from scipy.interpolate import RegularGridInterpolator

    grid = RegularGridInterpolator((xs, ys), values, bounds_error=False, fill_value=None)
    box = (xs[0], xs[-1], ys[0], ys[-1])

    def layer(xy):
        return grid(np.column_stack([np.clip(xy[:, 0], box[0], box[1]), np.clip(xy[:, 1], box[2], box[3])]))

    return layer


def _between_layers(layers: dict, make, x_m, y_m, alt_m) -> np.ndarray:
    """The layers' values at the points, linear in height between them (`make(h)` adds one at height `h`).

    Any height outside those computed is computed first (rounded to `ALTITUDE_BIN_M`), so nothing is extrapolated.
    """
    x, y, z = (np.asarray(v, float).ravel() for v in (x_m, y_m, alt_m))
    heights = np.array(sorted(layers))
    outside = z if heights.size == 0 else z[(z < heights[0]) | (z > heights[-1])]
    for h in np.unique(np.round(outside / ALTITUDE_BIN_M) * ALTITUDE_BIN_M):
        make(float(max(h, 1.0)))
    heights = np.array(sorted(layers))
    if heights.size == 1:
        return layers[heights[0]](np.column_stack([x, y])).reshape(np.shape(x_m))
    out = np.empty(z.size)
    k = np.clip(np.searchsorted(heights, z, side="right") - 1, 0, heights.size - 2)
    lo, hi = heights[k], heights[k + 1]
    t = np.clip((z - lo) / (hi - lo), 0.0, 1.0)
    xy = np.column_stack([x, y])
    for i in np.unique(k):
        sel = k == i
        out[sel] = (1.0 - t[sel]) * layers[heights[i]](xy[sel]) + t[sel] * layers[heights[i + 1]](xy[sel])
    return out.reshape(np.shape(x_m))


TRENDS = ("none", "altitude", "scenario")


def make_trend(trend: str, scenario, quantity: str, *, cell: int | None = None,
               powers: CellPowers | None = None) -> Trend:  # fmt: skip
    """The unfitted trend named `trend` (one of `TRENDS`); `cell`: the scenario's power of that one cell."""
    if trend == "none":
        return Trend()
    if trend == "altitude":
        return AltitudeTrend()
    if trend == "scenario":
        if scenario is None:
            raise InvalidInputError("trend='scenario' needs a scenario (the network's radio model).")
        if cell is not None:
            return ScenarioTrend(scenario=scenario, quantity=quantity, cells=(int(cell),), powers=powers,
                                 slope_prior_sd=0.0)  # fmt: skip
        return ScenarioTrend(scenario=scenario, quantity=quantity)
    raise InvalidInputError(f"unknown trend {trend!r}; choose one of: {', '.join(TRENDS)}.")


def design_effect(xyz: np.ndarray, correlation, seed: int, sample: int = 1500) -> float:
    """``1 + (n - 1) mean(rho_ij)``: the factor by which correlated residuals inflate a mean's variance.

    `correlation(i_xyz, j_xyz)` gives the residuals' correlation of pairs of
    points; the mean is over the pairs of a seeded draw of `sample` samples.
    """
    n = len(xyz)
    rng = np.random.default_rng(seed)
    pick = xyz[rng.choice(n, sample, replace=False)] if n > sample else xyz
    m = len(pick)
    if m < 2:
        return 1.0
    i, j = np.triu_indices(m, k=1)
    return 1.0 + (n - 1) * float(np.mean(correlation(pick[i], pick[j])))
