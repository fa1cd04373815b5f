"""The reproduction report from a hand-made folder, and a tiny real reproduction that resumes without redoing work."""

import csv
import dataclasses
import json
import time

import numpy as np
import pytest

from rl_slam.agent.train import EPISODE_COLUMNS
from rl_slam.eval.metrics import EpisodeRecord, summarise, write_episodes_csv
from rl_slam.eval.report import (CONVERGENCE_LEVEL, ReproductionResults, convergence_lines, steps_to_converge,
                                 write_report)
from rl_slam.eval.reproduction import ReproductionError, ReproductionSettings, run_reproduction
from rl_slam.eval.runner import SequenceRun, write_sequence
from rl_slam.eval.targets import targets_for
from rl_slam.sim.robot import ROSBOT
from rl_slam.sim.world import load_world

WORLDS = ("Env-1", "Env-2", "Env-3")


def write_training_log(path, success_curve, steps_per_episode=100):
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as stream:
        writer = csv.DictWriter(stream, EPISODE_COLUMNS)
        writer.writeheader()
        for episode, success in enumerate(success_curve):
            writer.writerow({"episode": episode, "env_steps": (episode + 1) * steps_per_episode, "steps": 100,
                             "outcome": "collided" if episode % 4 == 0 else "reached", "return": 0.0,
                             "success_rate_100": success, "collision_rate_100": 1 - success, "critic_loss": 1.0,
                             "actor_loss": 1.0, "q_mean": 0.0, "map_confidence": 1.0, "wall_time_s": episode,
                             "steps_per_s": 50.0})


def write_evaluation(folder, successes, episodes=10):
    folder.mkdir(parents=True, exist_ok=True)
    records = [EpisodeRecord(i, "reached" if i < successes else "collided", 50 + i, 2.0, 5.0, 0.1)
               for i in range(episodes)]
    write_episodes_csv(folder / "episodes.csv", records)
    (folder / "summary.json").write_text(json.dumps(summarise(records)))


def ramp(reaching_at_episode, episodes=300):
    """A success curve that crosses the convergence level at the given episode."""
    return [min(1.0, CONVERGENCE_LEVEL * e / reaching_at_episode) for e in range(episodes)]


@pytest.fixture
def fake_reproduction(tmp_path):
    """Two seeds per reward: standard converges at episodes 200 and 220, shaped at 120 and 140 (steps x100)."""
    (tmp_path / "settings.json").write_text(json.dumps({
        "seeds": [0, 1], "steps": 30000, "config": "/somewhere/ddpg_td3.yaml", "ddpg": {"tau": 0.005},
        "worlds": list(WORLDS), "eval_episodes": 10, "max_actions": 300, "robot_radius": ROSBOT.radius,
        "landscape_resolution": 0.25, "created": "today", "command": "rosrun rl_slam reproduce --out fake",
        "stage_wall_time_s": {"training": 3600.0, "evaluation": 60.0}}))
    for seed, (standard_at, shaped_at) in enumerate([(200, 120), (220, 140)]):
        write_training_log(tmp_path / "train" / f"standard-seed{seed}" / "episodes.csv", ramp(standard_at))
        write_training_log(tmp_path / "train" / f"shaped-seed{seed}" / "episodes.csv", ramp(shaped_at))
        for world, (standard, shaped) in zip(WORLDS, [(6, 9), (5, 8), (2, 7 + seed)]):
            write_evaluation(tmp_path / "eval" / f"standard-seed{seed}" / world, standard + seed)
            write_evaluation(tmp_path / "eval" / f"shaped-seed{seed}" / world, shaped)
            write_evaluation(tmp_path / "eval_perfect_odometry" / f"shaped-seed{seed}" / world, shaped + 1)
            write_evaluation(tmp_path / "eval_perfect_odometry" / f"standard-seed{seed}" / world, standard)
    write_training_log(tmp_path / "train" / "shaped-seed7" / "episodes.csv", [0.0] * 120)  # not in "seeds"
    for world in WORLDS:
        write_evaluation(tmp_path / "eval" / "baseline" / world, 10)
    sequence = targets_for(load_world("Env-3"), ROSBOT).sequence
    poses = np.array([sequence.start] + [(g[0], g[1], 0.0) for g in sequence.goals])
    run = SequenceRun(poses=poses, goal_index=np.array([0, 0, 1, 2, 3, 4]), goals=list(sequence.goals),
                      outcomes=["reached"] * 5, actions=[10] * 5, path_length_m=12.0)
    for name in ("shaped-seed0", "standard-seed0", "baseline"):
        write_sequence(tmp_path / "sequence" / name, run, label=name)
    return tmp_path


