"""The training loop (CleanRL style), for any environment with NavEnv's spaces: ROS-free or through ROS."""

from __future__ import annotations

import csv
import json
import math
import time
from collections import deque
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any, Callable, Deque, Dict, List, NamedTuple, Optional, Protocol

import numpy as np

from .ddpg import DDPGAgent, PreparedBatch, save_atomically

EPISODE_COLUMNS = ["episode", "env_steps", "steps", "outcome", "demonstrated", "return", "success_rate_100",
                   "collision_rate_100", "critic_loss", "actor_loss", "q_mean", "map_confidence", "wall_time_s",
                   "steps_per_s"]
OUTCOME_NAMES = {0: "running", 1: "reached", 2: "collided", 3: "timed_out"}


class Demonstrator(Protocol):
    """What drives training's demonstrated episodes: rl_slam.eval.runner.BaselinePolicy, on NavEnv and on
    RosNavEnv."""

    def reset(self, start: Any, goal: Any, env: Any) -> None:
        """A new episode from start to goal in env (env.unwrapped); raises ValueError where it cannot plan one."""

    def act(self, observation: np.ndarray, env: Any) -> np.ndarray:
        """The normalised action for the step (the actor's action space)."""


def episode_seed(seed: int, episode: int) -> int:
    """Every episode reseeds the environment, so episode i is the same whatever happened before (and on resume)."""
    return (seed * 1_000_003 + episode) % (2**32)


