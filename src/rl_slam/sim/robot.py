"""Robot models: footprint, velocity and acceleration limits, laser mount."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Tuple


@dataclass(frozen=True)
class RobotModel:
    name: str
    length: float
    """Footprint along x (m); the collision body is a box of length x width x height centred on base_link."""
    width: float
    """Footprint along y (m)."""
    height: float
    """Body height (m)."""
    max_linear_speed: float
    """|v| limit (m/s) the base can execute."""
    max_angular_speed: float
    """|w| limit (rad/s)."""
    max_linear_accel: float
    """|dv/dt| limit (m/s^2): commands are approached at this rate, as a velocity controller would."""
    max_angular_accel: float
    """|dw/dt| limit (rad/s^2)."""
    laser_offset: Tuple[float, float, float]
    """base_link -> laser translation (m); the laser looks along base_link's x axis."""

    @property
    def radius(self) -> float:
        """Circumscribed radius of the footprint (m): what planners inflate obstacles by."""
        return math.hypot(self.length / 2.0, self.width / 2.0)


# Husarion ROSbot 2.0 (the paper's skid-steer Husarion): 200 x 235 x 220 mm, 1.0 m/s, 420 deg/s per its
# datasheet; RPLIDAR A2 on top near the centre. Acceleration limits are those of a small skid-steer base.
ROSBOT = RobotModel(name="rosbot", length=0.20, width=0.235, height=0.22,
                    max_linear_speed=1.0, max_angular_speed=math.radians(420.0),
                    max_linear_accel=1.0, max_angular_accel=4.0, laser_offset=(0.02, 0.0, 0.2))

# Clearpath Jackal: 508 x 430 x 250 mm, 2.0 m/s; velocity/acceleration limits of jackal_control's
# control.yaml (4 rad/s, 20 m/s^2, 25 rad/s^2); laser on the front accessory mount.
JACKAL = RobotModel(name="jackal", length=0.508, width=0.430, height=0.25,
                    max_linear_speed=2.0, max_angular_speed=4.0,
                    max_linear_accel=20.0, max_angular_accel=25.0, laser_offset=(0.12, 0.0, 0.28))

ROBOTS: Dict[str, RobotModel] = {model.name: model for model in (ROSBOT, JACKAL)}


def get_robot(name: str) -> RobotModel:
    try:
        return ROBOTS[name]
    except KeyError:
        raise ValueError(f"unknown robot '{name}': expected one of {', '.join(sorted(ROBOTS))}") from None
