"""Evaluation targets, metrics, the runner, and the move_base-like baseline (global A* + DWA)."""

import csv
import json
import math
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

from rl_slam.agent.ddpg import configure_torch
from rl_slam.agent.params import DDPGParams
from rl_slam.baseline.planner import BaselinePlanner, GlobalPlanner, PlannerParams, PlanningError
from rl_slam.env.nav_env import NavEnv
from rl_slam.eval.metrics import EpisodeRecord, summarise, write_episodes_csv
from rl_slam.eval.runner import ActorPolicy, BaselinePolicy, evaluate_to_dir, policy_agent, run_episodes
from rl_slam.eval.targets import (TARGETS_DIR, TargetError, TargetList, TargetPair, draw_targets, load_targets,
                                  save_targets, target_sequence, targets_for)
from rl_slam.sim.episodes import FreeSpaceGrid
from rl_slam.sim.odometry import PERFECT_ODOMETRY
from rl_slam.sim.robot import JACKAL, ROSBOT
from rl_slam.sim.world import load_world

PAPER_WORLDS = ["Env-1", "Env-2", "Env-3"]
SHIPPED_WORLDS = PAPER_WORLDS + ["Env-1-large"]
# (world, robot, the file it evaluates on): the paper's rooms ship a list per robot size; Env-1-large one drawn for
# the Jackal, which the smaller ROSbot uses too.
SHIPPED_TARGET_LISTS = ([(w, ROSBOT, f"{w}.yaml") for w in PAPER_WORLDS]
                        + [(w, JACKAL, f"{w}.jackal.yaml") for w in PAPER_WORLDS]
                        + [("Env-1-large", JACKAL, "Env-1-large.yaml")])


@pytest.fixture
def box_between_world(tmp_path):
    """A 4 x 3 m room with one box on the straight line from (-1.5, 0) to (1.5, 0)."""
    path = tmp_path / "box_between.yaml"
    path.write_text("name: box_between\nsize: [4.0, 3.0]\nboxes:\n  - {center: [0.0, 0.0], size: [0.6, 1.0]}\n")
    return load_world(path)


def test_same_seed_same_targets_other_seed_other_targets():
    world = load_world("Env-1")
    a = draw_targets(world, ROSBOT.radius, count=20, seed=3)
    b = draw_targets(world, ROSBOT.radius, count=20, seed=3)
    c = draw_targets(world, ROSBOT.radius, count=20, seed=4)
    assert a == b
    assert a.pairs != c.pairs
    assert len(a.pairs) == 20 and a.world == "Env-1"


@pytest.mark.parametrize("world_name, robot, file_name", SHIPPED_TARGET_LISTS)
def test_shipped_targets_are_collision_free_and_connected(world_name, robot, file_name, tmp_path, monkeypatch):
    monkeypatch.setenv("ROS_HOME", str(tmp_path))  # nothing drawn into the user's target directory
    assert (TARGETS_DIR / file_name).is_file()  # shipped, not drawn by this test
    world = load_world(world_name)
    targets = targets_for(world, robot)
    assert len(targets.pairs) == 100 and targets.robot_radius == pytest.approx(robot.radius)
    assert not (tmp_path / "rl_slam").exists()
    grid = FreeSpaceGrid(world, robot.radius)
    starts = np.array([p.start[:2] for p in targets.pairs])
    goals = np.array([p.goal for p in targets.pairs])
    # Every start and goal clears the obstacles by the robot radius (plus the grid's half-cell margin).
    assert world.signed_distance(np.vstack([starts, goals])).min() >= robot.radius
    assert np.linalg.norm(goals - starts, axis=1).min() >= 1.0
    for pair in targets.pairs[:25]:
        assert grid.plan(pair.start, pair.goal) is not None
    assert all(grid.component(p.start[:2]) == grid.component(p.goal) != 0 for p in targets.pairs)


def test_a_robot_larger_than_the_worlds_targets_were_drawn_for_gets_its_own(tmp_path, monkeypatch, box_between_world):
    monkeypatch.setenv("ROS_HOME", str(tmp_path))
    stored = tmp_path / "rl_slam" / "targets"
    jackal_first = targets_for(box_between_world, JACKAL)  # the first robot to ask draws the world's list
    assert sorted(p.name for p in stored.iterdir()) == ["box_between.yaml"]
    assert targets_for(box_between_world, ROSBOT) == jackal_first  # the smaller robot fits the Jackal's targets
    (stored / "box_between.yaml").unlink()
    rosbot_first = targets_for(box_between_world, ROSBOT)
    jackal = targets_for(box_between_world, JACKAL)
    assert sorted(p.name for p in stored.iterdir()) == ["box_between.jackal.yaml", "box_between.yaml"]
    assert jackal.robot_radius == JACKAL.radius and rosbot_first.robot_radius == ROSBOT.radius
    assert targets_for(box_between_world, JACKAL) == jackal and targets_for(box_between_world, ROSBOT) == rosbot_first


