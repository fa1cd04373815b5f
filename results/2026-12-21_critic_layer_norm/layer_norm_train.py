"""One-off (session 37): session 36's nstep_train.py (ROS-free, Env-1, shaped reward on the live RBPF map,
config/ddpg_td3.yaml, online-actor snapshots every ~1000 steps) with layer-normalised critics
(layer_norm_critic.py). The actor, and so the snapshots and their scoring, are unchanged.
usage: layer_norm_train.py SEED OUT STEPS [ddpg.NAME=VALUE | reward.NAME=VALUE ...] (nstep_train.py beside it)"""
import runpy
import sys
from pathlib import Path

import rl_slam.agent.ddpg
from layer_norm_critic import LayerNormCritic

rl_slam.agent.ddpg.Critic = LayerNormCritic
script = Path(__file__).with_name("nstep_train.py")
sys.argv[0] = str(script)
runpy.run_path(str(script), run_name="__main__")
