"""Navigation episodes on top of the simulator: starts, goals, and the outcome of every step."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Optional, Sequence, Tuple

from .episodes import Episode, EpisodeError, EpisodeSampler, FreeSpaceGrid
from .odometry import Pose2D
from .outcome import Outcome
from .simulator import Simulator
from .world import World


@dataclass(frozen=True)
class EpisodeParams:
    goal_tolerance: float = 0.2
    """d_min (m): the goal is reached when the robot's centre is this close to it; 0: episodes do not end at their
    goal (a robot driven by a planner that decides for itself when it has arrived)."""
    min_goal_distance: float = 1.0
    """Straight-line distance (m) a sampled goal keeps from the start."""
    max_steps: int = 1000
    """Steps after which an episode times out (the paper: 1000 in training, 300 in evaluation); 0: never."""

    def __post_init__(self) -> None:
        if self.goal_tolerance < 0.0 or self.max_steps < 0:
            raise ValueError(f"goal_tolerance and max_steps must be >= 0, got {self.goal_tolerance} and "
                             f"{self.max_steps}")


@dataclass(frozen=True)
class StepOutcome:
    outcome: Outcome
    step: int
    goal_distance: float
    """Ground-truth distance (m) from the robot's centre to the goal after the step."""


class NavigationSim:
    """A Simulator running episodes: reset() places robot and goal, step() executes one command."""

    def __init__(self, simulator: Simulator, params: EpisodeParams = EpisodeParams(), seed: int = 0) -> None:
        self.simulator = simulator
        self.params = params
        self.grid = FreeSpaceGrid(simulator.world, simulator.robot.radius)
        self.sampler = EpisodeSampler(self.grid, params.min_goal_distance, seed)
        self.episode: Optional[Episode] = None
        self.steps = 0
        self.outcome = Outcome.RUNNING
        self._episodes_started = 0

    @property
    def world(self) -> World:
        return self.simulator.world

    def load_world(self, world: World) -> None:
        """Switches worlds; the next reset() samples in the new one."""
        grid = FreeSpaceGrid(world, self.simulator.robot.radius)
        self.simulator.load_world(world)
        self.grid = grid
        self.sampler.grid = grid
        self.episode = None

    def reset(self, seed: Optional[int] = None, start: Optional[Pose2D] = None,
              goal: Optional[Sequence[float]] = None) -> Episode:
        """Starts a new episode. `seed` restarts the episode sequence and the sensor noise; a given start or goal
        replaces the sampled one and is checked: inside the room, clear of obstacles by the robot's size, goal
        reachable from start. Raises EpisodeError (and keeps the current episode) if they cannot be used."""
        if seed is not None:
            self.sampler.seed(seed)
            self.simulator.reseed(seed)
        sampled_start, sampled_goal = self.sampler.sample()
        start = sampled_start if start is None else tuple(float(v) for v in start)
        goal_xy = sampled_goal if goal is None else (float(goal[0]), float(goal[1]))
        self._check_point("start", start[:2])
        self._check_point("goal", goal_xy)
        if self.simulator.in_collision(start):
            raise EpisodeError(f"start ({start[0]:.2f}, {start[1]:.2f}, {start[2]:.2f}) puts the robot in collision")
        if self.grid.component(start[:2]) != self.grid.component(goal_xy):
            raise EpisodeError(f"goal ({goal_xy[0]:.2f}, {goal_xy[1]:.2f}) cannot be reached from the start "
                               f"({start[0]:.2f}, {start[1]:.2f}) without a collision")
        self.simulator.teleport(start)
        self.episode = Episode(self._episodes_started, start, goal_xy)
        self._episodes_started += 1
        self.steps = 0
        self.outcome = Outcome.RUNNING
        return self.episode

    def set_goal(self, goal: Sequence[float]) -> Episode:
        """Gives the running episode a new goal where the robot stands, for goals visited in sequence without a
        reset; the step count starts again, as for a new episode. Raises EpisodeError (and keeps the current goal)
        for a goal the robot cannot stand at or reach from where it is."""
        if self.episode is None:
            raise RuntimeError("set_goal() before reset()")
        goal_xy = (float(goal[0]), float(goal[1]))
        self._check_point("goal", goal_xy)
        x, y, _ = self.simulator.pose
        # A robot closer to an obstacle than the grid's margin stands in no free cell; having driven there without
        # a collision, it is still in the region it started in.
        region = self.grid.component((x, y)) or self.grid.component(self.episode.start[:2])
        if self.grid.component(goal_xy) != region:
            raise EpisodeError(f"goal ({goal_xy[0]:.2f}, {goal_xy[1]:.2f}) cannot be reached from the robot's "
                               f"position ({x:.2f}, {y:.2f}) without a collision")
        self.episode = replace(self.episode, goal=goal_xy)
        self.steps = 0
        self.outcome = Outcome.RUNNING
        return self.episode

    def step(self, linear: float, angular: float) -> StepOutcome:
        if self.episode is None:
            raise RuntimeError("step() before reset()")
        result = self.simulator.step(linear, angular)
        self.steps += 1
        distance = self.goal_distance()
        if result.collided:
            self.outcome = Outcome.COLLIDED
        elif self.params.goal_tolerance > 0.0 and distance <= self.params.goal_tolerance:
            self.outcome = Outcome.REACHED
        elif 0 < self.params.max_steps <= self.steps:
            self.outcome = Outcome.TIMED_OUT
        else:
            self.outcome = Outcome.RUNNING
        return StepOutcome(self.outcome, self.steps, distance)

    def goal_distance(self) -> float:
        assert self.episode is not None
        pose = self.simulator.pose
        return math.hypot(self.episode.goal[0] - pose[0], self.episode.goal[1] - pose[1])

    def goal_in_robot_frame(self) -> Tuple[float, float]:
        """(distance m, bearing rad) of the goal from the true pose: the paper's polar goal input."""
        assert self.episode is not None
        x, y, yaw = self.simulator.pose
        dx, dy = self.episode.goal[0] - x, self.episode.goal[1] - y
        bearing = math.atan2(dy, dx) - yaw
        return math.hypot(dx, dy), math.atan2(math.sin(bearing), math.cos(bearing))

    def _check_point(self, what: str, xy: Sequence[float]) -> None:
        problem = self.grid.standing_problem(what, xy)
        if problem is not None:
            raise EpisodeError(problem)
