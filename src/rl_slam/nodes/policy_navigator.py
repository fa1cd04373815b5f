"""policy_navigator_node: a trained policy drives a robot (real or simulated) to goals, map-less, behind the move_base
action, on any planar laser scanner, odometry and tf.

Each control period it re-projects the latest scan into the policy's 40-beam view (rl_slam.deploy.scan_adapter),
reads the robot's pose in ~global_frame from tf and its executed velocity from odometry, and publishes the policy's
command unless the collision guard finds it would bring the robot into the scan's returns. A goal succeeds when that
pose is within ~goal_tolerance of it; the node stops the robot and aborts the goal when an input goes stale, a
transform is missing, the guard stops it, or ~max_duration passes. Where a map is published, goals it says the robot
cannot reach are refused. Cores: rl_slam.deploy.navigator, collision_guard, goal_check.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Optional, Tuple

import actionlib
import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, Twist
from move_base_msgs.msg import MoveBaseAction, MoveBaseFeedback, MoveBaseGoal, MoveBaseResult
from nav_msgs.msg import OccupancyGrid, Odometry
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Header

from rl_slam.agent.ddpg import configure_torch
from rl_slam.deploy.collision_guard import CollisionGuard, GuardParams
from rl_slam.deploy.goal_check import DEFAULT_OCCUPIED_THRESHOLD, GridMap
from rl_slam.deploy.navigator import NavigatorParams, PolicyNavigator
from rl_slam.deploy.scan_adapter import ScanAdapter, ScanGeometry
from rl_slam.eval.goal_execution import SUCCEEDED
from rl_slam.eval.runner import load_actor
from rl_slam.nodes import ros_params
from rl_slam.nodes.geometry import quaternion_yaw
from rl_slam.nodes.start import init_node
from rl_slam.sim.lidar import AGENT_LIDAR
from rl_slam.sim.odometry import Pose2D
from rl_slam.sim.robot import get_robot

CONNECT_WAIT_S = 1.0
"""How long a goal waits for a transform it needs, and an RViz goal for the action's connection, before giving up."""


@dataclass(frozen=True)
class PolicyNavigatorParams:
    policy: str = ""
    """actor.pt or checkpoint.pt written by training (required)."""
    config: str = ""
    """With an actor.pt: the DDPG parameter file it was trained with; empty: the paper's values."""
    robot: str = "rosbot"
    """The robot the policy was trained as: its laser mount is the policy's viewpoint, its footprint the body whose
    returns are dropped."""
    global_frame: str = "odom"
    """Frame the goal is held in and the pose is read in (odom: map-less; map: with a localizer running)."""
    base_frame: str = "base_link"
    """The robot's frame."""
    control_rate: float = 10.0
    """Hz: the simulator's 10 Hz, the rate the policy was trained at."""
    goal_tolerance: float = NavigatorParams.goal_tolerance
    """Distance (m) of the robot's own pose from the goal for success: half the simulator's d_min."""
    max_duration: float = 120.0
    """Seconds after which a goal is aborted; 0: none."""
    input_timeout: float = 0.5
    """A scan, odometry or pose older than this (s) stops the robot and aborts the goal."""
    collision_guard: bool = True
    """Stop the robot and abort the goal before a command would bring it within safety_margin of a scan return."""
    safety_margin: float = GuardParams.margin
    """m the footprint keeps from every scan return."""
    safety_horizon: float = GuardParams.horizon
    """s of each command's motion checked ahead, at its speed: the base's travel in one control period and while
    it brakes."""
    occupied_threshold: int = DEFAULT_OCCUPIED_THRESHOLD
    """Cells of the map at or above this occupancy (0-100) are obstacles for the goal check."""

    def __post_init__(self) -> None:
        if self.control_rate <= 0.0 or self.input_timeout <= 0.0:
            raise ValueError("control_rate and input_timeout must be > 0")
        GuardParams(self.safety_margin, self.safety_horizon)
        if not 0 <= self.occupied_threshold <= 100:
            raise ValueError(f"occupied_threshold must lie in 0..100, got {self.occupied_threshold}")


