"""Drives any policy over a fixed target list in a NavEnv and records every episode.

A policy is an object with
    reset(start, goal, env)        called after env.reset(), with the pair's start (x, y, yaw) and goal (x, y);
    act(observation, env) -> action  a normalised action ([0, 1], [-1, 1]) for NavEnv.step().
The env is passed so that policies that need more than the observation (the baseline reads the true pose) can.
For a sequence of goals (run_sequence), reset() is called again with the robot's pose as start at every new goal.
Policies may also have
    fingerprint() -> str           what exactly is evaluated (a digest of the weights, or of the planner's settings),
recorded in summary.json, so that a cached evaluation can be told from one of another network.
"""

from __future__ import annotations

import csv
import hashlib
import json
import shutil
from dataclasses import dataclass, replace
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
from .targets import TargetList, TargetSequence

_OUTCOME_NAMES = {Outcome.REACHED: "reached", Outcome.COLLIDED: "collided"}
NOT_ATTEMPTED = "not_attempted"
"""Outcome of the goals of a sequence after the one it ended on."""


class ActorPolicy:
    """A trained DDPGAgent's deterministic actor (no exploration noise)."""

    def __init__(self, agent: Any) -> None:
        self.agent = agent

    def reset(self, start: Pose2D, goal: Sequence[float], env: Any) -> None:
        """The actor keeps no state between steps; an env that scales its actions to other speeds than it was
        trained for would drive another policy than the one evaluated."""
        caps = [self.agent.params.max_linear_speed, self.agent.params.max_angular_speed]
        if not np.allclose(env.action_scale, caps):
            raise ValueError(f"the policy was trained for {caps[0]:g} m/s and {caps[1]:g} rad/s, the env drives "
                             f"{env.action_scale[0]:g} m/s and {env.action_scale[1]:g} rad/s")

    def act(self, observation: np.ndarray, env: Any) -> np.ndarray:
        return self.agent.act(observation, explore=False)

    def fingerprint(self) -> str:
        digest = hashlib.sha256()
        for name, tensor in sorted(self.agent.actor.state_dict().items()):
            digest.update(name.encode())
            digest.update(tensor.detach().cpu().contiguous().numpy().tobytes())
        return "actor sha256:" + digest.hexdigest()[:16]


def load_actor(path: Union[str, Path], config: Optional[Union[str, Path, Any]] = None) -> Any:
    """A DDPGAgent acting with an exported actor.pt (with the DDPG parameter file it was trained with, or those
    DDPGParams themselves, for the network's shape; its speed caps are the file's own) or with the policy of a
    training checkpoint.pt (which carries its parameters); raises ValueError for any file training did not write."""
    import torch  # only policies need it: the baseline runs without

    from rl_slam.agent.ddpg import checkpoint_policy
    from rl_slam.agent.params import DDPGParams, load_params

    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
        if isinstance(state, dict) and "actor_target" in state and "params" in state:  # a checkpoint
            params, state = load_params(None, **state["params"]), checkpoint_policy(state)
        else:
            # The actor's `scale` buffer records the speeds its actions were trained to mean.
            linear, angular = (round(float(x), 6) for x in state["scale"])  # float32: 0.3 -> 0.300000012
            trained = config if isinstance(config, DDPGParams) else load_params(config)
            params = replace(trained, max_linear_speed=linear, max_angular_speed=angular)
        return policy_agent(params, state)
    except Exception as exc:  # any failure to read or fit the file means the same to the user
        reason = str(exc).strip().split(". ")[0][:120]
        raise ValueError(f"{path}: not an actor or checkpoint written by training "
                         f"({type(exc).__name__}{': ' + reason if reason else ''})") from None


def policy_agent(params: Any, policy_state: Optional[Dict[str, Any]]) -> Any:
    """A DDPGAgent whose actor holds `policy_state` (DDPGAgent.policy_state_dict() of a trained agent; None: the
    initial weights, for a caller that loads policies into it)."""
    from rl_slam.agent.ddpg import DDPGAgent
    from rl_slam.env.nav_env import observation_scale, speed_caps
    from rl_slam.sim.lidar import AGENT_LIDAR

    agent = DDPGAgent(44, params, observation_scale=observation_scale(AGENT_LIDAR, **speed_caps(params)))
    if policy_state is not None:
        agent.actor.load_state_dict(policy_state)
    return agent


