"""ROS-free rules of the move_base action server and of the evaluator that drives it (rl_slam.nodes.move_base_server,
rl_slam.nodes.evaluator): when a navigation goal ends and how, what the policy observes and how its action becomes a
command, and what an episode's trajectory measures. They follow NavEnv and the ROS-free runner, so that a planner
scores the same through the action interface as in `rosrun rl_slam evaluate`."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np

from rl_slam.env.nav_env import goal_polar
from rl_slam.sim.lidar import LidarParams, to_observation
from rl_slam.sim.navigation import EpisodeParams
from rl_slam.sim.odometry import Pose2D
from rl_slam.sim.outcome import Outcome
from rl_slam.sim.world import World

SUCCEEDED = "succeeded"
ABORTED = "aborted"
SAME_GOAL_M = 1e-3
"""The bridge's episode goal is the action's goal when they lie this close (m): target files hold millimetres."""


def server_goal_tolerance(bridge_goal_tolerance: float) -> float:
    """The action server's default goal tolerance (m): the bridge's episode/goal_tolerance, so that the server and
    the bridge agree when a goal is reached; where the bridge's episodes do not end at their goal (0: a planner
    decides for itself) the paper's d_min, EpisodeParams' default."""
    return bridge_goal_tolerance if bridge_goal_tolerance > 0.0 else EpisodeParams.goal_tolerance


@dataclass(frozen=True)
class GoalVerdict:
    """How a goal ends: state SUCCEEDED or ABORTED, and the text that goes with the action's result."""

    state: str
    text: str


def judge_goal(position: Sequence[float], goal: Sequence[float], goal_tolerance: float, actions: int,
               max_actions: int, bridge_outcome: Outcome, bridge_goal: Sequence[float]) -> Optional[GoalVerdict]:
    """The verdict on a goal after `actions` actions, or None while it is still being driven to.

    position: the robot's (x, y) (m), true where the simulator publishes it; bridge_outcome and bridge_goal: the
    simulator's episode, judged by the simulator on the true pose. Succeeded: within goal_tolerance of the goal, or
    the episode reached this same goal. Aborted: a collision; the episode ended otherwise (timed out, or reached a
    goal other than this one: either way the simulator holds the robot until the next reset); max_actions executed.
    A collision wins over a reached goal, as in the simulator."""
    distance = math.dist(position[:2], goal[:2])
    if bridge_outcome == Outcome.COLLIDED:
        return GoalVerdict(ABORTED, f"collision after {actions} actions")
    same_goal = math.dist(bridge_goal[:2], goal[:2]) <= SAME_GOAL_M
    if distance <= goal_tolerance or (bridge_outcome == Outcome.REACHED and same_goal):
        return GoalVerdict(SUCCEEDED, f"goal reached after {actions} actions, {distance:.3f} m from it")
    if bridge_outcome == Outcome.TIMED_OUT:
        return GoalVerdict(ABORTED, f"the simulator's episode timed out after {actions} actions")
    if bridge_outcome == Outcome.REACHED:
        return GoalVerdict(ABORTED, f"the simulator's episode reached its own goal ({bridge_goal[0]:.2f}, "
                                    f"{bridge_goal[1]:.2f}), not this one: reset the episode first")
    if actions >= max_actions:
        return GoalVerdict(ABORTED, f"{max_actions} actions without reaching the goal ({distance:.2f} m left)")
    return None


def policy_observation(ranges: Sequence[float], lidar: LidarParams, odom_pose: Pose2D, velocity: Sequence[float],
                       goal: Sequence[float]) -> np.ndarray:
    """NavEnv's 44-value observation: the scan as the agent sees it, goal distance and bearing from the odometry
    pose, and the executed (v, w)."""
    distance, bearing = goal_polar(odom_pose, goal)
    return np.concatenate([to_observation(np.asarray(ranges), lidar), [distance, bearing],
                           velocity]).astype(np.float32)


def action_to_command(action: Sequence[float], max_linear_speed: float,
                      max_angular_speed: float) -> Tuple[float, float]:
    """(v m/s, w rad/s) of a normalised action ([0, 1], [-1, 1]), clipped first as NavEnv.step does."""
    linear = min(max(float(action[0]), 0.0), 1.0)
    angular = min(max(float(action[1]), -1.0), 1.0)
    return linear * max_linear_speed, angular * max_angular_speed


def episode_outcome(bridge_outcome: Outcome) -> str:
    """The EpisodeRecord outcome of the simulator's final episode state: a goal the simulator did not see reached
    or collide (the planner gave up, was cancelled, or ran out of actions) counts as timed out."""
    return {Outcome.REACHED: "reached", Outcome.COLLIDED: "collided"}.get(bridge_outcome, "timed_out")


def planner_outcome(succeeded: bool, true_distance: float, goal_tolerance: float, bridge_outcome: Outcome) -> str:
    """The EpisodeRecord outcome of a goal the planner ended, where the planner decides when it has arrived (the
    evaluator's judge planner): the simulator's own end of the episode if it came first (a collision, its time-out);
    else reached if the planner succeeded with the true position within goal_tolerance of the goal, and timed out
    if it gave up or stopped short."""
    if bridge_outcome != Outcome.RUNNING:
        return episode_outcome(bridge_outcome)
    return "reached" if succeeded and true_distance <= goal_tolerance else "timed_out"


def trajectory_metrics(world: World, robot_radius: float, xy: np.ndarray) -> Tuple[float, float]:
    """(path length m, minimum clearance m) of an (N, 2) true trajectory, as the ROS-free runner measures them;
    NaN for both without a pose."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    if len(xy) == 0:
        return math.nan, math.nan
    length = float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum())
    return length, float(world.signed_distance(xy).min() - robot_radius)
