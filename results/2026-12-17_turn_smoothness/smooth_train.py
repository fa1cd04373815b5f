"""One-off (session 11): session 9's ema_train.py (results/2026-12-17_policy_average) as it ran here, with its extra
moving averages emptied (EMA_TAUS = {}) and turn_smoothness from the command line:
    python3 smooth_train.py SEED OUT_DIR STEPS TURN_SMOOTHNESS
ROS-free training as train.launch trains (config/ddpg_td3.yaml, shaped, Env-1); every 10k steps it snapshots the
policy training delivers (the moving average of the actor at policy_average_tau)."""
import sys, copy, json, time
from concurrent.futures import Future
from pathlib import Path
import torch
sys.setswitchinterval(0.0001)
from rl_slam.agent.ddpg import DDPGAgent, configure_torch, save_atomically
from rl_slam.agent.params import load_params
from rl_slam.agent.train import train
from rl_slam.env.nav_env import NavEnv, observation_scale
from rl_slam.reward.params import RewardParams
from rl_slam.sim.lidar import AGENT_LIDAR
from rl_slam.sim.world import load_world

EMA_TAUS = {}

class EMAAgent(DDPGAgent):
    def __init__(self, *a, **k):
        super().__init__(*a, **k)
        self.emas = {name: copy.deepcopy(self.actor).requires_grad_(False) for name in EMA_TAUS}
    def update(self, batch=None):
        out = super().update(batch)
        if self.updates % self.params.policy_delay == 0:
            with torch.no_grad():
                online = list(self.actor.parameters())
                for name, tau in EMA_TAUS.items():
                    torch._foreach_lerp_(list(self.emas[name].parameters()), online, tau)
        return out

def main():
    seed, out, steps = int(sys.argv[1]), Path(sys.argv[2]), int(sys.argv[3])
    configure_torch()
    params = load_params("config/ddpg_td3.yaml", turn_smoothness=float(sys.argv[4]))
    world = load_world("Env-1")
    env = NavEnv(world, reward=RewardParams(shaped=True), seed=seed)
    agent = EMAAgent(44, params, seed=seed, observation_scale=observation_scale(
        AGENT_LIDAR, params.max_linear_speed, params.max_angular_speed))
    snaps = out / "snapshots"; snaps.mkdir(parents=True, exist_ok=True)
    def validate(policy):
        # called by train() on the loop thread after the step's update finished
        n = agent.updates
        save_atomically(policy, snaps / f"{n:07d}_average.pt")
        for name, net in agent.emas.items():
            save_atomically({k: v.clone() for k, v in net.state_dict().items()}, snaps / f"{n:07d}_{name}.pt")
        f = Future(); f.set_result({"success_ratio": 0.0, "collisions": 0, "timeouts": 0, "actions_mean": 0.0})
        return f
    started = time.time()
    counters = train(env, agent, 10**9, out, seed, checkpoint_every=10**9, log_every=50, max_env_steps=steps,
                     validate=validate, validate_every=10000)
    (out / "done.json").write_text(json.dumps({"wall_s": time.time() - started, "env_steps": counters["env_steps"],
                                              "episodes": counters["episodes"], "updates": agent.updates}))

if __name__ == "__main__":
    main()