class BaselinePolicy:
    """The move_base-like baseline (BaselinePlanner) on the env's known world and true state, its speed caps set to
    the env's action scale: the evaluation's baseline and training's demonstrator. The env offers
        known_world() -> (World, RobotModel, control period)   what the planner plans on;
        true_state() -> ((x, y, yaw), (v, w))                   the true pose and executed velocity
    (NavEnv: its simulator's; RosNavEnv: the bridge's parameters and sim_bridge/ground_truth). Planners are built
    once per world (the clearance map takes a fraction of a second)."""

    def __init__(self, params: PlannerParams = PlannerParams()) -> None:
        self.params = params
        self.planner: Optional[BaselinePlanner] = None
        self._planners: Dict[Tuple[World, RobotModel, float], BaselinePlanner] = {}

    def reset(self, start: Pose2D, goal: Sequence[float], env: Any) -> None:
        known_world = env.known_world()
        if known_world not in self._planners:
            world, robot, control_period = known_world
            params = replace(self.params, max_linear_speed=float(env.action_scale[0]),
                             max_angular_speed=float(env.action_scale[1]))
            self._planners[known_world] = BaselinePlanner(world, robot, params, control_period)
        self.planner = self._planners[known_world]
        self.planner.reset(start, goal)  # PlanningError (a ValueError) where there is no plan

    def act(self, observation: np.ndarray, env: Any) -> np.ndarray:
        assert self.planner is not None, "act() before reset()"
        return np.asarray(self.planner.command(*env.true_state())) / env.action_scale

    def fingerprint(self) -> str:
        return "baseline sha256:" + hashlib.sha256(repr(self.params).encode()).hexdigest()[:16]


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
    world, the number of actions allowed, the seed, the odometry (`perfect` or `drifting`) and the policy's
    fingerprint, if it has one); returns the summary."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    records = run_episodes(env, policy, targets, max_actions, seed)
    write_episodes_csv(out_dir / "episodes.csv", records)
    summary = {**summarise(records), "world": targets.world, "max_actions": max_actions, "seed": seed,
               "odometry": env.simulator.odometry.noise.label}
    if hasattr(policy, "fingerprint"):
        summary["policy"] = policy.fingerprint()
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
    return summary


TRAINING_EVALUATIONS = (("eval", "actor.pt", False), ("eval_last", "actor_last.pt", False),
                        ("eval_perfect_odometry", "actor.pt", True))
"""A training run's final evaluations: (folder, policy file, without odometry drift). eval/ is the delivered policy
with drift, what a real robot meets; eval_perfect_odometry/ the same without, the paper's condition; eval_last/
the last policy, to show what choosing by validation gained."""


def evaluate_training_run(run_dir: Union[str, Path], world: World, robot: RobotModel, targets: TargetList,
                          shaped: bool, params: Any, max_actions: int = 300,
                          seed: int = 0) -> Dict[str, Dict[str, Any]]:
    """evaluate_to_dir for each of TRAINING_EVALUATIONS into run_dir/<folder>, the policies' networks shaped by the
    DDPGParams they were trained with (`params`, overrides included); returns each folder's summary.
    Where actor_last.pt is the delivered policy (the last validation was the best), eval_last/ is a copy of eval/:
    the deterministic evaluation would repeat it episode by episode (half a minute on a slow machine)."""
    from rl_slam.env.nav_env import NavEnv, speed_caps
    from rl_slam.reward.params import RewardParams
    from rl_slam.sim.navigation import EpisodeParams
    from rl_slam.sim.odometry import PERFECT_ODOMETRY, OdometryNoise

    run_dir = Path(run_dir)
    summaries: Dict[str, Dict[str, Any]] = {}
    for folder, policy_file, perfect_odometry in TRAINING_EVALUATIONS:
        policy = ActorPolicy(load_actor(run_dir / policy_file, params))
        if folder == "eval_last" and policy.fingerprint() == summaries["eval"]["policy"]:
            shutil.copytree(run_dir / "eval", run_dir / folder, dirs_exist_ok=True)
            summaries[folder] = summaries["eval"]
            continue
        env = NavEnv(world, robot, RewardParams(shaped=shaped), EpisodeParams(max_steps=max_actions),
                     odometry_noise=PERFECT_ODOMETRY if perfect_odometry else OdometryNoise(),
                     **speed_caps(policy.agent.params), seed=seed)
        summaries[folder] = evaluate_to_dir(env, policy, targets, run_dir / folder, max_actions, seed)
        env.close()
    return summaries


