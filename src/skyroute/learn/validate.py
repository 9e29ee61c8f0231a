"""Validation of a learned map: spatial block cross-validation and leave-one-altitude-out, beside baselines.

Each method is fitted on the training rows of a split and forecasts the
held-out ones; the scores compare the forecast with the held-out measured
values (and, for a simulated campaign, with the true map):

- RMSE, MAE and bias (mean forecast minus value) of the quantity, dB;
- the Brier score of outage at the threshold (the forecast probability of a
  value below it against whether the value is);
- the share of held-out values inside the central 50 % and 90 % predictive
  intervals (measurement noise included), which a calibrated forecast puts
  near 0.50 and 0.90;
- the CRPS of the Gaussian forecast (``scoringrules``), dB.

Splits (:func:`block_folds`, :func:`altitude_folds`): blocks of
``block_m x block_m`` metres, across all altitudes, dealt into `folds`
folds, so that a held-out row never has a training row beside it on the
same track; and each altitude held out in turn, so that the map is judged
where no one flew.

The methods, side by side (:data:`METHODS`): the per-altitude mean, the k
nearest neighbours (distance-weighted mean; outage probability the
distance-weighted share of the neighbours in outage), the scenario alone
(skyroute's radio model of the network, its bias and spread taken from the
training rows) and the learned map (:func:`skyroute.learn.learn`).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.special import ndtr, ndtri

from ..errors import InvalidInputError

if TYPE_CHECKING:
    from ..measurements import Measurements
    from ..radio import Scenario

__all__ = [
    "METHODS",
    "SCORES",
    "Forecast",
    "Method",
    "Scores",
    "Validation",
    "altitude_folds",
    "block_folds",
    "positions",
    "score",
    "validate",
    "write_report",
]

#: The central predictive intervals whose coverage is scored.
INTERVALS = (0.5, 0.9)
#: Neighbours of the kNN baseline (its usual size in the radio-map literature).
KNN_K = 10


@dataclass(frozen=True, eq=False)
class Forecast:
    """A method's forecast at some points.

    Attributes
    ----------
    mean_db : ndarray
        Mean of the quantity.
    std_db : ndarray
        Standard deviation of the true quantity (the map's own uncertainty).
    measured_std_db : ndarray
        Standard deviation of a new measurement there (the map's and the noise's).
    outage : ndarray
        Probability that a new measurement falls below the threshold.
    true_outage : ndarray
        Probability that the true quantity falls below the threshold.
    """

    mean_db: np.ndarray
    std_db: np.ndarray
    measured_std_db: np.ndarray
    outage: np.ndarray
    true_outage: np.ndarray


#: A fitted method: ``forecast(x_m, y_m, alt_m, threshold_db) -> Forecast``.
Forecaster = Callable[[np.ndarray, np.ndarray, np.ndarray, float], Forecast]


@dataclass(frozen=True)
class Context:
    """What a method may use besides the training rows."""

    quantity: str
    scenario: Scenario | None = None
    learn_options: dict = field(default_factory=dict)
    cache: dict = field(default_factory=dict)  # the scenario's maps, computed once per altitude


@dataclass(frozen=True)
class Method:
    """One method of the comparison: its name, what it is, and how it is fitted."""

    name: str
    help: str
    fit: Callable[[Measurements, Context], Forecaster]
    needs_scenario: bool = False


def positions(meas: Measurements) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rows' ``x_m``, ``y_m`` and ``alt_m`` (x/y from lat/lon in the measurements' frame when they have none)."""
    t = meas.table
    if {"x_m", "y_m"} <= set(t.columns):
        x, y = t["x_m"].to_numpy(dtype=float), t["y_m"].to_numpy(dtype=float)
    else:
        if meas.frame is None:
            raise InvalidInputError("these measurements have latitude and longitude but no map frame to place them.")
        x, y = meas.frame.to_xy(t["lat"].to_numpy(dtype=float), t["lon"].to_numpy(dtype=float))
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    return x, y, t["alt_m"].to_numpy(dtype=float)


def _gaussian(mean, std, noise_db: float, threshold_db: float) -> Forecast:
    std = np.broadcast_to(np.asarray(std, dtype=float), np.shape(mean))
    measured = np.sqrt(std**2 + noise_db**2)
    return Forecast(
        np.asarray(mean, dtype=float), std, measured,
        ndtr((threshold_db - mean) / np.maximum(measured, 1e-9)), ndtr((threshold_db - mean) / np.maximum(std, 1e-9)),
    )  # fmt: skip


# --- the baselines -----------------------------------------------------------------------------------------------


def _fit_altitude_mean(train: Measurements, ctx: Context) -> Forecaster:
    """Each altitude's mean; between and beyond the altitudes flown, the nearest ones' linearly interpolated."""
    _, _, alt = positions(train)
    v = train.values(ctx.quantity)
    levels = np.unique(alt)
    means = np.array([v[alt == a].mean() for a in levels])
    spread = float(np.sqrt(np.mean((v - np.interp(alt, levels, means)) ** 2)))

    def forecast(x, y, a, threshold_db):
        return _gaussian(np.interp(a, levels, means), spread, 0.0, threshold_db)

    return forecast


def _fit_knn(train: Measurements, ctx: Context) -> Forecaster:
    """Distance-weighted mean of the `KNN_K` nearest rows in 3-D; outage: their distance-weighted share below."""
    from sklearn.neighbors import NearestNeighbors

    x, y, alt = positions(train)
    v = train.values(ctx.quantity)
    k = min(KNN_K, v.size)
    index = NearestNeighbors(n_neighbors=k).fit(np.column_stack([x, y, alt]))

    def forecast(px, py, pa, threshold_db):
        dist, idx = index.kneighbors(np.column_stack([px, py, pa]))
        w = 1.0 / np.maximum(dist, 1e-6)
        w /= w.sum(axis=1, keepdims=True)
        vals = v[idx]
        mean = (w * vals).sum(axis=1)
        # The neighbours' spread holds the measurement noise already: it forecasts a measurement.
        std = np.sqrt((w * (vals - mean[:, None]) ** 2).sum(axis=1) * k / max(k - 1, 1))
        share = (w * (vals < threshold_db)).sum(axis=1)
        return Forecast(mean, std, std, share, share)

    return forecast


def scenario_values(scenario: Scenario, quantity: str, x_m, y_m, alt_m, cache: dict | None = None) -> np.ndarray:
    """The scenario's own `quantity` at the points: ``sinr_db``, or ``rsrp_dbm`` (the serving cell's, over the bandwidth).

    The scenario's map is computed at each distinct altitude over the cells of
    its grid (its origin and resolution) that cover the points, and read at
    each point's cell; `cache` keeps the maps between calls.
    """
    from ..radio.radiomap import compute

    if quantity not in ("sinr_db", "rsrp_dbm"):
        raise InvalidInputError(f"the scenario gives sinr_db or rsrp_dbm, not {quantity}.")
    x, y, alt = (np.asarray(v, dtype=float).ravel() for v in (x_m, y_m, alt_m))
    area = scenario.area
    r = float(area.resolution_m)
    x0, y0 = area.origin_m
    i = np.floor((x - x0) / r).astype(np.int64)
    j = np.floor((y - y0) / r).astype(np.int64)
    out = np.empty(x.size)
    cache = {} if cache is None else cache
    for a in np.unique(alt):
        rows = alt == a
        lo_i, hi_i, lo_j, hi_j = int(i[rows].min()), int(i[rows].max()), int(j[rows].min()), int(j[rows].max())
        key = (quantity, float(a))
        held = cache.get(key)
        if held is None or not (held[0] <= lo_i and held[1] >= hi_i and held[2] <= lo_j and held[3] >= hi_j):
            if held is not None:  # grow the held window to cover both
                lo_i, hi_i = min(lo_i, held[0]), max(hi_i, held[1])
                lo_j, hi_j = min(lo_j, held[2]), max(hi_j, held[3])
            window = scenario.replace(
                area={"origin_m": (x0 + lo_i * r, y0 + lo_j * r), "cells": (hi_i - lo_i + 1, hi_j - lo_j + 1)}
            )
            values = getattr(compute(window, height_m=float(a)), quantity)
            held = cache[key] = (lo_i, hi_i, lo_j, hi_j, values)
        out[rows] = held[4][i[rows] - held[0], j[rows] - held[2]]
    return out.reshape(np.shape(x_m))


def _fit_scenario(train: Measurements, ctx: Context) -> Forecaster:
    """The scenario's map, shifted by the training rows' mean residual, with their residual spread."""
    if ctx.scenario is None:
        raise InvalidInputError("the scenario baseline needs a scenario (--scenario).")
    x, y, alt = positions(train)
    scenario, cache = ctx.scenario, ctx.cache
    resid = train.values(ctx.quantity) - scenario_values(scenario, ctx.quantity, x, y, alt, cache)
    # One shift for all: the scenario's level is the physics' to give (RSRP over the bandwidth shifts to per RE).
    shift, spread = float(resid.mean()), float(resid.std())

    def forecast(px, py, pa, threshold_db):
        mean = scenario_values(scenario, ctx.quantity, px, py, pa, cache) + shift
        return _gaussian(mean, spread, 0.0, threshold_db)

    return forecast


def _fit_learned(train: Measurements, ctx: Context) -> Forecaster:
    """:func:`skyroute.learn.learn` with the context's options; its noise added for a new measurement."""
    from . import learn

    options = dict(ctx.learn_options)
    if ctx.scenario is not None and options.get("trend") == "scenario":
        options.setdefault("scenario", ctx.scenario)
    model = learn(train, ctx.quantity, **options)
    noise_db = float(getattr(model, "noise_std_db", 0.0) or 0.0)

    def forecast(px, py, pa, threshold_db):
        mean, std = model.predict(px, py, pa)
        return _gaussian(np.asarray(mean, dtype=float), np.asarray(std, dtype=float), noise_db, threshold_db)

    return forecast


#: The methods compared, in the table's order; the learned map last.
METHODS: tuple[Method, ...] = (
    Method("altitude mean", "the training rows' mean at each altitude", _fit_altitude_mean),
    Method("kNN", f"distance-weighted mean of the {KNN_K} nearest rows (3-D)", _fit_knn),
    Method("scenario", "the scenario's radio map, its mean bias removed", _fit_scenario, needs_scenario=True),
    Method("learned", "skyroute.learn.learn (the method and trend asked for)", _fit_learned),
)


def _method(name: str) -> Method:
    for m in METHODS:
        if m.name == name:
            return m
    raise InvalidInputError(f"no method named {name!r}; the methods are: {', '.join(m.name for m in METHODS)}.")


# --- splits ------------------------------------------------------------------------------------------------------


def _block_ids(x, y, block_m: float, origin) -> np.ndarray:
    bi = np.floor((np.asarray(x) - origin[0]) / block_m).astype(np.int64)
    bj = np.floor((np.asarray(y) - origin[1]) / block_m).astype(np.int64)
    return bi * 1_000_003 + bj


def block_folds(x_m, y_m, *, block_m: float, folds: int = 5, seed: int = 0, origin=None) -> np.ndarray:
    """Each point's fold: squares of `block_m` metres (all altitudes together), dealt at random into `folds`.

    Returns an int array of fold numbers in ``0 .. folds - 1``. `origin`
    (default: the points' lower-left corner) places the squares' grid, so
    that other points (the true map's cells) can be given the same folds.

    >>> block_folds([0.0, 10.0, 250.0], [0.0, 0.0, 0.0], block_m=100.0, folds=2).tolist()
    [1, 1, 0]
    """
    if not (math.isfinite(block_m) and block_m > 0):
        raise InvalidInputError(f"the block size must be a positive number of metres, got {block_m:g}.")
    if folds < 2:
        raise InvalidInputError(f"cross-validation needs at least 2 folds, got {folds}.")
    x, y = np.asarray(x_m, dtype=float), np.asarray(y_m, dtype=float)
    origin = (float(x.min()), float(y.min())) if origin is None else origin
    ids = _block_ids(x, y, block_m, origin)
    blocks = np.unique(ids)
    if blocks.size < folds:
        raise InvalidInputError(
            f"{blocks.size} blocks of {block_m:g} m hold the measurements, fewer than the {folds} folds; "
            "use smaller blocks or fewer folds."
        )
    order = np.random.default_rng([int(seed), 0xB10C]).permutation(blocks.size)
    fold_of_block = np.empty(blocks.size, dtype=np.int64)
    fold_of_block[order] = np.arange(blocks.size) % folds
    return fold_of_block[np.searchsorted(blocks, ids)]


def altitude_folds(alt_m) -> np.ndarray:
    """Each point's fold when each altitude is held out in turn: the altitude's rank."""
    alt = np.asarray(alt_m, dtype=float)
    levels = np.unique(alt)
    if levels.size < 2:
        raise InvalidInputError("leave-one-altitude-out needs measurements at two altitudes or more.")
    return np.searchsorted(levels, alt)


# --- scores ------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Scores:
    """Scores of one method's forecasts against held-out values (see the module's text)."""

    n: int
    rmse_db: float
    mae_db: float
    bias_db: float
    brier: float
    coverage_50: float
    coverage_90: float
    crps_db: float


#: The scores, as the table shows them: attribute, column heading, format.
SCORES: tuple[tuple[str, str, str], ...] = (
    ("rmse_db", "RMSE dB", ".2f"),
    ("mae_db", "MAE dB", ".2f"),
    ("bias_db", "bias dB", "+.2f"),
    ("brier", "Brier", ".3f"),
    ("coverage_50", "50 % cov.", ".2f"),
    ("coverage_90", "90 % cov.", ".2f"),
    ("crps_db", "CRPS dB", ".2f"),
)


def score(values, forecast: Forecast, threshold_db: float, *, measured: bool = True) -> Scores:
    """Score `forecast` against `values`: held-out measurements (`measured`) or the true quantity.

    Against measurements the intervals, the outage probability and the CRPS
    are those of a new measurement (the noise included); against the truth,
    those of the true quantity.
    """
    import scoringrules

    v = np.asarray(values, dtype=float)
    err = forecast.mean_db - v
    std = np.maximum(forecast.measured_std_db if measured else forecast.std_db, 1e-9)
    p = forecast.outage if measured else forecast.true_outage
    z = np.abs(err) / std
    return Scores(
        n=int(v.size),
        rmse_db=float(np.sqrt(np.mean(err**2))),
        mae_db=float(np.mean(np.abs(err))),
        bias_db=float(np.mean(err)),
        brier=float(np.mean((p - (v < threshold_db)) ** 2)),
        coverage_50=float(np.mean(z <= ndtri(0.75))),
        coverage_90=float(np.mean(z <= ndtri(0.95))),
        crps_db=float(np.mean(scoringrules.crps_normal(v, forecast.mean_db, std))),
    )


# --- the run -----------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Held:
    """The held-out forecasts of one split and method, row by row (for the figures)."""

    values: np.ndarray
    mean_db: np.ndarray
    alt_m: np.ndarray
    distance_m: np.ndarray  # to the nearest training row, 3-D


@dataclass(frozen=True, eq=False)
class Validation:
    """The scores of every method on every split.

    Attributes
    ----------
    rows : list of (split, target, method, Scores)
        `split` ``"block CV"`` or ``"held-out altitude"``; `target`
        ``"measured"`` (held-out rows) or ``"truth"`` (the true map's cells
        of the held-out blocks or altitude, when a truth is given).
    held : dict
        ``(split, method)`` -> :class:`Held`, the held-out measured rows.
    quantity, threshold_db, block_m, folds : the settings of the run.
    methods : tuple of str
    """

    rows: list[tuple[str, str, str, Scores]]
    held: dict[tuple[str, str], Held]
    quantity: str
    threshold_db: float
    block_m: float
    folds: int
    methods: tuple[str, ...]
    notes: list[str] = field(default_factory=list)

    def get(self, split: str, method: str, target: str = "measured") -> Scores:
        """The scores of `method` on `split` against `target`."""
        for s, t, m, sc in self.rows:
            if (s, t, m) == (split, target, method):
                return sc
        raise KeyError((split, target, method))

    def table(self) -> str:
        """The scores as a Markdown table, one row per split, target and method."""
        head = ["split", "against", "method", "n", *(h for _, h, _ in SCORES)]
        lines = ["| " + " | ".join(head) + " |", "|" + "|".join(["---"] * 3 + ["---:"] * (len(head) - 3)) + "|"]
        for split, target, method, sc in self.rows:
            cells = [split, target, method, str(sc.n), *(format(getattr(sc, a), f) for a, _, f in SCORES)]
            lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines)


