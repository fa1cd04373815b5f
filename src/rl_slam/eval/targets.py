"""Fixed evaluation targets: the same starts and goals for every policy, stored next to the worlds.

A target file (worlds/targets/<world name>.yaml, or <world name>.<robot name>.yaml for a robot too large for the
world's list) holds start poses (x m, y m, yaw rad) and goals (x m, y m) in the world's frame, drawn by
EpisodeSampler so that a collision-free path joins every start to its goal, and optionally a sequence: one start and
goals to visit in order (the paper's trajectory-tracking figure). Loading checks every entry against the world
again, so that an edited world or file cannot silently give unreachable targets.
"""

from __future__ import annotations

import itertools
import math
import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import yaml

from rl_slam.sim.episodes import EpisodeError, EpisodeSampler, FreeSpaceGrid
from rl_slam.sim.odometry import Pose2D
from rl_slam.sim.robot import RobotModel
from rl_slam.sim.world import WORLDS_DIR, World

TARGETS_DIR = WORLDS_DIR / "targets"
DEFAULT_SEED = 0
"""Seed of the shipped target files (targets_for draws with it when a file is missing)."""
MIN_GOAL_DISTANCE = 1.0
"""m: straight-line distance a goal keeps from its start (and from the previous goal of a sequence), as in training."""
_DECIMALS = 3
"""Files store coordinates to the millimetre (yaw to 1 mrad); drawn targets are rounded before they are checked."""


class TargetError(ValueError):
    """A target file that cannot be used; the message names the file and the entry."""


@dataclass(frozen=True)
class TargetPair:
    start: Pose2D
    """(x m, y m, yaw rad) the episode starts from."""
    goal: Tuple[float, float]
    """(x m, y m) to reach."""


@dataclass(frozen=True)
class TargetSequence:
    start: Pose2D
    """(x m, y m, yaw rad) the robot starts from."""
    goals: Tuple[Tuple[float, float], ...]
    """(x m, y m) goals to visit in this order, each from where the previous one was reached."""


@dataclass(frozen=True)
class TargetList:
    world: str
    """Name of the world the targets belong to."""
    robot_radius: float
    """Circumscribed radius (m) of the robot the targets were drawn for: every point clears obstacles by it."""
    seed: int
    """Seed they were drawn with."""
    pairs: Tuple[TargetPair, ...]
    sequence: Optional[TargetSequence] = None

    def first(self, count: Optional[int]) -> "TargetList":
        """The list cut to its first `count` pairs (None: all), as evaluations on fewer targets use it."""
        if count is not None and count < 1:  # a slice would take "all but the last" for a negative count
            raise ValueError(f"an evaluation needs at least 1 target pair, got {count}")
        return self if count is None else replace(self, pairs=self.pairs[:count])


def draw_targets(world: World, robot_radius: float, count: int = 100, seed: int = DEFAULT_SEED) -> TargetList:
    """`count` start/goal pairs from EpisodeSampler (goals >= MIN_GOAL_DISTANCE from the start, a collision-free
    path between them); the same seed gives the same list."""
    grid = FreeSpaceGrid(world, robot_radius)
    sampler = EpisodeSampler(grid, MIN_GOAL_DISTANCE, seed)
    pairs: List[TargetPair] = []
    while len(pairs) < count:
        start, goal = sampler.sample()
        pair = TargetPair(_round_pose(start), _round_point(goal))
        # Rounding can move a point off a free cell's edge; such a pair is drawn again.
        if _pair_problem(grid, pair) is None:
            pairs.append(pair)
    return TargetList(world.name, robot_radius, seed, tuple(pairs))


