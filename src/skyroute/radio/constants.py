"""Physical constants used by the radio models."""

#: Speed of light in vacuum, m/s.
SPEED_OF_LIGHT_MPS = 299_792_458.0

#: Thermal noise density at 290 K, dBm/Hz (-174 dBm/Hz, as 3GPP evaluations use).
THERMAL_NOISE_DBM_PER_HZ = -174.0
