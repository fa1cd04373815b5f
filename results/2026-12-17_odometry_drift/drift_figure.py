"""The true and the odometry trajectory of a policy's episodes on Env-1's evaluation targets (map-less, <= 300
actions): where odometry drift makes a policy time out at the goal it believes it reached."""
import sys, numpy as np
from pathlib import Path
from rl_slam.agent.ddpg import configure_torch
from rl_slam.env.nav_env import NavEnv
from rl_slam.eval.runner import ActorPolicy, load_actor
from rl_slam.eval.targets import targets_for
from rl_slam.sim.navigation import EpisodeParams
from rl_slam.sim.render import render_world
from rl_slam.sim.robot import get_robot
from rl_slam.sim.world import load_world

configure_torch()
actor, indices, out = sys.argv[1], [int(i) for i in sys.argv[2].split(",")], Path(sys.argv[3])
world, robot = load_world("Env-1"), get_robot("rosbot")
env = NavEnv(world, robot, episode=EpisodeParams(max_steps=300), seed=0)
policy = ActorPolicy(load_actor(actor, "config/ddpg_td3.yaml"))
targets = targets_for(world, robot).first(100)
trajectories, goals = {}, []
for i in indices:
    pair = targets.pairs[i]
    obs, _ = env.reset(seed=i, options={"start": pair.start, "goal": pair.goal})
    true_xy, odom_xy = [env.simulator.pose[:2]], [env.simulator.odometry.pose[:2]]
    for _ in range(300):
        obs, _, terminated, truncated, info = env.step(policy.act(obs, env))
        true_xy.append(env.simulator.pose[:2]); odom_xy.append(env.simulator.odometry.pose[:2])
        if terminated or truncated:
            break
    end_error = np.hypot(*(np.array(true_xy[-1]) - pair.goal))
    trajectories[f"target {i}: true ({end_error:.2f} m from the goal at the end)"] = np.array(true_xy)
    trajectories[f"target {i}: by odometry ({obs[40]:.2f} m)"] = np.array(odom_xy)
    goals.append(pair.goal)
    print(i, info["outcome"], "true end distance %.2f, by odometry %.2f" % (end_error, obs[40]))
render_world(world, out, robot.radius, trajectories=trajectories, waypoints=goals,
             title="Time-outs at the goal its odometry reached (run 4's actor.pt)")
