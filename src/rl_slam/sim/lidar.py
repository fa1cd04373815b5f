"""A planar laser scanner by ray casting in PyBullet, with sensor_msgs/LaserScan range conventions (REP 117)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Tuple

import numpy as np


@dataclass(frozen=True)
class LidarParams:
    num_beams: int = 40
    """Number of beams, spread evenly over the field of view."""
    fov: float = math.pi
    """Field of view (rad), centred on the laser's x axis. With 2*pi the last beam stops one increment short of
    the first, as a spinning scanner reports."""
    min_range: float = 0.2
    """Readings below this (m) are reported as -inf (REP 117: too close to measure)."""
    max_range: float = 2.0
    """Readings beyond this (m), and beams with no return, are reported as +inf."""
    noise_std: float = 0.01
    """Standard deviation (m) of the Gaussian noise added to every return."""

    def __post_init__(self) -> None:
        if self.num_beams < 1:
            raise ValueError(f"num_beams must be >= 1, got {self.num_beams}")
        if not 0.0 < self.fov <= 2.0 * math.pi:
            raise ValueError(f"fov must be in (0, 2*pi], got {self.fov}")
        if not 0.0 <= self.min_range < self.max_range:
            raise ValueError(f"need 0 <= min_range < max_range, got {self.min_range} and {self.max_range}")
        if self.noise_std < 0.0:
            raise ValueError(f"noise_std must be >= 0, got {self.noise_std}")

    @property
    def angle_increment(self) -> float:
        if self.num_beams == 1:
            return 0.0
        full_circle = math.isclose(self.fov, 2.0 * math.pi)
        return self.fov / (self.num_beams if full_circle else self.num_beams - 1)

    @property
    def angle_min(self) -> float:
        return -self.fov / 2.0 if self.num_beams > 1 else 0.0

    @property
    def angle_max(self) -> float:
        return self.angle_min + (self.num_beams - 1) * self.angle_increment

    def angles(self) -> np.ndarray:
        return self.angle_min + np.arange(self.num_beams) * self.angle_increment


# The agent's view (the paper): 40 beams over 180 degrees, 0.2 to 2 m.
AGENT_LIDAR = LidarParams(num_beams=40, fov=math.pi, min_range=0.2, max_range=2.0, noise_std=0.01)
# What the mapper gets: a 360-degree, 1-degree scanner (RPLIDAR A2 class) with a useful range for a 5.5 m room.
MAPPER_LIDAR = LidarParams(num_beams=360, fov=2.0 * math.pi, min_range=0.15, max_range=8.0, noise_std=0.01)


def to_observation(ranges: np.ndarray, params: LidarParams) -> np.ndarray:
    """Ranges as an agent sees them: no return (+inf, NaN) reads max_range, too close (-inf) reads min_range."""
    out = np.nan_to_num(np.asarray(ranges, dtype=np.float32), nan=params.max_range, posinf=params.max_range,
                        neginf=params.min_range)
    return np.clip(out, params.min_range, params.max_range)


class Lidar:
    """Casts the beams of one scanner mounted on a robot body with `rayTestBatch`.

    Rays start just outside the robot's own collision box: PyBullet rays that begin inside a shape cost about 5x
    more, and a real scanner does not see its own body either.
    """

    _EXIT_MARGIN = 1e-3

    def __init__(self, client, params: LidarParams, mount_xy: Tuple[float, float], footprint: Tuple[float, float],
                 rng: np.random.Generator) -> None:
        self._client = client
        self.params = params
        self._rng = rng
        angles = params.angles()
        self._cos, self._sin = np.cos(angles), np.sin(angles)
        self._start = _box_exit_distance(mount_xy, footprint, self._cos, self._sin) + self._EXIT_MARGIN
        if np.any(self._start >= params.max_range):
            raise ValueError("max_range does not reach past the robot's own footprint")
        self.mount_xy = mount_xy

    def scan(self, base_pose: Tuple[float, float, float], height: float) -> np.ndarray:
        """Ranges (m) of every beam for the robot at base_pose = (x, y, yaw), REP 117 conventions."""
        x, y, yaw = base_pose
        c, s = math.cos(yaw), math.sin(yaw)
        ox = x + c * self.mount_xy[0] - s * self.mount_xy[1]
        oy = y + s * self.mount_xy[0] + c * self.mount_xy[1]
        dx = c * self._cos - s * self._sin
        dy = s * self._cos + c * self._sin
        z = np.full_like(dx, height)
        start, end = self._start, self.params.max_range
        ray_from = np.stack([ox + dx * start, oy + dy * start, z], axis=1)
        ray_to = np.stack([ox + dx * end, oy + dy * end, z], axis=1)
        hits = self._client.rayTestBatch(ray_from.tolist(), ray_to.tolist(), numThreads=1)
        fraction = np.fromiter((hit[2] if hit[0] >= 0 else np.inf for hit in hits), dtype=float, count=len(hits))
        ranges = start + fraction * (end - start)
        if self.params.noise_std > 0.0:
            ranges = ranges + self._rng.normal(0.0, self.params.noise_std, size=ranges.shape)
        ranges[ranges > self.params.max_range] = np.inf
        ranges[ranges < self.params.min_range] = -np.inf
        return ranges


def _box_exit_distance(origin: Tuple[float, float], footprint: Tuple[float, float], cos: np.ndarray,
                       sin: np.ndarray) -> np.ndarray:
    """Distance along each direction from `origin` to the boundary of the centred box `footprint` (length, width)."""
    half = np.asarray(footprint) / 2.0
    distance = np.full(cos.shape, np.inf)
    for component, position, bound in ((cos, origin[0], half[0]), (sin, origin[1], half[1])):
        with np.errstate(divide="ignore"):
            positive = (bound - position) / component
            negative = (-bound - position) / component
        distance = np.minimum(distance, np.where(component > 0, positive, np.where(component < 0, negative, np.inf)))
    return np.maximum(distance, 0.0)
