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
from dataclasses import dataclass, field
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
    "figures",
    "positions",
    "report_markdown",
    "score",
    "slice_of",
    "validate",
    "write_report",
]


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
    """East, north and altitude of the rows, metres, in the frame :func:`~skyroute.learn.learn` uses."""
    x, y = meas.xy_m()
    return np.asarray(x, dtype=float), np.asarray(y, dtype=float), meas.values("alt_m")


def _gaussian(mean, std, noise_var: float, threshold_db: float) -> Forecast:
    mean = np.asarray(mean, dtype=float)
    std = np.broadcast_to(np.asarray(std, dtype=float), mean.shape)
    measured = np.sqrt(std**2 + noise_var)
    return Forecast(
        mean, std, measured,
        ndtr((threshold_db - mean) / np.maximum(measured, 1e-9)), ndtr((threshold_db - mean) / np.maximum(std, 1e-9)),
    )  # fmt: skip


def _fit_trend(name: str) -> Callable[[Measurements, Context], Forecaster]:
    """A trend of :mod:`skyroute.learn` alone, with the training rows' residual spread as its uncertainty."""

    def fit(train: Measurements, ctx: Context) -> Forecaster:
        from ._trend import make_trend

        x, y, alt = positions(train)
        v = train.values(ctx.quantity)
        trend = make_trend(name, ctx.scenario, ctx.quantity).fit(x, y, alt, v)
        # The residuals hold the noise already: their spread is that of a measured value, and of the truth too.
        spread = float(np.sqrt(np.mean((v - trend(x, y, alt)) ** 2)))

        def forecast(px, py, pa, threshold_db):
            return _gaussian(trend(px, py, pa), spread, 0.0, threshold_db)

        return forecast

    return fit


def _fit_learned(method: str) -> Callable[[Measurements, Context], Forecaster]:
    """:func:`skyroute.learn.learn` with `method` and the context's options; its nugget added for a measurement."""

    def fit(train: Measurements, ctx: Context) -> Forecaster:
        from . import learn

        options = dict(ctx.learn_options) if method == "kriging" else {}
        if options.get("trend") == "scenario":
            options.setdefault("scenario", ctx.scenario)
        model = learn(train, ctx.quantity, method=method, **options)

        def forecast(px, py, pa, threshold_db):
            mean, std = model.predict(px, py, pa)
            if model.covariance is not None:
                # A measured value's spread beyond the latent one: the nugget, or with a known noise that noise.
                return _gaussian(mean, std, model.added_variance(True) - model.added_variance(False), threshold_db)
            # kNN: one spread for the map and a measurement; outage the weighted share of neighbours below.
            share = model.outage_probability(px, py, pa, threshold_db)
            return Forecast(mean, std, std, share, share)

        return forecast

    return fit


#: The methods compared, in the table's order; the learned map last.
METHODS: tuple[Method, ...] = (
    Method("altitude mean", "the training rows' mean at each altitude, linear in between", _fit_trend("altitude")),
    Method("kNN", "inverse-distance-weighted nearest rows (skyroute.learn, method knn)", _fit_learned("knn")),
    Method("scenario", "the scenario's radio map, level and slope fitted to the rows", _fit_trend("scenario"),
           needs_scenario=True),
    Method("learned", "skyroute.learn.learn, regression kriging (the trend asked for)", _fit_learned("kriging")),
)  # fmt: skip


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
    [0, 0, 1]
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
        # Inside the central interval of probability c: |error| / std at most the normal quantile of (1 + c) / 2.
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
    options = dict(learn_options or {})
    # The learned map's trend: the physics where there is a scenario, the altitude layers' means otherwise.
    options.setdefault("trend", "scenario" if scenario is not None else "altitude")
    ctx = Context(quantity, scenario, options)
    x, y, alt = positions(meas)
    v = meas.values(quantity)
    origin = (float(x.min()), float(y.min()))
    tx: Any = None
    ty: Any = None
    ta: Any = None
    tv: Any = None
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
        pad = float(np.diff(sx[:2])[0]) if len(sx) > 1 else 10.0  # markers on the samples' edge stay whole
        ax.set_xlim(min(sx.min(), xy[:, 0].min()) - pad, max(sx.max(), xy[:, 0].max()) + pad)
        ax.set_ylim(min(sy.min(), xy[:, 1].min()) - pad, max(sy.max(), xy[:, 1].max()) + pad)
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


def slice_of(model, meas: Measurements, resolution_m: float) -> tuple:
    """The learned mean over the samples' extent at their middle altitude layer, and the samples of that layer.

    The ``slice_map`` argument of :func:`figures`.
    """
    from ._trend import altitude_layers

    x, y, alt = positions(meas.flying())
    keys = altitude_layers(alt)
    levels = np.unique(keys)
    middle = levels[levels.size // 2]
    rows = keys == middle
    a = float(np.mean(alt[rows]))
    x0, x1, y0, y1 = model.extent_m()
    xs = np.arange(x0 + resolution_m / 2.0, x1 + resolution_m / 2.0, resolution_m)
    ys = np.arange(y0 + resolution_m / 2.0, y1 + resolution_m / 2.0, resolution_m)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    mean, _ = model.predict(gx, gy, np.full(gx.shape, a))
    return xs, ys, mean, a, np.column_stack([x[rows], y[rows]])
