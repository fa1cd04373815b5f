"""The move_base-like baseline with the map known: A* global planner, DWA local planner, rotate-and-replan recovery.

The global planner searches the world's occupancy grid inflated by the robot radius (FreeSpaceGrid: cells whose
centre clears every obstacle by the radius plus half a cell diagonal) with costmap_2d's inflation cost, so that
paths keep off obstacles where the room allows, and prunes the cell path to a few waypoints. The local planner is
DWA (Fox, Burgard and Thrun 1997) as ROS's dwa_local_planner: it samples (v, w) in the window the accelerations
reach in one control period, rolls each out at constant velocity, drops rollouts that hit an obstacle and scores the
rest as path_distance_bias * path distance + goal_distance_bias * goal distance + occdist_scale * obstacle cost.

The baseline uses the robot's true pose from the simulator; move_base would get it from a localiser (amcl) on the
known map, which in these small rooms tracks the pose to a few centimetres.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np

from rl_slam.sim.episodes import FreeSpaceGrid
from rl_slam.sim.odometry import Pose2D, wrap_angle
from rl_slam.sim.robot import RobotModel
from rl_slam.sim.world import World


class PlanningError(ValueError):
    """A start or goal the baseline cannot plan for; the message says why."""


@dataclass(frozen=True)
class PlannerParams:
    """Every setting of the baseline; ROS names in brackets where the parameter has a move_base counterpart."""

    grid_resolution: float = 0.05
    """Cell size (m) of the global planner's grid and of the goal-distance map."""
    inflation_radius: float = 0.55
    """Distance (m) from an obstacle's surface within which cells carry an inflation cost [inflation_radius]."""
    cost_scaling_factor: float = 10.0
    """Decay (1/m) of the inflation cost exp(-factor * (distance - robot radius)) [cost_scaling_factor]."""
    global_inflation_weight: float = 5.0
    """Global step cost = step length (m) x (1 + weight x inflation cost): how far a path detours for clearance."""
    max_linear_speed: float = 0.25
    """Forward speed cap (m/s): NavEnv's action scale [max_vel_x]. The baseline never reverses, as NavEnv's agent."""
    max_angular_speed: float = 1.0
    """|w| cap (rad/s): NavEnv's action scale [max_vel_theta]."""
    linear_samples: int = 7
    """Linear velocities sampled across the dynamic window [vx_samples]."""
    angular_samples: int = 21
    """Angular velocities sampled across the dynamic window [vth_samples]."""
    sim_time: float = 1.7
    """Horizon (s) of each constant-velocity rollout [sim_time]."""
    sim_step: float = 0.05
    """Time (s) between the rollout poses checked for collision (1.25 cm at 0.25 m/s) [sim_granularity]."""
    path_distance_bias: float = 0.6
    """Weight (1/m) of the distance from the rollout's end and from its forward point to the global path
    [path_distance_bias]."""
    goal_distance_bias: float = 1.0
    """Weight (1/m) of the rollout end's cost-to-go to the goal (m, inflation-weighted as the global plan)
    [goal_distance_bias]."""
    occdist_scale: float = 0.6
    """Weight of the largest inflation cost (0-1) along the rollout [occdist_scale]."""
    forward_point_distance: float = 0.325
    """Distance (m) ahead of the rollout's end of the point that scores the heading [forward_point_distance]."""
    collision_margin: float = 0.01
    """Clearance (m) the robot's circumscribed circle keeps from obstacles along every accepted rollout; covers the
    interpolation error of the clearance map."""
    clearance_resolution: float = 0.01
    """Cell size (m) of the precomputed clearance map the rollouts are checked against."""
    stuck_steps: int = 50
    """Control periods without stuck_progress towards the goal after which recovery starts; longer than the half
    turn in place (3.2 s at 1 rad/s) a start facing away from the path needs [oscillation_timeout]."""
    stuck_progress: float = 0.05
    """Decrease of the cost-to-go (m) that counts as progress [oscillation_distance]."""
    recovery_heading_tolerance: float = 0.2
    """Recovery rotates in place until the robot faces the path ahead to within this angle (rad)."""
    recovery_max_steps: int = 40
    """Longest recovery rotation (control periods) before replanning anyway."""