def train(env, agent: DDPGAgent, episodes: int, output_dir: Path, seed: int, resume: bool = False,
          checkpoint_every: int = 100, log: Callable[[str], None] = print,
          log_every: int = 10, tensorboard: bool = False, max_env_steps: Optional[int] = None,
          validate: Optional[Callable[[Dict[str, Any]], Future]] = None,
          validate_every: int = 20000, max_wall_time_s: Optional[float] = None,
          demonstrator: Optional[Demonstrator] = None) -> Dict[str, Any]:
    """Trains for `episodes` episodes (counting those of a resumed run), or until the first episode that ends past
    `max_env_steps` environment steps or past `max_wall_time_s` seconds of training (those of a resumed run's
    earlier part included); counters["stopped_by"] says which of the three ended it. Writes output_dir/episodes.csv,
    output_dir/checkpoint.pt (every checkpoint_every episodes and at the end), output_dir/actor_last.pt (the policy
    at the end), output_dir/actor.pt (the policy training delivers, see below) and, with `tensorboard`, event files
    in output_dir/tensorboard (rollout/, train/, slam/, time/ keys over environment steps). Returns the counters.

    With `validate` (a snapshot of agent.policy_state_dict() -> a Future of a summary with "success_ratio", e.g.
    of map-less episodes on targets that are not the evaluation's: rl_slam.eval.validation.PolicyValidator), the
    policy is validated after the first episode past every `validate_every` steps and at the end; actor.pt is the
    policy of the validation with the highest success (the later of equals), counters["validated"] says which, and
    output_dir/validations.csv lists them all. Training success can fall late, and the training window (the online
    actor, with noise) is a poor judge of the target actor. Training goes on while a validation runs; it waits for
    it only before a checkpoint, the next validation and the end, so that checkpoints and results are those of a
    run that validated in place. A validation that fails is logged and leaves actor.pt as it was. Without
    `validate`, or where no validation succeeded, actor.pt is the policy at the end.

    A step's DDPG updates (params.updates_per_step of them on average: updates_due) learn on a worker thread (with
    twin critics, the twin's steps on a second one: DDPGAgent.learn_from) while the environment executes the step's
    action (the simulator, mapper and reward server of a ROS stack then share the cores with them); meanwhile this
    thread prepares the next step's batches and TD targets (DDPGAgent.prepare_update), so the targets (and, with
    prioritized replay, the priorities the batch is drawn by) are one update older than a sequential update's. Each
    update's batch is drawn from the buffer as it was before the step's transition, and in a fixed order with the
    other random draws, so a run is repeatable.

    With params.demonstration_steps > 0, `demonstrator` drives every episode that begins within that many steps
    (one whose start and goal it cannot plan for explores as any other, and is logged)."""
    if agent.params.demonstration_steps > 0 and demonstrator is None:
        raise ValueError("demonstration_steps > 0 needs a demonstrator")
    output_dir.mkdir(parents=True, exist_ok=True)
    checkpoint = output_dir / "checkpoint.pt"
    # Seconds in env.reset/step (simulator, mapper, reward, messaging), in act, in the demonstrator's planning and
    # driving, in updates' learning (on the worker,
    # overlapping the environment) and the CPU seconds of the worker and the twin critic's thread in it, in
    # preparing updates' batches and targets (on this thread, after the environment), waiting for an update still
    # learning when both were done, and waiting for a validation (they run beside training).
    timing = {"environment": 0.0, "policy": 0.0, "demonstrator": 0.0, "learner": 0.0, "learner_cpu": 0.0,
              "learner_targets": 0.0, "learner_wait": 0.0, "validation": 0.0}
    counters: Dict[str, Any] = {"episodes": 0, "env_steps": 0, "wall_time_s": 0.0, "seed": seed, "validations": []}
    # NavEnv and RosNavEnv keep their live map in the checkpoint, so that a resumed run's map reward goes on with
    # the map it had; any other gymnasium.Env has nothing to keep.
    environment = env.unwrapped
    keeps_state = hasattr(environment, "save_state")
    if resume and checkpoint.exists():
        restored = agent.load(checkpoint)
        counters.update(restored.counters)
        if keeps_state and restored.environment_state is not None:
            try:
                environment.load_state(restored.environment_state)
            except (RuntimeError, ValueError) as exc:  # the agent goes on; only the map starts anew
                log(f"resume: the checkpoint's map was not restored, a new one starts: {exc}")
        log(f"resumed from {checkpoint}: episode {counters['episodes']}, {counters['env_steps']} steps")
    timing.update(counters.get("time_s", {}))  # a checkpoint of an older version may lack some keys
    counters["time_s"] = timing
    csv_path = output_dir / "episodes.csv"
    rows = read_csv_rows(csv_path)[: counters["episodes"]] if resume else []
    with csv_path.open("w", newline="") as stream:
        writer = csv.DictWriter(stream, EPISODE_COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    codes = {name: code for code, name in OUTCOME_NAMES.items()}
    # The training rates are the agent's own: over its last 100 episodes, the demonstrated ones left out (a log
    # older than demonstrations has none).
    outcomes: Deque[int] = deque((codes[r["outcome"]] for r in rows if r.get("demonstrated") != "1"), maxlen=100)
    params = agent.params
    events = None
    if tensorboard:
        from torch.utils.tensorboard import SummaryWriter

        events = SummaryWriter(str(output_dir / "tensorboard"), purge_step=counters["env_steps"] or None)
    started = time.monotonic() - counters["wall_time_s"]
    window_start, window_steps = time.monotonic(), 0
    losses: Dict[str, float] = {"critic_loss": math.nan, "actor_loss": math.nan, "q_mean": math.nan}
    learner = ThreadPoolExecutor(max_workers=1, thread_name_prefix="ddpg_update")
    pending: Optional[_PendingValidation] = None
    # Steps of the last validation taken (a failed one too, so that the schedule goes on by steps).
    last_validation = counters["validations"][-1]["env_steps"] if counters["validations"] else 0

    def budget_spent() -> Optional[str]:
        if counters["episodes"] >= episodes:
            return "episodes"
        if max_env_steps is not None and counters["env_steps"] >= max_env_steps:
            return "env_steps"
        if max_wall_time_s is not None and counters["wall_time_s"] >= max_wall_time_s:
            return "wall_time"
        return None

    while budget_spent() is None:
        episode = counters["episodes"]
        clock = time.perf_counter()
        state, reset_info = env.reset(seed=episode_seed(seed, episode))
        timing["environment"] += time.perf_counter() - clock
        demonstrated = counters["env_steps"] < params.demonstration_steps
        if demonstrated:
            clock = time.perf_counter()
            try:
                demonstrator.reset(reset_info["start"], reset_info["goal"], environment)
            except ValueError as exc:  # the baseline's PlanningError: no plan for this start and goal
                log(f"episode {episode} is not demonstrated: {exc}")
                demonstrated = False
            timing["demonstrator"] += time.perf_counter() - clock
        agent.noise.reset()
        episode_return, steps, info = 0.0, 0, {}
        prepared: List[PreparedBatch] = []  # the next update's batches
        done = False
        while not done:
            clock = time.perf_counter()
            if demonstrated:
                action = np.asarray(demonstrator.act(state, environment), dtype=np.float32)
                timing["demonstrator"] += time.perf_counter() - clock
            else:
                if counters["env_steps"] < params.learning_starts:
                    action = agent.random_action()  # a broad first dataset, as CleanRL and SB3 warm up
                else:
                    action = agent.act(state, explore=True)
                timing["policy"] += time.perf_counter() - clock
            update = None
            due = 0
            if len(agent.buffer) >= max(params.learning_starts, params.batch_size):
                due = updates_due(params.updates_per_step, counters["env_steps"])
            if due:
                if not prepared:  # the first update of an episode, or the last step took none
                    prepared = _timed_preparation(agent, due, timing)
                update = learner.submit(_timed_learning, agent, prepared)
            clock = time.perf_counter()
            next_state, reward, terminated, truncated, info = env.step(action)
            timing["environment"] += time.perf_counter() - clock
            agent.transitions.add(state, action, reward, next_state, terminated, truncated)
            state = next_state
            episode_return += reward
            steps += 1
            counters["env_steps"] += 1
            window_steps += 1
            done = terminated or truncated
            prepared = []
            if update is not None:
                if not done:  # an episode's end drains the pipeline: a checkpoint holds no prepared batch
                    prepared = _timed_preparation(
                        agent, updates_due(params.updates_per_step, counters["env_steps"]), timing)
                clock = time.perf_counter()
                new_losses, busy, busy_cpu = update.result()
                timing["learner_wait"] += time.perf_counter() - clock
                agent.finish_updates()
                # With policy_delay > 1 most updates leave the actor alone: keep its last loss, not a NaN.
                losses.update({k: v for k, v in new_losses.items() if not math.isnan(v)})
                timing["learner"] += busy
                timing["learner_cpu"] += busy_cpu
        outcome = int(info["outcome"])
        if not demonstrated:
            outcomes.append(outcome)
        counters["episodes"] += 1
        counters["wall_time_s"] = time.monotonic() - started
        now = time.monotonic()
        steps_per_s = window_steps / max(now - window_start, 1e-9)
        row = {"episode": episode, "env_steps": counters["env_steps"], "steps": steps,
               "outcome": OUTCOME_NAMES[outcome], "demonstrated": int(demonstrated),
               "return": round(episode_return, 4),
               "success_rate_100": round(outcomes.count(1) / len(outcomes), 4) if outcomes else math.nan,
               "collision_rate_100": round(outcomes.count(2) / len(outcomes), 4) if outcomes else math.nan,
               **{k: round(v, 6) for k, v in losses.items()},
               "map_confidence": round(float(info.get("map_confidence", math.nan)), 4),
               "wall_time_s": round(counters["wall_time_s"], 2), "steps_per_s": round(steps_per_s, 1)}
        with csv_path.open("a", newline="") as stream:
            csv.DictWriter(stream, EPISODE_COLUMNS).writerow(row)
        if events is not None:
            _log_scalars(events, row, counters["env_steps"])
        last = budget_spent() is not None
        checkpoint_due = counters["episodes"] % checkpoint_every == 0 or last
        if validate is not None and (last or counters["env_steps"] >= _next_multiple(last_validation,
                                                                                     validate_every)):
            if pending is not None:  # validations are recorded in the order they were taken
                timing["validation"] += _record_validation(pending, counters, output_dir, log, events)
            # The step's update has finished: the target actor is not changing under the copy.
            policy = {name: value.detach().clone() for name, value in agent.policy_state_dict().items()}
            pending = _PendingValidation(counters["env_steps"], counters["episodes"], policy, validate(policy))
            last_validation = counters["env_steps"]
        if pending is not None and (pending.result.done() or checkpoint_due):
            timing["validation"] += _record_validation(pending, counters, output_dir, log, events)
            pending = None
        if counters["episodes"] % log_every == 0 or last:
            rates = (f"success {row['success_rate_100']:.0%} collisions {row['collision_rate_100']:.0%} (last 100)"
                     if outcomes else "the baseline demonstrating")
            log(f"episode {counters['episodes']}/{episodes} | steps {counters['env_steps']} | {rates} | "
                f"{steps_per_s:.0f} steps/s | P {row['map_confidence']:.2f}")
            window_start, window_steps = now, 0
        if checkpoint_due:
            agent.save(checkpoint, counters, _environment_state(environment, log) if keeps_state else None)
    learner.shutdown()
    counters["stopped_by"] = budget_spent()
    if events is not None:
        events.close()
    save_atomically(agent.policy_state_dict(), output_dir / "actor_last.pt")
    if counters.get("validated") is None:
        save_atomically(agent.policy_state_dict(), output_dir / "actor.pt")
    return counters


VALIDATION_COLUMNS = ["env_steps", "episode", "success_ratio", "collisions", "timeouts", "actions_mean"]


class _PendingValidation(NamedTuple):
    env_steps: int
    episode: int
    policy: Dict[str, Any]
    result: Future


def _environment_state(environment, log: Callable[[str], None]) -> Optional[bytes]:
    try:
        return environment.save_state()
    except (RuntimeError, ValueError) as exc:  # the agent's part of the checkpoint still counts
        log(f"checkpoint without the map: {exc}")
        return None


def _next_multiple(steps: int, every: int) -> int:
    """The first multiple of `every` past `steps`: validations go by steps, so a resumed run keeps to them."""
    return (steps // every + 1) * every


def _record_validation(pending: _PendingValidation, counters: Dict[str, Any], output_dir: Path,
                       log: Callable[[str], None], events: Any) -> float:
    """Waits for a validation, records it in counters, validations.csv and TensorBoard, and makes its policy
    actor.pt if no earlier validation was more successful; returns the seconds waited."""
    clock = time.perf_counter()
    try:
        result = pending.result.result()
    except Exception as exc:  # a worker that died or a policy that broke the simulator: training goes on
        log(f"validation at {pending.env_steps} steps failed ({type(exc).__name__}: {exc}); actor.pt is unchanged")
        return time.perf_counter() - clock
    waited = time.perf_counter() - clock
    entry = {"env_steps": pending.env_steps, "episode": pending.episode,
             **{k: result.get(k) for k in VALIDATION_COLUMNS[2:]}}
    counters["validations"].append(entry)
    best = counters.get("validated")
    if best is None or entry["success_ratio"] >= best["success_ratio"]:
        save_atomically(pending.policy, output_dir / "actor.pt")
        counters["validated"] = entry
        verdict = "now actor.pt"
    else:
        verdict = f"actor.pt stays the policy at {best['env_steps']} steps ({best['success_ratio']:.0%})"
    with (output_dir / "validations.csv").open("w", newline="") as stream:
        writer = csv.DictWriter(stream, VALIDATION_COLUMNS)
        writer.writeheader()
        writer.writerows(counters["validations"])
    if events is not None:  # SB3's EvalCallback key
        events.add_scalar("eval/success_rate", entry["success_ratio"], entry["env_steps"])
    log(f"validation at {entry['env_steps']} steps (episode {entry['episode']}): success "
        f"{entry['success_ratio']:.0%}; {verdict}")
    return waited


def updates_due(updates_per_step: float, env_steps: int) -> int:
    """The updates of the step taken after `env_steps` steps: those that bring the count to floor(steps * ratio),
    so a ratio below 1 spreads them evenly (0.5: every second step) and a resumed run keeps to the same steps."""
    return math.floor((env_steps + 1) * updates_per_step) - math.floor(env_steps * updates_per_step)


def _timed_preparation(agent: DDPGAgent, count: int, timing: Dict[str, float]) -> List[PreparedBatch]:
    clock = time.perf_counter()
    prepared = [agent.prepare_update() for _ in range(count)]
    timing["learner_targets"] += time.perf_counter() - clock
    return prepared


def _timed_learning(agent: DDPGAgent, prepared: List[PreparedBatch]):
    """The updates' losses, wall seconds, and CPU seconds of this thread and of the twin critic's."""
    started, started_cpu, started_twin = time.perf_counter(), time.thread_time(), agent.twin_critic_cpu_s
    for batch in prepared:
        losses = agent.learn_from(batch)
    cpu = time.thread_time() - started_cpu + agent.twin_critic_cpu_s - started_twin
    return losses, time.perf_counter() - started, cpu


def _log_scalars(writer, row: Dict[str, Any], step: int) -> None:
    """CleanRL / Stable-Baselines3 key names."""
    scalars = {"rollout/episode_return": row["return"], "rollout/episode_steps": row["steps"],
               "rollout/success_rate": row["success_rate_100"], "rollout/collision_rate": row["collision_rate_100"],
               "train/critic_loss": row["critic_loss"], "train/actor_loss": row["actor_loss"],
               "train/q_mean": row["q_mean"], "slam/map_confidence": row["map_confidence"],
               "time/fps": row["steps_per_s"]}
    for key, value in scalars.items():
        if not math.isnan(value):
            writer.add_scalar(key, value, step)


def read_csv_rows(path: Path) -> List[Dict[str, str]]:
    """The rows of a CSV file with a header; none where the file does not exist."""
    if not path.exists():
        return []
    with path.open() as stream:
        return list(csv.DictReader(stream))


def write_json(path: Path, data: Dict[str, Any]) -> None:
    path.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")
