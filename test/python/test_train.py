import csv

import numpy as np

from rl_slam.agent.ddpg import DDPGAgent, configure_torch
from rl_slam.agent.params import DDPGParams
from rl_slam.agent.train import train
from rl_slam.env.nav_env import NavEnv
from rl_slam.sim.navigation import EpisodeParams
from rl_slam.sim.world import load_world

configure_torch()
PARAMS = DDPGParams(hidden_units=16, replay_size=500, batch_size=8, learning_starts=8)


def run(output_dir, episodes, resume=False, agent_seed=0, tensorboard=False):
    env = NavEnv(load_world("Env-1"), episode=EpisodeParams(max_steps=15), seed=0)
    agent = DDPGAgent(44, PARAMS, seed=agent_seed)
    counters = train(env, agent, episodes, output_dir, seed=4, resume=resume, checkpoint_every=2, log=lambda _: None,
                     tensorboard=tensorboard)
    env.close()
    with (output_dir / "episodes.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    return counters, rows


def strip_timing(rows):
    return [{k: v for k, v in row.items() if k not in ("wall_time_s", "steps_per_s")} for row in rows]


def test_training_writes_one_csv_row_per_episode_a_checkpoint_and_tensorboard_events(tmp_path):
    counters, rows = run(tmp_path, 3, tensorboard=True)
    assert list((tmp_path / "tensorboard").glob("events.out.tfevents.*"))
    assert counters["episodes"] == 3 and len(rows) == 3
    assert (tmp_path / "checkpoint.pt").exists()
    assert {row["outcome"] for row in rows} <= {"reached", "collided", "timed_out"}
    assert int(rows[-1]["env_steps"]) == counters["env_steps"]
    assert set(counters["time_s"]) == {"environment", "policy", "learner", "learner_wait"}
    assert counters["time_s"]["learner"] > 0


def test_resumed_run_equals_an_uninterrupted_one(tmp_path):
    _, straight = run(tmp_path / "straight", 5)
    run(tmp_path / "resumed", 2)  # "killed" after its checkpoint at episode 2
    counters, resumed = run(tmp_path / "resumed", 5, resume=True, agent_seed=123)  # the seed is restored too
    assert counters["episodes"] == 5
    assert strip_timing(resumed) == strip_timing(straight)


def test_same_seed_same_run(tmp_path):
    assert strip_timing(run(tmp_path / "a", 3)[1]) == strip_timing(run(tmp_path / "b", 3)[1])
    assert strip_timing(run(tmp_path / "a", 3)[1]) != strip_timing(run(tmp_path / "c", 3, agent_seed=1)[1])


class AlwaysReached:
    """Every episode reaches its goal at the first step: the success rate is 1 as soon as 100 episodes exist."""

    def reset(self, seed=None):
        return np.zeros(44, dtype=np.float32), {}

    def step(self, action):
        return np.zeros(44, dtype=np.float32), 1.0, True, False, {"outcome": 1}


def test_the_actor_of_the_best_100_episode_window_is_kept(tmp_path):
    agent = DDPGAgent(44, PARAMS, seed=0)
    counters = train(AlwaysReached(), agent, 102, tmp_path, seed=0, log=lambda _: None)
    # First full window of 100 episodes at 100 %: saved then, and not replaced by a later equal one.
    assert counters["best"] == {"success_rate_100": 1.0, "episode": 100, "env_steps": 100}
    assert (tmp_path / "actor_best.pt").is_file()