def test_steps_to_converge_is_the_first_crossing_from_the_agents_100th_episode():
    log = {"episode": np.arange(1, 301), "agent_episodes": np.arange(1, 301), "env_steps": np.arange(1, 301) * 10,
           "success_rate_100": np.array([0.9] * 10 + [0.0] * 140 + [0.6] * 150)}
    assert steps_to_converge(log) == 1510  # the early 90 % (fewer than 100 episodes) does not count
    assert steps_to_converge(dict(log, success_rate_100=np.zeros(300))) is None
    # After 50 demonstrated episodes (no rate of the agent's yet), the agent's 100th episode is the 150th.
    demonstrated = dict(log, agent_episodes=np.maximum(np.arange(1, 301) - 50, 0),
                        success_rate_100=np.array([np.nan] * 50 + [0.6] * 250))
    assert steps_to_converge(demonstrated) == 1500


def test_convergence_reduction_uses_the_mean_over_seeds(fake_reproduction):
    text = "\n".join(convergence_lines(ReproductionResults(fake_reproduction)))
    # ramp(n) reaches the level at episode index n, i.e. after n + 1 episodes of 100 steps.
    assert "20,100, seed 1: 22,100" in text and "12,100, seed 1: 14,100" in text
    assert f"{1 - 13100 / 21100:.1%} fewer" in text


def test_report_has_every_table_and_figure(fake_reproduction):
    report = write_report(fake_reproduction).read_text()
    for heading in ("Table 1: success ratio", "Table 2: actions to the goal", "convergence and collisions",
                    "Reward landscape", "Worlds", "Trajectories on a target sequence", "## Run"):
        assert heading in report
    assert ("| Env-3 | RL & SLAM (shaped reward) | **75.0% ± 5.0%** | 70%, 80% | **85.0% ± 5.0%** (80%, 90%) "
            "| 76% |") in report
    assert "| Env-1 | baseline (A* + DWA, known map) | **100.0% ± 0.0%** | 100%, 100% |" not in report  # one run
    assert "| Env-1 | baseline (A* + DWA, known map) | **100%** | 1 run | reads the true pose | 73% |" in report
    assert "Env-3: shaped 70%–80%, standard 20%–30%: no overlap." in report
    without_drift = report[report.index("Without odometry drift:"):]
    assert "Env-1: shaped 100%–100%, standard 60%–60%: no overlap." in without_drift
    assert "seed 7" not in report and "seeds 0, 1 (shaped)" in report  # a stopped run outside the seeds is left out
    assert "`ddpg_td3.yaml` (differing from the paper's in tau 0.005 (paper: 0.001))" in report
    assert "reached 5 of 5 goals" in report and "reproduce command: training 1 h 00 min" in report
    assert "the shaped reward on the ground-truth map (P = 1)" in report  # settings from before shaping_map
    figures = ["collision_ratio.png", "success_rate.png", "success_by_world.png", "reward_landscape.png",
               "trajectories_Env-3.png"] + [f"world_{w}.png" for w in WORLDS]
    for name in figures:
        assert f"figures/{name}" in report
        assert (fake_reproduction / "figures" / name).stat().st_size > 5000


def test_a_folder_without_settings_is_refused(tmp_path):
    with pytest.raises(ValueError, match="not a reproduction folder"):
        write_report(tmp_path)


def test_training_progress_gives_the_time_left_at_this_invocations_pace(tmp_path):
    from rl_slam.eval.reproduction import _training_progress

    settings = ReproductionSettings(seeds=(0,), steps=30000)
    write_training_log(tmp_path / "train" / "standard-seed0" / "episodes.csv", [0.5] * 300)  # done before
    write_training_log(tmp_path / "train" / "shaped-seed0" / "episodes.csv", [0.25] * 100)  # 10,000 steps since
    runs = [("standard", 0), ("shaped", 0)]
    line = _training_progress(tmp_path, runs, settings, 60000, steps_before=30000, elapsed=600.0)
    assert line == ("reproduce: training 67% of 60,000 steps after 10 min, about 20 min left | "
                    "shaped-seed0 10,000 steps, success 25%")
    assert "left" not in _training_progress(tmp_path, runs, settings, 60000, steps_before=40000, elapsed=5.0)


