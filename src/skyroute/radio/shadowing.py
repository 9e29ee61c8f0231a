"""Spatially correlated log-normal shadow fading and random LOS draws.

The shadow fields are unit Gaussian fields, one a site, which the kernels
scale by the shadowing's standard deviation (TR 36.777 Table B-3's for the
path-loss model, LOS state and height, or the scenario's stated
``shadow_std_db``). Horizontally two points ``(dx, dy)`` apart correlate as
``exp(-(|dx| + |dy|) / d_h)`` (TR 38.901 section 7.5's exponential decay
along each axis). Vertically (``shadow_vertical_decorrelation_m`` = ``d_v``)
the field at height ``z`` is a Gauss-Markov (Ornstein-Uhlenbeck) process in
``z``: two heights correlate as ``exp(-|dz| / d_v)``, so the 3-D correlation
is the separable ``exp(-(|dx| + |dy|) / d_h - |dz| / d_v)``. Without a
vertical decorrelation the one 2-D field holds at every height.

:func:`gaussian_fields` makes the other kind, a whole grid at once: white
noise smoothed by a Gaussian filter (any number of axes, a sigma in cells
each), renormalised to unit variance, with a correlation between the fields
(a common field times ``sqrt(rho)`` plus each field's own times ``sqrt(1 -
rho)``): the SKYMAP benchmark's 3-D shadowing, one field a site.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.ndimage import gaussian_filter

#: The vertical lattice of the 3-D fields, metres: nodes at 0, 10, 20 m ... (a campaign's layers lie on it).
VERTICAL_STEP_M = 10.0


def unit_fields(
    n_fields: int,
    shape: tuple[int, int],
    resolution_m: float,
    decorrelation_m: float,
    seed: int,
    *,
    altitude_m: float = 0.0,
    vertical_decorrelation_m: float | None = None,
) -> np.ndarray:
    """`n_fields` zero-mean, unit-variance Gaussian fields on the grid at `altitude_m`, float32.

    Each 2-D field is white noise filtered by a first-order recursion along x
    and then y, with ``rho = exp(-resolution / decorrelation)`` per cell: the
    correlation between two cells is ``exp(-(|dx| + |dy|) / d_corr)``, the
    exponential decay TR 38.901 section 7.5 prescribes along each axis.

    With `vertical_decorrelation_m` the field is the height-`altitude_m`
    value of a 3-D field: on the nodes ``n * VERTICAL_STEP_M`` it is the
    exact first-order Gauss-Markov recursion ``F_n = r F_(n-1) + sqrt(1 -
    r^2) W_n`` (``r = exp(-step / d_v)``, each ``W_n`` a 2-D field of its own
    seed), so any two nodes correlate as ``exp(-|dz| / d_v)``; between two
    nodes it is drawn from the process's bridge, conditioned on both (exact
    against every node; two heights between the same two nodes are
    conditionally independent, a simplification below 10 m). Node 0 is the
    field without vertical decorrelation. The same seed gives the same fields.

    >>> a = unit_fields(1, (4, 4), 10.0, 50.0, 0, altitude_m=60.0, vertical_decorrelation_m=40.0)
    >>> b = unit_fields(1, (4, 4), 10.0, 50.0, 0, altitude_m=60.0, vertical_decorrelation_m=40.0)
    >>> bool((a == b).all()), a.shape
    (True, (1, 4, 4))
    """
    if vertical_decorrelation_m is None:
        return _plane(n_fields, shape, resolution_m, decorrelation_m, seed)
    z = max(float(altitude_m), 0.0)
    step = VERTICAL_STEP_M
    r = math.exp(-step / float(vertical_decorrelation_m))
    below = int(math.floor(z / step + 1e-9))
    field = _plane(n_fields, shape, resolution_m, decorrelation_m, seed).astype(np.float64)
    for n in range(1, below + 1):
        field = r * field + math.sqrt(1.0 - r * r) * _plane(n_fields, shape, resolution_m, decorrelation_m,
                                                              _node_seed(seed, n))  # fmt: skip
    t = z - below * step
    if t <= 1e-6:
        return field.astype(np.float32)
    upper = r * field + math.sqrt(1.0 - r * r) * _plane(n_fields, shape, resolution_m, decorrelation_m,
                                                          _node_seed(seed, below + 1))  # fmt: skip
    # The Ornstein-Uhlenbeck bridge: the Gaussian conditional of F(z) on its two nodes (z - z_n = t).
    r1, r2 = math.exp(-t / vertical_decorrelation_m), math.exp(-(step - t) / vertical_decorrelation_m)
    det = 1.0 - r * r
    a, b = (r1 - r * r2) / det, (r2 - r * r1) / det
    var = max(1.0 - (a * r1 + b * r2), 0.0)
    extra = _plane(n_fields, shape, resolution_m, decorrelation_m, _node_seed(seed, -1 - round(1000 * z)))
    return (a * field + b * upper + math.sqrt(var) * extra).astype(np.float32)


def _node_seed(seed: int, node: int) -> list[int]:
    """The seed of the innovation field of vertical node `node` (negative: a bridge's, by the height in mm)."""
    return [int(seed), 0x5D0E, int(node) & 0xFFFFFFFF]


def _plane(n_fields: int, shape: tuple[int, int], resolution_m: float, decorrelation_m: float, seed) -> np.ndarray:
    """`n_fields` 2-D unit fields of one seed (see :func:`unit_fields`)."""
    rng = np.random.default_rng(seed)
    rho = math.exp(-resolution_m / decorrelation_m)
    out = np.empty((n_fields, *shape), dtype=np.float32)
    for f in range(n_fields):
        field = rng.standard_normal(shape)
        _ar1(field, rho)
        out[f] = field
    return out


@njit(cache=True)
def _ar1(field, rho):
    n, m = field.shape
    innov = math.sqrt(1.0 - rho * rho)
    for j in range(m):
        for i in range(1, n):
            field[i, j] = rho * field[i - 1, j] + innov * field[i, j]
    for i in range(n):
        for j in range(1, m):
            field[i, j] = rho * field[i, j - 1] + innov * field[i, j]


@njit(cache=True)
def uniform_draw(seed, a, b, c):
    """A uniform number in [0, 1) from a counter-based hash (SplitMix64) of four integers."""
    z = np.uint64(seed) * np.uint64(0x9E3779B97F4A7C15)
    z ^= np.uint64(a) * np.uint64(0xBF58476D1CE4E5B9)
    z ^= np.uint64(b) * np.uint64(0x94D049BB133111EB)
    z ^= np.uint64(c) * np.uint64(0xD6E8FEB86659FD93)
    z += np.uint64(0x9E3779B97F4A7C15)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    z = z ^ (z >> np.uint64(31))
    return float(z >> np.uint64(11)) * (1.0 / 9007199254740992.0)


def gaussian_fields(
    shape: tuple[int, ...],
    sigma_cells: float | tuple[float, ...],
    n_fields: int = 1,
    *,
    rho: float = 0.0,
    periodic: bool = False,
    seed: int | np.random.Generator = 0,
) -> np.ndarray:
    """`n_fields` unit Gaussian fields on a grid of `shape`, smoothed by a Gaussian filter, ``(n_fields, *shape)``.

    Each field is white noise filtered by :func:`scipy.ndimage.gaussian_filter`
    with `sigma_cells` (one, or one an axis; the filter's kernel reaches 4
    sigma), so two cells ``d`` apart along an axis correlate as ``exp(-d^2 / (4
    sigma^2))``. Field f is ``sqrt(rho) C + sqrt(1 - rho) W_f``, one common
    field C and its own W_f, so two fields correlate at `rho` at one cell.

    Parameters
    ----------
    shape : tuple of int
    sigma_cells : float or tuple of float
        The filter's standard deviation, cells (one for every axis, or one an axis).
    n_fields : int
    rho : float
        The correlation between fields, 0 to 1.
    periodic : bool
        False (default): the noise is drawn over the grid padded by the
        kernel's reach and cropped after filtering, so the field is
        stationary and does not wrap; each field is divided by its exact
        standard deviation, ``sqrt(sum of the kernel's squared weights)``.
        True: the noise is the grid's only and the filter wraps around
        (``mode="wrap"``), so opposite edges correlate as neighbours; each
        field is divided by its own sample standard deviation (the SKYMAP
        code's field).
    seed : int or numpy.random.Generator
        The noise's seed, or a generator to draw from: C first, then each W_f
        in turn, each a standard normal array of the (padded) shape.

    Examples
    --------
    >>> f = gaussian_fields((40, 40, 5), (3.0, 3.0, 1.2), 3, rho=0.5, seed=1)
    >>> f.shape, f.dtype.name
    ((3, 40, 40, 5), 'float64')
    >>> bool(np.array_equal(f, gaussian_fields((40, 40, 5), (3.0, 3.0, 1.2), 3, rho=0.5, seed=1)))
    True
    """
    shape = tuple(int(n) for n in shape)
    given = np.atleast_1d(np.asarray(sigma_cells, dtype=np.float64))
    sigmas = tuple(float(v) for v in (np.repeat(given, len(shape)) if given.size == 1 else given))
    if len(sigmas) != len(shape) or not all(math.isfinite(v) and v >= 0 for v in sigmas):
        raise ValueError(f"sigma_cells needs one number >= 0 for each of the {len(shape)} axes")
    if not 0.0 <= rho <= 1.0:
        raise ValueError(f"rho is a correlation from 0 to 1, not {rho!r}")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    # scipy's kernel reaches int(4 sigma + 0.5) cells (truncate = 4).
    reach = tuple(int(4.0 * s + 0.5) for s in sigmas)
    if periodic:
        scale = None
    else:
        impulse = np.zeros(tuple(2 * r + 1 for r in reach))
        impulse[reach] = 1.0
        scale = float(np.sqrt((gaussian_filter(impulse, sigmas, mode="constant") ** 2).sum()))

    def one() -> np.ndarray:
        if periodic:
            f = gaussian_filter(rng.standard_normal(shape), sigmas, mode="wrap")
            return f / f.std()
        padded = tuple(n + 2 * r for n, r in zip(shape, reach, strict=True))
        f = gaussian_filter(rng.standard_normal(padded), sigmas, mode="constant")
        crop = tuple(slice(r, r + n) for n, r in zip(shape, reach, strict=True))
        return f[crop] / scale

    common = one() if rho > 0 else np.zeros(shape)
    out = np.empty((int(n_fields), *shape))
    for k in range(int(n_fields)):
        out[k] = math.sqrt(rho) * common + math.sqrt(1.0 - rho) * one()
    return out