def test_env3_sequence_spreads_goals_over_the_room():
    targets = targets_for(load_world("Env-3"), ROSBOT)
    sequence = targets.sequence
    assert sequence is not None and 4 <= len(sequence.goals) <= 5
    points = [sequence.start[:2]] + list(sequence.goals)
    assert min(math.dist(a, b) for a, b in zip(points, points[1:])) >= 1.0
    goals = np.array(sequence.goals)
    # Goals on both halves of the room along x and along y.
    assert goals[:, 0].min() < 0 < goals[:, 0].max() and goals[:, 1].min() < 0 < goals[:, 1].max()


def test_save_load_round_trip(tmp_path):
    world = load_world("Env-2")
    targets = replace(draw_targets(world, ROSBOT.radius, count=8, seed=5),
                      sequence=target_sequence(world, ROSBOT.radius, goals=4, seed=5))
    path = tmp_path / "Env-2.yaml"
    save_targets(path, targets)
    assert path.read_text().startswith("# Evaluation targets for Env-2")
    assert load_targets(path, world) == targets


@pytest.mark.parametrize("bad_goal, reason", [([-0.2, -0.8], "from an obstacle"), ([0.3, 0.4], "inside an obstacle"),
                                              ([9.0, 0.0], "outside the room")])
def test_corrupted_target_file_names_the_file_and_the_bad_pair(tmp_path, bad_goal, reason):
    world = load_world("Env-1")
    path = tmp_path / "targets.yaml"
    save_targets(path, draw_targets(world, ROSBOT.radius, count=6, seed=1))
    data = yaml.safe_load(path.read_text())
    data["pairs"][4]["goal"] = bad_goal  # 5 cm from Env-1's cylinder; the centre of its rotated box; outside
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError, match=r"targets\.yaml: pairs\[4\]: goal .*" + reason):
        load_targets(path, world)


def test_target_file_of_another_world_is_refused(tmp_path):
    path = tmp_path / "targets.yaml"
    save_targets(path, draw_targets(load_world("Env-1"), ROSBOT.radius, count=2))
    with pytest.raises(TargetError, match="for 'Env-1', not 'Env-3'"):
        load_targets(path, load_world("Env-3"))


def test_targets_for_draws_and_writes_a_missing_file_once(tmp_path, box_between_world):
    path = tmp_path / "targets" / "box_between.yaml"
    drawn = targets_for(box_between_world, ROSBOT, path)
    assert path.is_file() and len(drawn.pairs) == 100 and drawn.sequence is not None
    assert targets_for(box_between_world, ROSBOT, path) == drawn


def test_summary_of_hand_made_records():
    records = [EpisodeRecord(0, "reached", 100, 2.0, 10.0, 0.10),
               EpisodeRecord(1, "reached", 120, 2.5, 12.0, 0.05),
               EpisodeRecord(2, "collided", 40, 0.8, 4.0, -0.01),
               EpisodeRecord(3, "timed_out", 300, 1.2, 30.0, 0.20),
               EpisodeRecord(4, "reached", 140, 3.0, 14.0, 0.02)]
    summary = summarise(records)
    assert summary["episodes"] == 5
    assert summary["success_ratio"] == pytest.approx(0.6)
    assert summary["collisions"] == 1 and summary["timeouts"] == 1
    assert summary["actions_mean"] == pytest.approx(120.0)
    assert summary["actions_std"] == pytest.approx(math.sqrt(800.0 / 3.0))  # population std of 100, 120, 140
    assert summary["path_length_mean"] == pytest.approx(2.5)


def test_summary_without_successes_reports_none(tmp_path):
    records = [EpisodeRecord(0, "collided", 10, 0.2, 1.0, -0.02), EpisodeRecord(1, "timed_out", 300, 0.0, 30.0, 0.3)]
    summary = summarise(records)
    assert summary["success_ratio"] == 0.0
    assert summary["actions_mean"] is None and summary["actions_std"] is None and summary["path_length_mean"] is None
    write_episodes_csv(tmp_path / "episodes.csv", records)
    rows = list(csv.DictReader((tmp_path / "episodes.csv").open()))
    assert [r["outcome"] for r in rows] == ["collided", "timed_out"]
    with pytest.raises(ValueError, match="outcome must be one of"):
        EpisodeRecord(0, "crashed", 1, 0.0, 0.1, 0.0)


