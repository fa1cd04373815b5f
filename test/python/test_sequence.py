"""The sequence-of-targets evaluation: goals visited in order without a reset (the paper's trajectory tracking)."""

import json

import numpy as np
import pytest

from rl_slam.agent.params import DDPGParams
from rl_slam.env.nav_env import NavEnv
from rl_slam.eval.runner import ActorPolicy, BaselinePolicy, read_sequence_csv, run_sequence, write_sequence
from rl_slam.eval.targets import targets_for
from rl_slam.sim.episodes import EpisodeError
from rl_slam.sim.render import render_world
from rl_slam.sim.robot import ROSBOT
from rl_slam.sim.world import load_world


@pytest.fixture(scope="module")
def env3():
    world = load_world("Env-3")
    env = NavEnv(world)
    yield env, targets_for(world, ROSBOT).sequence
    env.close()


@pytest.fixture(scope="module")
def baseline_run(env3):
    env, sequence = env3
    return run_sequence(env, BaselinePolicy(), sequence)


class _StandStill:
    """Stands in for a DDPGAgent that never moves."""
    params = DDPGParams()  # the speed caps NavEnv drives by default

    def act(self, state, explore):
        return np.zeros(2, dtype=np.float32)


def test_baseline_reaches_every_goal_of_env3_in_order(env3, baseline_run):
    _, sequence = env3
    run = baseline_run
    assert run.outcomes == ["reached"] * len(sequence.goals)
    assert all(0 < actions < 300 for actions in run.actions)
    assert np.allclose(run.poses[0], sequence.start)
    assert run.poses.shape == (1 + sum(run.actions), 3) and run.goal_index.shape == (len(run.poses),)
    assert run.goal_index[0] == 0 and np.all(np.diff(run.goal_index) >= 0)
    assert run.goal_index[-1] == len(sequence.goals) - 1
    # The last pose of every leg lies within the goal tolerance of that leg's goal.
    for index, goal in enumerate(sequence.goals):
        last = run.poses[np.nonzero(run.goal_index == index)[0][-1]]
        assert np.hypot(*(last[:2] - goal)) <= 0.2


def test_sequence_files_read_back_equal(tmp_path, baseline_run):
    summary = write_sequence(tmp_path / "out", baseline_run, label="baseline")
    assert json.loads((tmp_path / "out" / "sequence.json").read_text()) == summary
    assert summary["reached"] == len(baseline_run.goals) and summary["label"] == "baseline"
    assert summary["path_length_m"] == pytest.approx(baseline_run.path_length_m)
    poses, goal_index = read_sequence_csv(tmp_path / "out" / "sequence.csv")
    assert np.allclose(poses, baseline_run.poses, atol=5e-5)
    assert np.array_equal(goal_index, baseline_run.goal_index)


def test_trajectory_picture_is_written(tmp_path, env3, baseline_run):
    env, sequence = env3
    path = tmp_path / "trajectory.png"
    render_world(env.simulator.world, path, ROSBOT.radius, trajectories={"baseline": baseline_run.poses},
                 waypoints=sequence.goals)
    assert path.is_file() and path.stat().st_size > 0


def test_set_goal_refuses_a_goal_inside_an_obstacle_and_keeps_the_current_one():
    world = load_world("Env-1")
    env = NavEnv(world)
    try:
        env.reset(seed=0, options={"start": (-2.0, 0.0, 0.0), "goal": (2.0, 0.0)})
        with pytest.raises(EpisodeError, match="inside an obstacle"):
            env.set_goal((0.3, 0.4))  # the rotated box's centre
        assert env.nav.episode.goal == (2.0, 0.0)
        observation = env.set_goal((-1.0, 0.0))
        assert env.nav.episode.goal == (-1.0, 0.0) and env.simulator.pose == (-2.0, 0.0, 0.0)
        assert observation[40] == pytest.approx(1.0, abs=0.05)  # the goal distance from the odometry pose
    finally:
        env.close()


def test_set_goal_needs_a_running_episode():
    env = NavEnv(load_world("Env-1"))
    try:
        with pytest.raises(RuntimeError, match="before reset"):
            env.set_goal((2.0, 0.0))
    finally:
        env.close()


def test_a_policy_that_never_moves_times_out_on_the_first_goal(env3):
    env, sequence = env3
    run = run_sequence(env, ActorPolicy(_StandStill()), sequence, max_actions_per_goal=20)
    assert run.outcomes == ["timed_out"] + ["not_attempted"] * (len(sequence.goals) - 1)
    assert run.actions == [20] + [0] * (len(sequence.goals) - 1)
    assert len(run.poses) == 21 and not run.goal_index.any() and run.path_length_m == 0.0
