"""Outage probability under small-scale fading: the chance that a cell's SINR falls below the threshold.

With fading, cell c's received power is ``g_c P_c``: P_c its mean
(:func:`._kernel.cell_powers`) and g_c a unit-mean power gain, drawn
independently for every cell: Rician with factor K on LOS links,
``g = |sqrt(K / (K + 1)) + sqrt(1 / (K + 1)) n|^2`` with n circular complex
Gaussian of unit power, and Rayleigh (``g = |n|^2``, exponential) on NLOS
links. A point's outage probability is that of its best cell,

    p = min_c P( g_c P_c / (load sum_{j != c} g_j P_j + N) < threshold ),

as Zeng et al. define it for SNARM (IEEE TWC 2021, Section II): a UAV in
outage has no cell to hold on to. It is estimated by `samples` seeded draws
per point, each point with its own random stream (so the result does not
depend on the number of threads), with the standard error
``sqrt(p (1 - p) / samples)`` of the chosen cell's estimate.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from ._kernel import cell_powers

__all__ = ["FadingParams", "outage_rows", "rician_gain", "rayleigh_gain"]


class FadingParams(NamedTuple):
    """The fading pass's scalars, passed to :func:`outage_rows` as one record (linear units)."""

    k_linear: float  # the Rician factor K of LOS links
    threshold_linear: float  # the SINR threshold
    samples: int  # draws per point


_GOLDEN = np.uint64(0x9E3779B97F4A7C15)


@njit(cache=True, inline="always")
def _mix(z):
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@njit(cache=True, inline="always")
def _uniform(state):
    """The next uniform in (0, 1) of a SplitMix64 stream, and the new state."""
    state = state + _GOLDEN
    return (float(_mix(state) >> np.uint64(11)) + 0.5) * (1.0 / 9007199254740992.0), state


@njit(cache=True, inline="always")
def _normal_pair(state):
    """Two independent standard normals (Box-Muller), and the new state."""
    u1, state = _uniform(state)
    u2, state = _uniform(state)
    r = math.sqrt(-2.0 * math.log(u1))
    return r * math.cos(2.0 * math.pi * u2), r * math.sin(2.0 * math.pi * u2), state


@njit(cache=True, inline="always")
def rician_gain(k_linear, state):
    """A unit-mean Rician power gain of factor K (linear), and the new state."""
    a, b, state = _normal_pair(state)
    s = math.sqrt(1.0 / (2.0 * (k_linear + 1.0)))
    re = math.sqrt(k_linear / (k_linear + 1.0)) + s * a
    im = s * b
    return re * re + im * im, state


@njit(cache=True, inline="always")
def rayleigh_gain(state):
    """A unit-mean Rayleigh power gain (exponential), and the new state."""
    u, state = _uniform(state)
    return -math.log(u), state


@njit(cache=True, parallel=True)
def outage_rows(x_m, y_m, rows, tables, params, fading, p_out, se_out):
    """The outage probability and its standard error of map rows ``rows[0]:rows[1]`` (outputs' row 0: ``rows[2]``).

    `tables` and `params` are the map's :class:`._kernel.RadioTables` and
    :class:`._kernel.MapParams`, `fading` a :class:`FadingParams`.
    """
    n_cells = tables.cell_f.shape[0]
    k_linear, threshold_linear, samples = fading.k_linear, fading.threshold_linear, fading.samples
    for i in prange(rows[0], rows[1]):
        p_mw = np.empty(n_cells)
        los = np.empty(n_cells, dtype=np.bool_)
        r = np.empty(n_cells)
        below = np.zeros(n_cells, dtype=np.int64)
        for j in range(y_m.size):
            cell_powers(i, j, x_m, y_m, tables, params, p_mw, los)
            state = _mix(np.uint64(params.seed) * _GOLDEN ^ np.uint64(i) * np.uint64(0xD6E8FEB86659FD93) ^ np.uint64(j))
            below[:] = 0
            for _ in range(samples):
                total = 0.0
                for c in range(n_cells):
                    if los[c]:
                        g, state = rician_gain(k_linear, state)
                    else:
                        g, state = rayleigh_gain(state)
                    r[c] = g * p_mw[c]
                    total += r[c]
                for c in range(n_cells):
                    if r[c] < threshold_linear * (params.load * (total - r[c]) + params.noise_mw):
                        below[c] += 1
            least = below.min()
            p = least / samples
            p_out[i - rows[2], j] = p
            se_out[i - rows[2], j] = math.sqrt(p * (1.0 - p) / samples)
