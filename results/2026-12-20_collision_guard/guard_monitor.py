"""How policy_navigator_node's collision guard would have judged trained policies' commands (a one-off record of
this measurement; README beside it).

Each policy drives Env-1's 100 evaluation targets as `rosrun rl_slam evaluate` does (its own view, drifting odometry,
noise seed i for episode i, 300 actions). Before each action, every guard setting checks the command against the
returns of the simulator's 360-degree scanner (the mapper's, RPLIDAR A2 class) and notes the first step it would
have stopped at; a variant also checks the returns of the scans of the last MEMORY control periods, moved into the
current base frame by odometry (what a costmap would remember of obstacles that went below the scanner's range_min
or out of its view). The guard only watches, so every setting sees the same episodes: with it in charge, an episode it
stops is aborted there and one it never stops runs as here.
    python3 guard_monitor.py --out monitor.jsonl ACTOR.pt [ACTOR.pt ...]
    python3 guard_monitor.py --table monitor.jsonl      # the README's table
"""

import argparse
import itertools
import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from rl_slam.agent.ddpg import configure_torch
from rl_slam.deploy.collision_guard import CollisionGuard, GuardParams
from rl_slam.deploy.scan_adapter import ScanAdapter, ScanGeometry
from rl_slam.env.map_source import GroundTruthMap
from rl_slam.env.nav_env import NavEnv
from rl_slam.eval.goal_execution import action_to_command
from rl_slam.eval.runner import load_actor, run_episodes
from rl_slam.eval.targets import targets_for
from rl_slam.sim.lidar import AGENT_LIDAR, MAPPER_LIDAR
from rl_slam.sim.robot import ROSBOT
from rl_slam.sim.world import load_world

CONFIG = Path(__file__).resolve().parents[2] / "config" / "ddpg_td3.yaml"
MARGINS = (0.0, 0.01, 0.02, 0.05)
HORIZONS = (0.1, 0.25, 0.4)
MEMORY = (0, 5)


class WithScanner(GroundTruthMap):
    """The true map for the reward (unused here) and the 360-degree scanner, cast after every reset and step."""

    lidars = {"rplidar_360": MAPPER_LIDAR}

    def __init__(self, world):
        super().__init__(world)
        self.latest = None

    def start_episode(self, simulator):
        self.observe(simulator)

    def observe(self, simulator):
        self.latest = simulator.scan("rplidar_360")


class WatchedPolicy:
    """The actor; each guard notes the first action of each episode it would have stopped."""

    def __init__(self, agent):
        self.agent = agent
        mount = ROSBOT.laser_offset[:2]
        lidar = MAPPER_LIDAR
        self.adapter = ScanAdapter(ScanGeometry(lidar.angle_min, lidar.angle_increment, lidar.num_beams,
                                                lidar.min_range, lidar.max_range), mount, np.eye(2), AGENT_LIDAR,
                                   mount, (ROSBOT.length, ROSBOT.width))
        self.guards = {(m, h): CollisionGuard((ROSBOT.length, ROSBOT.width), GuardParams(m, h))
                       for m, h in itertools.product(MARGINS, HORIZONS)}
        self.stops = []  # per episode: {(margin, horizon, memory): action index}

    def reset(self, start, goal, env):
        self.stops.append({})
        self.actions = 0
        self.recent = []  # (odometry pose, returns in its base frame) of the last max(MEMORY) scans

    def act(self, observation, env):
        action = self.agent.act(observation, explore=False)
        command = action_to_command(action, self.agent.params.max_linear_speed, self.agent.params.max_angular_speed)
        pose = env.simulator.odometry.pose
        points = self.adapter.points(env.map_source.latest)
        remembered = np.concatenate([points] + [in_base_frame(old_points, old_pose, pose)
                                                for old_pose, old_points in self.recent[-max(MEMORY):]])
        self.recent = self.recent[-max(MEMORY) + 1:] + [(pose, points)]
        for (margin, horizon), guard in self.guards.items():
            for memory in MEMORY:
                setting = (margin, horizon, memory)
                seen = remembered if memory else points
                if setting not in self.stops[-1] and guard.threat(seen, *command) is not None:
                    self.stops[-1][setting] = self.actions
        self.actions += 1
        return action


def in_base_frame(points, then, now):
    """Base-frame points of the pose `then` in the base frame of the pose `now` (odometry poses)."""
    c, s = np.cos(then[2]), np.sin(then[2])
    world = points @ np.array([[c, s], [-s, c]]) + np.asarray(then[:2])
    c, s = np.cos(now[2]), np.sin(now[2])
    return (world - np.asarray(now[:2])) @ np.array([[c, -s], [s, c]])


def setting_name(margin, horizon, memory):
    return f"{margin:g}/{horizon:g}/{memory}"


def table(path):
    """Per guard setting: episodes it would stop among those that reached the goal, collided and timed out, and
    how many actions before the collision it stopped."""
    episodes = [json.loads(line) for line in Path(path).read_text().splitlines()]
    counts = {outcome: sum(e["outcome"] == outcome for e in episodes) for outcome in ("reached", "collided",
                                                                                       "timed_out")}
    print(f"| margin (m) / horizon (s) / scans remembered | reached, stopped (of {counts['reached']}) | collided, "
          f"stopped before (of {counts['collided']}) | actions before the collision (median, min) | timed out, stopped (of "
          f"{counts['timed_out']}) | success with the guard |")
    print("| --- | --- | --- | --- | --- | --- |")
    for margin, horizon, memory in itertools.product(MARGINS, HORIZONS, MEMORY):
        setting = setting_name(margin, horizon, memory)
        stopped = {outcome: [e for e in episodes if e["outcome"] == outcome and setting in e["stops"]]
                   for outcome in counts}
        lead = [e["actions"] - e["stops"][setting] for e in stopped["collided"]]
        lead_text = f"{np.median(lead):g}, {min(lead)}" if lead else "-"
        success = (counts["reached"] - len(stopped["reached"])) / len(episodes)
        print(f"| {setting} | {len(stopped['reached'])} | {len(stopped['collided'])} | {lead_text} | "
              f"{len(stopped['timed_out'])} | {100 * success:.1f} % |")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("policies", nargs="*")
    parser.add_argument("--pairs", type=int, default=100, help="the first N of the 100 targets")
    parser.add_argument("--out", default="monitor.jsonl", help="where the episodes go, one JSON line each")
    parser.add_argument("--table", help="a monitor.jsonl to summarise instead")
    args = parser.parse_args()
    if args.table:
        return table(args.table)
    configure_torch()
    world = load_world("Env-1")
    targets = targets_for(world, ROSBOT)
    targets = replace(targets, pairs=targets.pairs[:args.pairs])
    for path in args.policies:
        policy = WatchedPolicy(load_actor(path, CONFIG))
        env = NavEnv(world, map_source=WithScanner(world))
        records = run_episodes(env, policy, targets, max_actions=300)
        env.close()
        with open(args.out, "a") as out:
            for record, stops in zip(records, policy.stops):
                out.write(json.dumps({"policy": path, "episode": record.index, "outcome": record.outcome,
                                      "actions": record.actions,
                                      "stops": {setting_name(*setting): step
                                                for setting, step in sorted(stops.items())}})
                          + "\n")


if __name__ == "__main__":
    sys.exit(main())
