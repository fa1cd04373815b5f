"""One command for the paper's tables and figures: train both rewards for several seeds, evaluate every policy and
the baseline on every world, drive the target sequence, and write the report (rl_slam.eval.report).

Each stage skips what the folder already holds, so an interrupted reproduction continues where it stopped; a
training run that was killed resumes from its checkpoint. Training runs go to rl_slam.eval.training_run processes
(`tune_reward`), `jobs` at a time (one per core: torch runs one thread each)."""

from __future__ import annotations

import csv
import dataclasses
import json
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from rl_slam.agent.ddpg import configure_torch
from rl_slam.agent.params import load_params
from rl_slam.package_paths import shipped_dir

from .report import BASELINE, DRIFTING_DIR, PERFECT_ODOMETRY_DIR, REWARDS, run_name, write_report
from .training_run import MAP_SOURCES

DEFAULT_CONFIG = shipped_dir("config") / "ddpg_td3.yaml"
PROGRESS_PERIOD_S = 60.0
STAGE_CLOCK_PERIOD_S = 60.0


class ReproductionError(RuntimeError):
    """A reproduction that cannot go on; the message says what to do."""


@dataclass(frozen=True)
class ReproductionSettings:
    seeds: Tuple[int, ...] = (0, 1, 2)
    """Training seeds; each trains both rewards."""
    steps: int = 200_000
    """Environment steps per training run."""
    config: str = str(DEFAULT_CONFIG)
    """DDPG parameter file of every run."""
    train_world: str = "Env-1"
    worlds: Tuple[str, ...] = ("Env-1", "Env-2", "Env-3")
    """Worlds every policy and the baseline are evaluated on (map-less, on the world's target list)."""
    sequence_world: str = "Env-3"
    """World whose target sequence is driven for the trajectory figure."""
    eval_episodes: int = 100
    """First pairs of each target list to evaluate on (the paper: 100)."""
    max_actions: int = 300
    jobs: int = 2
    """Training processes at a time."""
    shaping_map: str = "rbpf"
    """The shaped reward's map while training: "rbpf", the live map of the mapper core (the paper's), or
    "ground-truth", the world's true surfaces at P = 1 (what results/2026-12-16_reproduction used)."""

    def __post_init__(self) -> None:
        if not self.seeds or self.steps < 1 or self.eval_episodes < 1 or self.max_actions < 1 or self.jobs < 1:
            raise ReproductionError("seeds must be given, and steps, eval_episodes, max_actions and jobs be >= 1")
        if self.shaping_map not in MAP_SOURCES:
            raise ReproductionError(f"shaping_map must be one of {', '.join(MAP_SOURCES)}, got '{self.shaping_map}'")


# Settings that change what a finished run means: a folder made with other values cannot be continued. "ddpg" is the
# content of the config file (its path may differ between checkouts).
_BINDING = ("steps", "ddpg", "train_world", "eval_episodes", "max_actions", "shaping_map")


def run_reproduction(root: Path, settings: ReproductionSettings, command: str = "",
                     log: Callable[[str], None] = print) -> Path:
    """Runs (or continues) the reproduction in `root`; returns the report's path."""
    from rl_slam.sim.robot import ROSBOT

    root = Path(root)
    configure_torch()  # the evaluations run here: with torch's default threads a busy 2-core machine crawls
    ddpg = dataclasses.asdict(load_params(settings.config))  # a bad config fails here, before any work
    record = _open_settings(root, settings, ddpg, command, ROSBOT.radius)
    stages = [("training", lambda: _train_all(root, settings, ddpg, log)),
              ("evaluation", lambda: _evaluate_all(root, settings, log)),
              ("sequence", lambda: _drive_sequences(root, settings, log))]
    for name, stage in stages:
        with _StageClock(root / "settings.json", record, name):
            stage()
    report = write_report(root)
    log(f"reproduce: report written to {report}")
    return report


