"""Receiver noise power."""

from __future__ import annotations

import math

from .constants import THERMAL_NOISE_DBM_PER_HZ


def noise_power_dbm(bandwidth_mhz: float, noise_figure_db: float) -> float:
    """Thermal noise over the bandwidth plus the receiver noise figure, dBm.

    ``N = -174 + 10 log10(B) + NF``.

    Examples
    --------
    >>> round(noise_power_dbm(20.0, 9.0), 2)
    -91.99
    """
    return THERMAL_NOISE_DBM_PER_HZ + 10.0 * math.log10(bandwidth_mhz * 1e6) + noise_figure_db
