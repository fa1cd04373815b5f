"""A stop before the robot touches what its scanner sees.

In training a collision ended the episode, so a policy knows nothing of contact and a real base should not learn
of it by bumping. Before each command goes out, the robot's footprint is swept along the arc that command drives
for a horizon (a control period and the base's braking); a scan return that would come closer to the footprint
than a margin, and closer than it is now, stops the robot. Returns the footprint moves away from never stop it, so
a robot that starts beside a wall can still turn away from it."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

ALLOWED_APPROACH = 1e-3
"""m a return may come nearer to the footprint than it is now, within the margin: noise, not motion."""
SWEEP_STEP = (0.01, 0.02)
"""The sweep's poses lie at most this far apart (m, rad)."""


@dataclass(frozen=True)
class GuardParams:
    margin: float = 0.01
    """m of clearance the footprint must keep from every return (0: stop only before contact). Measured on six
    trained policies in Env-1 (results/2026-12-20_collision_guard): 0.01 m stopped all 22 of their collisions and
    4.7 % of the goals they reached; 0 m let 5 collisions through; 0.02 m stopped 9.2 % of the goals."""
    horizon: float = 0.25
    """s of the command's motion checked ahead, at its speed: enough for the distance the base covers in one
    control period and while it brakes (the ROSbot from 0.25 m/s at 1 m/s^2: 2.5 + 3.1 cm)."""

    def __post_init__(self) -> None:
        if self.margin < 0.0 or self.horizon <= 0.0:
            raise ValueError(f"margin must be >= 0 and horizon > 0, got {self.margin} and {self.horizon}")


@dataclass(frozen=True)
class Threat:
    """The first return the command would bring within the margin."""

    point: Tuple[float, float]
    """Where it is now, in the base frame (m)."""
    clearance: float
    """Its distance from the footprint now (m)."""
    time: float
    """s into the horizon when it would come within the margin."""

    def describe(self, frame: str) -> str:
        return (f"the scan return at ({self.point[0]:.2f}, {self.point[1]:.2f}) m in {frame} ({self.clearance:.3f} m "
                f"from it now) in {self.time:.2f} s")


class CollisionGuard:
    """Checks commands against the scan's returns for a box footprint centred on the base frame."""

    def __init__(self, footprint: Tuple[float, float], params: GuardParams = GuardParams()) -> None:
        self.params = params
        self._half_footprint = np.asarray(footprint, dtype=float) / 2.0

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Distance (m) of each (N, 2) base-frame point from the footprint (0 inside it)."""
        outside = np.maximum(np.abs(np.asarray(points, dtype=float)) - self._half_footprint, 0.0)
        return np.hypot(outside[..., 0], outside[..., 1])

    def threat(self, points: np.ndarray, linear: float, angular: float) -> Optional[Threat]:
        """The first return that driving (linear m/s, angular rad/s) for the horizon would bring within the margin
        and nearer than it is now, or None: the command is safe."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        if len(points) == 0:
            return None
        horizon = self.params.horizon
        steps = max(1, math.ceil(max(abs(linear) * horizon / SWEEP_STEP[0], abs(angular) * horizon / SWEEP_STEP[1])))
        times = horizon * np.arange(1, steps + 1) / steps
        headings = angular * times
        if abs(angular) > 1e-9:
            xs = linear / angular * np.sin(headings)
            ys = linear / angular * (1.0 - np.cos(headings))
        else:
            xs, ys = linear * times, np.zeros_like(times)
        # Every point in the frame of every pose of the sweep: (steps, N, 2).
        dx = points[None, :, 0] - xs[:, None]
        dy = points[None, :, 1] - ys[:, None]
        cos, sin = np.cos(headings)[:, None], np.sin(headings)[:, None]
        local = np.stack([cos * dx + sin * dy, -sin * dx + cos * dy], axis=-1)
        now = self.clearance(points)
        ahead = self.clearance(local)
        hit = (ahead <= self.params.margin) & (ahead < now[None, :] - ALLOWED_APPROACH)
        if not hit.any():
            return None
        first_step = int(np.argmax(hit.any(axis=1)))
        index = int(np.argmin(np.where(hit[first_step], ahead[first_step], np.inf)))
        return Threat((float(points[index, 0]), float(points[index, 1])), float(now[index]),
                      float(times[first_step]))
