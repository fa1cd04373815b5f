"""One-off (session 37): CPU milliseconds of one TD3 update (config/ddpg_td3.yaml, batch 64, one thread, what
configure_torch() sets) with the default critics and with layer-normalised ones (layer_norm_critic.py), rounds
alternating in one process as bench_agent does; prints each round's medians and the median ratio."""
import statistics
import time

import numpy as np

import rl_slam.agent.ddpg
from rl_slam.agent.ddpg import DDPGAgent, configure_torch
from rl_slam.agent.networks import Critic
from rl_slam.agent.params import load_params
from layer_norm_critic import LayerNormCritic

configure_torch()
params = load_params("config/ddpg_td3.yaml")
agents = {}
for name, critic in (("default", Critic), ("layer_norm", LayerNormCritic)):
    rl_slam.agent.ddpg.Critic = critic
    agents[name] = DDPGAgent(44, params, seed=0)
    rng = np.random.default_rng(0)
    for _ in range(5000):
        agents[name].buffer.add(rng.normal(size=44), rng.uniform([0, -1], [1, 1]), rng.normal(),
                                rng.normal(size=44), rng.random() < 0.05)
medians = {name: [] for name in agents}
for round_index in range(5):
    for name, agent in agents.items():
        for _ in range(20):
            agent.update()
        times = []
        for _ in range(200):
            began = time.thread_time()
            agent.update()
            times.append(time.thread_time() - began)
        medians[name].append(1e3 * statistics.median(times))
    print(f"round {round_index + 1}: " + ", ".join(f"{n} {medians[n][-1]:.2f} ms" for n in agents))
default, layer_norm = (statistics.median(medians[n]) for n in agents)
print(f"median per update: default {default:.2f} ms, layer norm {layer_norm:.2f} ms, ratio {layer_norm / default:.3f}")