@pytest.mark.parametrize("world_name", SHIPPED_WORLDS)
def test_global_planner_finds_clear_paths_in_shipped_worlds(world_name):
    world = load_world(world_name)
    planner = GlobalPlanner(world, ROSBOT.radius)
    for pair in targets_for(world, ROSBOT).pairs[:5]:
        waypoints = planner.plan(pair.start, pair.goal)
        assert np.allclose(waypoints[0], pair.start[:2]) and np.allclose(waypoints[-1], pair.goal)
        assert len(waypoints) < 15  # pruned from cell centres to a few corners
        points = np.concatenate([np.linspace(a, b, 50) for a, b in zip(waypoints, waypoints[1:])])
        assert world.signed_distance(points).min() >= ROSBOT.radius


def test_global_planner_refuses_goals_in_obstacles_and_outside_the_room():
    world = load_world("Env-1")
    planner = GlobalPlanner(world, ROSBOT.radius)
    start = (-2.0, 0.0, 0.0)
    with pytest.raises(PlanningError, match="inside an obstacle"):
        planner.plan(start, (0.3, 0.4))  # the rotated box's centre
    with pytest.raises(PlanningError, match="outside the room"):
        planner.plan(start, (3.5, 0.0))
    with pytest.raises(PlanningError, match="from an obstacle: the robot needs"):
        planner.plan(start, (0.3, 0.75))  # just outside the box, closer than the robot radius


def test_baseline_drives_around_a_box_without_collision(box_between_world):
    env = NavEnv(box_between_world)
    targets = TargetList("box_between", ROSBOT.radius, 0, (TargetPair((-1.5, 0.0, math.pi), (1.5, 0.0)),))
    try:
        [record] = run_episodes(env, BaselinePolicy(), targets, max_actions=300)
    finally:
        env.close()
    assert record.outcome == "reached"
    assert record.actions < 300
    assert record.min_clearance_m > 0.0
    # Around the box (0.6 x 1 m) the path is longer than the 3 m straight line.
    assert record.path_length_m > 3.2


def test_recovery_rotates_replans_and_still_reaches_the_goal(box_between_world):
    env = NavEnv(box_between_world)
    policy = BaselinePolicy(PlannerParams(stuck_steps=5))
    targets = TargetList("box_between", ROSBOT.radius, 0, (TargetPair((-1.5, 0.0, math.pi), (1.5, 0.8)),))
    recoveries = []
    act = policy.act

    def act_and_count(observation, env):
        action = act(observation, env)
        recoveries.append(policy.planner.recoveries)
        return action

    policy.act = act_and_count
    try:
        [record] = run_episodes(env, policy, targets)
    finally:
        env.close()
    assert max(recoveries) >= 1
    assert record.outcome == "reached"


def test_baseline_planner_is_deterministic():
    world = load_world("Env-3")
    planner = BaselinePlanner(world, ROSBOT)
    pair = targets_for(world, ROSBOT).pairs[0]
    commands = []
    for _ in range(2):
        planner.reset(pair.start, pair.goal)
        commands.append([planner.command(pair.start, (0.1 * k / 10, 0.0)) for k in range(10)])
    assert commands[0] == commands[1]


def test_run_episodes_writes_csv_and_summary(tmp_path):
    world = load_world("Env-1")
    env = NavEnv(world)
    targets = replace(targets_for(world, ROSBOT), sequence=None)
    targets = replace(targets, pairs=targets.pairs[:5])
    try:
        summary = evaluate_to_dir(env, BaselinePolicy(), targets, tmp_path / "baseline")
    finally:
        env.close()
    assert json.loads((tmp_path / "baseline" / "summary.json").read_text()) == summary
    assert summary["episodes"] == 5 and summary["world"] == "Env-1" and summary["max_actions"] == 300
    assert summary["success_ratio"] == 1.0 and summary["collisions"] == 0
    rows = list(csv.DictReader((tmp_path / "baseline" / "episodes.csv").open()))
    assert [int(r["index"]) for r in rows] == list(range(5))
    assert all(float(r["time_s"]) == pytest.approx(0.1 * int(r["actions"])) for r in rows)


class _ConstantAgent:
    """Stands in for a DDPGAgent: a fixed action, and a record of the explore flags it was asked with."""

    params = DDPGParams()  # the speed caps NavEnv drives by default

    def __init__(self, action):
        self.action = np.asarray(action, dtype=np.float32)
        self.explore_flags = []

    def act(self, state, explore):
        self.explore_flags.append(explore)
        return self.action


