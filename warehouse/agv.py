"""The AGV of the paper's Table I, and the spacing rules derived from it.

All lengths in metres, times in seconds. The track width is not in the paper; 0.5 m is our
assumption (it only matters for the differential-drive kinematics in sim2d).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum


@dataclass(frozen=True)
class AgvSpec:
    length_m: float = 0.762
    width_m: float = 0.635
    height_m: float = 0.406
    mass_kg: float = 150.0
    wheel_radius_m: float = 0.1
    max_wheel_speed_rad_s: float = 20.0
    track_width_m: float = 0.5  # assumption, see module docstring
    max_accel_m_s2: float = 1.0
    follow_gap_m: float = 0.3  # free space between two AGVs queued on one lane
    approach_margin_m: float = 0.5  # ask for the next lane this far before braking must start

    @property
    def max_speed_m_s(self) -> float:
        return self.wheel_radius_m * self.max_wheel_speed_rad_s

    @property
    def half_diagonal_m(self) -> float:
        return math.hypot(self.length_m, self.width_m) / 2

    @property
    def max_turn_rate_rad_s(self) -> float:
        """Turning on the spot: wheels at full speed in opposite directions."""
        return 2 * self.max_speed_m_s / self.track_width_m

    @property
    def approach_m(self) -> float:
        """How far before its stop point a vehicle asks to go on, so that a grant that comes at
        once lets it drive through without braking."""
        return self.max_speed_m_s**2 / (2 * self.max_accel_m_s2) + self.approach_margin_m

    @property
    def slot_m(self) -> float:
        """Lane length one queued AGV needs: its length plus the following gap."""
        return self.length_m + self.follow_gap_m


AGV = AgvSpec()


class Turns(StrEnum):
    """How a vehicle takes a junction bend over 45 degrees (`warehouse.arc_turn`)."""

    SPOT = "spot"
    ARC = "arc"


@dataclass(frozen=True)
class VehicleTiming:
    """How long a vehicle takes for what it does besides driving (assumptions where the paper
    gives none), shared by WAREHOUSim's virtual vehicles and the pymunk agents."""

    turn_rate_rad_s: float = 1.5  # spot turns; the wheels could do 8 rad/s, a controller less
    lift_s: float = 10.0
    drop_s: float = 10.0
    turns: Turns = Turns.ARC  # junction bends: drive an arc, or stop and turn on the spot
    lateral_accel_m_s2: float = 1.0  # arc speed cap: v <= sqrt(a_lat * r)
    arc_max_bend_deg: float = 120.0  # sharper junction bends stay spot turns
