"""One-off: which of Env-1's 100 evaluation targets the eight default train.launch runs miss (with drifting odometry
and without), and what those targets look like: the straight line's clearance, the goal's bearing at the start,
the planned path against the straight line.
usage: hard_targets.py OUT_DIR   (writes targets.csv, by_bearing_and_clearance.png, hard_targets.png,
       run8_drift.png, run8_no_drift.png)"""
import csv, math, sys
from dataclasses import replace
from pathlib import Path
import numpy as np
from rl_slam.baseline.planner import GlobalPlanner
from rl_slam.env.nav_env import NavEnv
from rl_slam.eval.runner import ActorPolicy, load_actor, run_episodes
from rl_slam.eval.targets import targets_for
from rl_slam.sim.render import render_world
from rl_slam.sim.navigation import EpisodeParams
from rl_slam.sim.odometry import PERFECT_ODOMETRY, OdometryNoise
from rl_slam.sim.robot import ROSBOT
from rl_slam.sim.world import load_world

RUNS = ["2026-12-18_train_launch_angular_update", "2026-12-18_train_launch_angular_update_run2",
        "2026-12-20_train_launch_run3", "2026-12-20_train_launch_debian13", "2026-12-20_train_launch_run5",
        "2026-12-20_train_launch_run6", "2026-12-20_train_launch_run7", "2026-12-20_train_launch_run8"]
world = load_world("Env-1")
targets = targets_for(world, ROSBOT)
planner = GlobalPlanner(world, ROSBOT.radius)


def outcomes(run, folder):
    with open(Path("results") / run / folder / "episodes.csv") as f:
        return [row["outcome"] for row in csv.DictReader(f)]


def is_hard(row):
    """The goal outside the 180-degree scan at the start, and the straight line not drivable."""
    return abs(row["bearing_deg"]) > 90 and row["line_clearance_m"] < 0


drift = np.array([outcomes(r, "eval") for r in RUNS])
exact = np.array([outcomes(r, "eval_perfect_odometry") for r in RUNS])
rows = []
for i, pair in enumerate(targets.pairs):
    (x, y, yaw), (gx, gy) = pair.start, pair.goal
    euclid = math.hypot(gx - x, gy - y)
    plan = planner.plan((x, y), (gx, gy))
    path = float(np.sum(np.linalg.norm(np.diff(plan, axis=0), axis=1)))
    line = np.linspace((x, y), (gx, gy), 200)
    line_clearance = float(np.min(world.signed_distance(line))) - ROSBOT.radius  # < 0: the robot cannot drive it
    bearing = math.degrees(math.atan2(gy - y, gx - x) - yaw)
    bearing = (bearing + 180) % 360 - 180
    rows.append({"index": i, "euclid_m": euclid, "path_m": path, "detour": path / euclid,
                 "line_clearance_m": line_clearance, "bearing_deg": bearing,
                 "reached_drift": int(np.sum(drift[:, i] == "reached")),
                 "reached_exact": int(np.sum(exact[:, i] == "reached")),
                 "collided_drift": int(np.sum(drift[:, i] == "collided")),
                 "collided_exact": int(np.sum(exact[:, i] == "collided"))})
out = Path(sys.argv[1])
with open(out / "targets.csv", "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

fig, ax = plt.subplots(figsize=(7.5, 4.6), dpi=100)
reached = np.array([r["reached_drift"] + r["reached_exact"] for r in rows]) / 16
dots = ax.scatter([r["bearing_deg"] for r in rows], [r["line_clearance_m"] for r in rows], c=100 * reached,
                  cmap="RdYlGn", vmin=0, vmax=100, s=40, edgecolors="k", linewidths=0.4)
for r, share in zip(rows, reached):
    if share < 0.75:
        ax.annotate(str(r["index"]), (r["bearing_deg"], r["line_clearance_m"]), xytext=(4, 3),
                    textcoords="offset points", fontsize=7)
ax.axhline(0.0, color="k", lw=0.6, ls="--")
for x in (-90, 90):
    ax.axvline(x, color="k", lw=0.6, ls="--")
fig.colorbar(dots, ax=ax, label="reached (% of 16 evaluations)")
ax.set_xlabel("goal bearing at the start (deg; beyond +-90 the 180-degree scan does not see it)")
ax.set_ylabel("straight line's clearance minus robot radius (m)")
ax.set_title("Env-1's 100 targets, eight default runs with and without odometry drift", fontsize=9)
fig.tight_layout()
fig.savefig(out / "by_bearing_and_clearance.png")
plt.close(fig)
hard = [pair for pair, r in zip(targets.pairs, rows) if is_hard(r)]
render_world(world, out / "hard_targets.png", ROSBOT.radius, episodes=[(p.start, p.goal) for p in hard],
             title=f"Env-1: the {len(hard)} targets with the goal behind the robot and the straight line blocked")

# How run 8's policy drives the hard targets that at most half of the 16 evaluations reach: its true trajectories,
# replayed as train.launch's evaluations ran them (episode i seeded i), with drifting odometry and without; each
# replayed outcome must match run 8's episodes.csv.
policy = ActorPolicy(load_actor("results/2026-12-20_train_launch_run8/actor.pt", "config/ddpg_td3.yaml"))
chosen = [r["index"] for r in rows if is_hard(r) and r["reached_drift"] + r["reached_exact"] <= 8]
for folder, odometry_noise, outcomes_run8, picture in (
        ("eval", OdometryNoise(), drift, "run8_drift.png"),
        ("eval_perfect_odometry", PERFECT_ODOMETRY, exact, "run8_no_drift.png")):
    env = NavEnv(world, episode=EpisodeParams(max_steps=300), odometry_noise=odometry_noise, seed=0)
    expected = outcomes_run8[RUNS.index("2026-12-20_train_launch_run8")]
    trajectories, pairs = {}, []
    for index in chosen:
        poses = []
        step = env.step

        def step_recording_pose(action):
            result = step(action)
            poses.append(env.simulator.pose)
            return result

        env.step = step_recording_pose
        record, = run_episodes(env, policy, replace(targets, pairs=(targets.pairs[index],)), 300, seed=index)
        env.step = step
        assert record.outcome == expected[index], f"{folder} {index}: replayed {record.outcome}, run 8 {expected[index]}"
        pair = targets.pairs[index]
        trajectories[f"{index}: {record.outcome}"] = np.array([pair.start[:2]] + [p[:2] for p in poses])
        pairs.append((pair.start, pair.goal))
    condition = "drifting odometry" if folder == "eval" else "odometry without drift"
    render_world(world, out / picture, ROSBOT.radius, episodes=pairs, trajectories=trajectories,
                 title=f"Run 8's policy, {condition}, on the hardest targets (true paths; stars: goals)")
    print(folder, {i: str(expected[i]) for i in chosen})
