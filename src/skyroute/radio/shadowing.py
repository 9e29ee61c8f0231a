"""Spatially correlated log-normal shadow fading and random LOS draws."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


def unit_fields(
    n_fields: int, shape: tuple[int, int], resolution_m: float, decorrelation_m: float, seed: int
) -> np.ndarray:
    """`n_fields` zero-mean, unit-variance Gaussian fields on the grid, float32.

    Each field is white noise filtered by a first-order recursion along x and
    then y, with ``rho = exp(-resolution / decorrelation)`` per cell: the
    correlation between two cells is ``exp(-(|dx| + |dy|) / d_corr)``, the
    exponential decay TR 38.901 section 7.5 prescribes along each axis.
    The same seed gives the same fields.
    """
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
