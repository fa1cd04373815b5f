"""The move_base server's ROS-free verdicts and conversions."""

import math

import numpy as np
import pytest

from rl_slam.eval.goal_execution import (ABORTED, SUCCEEDED, action_to_command, episode_outcome, judge_goal,
                                         planner_outcome, policy_observation, server_goal_tolerance,
                                         trajectory_metrics)
from rl_slam.sim.lidar import AGENT_LIDAR
from rl_slam.sim.outcome import Outcome
from rl_slam.sim.world import load_world

GOAL = (1.0, 0.0)


def verdict(position, actions=10, outcome=Outcome.RUNNING, bridge_goal=GOAL):
    return judge_goal(position, GOAL, 0.2, actions, 300, outcome, bridge_goal)


def test_goal_verdicts():
    assert verdict((0.0, 0.0)) is None
    assert verdict((0.85, 0.0)).state == SUCCEEDED
    assert verdict((0.0, 0.0), outcome=Outcome.REACHED).state == SUCCEEDED  # the simulator saw it reached
    assert verdict((0.9, 0.0), outcome=Outcome.COLLIDED).state == ABORTED  # a collision wins
    assert verdict((0.0, 0.0), outcome=Outcome.TIMED_OUT).state == ABORTED
    other = verdict((0.0, 0.0), outcome=Outcome.REACHED, bridge_goal=(-1.0, 0.0))
    assert other.state == ABORTED and "reset the episode" in other.text
    assert verdict((0.0, 0.0), actions=300).state == ABORTED


def test_commands_and_outcomes():
    assert action_to_command([0.5, -2.0], 0.25, 1.0) == (0.125, -1.0)
    assert action_to_command([-1.0, 0.3], 0.25, 1.0) == (0.0, 0.3)
    assert episode_outcome(Outcome.REACHED) == "reached"
    assert episode_outcome(Outcome.COLLIDED) == "collided"
    assert episode_outcome(Outcome.RUNNING) == "timed_out"


def test_planner_outcomes():
    """When the planner decides: its success counts only with the true position within the tolerance, and the
    simulator's own end of the episode comes first."""
    assert planner_outcome(True, 0.19, 0.2, Outcome.RUNNING) == "reached"
    assert planner_outcome(True, 0.21, 0.2, Outcome.RUNNING) == "timed_out"  # stopped short, by its own estimate
    assert planner_outcome(False, 0.05, 0.2, Outcome.RUNNING) == "timed_out"  # gave up beside the goal
    assert planner_outcome(True, 0.05, 0.2, Outcome.COLLIDED) == "collided"
    assert planner_outcome(True, 0.05, 0.2, Outcome.TIMED_OUT) == "timed_out"


def test_the_servers_goal_tolerance_follows_the_bridge_unless_the_bridge_leaves_the_goal_to_it():
    assert server_goal_tolerance(0.15) == 0.15
    assert server_goal_tolerance(0.0) == 0.2  # sim.launch demo:=false: a tolerance of 0 would never succeed


def test_policy_observation_is_navenvs():
    ranges = [math.inf] * 39 + [-math.inf]
    obs = policy_observation(ranges, AGENT_LIDAR, (0.0, 0.0, math.pi / 2), (0.1, 0.2), GOAL)
    assert obs.shape == (44,) and obs.dtype == np.float32
    # float32 on both sides: numpy 1 (Noetic's) compares a float32 scalar with a Python float in float64
    assert obs[0] == np.float32(AGENT_LIDAR.max_range) and obs[39] == np.float32(AGENT_LIDAR.min_range)
    assert obs[40] == pytest.approx(1.0) and obs[41] == pytest.approx(-math.pi / 2)
    assert obs[42:].tolist() == pytest.approx([0.1, 0.2])


def test_trajectory_metrics():
    world = load_world("Env-2")
    length, clearance = trajectory_metrics(world, 0.15, np.array([[0.0, 0.0], [0.3, 0.4], [0.3, 1.4]]))
    assert length == pytest.approx(1.5)
    assert clearance == pytest.approx(float(world.signed_distance(np.array([[0.0, 0.0], [0.3, 0.4], [0.3, 1.4]]))
                                            .min()) - 0.15)
    assert all(math.isnan(v) for v in trajectory_metrics(world, 0.15, np.zeros((0, 2))))
