"""The paper's navigation task as a gymnasium.Env, ROS-free: simulator core + reward core + a MapSource.

Observation (44, float32): 40 laser ranges (m, 0.2-2, no return reads 2), goal distance (m) and bearing (rad) from
the odometry pose (what a map-less robot knows), and the last executed action (v m/s, w rad/s).
Action (2): normalised, linear in [0, 1], angular in [-1, 1]; scaled to the actuator limits (0.25 m/s, 1 rad/s).
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Tuple

import gymnasium
import numpy as np

from rl_slam.reward.params import RewardParams
from rl_slam.reward.reward_fn import compute_reward, occupied_cells_in_view
from rl_slam.sim.lidar import AGENT_LIDAR, LidarParams, to_observation
from rl_slam.sim.navigation import EpisodeParams, NavigationSim, Outcome
from rl_slam.sim.odometry import OdometryNoise
from rl_slam.sim.robot import ROSBOT, RobotModel
from rl_slam.sim.simulator import Simulator
from rl_slam.sim.world import World

from .map_source import GroundTruthMap, MapSource


GOAL_DISTANCE_SCALE = 5.0
"""m: goal distances enter the networks divided by this (of the order of the paper's 5.5 m x 4 m rooms)."""


def observation_scale(lidar: LidarParams = AGENT_LIDAR, max_linear_speed: float = 0.25,
                      max_angular_speed: float = 1.0) -> np.ndarray:
    """What the agent divides each observation component by, so that every network input is of order 1: ranges by
    the laser's maximum range, the goal distance by GOAL_DISTANCE_SCALE, its bearing by pi, the last velocities by
    their limits (the raw observation mixes m, rad and m/s of very different ranges)."""
    return np.concatenate([np.full(lidar.num_beams, lidar.max_range), [GOAL_DISTANCE_SCALE, math.pi],
                           [max_linear_speed, max_angular_speed]]).astype(np.float32)


def goal_polar(pose, goal) -> Tuple[float, float]:
    dx, dy = goal[0] - pose[0], goal[1] - pose[1]
    bearing = math.atan2(dy, dx) - pose[2]
    return math.hypot(dx, dy), math.atan2(math.sin(bearing), math.cos(bearing))


def speed_caps(params: Any) -> Dict[str, float]:
    """NavEnv's speed keyword arguments for a policy of these DDPGParams: the speeds its normalised actions mean."""
    return {"max_linear_speed": params.max_linear_speed, "max_angular_speed": params.max_angular_speed}


class NavEnv(gymnasium.Env):
    metadata = {"render_modes": []}

    def __init__(self, world: World, robot: RobotModel = ROSBOT, reward: RewardParams = RewardParams(),
                 episode: EpisodeParams = EpisodeParams(), map_source: Optional[MapSource] = None,
                 lidar: LidarParams = AGENT_LIDAR, odometry_noise: OdometryNoise = OdometryNoise(),
                 max_linear_speed: float = 0.25, max_angular_speed: float = 1.0, seed: int = 0) -> None:
        self.map_source = map_source if map_source is not None else GroundTruthMap(world)
        self.simulator = Simulator(world, robot, {"agent": lidar, **self.map_source.lidars}, odometry_noise,
                                   seed=seed)
        self.nav = NavigationSim(self.simulator, episode, seed=seed)
        self.reward_params = reward
        self.lidar = lidar
        self.action_scale = np.array([max_linear_speed, max_angular_speed])
        high = np.concatenate([np.full(lidar.num_beams, lidar.max_range), [np.hypot(*world.size), math.pi],
                               self.action_scale]).astype(np.float32)
        low = np.concatenate([np.full(lidar.num_beams, lidar.min_range), [0.0, -math.pi],
                              [0.0, -max_angular_speed]]).astype(np.float32)
        self.observation_space = gymnasium.spaces.Box(low, high, dtype=np.float32)
        self.action_space = gymnasium.spaces.Box(np.array([0.0, -1.0], np.float32), np.array([1.0, 1.0], np.float32))
        self._last_velocity = np.zeros(2)

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        options = options or {}
        episode = self.nav.reset(seed=seed, start=options.get("start"), goal=options.get("goal"))
        self.map_source.start_episode(self.simulator)
        self._last_velocity = np.zeros(2)
        return self._observation(), {"start": episode.start, "goal": episode.goal, "episode": episode.index}

    def set_goal(self, goal) -> np.ndarray:
        """Switches the running episode to a new goal without moving the robot (goals visited in sequence) and
        returns the observation towards it; the last velocity stays, as the robot is still moving. Raises
        EpisodeError for a goal the robot cannot reach from where it is."""
        self.nav.set_goal(goal)
        return self._observation()

    def step(self, action):
        action = np.clip(np.asarray(action, dtype=np.float64), self.action_space.low, self.action_space.high)
        command = action * self.action_scale
        result = self.nav.step(float(command[0]), float(command[1]))
        self._last_velocity = np.asarray(self.simulator.velocity)
        self.map_source.observe(self.simulator)
        pose = self.map_source.pose(self.simulator)
        distance, _ = goal_polar(pose, self.nav.episode.goal)
        occupied = occupied_cells_in_view(self.map_source.occupied_cells(), pose, self.reward_params)
        terms = compute_reward(distance, result.outcome, occupied, self.map_source.confidence(), self.reward_params)
        terminated = result.outcome in (Outcome.REACHED, Outcome.COLLIDED)
        truncated = result.outcome == Outcome.TIMED_OUT
        info = {"outcome": result.outcome, "terms": terms, "map_confidence": self.map_source.confidence()}
        return self._observation(), terms.total, terminated, truncated, info

    def known_world(self) -> Tuple[World, RobotModel, float]:
        """The world, robot and control period simulated, for a planner on the known map (the baseline)."""
        return self.simulator.world, self.simulator.robot, self.simulator.control_period

    def true_state(self) -> Tuple[Tuple[float, float, float], Tuple[float, float]]:
        """The true pose (x, y, yaw) and executed velocity (v m/s, w rad/s): for the baseline, never the policy."""
        return self.simulator.pose, self.simulator.velocity

    def save_state(self) -> Optional[bytes]:
        """What a training checkpoint keeps beside the agent: the map source's (RbpfMap: the live map)."""
        return self.map_source.save_state()

    def load_state(self, state: bytes) -> None:
        self.map_source.load_state(state)

    def _observation(self) -> np.ndarray:
        ranges = to_observation(self.simulator.scan("agent"), self.lidar)
        distance, bearing = goal_polar(self.simulator.odometry.pose, self.nav.episode.goal)
        return np.concatenate([ranges, [distance, bearing], self._last_velocity]).astype(np.float32)

    def close(self) -> None:
        self.simulator.close()
        self.map_source.close()
