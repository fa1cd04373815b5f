"""One-off: moving averages of the online actor formed afterwards from snapshots_train.py's snapshots, each evaluated
map-less on Env-1's 100 targets (drifting odometry, as train.launch's evaluation) and the validation's 100 pairs.
usage: ema_eval.py RUN_DIR OUT.json TAU [TAU ...]   (evaluates at every 10k env steps from 80k)"""
import json, sys
from pathlib import Path
import torch
from rl_slam.agent.ddpg import configure_torch, load_checkpoint
from rl_slam.agent.params import load_params
from rl_slam.env.nav_env import NavEnv
from rl_slam.eval.runner import ActorPolicy, policy_agent, run_episodes
from rl_slam.eval.metrics import summarise
from rl_slam.eval.targets import targets_for, draw_targets
from rl_slam.sim.navigation import EpisodeParams
from rl_slam.sim.robot import ROSBOT
from rl_slam.sim.world import load_world

run, out, taus = Path(sys.argv[1]), Path(sys.argv[2]), [float(t) for t in sys.argv[3:]]
configure_torch()
params = load_params("config/ddpg_td3.yaml")
world = load_world("Env-1")
import os
count = int(os.environ.get("EMA_EPISODES", "100"))  # fewer for a smoke test
lists = {"eval": targets_for(world, ROSBOT).first(count),
         "validation": draw_targets(world, ROSBOT.radius, 100, seed=1).first(count)}
env = NavEnv(world, episode=EpisodeParams(max_steps=300), seed=0)
files = sorted((run / "snapshots").glob("*.pt"))
snaps = [torch.load(f, weights_only=True) for f in files]
def env_steps(actor_updates):  # one critic update per step after the 1000 warm-up steps, an actor update per two
    return 1000 + 2 * actor_updates
points = list(range(80000, int(env_steps(snaps[-1]["actor_updates"])) + 1, 10000))

def score(state):
    policy = ActorPolicy(policy_agent(params, state))
    return {name: summarise(run_episodes(env, policy, targets, 300, seed=0 if name == "eval" else 1))["success_ratio"]
            for name, targets in lists.items()}

results = []
for tau in taus:
    average = {k: v.clone() for k, v in snaps[0]["actor"].items()}
    wanted = list(points)
    for before, after in zip(snaps, snaps[1:]):
        n = after["actor_updates"] - before["actor_updates"]
        a = 1.0 - (1.0 - tau) ** n
        for k in average:
            average[k].mul_(1 - a).add_(a * 0.5 * (before["actor"][k] + after["actor"][k]))
        here = env_steps(after["actor_updates"])
        while wanted and here >= wanted[0]:
            results.append({"tau": tau, "env_steps": wanted.pop(0), **score(average)}); print(results[-1], flush=True)
    if tau == params.policy_average_tau:  # the approximation against the average that training kept
        results.append({"tau": tau, "env_steps": "end", **score(average)}); print(results[-1], flush=True)
        kept = load_checkpoint(run / "checkpoint.pt")["actor_average"]
        diff = max(float((kept[k] - average[k]).abs().max() / kept[k].abs().max()) for k in kept)
        results.append({"tau": "checkpoint's average", "env_steps": "end", "max_rel_weight_diff": diff, **score(kept)})
        print(results[-1], flush=True)
out.write_text(json.dumps(results, indent=1))
