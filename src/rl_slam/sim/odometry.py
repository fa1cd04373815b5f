"""Wheel odometry that drifts: the true motion of each step, corrupted the way wheel encoders are."""

from __future__ import annotations

import math
from dataclasses import astuple, dataclass
from typing import Tuple

import numpy as np

Pose2D = Tuple[float, float, float]


@dataclass(frozen=True)
class OdometryNoise:
    """Per-step noise whose variance grows linearly with the motion, so drift does not depend on the step size."""

    translation_std: float = 0.02
    """Std of the translation error per sqrt(metre) driven (m/sqrt(m)): 2 cm after 1 m, 6 cm after 9 m."""
    rotation_per_translation_std: float = 0.02
    """Std of the heading error per sqrt(metre) driven (rad/sqrt(m)): heading drift of a straight drive."""
    rotation_std: float = 0.03
    """Std of the heading error per sqrt(radian) turned (rad/sqrt(rad))."""
    translation_scale_error: float = 0.0
    """Systematic relative error of the distance (e.g. 0.01 for wheels 1 % larger than calibrated)."""
    rotation_scale_error: float = 0.0
    """Systematic relative error of the rotation (track width miscalibration of a skid-steer base)."""

    @property
    def label(self) -> str:
        """`perfect` or `drifting`, as evaluation summaries record the odometry a policy had."""
        return "drifting" if any(astuple(self)) else "perfect"


PERFECT_ODOMETRY = OdometryNoise(0.0, 0.0, 0.0)
"""Odometry that does not drift: the paper's. Its Husarion robot ran in Gazebo with gazebo_ros_skid_steer_drive,
which publishes the model's true world pose as odometry."""


def compose(a: Pose2D, b: Pose2D) -> Pose2D:
    """a (+) b: pose b, expressed in frame a, into a's parent frame."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], wrap_angle(a[2] + b[2]))


def relative(a: Pose2D, b: Pose2D) -> Pose2D:
    """(-a) (+) b: pose b expressed in frame a."""
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    return (c * dx + s * dy, -s * dx + c * dy, wrap_angle(b[2] - a[2]))


def wrap_angle(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class WheelOdometry:
    """Integrates noisy increments of the true motion; the odom frame starts at the pose given to reset()."""

    def __init__(self, noise: OdometryNoise, rng: np.random.Generator) -> None:
        self.noise = noise
        self._rng = rng
        self.pose: Pose2D = (0.0, 0.0, 0.0)

    def reset(self, pose: Pose2D) -> None:
        self.pose = pose

    def update(self, true_before: Pose2D, true_after: Pose2D) -> Pose2D:
        dx, dy, dtheta = relative(true_before, true_after)
        distance = math.hypot(dx, dy)
        n = self.noise
        translation_noise = n.translation_std * math.sqrt(distance)
        rotation_noise = math.sqrt(n.rotation_per_translation_std ** 2 * distance + n.rotation_std ** 2 * abs(dtheta))
        # The distance error acts along the direction of motion; draws happen every step so that a seed gives the
        # same noise sequence whatever the motion.
        distance_error = self._rng.normal(0.0, translation_noise)
        heading_error = self._rng.normal(0.0, rotation_noise)
        stretch = 1.0 + n.translation_scale_error + (distance_error / distance if distance > 0.0 else 0.0)
        noisy = (dx * stretch, dy * stretch, dtheta * (1.0 + n.rotation_scale_error) + heading_error)
        self.pose = compose(self.pose, noisy)
        return self.pose
