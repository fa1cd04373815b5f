"""One training run on the ROS-free NavEnv, evaluated: the command line of `rosrun rl_slam tune_reward`
(reward-constant sweeps) and of each training process of `rosrun rl_slam reproduce`.

Trains DDPG (the paper's hyper-parameters unless overridden) on the ROS-free NavEnv for a
budget of environment steps with the given reward constants, then evaluates the deterministic policy map-less
(at most 300 actions) on the first --eval-episodes pairs of the world's target list. Writes OUT/episodes.csv,
OUT/checkpoint.pt, OUT/actor.pt (the policy), OUT/eval/ (episodes.csv, summary.json) and OUT/result.json (train_s:
training wall time, over resumes too). The shaped reward's map is the live map of the RBPF mapper core (--map rbpf,
as train.launch's), or the world's true surfaces at P = 1 (--map ground-truth: faster, not the paper's).

    rosrun rl_slam tune_reward --out /tmp/tune/v0 --steps 20000 [--standard] [--reached 100] [--collision -100]
                               [--timeout 0] [--decay 0.25] [--scale 0.18] [--ddpg tau=0.01 critic_weight_decay=0]
                               [--config config/ddpg_td3.yaml] [--map rbpf|ground-truth] [--resume]
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path
from typing import Optional, Sequence

from rl_slam.agent.ddpg import CheckpointError, DDPGAgent, configure_torch
from rl_slam.agent.params import DDPGParams, load_params
from rl_slam.agent.train import train
from rl_slam.env.nav_env import NavEnv, observation_scale, speed_caps
from rl_slam.env.rbpf_map import MapperLibraryError, RbpfMap
from rl_slam.reward.params import RewardParams
from rl_slam.sim.lidar import AGENT_LIDAR
from rl_slam.sim.navigation import EpisodeParams
from rl_slam.sim.robot import ROSBOT
from rl_slam.sim.world import WorldError, load_world

from .runner import ActorPolicy, BaselinePolicy, evaluate_to_dir, policy_agent
from .targets import targets_for


MAP_SOURCES = ("rbpf", "ground-truth")


def parse_overrides(items):
    overrides = {}
    defaults = DDPGParams()
    for item in items:
        key, _, value = item.partition("=")
        if not hasattr(defaults, key):
            raise ValueError(f"unknown DDPG parameter '{key}'")
        kind = type(getattr(defaults, key))
        if kind is bool:
            if value not in ("true", "false"):
                raise ValueError(f"DDPG parameter '{key}' takes true or false, got '{value}'")
            overrides[key] = value == "true"
            continue
        try:
            number = float(value)
        except ValueError:
            raise ValueError(f"DDPG parameter '{key}' takes a number, got '{value}'") from None
        if kind is int and not number.is_integer():
            raise ValueError(f"DDPG parameter '{key}' takes a whole number, got '{value}'")
        overrides[key] = kind(number)
    return overrides


def main(argv: Optional[Sequence[str]] = None) -> int:
    defaults = RewardParams()
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--world", default="Env-1")
    parser.add_argument("--steps", type=int, default=20000, help="environment-step budget")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--standard", action="store_true", help="eq. (reward) instead of the shaped one")
    parser.add_argument("--reached", type=float, default=defaults.reached_reward)
    parser.add_argument("--collision", type=float, default=defaults.collision_reward)
    parser.add_argument("--timeout", type=float, default=defaults.timeout_reward)
    parser.add_argument("--decay", type=float, default=defaults.decay_rate)
    parser.add_argument("--scale", type=float, default=defaults.dense_scale)
    parser.add_argument("--eval-episodes", type=int, default=50)
    parser.add_argument("--eval-seed", type=int, default=0)
    parser.add_argument("--config", type=Path, help="DDPG parameter file (default: the paper's, config/ddpg.yaml)")
    parser.add_argument("--ddpg", nargs="*", default=[], help="DDPGParams overrides, key=value")
    parser.add_argument("--map", choices=MAP_SOURCES, default="rbpf",
                        help="the shaped reward's map: the RBPF mapper's (config/mapper.yaml) or the true one")
    parser.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint.pt up to --steps")
    args = parser.parse_args(argv)
    configure_torch()
    try:
        if args.steps < 1 or args.eval_episodes < 1:
            raise ValueError(f"--steps and --eval-episodes must be at least 1, got {args.steps} and "
                             f"{args.eval_episodes}")
        overrides = parse_overrides(args.ddpg)
        ddpg = load_params(args.config, **overrides)
        reward = RewardParams(shaped=not args.standard, reached_reward=args.reached, collision_reward=args.collision,
                              timeout_reward=args.timeout, decay_rate=args.decay, dense_scale=args.scale)
        world = load_world(args.world)
        # The standard reward ignores the map: no mapper to run.
        map_source = RbpfMap(seed=args.seed) if reward.shaped and args.map == "rbpf" else None
    except (OSError, ValueError, WorldError, MapperLibraryError) as exc:
        print(f"tune_reward: {exc}", file=sys.stderr)
        return 1
    env = NavEnv(world, reward=reward, map_source=map_source, **speed_caps(ddpg), seed=args.seed)
    agent = DDPGAgent(44, ddpg, seed=args.seed, observation_scale=observation_scale(AGENT_LIDAR, **speed_caps(ddpg)))
    try:
        counters = train(env, agent, 10**9, args.out, args.seed, resume=args.resume, checkpoint_every=25,
                         log_every=25, max_env_steps=args.steps,
                         demonstrator=BaselinePolicy() if ddpg.demonstration_steps else None)
    except CheckpointError as exc:
        print(f"tune_reward: {exc}", file=sys.stderr)
        return 1
    targets = targets_for(world, ROSBOT)
    targets = targets.first(args.eval_episodes)
    eval_env = NavEnv(world, reward=reward, episode=EpisodeParams(max_steps=300), **speed_caps(ddpg),
                      seed=args.eval_seed)
    policy = ActorPolicy(policy_agent(ddpg, agent.policy_state_dict()))
    result = evaluate_to_dir(eval_env, policy, targets, args.out / "eval", 300, args.eval_seed)
    summary = {"reward": dataclasses.asdict(reward), "ddpg": dataclasses.asdict(ddpg),
               "map": args.map if reward.shaped else None,
               "env_steps": counters["env_steps"],
               "train_s": round(counters["wall_time_s"], 1), "eval": result, "world": args.world, "seed": args.seed}
    (args.out / "result.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":  # what reproduce's training processes run
    sys.exit(main())
