import csv
import dataclasses
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import threading
import time
from concurrent.futures import Future

import numpy as np
import pytest
import torch

from rl_slam.agent.ddpg import DDPGAgent, configure_torch
from rl_slam.agent.params import DDPGParams
from rl_slam.agent.train import train, updates_due
from rl_slam.env.nav_env import NavEnv
from rl_slam.env.rbpf_map import RbpfMap
from rl_slam.eval import runner, training_run
from rl_slam.eval.metrics import summarise
from rl_slam.eval.runner import ActorPolicy, policy_agent, run_episodes
from rl_slam.eval.targets import draw_targets
from rl_slam.eval.validation import PolicyValidator, ValidationSpec
from rl_slam.sim.navigation import EpisodeParams
from rl_slam.sim.robot import ROSBOT
from rl_slam.sim.world import load_world

configure_torch()
PARAMS = DDPGParams(hidden_units=16, replay_size=500, batch_size=8, learning_starts=8)


def run(output_dir, episodes, resume=False, agent_seed=0, tensorboard=False, map_source=None, params=PARAMS,
        **limits):
    env = NavEnv(load_world("Env-1"), episode=EpisodeParams(max_steps=15), map_source=map_source, seed=0)
    agent = DDPGAgent(44, params, seed=agent_seed)
    counters = train(env, agent, episodes, output_dir, seed=4, resume=resume, checkpoint_every=2, log=lambda _: None,
                     tensorboard=tensorboard, **limits)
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
    assert set(counters["time_s"]) == {"environment", "policy", "demonstrator", "learner", "learner_cpu",
                                       "learner_targets", "learner_wait", "validation"}
    assert counters["time_s"]["demonstrator"] == 0.0 < counters["time_s"]["policy"]  # no demonstrations
    assert 0 < counters["time_s"]["learner_cpu"] <= 2 * counters["time_s"]["learner"]  # two threads learn


def test_resumed_run_equals_an_uninterrupted_one(tmp_path):
    _, straight = run(tmp_path / "straight", 5)
    run(tmp_path / "resumed", 2)  # "killed" after its checkpoint at episode 2
    counters, resumed = run(tmp_path / "resumed", 5, resume=True, agent_seed=123)  # the seed is restored too
    assert counters["episodes"] == 5
    assert strip_timing(resumed) == strip_timing(straight)


def test_resumed_run_on_the_live_map_equals_an_uninterrupted_one(tmp_path):
    """The checkpoint keeps the RBPF map: the resumed run's map rewards are those the uninterrupted run got."""
    def live_map():
        return RbpfMap(seed=0, particles=4)

    _, straight = run(tmp_path / "straight", 5, map_source=live_map())
    run(tmp_path / "resumed", 2, map_source=live_map())
    shutil.copytree(tmp_path / "resumed", tmp_path / "new_map")
    _, resumed = run(tmp_path / "resumed", 5, resume=True, map_source=live_map())
    assert strip_timing(resumed) == strip_timing(straight)

    checkpoint = tmp_path / "new_map" / "checkpoint.pt"  # the same checkpoint without its map: the test can tell
    state = torch.load(checkpoint, weights_only=True)
    del state["environment"]
    torch.save(state, checkpoint)
    _, new_map = run(tmp_path / "new_map", 5, resume=True, map_source=live_map())
    assert strip_timing(new_map)[:2] == strip_timing(straight)[:2]
    assert strip_timing(new_map)[2:] != strip_timing(straight)[2:]


def test_same_seed_same_run(tmp_path):
    assert strip_timing(run(tmp_path / "a", 3)[1]) == strip_timing(run(tmp_path / "b", 3)[1])
    assert strip_timing(run(tmp_path / "a", 3)[1]) != strip_timing(run(tmp_path / "c", 3, agent_seed=1)[1])


def test_prioritized_replay_runs_are_repeatable_and_resume_as_uninterrupted_ones(tmp_path):
    """The learner thread's TD errors reach the priorities only after each update (DDPGAgent.finish_updates), so the
    batches drawn beside it do not depend on the threads' timing; the checkpoint keeps the priorities."""
    lap = dataclasses.replace(PARAMS, replay_priority_alpha=0.4)
    _, straight = run(tmp_path / "straight", 5, params=lap)
    assert strip_timing(run(tmp_path / "again", 5, params=lap)[1]) == strip_timing(straight)
    assert strip_timing(run(tmp_path / "uniform", 5)[1]) != strip_timing(straight)
    run(tmp_path / "resumed", 2, params=lap)
    _, resumed = run(tmp_path / "resumed", 5, resume=True, agent_seed=123, params=lap)
    assert strip_timing(resumed) == strip_timing(straight)


