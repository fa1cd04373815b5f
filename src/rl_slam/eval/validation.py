"""Validation of policies during training, on a worker process of its own: training goes on while it runs."""

from __future__ import annotations

import multiprocessing
import os
import shutil
import threading
import time
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Optional, Tuple

import torch

from rl_slam.agent.ddpg import configure_torch
from rl_slam.env.nav_env import NavEnv, speed_caps
from rl_slam.reward.params import RewardParams
from rl_slam.sim.navigation import EpisodeParams
from rl_slam.sim.robot import get_robot
from rl_slam.sim.world import load_world

from .metrics import summarise
from .runner import ActorPolicy, policy_agent, run_episodes
from .targets import draw_targets

VALIDATION_NICENESS = 10
"""The worker yields the CPU to training: the learner sets training's pace."""


@dataclass(frozen=True)
class ValidationSpec:
    """Map-less episodes from `episodes` start/goal pairs drawn for the world with `seed` (not the evaluation's
    target list), each of at most `max_actions` actions, as run_episodes drives them (noise seeds seed + i)."""
    world: str
    """A world name or .yaml file (rl_slam.sim.world.load_world)."""
    robot: str
    shaped: bool
    params: Any
    """The DDPGParams of the policies (their network shape and speed limits)."""
    episodes: int = 100
    seed: int = 1
    max_actions: int = 300


class PolicyValidator:
    """For training's `validate`: a policy's state dict (DDPGAgent.policy_state_dict()) -> a Future of summarise()
    of its episodes. They run on one spawned worker process, at a lower priority, in the order submitted; before,
    the training loop drove them itself while the learner waited (about 14 s a validation). The worker's result
    depends only on the policy and the spec, so training stays repeatable. Close it (or use it as a context
    manager) to stop the worker. As with any spawned process, a script that creates one must guard its entry
    point with `if __name__ == "__main__":` (the worker imports the script's file).

    The policies wait for the worker as files in `work_dir` (created if missing, removed at close): a training run
    gives a folder of its own output, so that a killed run leaves them there, not in /tmp."""

    def __init__(self, spec: ValidationSpec, work_dir: Path) -> None:
        self._directory = Path(work_dir)
        self._directory.mkdir(parents=True, exist_ok=True)
        # spawn, not fork: the parent has threads (rospy's, torch's) that a forked child would inherit mid-lock.
        self._executor = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn"),
                                             initializer=_start_worker, initargs=(spec, os.getpid()))
        self._submitted = 0

    def __call__(self, policy: Dict[str, Any]) -> Future:
        """Never raises: a worker that cannot run (it died, or failed to start) gives a Future of the error."""
        # The policy goes by file: 2 MB in the executor's pipe would block its feeder thread forever once the
        # worker is dead, and shutting the executor down would hang on that thread.
        path = self._directory / f"policy_{self._submitted}.pt"
        self._submitted += 1
        try:
            torch.save(policy, path)
            return self._executor.submit(_validate, str(path))
        except (OSError, RuntimeError) as exc:  # BrokenProcessPool, a closed validator, a full disk
            failed: Future = Future()
            failed.set_exception(exc)
            return failed

    def close(self) -> None:
        self._executor.shutdown(wait=True)
        shutil.rmtree(self._directory, ignore_errors=True)

    def __enter__(self) -> "PolicyValidator":
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()


_worker: Optional[Tuple[Any, Any, Any, ValidationSpec]] = None
"""In the worker process: (env, targets, agent whose actor takes each policy, spec)."""


def _start_worker(spec: ValidationSpec, training_pid: int) -> None:
    global _worker
    threading.Thread(target=_exit_without, args=(training_pid,), daemon=True).start()
    os.nice(VALIDATION_NICENESS)
    configure_torch()  # the training process's numerics: the same policy acts the same in both
    world, robot = load_world(spec.world), get_robot(spec.robot)
    env = NavEnv(world, robot, RewardParams(shaped=spec.shaped), EpisodeParams(max_steps=spec.max_actions),
                 **speed_caps(spec.params), seed=spec.seed)
    targets = draw_targets(world, robot.radius, spec.episodes, spec.seed)
    agent = policy_agent(spec.params, None)
    _worker = (env, targets, agent, spec)


def _exit_without(training_pid: int) -> None:
    """A killed training process cannot close its validator, and the worker would wait for work for ever (it keeps
    its queue's pipe open itself): it ends once its parent is gone."""
    while os.getppid() == training_pid:
        time.sleep(1.0)
    os._exit(0)


def _validate(policy_path: str) -> Dict[str, Any]:
    env, targets, agent, spec = _worker
    agent.actor.load_state_dict(torch.load(policy_path, map_location="cpu", weights_only=True))
    os.remove(policy_path)
    return summarise(run_episodes(env, ActorPolicy(agent), targets, spec.max_actions, spec.seed))