def test_actor_policy_runs_without_exploration_and_records_collisions_and_timeouts(box_between_world):
    env = NavEnv(box_between_world)
    # Facing the wall 0.5 m behind the start at full speed: a collision. Standing still: a timeout.
    pairs = (TargetPair((-1.5, 0.0, math.pi), (1.5, 0.0)),)
    targets = TargetList("box_between", ROSBOT.radius, 0, pairs)
    try:
        driving, standing = _ConstantAgent([1.0, 0.0]), _ConstantAgent([0.0, 0.0])
        [collided] = run_episodes(env, ActorPolicy(driving), targets, max_actions=50)
        [timed_out] = run_episodes(env, ActorPolicy(standing), targets, max_actions=7)
    finally:
        env.close()
    assert collided.outcome == "collided" and collided.actions < 50
    assert collided.path_length_m == pytest.approx(0.5 - ROSBOT.length / 2, abs=0.03)
    assert timed_out.outcome == "timed_out" and timed_out.actions == 7 and timed_out.path_length_m == 0.0
    assert not any(driving.explore_flags + standing.explore_flags)


@pytest.mark.parametrize("count", [0, -3])
def test_a_target_list_cut_to_no_pairs_is_refused(count):
    # A slice would give no pairs for 0 and all but the last three for -3.
    with pytest.raises(ValueError, match="at least 1 target pair"):
        targets_for(load_world("Env-1"), ROSBOT).first(count)


@pytest.mark.parametrize("option, value, message", [
    ("--episodes", "-3", "an evaluation needs at least 1 target pair, got -3"),
    ("--max-steps", "0", "--max-steps must be at least 1, got 0")])
def test_evaluate_cli_refuses_counts_below_one_in_one_line(tmp_path, option, value, message):
    script = Path(__file__).resolve().parents[2] / "scripts" / "evaluate"
    result = subprocess.run([sys.executable, str(script), "--policy", "baseline", "--world", "Env-1", option, value,
                             "--out", str(tmp_path / "out")], capture_output=True, text=True)
    assert result.returncode == 1
    assert [line for line in result.stderr.splitlines() if line.startswith("evaluate:")] == [f"evaluate: {message}"]
    assert not (tmp_path / "out").exists()


def test_an_actor_refuses_an_env_that_drives_other_speeds_than_it_was_trained_for(box_between_world):
    env = NavEnv(box_between_world, max_linear_speed=0.375)
    targets = TargetList("box_between", ROSBOT.radius, 0, (TargetPair((-1.5, 0.0, 0.0), (1.5, 0.0)),))
    try:
        with pytest.raises(ValueError, match="trained for 0.25 m/s and 1 rad/s, the env drives 0.375 m/s"):
            run_episodes(env, ActorPolicy(_ConstantAgent([1.0, 0.0])), targets, max_actions=3)
    finally:
        env.close()


@pytest.mark.parametrize("max_linear_speed", [0.25, 0.375])
def test_evaluate_cli_with_perfect_odometry_scores_as_the_core_does_at_the_actors_speeds(tmp_path,
                                                                                       max_linear_speed):
    configure_torch()  # as the CLI: the same matrix products
    params = DDPGParams(hidden_units=32, max_linear_speed=max_linear_speed)
    (tmp_path / "ddpg.yaml").write_text("hidden_units: 32\n")  # the shape: the speeds are the actor's own
    agent = policy_agent(params, None)
    torch.save(agent.policy_state_dict(), tmp_path / "actor.pt")
    script = Path(__file__).resolve().parents[2] / "scripts" / "evaluate"
    result = subprocess.run([sys.executable, str(script), "--policy", str(tmp_path / "actor.pt"), "--config",
                             str(tmp_path / "ddpg.yaml"), "--world", "Env-1", "--episodes", "3",
                             "--perfect-odometry", "--out", str(tmp_path / "cli")], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert json.loads((tmp_path / "cli" / "summary.json").read_text())["odometry"] == "perfect"
    world = load_world("Env-1")
    env = NavEnv(world, odometry_noise=PERFECT_ODOMETRY, max_linear_speed=max_linear_speed)
    try:
        evaluate_to_dir(env, ActorPolicy(agent), targets_for(world, ROSBOT).first(3), tmp_path / "core")
    finally:
        env.close()
    assert (tmp_path / "cli" / "episodes.csv").read_text() == (tmp_path / "core" / "episodes.csv").read_text()
