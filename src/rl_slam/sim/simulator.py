"""The simulator core: a kinematic robot in a PyBullet world, with lidars and drifting wheel odometry.

The base is kinematic (velocity commands with acceleration limits, integrated exactly along arcs) and collides
with the world through PyBullet's collision queries; a rigid-body step with 24 substeps costs ten times more
and adds nothing a planar navigation policy can use.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .bullet import DirectClient, pybullet
from .lidar import AGENT_LIDAR, MAPPER_LIDAR, Lidar, LidarParams
from .odometry import OdometryNoise, Pose2D, WheelOdometry, wrap_angle
from .robot import RobotModel
from .world import World

DEFAULT_LIDARS: Mapping[str, LidarParams] = {"agent": AGENT_LIDAR, "mapper": MAPPER_LIDAR}


@dataclass(frozen=True)
class StepResult:
    collided: bool
    """True if the robot touched an obstacle during the step; it then stops at its last free pose."""
    velocity: Tuple[float, float]
    """(v, w) the base executed at the end of the step, after limits."""


class Simulator:
    """One robot in one world. Time (s) only moves forward, by `control_period` per step(), also across resets."""

    # Longest distance (m) the footprint moves between two collision checks: thinner than any wall.
    _MAX_SUBSTEP_DISTANCE = 0.02
    _MAX_SUBSTEP_ROTATION = 0.1

    def __init__(self, world: World, robot: RobotModel, lidars: Mapping[str, LidarParams] = DEFAULT_LIDARS,
                 odometry_noise: OdometryNoise = OdometryNoise(), control_period: float = 0.1, seed: int = 0) -> None:
        if control_period <= 0.0:
            raise ValueError(f"control_period must be > 0, got {control_period}")
        self.robot = robot
        self.control_period = control_period
        # Integer nanoseconds, so that every step advances stamps by exactly the same amount.
        self._period_ns = int(round(control_period * 1e9))
        self.time_ns = 0
        self._rng = np.random.default_rng(seed)
        self._client = DirectClient()
        self._client.setPhysicsEngineParameter(deterministicOverlappingPairs=1)
        body_shape = self._client.createCollisionShape(
            pybullet.GEOM_BOX, halfExtents=[robot.length / 2.0, robot.width / 2.0, robot.height / 2.0])
        self._robot_body = self._client.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=body_shape,
                                                        basePosition=[0.0, 0.0, robot.height / 2.0])
        self._world_body: Optional[int] = None
        self.world = world
        self._build_world(world)
        mount = robot.laser_offset[:2]
        self.lidars: Dict[str, Lidar] = {
            name: Lidar(self._client, params, mount, (robot.length, robot.width), self._rng)
            for name, params in lidars.items()}
        self.odometry = WheelOdometry(odometry_noise, self._rng)
        self.pose: Pose2D = (0.0, 0.0, 0.0)
        self.velocity = (0.0, 0.0)

    @property
    def time(self) -> float:
        """Simulated time (s) since construction."""
        return self.time_ns * 1e-9

    def reseed(self, seed: int) -> None:
        """Restarts the noise of every lidar and of the odometry (they share this generator)."""
        self._rng.bit_generator.state = np.random.default_rng(seed).bit_generator.state

    def close(self) -> None:
        self._client.disconnect()

    def load_world(self, world: World) -> None:
        self._build_world(world)
        self.world = world

    def in_collision(self, pose: Pose2D) -> bool:
        """True if the footprint at `pose` touches a wall or an obstacle, or lies outside the room."""
        if not self.world.contains(pose[:2]) or self.world.signed_distance(np.asarray(pose[:2]))[0] < 0.0:
            return True  # the mesh only has surfaces: a body deep inside one touches none of them
        return self._touches_world(pose)

    def _touches_world(self, pose: Pose2D) -> bool:
        self._place_body(pose)
        return bool(self._client.getClosestPoints(self._robot_body, self._world_body, distance=0.0))

    def teleport(self, pose: Pose2D) -> None:
        """Puts the robot at rest at `pose` (a new episode); odometry restarts from the true pose.

        A teleport takes one control period of simulated time, so that every stamp stays strictly increasing
        (tf buffers and the mapper reject repeated or backward stamps)."""
        if self.in_collision(pose):
            self._place_body(self.pose)
            raise ValueError(f"pose ({pose[0]:.3f}, {pose[1]:.3f}, {pose[2]:.3f}) is in collision")
        self.pose = (float(pose[0]), float(pose[1]), wrap_angle(float(pose[2])))
        self._place_body(self.pose)
        self.velocity = (0.0, 0.0)
        self.odometry.reset(self.pose)
        self.time_ns += self._period_ns

    def step(self, linear: float, angular: float) -> StepResult:
        """Executes the command (v m/s, w rad/s) for one control period."""
        if not (math.isfinite(linear) and math.isfinite(angular)):
            raise ValueError(f"velocity command must be finite, got ({linear}, {angular})")
        r, dt = self.robot, self.control_period
        target_v = float(np.clip(linear, -r.max_linear_speed, r.max_linear_speed))
        target_w = float(np.clip(angular, -r.max_angular_speed, r.max_angular_speed))
        v = _approach(self.velocity[0], target_v, r.max_linear_accel * dt)
        w = _approach(self.velocity[1], target_w, r.max_angular_accel * dt)
        substeps = max(1, math.ceil(max(abs(v) * dt / self._MAX_SUBSTEP_DISTANCE,
                                        abs(w) * dt / self._MAX_SUBSTEP_ROTATION)))
        start = self.pose
        collided = False
        for _ in range(substeps):
            candidate = _integrate(self.pose, v, w, dt / substeps)
            # Substeps are shorter than any wall is thick, so the body touches a surface before it can be inside.
            if self._touches_world(candidate):
                collided = True
                break
            self.pose = candidate
        self._place_body(self.pose)
        self.velocity = (0.0, 0.0) if collided else (v, w)
        self.odometry.update(start, self.pose)
        self.time_ns += self._period_ns
        return StepResult(collided=collided, velocity=self.velocity)

    def scan(self, lidar: str) -> np.ndarray:
        """Ranges of the named lidar at the current pose (REP 117: +inf no return, -inf too close)."""
        return self.lidars[lidar].scan(self.pose, self.robot.laser_offset[2])

    def _place_body(self, pose: Pose2D) -> None:
        self._client.resetBasePositionAndOrientation(
            self._robot_body, [pose[0], pose[1], self.robot.height / 2.0],
            self._client.getQuaternionFromEuler([0.0, 0.0, pose[2]]))

    def _build_world(self, world: World) -> None:
        """The whole world as one static triangle mesh: PyBullet casts rays against triangles about 3x faster
        than against boxes, and a collision check stays a single query."""
        if self._world_body is not None:
            self._client.removeBody(self._world_body)
        vertices, indices = world_mesh(world)
        shape = self._client.createCollisionShape(pybullet.GEOM_MESH, vertices=vertices, indices=indices)
        self._world_body = self._client.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=shape)


def world_mesh(world: World, cylinder_sides: int = 48) -> Tuple[List[List[float]], List[int]]:
    """Closed prisms for every wall, box and cylinder. Cylinders become polygons whose sides touch the circle
    (at most 0.2 % of the radius outside it), so the mesh never lets the robot closer than the true shape."""
    vertices: List[List[float]] = []
    indices: List[int] = []

    def add_prism(outline: Sequence[Tuple[float, float]]) -> None:
        base, n = len(vertices), len(outline)
        for z in (0.0, world.height):
            vertices.extend([x, y, z] for x, y in outline)
        for k in range(n):
            k2 = (k + 1) % n
            indices.extend([base + k, base + k2, base + n + k2, base + k, base + n + k2, base + n + k])
        for k in range(1, n - 1):
            indices.extend([base + n, base + n + k, base + n + k + 1, base, base + k + 1, base + k])

    for box in world.all_boxes():
        c, s = math.cos(box.yaw), math.sin(box.yaw)
        hx, hy = box.size[0] / 2.0, box.size[1] / 2.0
        add_prism([(box.center[0] + c * px - s * py, box.center[1] + s * px + c * py)
                   for px, py in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy))])
    vertex_radius_scale = 1.0 / math.cos(math.pi / cylinder_sides)
    for cylinder in world.cylinders:
        r = cylinder.radius * vertex_radius_scale
        add_prism([(cylinder.center[0] + r * math.cos(a), cylinder.center[1] + r * math.sin(a))
                   for a in np.linspace(0.0, 2.0 * math.pi, cylinder_sides, endpoint=False)])
    return vertices, indices


def _approach(current: float, target: float, max_change: float) -> float:
    return current + float(np.clip(target - current, -max_change, max_change))


def _integrate(pose: Pose2D, v: float, w: float, dt: float) -> Pose2D:
    """Exact unicycle motion along an arc."""
    x, y, theta = pose
    if abs(w) < 1e-9:
        return (x + v * dt * math.cos(theta), y + v * dt * math.sin(theta), theta)
    new_theta = theta + w * dt
    radius = v / w
    return (x + radius * (math.sin(new_theta) - math.sin(theta)),
            y - radius * (math.cos(new_theta) - math.cos(theta)), wrap_angle(new_theta))
