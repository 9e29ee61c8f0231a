"""BS antenna patterns: one parametric pattern, in a single element or a vertical column.

Angles are in the antenna's local frame (TR 38.901 section 7.1): ``theta``
the zenith angle (90 = horizon, above 90 = below it) and ``phi`` the azimuth
from boresight in [-180, 180], both in degrees. :func:`to_antenna_frame`
applies a mechanical downtilt.

Every pattern here is one formula with parameters (a `Pattern`):

- horizontal cut ``A_H(phi) = -min(12 (phi / phi_3dB)^2, FBR)``;
- vertical cut ``A_V(theta) = max(-12 ((theta - 90 - tilt) / theta_3dB)^2, SLL)``,
  with one side-lobe level above the beam's peak (``SLL_upper``) and one
  below it (``SLL_lower``);
- combined ``G = G_m + A_H + A_V`` (``combine = "additive"``: the "3GPP
  extended" model of Gunnarsson et al., "Downtilted base station antennas - a
  simulation model proposal and impact on HSPA and LTE performance", IEEE VTC
  2008-Fall), or ``G = G_m - min(-(A_H + A_V), cap)`` (``"capped"``: TR 38.901
  Table 7.3-1, and TR 36.814 Table A.2.1.1-2's adaptation of Gunnarsson's).

The named parameter sets are `PRESETS`, each with its source. The map kernel
and the public functions call the same compiled helpers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from ..config import LINEAR_GAIN_FLOOR

# Kernel codes: how the pattern is used.
ISOTROPIC = 0
SINGLE = 1  # one element with the pattern
COLUMN = 2  # the pattern's element in a vertical column (TR 38.901 section 7.3)

#: The combination rules of the two cuts.
COMBINES = ("additive", "capped")


class Pattern(NamedTuple):
    """The parameters of one element pattern, as the kernel reads them.

    Gains and levels in dB(i), angles in degrees; `tilt_deg` is the vertical
    cut's peak below the horizon, the side-lobe levels are negative.
    """

    g_max_dbi: float
    phi_3db_deg: float
    fbr_db: float
    theta_3db_deg: float
    tilt_deg: float
    sll_upper_db: float
    sll_lower_db: float
    capped: bool
    cap_db: float


@dataclass(frozen=True)
class Preset:
    """A named parameter set of the pattern, with the document it comes from."""

    g_max_dbi: float
    phi_3db_deg: float
    fbr_db: float
    theta_3db_deg: float
    sll_upper_db: float
    sll_lower_db: float
    combine: str
    cap_db: float
    source: str

    def pattern(self, tilt_deg: float) -> Pattern:
        """The kernel's `Pattern` of this preset with its vertical peak at `tilt_deg`."""
        return Pattern(
            float(self.g_max_dbi),
            float(self.phi_3db_deg),
            float(self.fbr_db),
            float(self.theta_3db_deg),
            float(tilt_deg),
            float(self.sll_upper_db),
            float(self.sll_lower_db),
            self.combine == "capped",
            float(self.cap_db),
        )


PRESETS = {
    "38.901-element": Preset(
        8.0, 65.0, 30.0, 65.0, -30.0, -30.0, "capped", 30.0, "TR 38.901 Table 7.3-1 (= TR 36.873 Table 7.1-1)"
    ),
    # The 14 dBi are the value TR 36.814's macro evaluations use; not checked against the document.
    "36.814": Preset(14.0, 70.0, 25.0, 10.0, -20.0, -20.0, "capped", 25.0, "TR 36.814 Table A.2.1.1-2"),
    "kathrein-742215": Preset(
        18.0,
        65.0,
        30.0,
        6.2,
        -18.0,
        -18.0,
        "additive",
        30.0,
        "Gunnarsson et al., VTC 2008-Fall, with a Kathrein 742215 panel as open implementations that cite it use",
    ),
    # G = 8 - min(12 ((theta - 90 - tilt) / 65)^2, 30) dBi, omni in azimuth (FBR 0 dB makes A_H = 0): the
    # SKYMAP benchmark's BS pattern (SKYMAP 2025 code), a TR 36.814-style vertical cut with TR 38.901's element
    # values (8 dBi, 65 deg, 30 dB).
    "skymap-vertical": Preset(
        8.0, 65.0, 0.0, 65.0, -30.0, -30.0, "additive", 30.0, "SKYMAP (2025) code: a vertical cut only, omni in azimuth"
    ),
}