def validate(
    meas: Measurements,
    quantity: str = "sinr_db",
    *,
    threshold_db: float,
    methods=None,
    scenario: Scenario | None = None,
    block_m: float = 100.0,
    folds: int = 5,
    seed: int = 0,
    truth=None,
    learn_options: dict | None = None,
    splits=("block CV", "held-out altitude"),
    progress: Callable[[str], None] | None = None,
) -> Validation:
    """Cross-validate the methods on `meas`: spatial blocks and held-out altitudes, side by side.

    Parameters
    ----------
    meas : Measurements
        The rows (those flown: ground rows are left out here).
    quantity : str
        The column learned, ``"sinr_db"`` by default.
    threshold_db : float
        The outage threshold of the Brier score.
    methods : sequence of str, optional
        Names from :data:`METHODS` (default: all; the scenario's only with `scenario`).
    scenario : Scenario, optional
        The network's radio model: the scenario baseline, and the learned
        map's trend when `learn_options` asks ``trend="scenario"``.
    block_m, folds, seed
        The blocks' side, their number of folds and the seed dealing them.
    truth : optional
        A simulated campaign's truth (:class:`skyroute.experiments.campaign.Truth`):
        each fold also scores the forecasts at every true cell it holds out.
    learn_options : dict, optional
        Keyword arguments of :func:`skyroute.learn.learn` (method, trend...).
    splits : sequence of str
        ``"block CV"``, ``"held-out altitude"``; a held-out altitude needs two altitudes.
    progress : callable, optional
        Called with a line naming each fit as it starts.
    """
    from sklearn.neighbors import NearestNeighbors

    meas = meas.flying()
    keep = np.isfinite(meas.values(quantity))
    if not keep.all():
        meas = meas.subset(keep)
    if len(meas) < 2 * folds:
        raise InvalidInputError(f"{len(meas)} rows with {quantity} are too few to cross-validate in {folds} folds.")
    names = list(methods) if methods is not None else [m.name for m in METHODS if scenario or not m.needs_scenario]
    chosen = [_method(n) for n in names]
    for m in chosen:
        if m.needs_scenario and scenario is None:
            raise InvalidInputError(f"the {m.name} method needs a scenario (--scenario).")
    ctx = Context(quantity, scenario, dict(learn_options or {}))
    x, y, alt = positions(meas)
    v = meas.values(quantity)
    origin = (float(x.min()), float(y.min()))
    tx = ty = ta = tv = None
    if truth is not None:
        tx, ty, ta = truth.points()
        tv = getattr(truth, quantity).ravel()
    plans = []
    if "block CV" in splits:
        fold = block_folds(x, y, block_m=block_m, folds=folds, seed=seed, origin=origin)
        # A true cell's fold is its block's; the cells of blocks nobody flew are left out.
        tfold = None if tx is None else _fold_like(x, y, fold, tx, ty, block_m, origin)
        plans.append(("block CV", fold, tfold, folds))
    if "held-out altitude" in splits:
        fold = altitude_folds(alt)
        levels = np.unique(alt)
        tfold = None
        if ta is not None:
            tfold = np.full(ta.size, -1)
            for k, a in enumerate(levels):
                tfold[np.isclose(ta, a)] = k
        plans.append(("held-out altitude", fold, tfold, levels.size))
    rows: list[tuple[str, str, str, Scores]] = []
    held: dict[tuple[str, str], Held] = {}
    for split, fold, tfold, n_folds in plans:
        for m in chosen:
            pm, pv, pa, pd_, tm_parts = [], [], [], [], []
            for f in range(n_folds):
                test = fold == f
                if not test.any() or test.all():
                    continue
                if progress is not None:
                    progress(f"{split}: {m.name}, fold {f + 1} of {n_folds}")
                train = meas.subset(~test)
                fc = m.fit(train, ctx)
                out = fc(x[test], y[test], alt[test], threshold_db)
                pm.append(out)
                pv.append(v[test])
                pa.append(alt[test])
                nn = NearestNeighbors(n_neighbors=1).fit(np.column_stack([x[~test], y[~test], alt[~test]]))
                pd_.append(nn.kneighbors(np.column_stack([x[test], y[test], alt[test]]))[0][:, 0])
                if tfold is not None:
                    tt = tfold == f
                    if tt.any():
                        tm_parts.append((fc(tx[tt], ty[tt], ta[tt], threshold_db), tv[tt]))
            joined = _join(pm)
            values = np.concatenate(pv)
            rows.append((split, "measured", m.name, score(values, joined, threshold_db)))
            held[(split, m.name)] = Held(values, joined.mean_db, np.concatenate(pa), np.concatenate(pd_))
            if tm_parts:
                tj = _join([p for p, _ in tm_parts])
                rows.append(
                    (split, "truth", m.name, score(np.concatenate([t for _, t in tm_parts]), tj, threshold_db,
                                                   measured=False))
                )  # fmt: skip
    order = {"measured": 0, "truth": 1}
    rows.sort(key=lambda r: ([p[0] for p in plans].index(r[0]), order[r[1]], names.index(r[2])))
    return Validation(rows, held, quantity, float(threshold_db), float(block_m), int(folds), tuple(names))


