"""Driving a robot with a trained policy: a real scanner's scan in the policy's view, goals and commands, the
collision guard, and goals checked against a map."""

import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from rl_slam.deploy.collision_guard import CollisionGuard, GuardParams
from rl_slam.deploy.goal_check import GridMap
from rl_slam.deploy.navigator import NavigatorParams, PolicyNavigator
from rl_slam.deploy.scan_adapter import ScanAdapter, ScanGeometry
from rl_slam.eval.goal_execution import ABORTED, SUCCEEDED
from rl_slam.eval.targets import targets_for
from rl_slam.sim.lidar import AGENT_LIDAR, MAPPER_LIDAR, LidarParams, to_observation
from rl_slam.sim.odometry import PERFECT_ODOMETRY
from rl_slam.sim.robot import JACKAL, ROSBOT
from rl_slam.sim.world import load_world

MOUNT = ROSBOT.laser_offset[:2]
FOOTPRINT = (ROSBOT.length, ROSBOT.width)


def geometry_of(lidar: LidarParams) -> ScanGeometry:
    return ScanGeometry(lidar.angle_min, lidar.angle_increment, lidar.num_beams, lidar.min_range, lidar.max_range)


def adapter_for(lidar: LidarParams, laser_xy=MOUNT, rotation=np.eye(2), footprint=FOOTPRINT) -> ScanAdapter:
    return ScanAdapter(geometry_of(lidar), laser_xy, rotation, AGENT_LIDAR, MOUNT, footprint)


def test_the_policy_scanner_adapts_to_itself():
    rng = np.random.default_rng(0)
    ranges = rng.uniform(0.25, 1.9, AGENT_LIDAR.num_beams)
    ranges[[3, 17]], ranges[[5, 30]] = np.inf, -np.inf
    adapted = adapter_for(AGENT_LIDAR).adapt(ranges)
    np.testing.assert_allclose(to_observation(adapted, AGENT_LIDAR), to_observation(ranges, AGENT_LIDAR), atol=1e-6)
    assert np.isposinf(adapted[[3, 17]]).all()


def test_a_360_degree_scan_gives_what_the_simulated_policy_scanner_sees(make_sim):
    """The simulator's 360-beam scanner, adapted, against its 40-beam one at the same poses (no noise): the nearest
    return of a sector is never farther than the ray at the sector's centre (a wall seen obliquely within the
    sector's half-width: millimetres), and most beams agree within centimetres."""
    world = load_world("Env-1")
    sim = make_sim(world, lidars={"agent": replace(AGENT_LIDAR, noise_std=0.0),
                                  "mapper": replace(MAPPER_LIDAR, noise_std=0.0)}, odometry_noise=PERFECT_ODOMETRY)
    adapter = adapter_for(MAPPER_LIDAR)
    differences = []
    for pair in targets_for(world, ROSBOT).pairs[:20]:
        sim.teleport(pair.start)
        policy_view = to_observation(sim.scan("agent"), AGENT_LIDAR)
        adapted = to_observation(adapter.adapt(sim.scan("mapper")), AGENT_LIDAR)
        differences.append(adapted - policy_view)
    difference = np.concatenate(differences)
    assert difference.max() < 0.01
    assert np.median(np.abs(difference)) < 0.01 and np.mean(np.abs(difference) < 0.05) > 0.8


def test_a_scanner_mounted_elsewhere_turned_or_upside_down_sees_the_same_points():
    """Points 1 m ahead-left and 0.8 m to the right of the policy's mount, seen by three real scanners."""
    points = np.array([[MOUNT[0] + 0.7, MOUNT[1] + 0.7], [MOUNT[0], MOUNT[1] - 0.8]])
    lidar = LidarParams(num_beams=720, fov=2.0 * math.pi, min_range=0.05, max_range=10.0)

    def scan_of(laser_xy, rotation):
        ranges = np.full(lidar.num_beams, np.inf)
        for point in points:
            local = np.asarray(rotation).T @ (point - np.asarray(laser_xy))
            beam = int(np.rint((math.atan2(local[1], local[0]) - lidar.angle_min) / lidar.angle_increment))
            ranges[beam % lidar.num_beams] = math.hypot(*local)
        return adapter_for(lidar, laser_xy, rotation).adapt(ranges)

    turn = np.array([[0.0, -1.0], [1.0, 0.0]])  # yaw +90 degrees
    upside_down = np.diag([1.0, -1.0])  # roll 180 degrees: the beams run clockwise
    reference = scan_of(MOUNT, np.eye(2))
    for laser_xy, rotation in (((0.1, 0.05), np.eye(2)), (MOUNT, turn), ((-0.05, 0.0), upside_down)):
        np.testing.assert_allclose(scan_of(laser_xy, rotation), reference, atol=0.01)
    assert np.isfinite(reference).sum() == 2


