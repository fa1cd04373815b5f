"""Issue 4's short learning test: the shipped TD3 variant, trained briefly in the ROS-free NavEnv, must reach goals
that a random policy mostly misses. A policy that stands still (what the same agent learned with 64-unit networks,
in 6k-20k steps) fails it."""

import numpy as np

from rl_slam.agent.ddpg import DDPGAgent, configure_torch
from rl_slam.agent.params import load_params
from rl_slam.agent.train import train
from rl_slam.env.nav_env import NavEnv, observation_scale, speed_caps
from rl_slam.eval.runner import policy_agent
from rl_slam.package_paths import shipped_dir
from rl_slam.sim.lidar import AGENT_LIDAR
from rl_slam.sim.navigation import EpisodeParams, Outcome
from rl_slam.sim.world import parse_world

ROOM = parse_world({"size": [3, 3]}, "empty")
EPISODE = EpisodeParams(goal_tolerance=0.3, min_goal_distance=0.5, max_steps=150)
EVALUATION_EPISODES = 50
RANDOM_POLICY_BOUND = 15
"""Random driving reached 1-6 of the 50 goals (generator seeds 0-4); 64-unit networks that learned to stand still (with
the shipped learning rates) 2-8. With the settings below and agent seed 0 the delivered policy reached 12, 9, 26, 45
and 45 of 50 goals after 4k, 6k, 8k, 10k and 12k steps (session 53, Debian 12); after about 12k steps seeds 1 to 5
reached 42, 11, 38, 46 and 48 (seed 2 still 9 after 24k): 12k steps are where learning has begun for most seeds, so
the test asks of its seed more than random driving reaches, not a level of skill. (With the shipped learning rates
seed 0 reached 4 after 15k steps and 48 after 30k, which took 8 minutes on a slower machine.)"""
TRAINING_STAGES = (8_000, 12_000, 24_000)
"""Steps after which the delivered policy is judged, each stage going on from the last one's checkpoint (the same run
as one uninterrupted): seed 0 passes after the first, a third of the test's time sooner than at 12k; a run that has
not learned yet trains on, up to 24k, where most seeds have learned (seed 2 had not), a margin for a machine whose
products differ in their last bits from these (with Debian 13's torch seed 0 reached 42 of 50 goals after 8k)."""


def reached_goals(act) -> int:
    env = NavEnv(ROOM, episode=EPISODE, seed=123)
    reached = 0
    for index in range(EVALUATION_EPISODES):
        observation, _ = env.reset(seed=1000 + index)
        while True:
            observation, _, terminated, truncated, info = env.step(act(observation))
            if terminated or truncated:
                reached += info["outcome"] == Outcome.REACHED
                break
    return reached


def test_td3_variant_learns_to_reach_goals_in_an_empty_room(tmp_path):
    configure_torch()
    # The shipped variant with smaller networks, an earlier start, the critic's learning rate for the actor too and
    # a policy average over its last ~1000 updates (the shipped ~5000 lag far behind in a run this short), so that
    # it learns within 8k-12k steps (TRAINING_STAGES): two minutes where an update of these networks costs 10 ms.
    # Without the baseline's demonstrations: the agent must learn from its own driving.
    params = load_params(shipped_dir("config") / "ddpg_td3.yaml", hidden_units=128, learning_starts=500,
                         actor_lr=1e-3, policy_average_tau=1e-3, demonstration_steps=0)
    agent = DDPGAgent(44, params, seed=0, observation_scale=observation_scale(AGENT_LIDAR, **speed_caps(params)))
    rng = np.random.default_rng(0)
    random_policy = reached_goals(lambda observation: rng.uniform([0.0, -1.0], [1.0, 1.0]))
    assert random_policy <= RANDOM_POLICY_BOUND  # the task is not trivial: random driving mostly crashes
    env = NavEnv(ROOM, episode=EPISODE, seed=0)
    for stage, steps in enumerate(TRAINING_STAGES):
        train(env, agent, 10**9, tmp_path, 0, resume=stage > 0, log=lambda line: None, max_env_steps=steps)
        policy = policy_agent(params, agent.policy_state_dict())  # what training delivers (actor.pt)
        trained_policy = reached_goals(lambda observation: policy.act(observation, explore=False))
        if trained_policy > RANDOM_POLICY_BOUND:
            break
    assert trained_policy > RANDOM_POLICY_BOUND, (f"trained policy reached {trained_policy} of {EVALUATION_EPISODES} "
                                                  f"goals after {steps} steps, random driving {random_policy}")