def _fold_like(x, y, fold, tx, ty, block_m, origin) -> np.ndarray:
    """The fold of each true cell: that of the measured block it lies in, -1 where none was measured."""
    ids = _block_ids(x, y, block_m, origin)
    blocks, first = np.unique(ids, return_index=True)
    tids = _block_ids(tx, ty, block_m, origin)
    seen = np.isin(tids, blocks)
    out = np.full(tids.size, -1, dtype=np.int64)
    where = np.searchsorted(blocks, tids[seen])
    out[seen] = fold[first][where]
    return out


def _join(parts: list[Forecast]) -> Forecast:
    return Forecast(*(np.concatenate([getattr(p, f) for p in parts]) for f in Forecast.__dataclass_fields__))


# --- the report --------------------------------------------------------------------------------------------------

#: The figures of a report: file name and what it shows.
FIGURES = {
    "predicted_vs_measured.png": "held-out measured values against the forecasts (block CV)",
    "residuals_by_altitude.png": "forecast minus measured, by altitude (block CV)",
    "learned_slice.png": "the learned mean at one altitude with the samples flown there",
    "error_by_distance.png": "absolute error by distance to the nearest training row (block CV)",
}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> None:
    import io

    from .._atomic import write_bytes

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=120, bbox_inches="tight")
    _pyplot().close(fig)
    write_bytes(path, buf.getvalue())