def test_invalid_readings_are_no_returns_and_too_close_is_an_obstacle():
    lidar = LidarParams(num_beams=360, fov=2.0 * math.pi, min_range=0.1, max_range=5.0)
    front = int(np.rint(-lidar.angle_min / lidar.angle_increment))  # the beam looking along +x
    ranges = np.full(360, np.nan)
    ranges[front] = -np.inf  # REP 117: something closer than 0.1 m, right in front of the scanner
    ranges[front + 45] = 7.0  # beyond range_max: to be discarded
    ranges[front - 45] = 0.05  # below range_min: to be discarded
    adapted = adapter_for(lidar, footprint=(0.01, 0.01)).adapt(ranges)
    assert np.isneginf(adapted[19]) or np.isneginf(adapted[20])  # the policy's two beams nearest to +x
    assert np.isposinf(adapted).sum() == AGENT_LIDAR.num_beams - 1


def test_returns_from_the_robot_itself_are_dropped():
    """A scanner in the middle of the robot sees the body's edge at 0.1 m all round: no obstacle for the policy;
    on a body half that size the same returns are obstacles closer than the policy's minimum range."""
    lidar = LidarParams(num_beams=360, fov=2.0 * math.pi, min_range=0.05, max_range=5.0)
    ranges = np.full(360, 0.1)
    assert np.isposinf(adapter_for(lidar, laser_xy=(0.0, 0.0), footprint=(0.3, 0.3)).adapt(ranges)).all()
    assert np.isneginf(adapter_for(lidar, laser_xy=(0.0, 0.0), footprint=(0.1, 0.1)).adapt(ranges)).all()


def test_a_scanner_that_does_not_see_the_policys_view_is_refused():
    narrow = LidarParams(num_beams=91, fov=math.pi / 2.0, min_range=0.1, max_range=5.0)
    with pytest.raises(ValueError, match="covers 20 of the policy's 40 beams"):
        adapter_for(narrow)
    backwards = np.diag([-1.0, -1.0])  # a 120-degree scanner looking backwards
    with pytest.raises(ValueError, match="covers 0 of the policy's 40 beams"):
        adapter_for(LidarParams(num_beams=121, fov=math.radians(120.0)), rotation=backwards)
    adapter_for(LidarParams(num_beams=1081, fov=math.radians(270.0), min_range=0.05, max_range=25.0))  # a LMS1xx


@pytest.mark.parametrize("geometry, message", [
    (ScanGeometry(0.0, 0.01, 0, 0.1, 5.0), "no ranges"),
    (ScanGeometry(-1.0, 0.0, 100, 0.1, 5.0), "angles are unusable"),
    (ScanGeometry(math.nan, 0.01, 100, 0.1, 5.0), "angles are unusable"),
    (ScanGeometry(-math.pi, 0.01, 629, 0.1, 1.5), "reaches 1.5 m, the policy looks 2 m far"),
])
def test_unusable_scan_geometries_are_refused(geometry, message):
    with pytest.raises(ValueError, match=message):
        ScanAdapter(geometry, MOUNT, np.eye(2), AGENT_LIDAR, MOUNT, FOOTPRINT)


def test_a_scan_of_the_wrong_size_is_refused():
    with pytest.raises(ValueError, match="has 39 ranges where its angles give 40"):
        adapter_for(AGENT_LIDAR).adapt(np.ones(39))


class RecordingAgent:
    """Stands in for a trained actor: records the observation, answers a fixed normalised action."""

    params = SimpleNamespace(max_linear_speed=0.25, max_angular_speed=1.0)

    def __init__(self, action):
        self.action, self.states = np.asarray(action), []

    def act(self, state, explore):
        assert not explore
        self.states.append(state)
        return self.action