@dataclass(frozen=True)
class AntennaModel:
    """A model name: how its pattern is used (`code`), its default preset, and whether its pattern tilts.

    `fast_kernel`: whether the float32 map kernel may fill its maps; a model
    added without checking that kernel against the float64 one says False.
    """

    code: int
    preset: str | None
    tilted_pattern: bool
    configurable: bool
    fast_kernel: bool = True


#: Models by name. The element and the column use TR 38.901's fixed element;
#: "36.814-3d" is the extended model with the TR 36.814 preset; "3gpp-extended"
#: takes any preset and any parameter; "vertical-omni" is the SKYMAP benchmark's
#: vertical cut, omni in azimuth, tilted by the electrical tilt (default 12 deg).
MODELS = {
    "isotropic": AntennaModel(ISOTROPIC, None, False, False),
    "38.901-element": AntennaModel(SINGLE, "38.901-element", False, False),
    "38.901-column": AntennaModel(COLUMN, "38.901-element", False, False),
    "36.814-3d": AntennaModel(SINGLE, "36.814", True, False),
    "3gpp-extended": AntennaModel(SINGLE, "kathrein-742215", True, True),
    "vertical-omni": AntennaModel(SINGLE, "skymap-vertical", True, False, fast_kernel=False),
}

#: A `Pattern` for models without one (isotropic): never read.
NO_PATTERN = Pattern(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, False, 0.0)

#: Floats in a pattern row of the kernels' pattern table (:func:`encode_pattern`, :func:`decode_pattern`).
PATTERN_WIDTH = len(Pattern._fields)


def encode_pattern(pattern: Pattern) -> tuple[float, ...]:
    """The row of the kernels' pattern table holding `pattern`: its fields in order, as floats (`capped` 0 or 1).

    Examples
    --------
    >>> p = PRESETS["36.814"].pattern(12.0)
    >>> decode_pattern(np.array(encode_pattern(p))) == p
    True
    """
    return tuple(float(v) for v in pattern)


@njit(cache=True, inline="always")
def decode_pattern(row):
    """The `Pattern` of a row written by :func:`encode_pattern` (compiled: the kernels call it too)."""
    return Pattern(row[0], row[1], row[2], row[3], row[4], row[5], row[6], row[7] != 0.0, row[8])


# -- The formulas ------------------------------------------------------------


@njit(cache=True, inline="always")
def vertical_cut_db(theta_off_deg, theta_3db_deg, sll_upper_db, sll_lower_db):
    """Vertical cut ``A_V = max(-12 (theta_off / theta_3dB)^2, SLL)``, dB.

    `theta_off_deg` is the zenith angle's distance from the beam's peak:
    negative above the peak, where `sll_upper_db` applies, positive below it.
    """
    floor = sll_upper_db if theta_off_deg < 0.0 else sll_lower_db
    return max(-12.0 * (theta_off_deg / theta_3db_deg) ** 2, floor)


@njit(cache=True, inline="always")
def horizontal_cut_db(phi_deg, phi_3db_deg, fbr_db):
    """Horizontal cut ``A_H = -min(12 (phi / phi_3dB)^2, FBR)``, dB."""
    return -min(12.0 * (phi_deg / phi_3db_deg) ** 2, fbr_db)


@njit(cache=True, inline="always")
def combined_gain_dbi(pattern, a_v_db, a_h_db):
    """``G_m + A_V + A_H``, or with a cap ``G_m - min(-(A_V + A_H), cap)``, dBi."""
    if pattern.capped:
        return pattern.g_max_dbi - min(-(a_v_db + a_h_db), pattern.cap_db)
    return pattern.g_max_dbi + (a_v_db + a_h_db)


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
def vertical_parts(model, pattern, theta_deg, cos_theta, elements, spacing_wavelengths, cos_steer):
    """The parts of the gain that depend on the zenith angle only.

    Returns ``(A_V, array factor)``: the vertical cut in dB and the column's
    linear array gain (1 for a single element). With no mechanical tilt they
    are the same for the three sectors of a site, so the map kernel computes
    them once per site. `cos_theta` and ``cos_steer = cos(90 + etilt)`` come
    precomputed.
    """
    if model == ISOTROPIC:
        return 0.0, 1.0
    a_v = vertical_cut_db(
        theta_deg - 90.0 - pattern.tilt_deg, pattern.theta_3db_deg, pattern.sll_upper_db, pattern.sll_lower_db
    )
    if model == COLUMN:
        return a_v, _column_factor(cos_theta, elements, spacing_wavelengths, cos_steer)
    return a_v, 1.0


