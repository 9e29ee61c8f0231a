"""Choices every mission format shares."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InvalidInputError

#: MAV_AUTOPILOT codes of the firmwares a mission can be written for (MAVLink common.xml).
FIRMWARES = {"px4": 12, "ardupilot": 3}
# MAVLink MAV_CMD and MAV_FRAME codes (common.xml).
MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_NAV_LAND = 21
MAV_CMD_NAV_TAKEOFF = 22
MAV_FRAME_GLOBAL = 0  # altitude above mean sea level
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3  # altitude above the home position
MAV_TYPE_QUADROTOR = 2


@dataclass(frozen=True)
class ExportOptions:
    """How a mission is written.

    Attributes
    ----------
    firmware : {"px4", "ardupilot"}
        The autopilot the mission is for (QGroundControl's ``firmwareType``).
    takeoff, land : bool
        Start with a take-off item at the first waypoint, end with a landing at the last.
    home_amsl_m : float
        Altitude of the home position above mean sea level, metres. skyroute
        knows no terrain: the default 0 makes the home altitude a placeholder
        that the ground station replaces with the vehicle's; waypoint
        altitudes are relative to home either way.
    hover_speed_mps : float
        QGroundControl's hover speed for multirotors, m/s.
    zone_margin_m : float
        The no-fly zones written are those within this distance of the
        flight's area (the bounding box of its route), metres
        (``docs/airspace.md``); the others are left out and counted.
    """

    firmware: str = "px4"
    takeoff: bool = False
    land: bool = False
    home_amsl_m: float = 0.0
    hover_speed_mps: float = 5.0
    zone_margin_m: float = 500.0

    def __post_init__(self):
        if self.firmware not in FIRMWARES:
            raise InvalidInputError(f"unknown firmware {self.firmware!r}; choose one of: {', '.join(FIRMWARES)}.")
        if not math.isfinite(self.home_amsl_m):
            raise InvalidInputError(f"the home altitude must be a finite number of metres, got {self.home_amsl_m!r}.")
        if not (math.isfinite(self.zone_margin_m) and self.zone_margin_m >= 0):
            raise InvalidInputError(f"zone_margin_m must be a number of metres >= 0, got {self.zone_margin_m!r}.")

    @property
    def firmware_type(self) -> int:
        return FIRMWARES[self.firmware]
