"""The covariance of the residuals, from empirical variograms that gstools estimates and fits.

The horizontal variogram pools the pairs of samples on one altitude layer
(estimated layer by layer, so that no pair spans two). gstools fits each
model family of :data:`._kernel.MODELS` to it (variance, nugget, horizontal
length scale) and the best by its r^2 is kept. By default the one family is
the exponential, the standard model of shadowing's spatial correlation
(Gudmundson, Electronics Letters 1991); ``model="auto"`` tries all three.

The vertical length scale is fitted alone, the variance, nugget and
horizontal length held, to the pairs that span two layers: their
semivariance binned by horizontal distance, for each distance between the
layers (:func:`_cross_layer`). Every such pair tells of the vertical
correlation once the horizontal one is known, so flights at different
heights need not pass above each other (real logs seldom do); the model
``gamma(h, dz) = nugget + var (1 - rho(sqrt(h^2 / L_h^2 + dz^2 / L_v^2)))``
is gstools' own, and scipy finds the `L_v` of least count-weighted squares.
Where fewer than `MIN_PAIRS` pairs span two layers, the pairs within
`VERTICAL_TOLERANCE_RAD` of the vertical (gstools' directional estimate)
are fitted instead.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError, MissingExtraError
from ._kernel import MODELS
from ._trend import ALTITUDE_BIN_M, altitude_layers

#: Pairs within this angle of the vertical make the vertical variogram (15 degrees: a pair 40 m apart in
#: height is at most 11 m apart on the ground).
VERTICAL_TOLERANCE_RAD = math.radians(15.0)
#: Samples drawn (seeded) for the variograms: enough pairs for every bin, and the fit stays under a second.
VARIOGRAM_SAMPLES = 4000
#: A bin with fewer pairs is left out of the fit.
MIN_PAIRS = 30


def gstools():
    """The gstools module, or `MissingExtraError` naming the ``learn`` extra."""
    try:
        import gstools as gs
    except ImportError:
        raise MissingExtraError(
            "learning a map by kriging needs gstools; install the learn extra: pip install 'skyroute[learn]'."
        ) from None
    return gs


@dataclass(frozen=True)
class Covariance:
    """The fitted covariance of the residuals: ``var * rho(h) + nugget * [same sample]``.

    ``h = sqrt((dx^2 + dy^2) / length_h_m^2 + dz^2 / length_v_m^2)``, `rho`
    the correlation of gstools' `model` (``Exponential``, ``Gaussian`` or
    ``Matern32``). `nugget` is the variance of measurement noise and fast
    fading, which a new measured value adds to the latent one.
    """

    model: str
    var: float
    nugget: float
    length_h_m: float
    length_v_m: float
    r2: float = math.nan
    vertical_fitted: bool = True

    @property
    def code(self) -> int:
        return MODELS.index(self.model)

    def correlation(self, a_xyz: np.ndarray, b_xyz: np.ndarray) -> np.ndarray:
        """The residuals' correlation at distinct points `a_xyz` and `b_xyz` (rows of x, y, z), nugget included."""
        from ._kernel import _correlation

        scale = np.array([self.length_h_m, self.length_h_m, self.length_v_m])
        h = np.sqrt((((a_xyz - b_xyz) / scale) ** 2).sum(axis=1))
        rho = np.exp(-h) if self.code == 0 else np.array([_correlation(float(v), self.code) for v in h])
        return self.var * rho / (self.var + self.nugget)

    def gstools_model(self, dim: int = 3):
        """The same covariance as a gstools model (anisotropy along z: ``length_v_m / length_h_m``)."""
        gs = gstools()
        kw = {"nu": 1.5} if self.model == "Matern32" else {}
        family = gs.Matern if self.model == "Matern32" else getattr(gs, self.model)
        anis = [1.0, self.length_v_m / self.length_h_m][: dim - 1]
        return family(dim=dim, var=self.var, nugget=self.nugget, len_scale=self.length_h_m, anis=anis, **kw)


def _family(gs, name: str, dim: int, **kw):
    if name == "Matern32":
        return gs.Matern(dim=dim, nu=1.5, **kw)
    return getattr(gs, name)(dim=dim, **kw)


def _held(name: str) -> dict:
    """The shape parameters a fit must leave alone (the kernel knows the Matern at nu = 3/2 only)."""
    return {"nu": False} if name == "Matern32" else {}


def _bins(max_m: float, n: int = 24) -> np.ndarray:
    return np.linspace(0.0, max_m, n + 1)


