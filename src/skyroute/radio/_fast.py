"""The fast SINR map: float32, vectorised over the points of a row, for the scenarios it covers.

:func:`.radiomap.prepare` chooses it once per map (:func:`plan`) when the
scenario needs nothing beyond it: LOS on every link (``los = "always"``), a
UAV above the height where TR 36.777's aerial formulas apply, no mechanical
tilt. Any antenna model, path-loss scenario, wrap-around and shadow fading
are covered. Everything else (buildings, probabilistic LOS, the terrestrial
formulas, a tilted panel, the fading pass) runs in the float64 kernel of
:mod:`._kernel`, which is also the path of ``exact=True``.

The work per point and cell is rearranged, not changed:

- the path loss of an aerial LOS link is ``max(a1 + b1 L, a2 + b2 L)`` in
  ``L = log10(d3D)`` (one line for UMa-AV, free space against the annex's line
  for UMi-AV, a clamped slope for RMa-AV); the two lines are read off
  :func:`.pathloss.pathloss_db` itself and checked against it (:func:`_lines`);
- the column's array factor depends on the elevation only: it is read from a
  table in ``cos(theta)`` (:func:`column_table`) filled from
  :func:`.antenna._column_factor`, with linear interpolation;
- the angles come from a branch-free arctangent and the one logarithm (a
  site) and one exponential (a cell) from branch-free polynomials, so that
  each loop over the points of a row compiles to vector instructions;
- with wrap-around, the reduction of a row's points into the central cluster
  and the search of each site's candidate copies run over the whole row at
  once, in the float64 kernel's arithmetic (:func:`_into_cluster_row`,
  :func:`_nearest`), so that the copy chosen is the float64 kernel's;
- each cell's power is accumulated into the strongest and the sum of the
  others at once, so no difference of two large sums is taken.

Tolerance (tested against the float64 NumPy oracle and the float64 kernel):
SINR and received power within ``FAST_TOLERANCE_DB`` of the float64 kernel.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from . import antenna, pathloss
from ._kernel import LOS_MODES, MapParams, RadioTables

#: The fast path's stated error bound on SINR and received power, dB.
FAST_TOLERANCE_DB = 1e-4

#: The array-factor table's interpolation error, relative to the column's peak gain M (linear): 1e-4 dB
#: at 30 dB below the peak.
COLUMN_TABLE_ERROR = 2e-8

_F = np.float32
_LOG2_10_OVER_10 = _F(math.log2(10.0) / 10.0)  # dB to log2 units
_LN2 = _F(math.log(2.0))
_DB_PER_NEPER = 10.0 / math.log(10.0)  # float64: the outputs are float64
_INV_2LN10 = _F(1.0 / (2.0 * math.log(10.0)))  # ln(d^2) to log10(d)
_SQRT2 = _F(math.sqrt(2.0))
_TAN_PI_8 = _F(math.tan(math.pi / 8.0))
_PI_4 = _F(math.pi / 4.0)
_PI_2 = _F(math.pi / 2.0)
_PI = _F(math.pi)
_DEG = _F(180.0 / math.pi)
_ONE = _F(1.0)
_HALF = _F(0.5)
_TWO = _F(2.0)
_ZERO = _F(0.0)
_TINY = _F(1e-30)
_360 = _F(360.0)
_INV_360 = _F(1.0 / 360.0)
_EXP_LO = _F(-125.0)
_EXP_HI = _F(127.0)
_127 = _F(127.0)
_MANTISSA = _F(2.0**23)  # float32 integers times 2^23 are the exponent field, exactly
# atanh series for ln(m) = 2 (s + s^3/3 + s^5/5 + ...), |s| <= 0.172
_L3, _L5, _L7, _L9, _L11 = (_F(1.0 / k) for k in (3, 5, 7, 9, 11))
# arctan series z - z^3/3 + ..., |z| <= tan(pi/8): truncated after z^19 (error below 1e-9 rad)
_A = tuple(_F((-1.0) ** k / (2 * k + 1)) for k in range(10))
# 2^f = exp(f ln 2), |f| <= 1/2: Taylor to degree 7 (relative error below 1e-8)
_E = tuple(_F(math.log(2.0) ** k / math.factorial(k)) for k in range(8))


@njit(cache=True, inline="always", fastmath=True, error_model="numpy")
def _mn(a, b):
    return a if a < b else b  # a select; the builtin min's NaN handling keeps loops from vectorising


@njit(cache=True, inline="always", fastmath=True, error_model="numpy")
def _mx(a, b):
    return a if a > b else b


@njit(cache=True, inline="always", fastmath=True, error_model="numpy")
def _round(v):
    """The float32 integer nearest `v` (halves away from zero), in 32-bit lanes: int32 and back, no offset."""
    return _F(np.int32(v + (_HALF if v > _ZERO else -_HALF)))


@njit(cache=True, inline="always", fastmath=True, error_model="numpy")
def _atan2_rad(y, x):
    """``atan2(y, x)`` in radians, float32, without a branch (selects only)."""
    ax = abs(x)
    ay = abs(y)
    hi = _mx(ax, ay)
    lo = _mn(ax, ay)
    z = lo / _mx(hi, _TINY)
    big = z > _TAN_PI_8
    zr = (z - _ONE) / (z + _ONE) if big else z
    z2 = zr * zr
    p = _A[9]
    p = p * z2 + _A[8]
    p = p * z2 + _A[7]
    p = p * z2 + _A[6]
    p = p * z2 + _A[5]
    p = p * z2 + _A[4]
    p = p * z2 + _A[3]
    p = p * z2 + _A[2]
    p = p * z2 + _A[1]
    p = p * z2 + _A[0]
    r = zr * p + (_PI_4 if big else _ZERO)
    r = _PI_2 - r if ay > ax else r
    r = _PI - r if x < _ZERO else r
    return -r if y < _ZERO else r


@njit(cache=True, fastmath=True, error_model="numpy")
def _ln_into(x, out, ebuf, mbuf):
    """``out[j] = ln(x[j])`` for positive normal float32 `x`, through the bits (two vector loops)."""
    xi = x.view(np.int32)
    mi = mbuf.view(np.int32)
    for j in range(x.size):
        b = xi[j]
        ebuf[j] = ((b >> 23) & 0xFF) - 127
        mi[j] = (b & 0x7FFFFF) | 0x3F800000
    for j in range(x.size):
        m = mbuf[j]
        big = m > _SQRT2
        m = m * _HALF if big else m
        e = _F(ebuf[j]) + (_ONE if big else _ZERO)
        s = (m - _ONE) / (m + _ONE)
        s2 = s * s
        p = (((_L11 * s2 + _L9) * s2 + _L7) * s2 + _L5) * s2 + _L3
        out[j] = e * _LN2 + _TWO * s * (_ONE + s2 * p)


@njit(cache=True, inline="always", fastmath=True, error_model="numpy")
def _gain_db(az_deg, dep_deg, bore, kh, fbr, kv, tilt, sllu, slll, cap, gmax):
    """The element's gain toward azimuth `az_deg` and depression `dep_deg`, dBi (:mod:`.antenna`'s formulas).

    ``kh = 12 / phi_3dB^2``, ``kv = 12 / theta_3dB^2``; `cap` is the cap of a
    capped combination, 1e30 for the additive one.
    """
    phi = az_deg - bore
    phi = phi - _round(phi * _INV_360) * _360  # the nearest whole turn off: phi in [-180, 180]
    a_h = -_mn(kh * phi * phi, fbr)
    off = dep_deg - tilt
    a_v = _mx(-kv * off * off, sllu if off < _ZERO else slll)
    return gmax + _mx(a_v + a_h, -cap)


@njit(cache=True, inline="always", fastmath=True, error_model="numpy")
def _exp2_parts(v):
    """``2^v`` as ``(2^f, bits of 2^n)``, ``v = n + f``, ``|f| <= 1/2``, `v` clamped to the normal range.

    The product of the first and the second read as a float32 is ``2^v``
    (the caller stores the bits in an int32 array and reads a float32 view
    of it in a second loop, so that both loops vectorise).
    """
    v = _mn(_mx(v, _EXP_LO), _EXP_HI)
    n = _round(v)
    f = v - n
    q = _E[7]
    q = q * f + _E[6]
    q = q * f + _E[5]
    q = q * f + _E[4]
    q = q * f + _E[3]
    q = q * f + _E[2]
    q = q * f + _E[1]
    return q * f + _E[0], np.int32((n + _127) * _MANTISSA)  # (n + 127) << 23, in 32-bit lanes


#: Shifts the unrolled reduction into the central cluster takes (the zero shift and six neighbours).
_MAX_SHIFTS = 7
#: Candidate copies of one site the unrolled nearest-copy search takes (4 of 7 are kept for hex19's outer sites).
_MAX_COPIES = 4


@njit(cache=True, inline="always", error_model="numpy")
def _nearer(a, b, ox, oy, bd, bx, by):
    """``(e2, ox, oy)`` if the shift (ox, oy) brings (a, b) strictly nearer than `bd` (squared), else ``(bd, bx, by)``.

    ``e2 = (a - ox)^2 + (b - oy)^2`` in the float64 kernel's order, with no
    fast-math contraction: the first of equals stays.
    """
    ex = a - ox
    ey = b - oy
    e2 = ex * ex + ey * ey
    return (e2, ox, oy) if e2 < bd else (bd, bx, by)


@njit(cache=True, error_model="numpy")
def _into_cluster_row(px, y_m, shifts, qx, qy):
    """``qx[j], qy[j] = _into_central_cluster(px, y_m[j], shifts)`` for a whole row, vectorised over the points.

    `shifts` holds exactly ``_MAX_SHIFTS`` rows, the zero shift first (padded
    with zero shifts, which never win: the comparison is strict). Each pass
    takes one greedy step of :func:`._kernel._into_central_cluster` for every
    point, with its arithmetic and order of comparisons (no fast-math
    contraction), so that the reduced points are the float64 kernel's bit for
    bit; points already in the central cluster stay put, and the passes stop
    when none moves. The six shifts are scalars of one loop over the points,
    which reads and writes only `qx` and `qy`, so that it vectorises.
    """
    m = y_m.size
    for j in range(m):
        qx[j] = px
        qy[j] = y_m[j]
    x1, y1, x2, y2, x3, y3 = shifts[1, 0], shifts[1, 1], shifts[2, 0], shifts[2, 1], shifts[3, 0], shifts[3, 1]
    x4, y4, x5, y5, x6, y6 = shifts[4, 0], shifts[4, 1], shifts[5, 0], shifts[5, 1], shifts[6, 0], shifts[6, 1]
    moved = 1
    while moved:
        moved = 0
        for j in range(m):
            a = qx[j]
            b = qy[j]
            bd, bx, by = a * a + b * b, 0.0, 0.0
            bd, bx, by = _nearer(a, b, x1, y1, bd, bx, by)
            bd, bx, by = _nearer(a, b, x2, y2, bd, bx, by)
            bd, bx, by = _nearer(a, b, x3, y3, bd, bx, by)
            bd, bx, by = _nearer(a, b, x4, y4, bd, bx, by)
            bd, bx, by = _nearer(a, b, x5, y5, bd, bx, by)
            bd, bx, by = _nearer(a, b, x6, y6, bd, bx, by)
            moved += (bx != 0.0) | (by != 0.0)
            # x - 0.0 is x: a point that stays is unchanged, one that moves is moved as the kernel moves it
            qx[j] = a - bx
            qy[j] = b - by


@njit(cache=True, error_model="numpy")
def _nearest(qx, qy, sx, sy, copies, dxf, dyf):
    """The offsets from each point to the nearest copy of the site at (sx, sy), as float32 (dxf, dyf).

    `copies` holds the site's candidate shifts in order. The arithmetic and
    the order of the comparisons are the float64 kernel's (float64, no
    fast-math contraction), so that ties between copies resolve alike. Up to
    ``_MAX_COPIES`` candidates (padded with the first, which never wins
    again: the comparison is strict) the copies are scalars of one loop over
    the points, which writes two arrays, so that it vectorises; more take a
    loop a copy (the general case, for layouts without such pruning).
    """
    m = qx.size
    n = copies.shape[0]
    if n == 1:
        ox = copies[0, 0]
        oy = copies[0, 1]
        for j in range(m):
            dxf[j] = _F(qx[j] - sx - ox)
            dyf[j] = _F(qy[j] - sy - oy)
        return
    if n <= _MAX_COPIES:
        last = n - 1
        x0, y0 = copies[0, 0], copies[0, 1]
        x1, y1 = copies[1, 0], copies[1, 1]
        x2, y2 = copies[min(2, last), 0], copies[min(2, last), 1]
        x3, y3 = copies[min(3, last), 0], copies[min(3, last), 1]
        for j in range(m):
            a = qx[j] - sx
            b = qy[j] - sy
            ex = a - x0
            ey = b - y0
            bd, ox, oy = ex * ex + ey * ey, x0, y0
            bd, ox, oy = _nearer(a, b, x1, y1, bd, ox, oy)
            bd, ox, oy = _nearer(a, b, x2, y2, bd, ox, oy)
            bd, ox, oy = _nearer(a, b, x3, y3, bd, ox, oy)
            dxf[j] = _F(a - ox)  # the offset to the copy kept, as the float64 kernel computes it
            dyf[j] = _F(b - oy)
        return
    for j in range(m):
        a = qx[j] - sx
        b = qy[j] - sy
        ex = a - copies[0, 0]
        ey = b - copies[0, 1]
        bd, ox, oy = ex * ex + ey * ey, copies[0, 0], copies[0, 1]
        for k in range(1, n):
            bd, ox, oy = _nearer(a, b, copies[k, 0], copies[k, 1], bd, ox, oy)
        dxf[j] = _F(a - ox)
        dyf[j] = _F(b - oy)


# Columns of the fast kernel's cell table (float32).
_C_BORE, _C_BASE, _C_KH, _C_FBR, _C_KV, _C_TILT, _C_SLLU, _C_SLLL, _C_CAP, _C_GMAX, _C_TABLE = range(11)
_N_CELL_COLS = 11
# Columns of its group table (cells of one site at one height; float64), and the site's candidate copies.
_G_SITE, _G_FIRST, _G_STOP, _G_DZ, _G_A1, _G_B1, _G_A2, _G_B2, _G_SHADOW, _G_COPY0, _G_COPY1 = range(11)
_N_GROUP_COLS = 11


@njit(cache=True, fastmath=True, error_model="numpy")
def _row(i, x_m, y_m, ft, sinr_db, serving, rx_dbm, r):
    """Map row `i` into row `r` of the outputs (`ft`: :class:`FastTables`); each loop over the points is branch-free."""
    shifts, site_xy, copies, groups, cells, tables = ft.shifts, ft.site_xy, ft.copies, ft.groups, ft.cells, ft.tables
    sf_unit, shadow, noise_mw, load = ft.sf_unit, ft.shadow, ft.noise_mw, ft.load
    m = y_m.size
    n_table = tables.shape[1]
    scale = _F((n_table - 1) / 2.0)
    k_last = np.int32(n_table - 2)
    qx = np.empty(m)
    qy = np.empty(m)
    dx = np.empty(m, np.float32)
    dy = np.empty(m, np.float32)
    d2h = np.empty(m, np.float32)
    d2f = np.empty(m, np.float32)
    lnd = np.empty(m, np.float32)
    az = np.empty(m, np.float32)
    dep = np.empty(m, np.float32)
    base = np.empty(m, np.float32)
    af = np.ones(m, np.float32)
    ebuf = np.empty(m, np.int32)
    ef = ebuf.view(np.float32)
    kbuf = np.empty(m, np.int32)
    fbuf = np.empty(m, np.float32)
    best = np.zeros(m, np.float32)
    interf = np.zeros(m, np.float32)
    serv = np.zeros(m, np.int32)
    if shifts.shape[0] == 1:
        qx[:] = x_m[i]
        qy[:] = y_m
    else:
        _into_cluster_row(x_m[i], y_m, shifts, qx, qy)
    for g in range(groups.shape[0]):
        s = np.int64(groups[g, _G_SITE])
        dz = groups[g, _G_DZ]
        dzf = _F(dz)
        k0 = np.int64(groups[g, _G_COPY0])
        k1 = np.int64(groups[g, _G_COPY1])
        _nearest(qx, qy, site_xy[s, 0], site_xy[s, 1], copies[k0:k1], dx, dy)
        for j in range(m):
            h2 = dx[j] * dx[j] + dy[j] * dy[j]
            d2h[j] = h2
            d2f[j] = h2 + dzf * dzf
        _ln_into(d2f, lnd, ebuf, fbuf)
        a1 = _F(groups[g, _G_A1])
        b1 = _F(groups[g, _G_B1]) * _INV_2LN10
        a2 = _F(groups[g, _G_A2])
        b2 = _F(groups[g, _G_B2]) * _INV_2LN10
        for j in range(m):
            ln2 = lnd[j]
            base[j] = -_mx(a1 + b1 * ln2, a2 + b2 * ln2)
            d2d = math.sqrt(d2h[j])
            az[j] = _atan2_rad(dy[j], dx[j]) * _DEG
            dep[j] = _atan2_rad(-dzf, d2d) * _DEG
        if shadow:
            std = _F(groups[g, _G_SHADOW])
            for j in range(m):
                base[j] -= std * sf_unit[s, i, j]
        last_table = -1
        for c in range(np.int64(groups[g, _G_FIRST]), np.int64(groups[g, _G_STOP])):
            t = int(cells[c, _C_TABLE])
            if t >= 0 and t != last_table:
                last_table = t
                tab = tables[t]
                # The index and weight in a vector loop; the table's reads alone in a scalar one (the
                # compiler's cost model declines gathers here, and would keep the whole loop scalar).
                for j in range(m):
                    u = (dzf / _F(math.sqrt(d2f[j])) + _ONE) * scale  # cos(theta) on the table's grid
                    kk = _mn(np.int32(u), k_last)
                    kbuf[j] = kk
                    af[j] = u - _F(kk)
                for j in range(m):
                    kk = kbuf[j]
                    lo = tab[kk]
                    af[j] = lo + af[j] * (tab[kk + 1] - lo)
            bore = cells[c, _C_BORE]
            cbase = cells[c, _C_BASE]
            kh = cells[c, _C_KH]
            fbr = cells[c, _C_FBR]
            kv = cells[c, _C_KV]
            tilt = cells[c, _C_TILT]
            sllu = cells[c, _C_SLLU]
            slll = cells[c, _C_SLLL]
            cap = cells[c, _C_CAP]
            gmax = cells[c, _C_GMAX]
            ci = np.int32(c)
            for j in range(m):
                gain = _gain_db(az[j], dep[j], bore, kh, fbr, kv, tilt, sllu, slll, cap, gmax)
                # 2^v by the bits: 2^n from the exponent field, 2^f from a polynomial
                frac, bits = _exp2_parts((cbase + gain + base[j]) * _LOG2_10_OVER_10)
                fbuf[j] = frac * af[j]
                ebuf[j] = bits
            for j in range(m):
                pj = fbuf[j] * ef[j]
                b = best[j]
                interf[j] += _mn(pj, b)
                serv[j] = ci if pj > b else serv[j]
                best[j] = _mx(pj, b)
    for j in range(m):
        d2f[j] = _F(np.float64(best[j]) / (load * np.float64(interf[j]) + noise_mw))
    _ln_into(d2f, lnd, ebuf, fbuf)
    _ln_into(best, base, ebuf, fbuf)
    for j in range(m):
        sinr_db[r, j] = _DB_PER_NEPER * lnd[j]
        serving[r, j] = serv[j]
        rx_dbm[r, j] = _DB_PER_NEPER * base[j]


@njit(cache=True, parallel=True)
def fast_rows(x_m, y_m, rows, ft, sinr_db, serving, rx_dbm):
    """Rows ``rows[0]:rows[1]`` of the map into the outputs (row 0 = map row ``rows[2]``), rows in parallel.

    `ft` is the map's :class:`FastTables` (:func:`plan`).
    """
    for i in prange(rows[0], rows[1]):
        _row(i, x_m, y_m, ft, sinr_db, serving, rx_dbm, i - rows[2])


def _candidate_copies(site_xy: np.ndarray, shifts: np.ndarray) -> list[list[int]]:
    """For each site, the shifts whose copy can be the site's nearest to a point of the central cluster.

    A point brought into the central cluster lies in the Voronoi cell of
    the zero shift among the cluster shifts (the hexagon whose corners are
    the circumcentres of 0 and two neighbouring shifts). A copy is dropped
    only when another copy is nearer over the whole hexagon (a linear test,
    so its corners decide): an earlier copy at least as near (the kernels
    keep the first of equals), a later one nearer by a margin. The nearest
    copy of every point is therefore among those kept.
    """
    if shifts.shape[0] == 1:
        return [[0] for _ in range(site_xy.shape[0])]
    nb = shifts[1:]
    nb = nb[np.argsort(np.arctan2(nb[:, 1], nb[:, 0]))]
    corners = [
        np.linalg.solve(2.0 * np.array([a, b]), np.array([a @ a, b @ b]))
        for a, b in zip(nb, np.roll(nb, -1, axis=0), strict=True)
    ]
    scale = float(np.max(np.abs(shifts))) ** 2
    copies = site_xy[:, None, :] + shifts[None, :, :]  # (site, copy, 2)
    d2 = ((np.array(corners)[None, :, None, :] - copies[:, None, :, :]) ** 2).sum(axis=3)  # (site, corner, copy)
    k = np.arange(shifts.shape[0])
    # An earlier copy wins ties (the kernels compare with <); a later one must be nearer by the margin.
    margin = np.where(k[None, :] < k[:, None], -1e-9, 1e-9) * scale  # (copy k, rival j)
    beaten = np.all(d2[:, :, :, None] - d2[:, :, None, :] > margin[None, None], axis=1)  # (site, k, j)
    beaten[:, k, k] = False
    return [[int(c) for c in np.flatnonzero(~beaten[s].any(axis=1))] for s in range(site_xy.shape[0])]


def column_table_size(elements: int, spacing_wavelengths: float) -> int:
    """Entries of the column's table: linear interpolation within ``COLUMN_TABLE_ERROR`` times the peak ``M``.

    The interpolation error is at most ``h^2 / 8`` times the largest
    curvature of the factor in ``cos(theta)``, that of its peak,
    ``(pi d)^2 2 M (M^2 - 1) / 3``; `h` is the table's step.
    """
    m = max(int(elements), 2)
    curvature_per_peak = (math.pi * spacing_wavelengths) ** 2 * 2 * (m * m - 1) / 3
    h = math.sqrt(8.0 * COLUMN_TABLE_ERROR / curvature_per_peak)
    return int(min(max(2 ** math.ceil(math.log2(2.0 / h + 1.0)), 4096), 1 << 22))


def column_table(elements: int, spacing_wavelengths: float, cos_steer: float, size: int | None = None):
    """The column's linear array factor at ``cos(theta)`` = ``linspace(-1, 1, size)``, float32.

    Filled from the kernel's own formula (:func:`.antenna._column_factor`)
    and read with linear interpolation; the size by default from
    :func:`column_table_size`, so that the error is below
    ``COLUMN_TABLE_ERROR`` times the peak, that is below ``1e-4`` dB wherever
    the factor is within 30 dB of its peak (tests/test_fast_radio.py checks
    both against the weighted sum of TR 38.901 section 7.3).
    """
    if size is None:
        size = column_table_size(elements, spacing_wavelengths)
    out = np.empty(size, dtype=np.float32)
    _fill_column(np.linspace(-1.0, 1.0, size), int(elements), float(spacing_wavelengths), float(cos_steer), out)
    return out


@njit(cache=True)
def _fill_column(cos_theta, elements, spacing_wavelengths, cos_steer, out):
    for k in range(cos_theta.size):
        out[k] = antenna._column_factor(cos_theta[k], elements, spacing_wavelengths, cos_steer)


def _lines(pathloss_code: int, h_ue: float, h_bs: float, fc: float) -> tuple[float, float, float, float] | None:
    """``(a1, b1, a2, b2)`` with LOS path loss ``max(a1 + b1 L, a2 + b2 L)``, ``L = log10(d3D)``; None if not so.

    Read off :func:`.pathloss.pathloss_db` at distances far below and far
    above any kink, then checked at distances between.
    """

    def pl(d):
        return pathloss.pathloss_db(pathloss_code, True, d, d, h_ue, h_bs, fc)

    b1 = pl(1e-2) - pl(1e-3)
    a1 = pl(1e-3) + 3.0 * b1
    b2 = pl(1e8) - pl(1e7)
    a2 = pl(1e7) - 7.0 * b2
    for d in np.geomspace(1.0, 1e6, 61):
        lg = math.log10(d)
        if abs(max(a1 + b1 * lg, a2 + b2 * lg) - pl(float(d))) > 1e-9:
            return None
    return a1, b1, a2, b2


class FastTables(NamedTuple):
    """The fast kernel's inputs besides the grid, passed to it as one argument (see :func:`plan`)."""

    shifts: (
        np.ndarray
    )  # the wrap-around shifts, the zero shift first, padded with zero shifts to _MAX_SHIFTS (or the one zero shift)
    site_xy: np.ndarray
    copies: np.ndarray  # the candidate shifts of each site in turn (groups hold their ranges)
    groups: np.ndarray
    cells: np.ndarray
    tables: np.ndarray
    sf_unit: np.ndarray
    shadow: bool
    noise_mw: float
    load: float


