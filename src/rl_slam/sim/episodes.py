"""Episode starts and goals over free space, with a collision-free path guaranteed between them."""

from __future__ import annotations

import heapq
import math
from collections import deque
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np

from .odometry import Pose2D
from .world import World


class EpisodeError(ValueError):
    """A start or goal that cannot be used; the message says why."""


class FreeSpaceGrid:
    """Cells whose centre clears every obstacle by the robot radius plus half a cell diagonal.

    That margin makes the grid conservative: the straight segment between two 8-adjacent free cells, and from a
    point to the centre of its own free cell, clears the obstacles by the robot radius everywhere. Hence any two
    points in free cells of one connected component are joined by a collision-free path.
    """

    def __init__(self, world: World, robot_radius: float, resolution: float = 0.05) -> None:
        self.world = world
        self.resolution = resolution
        self.robot_radius = robot_radius
        self.clearance = robot_radius + resolution * math.sqrt(2.0) / 2.0
        self.free = ~world.occupancy_grid(resolution, inflation=self.clearance)
        self.labels = _label_components(self.free)

    def cell(self, xy: Sequence[float]) -> Tuple[int, int]:
        hx, hy = self.world.half_extent
        return (int(math.floor((xy[1] + hy) / self.resolution)), int(math.floor((xy[0] + hx) / self.resolution)))

    def cell_center(self, cell: Tuple[int, int]) -> Tuple[float, float]:
        hx, hy = self.world.half_extent
        return (-hx + (cell[1] + 0.5) * self.resolution, -hy + (cell[0] + 0.5) * self.resolution)

    def component(self, xy: Sequence[float]) -> int:
        """Label of the free region containing xy; 0 if xy is not in a free cell."""
        row, col = self.cell(xy)
        if not (0 <= row < self.free.shape[0] and 0 <= col < self.free.shape[1]):
            return 0
        return int(self.labels[row, col])

    def standing_problem(self, what: str, xy: Sequence[float]) -> Optional[str]:
        """Why the robot cannot stand at xy (not finite, outside the room, inside an obstacle, too close to one),
        or None if it can; `what` names the point in the message."""
        problem = self.world.point_problem(what, xy)
        if problem is not None:
            return problem
        if self.component(xy) == 0:
            clearance = float(self.world.signed_distance(xy)[0])
            return (f"{what} ({xy[0]:.3f}, {xy[1]:.3f}) is {clearance:.3f} m from an obstacle: the robot needs "
                    f"{self.clearance:.3f} m to stand there")
        return None

    def plan(self, start: Sequence[float], goal: Sequence[float]) -> Optional[List[Tuple[float, float]]]:
        """Shortest 8-connected path of cell centres from start to goal (A*), or None if they are not connected."""
        if self.component(start) == 0 or self.component(start) != self.component(goal):
            return None
        source, target = self.cell(start), self.cell(goal)
        rows, cols = self.free.shape
        cost = {source: 0.0}
        parent = {source: source}
        frontier = [(0.0, source)]
        while frontier:
            _, current = heapq.heappop(frontier)
            if current == target:
                break
            for dr, dc, step in _NEIGHBOURS:
                nxt = (current[0] + dr, current[1] + dc)
                if not (0 <= nxt[0] < rows and 0 <= nxt[1] < cols) or not self.free[nxt]:
                    continue
                new_cost = cost[current] + step
                if new_cost < cost.get(nxt, math.inf):
                    cost[nxt] = new_cost
                    parent[nxt] = current
                    heuristic = math.hypot(nxt[0] - target[0], nxt[1] - target[1])
                    heapq.heappush(frontier, (new_cost + heuristic, nxt))
        cells = [target]
        while cells[-1] != source:
            cells.append(parent[cells[-1]])
        return [tuple(start[:2])] + [self.cell_center(c) for c in reversed(cells)] + [tuple(goal[:2])]


_NEIGHBOURS = [(dr, dc, math.hypot(dr, dc)) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]


def _label_components(free: np.ndarray) -> np.ndarray:
    """8-connected component labels (1, 2, ...) of the True cells; 0 elsewhere."""
    labels = np.zeros(free.shape, dtype=np.int32)
    rows, cols = free.shape
    next_label = 0
    for seed in zip(*np.nonzero(free)):
        if labels[seed]:
            continue
        next_label += 1
        labels[seed] = next_label
        queue = deque([seed])
        while queue:
            r, c = queue.popleft()
            for dr, dc, _ in _NEIGHBOURS:
                nr, nc = r + dr, c + dc
                if 0 <= nr < rows and 0 <= nc < cols and free[nr, nc] and not labels[nr, nc]:
                    labels[nr, nc] = next_label
                    queue.append((nr, nc))
    return labels


@dataclass(frozen=True)
class Episode:
    index: int
    start: Pose2D
    goal: Tuple[float, float]


class EpisodeSampler:
    """Draws starts (x, y, yaw) and goals uniformly over free space, goal reachable from start and at least
    `min_goal_distance` away in a straight line. The same seed gives the same sequence of episodes."""

    _MAX_TRIES = 10000

    def __init__(self, grid: FreeSpaceGrid, min_goal_distance: float, seed: int = 0) -> None:
        self.grid = grid
        self.min_goal_distance = min_goal_distance
        self.seed(seed)

    def seed(self, seed: int) -> None:
        self._rng = np.random.default_rng(seed)

    def sample(self) -> Tuple[Pose2D, Tuple[float, float]]:
        # Rejection sampling of the pair: uniform over all (start, goal) pairs that qualify, also where the free
        # space falls apart into regions (a large robot in a cluttered room).
        for _ in range(self._MAX_TRIES):
            start_xy, goal = self._free_point(), self._free_point()
            if (self.grid.component(goal) == self.grid.component(start_xy)
                    and math.dist(goal, start_xy) >= self.min_goal_distance):
                yaw = float(self._rng.uniform(-math.pi, math.pi))
                return (start_xy[0], start_xy[1], yaw), goal
        raise EpisodeError(f"no start and goal at least {self.min_goal_distance} m apart are connected in "
                           f"'{self.grid.world.name}'")

    def _free_point(self) -> Tuple[float, float]:
        hx, hy = self.grid.world.half_extent
        for _ in range(self._MAX_TRIES):
            point = (float(self._rng.uniform(-hx, hx)), float(self._rng.uniform(-hy, hy)))
            if self.grid.component(point):
                return point
        raise EpisodeError(f"'{self.grid.world.name}' has no free space for a robot of radius "
                           f"{self.grid.robot_radius:.2f} m")