def test_training_stops_at_the_first_budget_spent(tmp_path):
    assert run(tmp_path / "episodes", 3)[0]["stopped_by"] == "episodes"
    counters, rows = run(tmp_path / "steps", 10, max_env_steps=20)
    assert counters["stopped_by"] == "env_steps" and int(rows[-2]["env_steps"]) < 20 <= counters["env_steps"]
    counters, rows = run(tmp_path / "time", 10, max_wall_time_s=1e-6)  # spent by the end of the first episode
    assert counters["stopped_by"] == "wall_time" and len(rows) == 1 and (tmp_path / "time" / "actor.pt").exists()


def test_without_validation_actor_pt_is_the_last_policy(tmp_path):
    run(tmp_path, 2)
    last, delivered = (torch.load(tmp_path / name, weights_only=True) for name in ("actor_last.pt", "actor.pt"))
    assert all(torch.equal(last[k], delivered[k]) for k in last)
    assert not (tmp_path / "validations.csv").exists()


@pytest.mark.parametrize("last_is_delivered", [True, False])
def test_a_training_runs_evaluations_copy_eval_last_only_where_the_last_policy_is_the_delivered_one(
        tmp_path, monkeypatch, last_is_delivered):
    delivered = DDPGAgent(44, PARAMS, seed=1).policy_state_dict()
    last = delivered if last_is_delivered else DDPGAgent(44, PARAMS, seed=2).policy_state_dict()
    torch.save(delivered, tmp_path / "actor.pt")
    torch.save(last, tmp_path / "actor_last.pt")
    evaluated = []

    def counting_run_episodes(env, policy, *args):
        evaluated.append(policy.fingerprint())
        return run_episodes(env, policy, *args)

    monkeypatch.setattr(runner, "run_episodes", counting_run_episodes)
    world = load_world("Env-1")
    targets = draw_targets(world, ROSBOT.radius, count=2, seed=1)
    # PARAMS's networks (16 units, not a config file's): as ~ddpg/<name> overrides give them.
    summaries = runner.evaluate_training_run(tmp_path, world, ROSBOT, targets, shaped=True, params=PARAMS,
                                             max_actions=20, seed=3)
    delivered_id, last_id = (ActorPolicy(policy_agent(PARAMS, state)).fingerprint() for state in (delivered, last))
    # eval, eval_last (unless it is eval's policy), eval_perfect_odometry.
    assert evaluated == [delivered_id] + ([] if last_is_delivered else [last_id]) + [delivered_id]
    assert summaries["eval_last"]["policy"] == last_id and summaries["eval"]["policy"] == delivered_id
    assert summaries["eval_perfect_odometry"]["odometry"] == "perfect" != summaries["eval"]["odometry"]
    for folder, summary in summaries.items():
        assert json.loads((tmp_path / folder / "summary.json").read_text()) == summary
    episodes = {folder: (tmp_path / folder / "episodes.csv").read_bytes() for folder in summaries}
    assert (episodes["eval_last"] == episodes["eval"]) or not last_is_delivered


class ScriptedValidation:
    """Answers the given success ratios in turn (None: the validation fails) and keeps each policy it was shown."""

    def __init__(self, successes):
        self.successes = list(successes)
        self.policies = []

    def __call__(self, policy):
        self.policies.append({k: v.clone() for k, v in policy.items()})
        answer = Future()
        success = self.successes[len(self.policies) - 1]
        if success is None:
            answer.set_exception(RuntimeError("the worker died"))
        else:
            answer.set_result({"success_ratio": success, "collisions": 0, "timeouts": 0, "actions_mean": None})
        return answer


