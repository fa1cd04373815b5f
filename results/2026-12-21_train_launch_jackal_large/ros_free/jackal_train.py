"""One-off (session 33): the main job's training as the Jackal, ROS-free, on a roomier world (Env-1 scaled 1.5x)
with the reward's decay rate scaled with it (0.25/m / 1.5), shaped reward on the live RBPF map,
config/ddpg_td3.yaml, validations every 20k steps choosing actor.pt as train.launch does.
usage: jackal_train.py WORLD_YAML SEED OUT STEPS DECAY_RATE"""
import sys
from pathlib import Path
from rl_slam.agent.ddpg import DDPGAgent, configure_torch
from rl_slam.agent.params import load_params
from rl_slam.agent.train import train
from rl_slam.env.nav_env import NavEnv, observation_scale
from rl_slam.env.rbpf_map import RbpfMap
from rl_slam.eval.validation import PolicyValidator, ValidationSpec
from rl_slam.reward.params import RewardParams
from rl_slam.sim.lidar import AGENT_LIDAR
from rl_slam.sim.robot import JACKAL
from rl_slam.sim.world import load_world

if __name__ == "__main__":
    world_file, seed, out = sys.argv[1], int(sys.argv[2]), Path(sys.argv[3])
    steps, decay = int(sys.argv[4]), float(sys.argv[5])
    configure_torch()
    ddpg = load_params("config/ddpg_td3.yaml")
    env = NavEnv(load_world(world_file), JACKAL, reward=RewardParams(shaped=True, decay_rate=decay),
                 map_source=RbpfMap(seed=seed), seed=seed)
    agent = DDPGAgent(44, ddpg, seed=seed, observation_scale=observation_scale(
        AGENT_LIDAR, ddpg.max_linear_speed, ddpg.max_angular_speed))
    spec = ValidationSpec(world_file, "jackal", True, ddpg, 100, 1, 300)
    with PolicyValidator(spec, out / "validation_queue") as validate:
        train(env, agent, 10**9, out, seed, checkpoint_every=100, log_every=25, max_env_steps=steps, validate=validate,
              validate_every=20000)
