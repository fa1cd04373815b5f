"""One-off (session 11): every snapshot of a smooth_train.py run from MIN_UPDATES on, on the validation's targets
(seed 1, as train.launch validates) and the evaluation's (the world's list), map-less, <= 300 actions:
    python3 snapshot_eval.py RUN_DIR MIN_UPDATES"""
import sys, json
from pathlib import Path
sys.path.insert(0, "results/2026-12-17_odometry_drift")
import torch
from drive_stats import drive
from rl_slam.agent.ddpg import configure_torch
from rl_slam.agent.params import load_params
from rl_slam.eval.runner import policy_agent
from rl_slam.eval.targets import draw_targets, targets_for
from rl_slam.sim.robot import get_robot
from rl_slam.sim.world import load_world

configure_torch()
run, min_updates = Path(sys.argv[1]), int(sys.argv[2])
world, robot = load_world("Env-1"), get_robot("rosbot")
sets = {"val": (draw_targets(world, robot.radius, 100, 1), 1), "eval": (targets_for(world, robot).first(100), 0)}
agent = policy_agent(load_params("config/ddpg_td3.yaml"), None)
out = run / "snapshot_results.json"
results = json.loads(out.read_text()) if out.exists() else {}
for path in sorted((run / "snapshots").glob("*.pt")):
    if int(path.name[:7]) < min_updates or path.name in results:
        continue
    agent.actor.load_state_dict(torch.load(path, weights_only=True))
    results[path.name] = {name: drive(agent, t, s) for name, (t, s) in sets.items()}
    out.write_text(json.dumps(results, indent=1))
    print(path.name, {k: v["reached"] for k, v in results[path.name].items()}, flush=True)