class GridField:
    """Values on the cell centres of a grid over the room, interpolated bilinearly and clamped at the room's edges;
    inf where one of the four surrounding cells is inf."""

    def __init__(self, world: World, resolution: float, values: np.ndarray) -> None:
        xs, ys = world.grid_centers(resolution)
        if values.shape != (len(ys), len(xs)):
            raise ValueError(f"values must have the grid's shape {(len(ys), len(xs))}, got {values.shape}")
        self.origin = (float(xs[0]), float(ys[0]))
        self.resolution = resolution
        self.values = values

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """The field at each point of a (..., 2) array (m)."""
        points = np.asarray(points, dtype=float)
        rows, cols = self.values.shape
        fx = np.clip((points[..., 0] - self.origin[0]) / self.resolution, 0.0, cols - 1.0)
        fy = np.clip((points[..., 1] - self.origin[1]) / self.resolution, 0.0, rows - 1.0)
        c0 = np.minimum(fx.astype(int), cols - 2)
        r0 = np.minimum(fy.astype(int), rows - 2)
        tx, ty = fx - c0, fy - r0
        v = self.values
        with np.errstate(invalid="ignore"):  # 0 x inf where a point lies on a finite neighbour's centre line
            result = ((1 - ty) * ((1 - tx) * v[r0, c0] + tx * v[r0, c0 + 1])
                      + ty * ((1 - tx) * v[r0 + 1, c0] + tx * v[r0 + 1, c0 + 1]))
        return np.where(np.isnan(result), np.inf, result)


def clearance_field(world: World, resolution: float) -> GridField:
    """world.signed_distance (m) precomputed on a fine grid, so that checking a rollout costs a lookup instead of a
    distance to every obstacle. Points outside the room read the edge cells, whose clearance (half a cell) is far
    below any robot radius, so rollouts leaving the room are rejected."""
    xs, ys = world.grid_centers(resolution)
    gx, gy = np.meshgrid(xs, ys)
    return GridField(world, resolution,
                     world.signed_distance(np.stack([gx.ravel(), gy.ravel()], axis=1)).reshape(gx.shape))


