import math

import numpy as np
import pytest

from rl_slam.sim.episodes import EpisodeError, EpisodeSampler, FreeSpaceGrid
from rl_slam.sim.navigation import EpisodeParams, NavigationSim, Outcome
from rl_slam.sim.robot import JACKAL, ROSBOT
from rl_slam.sim.world import load_world, parse_world


@pytest.mark.parametrize("world_name", ["Env-1", "Env-2", "Env-3"])
@pytest.mark.parametrize("robot", [ROSBOT, JACKAL], ids=["rosbot", "jackal"])
def test_sampled_episodes_have_a_collision_free_path(world_name, robot):
    world = load_world(world_name)
    grid = FreeSpaceGrid(world, robot.radius)
    sampler = EpisodeSampler(grid, min_goal_distance=1.0, seed=7)
    for _ in range(25):
        start, goal = sampler.sample()
        assert math.dist(start[:2], goal) >= 1.0
        path = grid.plan(start, goal)
        assert path is not None
        points = np.concatenate([np.linspace(a, b, 20) for a, b in zip(path, path[1:])])
        # Every point of the path keeps the robot's circumscribed circle off every obstacle.
        assert world.signed_distance(points).min() >= robot.radius


def test_same_seed_same_episodes_other_seed_other_episodes():
    grid = FreeSpaceGrid(load_world("Env-1"), ROSBOT.radius)
    first = [EpisodeSampler(grid, 1.0, seed=3).sample() for _ in range(1)]
    a = EpisodeSampler(grid, 1.0, seed=3)
    b = EpisodeSampler(grid, 1.0, seed=3)
    c = EpisodeSampler(grid, 1.0, seed=4)
    seq_a, seq_b, seq_c = ([s.sample() for _ in range(20)] for s in (a, b, c))
    assert seq_a == seq_b
    assert seq_a != seq_c
    assert seq_a[0] == first[0]


def test_starts_and_goals_spread_over_the_free_space():
    world = load_world("Env-1")
    sampler = EpisodeSampler(FreeSpaceGrid(world, ROSBOT.radius), 1.0, seed=0)
    goals = np.array([sampler.sample()[1] for _ in range(400)])
    # Each quadrant of the room gets goals, in rough proportion to its area.
    quadrant_counts = np.histogram2d(goals[:, 0], goals[:, 1], bins=2, range=[[-2.75, 2.75], [-2, 2]])[0]
    assert quadrant_counts.min() > 50


def test_disconnected_regions_never_pair():
    world = parse_world({"size": [4, 2], "walls": [{"start": [0, -1], "end": [0, 1], "thickness": 0.1}]}, "split")
    grid = FreeSpaceGrid(world, ROSBOT.radius)
    assert grid.labels.max() == 2
    sampler = EpisodeSampler(grid, 0.5, seed=1)
    for _ in range(50):
        start, goal = sampler.sample()
        assert (start[0] < 0) == (goal[0] < 0)
    assert grid.plan((-1.0, 0.0), (1.0, 0.0)) is None


@pytest.fixture
def nav(make_sim):
    return NavigationSim(make_sim(load_world("Env-1")), EpisodeParams(goal_tolerance=0.2, max_steps=50), seed=0)


@pytest.mark.parametrize("goal, message", [
    ((-1.9, -0.9), "inside an obstacle"),
    ((9.0, 0.0), "outside the room"),
    ((-1.9, -0.65), "the robot needs"),  # 0.05 m from the box
    ((float("nan"), 0.0), "must be finite"),
])
def test_reset_refuses_unusable_goals_and_keeps_the_episode(nav, goal, message):
    episode = nav.reset()
    with pytest.raises(EpisodeError, match=message):
        nav.reset(goal=goal)
    assert nav.episode == episode


def test_reset_refuses_a_start_in_collision_or_an_unreachable_goal(make_sim):
    world = parse_world({"size": [4, 2], "walls": [{"start": [0, -1], "end": [0, 1], "thickness": 0.1}]}, "split")
    nav = NavigationSim(make_sim(world), seed=0)
    with pytest.raises(EpisodeError, match="cannot be reached"):
        nav.reset(start=(-1.0, 0.0, 0.0), goal=(1.0, 0.0))
    with pytest.raises(EpisodeError, match="inside an obstacle"):
        nav.reset(start=(0.0, 0.0, 0.0), goal=(1.0, 0.0))


def test_outcomes_reached_collided_timed_out(nav):
    nav.reset(start=(-2.0, 0.0, 0.0), goal=(-1.2, 0.0))
    outcomes = [nav.step(0.25, 0.0).outcome for _ in range(40)]
    assert Outcome.REACHED in outcomes
    assert outcomes.index(Outcome.REACHED) == pytest.approx(27, abs=3)  # 0.6 m at 0.25 m/s, with accel

    nav.reset(start=(-2.0, 0.0, math.pi), goal=(-1.0, 0.0))
    outcomes = [nav.step(0.25, 0.0).outcome for _ in range(40)]
    assert Outcome.COLLIDED in outcomes

    nav.reset(start=(-2.0, 0.0, 0.0), goal=(2.0, 0.0))
    outcomes = [nav.step(0.0, 0.0).outcome for _ in range(50)]
    assert outcomes[-1] == Outcome.TIMED_OUT and outcomes[:-1] == [Outcome.RUNNING] * 49


def test_zero_tolerance_and_steps_end_no_episode_but_a_collision(make_sim):
    """Free driving (sim.launch demo:=false, evaluate.launch judge:=planner): the robot drives through its goal and
    on past any step count; a collision still ends the episode."""
    nav = NavigationSim(make_sim(load_world("Env-1")), EpisodeParams(goal_tolerance=0.0, max_steps=0), seed=0)
    nav.reset(start=(-2.0, 0.0, 0.0), goal=(-1.6, 0.0))
    outcomes = [nav.step(0.25, 0.0).outcome for _ in range(30)]  # passes through the goal at about step 18
    assert outcomes == [Outcome.RUNNING] * 30 and nav.goal_distance() > 0.2
    assert [nav.step(0.0, 0.0).outcome for _ in range(1200)] == [Outcome.RUNNING] * 1200
    nav.reset(start=(-2.0, 0.0, math.pi), goal=(-1.0, 0.0))
    assert Outcome.COLLIDED in [nav.step(0.25, 0.0).outcome for _ in range(40)]


@pytest.mark.parametrize("field", [{"goal_tolerance": -0.1}, {"max_steps": -1}])
def test_negative_tolerance_or_steps_are_refused(field):
    with pytest.raises(ValueError, match=">= 0"):
        EpisodeParams(**field)


def test_goal_in_robot_frame_is_polar(nav):
    nav.reset(start=(-2.0, 0.0, math.pi / 2), goal=(-1.0, 0.0))
    distance, bearing = nav.goal_in_robot_frame()
    assert distance == pytest.approx(1.0)
    assert bearing == pytest.approx(-math.pi / 2)


def test_same_seed_same_episode_sequence_through_reset(make_sim):
    def starts(seed):
        nav = NavigationSim(make_sim(load_world("Env-3")), seed=seed)
        return [nav.reset() for _ in range(10)]

    assert [(e.start, e.goal) for e in starts(5)] == [(e.start, e.goal) for e in starts(5)]
    assert [(e.start, e.goal) for e in starts(5)] != [(e.start, e.goal) for e in starts(6)]


def test_load_world_switches_the_sampler(nav):
    nav.load_world(load_world("Env-2"))
    episode = nav.reset()
    assert nav.world.name == "Env-2"
    assert nav.grid.component(episode.goal) > 0
