"""The compiled SINR map: every grid point against every cell, rows in parallel."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from . import antenna, pathloss
from ._renamed import warn_renamed
from .buildings import segment_blocked
from .shadowing import uniform_draw

#: LOS modes by name, as the scenario schema and the kernel share them.
LOS_MODES = {"always": 0, "probabilistic": 1, "buildings": 2}
LOS_PROBABILISTIC = LOS_MODES["probabilistic"]
LOS_BUILDINGS = LOS_MODES["buildings"]


class MapParams(NamedTuple):
    """The scalars of one SINR map, passed to the kernel as one record.

    Built by keyword (:func:`skyroute.radio.radiomap.prepare`), so that two
    floats cannot trade places unnoticed. Units in the names; codes as in
    :mod:`.pathloss` (`pathloss_code`), :mod:`.antenna` (`antenna_model`)
    and `LOS_MODES` (`los_mode`); `altitude_m` is the UAV's; `nlos_floor` and
    `min_distance_m` are the path-loss options of the scenario's propagation. What differs
    from cell to cell (position, height, boresight, tilts, power, pattern)
    travels in :class:`RadioTables`. The old attribute names ``scenario``
    and ``ue_height_m`` still read, with a warning.
    """

    altitude_m: float
    frequency_ghz: float
    ue_gain_dbi: float
    noise_mw: float
    load: float
    pathloss_code: int
    los_mode: int
    seed: int
    shadow_fading: bool
    antenna_model: int
    elements: int
    spacing_wavelengths: float
    ray_z_scale: float = 1.0  # 0.001 reproduces the SNARM code's heights in km against buildings in m
    shadow_std_db: float = -1.0  # the stated standard deviation of shadow fading, dB; negative: TR 36.777's
    nlos_floor: bool = False  # an NLOS link's path loss at least the LOS formula's (propagation.nlos_floor = "los")
    min_distance_m: float = 0.0  # the path loss's 3-D distance at least this (propagation.min_distance_m)

    @property
    def scenario(self) -> int:
        """Deprecated name of `pathloss_code`."""
        warn_renamed("MapParams.scenario", "MapParams.pathloss_code")
        return self.pathloss_code

    @property
    def ue_height_m(self) -> float:
        """Deprecated name of `altitude_m`."""
        warn_renamed("MapParams.ue_height_m", "MapParams.altitude_m")
        return self.altitude_m


class RadioTables(NamedTuple):
    """The arrays of one SINR map, passed to the kernels as one argument (as :class:`MapParams` the scalars).

    Sites are `site_xy` (metres) with their cells ``site_first[s]:site_first[s + 1]``;
    ``cell_f``, ``cell_pattern`` and ``patterns`` are
    :meth:`.sites.Cells.kernel_tables` (each row of ``patterns`` written by
    :func:`.antenna.encode_pattern`); `shifts` the wrap-around shifts, the
    zero shift first (:func:`.layout.wrap_shifts`); `sf_unit` the unit
    shadow fields, one a site (``(1, 1, 1)`` without shadow fading); the
    last six the LOS test's :attr:`.buildings.Buildings.tables`, field for
    field, so that the bundle is itself one for
    :func:`.buildings.segment_blocked` (a tuple nested in a tuple does not
    reach a parallel loop).
    """

    site_xy: np.ndarray
    site_first: np.ndarray
    cell_f: np.ndarray
    cell_pattern: np.ndarray
    patterns: np.ndarray
    shifts: np.ndarray
    sf_unit: np.ndarray
    boxes: np.ndarray
    poly_xy: np.ndarray
    poly_start: np.ndarray
    poly_h: np.ndarray
    grid: np.ndarray
    grid_items: np.ndarray


_DB_TO_LN = math.log(10.0) / 10.0


@njit(cache=True)
def _into_central_cluster(px, py, shifts):
    """The point equivalent to (px, py) nearest the central cluster.

    With wrap-around the network repeats with the cluster shifts; a point far
    outside the 19 sites is first moved by whole shifts until the unshifted
    cluster is its nearest copy, so that the nearest copy of every site is
    among the seven (greedy reduction, exact for this hexagonal lattice).
    """
    while True:
        best = 0
        best_d2 = px * px + py * py
        for k in range(1, shifts.shape[0]):
            ex = px - shifts[k, 0]
            ey = py - shifts[k, 1]
            e2 = ex * ex + ey * ey
            if e2 < best_d2:
                best, best_d2 = k, e2
        if best == 0:
            return px, py
        px -= shifts[best, 0]
        py -= shifts[best, 1]


@njit(cache=True, inline="always")
def cell_powers(i, j, x_m, y_m, tables, params, p_mw, los_out):
    """The mean received power of every cell at map point (i, j), mW, into `p_mw`, and each cell's LOS into `los_out`.

    `tables` is a :class:`RadioTables`, `params` a :class:`MapParams`.
    Cell c has ``cell_f[c]`` = (boresight counterclockwise from x, mechanical
    tilt, electrical tilt, transmit power dBm, height m, ``cos(90 + electrical
    tilt)`` for the column's steering) and the pattern row
    ``patterns[cell_pattern[c]]`` (an :class:`.antenna.Pattern`; cells with
    one index share their electrical tilt too). For each
    point and site the copy of the site nearest the point is used (`shifts`
    holds the wrap-around shifts, the zero shift first), after the point
    itself is brought into the central cluster. LOS is drawn once a site
    (``probabilistic``), or tested against the `buildings` boxes once a site
    and antenna height (``buildings``; the ray's heights times
    ``params.ray_z_scale``). Received power of cell c:
    ``P = P_tx + G_BS + G_UE - PL (- SF)``.
    """
    site_xy, site_first, cell_f, cell_pattern = tables.site_xy, tables.site_first, tables.cell_f, tables.cell_pattern
    patterns, shifts, sf_unit = tables.patterns, tables.shifts, tables.sf_unit
    h_ue = params.altitude_m
    code = params.pathloss_code
    ant_model = params.antenna_model
    elements = params.elements
    spacing = params.spacing_wavelengths
    n_shifts = shifts.shape[0]
    px, py = _into_central_cluster(x_m[i], y_m[j], shifts)
    pattern = antenna.decode_pattern(patterns[0])  # a namedtuple made outside the parallel loop does not reach it
    for s in range(site_xy.shape[0]):
        dx = px - site_xy[s, 0]
        dy = py - site_xy[s, 1]
        d2 = dx * dx + dy * dy
        for k in range(1, n_shifts):
            ex = px - site_xy[s, 0] - shifts[k, 0]
            ey = py - site_xy[s, 1] - shifts[k, 1]
            e2 = ex * ex + ey * ey
            if e2 < d2:
                dx, dy, d2 = ex, ey, e2
        d2d = math.sqrt(d2)
        los = True
        if params.los_mode == LOS_PROBABILISTIC:
            los = uniform_draw(params.seed, s, i, j) < pathloss.los_probability(code, d2d, h_ue)
        azimuth = math.degrees(math.atan2(dy, dx))
        # What depends on the cell's height, and on its pattern, is reused while the next cell shares it.
        h_bs = -1.0
        last_pattern = -1
        loss = d3d = theta = cos_theta = a_v = factor = 0.0
        for c in range(site_first[s], site_first[s + 1]):
            if cell_f[c, 4] != h_bs:
                h_bs = cell_f[c, 4]
                if params.los_mode == LOS_BUILDINGS:
                    zs = params.ray_z_scale
                    los = not segment_blocked(
                        tables, site_xy[s, 0], site_xy[s, 1], h_bs * zs, x_m[i], y_m[j], h_ue * zs
                    )
                dz = h_ue - h_bs
                d3d = math.sqrt(d2 + dz * dz)
                loss = pathloss.link_loss_db(
                    code, los, d2d, d3d, h_ue, h_bs, params.frequency_ghz, params.nlos_floor, params.min_distance_m
                )
                if params.shadow_fading:
                    sd = params.shadow_std_db if params.shadow_std_db >= 0 else pathloss.shadow_std_db(code, los, h_ue)
                    loss += sd * sf_unit[s, i, j]
                cos_theta = min(1.0, max(-1.0, dz / d3d))
                theta = math.degrees(math.acos(cos_theta))
                last_pattern = -1
            mtilt_deg = cell_f[c, 1]
            etilt_deg = cell_f[c, 2]
            if cell_pattern[c] != last_pattern:
                last_pattern = cell_pattern[c]
                pattern = antenna.decode_pattern(patterns[last_pattern])
                a_v, factor = antenna.vertical_parts(
                    ant_model, pattern, theta, cos_theta, elements, spacing, cell_f[c, 5]
                )
            base_db = cell_f[c, 3] + params.ue_gain_dbi - loss
            phi = azimuth - cell_f[c, 0]
            while phi > 180.0:
                phi -= 360.0
            while phi < -180.0:
                phi += 360.0
            if mtilt_deg != 0.0:
                th, ph = antenna.to_antenna_frame(theta, phi, mtilt_deg)
                p_mw[c] = math.exp(
                    (base_db + antenna.gain_dbi(ant_model, pattern, th, ph, elements, spacing, etilt_deg)) * _DB_TO_LN
                )
            else:
                p_mw[c] = math.exp((base_db + antenna.pattern_dbi(ant_model, pattern, a_v, phi)) * _DB_TO_LN) * factor
            los_out[c] = los


@njit(cache=True, parallel=True)
def sinr_rows(x_m, y_m, rows, tables, params, sinr_db, serving, rx_dbm):
    """Fill rows ``rows[0]:rows[1]`` (along i) of the map into the outputs, whose row 0 is map row ``rows[2]``.

    Each cell's power comes from `cell_powers`; the strongest cell serves, and
    ``SINR = P_serv / (load sum_{j != serv} P_j + N)``.
    """
    n_cells = tables.cell_f.shape[0]
    for i in prange(rows[0], rows[1]):
        p_mw = np.empty(n_cells)
        los = np.empty(n_cells, dtype=np.bool_)
        for j in range(y_m.size):
            cell_powers(i, j, x_m, y_m, tables, params, p_mw, los)
            total = 0.0
            best = -1.0
            best_cell = -1
            for c in range(n_cells):
                total += p_mw[c]
                if p_mw[c] > best:
                    best = p_mw[c]
                    best_cell = c
            sinr_db[i - rows[2], j] = 10.0 * math.log10(best / (params.load * (total - best) + params.noise_mw))
            serving[i - rows[2], j] = best_cell
            rx_dbm[i - rows[2], j] = 10.0 * math.log10(best)


@njit(cache=True)
def powers_at(points, x_m, y_m, tables, params):
    """Mean received powers (mW) and LOS of every cell at the map points ``points[k] = (i, j)``: (K, C) each."""
    n_cells = tables.cell_f.shape[0]
    p_mw = np.empty((points.shape[0], n_cells))
    los = np.empty((points.shape[0], n_cells), dtype=np.bool_)
    for k in range(points.shape[0]):
        cell_powers(points[k, 0], points[k, 1], x_m, y_m, tables, params, p_mw[k], los[k])
    return p_mw, los
