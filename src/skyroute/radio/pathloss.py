"""Path loss, LOS probability and shadow fading: TR 36.777 Annex B aerial scenarios.

Each scenario holds its formulas side by side, with the table they come
from. Units: ``fc`` in GHz, distances and heights in metres, losses in dB.
Below each annex formula's UAV height range the annex falls back to the
TR 38.901 terrestrial model of the same scenario (Table 7.4.1-1 for path loss,
Table 7.4.2-1 for LOS probability), which is implemented here too with the
simplifications stated on each function.

The functions are scalar and compiled with Numba so that the map kernel can
call them; they are plain callables from Python too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .constants import SPEED_OF_LIGHT_MPS

UMA_AV = 0
UMI_AV = 1
RMA_AV = 2


@dataclass(frozen=True)
class PathLossScenario:
    """One TR 36.777 Annex B aerial scenario, as the map kernel dispatches on it.

    Attributes
    ----------
    code : int
        The kernel's scenario number (``UMA_AV``, ``UMI_AV``, ``RMA_AV``).
    height_range_m : tuple of float
        UAV heights the scenario covers, terrestrial and aerial parts, metres.
    aerial_from_m : float
        Height above which the TR 36.777 aerial formulas apply; at or below
        it, the TR 38.901 terrestrial ones (Tables B-1 to B-3).
    bs_height_m : float
        The BS height TR 36.777 defines for the scenario, metres.
    """

    code: int
    height_range_m: tuple[float, float]
    aerial_from_m: float
    bs_height_m: float


#: The scenarios by name: the one table that the scenario schema and the kernel share.
SCENARIOS = {
    "UMa-AV": PathLossScenario(UMA_AV, (1.5, 300.0), 22.5, 25.0),
    "UMi-AV": PathLossScenario(UMI_AV, (1.5, 300.0), 22.5, 10.0),
    "RMa-AV": PathLossScenario(RMA_AV, (1.5, 300.0), 10.0, 35.0),
}

#: The scenarios by code, as the kernels number them.
SCENARIOS_BY_CODE = {s.code: s for s in SCENARIOS.values()}

# The kernel reads the switch heights by scenario code.
_AERIAL_FROM_M = np.array([SCENARIOS_BY_CODE[k].aerial_from_m for k in range(len(SCENARIOS))])

# TR 38.901 Table 7.4.1-1, RMa: average building height and street width.
_RMA_BUILDING_M = 5.0
_RMA_STREET_M = 20.0
# TR 38.901 Table 7.4.1-1 note 1: effective environment height, 1 m for UMi
# and, as a simplification of its distance-dependent distribution, for UMa.
_H_E_M = 1.0


@njit(cache=True)
def _log10(x):
    return math.log10(x)


@njit(cache=True)
def fspl_db(d3d_m, fc_ghz):
    """Free-space path loss, ``32.45 + 20 log10(fc) + 20 log10(d3D)`` (TR 36.777 Annex B).

    Examples
    --------
    >>> round(fspl_db(100.0, 28.0), 2)
    101.39
    """
    return 32.45 + 20.0 * _log10(fc_ghz) + 20.0 * _log10(d3d_m)


# -- TR 38.901 Table 7.4.1-1 terrestrial formulas (UAV below the aerial range) --


@njit(cache=True)
def _two_slope_los(d2d, d3d, h_ut, h_bs, fc, intercept, slope, bp_weight):
    """UMa and UMi LOS of TR 38.901 Table 7.4.1-1: ``PL1`` up to the breakpoint, ``PL2`` beyond.

    ``PL1 = A + B log10(d3D) + 20 log10(fc)`` and
    ``PL2 = A + 40 log10(d3D) + 20 log10(fc) - W log10(d'BP^2 + (hBS - hUT)^2)``,
    with ``d'BP = 4 h'BS h'UT fc / c`` and ``h' = h - hE``.
    """
    d2d = max(d2d, 10.0)
    d_bp = 4.0 * (h_bs - _H_E_M) * (h_ut - _H_E_M) * fc * 1e9 / SPEED_OF_LIGHT_MPS
    if d2d <= d_bp:
        return intercept + slope * _log10(d3d) + 20.0 * _log10(fc)
    return intercept + 40.0 * _log10(d3d) + 20.0 * _log10(fc) - bp_weight * _log10(d_bp * d_bp + (h_bs - h_ut) ** 2)


@njit(cache=True)
def _uma_terrestrial(los, d2d, d3d, h_ut, h_bs, fc):
    pl_los = _two_slope_los(d2d, d3d, h_ut, h_bs, fc, 28.0, 22.0, 9.0)
    if los:
        return pl_los
    return max(pl_los, 13.54 + 39.08 * _log10(d3d) + 20.0 * _log10(fc) - 0.6 * (h_ut - 1.5))


@njit(cache=True)
def _umi_terrestrial(los, d2d, d3d, h_ut, h_bs, fc):
    pl_los = _two_slope_los(d2d, d3d, h_ut, h_bs, fc, 32.4, 21.0, 9.5)
    if los:
        return pl_los
    return max(pl_los, 35.3 * _log10(d3d) + 22.4 + 21.3 * _log10(fc) - 0.3 * (h_ut - 1.5))


@njit(cache=True)
def _rma_pl1(d3d, fc):
    h = _RMA_BUILDING_M
    return (
        20.0 * _log10(40.0 * math.pi * d3d * fc / 3.0)
        + min(0.03 * h**1.72, 10.0) * _log10(d3d)
        - min(0.044 * h**1.72, 14.77)
        + 0.002 * _log10(h) * d3d
    )


@njit(cache=True)
def _rma_terrestrial(los, d2d, d3d, h_ut, h_bs, fc):
    d2d = max(d2d, 10.0)
    d_bp = 2.0 * math.pi * h_bs * h_ut * fc * 1e9 / SPEED_OF_LIGHT_MPS
    pl_los = _rma_pl1(d3d, fc) if d2d <= d_bp else _rma_pl1(d_bp, fc) + 40.0 * _log10(d3d / d_bp)
    if los:
        return pl_los
    h, w = _RMA_BUILDING_M, _RMA_STREET_M
    pl_nlos = (
        161.04
        - 7.1 * _log10(w)
        + 7.5 * _log10(h)
        - (24.37 - 3.7 * (h / h_bs) ** 2) * _log10(h_bs)
        + (43.42 - 3.1 * _log10(h_bs)) * (_log10(d3d) - 3.0)
        + 20.0 * _log10(fc)
        - (3.2 * _log10(11.75 * h_ut) ** 2 - 4.97)
    )
    return max(pl_los, pl_nlos)


# -- TR 36.777 Annex B, Table B-2 (path loss) and Table B-1 (LOS probability) --
#
# Each public function dispatches on the code with one branch a scenario and
# raises on any other code as its last statement, so that a code added to
# SCENARIOS without its formulas is refused instead of computed as another's.


@njit(cache=True)
def _uma_av_db(los, d2d_m, d3d_m, h_ut_m, h_bs_m, fc):
    if h_ut_m <= _AERIAL_FROM_M[UMA_AV]:
        return _uma_terrestrial(los, d2d_m, d3d_m, h_ut_m, h_bs_m, fc)
    lg_d = _log10(d3d_m)
    if los:
        return 28.0 + 22.0 * lg_d + 20.0 * _log10(fc)
    return -17.5 + (46.0 - 7.0 * _log10(h_ut_m)) * lg_d + 20.0 * _log10(40.0 * math.pi * fc / 3.0)


@njit(cache=True)
def _umi_av_db(los, d2d_m, d3d_m, h_ut_m, h_bs_m, fc):
    if h_ut_m <= _AERIAL_FROM_M[UMI_AV]:
        return _umi_terrestrial(los, d2d_m, d3d_m, h_ut_m, h_bs_m, fc)
    lg_d = _log10(d3d_m)
    lg_h = _log10(h_ut_m)
    pl_los = max(fspl_db(d3d_m, fc), 30.9 + (22.25 - 0.5 * lg_h) * lg_d + 20.0 * _log10(fc))
    if los:
        return pl_los
    return max(pl_los, 32.4 + (43.2 - 7.6 * lg_h) * lg_d + 20.0 * _log10(fc))


@njit(cache=True)
def _rma_av_db(los, d2d_m, d3d_m, h_ut_m, h_bs_m, fc):
    if h_ut_m <= _AERIAL_FROM_M[RMA_AV]:
        return _rma_terrestrial(los, d2d_m, d3d_m, h_ut_m, h_bs_m, fc)
    lg_d = _log10(d3d_m)
    lg_h = _log10(h_ut_m)
    pl_los = max(23.9 - 1.8 * lg_h, 20.0) * lg_d + 20.0 * _log10(40.0 * math.pi * fc / 3.0)
    if los:
        return pl_los
    return max(pl_los, -12.0 + (35.0 - 5.3 * lg_h) * lg_d + 20.0 * _log10(40.0 * math.pi * fc / 3.0))


@njit(cache=True)
def pathloss_db(code, los, d2d_m, d3d_m, h_ut_m, h_bs_m, fc_ghz):
    """Path loss of one link, dB.

    Parameters
    ----------
    code : int
        The scenario's code: UMA_AV, UMI_AV or RMA_AV (``SCENARIOS[name].code``).
    los : bool
        Line of sight.
    d2d_m, d3d_m : float
        Horizontal and 3-D BS-UAV distances, metres.
    h_ut_m, h_bs_m : float
        UAV and BS heights, metres.
    fc_ghz : float
        Carrier frequency, GHz.

    Raises
    ------
    ValueError
        A code that is not one of ``SCENARIOS``.

    Examples
    --------
    The check values of UMa-AV LOS at 28 GHz:

    >>> [round(pathloss_db(UMA_AV, True, d, d, 200.0, 25.0, 28.0), 2) for d in (100.0, 175.0, 500.0, 1000.0)]
    [100.94, 106.29, 116.32, 122.94]
    """
    if code == UMA_AV:
        return _uma_av_db(los, d2d_m, d3d_m, h_ut_m, h_bs_m, fc_ghz)
    if code == UMI_AV:
        return _umi_av_db(los, d2d_m, d3d_m, h_ut_m, h_bs_m, fc_ghz)
    if code == RMA_AV:
        return _rma_av_db(los, d2d_m, d3d_m, h_ut_m, h_bs_m, fc_ghz)
    raise ValueError("unknown path-loss code: the codes are those of skyroute.radio.pathloss.SCENARIOS")


@njit(cache=True)
def link_loss_db(code, los, d2d_m, d3d_m, h_ut_m, h_bs_m, fc_ghz, nlos_floor, min_distance_m):
    """The path loss of a link as a scenario computes it, dB: :func:`pathloss_db` with its two options.

    The 3-D distance counts as at least `min_distance_m`; with `nlos_floor`
    an NLOS link's loss is at least its LOS formula's (``[propagation]
    nlos_floor = "los"``).

    Examples
    --------
    UMa-AV's NLOS below its LOS, 28.3 m from a UAV at 150 m, floored:

    >>> floored = link_loss_db(UMA_AV, False, 20.0, 28.28, 150.0, 130.0, 2.0, True, 0.0)
    >>> floored == pathloss_db(UMA_AV, True, 20.0, 28.28, 150.0, 130.0, 2.0)
    True
    """
    d = max(d3d_m, min_distance_m)
    loss = pathloss_db(code, los, d2d_m, d, h_ut_m, h_bs_m, fc_ghz)
    if nlos_floor and not los:
        loss = max(loss, pathloss_db(code, True, d2d_m, d, h_ut_m, h_bs_m, fc_ghz))
    return loss


@njit(cache=True)
def _annex_los(d2d, d1, p1):
    if d2d <= d1:
        return 1.0
    return d1 / d2d + math.exp(-d2d / p1) * (1.0 - d1 / d2d)


@njit(cache=True)
def _uma_av_los(d, h):
    if h <= _AERIAL_FROM_M[UMA_AV]:
        # TR 38.901 Table 7.4.2-1, UMa (outdoor).
        if d <= 18.0:
            return 1.0
        c = 0.0 if h <= 13.0 else ((h - 13.0) / 10.0) ** 1.5
        return (18.0 / d + math.exp(-d / 63.0) * (1.0 - 18.0 / d)) * (
            1.0 + c * 1.25 * (d / 100.0) ** 3 * math.exp(-d / 150.0)
        )
    if h <= 100.0:
        return _annex_los(d, max(460.0 * _log10(h) - 700.0, 18.0), 4300.0 * _log10(h) - 3800.0)
    return 1.0


@njit(cache=True)
def _umi_av_los(d, h):
    if h <= _AERIAL_FROM_M[UMI_AV]:
        if d <= 18.0:
            return 1.0
        return 18.0 / d + math.exp(-d / 36.0) * (1.0 - 18.0 / d)
    return _annex_los(d, max(294.05 * _log10(h) - 432.94, 18.0), 233.98 * _log10(h) - 0.95)


@njit(cache=True)
def _rma_av_los(d, h):
    if h <= _AERIAL_FROM_M[RMA_AV]:
        return 1.0 if d <= 10.0 else math.exp(-(d - 10.0) / 1000.0)
    if h <= 40.0:
        return _annex_los(d, max(1350.8 * _log10(h) - 1602.0, 18.0), max(15021.0 * _log10(h) - 16053.0, 1000.0))
    return 1.0


@njit(cache=True)
def los_probability(code, d2d_m, h_ut_m):
    """Probability of line of sight, 0 to 1 (`code` as in :func:`pathloss_db`, which raises on an unknown one).

    Examples
    --------
    At 200 m every UMa-AV link is LOS (TR 36.777 Table B-1, 100 m < h <= 300 m):

    >>> los_probability(UMA_AV, 800.0, 200.0)
    1.0
    """
    if code == UMA_AV:
        return _uma_av_los(d2d_m, h_ut_m)
    if code == UMI_AV:
        return _umi_av_los(d2d_m, h_ut_m)
    if code == RMA_AV:
        return _rma_av_los(d2d_m, h_ut_m)
    raise ValueError("unknown path-loss code: the codes are those of skyroute.radio.pathloss.SCENARIOS")


@njit(cache=True)
def shadow_std_db(code, los, h_ut_m):
    """Standard deviation of log-normal shadow fading, dB (TR 36.777 Table B-3; `code` as in :func:`pathloss_db`).

    Examples
    --------
    >>> round(shadow_std_db(UMA_AV, True, 200.0), 2)
    1.24
    """
    h = h_ut_m
    if code == UMA_AV:
        if h <= _AERIAL_FROM_M[UMA_AV]:
            return 4.0 if los else 6.0
        return 4.64 * math.exp(-0.0066 * h) if los else 6.0
    if code == UMI_AV:
        if h <= _AERIAL_FROM_M[UMI_AV]:
            return 4.0 if los else 7.82
        return max(5.0 * math.exp(-0.01 * h), 2.0) if los else 8.0
    if code == RMA_AV:
        if h <= _AERIAL_FROM_M[RMA_AV]:
            return 4.0 if los else 8.0
        return 4.2 * math.exp(-0.0046 * h) if los else 6.0
    raise ValueError("unknown path-loss code: the codes are those of skyroute.radio.pathloss.SCENARIOS")
