"""A real robot's laser scan as the policy's simulated scanner would have seen it.

The policy learned on 40 beams over 180 degrees, 0.2 to 2 m, cast from the training robot's laser mount
(rl_slam.sim.lidar.AGENT_LIDAR). A real scanner has its own beam count, field of view, range limits and mount. The
adapter places every return of the real scan in the base frame, drops those inside the robot's footprint (the
simulated scanner cannot see its own body; a real one sees its mounts and bumpers), and gives each policy beam the
nearest return within its angular sector as seen from the training mount. The nearest return of a sector, not the
one real beam closest to the policy beam's direction: a chair leg between two policy beams is then not missed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence, Tuple

import numpy as np

from rl_slam.sim.lidar import LidarParams


@dataclass(frozen=True)
class ScanGeometry:
    """What a sensor_msgs/LaserScan says about its beams, beside the ranges themselves."""

    angle_min: float
    angle_increment: float
    num_ranges: int
    range_min: float
    range_max: float


class ScanAdapter:
    """Re-projects scans of one geometry and mount into the policy's scanner (REP 117 ranges out)."""

    def __init__(self, geometry: ScanGeometry, laser_xy: Tuple[float, float], laser_rotation: np.ndarray,
                 policy_lidar: LidarParams, policy_mount_xy: Tuple[float, float],
                 footprint: Tuple[float, float]) -> None:
        """laser_xy and laser_rotation: the real scanner in the base frame, the rotation as the 2 x 2 upper-left
        block of the 3-D one (a scanner mounted upside down mirrors its beams); policy_mount_xy: the training
        robot's laser mount in the base frame; footprint: (length, width) of the box centred on the base frame
        whose returns are the robot itself. Raises ValueError for a scan geometry that is unusable or does not
        cover the policy's field of view and range."""
        if geometry.num_ranges < 1:
            raise ValueError("the scan has no ranges")
        if not (math.isfinite(geometry.angle_min) and math.isfinite(geometry.angle_increment)) or (
                geometry.num_ranges > 1 and geometry.angle_increment == 0.0):
            raise ValueError(f"the scan's angles are unusable (angle_min {geometry.angle_min}, angle_increment "
                             f"{geometry.angle_increment})")
        if geometry.range_max < policy_lidar.max_range:
            raise ValueError(f"the scan reaches {geometry.range_max:g} m, the policy looks {policy_lidar.max_range:g} "
                             f"m far: beyond the scanner's reach it would see free space")
        self.geometry = geometry
        self.policy_lidar = policy_lidar
        self._mount = np.asarray(policy_mount_xy, dtype=float)
        self._half_footprint = np.asarray(footprint, dtype=float) / 2.0
        angles = geometry.angle_min + geometry.angle_increment * np.arange(geometry.num_ranges)
        self._laser_xy = np.asarray(laser_xy, dtype=float)
        self._directions = np.stack([np.cos(angles), np.sin(angles)], axis=1) @ np.asarray(laser_rotation).T
        self._check_coverage()

    def _check_coverage(self) -> None:
        """Every policy beam's direction must lie within half a real increment of a real beam (directions seen
        from the real scanner: the two mounts are centimetres apart, so parallax is ignored here)."""
        real = np.arctan2(self._directions[:, 1], self._directions[:, 0])
        policy = self.policy_lidar.angles()
        gap = np.abs(np.angle(np.exp(1j * (policy[:, None] - real[None, :])))).min(axis=1)
        covered = gap <= abs(self.geometry.angle_increment) / 2.0 + 1e-6
        if not np.all(covered):
            seen = np.degrees(policy[covered])
            view = f"{seen.min():.0f} to {seen.max():.0f} deg" if len(seen) else "none of it"
            raise ValueError(f"the scan covers {int(covered.sum())} of the policy's {len(policy)} beams ({view} of "
                             f"its {math.degrees(self.policy_lidar.fov):.0f}-degree view): the policy needs a "
                             f"scanner that sees its whole field of view")

    def points(self, ranges: Sequence[float]) -> np.ndarray:
        """The scan's returns as (N, 2) points in the base frame, without those inside the robot's footprint."""
        ranges = np.asarray(ranges, dtype=float)
        if ranges.shape != (self.geometry.num_ranges,):
            raise ValueError(f"the scan has {ranges.size} ranges where its angles give {self.geometry.num_ranges}")
        g = self.geometry
        # REP 117: NaN is an invalid reading and finite values outside [range_min, range_max] are to be discarded;
        # -inf says something is closer than range_min, so it stands as a return at range_min.
        valid = np.isfinite(ranges) & (ranges >= g.range_min) & (ranges <= g.range_max)
        distance = np.where(np.isneginf(ranges), g.range_min, ranges)
        keep = valid | np.isneginf(ranges)
        points = self._laser_xy + self._directions[keep] * distance[keep, None]
        return points[np.any(np.abs(points) > self._half_footprint, axis=1)]  # not the robot itself

    def adapt(self, ranges: Sequence[float]) -> np.ndarray:
        """The policy's ranges (REP 117: +inf no return within its max range, -inf closer than its min range)."""
        return self.adapt_points(self.points(ranges))

    def adapt_points(self, points: np.ndarray) -> np.ndarray:
        """adapt() of the returns points() gave."""
        relative = points - self._mount
        beam_range = np.hypot(relative[:, 0], relative[:, 1])
        lidar = self.policy_lidar
        increment = lidar.angle_increment if lidar.num_beams > 1 else lidar.fov
        index = np.rint((np.arctan2(relative[:, 1], relative[:, 0]) - lidar.angle_min) / increment).astype(int)
        if math.isclose(lidar.fov, 2.0 * math.pi):
            index %= lidar.num_beams
        inside = (index >= 0) & (index < lidar.num_beams)
        nearest = np.full(lidar.num_beams, np.inf)
        np.minimum.at(nearest, index[inside], beam_range[inside])
        nearest[nearest > lidar.max_range] = np.inf
        nearest[nearest < lidar.min_range] = -np.inf
        return nearest
