"""One-off (session 29): as session 28's snapshots_train.py, but the OU noise's sigma drops to SIGMA_TRAINED while
the last 100 episodes' training success is at least 50 % (after 100 episodes) (read from episodes.csv at each episode start; the noise's
random draws are unchanged, so the run is session 28's until the first switch).
usage: noise_train.py SEED OUT STEPS SIGMA_TRAINED
Below: session 28's docstring. One-off: ROS-free training as `rosrun rl_slam reproduce` trains it (Env-1, shaped reward on the live RBPF map,
config/ddpg_td3.yaml), saving the ONLINE actor about every 1000 environment steps (at the first episode end past
each multiple), with its actor-update count, so that moving averages of any rate can be formed afterwards.
usage: snapshots_train.py SEED OUT STEPS"""
import sys
from concurrent.futures import Future
from pathlib import Path
import torch
from rl_slam.agent.ddpg import DDPGAgent, configure_torch
from rl_slam.agent.params import load_params
from rl_slam.agent.train import train
from rl_slam.env.nav_env import NavEnv, observation_scale
from rl_slam.env.rbpf_map import RbpfMap
from rl_slam.reward.params import RewardParams
from rl_slam.sim.lidar import AGENT_LIDAR
from rl_slam.sim.world import load_world

seed, out, steps, sigma_trained = int(sys.argv[1]), Path(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
configure_torch()
ddpg = load_params("config/ddpg_td3.yaml")
env = NavEnv(load_world("Env-1"), reward=RewardParams(shaped=True), map_source=RbpfMap(seed=seed), seed=seed)
agent = DDPGAgent(44, ddpg, seed=seed, observation_scale=observation_scale(
    AGENT_LIDAR, ddpg.max_linear_speed, ddpg.max_angular_speed))
snapshots = out / "snapshots"
snapshots.mkdir(parents=True, exist_ok=True)
torch.save({"actor_updates": 0, "actor": agent.actor.state_dict()}, snapshots / "000000.pt")
agent.policy_state_dict = agent.actor.state_dict  # what train() hands to "validate": the online actor


reset_noise = agent.noise.reset
switches = []


def reset_noise_for_competence():
    rows = (out / "episodes.csv").read_text().splitlines() if (out / "episodes.csv").exists() else []
    success = float(rows[-1].split(",")[5]) if len(rows) > 1 else 0.0
    sigma = sigma_trained if len(rows) > 100 and success >= 0.5 else ddpg.ou_sigma
    if sigma != agent.noise.sigma:
        switches.append((len(rows) - 1, sigma))
        print(f"noise sigma {sigma} from episode {len(rows) - 1} (success {success})", flush=True)
    agent.noise.sigma = sigma
    reset_noise()


agent.noise.reset = reset_noise_for_competence


def snapshot(policy):
    actor_updates = agent.updates // ddpg.policy_delay
    torch.save({"actor_updates": actor_updates, "actor": policy}, snapshots / f"{actor_updates:06d}.pt")
    done = Future()
    done.set_result({"success_ratio": 0.0, "collisions": 0, "timeouts": 0, "actions_mean": 0.0})
    return done


train(env, agent, 10**9, out, seed, checkpoint_every=100, log_every=25, max_env_steps=steps, validate=snapshot,
      validate_every=1000)
