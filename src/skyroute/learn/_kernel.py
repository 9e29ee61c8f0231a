"""The compiled core of the learned maps: local simple kriging and distance-weighted kNN, one query point a loop turn.

Coordinates arrive already scaled by the length scales (``x / L_h``,
``y / L_h``, ``z / L_v``), so the anisotropic distance is the Euclidean one
and a KD-tree built on them finds each point's neighbours in that metric.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

#: The correlation families the kernel knows, by gstools' class name; the code is the index.
MODELS = ("Exponential", "Gaussian", "Matern32")


@nb.njit(cache=True, inline="always")
def _correlation(h: float, model: int) -> float:
    """Correlation at scaled distance `h`, as gstools' models define it (checked against them in the tests).

    Exponential ``exp(-h)``, Gaussian ``exp(-h^2)``, Matern with nu = 3/2
    ``(1 + s) exp(-s)`` with ``s = sqrt(nu) h`` (gstools' scaling of the Matern).
    """
    if model == 0:
        return math.exp(-h)
    if model == 1:
        return math.exp(-h * h)
    s = math.sqrt(1.5) * h
    return (1.0 + s) * math.exp(-s)


#: Queries of one parallel block: its work arrays are allocated once.
_BLOCK = 256


@nb.njit(cache=True, parallel=True)
def krige(samples, residual, queries, neighbours, model, var, nugget, mean_out, var_out):  # pragma: no cover - compiled
    """Simple kriging of `residual` (zero mean) at each query from its `neighbours` rows of `samples`.

    The covariance is ``var * rho(h) + nugget[i] * [i == j]`` between
    samples `i` and `j` (the nugget is measurement noise and fast fading,
    independent sample to sample; one value a sample, so that a noise of
    one size in dB can be kriged on residuals scaled sample by sample);
    between a query and a sample it is ``var * rho(h)``, so the prediction
    is of the latent (noise-free) value. Writes the predicted residual into
    `mean_out` and the latent kriging variance into `var_out`.
    """
    p, k = neighbours.shape
    jitter = 1e-9 * var
    n_blocks = (p + _BLOCK - 1) // _BLOCK
    for blk in nb.prange(n_blocks):
        a = np.empty((k, k))
        b = np.empty(k)
        y = np.empty(k)
        w = np.empty(k)
        for q in range(blk * _BLOCK, min(p, (blk + 1) * _BLOCK)):
            _krige_one(samples, residual, queries, neighbours, (model, var, nugget, jitter), q, a, b, y, w,
                       mean_out, var_out)  # fmt: skip


@nb.njit(cache=True, inline="always")
def _krige_one(samples, residual, queries, neighbours, covariance, q, a, b, y, w, mean_out, var_out):
    # `covariance` bundles the model's code, its variance, the nugget and the jitter on the diagonal.
    model, var, nugget, jitter = covariance
    k = neighbours.shape[1]
    for i in range(k):
        si = neighbours[q, i]
        dx = samples[si, 0] - queries[q, 0]
        dy = samples[si, 1] - queries[q, 1]
        dz = samples[si, 2] - queries[q, 2]
        b[i] = var * _correlation(math.sqrt(dx * dx + dy * dy + dz * dz), model)
        a[i, i] = var + nugget[si] + jitter
        for j in range(i):
            sj = neighbours[q, j]
            ex = samples[si, 0] - samples[sj, 0]
            ey = samples[si, 1] - samples[sj, 1]
            ez = samples[si, 2] - samples[sj, 2]
            a[i, j] = var * _correlation(math.sqrt(ex * ex + ey * ey + ez * ez), model)
    # Cholesky a = L L^T in the lower triangle, then w = a^-1 b.
    for j in range(k):
        s = a[j, j]
        for m in range(j):
            s -= a[j, m] * a[j, m]
        d = math.sqrt(max(s, jitter))
        a[j, j] = d
        for i in range(j + 1, k):
            s = a[i, j]
            for m in range(j):
                s -= a[i, m] * a[j, m]
            a[i, j] = s / d
    for i in range(k):
        s = b[i]
        for m in range(i):
            s -= a[i, m] * y[m]
        y[i] = s / a[i, i]
    # var_latent = var - b^T a^-1 b = var - |L^-1 b|^2
    reduction = 0.0
    for i in range(k):
        reduction += y[i] * y[i]
    for i in range(k - 1, -1, -1):
        s = y[i]
        for m in range(i + 1, k):
            s -= a[m, i] * w[m]
        w[i] = s / a[i, i]
    mean = 0.0
    for i in range(k):
        mean += w[i] * residual[neighbours[q, i]]
    mean_out[q] = mean
    var_out[q] = max(var - reduction, 0.0)


@nb.njit(cache=True, parallel=True)
def knn(values, distances, neighbours, power, threshold, mean_out, std_out, below_out):  # pragma: no cover
    """Inverse-distance-weighted mean, weighted spread and weighted share below `threshold` of each query's neighbours.

    Weights are ``1 / max(d, 1e-9) ** power``; a query on a sample takes that sample's weight alone.
    """
    p, k = neighbours.shape
    for q in nb.prange(p):
        total = 0.0
        mean = 0.0
        below = 0.0
        for i in range(k):
            w = 1.0 / max(distances[q, i], 1e-9) ** power
            v = values[neighbours[q, i]]
            total += w
            mean += w * v
            if v < threshold:
                below += w
        mean /= total
        spread = 0.0
        for i in range(k):
            w = 1.0 / max(distances[q, i], 1e-9) ** power
            d = values[neighbours[q, i]] - mean
            spread += w * d * d
        mean_out[q] = mean
        std_out[q] = math.sqrt(spread / total)
        below_out[q] = below / total


@nb.njit(cache=True, parallel=True)
def trilinear_pair(first, second, origin, step, box, x, y, z, first_out, second_out, inside_out):  # pragma: no cover
    """Trilinear interpolation of two grids of one lattice (nodes ``origin + index * step``) at the points in `box`.

    `box` is ``(x0, x1, y0, y1, z0, z1)``; a point outside it gets
    ``inside_out[p] = False`` and its outputs are left alone. One pass shares
    the cell lookup and weights between the two grids.
    """
    n0, n1, n2 = first.shape
    for p in nb.prange(x.size):
        px, py, pz = x[p], y[p], z[p]
        if not (box[0] <= px <= box[1] and box[2] <= py <= box[3] and box[4] <= pz <= box[5]):
            inside_out[p] = False
            continue
        inside_out[p] = True
        fx = min(max((px - origin[0]) / step[0], 0.0), n0 - 1.0)
        fy = min(max((py - origin[1]) / step[1], 0.0), n1 - 1.0)
        fz = min(max((pz - origin[2]) / step[2], 0.0), n2 - 1.0)
        i, j, k = max(min(int(fx), n0 - 2), 0), max(min(int(fy), n1 - 2), 0), max(min(int(fz), n2 - 2), 0)
        tx, ty, tz = fx - i, fy - j, fz - k
        i1, j1, k1 = min(i + 1, n0 - 1), min(j + 1, n1 - 1), min(k + 1, n2 - 1)
        w000 = (1 - tx) * (1 - ty) * (1 - tz)
        w100 = tx * (1 - ty) * (1 - tz)
        w010 = (1 - tx) * ty * (1 - tz)
        w110 = tx * ty * (1 - tz)
        w001 = (1 - tx) * (1 - ty) * tz
        w101 = tx * (1 - ty) * tz
        w011 = (1 - tx) * ty * tz
        w111 = tx * ty * tz
        first_out[p] = (
            w000 * first[i, j, k] + w100 * first[i1, j, k] + w010 * first[i, j1, k] + w110 * first[i1, j1, k]
            + w001 * first[i, j, k1] + w101 * first[i1, j, k1] + w011 * first[i, j1, k1] + w111 * first[i1, j1, k1]
        )  # fmt: skip
        second_out[p] = (
            w000 * second[i, j, k] + w100 * second[i1, j, k] + w010 * second[i, j1, k] + w110 * second[i1, j1, k]
            + w001 * second[i, j, k1] + w101 * second[i1, j, k1] + w011 * second[i, j1, k1] + w111 * second[i1, j1, k1]
        )  # fmt: skip