class GlobalPlanner:
    """A* over the free cells of a FreeSpaceGrid with costmap_2d's inflation cost; plans are pruned to waypoints."""

    def __init__(self, world: World, robot_radius: float, params: PlannerParams = PlannerParams(),
                 clearance: Optional[GridField] = None) -> None:
        self.world = world
        self.robot_radius = robot_radius
        self.params = params
        self.grid = FreeSpaceGrid(world, robot_radius, params.grid_resolution)
        self.clearance = clearance if clearance is not None else clearance_field(world, params.clearance_resolution)
        self._cell_clearance = clearance_field(world, params.grid_resolution).values
        self._step_factor = 1.0 + params.global_inflation_weight * inflation_cost(
            self._cell_clearance, robot_radius, params)

    def plan(self, start: Sequence[float], goal: Sequence[float]) -> np.ndarray:
        """(N, 2) waypoints (m) from start to goal, both included. Raises PlanningError for a goal outside the
        room, inside an obstacle, too close to one for the robot, or not reachable, and for a start outside the
        room or overlapping an obstacle. A start between the robot radius and the grid's margin (a robot pushed
        close to an obstacle) starts from the nearest free cell that leads to the goal."""
        goal = self._check(goal, "goal")
        start_xy = (float(start[0]), float(start[1]))
        if not self.world.contains(start_xy):
            raise PlanningError(f"start ({start_xy[0]:.2f}, {start_xy[1]:.2f}) lies outside the room")
        if float(self.world.signed_distance(start_xy)[0]) < self.robot_radius:
            raise PlanningError(f"start ({start_xy[0]:.2f}, {start_xy[1]:.2f}) puts the robot's circle into an "
                                f"obstacle")
        source = self.grid.cell(start_xy)
        if self.grid.component(start_xy) == 0:
            source = self._nearest_free_cell(start_xy)
        if self.grid.labels[source] != self.grid.component(goal):
            raise PlanningError(f"goal ({goal[0]:.2f}, {goal[1]:.2f}) cannot be reached from "
                                f"({start_xy[0]:.2f}, {start_xy[1]:.2f}) without a collision")
        cells = _astar(self.grid.free, self._step_factor, source, self.grid.cell(goal))
        assert cells is not None, "A* failed between cells of one connected component"
        points = np.array([start_xy] + [self.grid.cell_center(c) for c in cells] + [goal])
        return self._prune(points)

    def goal_distance_map(self, goal: Sequence[float]) -> GridField:
        """Cost-to-go (m, inflation-weighted as the plan's steps) from every cell to the goal through free cells:
        dwa_local_planner's goal map, without dead ends. Weighted as the global plan, so that the path and the goal
        map never pull the robot different ways around an obstacle. Cells the robot's centre can occupy although
        they lie within the grid's margin continue from the free cells they border; the rest read inf."""
        goal = self._check(goal, "goal")
        reachable = self._cell_clearance > self.robot_radius - self.grid.resolution * math.sqrt(2.0) / 2.0
        target = self.grid.cell(goal)
        distance = np.full(self.grid.free.shape, np.inf)
        distance[target] = math.dist(goal, self.grid.cell_center(target))
        _wavefront(self.grid.free, reachable, self._step_factor * self.grid.resolution, distance, target)
        return GridField(self.world, self.grid.resolution, distance)

    def _check(self, point: Sequence[float], what: str) -> Tuple[float, float]:
        xy = (float(point[0]), float(point[1]))
        problem = self.grid.standing_problem(what, xy)
        if problem is not None:
            raise PlanningError(problem)
        return xy

    def _nearest_free_cell(self, xy: Tuple[float, float]) -> Tuple[int, int]:
        rows, cols = np.nonzero(self.grid.free)
        centres = np.array([self.grid.cell_center((r, c)) for r, c in zip(rows, cols)])
        nearest = int(np.argmin(np.linalg.norm(centres - np.asarray(xy), axis=1)))
        return int(rows[nearest]), int(cols[nearest])

    def _prune(self, points: np.ndarray) -> np.ndarray:
        """String pulling: from each kept waypoint, the farthest later one whose straight segment clears the
        obstacles at least as far as the cell path it replaces (capped at the inflation radius), so that a
        shortcut never gives up the clearance the inflation cost bought."""
        step = self.grid.resolution / 2.0
        enough = self.params.inflation_radius
        segment_clearance = np.array([self.clearance(_samples(a, b, step)).min()
                                      for a, b in zip(points[:-1], points[1:])])
        kept = [0]
        while kept[-1] < len(points) - 1:
            i = kept[-1]
            j = i + 1
            while j + 1 < len(points):
                required = min(enough, segment_clearance[i:j + 1].min())
                if self.clearance(_samples(points[i], points[j + 1], step)).min() < required:
                    break
                j += 1
            kept.append(j)
        return points[kept]


