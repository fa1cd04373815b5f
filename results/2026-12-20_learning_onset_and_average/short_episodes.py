"""One-off: ROS-free training as `rosrun rl_slam reproduce` trains (shaped reward on the live RBPF map, the TD3
config), but with training episodes capped at MAX_STEPS instead of 1000.  usage: short_episodes.py SEED OUT STEPS MAX_STEPS"""
import sys
from pathlib import Path
from rl_slam.agent.ddpg import DDPGAgent, configure_torch
from rl_slam.agent.params import load_params
from rl_slam.agent.train import train
from rl_slam.env.nav_env import NavEnv, observation_scale
from rl_slam.env.rbpf_map import RbpfMap
from rl_slam.reward.params import RewardParams
from rl_slam.sim.lidar import AGENT_LIDAR
from rl_slam.sim.navigation import EpisodeParams
from rl_slam.sim.world import load_world

seed, out, steps, max_steps = int(sys.argv[1]), Path(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
configure_torch()
ddpg = load_params("config/ddpg_td3.yaml")
env = NavEnv(load_world("Env-1"), reward=RewardParams(shaped=True), map_source=RbpfMap(seed=seed),
             episode=EpisodeParams(max_steps=max_steps), seed=seed)
agent = DDPGAgent(44, ddpg, seed=seed, observation_scale=observation_scale(
    AGENT_LIDAR, ddpg.max_linear_speed, ddpg.max_angular_speed))
train(env, agent, 10**9, out, seed, checkpoint_every=100, log_every=25, max_env_steps=steps)