def target_sequence(world: World, robot_radius: float, goals: int = 5, seed: int = DEFAULT_SEED,
                    candidates: int = 400) -> TargetSequence:
    """One start and `goals` goals spread over the room, in visiting order.

    Goals are picked by farthest-point selection among `candidates` sampled free points reachable from the start
    (each new goal is the candidate farthest from the start and the goals picked so far), then ordered as the
    shortest straight-line tour from the start (every order tried), so that the trajectory sweeps the room instead
    of crossing it back and forth. Raises EpisodeError if two consecutive points end up closer than
    MIN_GOAL_DISTANCE."""
    grid = FreeSpaceGrid(world, robot_radius)
    sampler = EpisodeSampler(grid, MIN_GOAL_DISTANCE, seed)
    start = _round_pose(sampler.sample()[0])
    while grid.component(start[:2]) == 0:  # rounding moved it off its free cell
        start = _round_pose(sampler.sample()[0])
    component = grid.component(start[:2])
    pool = [_round_point(sampler.sample()[1]) for _ in range(candidates)]
    pool = [p for p in pool if grid.component(p) == component]
    chosen: List[Tuple[float, float]] = []
    for _ in range(goals):
        visited = np.array([start[:2]] + chosen)
        spread = [np.min(np.linalg.norm(visited - np.asarray(p), axis=1)) for p in pool]
        chosen.append(pool.pop(int(np.argmax(spread))))

    def legs(order: Sequence[Tuple[float, float]]) -> List[float]:
        points = [start[:2]] + list(order)
        return [math.dist(a, b) for a, b in zip(points, points[1:])]

    tour = min(itertools.permutations(chosen), key=lambda order: sum(legs(order)))
    if min(legs(tour)) < MIN_GOAL_DISTANCE:
        raise EpisodeError(f"'{world.name}' has no {goals} goals spread at least {MIN_GOAL_DISTANCE} m apart")
    return TargetSequence(start, tuple(tour))


def save_targets(path: Union[str, Path], targets: TargetList) -> None:
    """Writes the list as YAML, one pair per line, with a header saying what the numbers are."""
    path = Path(path)
    lines = [f"# Evaluation targets for {targets.world}: start [x m, y m, yaw rad] and goal [x m, y m] in the world's",
             f"# frame, each pair joined by a collision-free path for a robot of radius {targets.robot_radius:.3f} m.",
             f"# Drawn by rl_slam.eval.targets (seed {targets.seed}); load_targets checks every entry on loading.",
             f"world: {targets.world}",
             f"robot_radius: {targets.robot_radius!r}",
             f"seed: {targets.seed}",
             "pairs:"]
    lines += [f"  - {{start: {_flow(p.start)}, goal: {_flow(p.goal)}}}" for p in targets.pairs]
    if targets.sequence is not None:
        lines += ["# Goals visited in this order, each from where the previous one was reached.",
                  "sequence:", f"  start: {_flow(targets.sequence.start)}", "  goals:"]
        lines += [f"    - {_flow(goal)}" for goal in targets.sequence.goals]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")


