"""Goals a map says the robot cannot reach: outside the map, or where an obstacle leaves no room for the robot.

The policy is map-less and would drive towards such a goal until its time ran out; where a map is published (a
mapper's, or map_server's), the navigator refuses the goal at once, as move_base does with its costmap. A goal is
refused when an occupied cell lies within the robot's inscribed radius of it (costmap_2d's "inscribed" cost: the
footprint overlaps the obstacle in every heading). Unknown cells are not obstacles: the policy may drive into
what the map has not seen."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from rl_slam.sim.odometry import Pose2D

DEFAULT_OCCUPIED_THRESHOLD = 65
"""Cells at or above this occupancy (0-100) are obstacles: map_server's occupied_thresh 0.65."""


@dataclass(frozen=True)
class GridMap:
    """A nav_msgs/OccupancyGrid's content: row-major cells, row 0 at the origin, -1 unknown, else 0-100."""

    cells: np.ndarray
    """(height, width) occupancy values."""
    resolution: float
    """m per cell."""
    origin: Pose2D
    """The corner of cell (0, 0) in the map's frame, and the grid's rotation there."""

    @classmethod
    def from_message_fields(cls, data: Sequence[int], width: int, height: int, resolution: float,
                            origin: Pose2D) -> "GridMap":
        """Raises ValueError for a grid whose fields do not fit together."""
        if width < 1 or height < 1:
            raise ValueError(f"the map has {width} x {height} cells")
        if len(data) != width * height:
            raise ValueError(f"the map has {len(data)} cells where width x height is {width} x {height}")
        if not (math.isfinite(resolution) and resolution > 0.0):
            raise ValueError(f"the map's resolution is {resolution}")
        if not all(math.isfinite(value) for value in origin):
            raise ValueError(f"the map's origin {tuple(origin)} is not finite")
        return cls(np.asarray(data, dtype=np.int16).reshape(height, width), float(resolution), tuple(origin))

    def goal_problem(self, goal: Sequence[float], inscribed_radius: float,
                     occupied_threshold: int = DEFAULT_OCCUPIED_THRESHOLD) -> Optional[str]:
        """Why the robot cannot reach a goal at (x, y) in the map's frame, or None."""
        ox, oy, yaw = self.origin
        dx, dy = goal[0] - ox, goal[1] - oy
        # The goal in the grid's own axes (m from the corner of cell (0, 0)).
        gx = math.cos(yaw) * dx + math.sin(yaw) * dy
        gy = -math.sin(yaw) * dx + math.cos(yaw) * dy
        height, width = self.cells.shape
        if not (0.0 <= gx < width * self.resolution and 0.0 <= gy < height * self.resolution):
            return f"it lies outside the map ({width} x {height} cells of {self.resolution:g} m)"
        reach = int(math.ceil(inscribed_radius / self.resolution)) + 1
        column, row = int(gx // self.resolution), int(gy // self.resolution)
        rows = slice(max(row - reach, 0), min(row + reach + 1, height))
        columns = slice(max(column - reach, 0), min(column + reach + 1, width))
        occupied_rows, occupied_columns = np.nonzero(self.cells[rows, columns] >= occupied_threshold)
        if len(occupied_rows) == 0:
            return None
        # Distance from the goal to the nearest point of each occupied cell's square.
        centre_x = (occupied_columns + columns.start + 0.5) * self.resolution
        centre_y = (occupied_rows + rows.start + 0.5) * self.resolution
        half = self.resolution / 2.0
        distance = np.hypot(np.maximum(np.abs(centre_x - gx) - half, 0.0),
                            np.maximum(np.abs(centre_y - gy) - half, 0.0))
        nearest = float(distance.min())
        if nearest == 0.0:
            return "it lies in an occupied cell of the map"
        if nearest < inscribed_radius:
            return (f"an occupied cell of the map lies {nearest:.2f} m from it: the robot needs "
                    f"{inscribed_radius:.2f} m to its sides")
        return None