def test_actor_pt_is_the_policy_of_the_best_validation_the_later_of_equals(tmp_path):
    validate = ScriptedValidation([0.2, 0.5, 0.3, 0.5, 0.4])
    env = NavEnv(load_world("Env-1"), episode=EpisodeParams(max_steps=15), seed=0)
    counters = train(env, DDPGAgent(44, PARAMS, seed=0), 6, tmp_path, seed=4, log=lambda _: None,
                     validate=validate, validate_every=20)
    env.close()
    steps = [v["env_steps"] for v in counters["validations"]]
    # After the first episode past every 20 steps, and once more at the end (the last episode).
    assert len(steps) == len(validate.policies) and steps[-1] == counters["env_steps"]
    assert all(later > earlier for earlier, later in zip(steps, steps[1:]))
    assert all(step >= 20 * (i + 1) for i, step in enumerate(steps[:-1]))
    best = max(range(len(steps)), key=lambda i: (validate.successes[i], i))
    assert counters["validated"]["env_steps"] == steps[best]
    delivered = torch.load(tmp_path / "actor.pt", weights_only=True)
    assert all(torch.equal(delivered[k], validate.policies[best][k]) for k in delivered)
    with (tmp_path / "validations.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    assert [int(r["env_steps"]) for r in rows] == steps
    assert counters["time_s"]["validation"] > 0


def test_a_failed_validation_is_logged_and_leaves_actor_pt_alone(tmp_path):
    lines = []
    validate = ScriptedValidation([None, 0.5, None, None, None, None])
    env = NavEnv(load_world("Env-1"), episode=EpisodeParams(max_steps=15), seed=0)
    counters = train(env, DDPGAgent(44, PARAMS, seed=0), 6, tmp_path, seed=4, log=lines.append,
                     validate=validate, validate_every=20)
    env.close()
    failed = [line for line in lines if "failed (RuntimeError: the worker died)" in line]
    assert len(failed) == len(validate.policies) - 1 >= 2  # the schedule went on past the failures
    assert [v["success_ratio"] for v in counters["validations"]] == [0.5]
    delivered = torch.load(tmp_path / "actor.pt", weights_only=True)
    assert all(torch.equal(delivered[k], validate.policies[1][k]) for k in delivered)
    # With no validation at all, actor.pt is the last policy.
    validate = ScriptedValidation([None] * 6)
    env = NavEnv(load_world("Env-1"), episode=EpisodeParams(max_steps=15), seed=0)
    train(env, DDPGAgent(44, PARAMS, seed=0), 6, tmp_path / "none", seed=4, log=lambda _: None, validate=validate,
          validate_every=20)
    env.close()
    last, delivered = (torch.load(tmp_path / "none" / name, weights_only=True) for name in ("actor_last.pt",
                                                                                           "actor.pt"))
    assert all(torch.equal(last[k], delivered[k]) for k in last)


def test_the_validation_worker_drives_a_policy_at_its_speeds_as_run_episodes_does_in_process(tmp_path):
    fast = dataclasses.replace(PARAMS, max_linear_speed=0.375)  # not NavEnv's default caps
    spec = ValidationSpec("Env-1", "rosbot", shaped=True, params=fast, episodes=3, seed=1, max_actions=40)
    policy = DDPGAgent(44, fast, seed=5).policy_state_dict()
    with PolicyValidator(spec, tmp_path / "queue") as validate:
        in_worker = validate(policy).result(timeout=120)
    assert not (tmp_path / "queue").exists()  # closing removes the policies' folder
    assert isinstance(validate(policy).exception(), RuntimeError)  # a closed validator answers, not raises
    env = NavEnv(load_world("Env-1"), episode=EpisodeParams(max_steps=40), max_linear_speed=0.375, seed=1)
    targets = draw_targets(load_world("Env-1"), ROSBOT.radius, count=3, seed=1)
    in_process = summarise(run_episodes(env, ActorPolicy(policy_agent(fast, policy)), targets, 40, seed=1))
    env.close()
    assert in_worker == in_process


def test_a_training_script_that_leaves_its_environment_open_ends_without_an_error(tmp_path):
    """The simulator's client disconnected in __del__, which on Python 3.13 ran after pybullet's module had been torn
    down: `Exception ignored in: <function DirectClient.__del__ ...>` ended such a script's output."""
    script = textwrap.dedent(f"""
        from pathlib import Path
        from rl_slam.agent.ddpg import DDPGAgent
        from rl_slam.agent.params import DDPGParams
        from rl_slam.agent.train import train
        from rl_slam.env.nav_env import NavEnv
        from rl_slam.sim.world import parse_world
        env = NavEnv(parse_world({{"size": [3, 3]}}, "empty"), seed=0)
        agent = DDPGAgent(44, DDPGParams(hidden_units=16, batch_size=16, learning_starts=64), seed=0)
        train(env, agent, 10**9, Path({str(tmp_path)!r}), 0, log=lambda line: None, max_env_steps=100)
        """)
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and "Exception ignored" not in result.stderr, result.stderr[-2000:]


def test_the_validation_worker_ends_when_the_training_process_is_killed(tmp_path):
    """A killed run cannot close its validator: before, its worker waited for work for ever (seen: an hour)."""
    training = textwrap.dedent(f"""
        import sys
        from rl_slam.agent.ddpg import DDPGAgent
        from rl_slam.agent.params import DDPGParams
        from rl_slam.eval.validation import PolicyValidator, ValidationSpec
        if __name__ == "__main__":
            params = DDPGParams(hidden_units=16)
            validate = PolicyValidator(ValidationSpec("Env-1", "rosbot", True, params, episodes=1, max_actions=5),
                                       {str(tmp_path / "queue")!r})
            validate(DDPGAgent(44, params, seed=0).policy_state_dict()).result(timeout=120)  # the worker runs
            print("validated", flush=True)
            sys.stdin.read()  # until killed
        """)
    script = tmp_path / "training.py"
    script.write_text(training)
    process = subprocess.Popen([sys.executable, str(script)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert "validated\n" in iter(process.stdout.readline, "")  # after what pybullet prints
        workers = [pid for pid in map(int, filter(str.isdigit, os.listdir("/proc")))
                   if _parent_pid(pid) == process.pid and b"spawn_main" in _command_line(pid)]
        assert len(workers) == 1
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait()
    deadline = time.monotonic() + 20.0
    while _alive(workers[0]) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not _alive(workers[0])


def _parent_pid(pid):
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return int(stat.read().rsplit(")", 1)[1].split()[1])
    except OSError:  # ended meanwhile
        return None


def _command_line(pid):
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as cmdline:
            return cmdline.read()
    except OSError:
        return b""


def _alive(pid):
    """Running or sleeping; a zombie (ended, not yet reaped by whoever adopted it) counts as ended."""
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_a_validation_worker_that_cannot_start_fails_its_validations_and_closes(tmp_path):
    params = DDPGParams()  # the paper's 3 x 512 actor: 2 MB, more than a pipe holds
    validate = PolicyValidator(ValidationSpec("no_such_world", "rosbot", shaped=True, params=params), tmp_path)
    policy = DDPGAgent(44, params).policy_state_dict()
    assert validate(policy).exception(timeout=120) is not None
    assert validate(policy).exception(timeout=120) is not None
    closing = threading.Thread(target=validate.close, daemon=True)  # it hung when the policy went by the pipe
    closing.start()
    closing.join(timeout=60)
    assert not closing.is_alive()


def test_resumed_run_validates_as_an_uninterrupted_one(tmp_path):
    spec = ValidationSpec("Env-1", "rosbot", shaped=True, params=PARAMS, episodes=2, seed=1, max_actions=5)

    def validated_run(output_dir, episodes, resume=False):
        env = NavEnv(load_world("Env-1"), episode=EpisodeParams(max_steps=15), seed=0)
        with PolicyValidator(spec, output_dir / "validation_queue") as validate:
            counters = train(env, DDPGAgent(44, PARAMS, seed=0), episodes, output_dir, seed=4, resume=resume,
                             checkpoint_every=2, log=lambda _: None, validate_every=20, validate=validate)
        env.close()
        return counters

    straight = validated_run(tmp_path / "straight", 6)
    validated_run(tmp_path / "resumed", 4)
    resumed = validated_run(tmp_path / "resumed", 6, resume=True)
    # The 4-episode run validated once more at its end (its checkpoint holds that); the schedule goes on by steps.
    assert [v for v in resumed["validations"] if v["episode"] != 4] == straight["validations"]
    assert resumed["validated"] == straight["validated"]


def test_updates_per_step_below_and_above_one_spreads_the_updates_evenly(tmp_path):
    assert [updates_due(0.5, s) for s in range(6)] == [0, 1, 0, 1, 0, 1]
    assert [updates_due(2.0, s) for s in range(3)] == [2, 2, 2]
    for ratio in (0.5, 2.0):
        env = NavEnv(load_world("Env-1"), episode=EpisodeParams(max_steps=15), seed=0)
        agent = DDPGAgent(44, dataclasses.replace(PARAMS, updates_per_step=ratio), seed=0)
        counters = train(env, agent, 3, tmp_path / str(ratio), seed=4, log=lambda _: None)
        env.close()
        # Updates begin at the step the buffer holds learning_starts transitions.
        starts = PARAMS.learning_starts
        assert agent.updates == math.floor(counters["env_steps"] * ratio) - math.floor(starts * ratio) > 0


class RecordingBaseline(runner.BaselinePolicy):
    """The baseline as training's demonstrator, recording the episodes it was asked for (counting from 0), the
    ones it drove and its actions; it refuses to plan the episodes in `refuse`, as it does a start and goal it
    finds no path between."""

    def __init__(self, refuse=()):
        super().__init__()
        self.refuse, self.asked, self.episodes, self.actions = set(refuse), 0, [], []

    def reset(self, start, goal, env):
        self.asked += 1
        if self.asked - 1 in self.refuse:
            raise ValueError("no path")
        super().reset(start, goal, env)
        self.episodes.append(self.asked - 1)

    def act(self, observation, env):
        self.actions.append(super().act(observation, env))
        return self.actions[-1]


def test_the_episodes_that_begin_within_demonstration_steps_are_the_demonstrators_and_learned_from(tmp_path):
    params = dataclasses.replace(PARAMS, replay_size=5000, demonstration_steps=300)
    env = NavEnv(load_world("Env-1"), episode=EpisodeParams(max_steps=400), seed=0)
    agent = DDPGAgent(44, params, seed=0)
    demonstrator, log = RecordingBaseline(refuse={1}), []
    counters = train(env, agent, 5, tmp_path, seed=4, log=log.append, demonstrator=demonstrator)
    env.close()
    with (tmp_path / "episodes.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    began = [0] + [int(row["env_steps"]) for row in rows[:-1]]  # the steps taken before each episode
    asked = [i for i, steps in enumerate(began) if steps < 300]
    assert asked == list(range(demonstrator.asked)) and 3 <= len(asked) < 5  # the actor's episodes followed
    expected = [i for i in asked if i != 1]
    assert demonstrator.episodes == expected
    assert "episode 1 is not demonstrated: no path" in log
    assert all(rows[i]["outcome"] == "reached" for i in expected)  # the baseline reaches Env-1's goals
    assert [row["demonstrated"] for row in rows] == ["1" if i in expected else "0" for i in range(len(rows))]
    # The training rates are the agent's own: none before its first episode, then over its episodes alone.
    assert math.isnan(float(rows[0]["success_rate_100"]))
    agents = [row["outcome"] for row in rows if row["demonstrated"] == "0"]
    assert float(rows[-1]["success_rate_100"]) == round(agents.count("reached") / len(agents), 4)
    assert float(rows[-1]["collision_rate_100"]) == round(agents.count("collided") / len(agents), 4)
    # Its actions are the buffer's, step for step (one-step returns), and the learner learned from them.
    demonstrated = [a for i in expected for a in range(began[i], began[i] + int(rows[i]["steps"]))]
    assert len(demonstrator.actions) == len(demonstrated)
    assert np.array_equal(agent.buffer.actions[demonstrated], np.asarray(demonstrator.actions, np.float32))
    assert agent.updates == counters["env_steps"] - params.learning_starts
    assert counters["time_s"]["demonstrator"] > 0 and counters["time_s"]["policy"] > 0  # each timed apart


def test_demonstration_steps_without_a_demonstrator_are_refused(tmp_path):
    env = NavEnv(load_world("Env-1"), episode=EpisodeParams(max_steps=15), seed=0)
    with pytest.raises(ValueError, match="demonstration_steps > 0 needs a demonstrator"):
        train(env, DDPGAgent(44, dataclasses.replace(PARAMS, demonstration_steps=10)), 1, tmp_path, seed=0)
    env.close()
    assert not (tmp_path / "episodes.csv").exists()


@pytest.mark.parametrize("argv, message", [
    (["--steps", "0"], "--steps and --eval-episodes must be at least 1, got 0 and 50"),
    (["--ddpg", "tau=fast"], "DDPG parameter 'tau' takes a number, got 'fast'"),
    (["--ddpg", "batch_size=64.5"], "DDPG parameter 'batch_size' takes a whole number, got '64.5'"),
    (["--ddpg", "twin_critics=yes"], "DDPG parameter 'twin_critics' takes true or false, got 'yes'"),
    (["--ddpg", "speed=1"], "unknown DDPG parameter 'speed'")])
def test_tune_reward_refuses_bad_arguments_in_one_line(tmp_path, capsys, argv, message):
    assert training_run.main(["--out", str(tmp_path / "out"), *argv]) == 1
    assert capsys.readouterr().err == f"tune_reward: {message}\n"
    assert not (tmp_path / "out").exists()