class _StageClock:
    """Adds a stage's wall time to settings.json while it runs (every STAGE_CLOCK_PERIOD_S) and when it ends, so that
    the time of an invocation killed mid-stage still counts in the report's total."""

    def __init__(self, path: Path, record: Dict[str, Any], stage: str) -> None:
        self._path, self._record, self._stage = path, record, stage
        self._before = record["stage_wall_time_s"].get(stage, 0.0)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._tick, name=f"stage clock ({stage})", daemon=True)

    def __enter__(self) -> "_StageClock":
        self._started = time.monotonic()
        self._thread.start()
        return self

    def __exit__(self, *exc_info: Any) -> None:
        self._stop.set()
        self._thread.join()
        self._write()

    def _tick(self) -> None:
        while not self._stop.wait(STAGE_CLOCK_PERIOD_S):
            self._write()

    def _write(self) -> None:  # never concurrent: __exit__ joins the ticking thread first
        self._record["stage_wall_time_s"][self._stage] = self._before + time.monotonic() - self._started
        _write_json(self._path, self._record)


def _open_settings(root: Path, settings: ReproductionSettings, ddpg: Dict[str, Any], command: str,
                   robot_radius: float) -> Dict[str, Any]:
    path = root / "settings.json"
    values = {**dataclasses.asdict(settings), "ddpg": ddpg, "robot_radius": robot_radius}
    if path.is_file():
        record = json.loads(path.read_text())
        changed = [k for k in _BINDING if record.get(k) != values[k]]
        if changed:
            raise ReproductionError(f"{root} was made with other settings ({', '.join(changed)}): give those again, "
                                    "or another --out")
        record.update(values)
    else:
        root.mkdir(parents=True, exist_ok=True)
        record = {**values, "created": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
                  "stage_wall_time_s": {}}
    record["command"] = command or record.get("command", "")
    _write_json(path, record)
    return record


# --- training ----------------------------------------------------------------------------------------------------


def _train_command(settings: ReproductionSettings, reward: str, seed: int, out: Path) -> List[str]:
    command = [sys.executable, "-m", "rl_slam.eval.training_run", "--out", str(out), "--steps", str(settings.steps),
               "--seed", str(seed), "--world", settings.train_world, "--config", settings.config,
               "--eval-episodes", str(settings.eval_episodes), "--map", settings.shaping_map]
    if reward == "standard":
        command.append("--standard")
    if (out / "checkpoint.pt").is_file():
        command.append("--resume")
    return command


def _finished(out: Path, settings: ReproductionSettings, ddpg: Dict[str, Any], reward: str, seed: int) -> bool:
    """A run is done once tune_reward wrote result.json for these settings; one for others is an error."""
    path = out / "result.json"
    if not path.is_file():
        return False
    result = json.loads(path.read_text())
    expected = {"seed": seed, "world": settings.train_world, "ddpg": ddpg,
                "map": settings.shaping_map if reward == "shaped" else None}
    wrong = [k for k, v in expected.items() if result.get(k) != v]
    if result.get("reward", {}).get("shaped") != (reward == "shaped"):
        wrong.append("reward")
    if wrong:
        raise ReproductionError(f"{out} holds a run with another {', '.join(wrong)}: remove it or use another --out")
    return result.get("env_steps", 0) >= settings.steps


