"""The radio kernel's arithmetic ceiling: its operations per point and cell on data that stays in cache.

Per point and site: a distance, one logarithm (the path loss), two angles;
per point and cell: the antenna gain, one exponential, the running strongest
and sum. This runs exactly those operations with the kernel's own helpers
(:mod:`skyroute.radio._fast`) on one row of 2000 points, over and over, on
every thread, with no nearest-copy search, no wrap-around, no table and no
output: a rate the map kernel cannot exceed on this machine.
``bench_radio.py --ceiling`` reports the kernel's fraction of it.
"""

from __future__ import annotations

import math
import time

import numpy as np
from numba import njit, prange

from skyroute.radio import _fast as fk

_F = np.float32


@njit(cache=True, fastmath=True, error_model="numpy")
def _one_site(dx, dy, d2f, lnd, az, dep, base, ebuf, fbuf, best, interf, dzf):
    ef = ebuf.view(np.float32)
    for j in range(dx.size):
        d2f[j] = dx[j] * dx[j] + dy[j] * dy[j] + dzf * dzf
    fk._ln_into(d2f, lnd, ebuf, fbuf)
    for j in range(dx.size):
        base[j] = -(_F(56.9) + _F(4.777) * lnd[j])
        az[j] = fk._atan2_rad(dy[j], dx[j]) * fk._DEG
        dep[j] = fk._atan2_rad(-dzf, math.sqrt(dx[j] * dx[j] + dy[j] * dy[j])) * fk._DEG
    for c in range(3):
        bore = _F(30.0 + 120.0 * c)
        for j in range(dx.size):
            phi = az[j] - bore
            turns = fk._round(phi * fk._INV_360)
            phi = phi - turns * fk._360
            a_h = -fk._mn(_F(0.00284) * phi * phi, _F(30.0))
            off = dep[j] - _F(6.0)
            a_v = fk._mx(_F(-0.312) * off * off, _F(-18.0) if off < fk._ZERO else _F(-18.0))
            gain = _F(18.0) + fk._mx(a_v + a_h, _F(-1e30))
            fbuf[j], ebuf[j] = fk._exp2_parts((_F(46.0) + gain + base[j]) * fk._LOG2_10_OVER_10)
        for j in range(dx.size):
            pj = fbuf[j] * ef[j]
            b = best[j]
            interf[j] += fk._mn(pj, b)
            best[j] = fk._mx(pj, b)


@njit(cache=True, parallel=True)
def _ceiling(dx, dy, sites_per_thread, n_threads):
    out = np.zeros(n_threads)
    for t in prange(n_threads):
        m = dx.size
        d2f = np.empty(m, np.float32)
        lnd = np.empty(m, np.float32)
        az = np.empty(m, np.float32)
        dep = np.empty(m, np.float32)
        base = np.empty(m, np.float32)
        ebuf = np.empty(m, np.int32)
        fbuf = np.empty(m, np.float32)
        best = np.zeros(m, np.float32)
        interf = np.zeros(m, np.float32)
        for _ in range(sites_per_thread):
            _one_site(dx, dy, d2f, lnd, az, dep, base, ebuf, fbuf, best, interf, _F(175.0))
        out[t] = interf.sum()
    return out


def ceiling_rate(n_points: int = 2000, sites: int = 20_000) -> float:
    """Point-cells per second of the kernel's arithmetic on one in-cache row, all threads (best of 3)."""
    import numba

    rng = np.random.default_rng(0)
    dx = rng.uniform(-3000.0, 3000.0, n_points).astype(np.float32)
    dy = rng.uniform(-3000.0, 3000.0, n_points).astype(np.float32)
    threads = numba.get_num_threads()
    _ceiling(dx, dy, 1, threads)
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        _ceiling(dx, dy, sites // threads, threads)
        best = min(best, time.perf_counter() - t0)
    return (sites // threads) * threads * n_points * 3 / best
