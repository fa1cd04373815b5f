"""One-off (session 42). Where the default policies collide: each collided episode of Env-1's 100 evaluation targets
(ROS-free, odometry without drift: the collisions that drift does not explain), the direction of the nearest
obstacle at the contact (a 360-degree ring of rays from the laser), how many steps before it the agent's view had a
beam at its minimum range, and the commands of the last 5 steps.
usage: collisions.py ACTOR [ACTOR ...]"""
import dataclasses
import math
import sys

import numpy as np

from rl_slam.agent.ddpg import configure_torch
from rl_slam.env.nav_env import NavEnv, speed_caps
from rl_slam.eval.runner import ActorPolicy, load_actor
from rl_slam.eval.targets import targets_for
from rl_slam.sim.lidar import AGENT_LIDAR, MAPPER_LIDAR, Lidar
from rl_slam.sim.navigation import EpisodeParams
from rl_slam.sim.odometry import PERFECT_ODOMETRY
from rl_slam.sim.outcome import Outcome
from rl_slam.sim.robot import get_robot
from rl_slam.sim.world import load_world

configure_torch()
print("| run | target | actions | nearest obstacle at the contact (deg, 0 ahead, + left) | steps before it with a beam at "
      "the 0.2 m minimum range | mean v / v_max, last 5 | mean w / w_max, last 5 |")
print("| --- | --- | --- | --- | --- | --- | --- |")
world, robot = load_world("Env-1"), get_robot("rosbot")
targets = targets_for(world, robot)
for path in sys.argv[1:]:
    policy = ActorPolicy(load_actor(path))
    env = NavEnv(world, robot, episode=EpisodeParams(max_steps=300), odometry_noise=PERFECT_ODOMETRY,
                 **speed_caps(policy.agent.params), seed=0)
    ring = Lidar(env.simulator._client, dataclasses.replace(MAPPER_LIDAR, noise_std=0.0, min_range=0.0),
                 robot.laser_offset[:2], (robot.length, robot.width), np.random.default_rng(0))
    for index, pair in enumerate(targets.pairs):
        observation, _ = env.reset(seed=index, options={"start": pair.start, "goal": pair.goal})
        policy.reset(pair.start, pair.goal, env)
        history = []
        for step in range(300):
            action = policy.act(observation, env)
            history.append((observation.copy(), action.copy()))
            observation, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
        if info["outcome"] != Outcome.COLLIDED:
            continue
        ranges = np.asarray(ring.scan(env.simulator.pose, robot.laser_offset[2]), dtype=float)
        ranges = np.where(np.isneginf(ranges), 0.0, ranges)
        beam = int(np.argmin(ranges))
        angle = math.degrees(MAPPER_LIDAR.angle_min + beam * MAPPER_LIDAR.angle_increment)
        angle = (angle + 180) % 360 - 180
        blind = 0
        while blind < len(history) and float(np.min(history[-1 - blind][0][:40])) <= AGENT_LIDAR.min_range + 1e-6:
            blind += 1
        last = history[-5:]
        turning_towards = "towards" if angle * float(history[-1][1][1]) > 0 else "away"
        print(f"| {path.split('/')[-2]} | {index} | {step + 1} | {angle:+.0f} | {blind} | "
              f"{np.mean([a[0] for _, a in last]):.2f} | {np.mean([a[1] for _, a in last]):+.2f} ({turning_towards}) |")