def _train_all(root: Path, settings: ReproductionSettings, ddpg: Dict[str, Any], log: Callable[[str], None]) -> None:
    runs = [(reward, seed) for seed in settings.seeds for reward in REWARDS]
    waiting = [(r, s) for r, s in runs if not _finished(root / "train" / run_name(r, s), settings, ddpg, r, s)]
    log(f"reproduce: training {len(waiting)} of {len(runs)} runs ({len(runs) - len(waiting)} already done), "
        f"{settings.jobs} at a time, {settings.steps:,} steps each")
    running: List[Tuple[str, subprocess.Popen, Any]] = []
    total = len(runs) * settings.steps
    steps_before = _steps_done(root, runs, settings)[0]
    started = last_report = time.monotonic()
    while waiting or running:
        while waiting and len(running) < settings.jobs:
            reward, seed = waiting.pop(0)
            out = root / "train" / run_name(reward, seed)
            out.mkdir(parents=True, exist_ok=True)
            stream = (out / "train.log").open("a")
            process = subprocess.Popen(_train_command(settings, reward, seed, out), stdout=stream,
                                       stderr=subprocess.STDOUT)
            running.append((run_name(reward, seed), process, stream))
            log(f"reproduce: training {run_name(reward, seed)} (log: {out / 'train.log'})")
        time.sleep(1.0)
        for item in list(running):
            name, process, stream = item
            if process.poll() is None:
                continue
            stream.close()
            running.remove(item)
            if process.returncode != 0:
                for _, other, other_stream in running:
                    other.terminate()
                    other_stream.close()
                raise ReproductionError(f"training {name} failed (exit {process.returncode}): "
                                        f"{_last_line(root / 'train' / name / 'train.log')}")
            log(f"reproduce: training {name} finished")
        if time.monotonic() - last_report >= PROGRESS_PERIOD_S and running:
            last_report = time.monotonic()
            log(_training_progress(root, runs, settings, total, steps_before, time.monotonic() - started))


def _steps_done(root: Path, runs: Sequence[Tuple[str, int]],
                settings: ReproductionSettings) -> Tuple[int, List[str]]:
    """The steps the runs' episode logs hold, and a progress part for each run that has begun and not finished."""
    done, parts = 0, []
    for reward, seed in runs:
        row = _last_row(root / "train" / run_name(reward, seed) / "episodes.csv")
        steps = min(int(row["env_steps"]), settings.steps) if row else 0
        done += steps
        if row and steps < settings.steps:
            parts.append(f"{run_name(reward, seed)} {steps:,} steps, success {float(row['success_rate_100']):.0%}")
    return done, parts


def _training_progress(root: Path, runs: Sequence[Tuple[str, int]], settings: ReproductionSettings, total: int,
                       steps_before: int, elapsed: float) -> str:
    """One progress line; the time left is at this invocation's pace so far (steps_before were there at its start)."""
    done, parts = _steps_done(root, runs, settings)
    rate = (done - steps_before) / elapsed if elapsed > 0 else 0.0
    left = f", about {(total - done) / rate / 60:.0f} min left" if rate > 0 else ""
    return (f"reproduce: training {done / total:.0%} of {total:,} steps after {elapsed / 60:.0f} min{left} | "
            + " | ".join(parts))


def _last_row(path: Path) -> Optional[Dict[str, str]]:
    if not path.is_file():
        return None
    with path.open() as stream:
        rows = list(csv.DictReader(stream))
    return rows[-1] if rows else None


def _last_line(path: Path) -> str:
    lines = [line for line in path.read_text(errors="replace").splitlines() if line.strip()] if path.is_file() else []
    return lines[-1] if lines else "no output"


# --- evaluation --------------------------------------------------------------------------------------------------


def _policies(root: Path, settings: ReproductionSettings) -> List[Tuple[str, Callable[[], Any]]]:
    from .runner import ActorPolicy, BaselinePolicy, load_actor

    # Each run's delivered actor.pt (the checkpoint's policy), so that a folder kept without its checkpoints (as the
    # committed ones are) still evaluates, and skips what it evaluated before.
    policies: List[Tuple[str, Callable[[], Any]]] = []
    for seed in settings.seeds:
        for reward in REWARDS:
            name = run_name(reward, seed)
            actor = root / "train" / name / "actor.pt"
            policies.append((name, lambda a=actor: ActorPolicy(load_actor(a, settings.config))))
    policies.append((BASELINE, BaselinePolicy))
    return policies


