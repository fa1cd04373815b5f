import math

import numpy as np
import pytest

from rl_slam.env.map_source import GroundTruthMap
from rl_slam.env.nav_env import NavEnv
from rl_slam.reward.params import RewardParams
from rl_slam.sim.navigation import EpisodeParams, Outcome
from rl_slam.sim.odometry import OdometryNoise
from rl_slam.sim.world import load_world, parse_world


@pytest.fixture
def env():
    environment = NavEnv(load_world("Env-1"), seed=0)
    yield environment
    environment.close()


def test_observation_is_the_papers_44_dim_state(env):
    obs, info = env.reset(seed=1)
    assert obs.shape == (44,) and obs.dtype == np.float32
    assert env.observation_space.contains(obs)
    assert np.all((obs[:40] >= 0.2) & (obs[:40] <= 2.0))
    x, y, yaw = info["start"]
    distance = math.hypot(info["goal"][0] - x, info["goal"][1] - y)
    assert obs[40] == pytest.approx(distance, abs=1e-5)  # odometry starts at the true pose
    assert obs[42:].tolist() == [0.0, 0.0]
    obs, reward, terminated, truncated, info = env.step(np.array([1.0, 0.5], np.float32))
    assert obs[42] == pytest.approx(0.1) and obs[43] == pytest.approx(0.4)  # accel-limited v and w executed


def test_same_seed_same_episode(env):
    first = env.reset(seed=5)[1]
    second = env.reset(seed=5)[1]
    assert first["start"] == second["start"] and first["goal"] == second["goal"]


def test_collision_is_terminal_and_time_out_is_a_truncation():
    world = parse_world({"size": [3, 3]}, "empty")
    env = NavEnv(world, episode=EpisodeParams(max_steps=20), seed=0)
    env.reset(options={"start": (1.0, 0.0, 0.0), "goal": (-1.0, 0.0)})
    for _ in range(100):
        _, reward, terminated, truncated, info = env.step(np.array([1.0, 0.0]))
        if terminated or truncated:
            break
    assert terminated and not truncated and info["outcome"] == Outcome.COLLIDED and reward == -100.0
    env.reset(options={"start": (1.0, 0.0, 0.0), "goal": (-1.0, 0.0)})
    for _ in range(20):
        _, reward, terminated, truncated, info = env.step(np.array([0.0, 0.0]))
    assert truncated and not terminated and info["outcome"] == Outcome.TIMED_OUT


def test_shaped_reward_penalises_nearness_to_obstacles():
    world = parse_world({"size": [4, 3], "boxes": [{"center": [0.6, 0.0], "size": [0.2, 2.0]}]}, "wall_ahead")
    rewards = {}
    for shaped in (False, True):
        env = NavEnv(world, reward=RewardParams(shaped=shaped), map_source=GroundTruthMap(world, confidence=0.9),
                     seed=0)
        env.reset(options={"start": (0.0, 0.0, 0.0), "goal": (-1.5, 0.0)})
        _, rewards[shaped], _, _, info = env.step(np.array([0.0, 0.0]))
        terms = info["terms"]
    assert rewards[True] < rewards[False]
    assert terms.occupied_in_view > 0 and 0 < terms.map_term <= 0.9


def test_ground_truth_map_holds_obstacle_surfaces():
    world = load_world("Env-2")
    cells = GroundTruthMap(world).occupied_cells()
    assert len(cells) > 100
    assert np.abs(world.signed_distance(cells)).max() <= 0.06


def test_nav_env_passes_gymnasiums_env_checker():
    """What Stable-Baselines3 and other gymnasium agents rely on: spaces, seeding, the step and reset API."""
    import warnings

    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker reports most problems as warnings
        check_env(NavEnv(load_world("Env-1"), seed=0), skip_render_check=True)


def test_perfect_odometry_gives_the_goal_from_the_true_pose():
    def goal_error_after_driving(noise):
        environment = NavEnv(load_world("Env-1"), odometry_noise=noise, seed=0)
        try:
            environment.reset(seed=3)
            for _ in range(30):
                obs = environment.step(np.array([0.5, 0.3], np.float32))[0]
            x, y, _ = environment.simulator.pose
            goal = environment.nav.episode.goal
            return abs(obs[40] - math.hypot(goal[0] - x, goal[1] - y))
        finally:
            environment.close()

    assert goal_error_after_driving(OdometryNoise(0.0, 0.0, 0.0)) < 1e-5
    assert goal_error_after_driving(OdometryNoise()) > 1e-3
