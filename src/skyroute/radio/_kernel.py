"""The compiled SINR map: every grid point against every cell, rows in parallel."""

from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit, prange

from . import antenna, pathloss
from .shadowing import uniform_draw

#: LOS modes by name, as the scenario schema and the kernel share them.
LOS_MODES = {"always": 0, "probabilistic": 1}
LOS_PROBABILISTIC = LOS_MODES["probabilistic"]


class MapParams(NamedTuple):
    """The scalars of one SINR map, passed to the kernel as one record.

    Built by keyword (:func:`skyroute.radio.radiomap.compute`), so that two
    floats cannot trade places unnoticed. Units in the names; codes as in
    :mod:`.pathloss` (`scenario`), :mod:`.antenna` (`antenna_model`) and
    `LOS_MODES` (`los_mode`). The element's :class:`.antenna.Pattern` travels
    beside it (a record nested in a record does not survive Numba's parallel loops).
    """

    bs_height_m: float
    ue_height_m: float
    frequency_ghz: float
    tx_power_dbm: float
    ue_gain_dbi: float
    noise_mw: float
    load: float
    scenario: int
    los_mode: int
    seed: int
    shadow_fading: bool
    antenna_model: int
    elements: int
    spacing_wavelengths: float
    electrical_tilt_deg: float
    mechanical_tilt_deg: float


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


@njit(cache=True, parallel=True)
def sinr_rows(x_m, y_m, rows, sites, shifts, boresights_deg, sf_unit, params, pattern, sinr_db, serving, rx_dbm):
    """Fill rows ``rows[0]:rows[1]`` (along i) of the output maps.

    For each point and site the copy of the site nearest the point is used
    (`shifts` holds the wrap-around shifts, the zero shift first), after the
    point itself is brought into the central cluster. `params` is a `MapParams`,
    `pattern` the element's :class:`.antenna.Pattern`.
    Received power of cell ``3 s + k``: ``P = P_tx + G_BS + G_UE - PL (- SF)``;
    the strongest cell serves, and
    ``SINR = P_serv / (load sum_{j != serv} P_j + N)``.
    """
    h_bs = params.bs_height_m
    h_ue = params.ue_height_m
    etilt_deg = params.electrical_tilt_deg
    mtilt_deg = params.mechanical_tilt_deg
    ant_model = params.antenna_model
    elements = params.elements
    spacing = params.spacing_wavelengths
    n_sites = sites.shape[0]
    cos_steer = math.cos(math.radians(90.0 + etilt_deg))
    n_shifts = shifts.shape[0]
    dz = h_ue - h_bs
    for i in prange(rows[0], rows[1]):
        for j in range(y_m.size):
            px, py = _into_central_cluster(x_m[i], y_m[j], shifts)
            total = 0.0
            best = -1.0
            best_cell = -1
            for s in range(n_sites):
                dx = px - sites[s, 0]
                dy = py - sites[s, 1]
                d2 = dx * dx + dy * dy
                for k in range(1, n_shifts):
                    ex = px - sites[s, 0] - shifts[k, 0]
                    ey = py - sites[s, 1] - shifts[k, 1]
                    e2 = ex * ex + ey * ey
                    if e2 < d2:
                        dx, dy, d2 = ex, ey, e2
                d2d = math.sqrt(d2)
                d3d = math.sqrt(d2 + dz * dz)
                los = True
                if params.los_mode == LOS_PROBABILISTIC:
                    los = uniform_draw(params.seed, s, i, j) < pathloss.los_probability(params.scenario, d2d, h_ue)
                loss = pathloss.pathloss_db(params.scenario, los, d2d, d3d, h_ue, h_bs, params.frequency_ghz)
                if params.shadow_fading:
                    loss += pathloss.shadow_std_db(params.scenario, los, h_ue) * sf_unit[s, i, j]
                cos_theta = min(1.0, max(-1.0, dz / d3d))
                theta = math.degrees(math.acos(cos_theta))
                azimuth = math.degrees(math.atan2(dy, dx))
                a_v, factor = antenna.vertical_parts(ant_model, pattern, theta, cos_theta, elements, spacing, cos_steer)
                base_db = params.tx_power_dbm + params.ue_gain_dbi - loss
                for sector in range(3):
                    phi = azimuth - boresights_deg[sector]
                    while phi > 180.0:
                        phi -= 360.0
                    while phi < -180.0:
                        phi += 360.0
                    if mtilt_deg != 0.0:
                        th, ph = antenna.to_antenna_frame(theta, phi, mtilt_deg)
                        p = math.exp(
                            (base_db + antenna.gain_dbi(ant_model, pattern, th, ph, elements, spacing, etilt_deg))
                            * _DB_TO_LN
                        )
                    else:
                        p = math.exp((base_db + antenna.pattern_dbi(ant_model, pattern, a_v, phi)) * _DB_TO_LN) * factor
                    total += p
                    if p > best:
                        best = p
                        best_cell = 3 * s + sector
            sinr_db[i, j] = 10.0 * math.log10(best / (params.load * (total - best) + params.noise_mw))
            serving[i, j] = best_cell
            rx_dbm[i, j] = 10.0 * math.log10(best)