def load_targets(path: Union[str, Path], world: World, robot_radius: Optional[float] = None) -> TargetList:
    """Reads a target file and checks it against `world` for a robot of `robot_radius` (m; default: the radius the
    file was drawn for): every start and goal inside the room, clear of obstacles by the radius (a free cell of
    FreeSpaceGrid), each goal reachable from its start. Raises TargetError naming the file and the bad entry."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise TargetError(f"{path}: cannot be read: {exc}") from None
    root = _mapping(data, path, "", required={"world", "robot_radius", "seed", "pairs"},
                    allowed={"world", "robot_radius", "seed", "pairs", "sequence"})
    if root["world"] != world.name:
        raise TargetError(f"{path}: world: the targets are for '{root['world']}', not '{world.name}'")
    file_radius = _number(root["robot_radius"], path, "robot_radius")
    radius = file_radius if robot_radius is None else robot_radius
    grid = FreeSpaceGrid(world, radius)
    if not isinstance(root["pairs"], list):
        raise TargetError(f"{path}: pairs: expected a list, got {type(root['pairs']).__name__}")
    pairs = []
    for i, item in enumerate(root["pairs"]):
        key = f"pairs[{i}]"
        entry = _mapping(item, path, key, required={"start", "goal"}, allowed={"start", "goal"})
        pair = TargetPair(_vector(entry["start"], 3, path, key + ".start"),
                          _vector(entry["goal"], 2, path, key + ".goal"))
        problem = _pair_problem(grid, pair)
        if problem is not None:
            raise TargetError(f"{path}: {key}: {problem}")
        pairs.append(pair)
    sequence = None
    if root.get("sequence") is not None:
        entry = _mapping(root["sequence"], path, "sequence", required={"start", "goals"}, allowed={"start", "goals"})
        start = _vector(entry["start"], 3, path, "sequence.start")
        if not isinstance(entry["goals"], list) or not entry["goals"]:
            raise TargetError(f"{path}: sequence.goals: expected a non-empty list of [x, y]")
        goals = tuple(_vector(g, 2, path, f"sequence.goals[{k}]") for k, g in enumerate(entry["goals"]))
        for k, goal in enumerate(goals):
            # Each goal is driven to from the previous one; all lie in the start's free region.
            problem = _pair_problem(grid, TargetPair(start, goal))
            if problem is not None:
                raise TargetError(f"{path}: sequence.goals[{k}]: {problem}")
        sequence = TargetSequence(start, goals)
    seed = root["seed"]
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise TargetError(f"{path}: seed: expected an integer, got {seed!r}")
    return TargetList(world.name, radius, seed, tuple(pairs), sequence)


def user_targets_dir() -> Path:
    """Where target lists of worlds that ship none are stored: $ROS_HOME/rl_slam/targets (ROS_HOME: ~/.ros)."""
    return Path(os.environ.get("ROS_HOME", Path.home() / ".ros")) / "rl_slam" / "targets"


def targets_for(world: World, robot: RobotModel, path: Optional[Union[str, Path]] = None) -> TargetList:
    """The evaluation targets of `world`, checked for `robot`: loaded from `path`, else the world's own list
    (<world name>.yaml: shipped in worlds/targets/, else in user_targets_dir()) where `robot` is no larger than the
    robot it was drawn for (the shipped lists: the ROSbot), else the robot's own list (<world name>.<robot
    name>.yaml, shipped or stored). Where the file to use does not exist yet, 100 pairs and a 5-goal sequence are
    drawn for `robot` with DEFAULT_SEED and written there (user_targets_dir() by default), so that every later
    evaluation uses the same ones."""
    if path is None:
        name = f"{world.name}.yaml"
        world_list = _stored_target_file(name)
        if world_list is not None:
            targets = load_targets(world_list, world)  # checked for the radius it was drawn for
            if targets.robot_radius >= robot.radius:
                return targets
            name = f"{world.name}.{robot.name}.yaml"
        path = _stored_target_file(name) or user_targets_dir() / name
    path = Path(path)
    if path.exists():
        return load_targets(path, world, robot.radius)
    targets = draw_targets(world, robot.radius, seed=DEFAULT_SEED)
    targets = replace(targets, sequence=target_sequence(world, robot.radius, seed=DEFAULT_SEED))
    save_targets(path, targets)
    return targets


def _stored_target_file(name: str) -> Optional[Path]:
    """The shipped target file of this name, else the one in user_targets_dir(), else None."""
    for directory in (TARGETS_DIR, user_targets_dir()):
        if (directory / name).is_file():
            return directory / name
    return None


def _pair_problem(grid: FreeSpaceGrid, pair: TargetPair) -> Optional[str]:
    """Why the pair cannot be driven by a robot of the grid's radius, or None if it can."""
    for what, xy in (("start", pair.start[:2]), ("goal", pair.goal)):
        problem = grid.standing_problem(what, xy)
        if problem is not None:
            return problem
    if not math.isfinite(pair.start[2]):
        return f"start yaw must be finite, got {pair.start[2]}"
    if grid.component(pair.start[:2]) != grid.component(pair.goal):
        return f"goal ({pair.goal[0]:.3f}, {pair.goal[1]:.3f}) cannot be reached from the start without a collision"
    return None


def _round_pose(pose: Sequence[float]) -> Pose2D:
    return (round(float(pose[0]), _DECIMALS), round(float(pose[1]), _DECIMALS), round(float(pose[2]), _DECIMALS))


def _round_point(point: Sequence[float]) -> Tuple[float, float]:
    return (round(float(point[0]), _DECIMALS), round(float(point[1]), _DECIMALS))


def _flow(values: Sequence[float]) -> str:
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"


def _mapping(value: Any, path: Path, key: str, required: set, allowed: set) -> Dict[str, Any]:
    where = f"{path}: {key + ': ' if key else ''}"
    if not isinstance(value, dict):
        raise TargetError(f"{where}expected a mapping, got {type(value).__name__}")
    unknown = sorted(set(value) - allowed)
    if unknown:
        raise TargetError(f"{where}unknown field '{unknown[0]}' (allowed: {', '.join(sorted(allowed))})")
    missing = sorted(required - set(value))
    if missing:
        raise TargetError(f"{where}missing required field '{missing[0]}'")
    return value


def _number(value: Any, path: Path, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TargetError(f"{path}: {key}: expected a number, got {value!r}")
    return float(value)


def _vector(value: Any, length: int, path: Path, key: str) -> Tuple[float, ...]:
    if not isinstance(value, list) or len(value) != length:
        raise TargetError(f"{path}: {key}: expected a list of {length} numbers, got {value!r}")
    return tuple(_number(v, path, key) for v in value)