class InputError(RuntimeError):
    """An input the policy needs is missing or stale: the text says which."""


class PolicyNavigatorNode:
    def __init__(self, params: PolicyNavigatorParams, agent: Any) -> None:
        self.params = params
        robot = get_robot(params.robot)
        self._mount, self._footprint = robot.laser_offset[:2], (robot.length, robot.width)
        self._inscribed_radius = min(robot.length, robot.width) / 2.0
        self._guard = CollisionGuard(self._footprint, GuardParams(params.safety_margin, params.safety_horizon)) \
            if params.collision_guard else None
        self.navigator = PolicyNavigator(agent, AGENT_LIDAR, NavigatorParams(params.goal_tolerance,
                                                                             params.max_duration))
        self._tf = tf2_ros.Buffer()
        self._tf_listener = tf2_ros.TransformListener(self._tf)
        self._lock = threading.Lock()
        self._latest: Dict[str, Any] = {}
        self._adapter: Optional[Tuple[tuple, ScanAdapter]] = None
        self._scan_topic = rospy.resolve_name("scan")
        self._odom_topic = rospy.resolve_name("odom")
        self._map_topic = rospy.resolve_name("map")
        self._map: Optional[Tuple[str, GridMap]] = None
        rospy.Subscriber("map", OccupancyGrid, self._store_map, queue_size=1)
        rospy.Subscriber("scan", LaserScan, self._store, "scan", queue_size=1)
        rospy.Subscriber("odom", Odometry, self._store, "odom", queue_size=1)
        self._cmd = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        self._policy_scan = rospy.Publisher("~policy_scan", LaserScan, queue_size=1)
        self._server = actionlib.SimpleActionServer("move_base", MoveBaseAction, self._execute, auto_start=False)
        self._server.start()
        self._own_client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        rospy.Subscriber("move_base_simple/goal", PoseStamped, self._simple_goal, queue_size=1)
        rospy.loginfo("policy_navigator: %s on the move_base action and move_base_simple/goal; scan %s, odom %s, "
                      "pose %s -> %s", params.policy, self._scan_topic, self._odom_topic, params.global_frame,
                      params.base_frame)

    def _store(self, msg, key: str) -> None:
        with self._lock:
            self._latest[key] = msg

    def _store_map(self, msg: OccupancyGrid) -> None:
        info = msg.info
        origin = (info.origin.position.x, info.origin.position.y, quaternion_yaw(info.origin.orientation))
        try:
            grid = GridMap.from_message_fields(msg.data, info.width, info.height, info.resolution, origin)
        except ValueError as exc:
            rospy.logwarn("policy_navigator: map on %s ignored, goals are checked against the one before (if any): "
                          "%s", self._map_topic, exc)
            return
        with self._lock:
            self._map = (msg.header.frame_id, grid)

    def _simple_goal(self, target: PoseStamped) -> None:
        """RViz's 2D Nav Goal, as move_base takes it: a new action goal, which preempts the running one."""
        if not self._own_client.wait_for_server(rospy.Duration(CONNECT_WAIT_S)):
            rospy.logwarn("policy_navigator: move_base_simple/goal dropped: the action server is not connected yet")
            return
        self._own_client.send_goal(MoveBaseGoal(target_pose=target))

    # --- goals ----------------------------------------------------------------------------------------------

    def _execute(self, goal_msg) -> None:
        configure_torch()  # the policy acts in the action server's thread
        try:
            goal = self._position_in(self.params.global_frame, goal_msg.target_pose)
            self._check_against_map(goal_msg.target_pose)
        except InputError as exc:
            self._end(False, str(exc))
            return
        self.navigator.start(goal, rospy.get_time())
        rospy.loginfo("policy_navigator: goal (%.2f, %.2f) in %s", goal[0], goal[1], self.params.global_frame)
        rate = rospy.Rate(self.params.control_rate)
        while True:
            if self._server.is_preempt_requested() or rospy.is_shutdown():
                self._cmd.publish(Twist())
                rospy.loginfo("policy_navigator: preempted")
                self._server.set_preempted(MoveBaseResult(), "preempted")
                return
            try:
                points, policy_ranges, pose, velocity, stamp = self._inputs()
            except InputError as exc:
                self._end(False, str(exc))
                return
            verdict = self.navigator.verdict(pose, rospy.get_time())
            if verdict is not None:
                self._end(verdict.state == SUCCEEDED, verdict.text)
                return
            linear, angular = self.navigator.command(policy_ranges, pose, velocity)
            threat = self._guard.threat(points, linear, angular) if self._guard is not None else None
            if threat is not None:
                self._end(False, f"stopped before a collision: the command ({linear:.2f} m/s, {angular:.2f} rad/s) "
                                 f"would bring the footprint within {self.params.safety_margin:g} m of "
                                 f"{threat.describe(self.params.base_frame)}")
                return
            twist = Twist()
            twist.linear.x, twist.angular.z = linear, angular
            self._cmd.publish(twist)
            self._publish_progress(pose, stamp, policy_ranges)
            try:
                rate.sleep()
            except rospy.ROSTimeMovedBackwardsException:  # a simulator or bag restarted its clock
                continue
            except rospy.ROSInterruptException:
                return

    def _end(self, succeeded: bool, text: str) -> None:
        self._cmd.publish(Twist())
        if succeeded:
            rospy.loginfo("policy_navigator: %s", text)
            self._server.set_succeeded(MoveBaseResult(), text)
        else:
            rospy.logwarn("policy_navigator: goal aborted: %s", text)
            self._server.set_aborted(MoveBaseResult(), text)

    def _publish_progress(self, pose: Pose2D, stamp: rospy.Time, policy_ranges: np.ndarray) -> None:
        """The action's feedback, and what the policy saw on ~policy_scan."""
        feedback = MoveBaseFeedback()
        feedback.base_position.header.frame_id = self.params.global_frame
        feedback.base_position.header.stamp = stamp
        feedback.base_position.pose.position.x, feedback.base_position.pose.position.y = pose[0], pose[1]
        feedback.base_position.pose.orientation.z = math.sin(pose[2] / 2.0)
        feedback.base_position.pose.orientation.w = math.cos(pose[2] / 2.0)
        self._server.publish_feedback(feedback)
        lidar = AGENT_LIDAR
        self._policy_scan.publish(LaserScan(
            header=Header(stamp=stamp, frame_id=self.params.base_frame),
            angle_min=lidar.angle_min, angle_max=lidar.angle_max, angle_increment=lidar.angle_increment,
            range_min=lidar.min_range, range_max=lidar.max_range, ranges=policy_ranges.tolist()))

    # --- inputs ---------------------------------------------------------------------------------------------

    def _transform(self, target: str, source: str) -> Tuple[float, float, Any, rospy.Time]:
        """(x, y, rotation, stamp) of `source` in `target`, the latest there is."""
        if not source:
            raise InputError(f"an empty frame_id, where a frame tf links to {target} is needed")
        try:
            t = self._tf.lookup_transform(target, source, rospy.Time(0), rospy.Duration(CONNECT_WAIT_S))
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException,
                tf2_ros.TimeoutException) as exc:
            raise InputError(f"no transform {target} -> {source}: {exc}") from None
        return t.transform.translation.x, t.transform.translation.y, t.transform.rotation, t.header.stamp

    def _position_in(self, frame: str, target: PoseStamped) -> Tuple[float, float]:
        """The goal's position in `frame`, through the latest transform (as move_base takes goals)."""
        x, y, rotation, _ = self._transform(frame, target.header.frame_id)
        yaw = quaternion_yaw(rotation)
        gx, gy = target.pose.position.x, target.pose.position.y
        if not (math.isfinite(gx) and math.isfinite(gy)):
            raise InputError(f"the goal ({gx}, {gy}) is not a finite position")
        return x + math.cos(yaw) * gx - math.sin(yaw) * gy, y + math.sin(yaw) * gx + math.cos(yaw) * gy

    def _check_against_map(self, target: PoseStamped) -> None:
        """Raises InputError for a goal the latest map on `map` says the robot cannot reach (none: no check)."""
        with self._lock:
            latest = self._map
        if latest is None:
            return
        frame, grid = latest
        goal = self._position_in(frame, target)
        problem = grid.goal_problem(goal, self._inscribed_radius, self.params.occupied_threshold)
        if problem is not None:
            raise InputError(f"the goal ({goal[0]:.2f}, {goal[1]:.2f}) in {frame} cannot be reached: {problem} "
                             f"on {self._map_topic}")

    def _fresh(self, key: str, topic: str, now: rospy.Time):
        with self._lock:
            msg = self._latest.get(key)
        if msg is None:
            raise InputError(f"no message on {topic} yet")
        age = (now - msg.header.stamp).to_sec()
        if age > self.params.input_timeout:
            raise InputError(f"the last message on {topic} is {age:.2f} s old (input_timeout "
                             f"{self.params.input_timeout:g} s)")
        return msg

    def _inputs(self) -> Tuple[np.ndarray, np.ndarray, Pose2D, Tuple[float, float], rospy.Time]:
        """The scan's returns in ~base_frame, the policy's view of them, the pose, the executed velocity, and the
        scan's stamp."""
        now = rospy.Time.now()
        scan = self._fresh("scan", self._scan_topic, now)
        odom = self._fresh("odom", self._odom_topic, now)
        x, y, rotation, stamp = self._transform(self.params.global_frame, self.params.base_frame)
        age = (now - stamp).to_sec()
        if not stamp.is_zero() and age > self.params.input_timeout:
            raise InputError(f"the transform {self.params.global_frame} -> {self.params.base_frame} is {age:.2f} s "
                             f"old (input_timeout {self.params.input_timeout:g} s)")
        adapter = self._scan_adapter(scan)
        try:
            points = adapter.points(scan.ranges)
        except ValueError as exc:  # the scan does not fit its own header
            raise InputError(f"scan on {self._scan_topic}: {exc}") from None
        velocity = (odom.twist.twist.linear.x, odom.twist.twist.angular.z)
        return points, adapter.adapt_points(points), (x, y, quaternion_yaw(rotation)), velocity, scan.header.stamp

    def _scan_adapter(self, scan: LaserScan) -> ScanAdapter:
        """The adapter for this scan's geometry and frame, built once per geometry (the mount is static)."""
        key = (scan.header.frame_id, scan.angle_min, scan.angle_increment, len(scan.ranges), scan.range_min,
               scan.range_max)
        if self._adapter is None or self._adapter[0] != key:
            try:
                x, y, q, _ = self._transform(self.params.base_frame, scan.header.frame_id)
            except InputError as exc:
                raise InputError(f"scan on {self._scan_topic}: {exc}") from None
            rotation = _rotation_matrix(q)[:2, :2]
            try:
                adapter = ScanAdapter(ScanGeometry(scan.angle_min, scan.angle_increment, len(scan.ranges),
                                                   scan.range_min, scan.range_max), (x, y), rotation, AGENT_LIDAR,
                                      self._mount, self._footprint)
            except ValueError as exc:
                raise InputError(f"scan on {self._scan_topic} (frame {scan.header.frame_id}): {exc}") from None
            self._adapter = (key, adapter)
        return self._adapter[1]


def _rotation_matrix(q) -> np.ndarray:
    """The 3 x 3 rotation of a geometry_msgs Quaternion."""
    x, y, z, w = q.x, q.y, q.z, q.w
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def main() -> None:
    init_node("policy_navigator")
    try:
        params = ros_params.load(PolicyNavigatorParams, "~")
        if not params.policy:
            raise ros_params.ParamError("~policy is required: the path of an actor.pt or checkpoint.pt")
        get_robot(params.robot)
        configure_torch()
        agent = load_actor(Path(params.policy).expanduser(), Path(params.config).expanduser() if params.config
                           else None)
    except (ValueError, OSError) as exc:  # ParamError, an unknown robot and a bad actor file are ValueErrors
        rospy.logfatal("policy_navigator: %s", exc)
        raise SystemExit(1)
    PolicyNavigatorNode(params, agent)
    rospy.spin()
