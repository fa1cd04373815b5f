"""One-off (session 31): does a policy state with more than the paper's 44 numbers reach the hard targets
(../2026-12-21_hard_targets/: goal behind, straight line blocked)? Two variants of NavEnv's observation:
  rear:   + 7 rays behind the robot (a 16-ray, 22.5-degree, 360-degree scanner at the laser's mount, 0.2-2 m,
          the rays with |angle| > 90 degrees): what the 180-degree view cannot see while it detours;
  memory: + the observations of 5 and 10 steps (0.5 and 1 s) before, 132 numbers (frame stacking).
  zeros:  + 7 inputs that are always 0 (the rear view's width without its information: a control);
  paper:  the paper's 44 numbers (NavEnv as it is), to check that variant_train.py trains as session 28's runs did.
Trained by variant_train.py (variant_train.diff: session 28's snapshots_train.py with these), scored here as
session 30's ema_eval_outcomes.py scores (the delivered average at every 10k steps from 80k, per-target outcomes).
usage: state_variants.py VARIANT RUN_DIR OUT.json TAU"""
import json, math, sys
from collections import deque
from pathlib import Path
import numpy as np
import torch
from rl_slam.agent.ddpg import DDPGAgent, configure_torch
from rl_slam.agent.params import load_params
from rl_slam.env.nav_env import NavEnv, observation_scale
from rl_slam.eval.metrics import summarise
from rl_slam.eval.runner import ActorPolicy, run_episodes
from rl_slam.eval.targets import draw_targets, targets_for
from rl_slam.sim.lidar import AGENT_LIDAR, Lidar, LidarParams, to_observation
from rl_slam.sim.navigation import EpisodeParams
from rl_slam.sim.robot import ROSBOT
from rl_slam.sim.world import load_world

REAR_LIDAR = LidarParams(num_beams=16, fov=2 * math.pi, min_range=0.2, max_range=2.0, noise_std=0.01)
REAR_BEAMS = np.abs(REAR_LIDAR.angles()) > math.pi / 2 + 1e-9
MEMORY_LAGS = (5, 10)


class RearViewEnv(NavEnv):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        sim = self.simulator
        sim.lidars["rear"] = Lidar(sim._client, REAR_LIDAR, sim.robot.laser_offset[:2],
                                   (sim.robot.length, sim.robot.width), sim._rng)

    def _observation(self):
        rear = to_observation(self.simulator.scan("rear"), REAR_LIDAR)[REAR_BEAMS]
        return np.concatenate([super()._observation(), rear]).astype(np.float32)


class ZeroPaddedEnv(NavEnv):
    def _observation(self):
        return np.concatenate([super()._observation(), np.zeros(int(REAR_BEAMS.sum()))]).astype(np.float32)


class MemoryEnv(NavEnv):
    def reset(self, **kwargs):
        observation, info = super().reset(**kwargs)
        self._history = deque([observation] * (max(MEMORY_LAGS) + 1), maxlen=max(MEMORY_LAGS) + 1)
        return self._stacked(), info

    def step(self, action):
        observation, reward, terminated, truncated, info = super().step(action)
        self._history.append(observation)
        return self._stacked(), reward, terminated, truncated, info

    def _stacked(self):
        return np.concatenate([self._history[-1]] + [self._history[-1 - lag] for lag in MEMORY_LAGS])


def variant_env(variant, *args, **kwargs):
    return {"paper": NavEnv, "rear": RearViewEnv, "zeros": ZeroPaddedEnv, "memory": MemoryEnv}[variant](*args, **kwargs)


def variant_agent(variant, ddpg, seed=0):
    base = observation_scale(AGENT_LIDAR, ddpg.max_linear_speed, ddpg.max_angular_speed)
    scale = {"paper": base, "rear": np.concatenate([base, np.full(int(REAR_BEAMS.sum()), REAR_LIDAR.max_range)]),
             "zeros": np.concatenate([base, np.ones(int(REAR_BEAMS.sum()))]),
             "memory": np.tile(base, 1 + len(MEMORY_LAGS))}[variant]
    return DDPGAgent(len(scale), ddpg, seed=seed, observation_scale=scale.astype(np.float32))


def eval_variant(variant, run, out, tau):
    params = load_params("config/ddpg_td3.yaml")
    world = load_world("Env-1")
    lists = {"eval": targets_for(world, ROSBOT), "validation": draw_targets(world, ROSBOT.radius, 100, seed=1)}
    env = variant_env(variant, world, episode=EpisodeParams(max_steps=300), seed=0)
    agent = variant_agent(variant, params)
    snaps = [torch.load(f, weights_only=True) for f in sorted((run / "snapshots").glob("*.pt"))]

    def env_steps(actor_updates):  # one critic update per step after the 1000 warm-up steps, an actor update per two
        return 1000 + 2 * actor_updates

    def score(state):
        agent.actor.load_state_dict(state)
        records = {name: run_episodes(env, ActorPolicy(agent), targets, 300, seed=0 if name == "eval" else 1)
                   for name, targets in lists.items()}
        return {**{name: summarise(r)["success_ratio"] for name, r in records.items()},
                **{f"{name}_outcomes": [e.outcome for e in r] for name, r in records.items()}}

    results, average = [], {k: v.clone() for k, v in snaps[0]["actor"].items()}
    wanted = list(range(80000, env_steps(snaps[-1]["actor_updates"]) + 1, 10000))
    for before, after in zip(snaps, snaps[1:]):
        a = 1.0 - (1.0 - tau) ** (after["actor_updates"] - before["actor_updates"])
        for k in average:
            average[k].mul_(1 - a).add_(a * 0.5 * (before["actor"][k] + after["actor"][k]))
        while wanted and env_steps(after["actor_updates"]) >= wanted[0]:
            results.append({"tau": tau, "env_steps": wanted.pop(0), **score(average)})
            print({k: v for k, v in results[-1].items() if "outcomes" not in k}, flush=True)
    out.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    configure_torch()
    eval_variant(sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3]), float(sys.argv[4]))
