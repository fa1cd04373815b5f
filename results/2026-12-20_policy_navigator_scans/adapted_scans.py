"""How trained policies fare on other scanners' scans adapted by policy_navigator_node's ScanAdapter (a one-off
record of this measurement; README beside it).

Each policy drives Env-1's 100 evaluation targets (noise seed i for episode i, 300 actions, as `rosrun rl_slam
evaluate`) once per view: its own simulated 40-beam scanner, and scans of simulated real scanners adapted to that
view. Every run carries every scanner and casts all of them every step, so that the noise draws, which they share
with the odometry, are the same in every run: only what the policy is shown differs.
    python3 adapted_scans.py [--perfect-odometry] ACTOR.pt [ACTOR.pt ...]
"""

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from rl_slam.agent.ddpg import configure_torch
from rl_slam.deploy.scan_adapter import ScanAdapter, ScanGeometry
from rl_slam.env.map_source import GroundTruthMap
from rl_slam.env.nav_env import NavEnv
from rl_slam.eval.metrics import summarise
from rl_slam.eval.runner import load_actor, run_episodes
from rl_slam.eval.targets import targets_for
from rl_slam.sim.lidar import AGENT_LIDAR, MAPPER_LIDAR, LidarParams, to_observation
from rl_slam.sim.odometry import PERFECT_ODOMETRY, OdometryNoise
from rl_slam.sim.robot import ROSBOT
from rl_slam.sim.world import load_world

CONFIG = Path(__file__).resolve().parents[2] / "config" / "ddpg_td3.yaml"
SCANNERS = {
    "rplidar_360": MAPPER_LIDAR,  # 360 beams over 360 degrees, 0.15-8 m: the simulated mapper's scanner
    "lms1xx_270": LidarParams(num_beams=541, fov=math.radians(270.0), min_range=0.05, max_range=20.0,
                              noise_std=0.01),  # a SICK LMS1xx at 0.5 degrees
}


class WithScanners(GroundTruthMap):
    """The true map for the reward (unused here) and extra scanners, cast after every reset and step."""

    lidars = SCANNERS

    def __init__(self, world):
        super().__init__(world)
        self.latest = {}

    def start_episode(self, simulator):
        self.observe(simulator)

    def observe(self, simulator):
        self.latest = {name: simulator.scan(name) for name in SCANNERS}


class ViewPolicy:
    """The actor, shown its own scan or an adapted one (view = a SCANNERS name, 'nearest:NAME' for the real beam
    nearest to each policy beam's direction instead of the sector's nearest return)."""

    def __init__(self, agent, view):
        self.agent, self.view = agent, view
        name = view.split(":")[-1]
        if name in SCANNERS:
            lidar = SCANNERS[name]
            mount = ROSBOT.laser_offset[:2]
            self.adapter = ScanAdapter(ScanGeometry(lidar.angle_min, lidar.angle_increment, lidar.num_beams,
                                                    lidar.min_range, lidar.max_range), mount, np.eye(2),
                                       AGENT_LIDAR, mount, (ROSBOT.length, ROSBOT.width))
            beam_angles = lidar.angle_min + lidar.angle_increment * np.arange(lidar.num_beams)
            self.nearest_beam = np.array([np.argmin(np.abs(np.angle(np.exp(1j * (a - beam_angles)))))
                                          for a in AGENT_LIDAR.angles()])

    def reset(self, start, goal, env):
        pass

    def act(self, observation, env):
        if self.view != "own":
            name = self.view.split(":")[-1]
            ranges = env.map_source.latest[name]
            if self.view.startswith("nearest:"):
                picked = ranges[self.nearest_beam]
                picked = np.where(np.isfinite(picked) & (picked > AGENT_LIDAR.max_range), np.inf, picked)
                observation = observation.copy()
                observation[:40] = to_observation(picked, AGENT_LIDAR)
            else:
                observation = observation.copy()
                observation[:40] = to_observation(self.adapter.adapt(ranges), AGENT_LIDAR)
        return self.agent.act(observation, explore=False)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("policies", nargs="+")
    parser.add_argument("--perfect-odometry", action="store_true")
    parser.add_argument("--views", nargs="+", default=["own", "rplidar_360", "lms1xx_270", "nearest:rplidar_360"])
    args = parser.parse_args()
    configure_torch()
    world = load_world("Env-1")
    targets = targets_for(world, ROSBOT)
    odometry = PERFECT_ODOMETRY if args.perfect_odometry else OdometryNoise()
    for path in args.policies:
        agent = load_actor(path, CONFIG)
        for view in args.views:
            env = NavEnv(world, map_source=WithScanners(world), odometry_noise=odometry)
            summary = summarise(run_episodes(env, ViewPolicy(agent, view), targets, max_actions=300))
            env.close()
            print(json.dumps({"policy": path, "view": view, "odometry": "perfect" if args.perfect_odometry
                              else "drifting", **{k: summary[k] for k in ("success_ratio", "collisions",
                                                                          "timeouts", "actions_mean")}}),
                  flush=True)


if __name__ == "__main__":
    sys.exit(main())
