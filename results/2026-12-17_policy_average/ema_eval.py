"""One-off (session 9): every snapshot of ema_train.py on the validation's targets (seed 1, as train.launch
validates) and on the evaluation's (the world's stored list, seed 0), map-less, <= 300 actions."""
import sys, json
from pathlib import Path
import torch
from rl_slam.agent.ddpg import configure_torch
from rl_slam.agent.params import load_params
from rl_slam.env.nav_env import NavEnv
from rl_slam.eval.metrics import summarise
from rl_slam.eval.runner import ActorPolicy, policy_agent, run_episodes
from rl_slam.eval.targets import draw_targets, targets_for
from rl_slam.reward.params import RewardParams
from rl_slam.sim.navigation import EpisodeParams
from rl_slam.sim.robot import get_robot
from rl_slam.sim.world import load_world

def main():
    out = Path(sys.argv[1]); min_updates = int(sys.argv[2]); part, parts = int(sys.argv[3]), int(sys.argv[4])
    configure_torch()
    world, robot = load_world("Env-1"), get_robot("rosbot")
    env = NavEnv(world, robot, RewardParams(shaped=True), EpisodeParams(max_steps=300), seed=0)
    sets = {"val": (draw_targets(world, robot.radius, 100, 1), 1), "eval": (targets_for(world, robot).first(100), 0)}
    agent = policy_agent(load_params("config/ddpg_td3.yaml"), None)
    results_path = out / f"eval_results_{part}.json"
    results = json.loads(results_path.read_text()) if results_path.exists() else {}
    files = sorted(p for p in (out / "snapshots").glob("*.pt") if int(p.name[:7]) >= min_updates)
    for i, path in enumerate(files):
        if i % parts != part or path.name in results:
            continue
        agent.actor.load_state_dict(torch.load(path, weights_only=True))
        entry = {}
        for name, (targets, seed) in sets.items():
            s = summarise(run_episodes(env, ActorPolicy(agent), targets, 300, seed))
            entry[name] = s["success_ratio"]
        results[path.name] = entry
        results_path.write_text(json.dumps(results, indent=1))
        print(path.name, entry, flush=True)

if __name__ == "__main__":
    main()