def figures(validation: Validation, slice_map: tuple | None = None) -> dict[str, Any]:
    """The report's figures (matplotlib), by file name (:data:`FIGURES`).

    `slice_map` is ``(x_m, y_m, mean (N, M), alt_m, samples_xy (P, 2))``: the
    learned mean over a grid at one altitude and the rows flown there; without
    it that figure is left out.
    """
    plt = _pyplot()
    unit = "dBm" if validation.quantity.endswith("_dbm") else "dB"
    label = f"{validation.quantity.split('_')[0].upper()} ({unit})"
    split = "block CV"
    shown = [m for m in validation.methods if (split, m) in validation.held]
    out: dict[str, Any] = {}
    if not shown:
        return out
    fig, axes = plt.subplots(1, len(shown), figsize=(3.0 * len(shown), 3.2), sharex=True, sharey=True, squeeze=False)
    for ax, m in zip(axes[0], shown, strict=True):
        h = validation.held[(split, m)]
        ax.plot(h.values, h.mean_db, ".", ms=2, alpha=0.4)
        lo, hi = float(np.min(h.values)), float(np.max(h.values))
        ax.plot([lo, hi], [lo, hi], "k-", lw=0.8)
        ax.set_title(m, fontsize=9)
        ax.set_xlabel(f"measured {label}", fontsize=8)
    axes[0][0].set_ylabel(f"forecast {label}", fontsize=8)
    fig.tight_layout()
    out["predicted_vs_measured.png"] = fig

    h = validation.held[(split, shown[-1])]
    levels = np.unique(h.alt_m)
    fig, ax = plt.subplots(figsize=(5.0, 3.2))
    ax.boxplot([h.mean_db[h.alt_m == a] - h.values[h.alt_m == a] for a in levels], showfliers=False)
    ax.set_xticks(np.arange(1, levels.size + 1), [f"{a:g}" for a in levels])
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("altitude (m)")
    ax.set_ylabel(f"forecast - measured ({unit})")
    ax.set_title(f"{shown[-1]}: residuals by altitude", fontsize=10)
    fig.tight_layout()
    out["residuals_by_altitude.png"] = fig

    if slice_map is not None:
        sx, sy, mean, a, xy = slice_map
        fig, ax = plt.subplots(figsize=(5.0, 4.2))
        mesh = ax.pcolormesh(sx, sy, np.asarray(mean).T, shading="auto", cmap="viridis")
        ax.plot(xy[:, 0], xy[:, 1], ".", color="white", mec="black", mew=0.3, ms=3)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_title(f"learned mean at {a:g} m, with the samples", fontsize=10)
        fig.colorbar(mesh, ax=ax, label=label)
        fig.tight_layout()
        out["learned_slice.png"] = fig

    fig, ax = plt.subplots(figsize=(5.0, 3.2))
    all_d = np.concatenate([validation.held[(split, m)].distance_m for m in shown])
    edges = np.unique(np.quantile(all_d, np.linspace(0.0, 1.0, 9)))
    for m in shown:
        hm = validation.held[(split, m)]
        b = np.clip(np.searchsorted(edges, hm.distance_m, side="right") - 1, 0, edges.size - 2)
        err = np.abs(hm.mean_db - hm.values)
        mids = 0.5 * (edges[:-1] + edges[1:])
        mae = [float(err[b == k].mean()) if (b == k).any() else np.nan for k in range(edges.size - 1)]
        ax.plot(mids, mae, "o-", ms=3, label=m)
    ax.set_xlabel("distance to the nearest training row (m)")
    ax.set_ylabel(f"mean absolute error ({unit})")
    ax.legend(fontsize=8)
    fig.tight_layout()
    out["error_by_distance.png"] = fig
    return out