def test_the_policy_sees_the_goal_from_the_estimated_pose_and_its_action_becomes_a_command():
    agent = RecordingAgent([1.2, -0.5])
    navigator = PolicyNavigator(agent, AGENT_LIDAR)
    navigator.start((1.0, 1.0), now_s=10.0)
    command = navigator.command(np.full(40, np.inf), (0.0, 0.0, math.pi / 2.0), (0.1, -0.2))
    assert command == (0.25, -0.5)  # the linear action clipped to [0, 1] first, as in training
    state = agent.states[0]
    assert state.shape == (44,) and np.all(state[:40] == AGENT_LIDAR.max_range)
    np.testing.assert_allclose(state[40:], [math.sqrt(2.0), -math.pi / 4.0, 0.1, -0.2], rtol=1e-6)


def test_a_goal_succeeds_within_the_tolerance_and_is_aborted_after_the_time_limit():
    navigator = PolicyNavigator(RecordingAgent([0.0, 0.0]), AGENT_LIDAR, NavigatorParams(goal_tolerance=0.2,
                                                                                          max_duration=30.0))
    navigator.start((2.0, 0.0), now_s=100.0)
    assert navigator.verdict((0.0, 0.0, 0.0), now_s=129.9) is None
    assert navigator.verdict((1.85, 0.1, 0.0), now_s=110.0).state == SUCCEEDED
    late = navigator.verdict((1.0, 0.0, 0.0), now_s=130.0)
    assert late.state == ABORTED and "within 30 s (1.00 m left)" in late.text
    unlimited = PolicyNavigator(RecordingAgent([0.0, 0.0]), AGENT_LIDAR, NavigatorParams(max_duration=0.0))
    unlimited.start((2.0, 0.0), now_s=0.0)
    assert unlimited.verdict((0.0, 0.0, 0.0), now_s=1e6) is None
    with pytest.raises(ValueError, match="goal_tolerance"):
        NavigatorParams(goal_tolerance=0.0)


def test_the_jackal_policy_view_comes_from_its_front_mount():
    """A Jackal scanner at the front mount, upright: an adapter to the Jackal's own view is the identity."""
    adapter = ScanAdapter(geometry_of(AGENT_LIDAR), JACKAL.laser_offset[:2], np.eye(2), AGENT_LIDAR,
                          JACKAL.laser_offset[:2], (JACKAL.length, JACKAL.width))
    ranges = np.linspace(0.3, 1.8, 40)
    np.testing.assert_allclose(adapter.adapt(ranges), ranges, atol=1e-9)


# --- the collision guard ------------------------------------------------------------------------------------------

FRONT, SIDE = ROSBOT.length / 2.0, ROSBOT.width / 2.0


def test_the_guard_stops_a_drive_into_an_obstacle_when_it_would_come_within_the_margin():
    guard = CollisionGuard(FOOTPRINT, GuardParams(margin=0.02, horizon=0.25))
    ahead = np.array([[FRONT + 0.05, 0.0]])
    threat = guard.threat(ahead, 0.25, 0.0)
    assert threat is not None and threat.point == (FRONT + 0.05, 0.0)
    assert threat.clearance == pytest.approx(0.05)
    # 3 cm of the 5 take 0.12 s at 0.25 m/s; the sweep's poses lie 1 cm apart.
    assert 0.12 <= threat.time <= 0.12 + 0.01 / 0.25 + 1e-9
    assert threat.describe("base_link") == ("the scan return at (0.15, 0.00) m in base_link (0.050 m from it now) "
                                            "in 0.14 s")
    assert guard.threat(ahead, 0.1, 0.0) is None  # 2.5 cm in the horizon: it stays 2.5 cm away
    assert guard.threat(np.array([[FRONT + 0.10, 0.0]]), 0.25, 0.0) is None
    assert guard.threat(np.empty((0, 2)), 0.25, 0.0) is None


