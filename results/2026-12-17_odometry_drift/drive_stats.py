"""Drive a policy on a target list (map-less, <= 300 actions); print success, failures, and how it turns:
mean |w|, mean |dw| per step, and the odometry's position error at the end of each episode."""
import sys, json, numpy as np, torch
from rl_slam.agent.ddpg import configure_torch
from rl_slam.agent.params import load_params
from rl_slam.env.nav_env import NavEnv, goal_polar
from rl_slam.eval.runner import ActorPolicy, policy_agent, load_actor
from rl_slam.eval.targets import draw_targets, targets_for
from rl_slam.sim.navigation import EpisodeParams
from rl_slam.sim.odometry import OdometryNoise
from rl_slam.sim.robot import get_robot
from rl_slam.sim.world import load_world

def drive(agent, targets, seed, noise=OdometryNoise()):
    world, robot = load_world("Env-1"), get_robot("rosbot")
    env = NavEnv(world, robot, episode=EpisodeParams(max_steps=300), odometry_noise=noise, seed=0)
    out = {"reached": 0, "collided": 0, "timed_out": 0, "arrived_by_odometry": 0}; w_abs, dw_abs, odo_err = [], [], []
    pol = ActorPolicy(agent)
    for i, pair in enumerate(targets.pairs):
        obs, _ = env.reset(seed=seed + i, options={"start": pair.start, "goal": pair.goal})
        last = None; outcome = "timed_out"
        for t in range(300):
            a = pol.act(obs, env); w_abs.append(abs(a[1]))
            if last is not None: dw_abs.append(abs(a[1] - last))
            last = a[1]
            obs, r, te, tr, info = env.step(a)
            if te or tr:
                outcome = {1: "reached", 2: "collided"}.get(int(info["outcome"]), "timed_out"); break
        out[outcome] += 1
        if outcome == "timed_out" and obs[40] < 0.25: out["arrived_by_odometry"] += 1
        odo_err.append(float(np.hypot(*(np.array(env.simulator.pose[:2]) - env.simulator.odometry.pose[:2]))))
    out.update(mean_abs_w=float(np.mean(w_abs)), mean_abs_dw=float(np.mean(dw_abs)),
               odom_error_median=float(np.median(odo_err)), odom_error_p90=float(np.percentile(odo_err, 90)))
    return out

if __name__ == "__main__":
    configure_torch()
    world, robot = load_world("Env-1"), get_robot("rosbot")
    sets = {"val": (draw_targets(world, robot.radius, 100, 1), 1), "eval": (targets_for(world, robot).first(100), 0)}
    perfect = "--perfect" in sys.argv
    for path in [a for a in sys.argv[1:] if not a.startswith("--")]:
        if path.endswith("actor.pt") or path.endswith("actor_last.pt"):
            agent = load_actor(path, "config/ddpg_td3.yaml")
        else:
            agent = policy_agent(load_params("config/ddpg_td3.yaml"), torch.load(path, weights_only=True))
        res = {name: drive(agent, t, s) for name, (t, s) in sets.items() if name == "eval" or "--val" in sys.argv}
        if perfect: res["eval_perfect_odometry"] = drive(agent, sets["eval"][0], 0, OdometryNoise(0, 0, 0))
        print(json.dumps({"policy": path, **res}), flush=True)
