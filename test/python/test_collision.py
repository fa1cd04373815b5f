import math
import subprocess
import sys

import numpy as np
import pytest

from rl_slam.sim.robot import JACKAL, ROSBOT
from rl_slam.sim.simulator import Simulator
from rl_slam.sim.world import parse_world


def footprint_clearance(world, robot, pose):
    """Smallest signed distance of the footprint's outline (sampled densely) to the world."""
    hx, hy = robot.length / 2, robot.width / 2
    t = np.linspace(-1, 1, 41)
    outline = np.concatenate([np.stack([hx * t, np.full_like(t, hy)], 1), np.stack([hx * t, np.full_like(t, -hy)], 1),
                              np.stack([np.full_like(t, hx), hy * t], 1), np.stack([np.full_like(t, -hx), hy * t], 1)])
    c, s = math.cos(pose[2]), math.sin(pose[2])
    points = np.stack([pose[0] + c * outline[:, 0] - s * outline[:, 1], pose[1] + s * outline[:, 0] + c * outline[:, 1]],
                      1)
    return world.signed_distance(points).min()


def test_driving_into_a_wall_collides_and_stops_short_of_it(box_room, make_sim):
    sim = make_sim(box_room)
    sim.teleport((0.0, -1.0, -math.pi / 2))  # the wall at y = -1.5 is 0.5 m behind the footprint's centre
    for step in range(200):
        result = sim.step(0.25, 0.0)
        if result.collided:
            break
    assert result.collided
    assert result.velocity == (0.0, 0.0)
    clearance = footprint_clearance(box_room, ROSBOT, sim.pose)
    assert 0.0 <= clearance < 0.021  # stopped within one collision substep of the wall
    assert sim.pose[1] == pytest.approx(-1.5 + ROSBOT.length / 2, abs=0.021)


def test_fast_robot_does_not_tunnel_through_a_thin_wall(make_sim):
    world = parse_world({"size": [6, 3], "walls": [{"start": [0.5, -1.5], "end": [0.5, 1.5], "thickness": 0.02}]},
                        "thin")
    sim = make_sim(world, JACKAL)
    sim.teleport((-1.0, 0.0, 0.0))
    collided = False
    for _ in range(30):
        collided = sim.step(JACKAL.max_linear_speed, 0.0).collided or collided
    assert collided
    assert sim.pose[0] < 0.5 - JACKAL.length / 2 + 1e-3


def test_rotating_in_place_next_to_an_obstacle_collides_with_the_corners(make_sim):
    world = parse_world({"size": [4, 3], "boxes": [{"center": [0.0, 0.2], "size": [1.0, 0.1]}]}, "bar")
    sim = make_sim(world, JACKAL)
    sim.teleport((0.0, -0.1, 0.0))  # long side parallel to the bar, 0.035 m of clearance
    collided = any(sim.step(0.0, 1.0).collided for _ in range(20))
    assert collided
    assert footprint_clearance(world, JACKAL, sim.pose) >= 0.0


@pytest.mark.parametrize("pose, expected", [
    ((0.0, 0.0, 0.0), False),
    ((0.75, 0.0, 0.0), True),  # overlaps the box's face
    ((1.0, 0.0, 0.3), True),  # entirely inside the box
    ((-1.0, 0.8, 0.0), True),  # inside the cylinder
    ((1.95, 0.0, 0.0), True),  # through the east wall
    ((5.0, 0.0, 0.0), True),  # outside the room
])
def test_in_collision(box_room, make_sim, pose, expected):
    assert make_sim(box_room).in_collision(pose) is expected


def test_teleport_into_an_obstacle_is_refused_and_keeps_the_pose(box_room, make_sim):
    sim = make_sim(box_room)
    sim.teleport((0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="in collision"):
        sim.teleport((1.0, 0.0, 0.0))
    assert sim.pose == (0.0, 0.0, 0.0)


def test_velocity_limits_and_acceleration(make_sim):
    sim = make_sim(parse_world({"size": [20, 20]}, "open"))
    sim.teleport((0.0, 0.0, 0.0))
    first = sim.step(5.0, 0.0)
    assert first.velocity[0] == pytest.approx(ROSBOT.max_linear_accel * 0.1)
    for _ in range(20):
        last = sim.step(5.0, -50.0)
    assert last.velocity[0] == pytest.approx(ROSBOT.max_linear_speed)
    assert last.velocity[1] == pytest.approx(-ROSBOT.max_angular_speed)
    with pytest.raises(ValueError, match="finite"):
        sim.step(float("nan"), 0.0)


def test_simulated_time_only_moves_forward(box_room, make_sim):
    sim = make_sim(box_room, control_period=0.1)
    stamps = [sim.time_ns]
    sim.teleport((0.0, 0.0, 0.0))
    stamps.append(sim.time_ns)
    for _ in range(3):
        sim.step(0.1, 0.0)
        stamps.append(sim.time_ns)
    sim.teleport((-1.5, 0.0, 1.0))
    stamps.append(sim.time_ns)
    assert np.diff(stamps).tolist() == [100_000_000] * 5


def test_importing_the_simulator_prints_nothing_and_leaves_stderr_working():
    """pybullet prints its build time to stderr when imported, into every node's and command's output."""
    script = "import sys, rl_slam.sim.simulator; sys.stderr.write('then this')"
    imported = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert (imported.returncode, imported.stdout, imported.stderr) == (0, "", "then this")


def test_simulators_connect_and_close_without_printing(box_room, capfd):
    """pybullet prints "argv[0]=" at a connection given an options string, into every node's and command's output."""
    capfd.readouterr()
    for _ in range(2):
        Simulator(box_room, ROSBOT).close()
    assert capfd.readouterr().out == ""
