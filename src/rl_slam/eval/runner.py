"""Drives any policy over a fixed target list in a NavEnv and records every episode.

A policy is an object with
    reset(start, goal, env)        called after env.reset(), with the pair's start (x, y, yaw) and goal (x, y);
    act(observation, env) -> action  a normalised action ([0, 1], [-1, 1]) for NavEnv.step().
The env is passed so that policies that need more than the observation (the baseline reads the true pose) can.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from rl_slam.baseline.planner import BaselinePlanner, PlannerParams
from rl_slam.sim.navigation import Outcome
from rl_slam.sim.odometry import Pose2D
from rl_slam.sim.robot import RobotModel
from rl_slam.sim.world import World

from .goal_execution import trajectory_metrics
from .metrics import EpisodeRecord, summarise, write_episodes_csv
from .targets import TargetList

_OUTCOME_NAMES = {Outcome.REACHED: "reached", Outcome.COLLIDED: "collided"}


class ActorPolicy:
    """A trained DDPGAgent's deterministic actor (no exploration noise)."""

    def __init__(self, agent: Any) -> None:
        self.agent = agent

    def reset(self, start: Pose2D, goal: Sequence[float], env: Any) -> None:
        """The actor keeps no state between steps."""

    def act(self, observation: np.ndarray, env: Any) -> np.ndarray:
        return self.agent.act(observation, explore=False)


def load_actor(path: Union[str, Path], config: Optional[Union[str, Path]] = None) -> Any:
    """A DDPGAgent with the actor of an exported actor.pt (with the DDPG parameter file it was trained with) or of a
    training checkpoint.pt (which carries its parameters); raises ValueError for any file training did not write."""
    import torch  # only policies need it: the baseline runs without

    from rl_slam.agent.ddpg import DDPGAgent
    from rl_slam.agent.params import load_params
    from rl_slam.env.nav_env import observation_scale
    from rl_slam.sim.lidar import AGENT_LIDAR

    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
        if isinstance(state, dict) and "actor" in state and "params" in state:  # a checkpoint
            params, state = load_params(None, **state["params"]), state["actor"]
        else:
            params = load_params(config)
        agent = DDPGAgent(44, params, observation_scale=observation_scale(
            AGENT_LIDAR, params.max_linear_speed, params.max_angular_speed))
        agent.actor.load_state_dict(state)
    except Exception as exc:  # any failure to read or fit the file means the same to the user
        reason = str(exc).strip().split(". ")[0][:120]
        raise ValueError(f"{path}: not an actor or checkpoint written by training "
                         f"({type(exc).__name__}{': ' + reason if reason else ''})") from None
    return agent


class BaselinePolicy:
    """The move_base-like baseline (BaselinePlanner) on the true pose, its speed caps set to the env's action
    scale. Planners are built once per world and robot (the clearance map takes a fraction of a second)."""

    def __init__(self, params: PlannerParams = PlannerParams()) -> None:
        self.params = params
        self.planner: Optional[BaselinePlanner] = None
        self._planners: Dict[Tuple[World, RobotModel], BaselinePlanner] = {}

    def reset(self, start: Pose2D, goal: Sequence[float], env: Any) -> None:
        key = (env.simulator.world, env.simulator.robot)
        if key not in self._planners:
            params = replace(self.params, max_linear_speed=float(env.action_scale[0]),
                             max_angular_speed=float(env.action_scale[1]))
            self._planners[key] = BaselinePlanner(*key, params, env.simulator.control_period)
        self.planner = self._planners[key]
        self.planner.reset(start, goal)

    def act(self, observation: np.ndarray, env: Any) -> np.ndarray:
        assert self.planner is not None, "act() before reset()"
        command = self.planner.command(env.simulator.pose, env.simulator.velocity)
        return np.asarray(command) / env.action_scale


def run_episodes(env: Any, policy: Any, targets: TargetList, max_actions: int = 300,
                 seed: int = 0) -> List[EpisodeRecord]:
    """One episode per target pair, in order; an episode ends when the goal is reached, on a collision, or after
    max_actions actions (timed_out, also when the env truncates earlier). Episode i resets the env with seed
    `seed + i`, so that its sensor and odometry noise do not depend on the episodes before it."""
    if targets.world != env.simulator.world.name:
        raise ValueError(f"targets are for '{targets.world}', the env runs '{env.simulator.world.name}'")
    world, radius = env.simulator.world, env.simulator.robot.radius
    records = []
    for index, pair in enumerate(targets.pairs):
        observation, _ = env.reset(seed=seed + index, options={"start": pair.start, "goal": pair.goal})
        policy.reset(pair.start, pair.goal, env)
        poses = [env.simulator.pose]
        outcome, actions = "timed_out", 0
        while actions < max_actions:
            observation, _, terminated, truncated, info = env.step(policy.act(observation, env))
            actions += 1
            poses.append(env.simulator.pose)
            if terminated or truncated:
                outcome = _OUTCOME_NAMES.get(info["outcome"], "timed_out")
                break
        path_length, min_clearance = trajectory_metrics(world, radius, np.array([p[:2] for p in poses]))
        records.append(EpisodeRecord(index=index, outcome=outcome, actions=actions, path_length_m=path_length,
                                     time_s=actions * env.simulator.control_period, min_clearance_m=min_clearance))
    return records


def evaluate_to_dir(env: Any, policy: Any, targets: TargetList, out_dir: Union[str, Path],
                    max_actions: int = 300, seed: int = 0) -> Dict[str, Any]:
    """run_episodes, then out_dir/episodes.csv (one row per episode) and out_dir/summary.json (summarise() plus the
    world, the number of actions allowed and the seed); returns the summary."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    records = run_episodes(env, policy, targets, max_actions, seed)
    write_episodes_csv(out_dir / "episodes.csv", records)
    summary = {**summarise(records), "world": targets.world, "max_actions": max_actions, "seed": seed}
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
    return summary
