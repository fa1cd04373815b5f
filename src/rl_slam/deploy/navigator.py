"""One navigation goal at a time for a trained policy on a robot: what it observes, what it commands, when it ends.

The pose is the robot's own estimate (odometry, or a localizer's), the only one a real robot has; the goal is judged
on it. The observation is NavEnv's, so the policy sees what it saw in training."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Optional, Sequence, Tuple

import numpy as np

from rl_slam.eval.goal_execution import ABORTED, SUCCEEDED, GoalVerdict, action_to_command, policy_observation
from rl_slam.sim.lidar import LidarParams
from rl_slam.sim.odometry import Pose2D


@dataclass(frozen=True)
class NavigatorParams:
    goal_tolerance: float = 0.1
    """A goal succeeds when the estimated pose is this close to it (m): half the simulator's d_min (0.2), so that
    an estimate some centimetres off still stops the robot within d_min of the goal."""
    max_duration: float = 120.0
    """Seconds after which a goal is aborted; 0: none."""

    def __post_init__(self) -> None:
        if self.goal_tolerance <= 0.0:
            raise ValueError(f"goal_tolerance must be > 0, got {self.goal_tolerance}")
        if self.max_duration < 0.0:
            raise ValueError(f"max_duration must be >= 0, got {self.max_duration}")


class PolicyNavigator:
    """Drives a deterministic actor (rl_slam.eval.runner.load_actor) to one goal after another."""

    def __init__(self, agent: Any, lidar: LidarParams, params: NavigatorParams = NavigatorParams()) -> None:
        self.agent, self.lidar, self.params = agent, lidar, params
        self.goal: Optional[Tuple[float, float]] = None
        self._started_s = 0.0

    def start(self, goal: Sequence[float], now_s: float) -> None:
        self.goal, self._started_s = (float(goal[0]), float(goal[1])), now_s

    def verdict(self, pose: Pose2D, now_s: float) -> Optional[GoalVerdict]:
        """How the goal ends at this pose and time, or None while it is still being driven to."""
        if self.goal is None:
            raise RuntimeError("no goal: call start() first")
        distance = math.dist(pose[:2], self.goal)
        elapsed = now_s - self._started_s
        if distance <= self.params.goal_tolerance:
            return GoalVerdict(SUCCEEDED, f"goal reached after {elapsed:.1f} s, {distance:.3f} m from it")
        if self.params.max_duration and elapsed >= self.params.max_duration:
            return GoalVerdict(ABORTED, f"goal not reached within {self.params.max_duration:.0f} s "
                                        f"({distance:.2f} m left)")
        return None

    def command(self, policy_ranges: np.ndarray, pose: Pose2D, velocity: Sequence[float]) -> Tuple[float, float]:
        """(v m/s, w rad/s) for the policy's scan (ScanAdapter.adapt), the pose and the executed velocity."""
        if self.goal is None:
            raise RuntimeError("no goal: call start() first")
        state = policy_observation(policy_ranges, self.lidar, pose, velocity, self.goal)
        limits = self.agent.params
        return action_to_command(self.agent.act(state, explore=False), limits.max_linear_speed,
                                 limits.max_angular_speed)
