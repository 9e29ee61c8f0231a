"""The radio kernel's arithmetic ceiling: its operations per point and cell on data that stays in cache.

Per point and site: a distance, one logarithm (the path loss), two angles;
per point and cell: the antenna gain, one exponential, the running strongest
and sum. This runs exactly those operations with the kernel's own helpers
(:mod:`skyroute.radio._fast`) on one row of 2000 points, over and over, on
every thread, with no nearest-copy search, no wrap-around, no table and no
output: a rate the map kernel cannot exceed on this machine.
``bench_radio_commits.py`` reports the kernel's fraction of it, by wall and
by CPU time (the latter holds on a shared machine).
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
        kh, fbr, kv, tilt, sll, cap, gmax = (
            _F(12.0 / 65.0**2),
            _F(30.0),
            _F(12.0 / 6.2**2),
            _F(6.0),
            _F(-18.0),
            _F(1e30),
            _F(18.0),
        )
        for j in range(dx.size):
            gain = fk._gain_db(az[j], dep[j], bore, kh, fbr, kv, tilt, sll, sll, cap, gmax)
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


def ceiling_rates(n_points: int = 2000, sites: int = 20_000) -> dict[str, float]:
    """Point-cells per second (``rate``, wall) and per CPU second (``cpu_rate``) on one in-cache row, all threads.

    Each the best of 3 runs.
    """
    import numba

    rng = np.random.default_rng(0)
    dx = rng.uniform(-3000.0, 3000.0, n_points).astype(np.float32)
    dy = rng.uniform(-3000.0, 3000.0, n_points).astype(np.float32)
    threads = numba.get_num_threads()
    _ceiling(dx, dy, 1, threads)
    wall = cpu = math.inf
    for _ in range(3):
        t0, c0 = time.perf_counter(), time.process_time()
        _ceiling(dx, dy, sites // threads, threads)
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    n = (sites // threads) * threads * n_points * 3
    return {"rate": n / wall, "cpu_rate": n / cpu}


def ceiling_rate(n_points: int = 2000, sites: int = 20_000) -> float:
    """Point-cells per second of the kernel's arithmetic on one in-cache row, all threads (best of 3)."""
    return ceiling_rates(n_points, sites)["rate"]
