"""One-off (session 34): session 33's ROS-free Jackal training in Env-1-large (../../2026-12-21_train_launch_jackal_large/
ros_free/jackal_train.py) with the policy's speed cap scaled with the room: shaped reward on the live RBPF map,
config/ddpg_td3.yaml but max_linear_speed, validations every 20k steps choosing actor.pt as train.launch does.
usage: jackal_speed_train.py WORLD SEED OUT STEPS DECAY_RATE MAX_LINEAR_SPEED"""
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
    world, seed, out = sys.argv[1], int(sys.argv[2]), Path(sys.argv[3])
    steps, decay, speed = int(sys.argv[4]), float(sys.argv[5]), float(sys.argv[6])
    configure_torch()
    ddpg = load_params("config/ddpg_td3.yaml", max_linear_speed=speed)
    env = NavEnv(load_world(world), JACKAL, reward=RewardParams(shaped=True, decay_rate=decay),
                 map_source=RbpfMap(seed=seed), max_linear_speed=ddpg.max_linear_speed,
                 max_angular_speed=ddpg.max_angular_speed, seed=seed)
    agent = DDPGAgent(44, ddpg, seed=seed, observation_scale=observation_scale(
        AGENT_LIDAR, ddpg.max_linear_speed, ddpg.max_angular_speed))
    spec = ValidationSpec(world, "jackal", True, ddpg, 100, 1, 300)
    with PolicyValidator(spec, out / "validation_queue") as validate:
        train(env, agent, 10**9, out, seed, checkpoint_every=100, log_every=25, max_env_steps=steps, validate=validate,
              validate_every=20000)