@njit(cache=True)
def pattern_dbi(model, pattern, a_v, phi_deg):
    """The element's gain toward azimuth `phi_deg` given its `A_V`, dBi, without the array."""
    if model == ISOTROPIC:
        return 0.0
    return combined_gain_dbi(pattern, a_v, horizontal_cut_db(phi_deg, pattern.phi_3db_deg, pattern.fbr_db))


@njit(cache=True)
def gain_dbi(model, pattern, theta_deg, phi_deg, elements, spacing_wavelengths, etilt_deg):
    """Gain of an antenna toward (theta, phi) of its own frame, dBi.

    `model` is a kernel code (``ISOTROPIC``, ``SINGLE``, ``COLUMN``), `pattern`
    the element's `Pattern`; `elements`, `spacing_wavelengths` and `etilt_deg`
    (the column's steering below the horizon) matter for ``COLUMN`` only.

    Examples
    --------
    At the steering angle the column adds 10 log10(10) dB to an element that is
    12 degrees off its own peak:

    >>> e = PRESETS["38.901-element"].pattern(0.0)
    >>> round(gain_dbi(COLUMN, e, 102.0, 0.0, 10, 0.5, 12.0), 2)
    17.59
    """
    a_v, factor = vertical_parts(
        model,
        pattern,
        theta_deg,
        math.cos(math.radians(theta_deg)),
        elements,
        spacing_wavelengths,
        math.cos(math.radians(90.0 + etilt_deg)),
    )
    return pattern_dbi(model, pattern, a_v, phi_deg) + 10.0 * math.log10(max(factor, LINEAR_GAIN_FLOOR))


_ELEMENT = PRESETS["38.901-element"].pattern(0.0)


def element_gain_dbi(theta_deg: float, phi_deg: float) -> float:
    """TR 38.901 Table 7.3-1 element: ``8 dBi + A(theta, phi)``.

    Examples
    --------
    >>> element_gain_dbi(90.0, 0.0), round(element_gain_dbi(0.0, 0.0), 3)
    (8.0, -15.006)
    """
    return gain_dbi(SINGLE, _ELEMENT, theta_deg, phi_deg, 1, 0.5, 0.0)


def macro_3d_gain_dbi(theta_deg: float, phi_deg: float, etilt_deg: float) -> float:
    """TR 36.814 Table A.2.1.1-2 3-D pattern with electrical tilt, dBi (the extended model, capped).

    Examples
    --------
    >>> macro_3d_gain_dbi(100.0, 0.0, 10.0)
    14.0
    """
    return gain_dbi(SINGLE, PRESETS["36.814"].pattern(etilt_deg), theta_deg, phi_deg, 1, 0.5, 0.0)


def extended_gain_dbi(theta_deg: float, phi_deg: float, etilt_deg: float, preset: str = "kathrein-742215") -> float:
    """The 3GPP extended (Gunnarsson) pattern of a preset, tilted `etilt_deg` below the horizon, dBi.

    Examples
    --------
    >>> extended_gain_dbi(96.0, 0.0, 6.0), extended_gain_dbi(96.0, 180.0, 6.0)
    (18.0, -12.0)
    """
    return gain_dbi(SINGLE, PRESETS[preset].pattern(etilt_deg), theta_deg, phi_deg, 1, 0.5, 0.0)


def vertical_omni_gain_dbi(theta_deg: float, etilt_deg: float = 12.0) -> float:
    """The SKYMAP benchmark's pattern, ``8 - min(12 ((theta - 90 - tilt) / 65)^2, 30)`` dBi, any azimuth.

    Examples
    --------
    >>> [round(vertical_omni_gain_dbi(theta), 4) for theta in (102.0, 90.0, 0.0)]  # peak, horizon, zenith
    [8.0, 7.591, -21.5498]
    """
    return gain_dbi(SINGLE, PRESETS["skymap-vertical"].pattern(etilt_deg), theta_deg, 0.0, 1, 0.5, 0.0)


def peak_gain_dbi(model: int, pattern: Pattern, elements: int = 1) -> float:
    """Peak gain of an antenna, dBi: ``G_m``, plus ``10 log10 M`` for a column of M elements."""
    if model == ISOTROPIC:
        return 0.0
    return pattern.g_max_dbi + (10.0 * float(np.log10(elements)) if model == COLUMN else 0.0)
