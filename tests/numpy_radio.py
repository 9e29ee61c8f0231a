"""A straightforward NumPy implementation of the SINR map, for comparison.

Vectorised over points x cells, one chunk of points at a time, with the
formulas typed in again from TR 36.777 Annex B (UMa-AV, LOS) and TR 38.901
Table 7.3-1 and section 7.3 (element and vertical column), and the SKYMAP
benchmark's vertical-only pattern. It covers the
paper's configuration only (no shadowing, no mechanical tilt) and serves as
the benchmark's baseline and the tests' independent oracle.
"""

from __future__ import annotations

import math

import numpy as np


def sites_and_shifts(isd_m: float, wrap_around: bool):
    ring = [(0.0, 0.0)]
    for k in range(6):
        a = math.radians(30 + 60 * k)
        ring.append((isd_m * math.cos(a), isd_m * math.sin(a)))
    for k in range(6):
        a = math.radians(30 + 60 * k)
        ring.append((2 * isd_m * math.cos(a), 2 * isd_m * math.sin(a)))
        b = math.radians(60 * k + 60)
        ring.append((math.sqrt(3) * isd_m * math.cos(b), math.sqrt(3) * isd_m * math.sin(b)))
    shifts = [(0.0, 0.0)]
    if wrap_around:
        r3 = math.sqrt(3) * isd_m
        shifts += [
            (-r3, -4 * isd_m),
            (r3, 4 * isd_m),
            (-1.5 * r3, 3.5 * isd_m),
            (1.5 * r3, -3.5 * isd_m),
            (-2.5 * r3, -0.5 * isd_m),
            (2.5 * r3, 0.5 * isd_m),
        ]
    return np.array(ring), np.array(shifts)


def sinr_map_numpy(scenario, altitude_m=None, chunk_points=20_000):
    """SINR (dB) and serving cell of the paper-style scenario, with NumPy."""
    net, car, ant, ue, prop, area = (
        scenario.network,
        scenario.carrier,
        scenario.antenna,
        scenario.ue,
        scenario.propagation,
        scenario.area,
    )
    assert prop.pathloss_model == "UMa-AV" and prop.los == "always" and not prop.shadow_fading
    assert ant.mechanical_tilt_deg == 0
    assert ant.model in ("38.901-element", "38.901-column", "3gpp-extended", "vertical-omni")
    h = ue.altitudes_m[0] if altitude_m is None else altitude_m
    n, m = area.cells
    x = area.origin_m[0] + (np.arange(n) + 0.5) * area.resolution_m
    y = area.origin_m[1] + (np.arange(m) + 0.5) * area.resolution_m
    px, py = (a.ravel() for a in np.meshgrid(x, y, indexing="ij"))
    sites, shifts = sites_and_shifts(net.isd_m, net.wrap_around)
    copies = sites[:, None, :] + shifts[None, :, :]  # (S, K, 2)
    bores = np.array(net.sector_boresights_deg)
    noise_mw = 10 ** ((-174 + 10 * np.log10(car.bandwidth_mhz * 1e6) + ue.noise_figure_db) / 10)
    dz = h - net.bs_height_m
    sinr = np.empty(px.size)
    serving = np.empty(px.size, dtype=np.int64)
    for a in range(0, px.size, chunk_points):
        qx, qy = px[a : a + chunk_points].copy(), py[a : a + chunk_points].copy()
        # Move each point by whole cluster shifts until the central cluster is its nearest copy.
        while True:
            d = (qx[:, None] - shifts[None, :, 0]) ** 2 + (qy[:, None] - shifts[None, :, 1]) ** 2
            k = np.argmin(d, axis=1)
            if not k.any():
                break
            qx -= shifts[k, 0]
            qy -= shifts[k, 1]
        dx = qx[:, None, None] - copies[None, :, :, 0]
        dy = qy[:, None, None] - copies[None, :, :, 1]
        nearest = np.argmin(dx * dx + dy * dy, axis=2)  # (P, S)
        dx = np.take_along_axis(dx, nearest[..., None], axis=2)[..., 0]
        dy = np.take_along_axis(dy, nearest[..., None], axis=2)[..., 0]
        d3 = np.sqrt(dx * dx + dy * dy + dz * dz)
        pl = 28.0 + 22.0 * np.log10(d3) + 20.0 * np.log10(car.frequency_ghz)
        theta = np.degrees(np.arccos(dz / d3))
        az = np.degrees(np.arctan2(dy, dx))
        phi = (az[:, :, None] - bores[None, None, :] + 180.0) % 360.0 - 180.0  # (P, S, 3)
        if ant.model == "3gpp-extended":
            # Gunnarsson et al.: depression angle delta below the horizon, the two cuts added, no cap.
            delta = (theta - 90.0)[:, :, None]
            off = delta - ant.electrical_tilt_deg
            sll = np.where(off < 0, ant.sll_upper_db, ant.sll_lower_db)
            a_v = np.maximum(-12 * (off / ant.theta_3db_deg) ** 2, sll)
            a_h = -np.minimum(12 * (phi / ant.phi_3db_deg) ** 2, ant.fbr_db)
            g = ant.g_max_dbi + a_h + a_v
            if ant.combine == "capped":
                g = ant.g_max_dbi - np.minimum(-(a_v + a_h), ant.cap_db)
        elif ant.model == "vertical-omni":
            # SKYMAP (2025) code: 8 - min(12 ((theta - 90 - tilt) / 65)^2, 30) dBi, the same in every azimuth.
            g = np.broadcast_to(
                (8.0 - np.minimum(12 * ((theta - 90.0 - ant.electrical_tilt_deg) / 65.0) ** 2, 30.0))[:, :, None],
                phi.shape,
            )
        else:
            a_v = -np.minimum(12 * ((theta - 90) / 65) ** 2, 30)[:, :, None]
            a_h = -np.minimum(12 * (phi / 65) ** 2, 30)
            g = 8.0 - np.minimum(-(a_v + a_h), 30)
        if ant.model == "38.901-column":
            k = np.arange(ant.elements)
            w = np.exp(-2j * np.pi * k * ant.spacing_wavelengths * np.cos(np.radians(90 + ant.electrical_tilt_deg)))
            w /= np.sqrt(ant.elements)
            resp = np.exp(
                2j * np.pi * k[None, None, :] * ant.spacing_wavelengths * np.cos(np.radians(theta))[..., None]
            )
            af = np.abs((resp * w).sum(axis=2)) ** 2
            g = g + 10 * np.log10(np.maximum(af, 1e-30))[:, :, None]
        p = 10 ** ((net.tx_power_dbm + g + ue.antenna_gain_dbi - pl[:, :, None]) / 10)
        p = p.reshape(p.shape[0], -1)
        best = p.argmax(axis=1)
        ps = p[np.arange(p.shape[0]), best]
        sinr[a : a + chunk_points] = 10 * np.log10(ps / (prop.interference_load * (p.sum(axis=1) - ps) + noise_mw))
        serving[a : a + chunk_points] = best
    return sinr.reshape(n, m), serving.reshape(n, m)
