"""Where the reward's map comes from: the map posterior (occupied cells, confidence P) and the pose estimate."""

from __future__ import annotations

from typing import Mapping, Optional, Tuple

import numpy as np

from rl_slam.sim.lidar import LidarParams
from rl_slam.sim.simulator import Simulator
from rl_slam.sim.world import World


class MapSource:
    """What the reward needs of a map: occupied cells, the confidence P and the robot's pose. Through ROS the
    mapper provides them (reward_server_node); without ROS, RbpfMap runs the same mapper core, and GroundTruthMap
    stands in for a converged mapper."""

    lidars: Mapping[str, LidarParams] = {}
    """Scanners the simulator must carry for this source, beyond the agent's, by name."""

    def start_episode(self, simulator: Simulator) -> None:
        """The robot has just been placed at its episode's start."""

    def observe(self, simulator: Simulator) -> None:
        """The simulator has just made a step."""

    def close(self) -> None:
        """Frees what the source holds."""

    def save_state(self) -> Optional[bytes]:
        """What a training checkpoint keeps of the source for a resumed run (a live map), or None: nothing."""
        return None

    def load_state(self, state: bytes) -> None:
        """Goes on from what save_state gave, in this process or another."""

    def occupied_cells(self) -> np.ndarray:
        """(N, 2) centres (m) of the cells the map holds occupied, in the frame of pose()."""
        raise NotImplementedError

    def confidence(self) -> float:
        """P in [0.5, 1]."""
        raise NotImplementedError

    def pose(self, simulator: Simulator) -> Tuple[float, float, float]:
        """The pose the reward uses for the goal distance."""
        raise NotImplementedError


class GroundTruthMap(MapSource):
    """The world's true obstacle surfaces as occupied cells, with a fixed confidence, and the true pose: what a
    converged mapper would give. For fast tests and for the standard reward (which ignores the map)."""

    def __init__(self, world: World, resolution: float = 0.05, confidence: float = 1.0) -> None:
        xs, ys = world.grid_centers(resolution)
        gx, gy = np.meshgrid(xs, ys)
        centres = np.stack([gx.ravel(), gy.ravel()], axis=1)
        sdf = world.signed_distance(centres)
        # A laser sees surfaces: cells within one cell of an obstacle's boundary, on its inside.
        self._cells = centres[(sdf <= 0.0) & (sdf > -resolution)]
        edge = np.abs(centres[:, 0]) > world.half_extent[0] - resolution
        edge |= np.abs(centres[:, 1]) > world.half_extent[1] - resolution
        self._cells = np.concatenate([self._cells, centres[edge]])  # the outer walls lie just outside the grid
        self._confidence = confidence

    def occupied_cells(self) -> np.ndarray:
        return self._cells

    def confidence(self) -> float:
        return self._confidence

    def pose(self, simulator: Simulator) -> Tuple[float, float, float]:
        return simulator.pose
