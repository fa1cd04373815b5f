"""A scripted exploration policy for NavEnv: drive ahead with random turns, turn on the spot in front of obstacles.
It maps a world without a trained policy, for the mapper's benchmark and tests."""

import math
from typing import Iterator, Tuple

import numpy as np

FRONT_BEAMS = slice(15, 25)  # the 10 of the 40 beams nearest straight ahead
CLEARANCE_M = 0.4            # a front range under which it turns on the spot


def wander(env, steps: int, seed: int) -> Iterator[Tuple[float, float, dict]]:
    """Steps `env` `steps` times, restarting episodes as they end; yields after each step the map source's and the
    odometry's position errors against the true pose (m), and the step's info."""
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    for _ in range(steps):
        if obs[FRONT_BEAMS].min() < CLEARANCE_M:
            action = np.array([0.0, 1.0])
        else:
            action = np.array([0.8, rng.uniform(-1.0, 1.0)])
        obs, _, terminated, truncated, info = env.step(action)
        truth, estimate, odometry = env.simulator.pose, env.map_source.pose(env.simulator), env.simulator.odometry.pose
        yield (math.hypot(estimate[0] - truth[0], estimate[1] - truth[1]),
               math.hypot(odometry[0] - truth[0], odometry[1] - truth[1]), info)
        if terminated or truncated:
            obs, _ = env.reset()
