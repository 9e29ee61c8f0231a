"""BS antenna patterns.

Angles are in the antenna's local frame (TR 38.901 section 7.1): ``theta``
the zenith angle (90 = horizon, above 90 = below it) and ``phi`` the azimuth
from boresight in [-180, 180], both in degrees. :func:`to_antenna_frame`
applies a mechanical downtilt.

Pattern constants are data (the ``PATTERNS`` table), keyed by the symbols of
the tables they come from.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..config import LINEAR_GAIN_FLOOR

ISOTROPIC = 0
ELEMENT_38901 = 1
COLUMN_38901 = 2
MACRO_3D_36814 = 3

MODELS = {
    "isotropic": ISOTROPIC,
    "38.901-element": ELEMENT_38901,
    "38.901-column": COLUMN_38901,
    "36.814-3d": MACRO_3D_36814,
}

#: Pattern constants: max gain G (dBi), half-power beamwidths (deg), vertical
#: side-lobe level SLA_V and front-to-back ratio A_max (dB).
PATTERNS = {
    # TR 38.901 Table 7.3-1 (the same element as TR 36.873 Table 7.1-1).
    "38.901": {"G_max_dbi": 8.0, "theta_3dB_deg": 65.0, "phi_3dB_deg": 65.0, "SLA_V_db": 30.0, "A_max_db": 30.0},
    # TR 36.814 Table A.2.1.1-2, the 3-D macro pattern: the two cuts added and
    # the sum capped at A_max. (Gunnarsson et al.'s "extended" pattern, VTC
    # 2008-Fall, adds the cuts with no cap; it is a different model.) Its
    # maximum gain, 14 dBi, is the value TR 36.814's macro evaluations use.
    "36.814": {"G_max_dbi": 14.0, "theta_3dB_deg": 10.0, "phi_3dB_deg": 70.0, "SLA_V_db": 20.0, "A_max_db": 25.0},
}

_E = PATTERNS["38.901"]
_M = PATTERNS["36.814"]
_E_G, _E_T3, _E_P3, _E_SLA, _E_AMAX = (
    _E[k] for k in ("G_max_dbi", "theta_3dB_deg", "phi_3dB_deg", "SLA_V_db", "A_max_db")
)
_M_G, _M_T3, _M_P3, _M_SLA, _M_AMAX = (
    _M[k] for k in ("G_max_dbi", "theta_3dB_deg", "phi_3dB_deg", "SLA_V_db", "A_max_db")
)


# -- The three formulas of TR 38.901 Table 7.3-1 (and TR 36.814 Table A.2.1.1-2) --


@njit(cache=True, inline="always")
def vertical_cut_db(theta_off_deg, theta_3db_deg, sla_db):
    """Vertical cut ``A_V = -min(12 (theta_off / theta_3dB)^2, SLA_V)``, dB.

    `theta_off_deg` is the zenith angle's distance from the beam's peak.
    """
    return -min(12.0 * (theta_off_deg / theta_3db_deg) ** 2, sla_db)


@njit(cache=True, inline="always")
def horizontal_cut_db(phi_deg, phi_3db_deg, a_max_db):
    """Horizontal cut ``A_H = -min(12 (phi / phi_3dB)^2, A_max)``, dB."""
    return -min(12.0 * (phi_deg / phi_3db_deg) ** 2, a_max_db)


@njit(cache=True, inline="always")
def combined_gain_dbi(g_max_dbi, a_v_db, a_h_db, a_max_db):
    """``G_max - min(-(A_V + A_H), A_max)``: the two cuts added, the sum capped at A_max, dBi."""
    return g_max_dbi - min(-(a_v_db + a_h_db), a_max_db)


@njit(cache=True)
def to_antenna_frame(theta_deg, phi_deg, downtilt_deg):
    """Zenith and azimuth in the frame of an antenna tilted down by `downtilt_deg`.

    TR 38.901 eq. 7.1-7 with bearing already removed from `phi_deg` and no slant.
    """
    if downtilt_deg == 0.0:
        return theta_deg, phi_deg
    t = math.radians(theta_deg)
    p = math.radians(phi_deg)
    b = math.radians(downtilt_deg)
    c = math.cos(b) * math.cos(t) + math.sin(b) * math.sin(t) * math.cos(p)
    c = min(1.0, max(-1.0, c))
    theta = math.degrees(math.acos(c))
    phi = math.degrees(
        math.atan2(math.sin(t) * math.sin(p), math.cos(b) * math.sin(t) * math.cos(p) - math.sin(b) * math.cos(t))
    )
    return theta, phi


@njit(cache=True)
def element_gain_dbi(theta_deg, phi_deg):
    """TR 38.901 Table 7.3-1 element: ``8 dBi + A(theta, phi)``.

    Examples
    --------
    >>> element_gain_dbi(90.0, 0.0), round(element_gain_dbi(0.0, 0.0), 3)
    (8.0, -15.006)
    """
    return gain_dbi(ELEMENT_38901, theta_deg, phi_deg, 1, 0.5, 0.0)


@njit(cache=True)
def column_gain_db(theta_deg, elements, spacing_wavelengths, etilt_deg):
    """Array gain of a vertical column of `elements` elements, dB (TR 38.901 section 7.3).

    Weights ``w_m = M^-1/2 exp(-j 2 pi (m - 1) d_V cos(theta_etilt))`` steer
    the beam `etilt_deg` below the horizon (``theta_etilt = 90 + etilt``); the
    gain is ``10 log10 |sum_m w_m exp(j 2 pi (m - 1) d_V cos(theta))|^2``,
    ``10 log10 M`` at its peak.

    Examples
    --------
    >>> round(column_gain_db(102.0, 10, 0.5, 12.0), 6)
    10.0
    """
    af = _column_factor(
        math.cos(math.radians(theta_deg)), elements, spacing_wavelengths, math.cos(math.radians(90.0 + etilt_deg))
    )
    return 10.0 * math.log10(max(af, LINEAR_GAIN_FLOOR))


@njit(cache=True)
def _column_factor(cos_theta, elements, spacing_wavelengths, cos_steer):
    """Linear array gain ``sin^2(M psi / 2) / (M sin^2(psi / 2))``, M at its peak."""
    psi = 2.0 * math.pi * spacing_wavelengths * (cos_theta - cos_steer)
    s = math.sin(psi / 2.0)
    if abs(s) < 1e-12:
        return float(elements)
    return math.sin(elements * psi / 2.0) ** 2 / (elements * s * s)


@njit(cache=True)
def macro_3d_gain_dbi(theta_deg, phi_deg, etilt_deg):
    """TR 36.814 Table A.2.1.1-2 3-D macro pattern with electrical tilt, dBi.

    The vertical angle there is measured below the horizon, so
    ``A_V = -min(12 ((theta - 90 - tilt) / theta_3dB)^2, SLA_V)``.

    Examples
    --------
    >>> macro_3d_gain_dbi(100.0, 0.0, 10.0)
    14.0
    """
    return gain_dbi(MACRO_3D_36814, theta_deg, phi_deg, 1, 0.5, etilt_deg)


@njit(cache=True)
def vertical_parts(model, theta_deg, cos_theta, elements, spacing_wavelengths, etilt_deg, cos_steer):
    """The parts of the gain that depend on the zenith angle only.

    Returns ``(A_V, array factor)``: the vertical pattern in dB and the
    column's linear array gain (1 for a single element). With no mechanical
    tilt they are the same for the three sectors of a site, so the map kernel
    computes them once per site. `cos_theta` and ``cos_steer = cos(90 +
    etilt)`` come precomputed.
    """
    if model == ISOTROPIC:
        return 0.0, 1.0
    if model == MACRO_3D_36814:
        return vertical_cut_db(theta_deg - 90.0 - etilt_deg, _M_T3, _M_SLA), 1.0
    a_v = vertical_cut_db(theta_deg - 90.0, _E_T3, _E_SLA)
    if model == COLUMN_38901:
        return a_v, _column_factor(cos_theta, elements, spacing_wavelengths, cos_steer)
    return a_v, 1.0


@njit(cache=True)
def pattern_dbi(model, a_v, phi_deg):
    """Element (or 3-D macro) gain toward azimuth `phi_deg` given `A_V`, dBi, without the array."""
    if model == ISOTROPIC:
        return 0.0
    if model == MACRO_3D_36814:
        return combined_gain_dbi(_M_G, a_v, horizontal_cut_db(phi_deg, _M_P3, _M_AMAX), _M_AMAX)
    return combined_gain_dbi(_E_G, a_v, horizontal_cut_db(phi_deg, _E_P3, _E_AMAX), _E_AMAX)


@njit(cache=True)
def gain_dbi(model, theta_deg, phi_deg, elements, spacing_wavelengths, etilt_deg):
    """Gain of a BS antenna `model` toward (theta, phi) of its own frame, dBi.

    Examples
    --------
    At the steering angle the column adds 10 log10(10) dB to an element that is
    12 degrees off its own peak:

    >>> round(gain_dbi(COLUMN_38901, 102.0, 0.0, 10, 0.5, 12.0), 2)
    17.59
    """
    a_v, factor = vertical_parts(
        model,
        theta_deg,
        math.cos(math.radians(theta_deg)),
        elements,
        spacing_wavelengths,
        etilt_deg,
        math.cos(math.radians(90.0 + etilt_deg)),
    )
    return pattern_dbi(model, a_v, phi_deg) + 10.0 * math.log10(max(factor, LINEAR_GAIN_FLOOR))


def peak_gain_dbi(model: str, elements: int = 1) -> float:
    """Boresight gain of a model, dBi (``8 + 10 log10 M`` for the column)."""
    if model == "isotropic":
        return 0.0
    if model == "36.814-3d":
        return _M_G
    return _E_G + (10.0 * np.log10(elements) if model == "38.901-column" else 0.0)