def test_tiny_reproduction_runs_every_stage_then_resumes_without_redoing_work(tmp_path):
    settings = ReproductionSettings(seeds=(0,), steps=200, worlds=("Env-2",), eval_episodes=2)
    lines = []
    report = run_reproduction(tmp_path, settings, "test", log=lines.append)
    assert "Table 1" in report.read_text() and "the shaped reward on the live map of the RBPF" in report.read_text()
    assert json.loads((tmp_path / "train" / "shaped-seed0" / "result.json").read_text())["map"] == "rbpf"
    checkpoints = {p: p.stat().st_mtime_ns for p in tmp_path.glob("train/*/checkpoint.pt")}
    assert len(checkpoints) == 2
    for name in ("standard-seed0", "shaped-seed0", "baseline"):
        assert json.loads((tmp_path / "eval" / name / "Env-2" / "summary.json").read_text())["episodes"] == 2
        assert (tmp_path / "sequence" / name / "sequence.json").is_file()
    for name in ("standard-seed0", "shaped-seed0"):  # the baseline reads the true pose: no second evaluation
        without_drift = json.loads((tmp_path / "eval_perfect_odometry" / name / "Env-2" / "summary.json").read_text())
        assert (without_drift["episodes"], without_drift["odometry"]) == (2, "perfect")
    assert not (tmp_path / "eval_perfect_odometry" / "baseline").exists()
    assert json.loads((tmp_path / "eval" / "baseline" / "Env-2" / "summary.json").read_text())["success_ratio"] > 0

    lines.clear()
    run_reproduction(tmp_path, settings, "test", log=lines.append)
    assert "training 0 of 2 runs (2 already done)" in lines[0]
    assert not any("evaluation" in line or "sequence in" in line for line in lines)
    assert {p: p.stat().st_mtime_ns for p in checkpoints} == checkpoints
    for checkpoint in checkpoints:  # a finished folder kept without its checkpoints, as results/ keeps them
        checkpoint.unlink()

    # A result made with another network (or before results recorded theirs) is made again, from the run's
    # actor.pt; the others are kept.
    stale = tmp_path / "eval" / "shaped-seed0" / "Env-2" / "summary.json"
    fingerprint = json.loads(stale.read_text())["policy"]
    assert fingerprint.startswith("actor sha256:")
    stale.write_text(json.dumps({**json.loads(stale.read_text()), "policy": "actor sha256:0123456789abcdef"}))
    unrecorded = tmp_path / "sequence" / "baseline" / "sequence.json"
    unrecorded.write_text(json.dumps({k: v for k, v in json.loads(unrecorded.read_text()).items() if k != "policy"}))
    lines.clear()
    run_reproduction(tmp_path, settings, "test", log=lines.append)
    assert [line.split(":")[1].strip() for line in lines if "evaluation" in line or "sequence in" in line] == \
        ["evaluation 3/5", "sequence in Env-3"]
    assert json.loads(stale.read_text())["policy"] == fingerprint
    assert json.loads(unrecorded.read_text())["policy"].startswith("baseline sha256:")

    with pytest.raises(ReproductionError, match="other settings"):
        run_reproduction(tmp_path, dataclasses.replace(settings, steps=300), log=lines.append)
    with pytest.raises(ReproductionError, match=r"other settings \(shaping_map\)"):
        run_reproduction(tmp_path, dataclasses.replace(settings, shaping_map="ground-truth"), log=lines.append)


def test_a_stage_killed_midway_keeps_its_wall_time_in_the_total(tmp_path, monkeypatch):
    import rl_slam.eval.reproduction as reproduction

    settings_file = tmp_path / "settings.json"
    seen_while_running = []

    def killed_training(*_):
        time.sleep(0.3)
        seen_while_running.append(json.loads(settings_file.read_text())["stage_wall_time_s"]["training"])
        raise KeyboardInterrupt  # what a SIGKILL would leave is the last periodic write, seen above

    monkeypatch.setattr(reproduction, "STAGE_CLOCK_PERIOD_S", 0.05)
    monkeypatch.setattr(reproduction, "_train_all", killed_training)
    settings = ReproductionSettings(seeds=(0,), steps=200, worlds=("Env-2",), eval_episodes=2)
    for _ in range(2):
        with pytest.raises(KeyboardInterrupt):
            run_reproduction(tmp_path, settings, "test", log=lambda line: None)
    first, second = seen_while_running  # the second invocation adds to the first's time
    assert first >= 0.15 and second >= first + 0.25
    assert json.loads(settings_file.read_text())["stage_wall_time_s"]["training"] >= second