class DwaLocalPlanner:
    """Scores constant-velocity rollouts over the dynamic window and returns the best command."""

    def __init__(self, robot: RobotModel, params: PlannerParams, clearance: GridField,
                 control_period: float) -> None:
        self.robot = robot
        self.params = params
        self.clearance = clearance
        self.control_period = control_period
        steps = int(round(params.sim_time / params.sim_step))
        self._times = params.sim_step * np.arange(1, steps + 1)

    def window(self, velocity: Sequence[float]) -> Tuple[np.ndarray, np.ndarray]:
        """Sampled (v m/s, w rad/s): all reachable within one control period under the acceleration limits."""
        p, dt = self.params, self.control_period
        v_reach, w_reach = self.robot.max_linear_accel * dt, self.robot.max_angular_accel * dt
        v_lo, v_hi = max(0.0, velocity[0] - v_reach), min(p.max_linear_speed, velocity[0] + v_reach)
        w_lo = max(-p.max_angular_speed, velocity[1] - w_reach)
        w_hi = min(p.max_angular_speed, velocity[1] + w_reach)
        v, w = np.meshgrid(np.linspace(v_lo, v_hi, p.linear_samples), np.linspace(w_lo, w_hi, p.angular_samples))
        return v.ravel(), w.ravel()

    def rollouts(self, pose: Pose2D, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        """(S, T, 3) poses of each (v, w) held for sim_time, exact along arcs, every sim_step."""
        t = self._times[None, :]
        v, w = v[:, None], w[:, None]
        theta = pose[2] + w * t
        turning = np.abs(w) > 1e-6
        safe_w = np.where(turning, w, 1.0)
        x = np.where(turning, v / safe_w * (np.sin(theta) - math.sin(pose[2])), v * t * math.cos(pose[2]))
        y = np.where(turning, -v / safe_w * (np.cos(theta) - math.cos(pose[2])), v * t * math.sin(pose[2]))
        return np.stack([pose[0] + x, pose[1] + y, np.broadcast_to(theta, x.shape)], axis=-1)

    def best_command(self, pose: Pose2D, velocity: Sequence[float], path: np.ndarray,
                     goal_map: GridField) -> Optional[Tuple[float, float]]:
        """The lowest-cost collision-free (v, w) towards the end of `path` (waypoints, m), or None when every
        rollout collides. As dwa_local_planner, the forward point is scored against the path extended beyond the
        goal (so that the nose may pass the goal while the centre reaches it), and not at all within
        forward_point_distance of the goal, where keeping the nose on anything destabilises the approach."""
        p = self.params
        v, w = self.window(velocity)
        poses = self.rollouts(pose, v, w)
        clearance = self.clearance(poses[..., :2]).min(axis=1) - self.robot.radius
        end = poses[:, -1, :2]
        cost = (p.path_distance_bias * _distance_to_polyline(end, path)
                + p.goal_distance_bias * goal_map(end)
                + p.occdist_scale * inflation_cost(clearance + self.robot.radius, self.robot.radius, p))
        goal = path[-1]
        to_goal = goal - np.asarray(pose[:2])
        goal_distance = float(np.linalg.norm(to_goal))
        if goal_distance > p.forward_point_distance:
            heading = np.stack([np.cos(poses[:, -1, 2]), np.sin(poses[:, -1, 2])], axis=1)
            front_path = np.vstack([path, goal + p.forward_point_distance * to_goal / goal_distance])
            cost += p.path_distance_bias * _distance_to_polyline(end + p.forward_point_distance * heading, front_path)
        cost[(clearance < p.collision_margin) | ~np.isfinite(cost)] = np.inf
        best = int(np.argmin(cost))
        if not math.isfinite(cost[best]):
            return None
        return float(v[best]), float(w[best])

    def turn_is_safe(self, pose: Pose2D, velocity: Sequence[float], w: float) -> bool:
        """True if braking as hard as allowed while turning at w keeps the collision margin: checked as the rollout
        of the next period's speed held for sim_time, which brakes later than the robot will."""
        v_next = max(0.0, velocity[0] - self.robot.max_linear_accel * self.control_period)
        poses = self.rollouts(pose, np.array([v_next]), np.array([w]))
        return bool(self.clearance(poses[..., :2]).min() - self.robot.radius >= self.params.collision_margin)


class BaselinePlanner:
    """move_base in one object: plan on reset(), then one DWA command per control period, with recovery
    (rotate in place to face the path, then replan) when the goal distance stops shrinking."""

    def __init__(self, world: World, robot: RobotModel, params: PlannerParams = PlannerParams(),
                 control_period: float = 0.1) -> None:
        self.world = world
        self.robot = robot
        self.params = params
        clearance = clearance_field(world, params.clearance_resolution)
        self.global_planner = GlobalPlanner(world, robot.radius, params, clearance)
        self.local_planner = DwaLocalPlanner(robot, params, clearance, control_period)
        self.path = np.zeros((0, 2))
        self.recoveries = 0
        self._goal: Tuple[float, float] = (0.0, 0.0)
        self._goal_map: Optional[GridField] = None
        self._best_goal_distance = math.inf
        self._steps_without_progress = 0
        self._recovery_steps_left = 0

    def reset(self, start: Sequence[float], goal: Sequence[float]) -> None:
        """Plans from start (x, y, ...) to goal (x, y); raises PlanningError if there is no plan."""
        self._goal = (float(goal[0]), float(goal[1]))
        self._goal_map = self.global_planner.goal_distance_map(self._goal)
        self.path = self.global_planner.plan(start, self._goal)
        self.recoveries = 0
        self._best_goal_distance = math.inf
        self._steps_without_progress = 0
        self._recovery_steps_left = 0

    def command(self, pose: Pose2D, velocity: Sequence[float]) -> Tuple[float, float]:
        """(v m/s, w rad/s) for the next control period, from the true pose and the executed velocity."""
        if self._recovery_steps_left > 0:
            return self._recover(pose, velocity)
        assert self._goal_map is not None, "command() before reset()"
        goal_distance = float(self._goal_map(np.asarray(pose[:2])))
        if goal_distance < self._best_goal_distance - self.params.stuck_progress:
            self._best_goal_distance = goal_distance
            self._steps_without_progress = 0
        else:
            self._steps_without_progress += 1
        if self._steps_without_progress >= self.params.stuck_steps:
            self.recoveries += 1
            self._recovery_steps_left = self.params.recovery_max_steps
            return self._recover(pose, velocity)
        command = self.local_planner.best_command(pose, velocity, self.path, self._goal_map)
        return (0.0, 0.0) if command is None else command

    def _recover(self, pose: Pose2D, velocity: Sequence[float]) -> Tuple[float, float]:
        """Rotates in place towards the path ahead; when aligned (or out of time), replans and hands back to DWA."""
        self._recovery_steps_left -= 1
        heading_error = wrap_angle(self._path_heading(pose) - pose[2])
        if abs(heading_error) > self.params.recovery_heading_tolerance and self._recovery_steps_left > 0:
            w = math.copysign(self.params.max_angular_speed, heading_error)
            return (0.0, w) if self.local_planner.turn_is_safe(pose, velocity, w) else (0.0, 0.0)
        self._recovery_steps_left = 0
        self._best_goal_distance = math.inf
        self._steps_without_progress = 0
        try:
            self.path = self.global_planner.plan(pose, self._goal)
        except PlanningError:
            pass  # the pose lies in the grid's margin beside another free region: keep following the current path
        return self.command(pose, velocity)

    def _path_heading(self, pose: Pose2D) -> float:
        """Direction (rad) from the robot to the point forward_point_distance beyond the nearest path point."""
        ahead = _point_along(self.path, np.asarray(pose[:2]), self.params.forward_point_distance)
        return math.atan2(ahead[1] - pose[1], ahead[0] - pose[0])


def inflation_cost(obstacle_distance: np.ndarray, robot_radius: float, params: PlannerParams) -> np.ndarray:
    """costmap_2d's inflation cost of a robot centre `obstacle_distance` (m) from the nearest obstacle, scaled to
    0-1: 1 where the robot's circle touches the obstacle, decaying with cost_scaling_factor, 0 beyond
    inflation_radius."""
    cost = np.exp(-params.cost_scaling_factor * np.maximum(obstacle_distance - robot_radius, 0.0))
    return np.where(obstacle_distance <= params.inflation_radius, cost, 0.0)


def _samples(a: np.ndarray, b: np.ndarray, step: float) -> np.ndarray:
    count = max(2, int(math.ceil(float(np.linalg.norm(b - a)) / step)) + 1)
    return np.linspace(a, b, count)


def _distance_to_polyline(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Distance (m) from each of (N, 2) points to the nearest segment of an (M, 2) polyline."""
    a, b = polyline[:-1], polyline[1:]
    ab = b - a
    length2 = np.maximum(np.sum(ab * ab, axis=1), 1e-12)
    rel = points[:, None, :] - a[None, :, :]
    t = np.clip(np.sum(rel * ab[None], axis=2) / length2, 0.0, 1.0)
    nearest = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(points[:, None, :] - nearest, axis=2).min(axis=1)


def _point_along(polyline: np.ndarray, point: np.ndarray, distance: float) -> np.ndarray:
    """The point `distance` (m) further along the polyline than the polyline point nearest to `point`."""
    dense = np.concatenate([_samples(a, b, 0.02)[:-1] for a, b in zip(polyline[:-1], polyline[1:])]
                           + [polyline[-1:]])
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    nearest = int(np.argmin(np.linalg.norm(dense - point, axis=1)))
    return dense[min(int(np.searchsorted(arc, arc[nearest] + distance)), len(dense) - 1)]


_NEIGHBOURS = [(dr, dc, math.hypot(dr, dc)) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]


def _astar(free: np.ndarray, step_factor: np.ndarray, source: Tuple[int, int],
           target: Tuple[int, int]) -> Optional[List[Tuple[int, int]]]:
    """Cheapest 8-connected cell path over free cells, a step costing its length (cells) x the entered cell's
    step_factor (>= 1, so the straight-line heuristic stays admissible); None if target is not reachable."""
    rows, cols = free.shape
    free_cells, factor = free.tolist(), step_factor.tolist()
    cost = {source: 0.0}
    parent = {source: source}
    frontier = [(0.0, 0.0, source)]
    while frontier:
        _, current_cost, current = heapq.heappop(frontier)
        if current == target:
            cells = [target]
            while cells[-1] != source:
                cells.append(parent[cells[-1]])
            return cells[::-1]
        if current_cost > cost[current]:
            continue
        for dr, dc, length in _NEIGHBOURS:
            r, c = current[0] + dr, current[1] + dc
            if not (0 <= r < rows and 0 <= c < cols and free_cells[r][c]):
                continue
            new_cost = current_cost + length * factor[r][c]
            if new_cost < cost.get((r, c), math.inf):
                cost[(r, c)] = new_cost
                parent[(r, c)] = current
                heapq.heappush(frontier, (new_cost + math.hypot(r - target[0], c - target[1]), new_cost, (r, c)))
    return None


def _wavefront(free: np.ndarray, reachable: np.ndarray, step_cost: np.ndarray, distance: np.ndarray,
               source: Tuple[int, int]) -> None:
    """Dijkstra from source over free cells, spreading on into reachable non-free cells but never back out of them
    (the robot leaves such a margin cell towards the free cells, it cannot cross between free regions through it).
    A step costs its length (cells) x step_cost of the cell the robot enters on its way to the source, as in
    _astar. Fills `distance` in place; its value at source is the start distance."""
    rows, cols = free.shape
    free_cells, reachable_cells, cell_cost = free.tolist(), reachable.tolist(), step_cost.tolist()
    best = distance.tolist()
    frontier = [(best[source[0]][source[1]], source)]
    while frontier:
        d, (r0, c0) = heapq.heappop(frontier)
        if d > best[r0][c0]:
            continue
        from_free, entered_cost = free_cells[r0][c0], cell_cost[r0][c0]
        for dr, dc, length in _NEIGHBOURS:
            r, c = r0 + dr, c0 + dc
            if not (0 <= r < rows and 0 <= c < cols):
                continue
            if not (reachable_cells[r][c] and (from_free or not free_cells[r][c])):
                continue
            new_distance = d + length * entered_cost
            if new_distance < best[r][c]:
                best[r][c] = new_distance
                heapq.heappush(frontier, (new_distance, (r, c)))
    distance[:] = best