def plan(params: MapParams, radio: RadioTables) -> FastTables | None:
    """The fast kernel's tables for a map, or None when the scenario needs the float64 kernel.

    `params` and `radio` are the map's :class:`._kernel.MapParams` and
    :class:`._kernel.RadioTables`.
    """
    site_xy, site_first, cell_f, shifts = radio.site_xy, radio.site_first, radio.cell_f, radio.shifts
    h_ue = params.altitude_m
    code = params.pathloss_code
    if params.los_mode != LOS_MODES["always"] or np.any(cell_f[:, 1] != 0.0):
        return None
    if h_ue <= pathloss.SCENARIOS_BY_CODE[code].aerial_from_m:
        return None  # the terrestrial formulas depend on the 2-D distance and a breakpoint
    std = 0.0
    if params.shadow_fading:
        std = params.shadow_std_db if params.shadow_std_db >= 0 else pathloss.shadow_std_db(code, True, h_ue)
    if shifts.shape[0] > _MAX_SHIFTS:
        return None  # the reduction into the central cluster is unrolled for the six neighbours of hex19's cluster
    cand = _candidate_copies(site_xy, shifts)
    first_copy = np.cumsum([0] + [len(k) for k in cand])
    copies = np.array([shifts[k] for s in range(site_xy.shape[0]) for k in cand[s]]).reshape(-1, 2)
    groups = []
    lines_at: dict[float, tuple | None] = {}
    for s in range(site_xy.shape[0]):
        c = int(site_first[s])
        while c < site_first[s + 1]:
            h_bs = float(cell_f[c, 4])
            stop = c
            while stop < site_first[s + 1] and cell_f[stop, 4] == h_bs:
                stop += 1
            if h_bs not in lines_at:
                lines_at[h_bs] = _lines(code, h_ue, h_bs, params.frequency_ghz)
            lines = lines_at[h_bs]
            if lines is None:
                return None
            groups.append((s, c, stop, h_ue - h_bs, *lines, std, first_copy[s], first_copy[s] + len(cand[s])))
            c = stop
    model = params.antenna_model
    column = model == antenna.COLUMN
    table_of: dict[int, int] = {}
    tables: list[np.ndarray] = []
    cells = np.zeros((cell_f.shape[0], _N_CELL_COLS))
    for c in range(cell_f.shape[0]):
        row = cells[c]
        row[_C_BORE] = cell_f[c, 0]
        row[_C_BASE] = cell_f[c, 3] + params.ue_gain_dbi
        if model == antenna.ISOTROPIC:
            row[[_C_KH, _C_FBR, _C_KV, _C_SLLU, _C_SLLL, _C_GMAX]] = 0.0
            row[_C_CAP] = 1e30
            row[_C_TABLE] = -1
            continue
        pat = antenna.decode_pattern(radio.patterns[radio.cell_pattern[c]])
        row[_C_KH] = 12.0 / pat.phi_3db_deg**2
        row[_C_FBR] = pat.fbr_db
        row[_C_KV] = 12.0 / pat.theta_3db_deg**2
        row[_C_TILT] = pat.tilt_deg
        row[_C_SLLU] = pat.sll_upper_db
        row[_C_SLLL] = pat.sll_lower_db
        row[_C_CAP] = pat.cap_db if pat.capped else 1e30
        row[_C_GMAX] = pat.g_max_dbi
        if column:
            k = int(radio.cell_pattern[c])
            if k not in table_of:
                table_of[k] = len(tables)
                tables.append(column_table(params.elements, params.spacing_wavelengths, float(cell_f[c, 5])))
            row[_C_TABLE] = table_of[k]
        else:
            row[_C_TABLE] = -1
    table_arr = np.stack(tables) if tables else np.zeros((1, 2), dtype=np.float32)
    padded = np.zeros((_MAX_SHIFTS if shifts.shape[0] > 1 else 1, 2))
    padded[: shifts.shape[0]] = shifts
    return FastTables(
        padded,
        np.ascontiguousarray(site_xy, dtype=float),
        copies,
        np.array(groups, dtype=float).reshape(-1, _N_GROUP_COLS),
        cells.astype(np.float32),
        table_arr,
        radio.sf_unit if params.shadow_fading else np.zeros((1, 1, 1), dtype=np.float32),
        bool(params.shadow_fading),
        float(params.noise_mw),
        float(params.load),
    )