@dataclass(frozen=True)
class SequenceRun:
    """One drive through a TargetSequence: the true trajectory, and how each goal ended."""

    poses: np.ndarray
    """(N, 3) true poses (x m, y m, yaw rad), the start first, then one per action."""
    goal_index: np.ndarray
    """(N,) int: the goal being driven to at each pose (the start: 0)."""
    goals: List[Tuple[float, float]]
    outcomes: List[str]
    """Per goal: reached, collided, timed_out, or not_attempted (after the goal the sequence ended on)."""
    actions: List[int]
    """Actions executed per goal (0 for those not attempted)."""
    path_length_m: float
    """Length (m) of the whole true trajectory."""


def run_sequence(env: Any, policy: Any, sequence: TargetSequence, max_actions_per_goal: int = 300,
                 seed: int = 0) -> SequenceRun:
    """Drives to the sequence's goals in order without resetting the robot (the paper's trajectory tracking):
    each reached goal hands over to the next from where the robot stands; a collision or time-out (as in
    run_episodes, max_actions_per_goal per goal) ends the sequence. One env.reset with `seed` at the start."""
    observation, _ = env.reset(seed=seed, options={"start": sequence.start, "goal": sequence.goals[0]})
    policy.reset(sequence.start, sequence.goals[0], env)
    poses, goal_index = [env.simulator.pose], [0]
    outcomes: List[str] = []
    actions_per_goal: List[int] = []
    for index, goal in enumerate(sequence.goals):
        if index > 0:
            observation = env.set_goal(goal)
            policy.reset(env.simulator.pose, goal, env)
        outcome, actions = "timed_out", 0
        while actions < max_actions_per_goal:
            observation, _, terminated, truncated, info = env.step(policy.act(observation, env))
            actions += 1
            poses.append(env.simulator.pose)
            goal_index.append(index)
            if terminated or truncated:
                outcome = _OUTCOME_NAMES.get(info["outcome"], "timed_out")
                break
        outcomes.append(outcome)
        actions_per_goal.append(actions)
        if outcome != "reached":
            break
    left = len(sequence.goals) - len(outcomes)
    poses_array = np.array(poses, dtype=float)
    path_length, _ = trajectory_metrics(env.simulator.world, env.simulator.robot.radius, poses_array[:, :2])
    return SequenceRun(poses=poses_array, goal_index=np.array(goal_index, dtype=int),
                       goals=[(float(x), float(y)) for x, y in sequence.goals],
                       outcomes=outcomes + [NOT_ATTEMPTED] * left, actions=actions_per_goal + [0] * left,
                       path_length_m=path_length)


def write_sequence(out_dir: Union[str, Path], run: SequenceRun, label: str = "", policy: str = "") -> Dict[str, Any]:
    """out_dir/sequence.csv (the trajectory: step, x, y, yaw, goal_index, to 0.1 mm / 0.1 mrad) and
    out_dir/sequence.json (goals, outcomes, actions per goal, goals reached, path length, label, the policy's
    fingerprint), so that figures can be made later from the files; returns what the json holds."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with (out_dir / "sequence.csv").open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["step", "x", "y", "yaw", "goal_index"])
        for step, (pose, index) in enumerate(zip(run.poses, run.goal_index)):
            writer.writerow([step] + [f"{v:.4f}" for v in pose] + [int(index)])
    summary = {"goals": [list(goal) for goal in run.goals], "outcomes": list(run.outcomes),
               "actions": list(run.actions), "reached": run.outcomes.count("reached"),
               "path_length_m": run.path_length_m, "label": label, "policy": policy}
    (out_dir / "sequence.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def read_sequence_csv(path: Union[str, Path]) -> Tuple[np.ndarray, np.ndarray]:
    """(poses (N, 3), goal_index (N,)) of a sequence.csv written by write_sequence."""
    with Path(path).open(newline="") as stream:
        rows = list(csv.DictReader(stream))
    poses = np.array([[float(r["x"]), float(r["y"]), float(r["yaw"])] for r in rows], dtype=float).reshape(-1, 3)
    return poses, np.array([int(r["goal_index"]) for r in rows], dtype=int)