def _pooled_layers(gs, x, y, layer, r, edges) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The horizontal variogram of the pairs on one layer: gstools' estimate on each layer, pooled by pair counts.

    Pooling Matheron's estimates (each a bin's mean of half squared
    differences) by their counts is the estimate of all those pairs at once,
    at the cost of the pairs within a layer only.
    """
    total_g = np.zeros(len(edges) - 1)
    total_n = np.zeros(len(edges) - 1)
    centers = 0.5 * (edges[1:] + edges[:-1])
    for key in np.unique(layer):
        sel = layer == key
        if sel.sum() < 2:
            continue
        centers, g, n = gs.vario_estimate((x[sel], y[sel]), r[sel], edges, return_counts=True)
        total_g += g * n
        total_n += n
    with np.errstate(invalid="ignore", divide="ignore"):
        return centers, np.where(total_n > 0, total_g / np.maximum(total_n, 1), 0.0), total_n


def fit_covariance(
    x_m, y_m, alt_m, residual, *, seed: int = 0, model: str = "Exponential", length_scales_m=None,
    min_nugget: float = 0.0,
) -> Covariance:  # fmt: skip
    """Fit the covariance of `residual` at the samples (``length_scales_m=(h, v)`` holds both length scales).

    `min_nugget` (dB^2) is the least nugget the fit may take: a known measurement noise's variance.
    """
    with warnings.catch_warnings():
        # scipy's curve_fit warns when it cannot estimate the parameters' covariance, which is not used here.
        warnings.simplefilter("ignore")
        return _fit(x_m, y_m, alt_m, residual, seed, model, length_scales_m, float(min_nugget))


def _fit(x_m, y_m, alt_m, residual, seed, model, length_scales_m, min_nugget=0.0) -> Covariance:
    gs = gstools()
    if model != "auto" and model not in MODELS:
        raise InvalidInputError(f"unknown covariance model {model!r}; choose one of: auto, {', '.join(MODELS)}.")
    models = MODELS if model == "auto" else (model,)
    x, y, z, r = (np.asarray(v, float) for v in (x_m, y_m, alt_m, residual))
    n = r.size
    if n < 20:
        raise InvalidInputError(f"kriging needs at least 20 samples to fit a variogram; these are {n}.")
    rng = np.random.default_rng(seed)
    pick = np.sort(rng.choice(n, VARIOGRAM_SAMPLES, replace=False)) if n > VARIOGRAM_SAMPLES else np.arange(n)
    x, y, z, r = x[pick], y[pick], z[pick], r[pick]
    span = math.hypot(np.ptp(x), np.ptp(y))
    if span <= 0:
        raise InvalidInputError("the samples lie on one vertical line; a horizontal variogram needs some spread.")
    max_h = span / 3.0
    edges = _bins(max_h)
    centers, gamma, counts = _pooled_layers(gs, x, y, altitude_layers(z), r, edges)
    keep = counts >= MIN_PAIRS
    if keep.sum() < 4:
        raise InvalidInputError(
            "too few pairs of samples on one altitude layer to estimate a horizontal variogram "
            f"({int(counts.sum())} pairs within {max_h:.0f} m)."
        )
    total = float(np.var(r))
    best = None
    for name in models:
        # The nugget starts inside its bounds: gstools' fit starts from the model's own value.
        start = max(min_nugget, 0.0)
        candidate = _family(gs, name, 2, var=total, len_scale=max_h / 4, nugget=start)
        hi = max(10 * total, 2 * start) + 1e-9
        candidate.set_arg_bounds(var=[1e-9 * total + 1e-12, 10 * total + 1e-9], nugget=[start, hi])
        candidate.set_arg_bounds(len_scale=[1e-3 * max_h, 10 * span])
        try:
            _, _, r2 = candidate.fit_variogram(centers[keep], gamma[keep], nugget=True, return_r2=True, **_held(name))
        except (RuntimeError, ValueError):
            continue
        if best is None or r2 > best[1]:
            best = (name, r2, candidate.var, candidate.nugget, candidate.len_scale)
    if best is None:
        raise InvalidInputError("no covariance model fits the horizontal variogram of these samples.")
    name, r2, var, nugget, length_h = best
    length_v, fitted = length_h, False
    if length_scales_m is not None:
        length_h, length_v = (float(v) for v in length_scales_m)
        fitted = True
    else:
        dz_max = float(np.ptp(z))
        cross = _cross_layer(x, y, z, r, edges) if dz_max > 0 else None
        if cross is not None:
            lv = _fit_vertical(gs, name, var, nugget, length_h, *cross, dz_max)
            if lv is not None:
                length_v, fitted = lv, True
        if dz_max > 0 and not fitted:
            edges_v = _bins(1.05 * dz_max, 12)
            cv, gv, cnt = gs.vario_estimate(
                (x, y, z), r, edges_v, direction=[[0.0, 0.0, 1.0]], angles_tol=VERTICAL_TOLERANCE_RAD,
                return_counts=True,
            )  # fmt: skip
            gv, cnt = np.atleast_2d(gv)[0], np.atleast_2d(cnt)[0]  # one direction: gstools drops that axis
            ok = cnt >= MIN_PAIRS
            if ok.sum() >= 1:
                vertical = _family(gs, name, 1, var=var, nugget=nugget, len_scale=max(dz_max / 4, 1.0))
                vertical.set_arg_bounds(len_scale=[0.1, 100 * dz_max])
                try:
                    vertical.fit_variogram(cv[ok], gv[ok], var=False, nugget=False, **_held(name))
                    length_v, fitted = float(vertical.len_scale), True
                except (RuntimeError, ValueError):
                    pass
    return Covariance(name, float(var), float(nugget), float(length_h), float(length_v), float(r2), fitted)


def _cross_layer(x, y, z, r, edges) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """The semivariance of the pairs on two different layers, by horizontal distance bin and layer separation.

    Returns ``(h, dz, gamma, count)`` of the bins with at least `MIN_PAIRS`
    pairs (`h` the mean horizontal distance of the bin's pairs, `dz` the mean
    vertical one), or None when there are none.
    """
    from scipy.spatial import cKDTree

    layer = altitude_layers(z)
    keys = np.unique(layer)
    if keys.size < 2:
        return None
    members = [np.flatnonzero(layer == k) for k in keys]
    trees = [cKDTree(np.column_stack([x[m], y[m]])) for m in members]
    nb = len(edges) - 1
    # Layer separations, in steps of ALTITUDE_BIN_M: pairs of layers equally far apart pool. Per separation, the
    # sums of h, dz, the half squared difference and the count in each horizontal bin.
    sums: dict[int, np.ndarray] = {}
    for a in range(keys.size):
        for b in range(a + 1, keys.size):
            ia, ib = members[a], members[b]
            sd = trees[a].sparse_distance_matrix(trees[b], float(edges[-1]), output_type="coo_matrix")
            if sd.nnz == 0:
                continue
            i, j = ia[sd.row], ib[sd.col]
            h = np.hypot(x[i] - x[j], y[i] - y[j])
            dz = np.abs(z[i] - z[j])
            hb = np.clip(np.searchsorted(edges, h, side="right") - 1, 0, nb - 1)
            sep = int(round(float(np.mean(dz)) / ALTITUDE_BIN_M))
            acc = sums.setdefault(sep, np.zeros((4, nb)))
            for row, w in enumerate((h, dz, 0.5 * (r[i] - r[j]) ** 2, None)):
                acc[row] += np.bincount(hb, weights=w, minlength=nb)
    if not sums:
        return None
    table = np.concatenate(list(sums.values()), axis=1)
    table = table[:, table[3] >= MIN_PAIRS]
    if table.shape[1] == 0:
        return None
    n = table[3]
    return table[0] / n, table[1] / n, table[2] / n, n


def _fit_vertical(gs, name, var, nugget, length_h, h, dz, gamma, count, dz_max) -> float | None:
    """The vertical length scale of least count-weighted squares against the cross-layer bins (None: no fit).

    The model's semivariance of a pair across layers may lie a constant
    above the data's: a difference of the layers' levels (a modem's or an
    antenna pattern's bias that changes with height) adds half its square
    to every such pair, and would otherwise read as no vertical correlation.
    """
    from scipy.optimize import minimize_scalar

    model = _family(gs, name, 1, var=var, nugget=nugget, len_scale=1.0)
    w = count / count.sum()

    def loss(log_lv: float) -> float:
        scaled = np.sqrt((h / length_h) ** 2 + (dz / math.exp(log_lv)) ** 2)
        # gstools' variogram at a scaled distance: the model of unit length scale (nugget included).
        misfit = gamma - model.variogram(scaled)
        # Layers whose residuals' levels differ add a constant to every pair across them: an offset of least squares.
        offset = max(float(w @ misfit), 0.0)
        return float(w @ (misfit - offset) ** 2)

    lo, hi = math.log(0.1), math.log(100.0 * max(dz_max, 1.0))
    res = minimize_scalar(loss, bounds=(lo, hi), method="bounded", options={"xatol": 1e-3})
    if not res.success or not math.isfinite(res.x):
        return None
    return float(math.exp(res.x))