def _eval_env(settings: ReproductionSettings, world_name: str, perfect_odometry: bool = False):
    from rl_slam.env.nav_env import NavEnv, speed_caps
    from rl_slam.sim.navigation import EpisodeParams
    from rl_slam.sim.odometry import PERFECT_ODOMETRY, OdometryNoise
    from rl_slam.sim.robot import ROSBOT
    from rl_slam.sim.world import load_world

    # The policies' speeds, which the baseline gets too.
    return NavEnv(load_world(world_name), ROSBOT, episode=EpisodeParams(max_steps=settings.max_actions),
                  odometry_noise=PERFECT_ODOMETRY if perfect_odometry else OdometryNoise(),
                  **speed_caps(load_params(settings.config)), seed=0)


def _evaluate_all(root: Path, settings: ReproductionSettings, log: Callable[[str], None]) -> None:
    """Every policy on every world, the RL policies also without odometry drift (the baseline reads the true
    pose, so its odometry does not matter)."""
    from rl_slam.sim.robot import ROSBOT

    from .runner import evaluate_to_dir
    from .targets import targets_for

    jobs = [(folder, name, make, world) for name, make in _policies(root, settings) for world in settings.worlds
            for folder in (DRIFTING_DIR, PERFECT_ODOMETRY_DIR) if name != BASELINE or folder == DRIFTING_DIR]
    for number, (folder, name, make_policy, world_name) in enumerate(jobs, start=1):
        out = root / folder / name / world_name
        policy = make_policy()
        if _recorded_policy(out / "summary.json") == policy.fingerprint():
            continue
        perfect_odometry = folder == PERFECT_ODOMETRY_DIR
        env = _eval_env(settings, world_name, perfect_odometry)
        targets = targets_for(env.simulator.world, ROSBOT)
        targets = targets.first(settings.eval_episodes)
        summary = evaluate_to_dir(env, policy, targets, out, settings.max_actions, seed=0)
        env.close()
        log(f"reproduce: evaluation {number}/{len(jobs)}: {name} on {world_name}"
            f"{' without odometry drift' if perfect_odometry else ''}: success {summary['success_ratio']:.0%}, "
            f"{summary['collisions']} collisions, {summary['timeouts']} time-outs")


def _drive_sequences(root: Path, settings: ReproductionSettings, log: Callable[[str], None]) -> None:
    """The first seed's policy of each reward and the baseline, on the sequence world's target sequence."""
    from rl_slam.sim.robot import ROSBOT

    from .runner import run_sequence, write_sequence
    from .targets import targets_for

    first = settings.seeds[0]
    chosen = {run_name(r, first) for r in REWARDS} | {BASELINE}
    for name, make_policy in _policies(root, settings):
        out = root / "sequence" / name
        if name not in chosen:
            continue
        policy = make_policy()
        if _recorded_policy(out / "sequence.json") == policy.fingerprint():
            continue
        env = _eval_env(settings, settings.sequence_world)
        sequence = targets_for(env.simulator.world, ROSBOT).sequence
        if sequence is None:
            raise ReproductionError(f"the target list of {settings.sequence_world} has no sequence")
        run = run_sequence(env, policy, sequence, settings.max_actions, seed=0)
        env.close()
        summary = write_sequence(out, run, label=name, policy=policy.fingerprint())
        log(f"reproduce: sequence in {settings.sequence_world}: {name} reached {summary['reached']} of "
            f"{len(sequence.goals)} goals")


def _recorded_policy(path: Path) -> Optional[str]:
    """The fingerprint of the policy a cached result was made with; None where there is none (or no result): a
    result is reused only for the very same network or planner settings."""
    try:
        return json.loads(path.read_text()).get("policy")
    except (OSError, ValueError, AttributeError):
        return None


def _write_json(path: Path, data: Dict[str, Any]) -> None:
    temporary = path.with_suffix(".tmp")
    temporary.write_text(json.dumps(data, indent=2) + "\n")
    temporary.replace(path)