def test_the_guard_lets_the_robot_pass_beside_an_obstacle_but_not_turn_its_corner_into_it():
    guard = CollisionGuard(FOOTPRINT, GuardParams(margin=0.02, horizon=0.25))
    left_front = np.array([[0.05, SIDE + 0.03]])
    assert guard.threat(left_front, 0.25, 0.0) is None  # alongside: 3 cm all the way
    assert guard.threat(left_front, 0.0, 1.0) is not None  # turning left swings the front-left corner into it
    assert guard.threat(left_front, 0.0, -1.0) is None  # turning right swings it away
    assert guard.threat(np.array([[-0.05, SIDE + 0.03]]), 0.0, -1.0) is not None  # the rear-left corner


def test_the_guard_lets_a_robot_already_within_the_margin_move_away_but_not_closer():
    guard = CollisionGuard(FOOTPRINT, GuardParams(margin=0.02, horizon=0.25))
    behind = np.array([[-FRONT - 0.01, 0.0]])
    assert guard.threat(behind, 0.25, 0.0) is None
    beside = np.array([[0.05, SIDE + 0.01]])
    assert guard.threat(beside, 0.0, -1.0) is None
    assert guard.threat(beside, 0.0, 1.0).clearance == pytest.approx(0.01)
    touching = CollisionGuard(FOOTPRINT, GuardParams(margin=0.0, horizon=0.25))
    assert touching.threat(np.array([[FRONT + 0.05, 0.0]]), 0.25, 0.0) is not None  # 6.25 cm to go: contact
    assert touching.threat(np.array([[FRONT + 0.07, 0.0]]), 0.25, 0.0) is None
    with pytest.raises(ValueError, match="margin must be >= 0 and horizon > 0"):
        GuardParams(margin=-0.01)


# --- goals checked against a map ----------------------------------------------------------------------------------

def room_map(yaw=0.0):
    """2 m x 2 m of 5 cm cells, origin (-1, -1) turned by yaw about it; occupied: the 10 cm square of cells whose
    corner is at (0.5, 0.5) in the grid's own axes; unknown: the grid's last 4 rows."""
    cells = np.zeros((40, 40), dtype=int)
    cells[30:32, 30:32] = 100
    cells[36:, :] = -1
    return GridMap.from_message_fields(cells.ravel().tolist(), 40, 40, 0.05, (-1.0, -1.0, yaw))


def test_a_goal_in_or_near_an_occupied_cell_or_outside_the_map_is_refused_and_unknown_space_is_not():
    grid = room_map()
    radius = min(ROSBOT.length, ROSBOT.width) / 2.0
    assert grid.goal_problem((0.55, 0.55), radius) == "it lies in an occupied cell of the map"
    near = grid.goal_problem((0.55, 0.66), radius)  # 6 cm above the square's top edge at y = 0.6
    assert near == "an occupied cell of the map lies 0.06 m from it: the robot needs 0.10 m to its sides"
    assert grid.goal_problem((0.55, 0.71), radius) is None
    assert grid.goal_problem((0.0, 0.95), radius) is None  # unknown cells
    assert grid.goal_problem((1.05, 0.0), radius) == "it lies outside the map (40 x 40 cells of 0.05 m)"
    assert grid.goal_problem((0.0, -1.01), radius).startswith("it lies outside the map")
    assert grid.goal_problem((0.55, 0.55), radius, occupied_threshold=101) is None


def test_a_turned_map_is_read_in_its_own_axes():
    """Turned by 90 degrees about (-1, -1): the grid's x axis points along the map frame's y."""
    grid = room_map(yaw=math.pi / 2.0)
    radius = min(ROSBOT.length, ROSBOT.width) / 2.0
    assert grid.goal_problem((-2.55, 0.55), radius) == "it lies in an occupied cell of the map"
    assert grid.goal_problem((0.55, 0.55), radius).startswith("it lies outside the map")


@pytest.mark.parametrize("fields, message", [
    (([0] * 10, 5, 3, 0.05), "the map has 10 cells where width x height is 5 x 3"),
    (([], 0, 0, 0.05), "the map has 0 x 0 cells"),
    (([0] * 4, 2, 2, 0.0), "the map's resolution is 0.0"),
])
def test_a_map_whose_fields_do_not_fit_together_is_refused(fields, message):
    with pytest.raises(ValueError, match=message):
        GridMap.from_message_fields(*fields, origin=(0.0, 0.0, 0.0))