def report_markdown(validation: Validation) -> str:
    """The report: settings, the table, and what each method is."""
    lines = [
        f"# Validation of a learned {validation.quantity} map",
        "",
        f"Spatial block cross-validation ({validation.folds} folds of {validation.block_m:g} m blocks, all "
        "altitudes of a block together) and leave-one-altitude-out. Outage: below "
        f"{validation.threshold_db:g} dB. Coverage: share of held-out values inside the central 50 % and 90 % "
        "predictive intervals (noise included against measurements).",
        "",
        validation.table(),
        "",
        "Methods:",
        "",
    ]
    lines += [f"- {m.name}: {m.help}" for m in METHODS if m.name in validation.methods]
    lines += [f"- {n}" for n in validation.notes]
    return "\n".join(lines) + "\n"


def write_report(validation: Validation, folder: str | os.PathLike, slice_map: tuple | None = None) -> list[Path]:
    """Write ``report.md`` and the figures into `folder`; the paths written."""
    from .._atomic import write_text

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = [folder / "report.md"]
    write_text(written[0], report_markdown(validation))
    for name, fig in figures(validation, slice_map).items():
        _save(fig, folder / name)
        written.append(folder / name)
    return written


def with_note(validation: Validation, note: str) -> Validation:
    """`validation` with one more line under its methods."""
    return replace(validation, notes=[*validation.notes, note])
