"""One-off: the delivered policies' success on the hard targets (goal behind the robot at the start, an obstacle
on the straight line: ../2026-12-21_hard_targets/) and on the rest, over both target lists, from the per-episode
outcomes of ema_eval_outcomes.py.
usage: hard_split.py LABEL=OUTCOMES.json[@MAX_STEPS] [...]   (@MAX_STEPS: only the points up to that many steps)"""
import json, math, sys
import numpy as np
from rl_slam.eval.targets import draw_targets, targets_for
from rl_slam.sim.robot import ROSBOT
from rl_slam.sim.world import load_world

world = load_world("Env-1")
lists = {"eval": targets_for(world, ROSBOT), "validation": draw_targets(world, ROSBOT.radius, 100, seed=1)}


def is_hard(pair):
    (x, y, yaw), goal = pair.start, pair.goal
    behind = abs(math.remainder(math.atan2(goal[1] - y, goal[0] - x) - yaw, 2 * math.pi)) > math.pi / 2
    blocked = np.min(world.signed_distance(np.linspace((x, y), goal, 200))) < ROSBOT.radius
    return behind and blocked


hard = {name: [is_hard(p) for p in targets.pairs] for name, targets in lists.items()}
print("hard targets:", {name: int(sum(flags)) for name, flags in hard.items()})
for argument in sys.argv[1:]:
    label, path = argument.split("=", 1)
    path, _, max_steps = path.partition("@")
    points = [r for r in json.load(open(path))
              if isinstance(r["env_steps"], int) and r["env_steps"] <= int(max_steps or 10**9)]
    reached = {True: [], False: []}
    for point in points:
        for name, flags in hard.items():
            for flag, outcome in zip(flags, point[f"{name}_outcomes"]):
                reached[flag].append(outcome == "reached")
    lists = {name: 100 * np.mean([point[name] for point in points]) for name in hard}
    print(f"{label}: {len(points)} points, eval {lists['eval']:.1f} %, validation {lists['validation']:.1f} %, "
          f"hard {100 * np.mean(reached[True]):.1f} % of {len(reached[True])}, "
          f"rest {100 * np.mean(reached[False]):.1f} % of {len(reached[False])}")
