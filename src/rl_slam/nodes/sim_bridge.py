"""sim_bridge_node: the PyBullet simulator core on ROS topics, tf, services and /clock.

Lockstep mode (training): every cmd_vel message executes exactly one control period, then the node publishes the
resulting scan, odometry, tf, /clock and episode status, so simulated time advances only as fast as the agent acts.
Realtime mode (demos, teleop): a thread steps at the control rate against the wall clock with the latest command.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass

import rospy
import tf2_ros
from geometry_msgs.msg import Point, Pose2D, PoseStamped, PoseWithCovarianceStamped, TransformStamped, Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker, MarkerArray

from rl_slam.msg import EpisodeStatus
from rl_slam.nodes import ros_params
from rl_slam.nodes.start import init_node
from rl_slam.sim.episodes import EpisodeError
from rl_slam.sim.lidar import AGENT_LIDAR, MAPPER_LIDAR, LidarParams
from rl_slam.sim.navigation import EpisodeParams, NavigationSim, Outcome
from rl_slam.sim.odometry import OdometryNoise
from rl_slam.sim.robot import get_robot
from rl_slam.sim.simulator import Simulator
from rl_slam.sim.world import WorldError, load_world
from rl_slam.srv import LoadWorld, LoadWorldResponse, ResetEpisode, ResetEpisodeResponse, SetInitialPose


@dataclass(frozen=True)
class BridgeParams:
    world: str = "Env-1"
    """Shipped world name (Env-1, Env-1-large, Env-2, Env-3) or path of a world YAML file."""
    robot: str = "rosbot"
    """Robot model: rosbot (Husarion ROSbot 2.0) or jackal (Clearpath Jackal)."""
    seed: int = 0
    """Seeds episodes, lidar and odometry noise: the same seed gives the same run."""
    mode: str = "lockstep"
    """lockstep: one control period per cmd_vel message; realtime: step at the control rate on the wall clock."""
    control_period: float = 0.1
    """Simulated seconds per step (the paper's 10 Hz)."""
    realtime_factor: float = 1.0
    """realtime mode: simulated seconds per wall-clock second."""
    cmd_vel_timeout: float = 0.5
    """realtime mode: a command older than this (simulated s) is replaced by a stop."""
    mapper_scan_every: int = 1
    """Publish `scan` (the mapper's dense scan, the costliest part of a step) every N steps; 0: never. The mapper
    only integrates a scan after enough motion, so training may thin it; agent_scan is published every step."""
    publish_initial_pose: bool = True
    """Tell the mapper the true start pose of every episode: a reset teleports the robot, which no odometry sees,
    so the mapper is told where it was put (as a person does with RViz's 2D Pose Estimate)."""
    initial_pose_service: str = "mapper/set_initial_pose"
    """Hand the start pose to this service (mapper_node's) before the episode's first scan, so that the mapper has
    it before that scan however the processes are scheduled; where it is not offered (or empty), publish it on
    `initialpose`, which a scan published just after can overtake."""
    mapper_reset_service: str = "mapper/reset"
    """After ~load_world, call this service (mapper_node's ~reset, std_srvs/Trigger) so that the mapper starts a map
    of the new room; where it is not offered (or empty), the mapper keeps its old map."""
    auto_reset: bool = False
    """Start the next episode by itself when one ends (demos); a training agent calls ~reset_episode instead."""
    world_frame: str = "map"
    """Frame of the room: ground truth, goals and world markers. Odometry starts at the true pose of every
    episode, so the mapper's map frame coincides with it at each episode start."""
    odom_frame: str = "odom"
    base_frame: str = "base_link"
    laser_frame: str = "laser"


class SimBridgeNode:
    def __init__(self) -> None:
        self.params = ros_params.load(BridgeParams, "~", nested=("scan", "agent_scan", "odometry", "episode"))
        self._check_params()
        robot = get_robot(self.params.robot)
        self.lidars = {"scan": ros_params.load(LidarParams, "~scan", MAPPER_LIDAR),
                       "agent_scan": ros_params.load(LidarParams, "~agent_scan", AGENT_LIDAR)}
        simulator = Simulator(load_world(self.params.world), robot, self.lidars,
                              ros_params.load(OdometryNoise, "~odometry"), self.params.control_period,
                              self.params.seed)
        self.nav = NavigationSim(simulator, ros_params.load(EpisodeParams, "~episode"), self.params.seed)
        self._lock = threading.Lock()
        self._last_cmd = (0.0, 0.0)
        self._last_cmd_time = -math.inf
        self._steps_published = 0

        p = self.params
        # In lockstep nothing more is published until the next command, which a consumer sends only once it has
        # the step: a subscriber that connects after a step was published gets that step on connecting.
        latch = p.mode == "lockstep"
        self._clock_pub = rospy.Publisher("/clock", Clock, queue_size=10, latch=latch)
        self._scan_pubs = {name: rospy.Publisher(name, LaserScan, queue_size=10, latch=latch) for name in self.lidars}
        self._odom_pub = rospy.Publisher("odom", Odometry, queue_size=10, latch=latch)
        self._truth_pub = rospy.Publisher("~ground_truth", Odometry, queue_size=10, latch=latch)
        self._status_pub = rospy.Publisher("~episode_status", EpisodeStatus, queue_size=10, latch=latch)
        self._goal_pub = rospy.Publisher("~goal", PoseStamped, queue_size=1, latch=True)
        self._initial_pose_pub = rospy.Publisher("initialpose", PoseWithCovarianceStamped, queue_size=10)
        self._initial_pose_proxy = None  # a persistent rospy.ServiceProxy once the service has been found
        self._markers_pub = rospy.Publisher("~markers", MarkerArray, queue_size=1, latch=True)
        self._tf = tf2_ros.TransformBroadcaster()
        self._tf_static = tf2_ros.StaticTransformBroadcaster()
        self._publish_laser_mount()

        self.nav.reset()
        self._publish_episode()
        self._publish_step(Outcome.RUNNING)
        rospy.Service("~reset_episode", ResetEpisode, self._on_reset_episode)
        rospy.Service("~load_world", LoadWorld, self._on_load_world)
        rospy.Subscriber("cmd_vel", Twist, self._on_cmd_vel, queue_size=10, tcp_nodelay=True)
        rospy.loginfo("sim_bridge: %s with %s, %s mode, seed %d", self.nav.world.name, robot.name, p.mode, p.seed)

    def _check_params(self) -> None:
        p = self.params
        if p.mode not in ("lockstep", "realtime"):
            raise ros_params.ParamError(f"~mode must be lockstep or realtime, got '{p.mode}'")
        if p.control_period <= 0.0 or p.realtime_factor <= 0.0:
            raise ros_params.ParamError("~control_period and ~realtime_factor must be > 0")
        if p.mapper_scan_every < 0:
            raise ros_params.ParamError(f"~mapper_scan_every must be >= 0, got {p.mapper_scan_every}")

    def spin(self) -> None:
        if self.params.mode == "realtime":
            threading.Thread(target=self._run_realtime, daemon=True).start()
        rospy.spin()

    # --- commands and stepping ------------------------------------------------------------------------------

    def _on_cmd_vel(self, msg: Twist) -> None:
        command = (msg.linear.x, msg.angular.z)
        if not all(math.isfinite(v) for v in command):
            rospy.logwarn_throttle(5.0, "sim_bridge: ignoring non-finite cmd_vel (%s, %s): stopping the robot"
                                   % command)
            command = (0.0, 0.0)
        with self._lock:
            self._last_cmd = command
            self._last_cmd_time = self.nav.simulator.time
            if self.params.mode == "lockstep":
                self._step(command)

    def _run_realtime(self) -> None:
        period = self.params.control_period / self.params.realtime_factor
        next_tick = time.monotonic()
        while not rospy.is_shutdown():
            with self._lock:
                fresh = self.nav.simulator.time - self._last_cmd_time <= self.params.cmd_vel_timeout
                try:
                    self._step(self._last_cmd if fresh else (0.0, 0.0))
                except rospy.ROSException:
                    return  # publishers closed: the node is shutting down
            next_tick += period
            time.sleep(max(0.0, next_tick - time.monotonic()))

    def _step(self, command) -> None:
        if self.nav.outcome != Outcome.RUNNING:
            # The episode is over: the robot waits, time goes on, until a reset.
            self.nav.simulator.step(0.0, 0.0)
            self._publish_step(self.nav.outcome)
            return
        result = self.nav.step(*command)
        self._publish_step(result.outcome)
        if result.outcome != Outcome.RUNNING and self.params.auto_reset:
            rospy.loginfo("sim_bridge: episode %d %s after %d steps", self.nav.episode.index,
                          result.outcome.name.lower(), result.step)
            self.nav.reset()
            self._publish_episode()
            self._publish_step(Outcome.RUNNING)

    # --- services -------------------------------------------------------------------------------------------

    def _on_reset_episode(self, req) -> ResetEpisodeResponse:
        with self._lock:
            try:
                episode = self.nav.reset(seed=req.seed if req.reseed else None,
                                         start=(req.start.x, req.start.y, req.start.theta) if req.set_start else None,
                                         goal=(req.goal.x, req.goal.y) if req.set_goal else None)
            except EpisodeError as exc:
                rospy.logwarn("sim_bridge: reset_episode refused: %s", exc)
                return ResetEpisodeResponse(success=False, message=str(exc))
            self._publish_episode()
            self._publish_step(Outcome.RUNNING)
        return ResetEpisodeResponse(success=True, message="", episode=episode.index,
                                    start=Pose2D(*episode.start), goal=Point(episode.goal[0], episode.goal[1], 0.0))

    def _on_load_world(self, req) -> LoadWorldResponse:
        with self._lock:
            try:
                world = load_world(req.world)
                previous = self.nav.world
                self.nav.load_world(world)
                try:
                    self.nav.reset()
                except EpisodeError as exc:
                    self.nav.load_world(previous)
                    self.nav.reset()
                    raise WorldError(f"{world.name}: {exc}") from None
            except WorldError as exc:
                rospy.logwarn("sim_bridge: load_world refused: %s", exc)
                return LoadWorldResponse(success=False, message=str(exc))
            rospy.set_param("~world", req.world)  # where the baseline planner reads the room it plans on
            self._reset_mapper()  # before the new episode's start pose and first scan reach it
            self._publish_episode()
            self._publish_step(Outcome.RUNNING)
        rospy.loginfo("sim_bridge: loaded world %s", world.name)
        return LoadWorldResponse(success=True, message=f"loaded {world.name}")

    # --- publishing -----------------------------------------------------------------------------------------

    def _publish_step(self, outcome: Outcome) -> None:
        sim, p = self.nav.simulator, self.params
        stamp = _stamp(sim)
        self._clock_pub.publish(Clock(clock=stamp))
        odom_pose = sim.odometry.pose
        self._tf.sendTransform(_transform(stamp, p.odom_frame, p.base_frame, odom_pose))
        self._odom_pub.publish(_odometry(stamp, p.odom_frame, p.base_frame, odom_pose, sim.velocity))
        self._truth_pub.publish(_odometry(stamp, p.world_frame, p.base_frame, sim.pose, sim.velocity))
        mapper_scan = p.mapper_scan_every > 0 and self._steps_published % p.mapper_scan_every == 0
        for name, publisher in self._scan_pubs.items():
            if name == "scan" and not mapper_scan:
                continue
            publisher.publish(_laser_scan(stamp, p.laser_frame, self.lidars[name], sim.scan(name),
                                          p.control_period))
        self._steps_published += 1
        status = EpisodeStatus(episode=self.nav.episode.index, step=self.nav.steps, outcome=int(outcome),
                               goal_distance=self.nav.goal_distance(),
                               goal=Point(self.nav.episode.goal[0], self.nav.episode.goal[1], 0.0),
                               mapper_scan=mapper_scan)
        status.header.stamp = stamp
        status.header.frame_id = p.world_frame
        self._status_pub.publish(status)

    def _publish_episode(self) -> None:
        stamp = _stamp(self.nav.simulator)
        goal = PoseStamped()
        goal.header.stamp = stamp
        goal.header.frame_id = self.params.world_frame
        goal.pose.position.x, goal.pose.position.y = self.nav.episode.goal
        goal.pose.orientation.w = 1.0
        self._goal_pub.publish(goal)
        self._markers_pub.publish(_markers(self.nav, self.params))
        if self.params.publish_initial_pose:  # before the episode's first scan, so the mapper has it in time
            start = PoseWithCovarianceStamped()  # zero covariance: the simulator knows the pose exactly
            start.header = goal.header
            x, y, yaw = self.nav.simulator.pose
            start.pose.pose.position.x, start.pose.pose.position.y = x, y
            _, _, start.pose.pose.orientation.z, start.pose.pose.orientation.w = _quaternion_z(yaw)
            if not self._hand_initial_pose(start):
                self._initial_pose_pub.publish(start)

    def _reset_mapper(self) -> None:
        name = self.params.mapper_reset_service
        if not name:
            return
        try:
            answer = rospy.ServiceProxy(name, Trigger)()
        except (rospy.ServiceException, rospy.ROSException):
            rospy.loginfo("sim_bridge: no %s service: a mapper keeps its map of the previous world", name)
            return
        if not answer.success:
            rospy.logwarn("sim_bridge: %s failed: %s", name, answer.message)

    def _hand_initial_pose(self, start: PoseWithCovarianceStamped) -> bool:
        """True once the mapper's service has answered (accepted or refused, which it logs); False where no
        service is offered."""
        name = self.params.initial_pose_service
        if not name:
            return False
        try:
            if self._initial_pose_proxy is None:
                self._initial_pose_proxy = rospy.ServiceProxy(name, SetInitialPose, persistent=True)
            answer = self._initial_pose_proxy(start)
        except (rospy.ServiceException, rospy.ROSException):
            self._initial_pose_proxy = None  # not (or no longer) offered: retried at the next episode
            return False
        if not answer.success:
            rospy.logwarn("sim_bridge: %s refused the start pose: %s", name, answer.message)
        return True

    def _publish_laser_mount(self) -> None:
        x, y, z = self.nav.simulator.robot.laser_offset
        mount = _transform(rospy.Time(0), self.params.base_frame, self.params.laser_frame, (x, y, 0.0))
        mount.transform.translation.z = z
        self._tf_static.sendTransform(mount)


def _stamp(simulator: Simulator) -> rospy.Time:
    return rospy.Time(nsecs=simulator.time_ns)


def _quaternion_z(yaw: float):
    return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)


def _transform(stamp, parent: str, child: str, pose) -> TransformStamped:
    t = TransformStamped()
    t.header.stamp = stamp
    t.header.frame_id = parent
    t.child_frame_id = child
    t.transform.translation.x, t.transform.translation.y = pose[0], pose[1]
    q = t.transform.rotation
    q.x, q.y, q.z, q.w = _quaternion_z(pose[2])
    return t


def _odometry(stamp, frame: str, child: str, pose, velocity) -> Odometry:
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = frame
    msg.child_frame_id = child
    msg.pose.pose.position.x, msg.pose.pose.position.y = pose[0], pose[1]
    q = msg.pose.pose.orientation
    q.x, q.y, q.z, q.w = _quaternion_z(pose[2])
    msg.twist.twist.linear.x, msg.twist.twist.angular.z = velocity
    return msg


def _laser_scan(stamp, frame: str, params: LidarParams, ranges, period: float) -> LaserScan:
    msg = LaserScan()
    msg.header.stamp = stamp
    msg.header.frame_id = frame
    msg.angle_min, msg.angle_max, msg.angle_increment = params.angle_min, params.angle_max, params.angle_increment
    msg.scan_time = period
    msg.range_min, msg.range_max = params.min_range, params.max_range
    msg.ranges = ranges.tolist()
    return msg


def _markers(nav: NavigationSim, params: BridgeParams) -> MarkerArray:
    """The world's obstacles, the goal (a disc of radius goal_tolerance; none where episodes do not end at their
    goal) and the robot's footprint, for RViz."""
    world = nav.world
    stamp = _stamp(nav.simulator)
    markers = MarkerArray()

    def marker(kind: int, frame: str, ns: str, colour) -> Marker:
        m = Marker(type=kind, action=Marker.ADD, ns=ns, id=len(markers.markers))
        m.header.stamp, m.header.frame_id = stamp, frame
        m.color.r, m.color.g, m.color.b, m.color.a = colour
        m.pose.orientation.w = 1.0
        markers.markers.append(m)
        return m

    clear = Marker(action=Marker.DELETEALL)
    clear.header.frame_id = params.world_frame
    markers.markers.append(clear)
    for box in world.all_boxes():
        m = marker(Marker.CUBE, params.world_frame, "obstacles", (0.27, 0.33, 0.42, 1.0))
        m.pose.position.x, m.pose.position.y, m.pose.position.z = box.center[0], box.center[1], world.height / 2
        _, _, m.pose.orientation.z, m.pose.orientation.w = _quaternion_z(box.yaw)
        m.scale.x, m.scale.y, m.scale.z = box.size[0], box.size[1], world.height
    for cylinder in world.cylinders:
        m = marker(Marker.CYLINDER, params.world_frame, "obstacles", (0.77, 0.35, 0.07, 1.0))
        m.pose.position.x, m.pose.position.y, m.pose.position.z = (cylinder.center[0], cylinder.center[1],
                                                                   world.height / 2)
        m.scale.x = m.scale.y = 2.0 * cylinder.radius
        m.scale.z = world.height
    if nav.params.goal_tolerance > 0.0:
        goal = marker(Marker.CYLINDER, params.world_frame, "goal", (0.33, 0.51, 0.21, 0.8))
        goal.pose.position.x, goal.pose.position.y = nav.episode.goal
        goal.scale.x = goal.scale.y = 2.0 * nav.params.goal_tolerance
        goal.scale.z = 0.02
    robot = nav.simulator.robot
    body = marker(Marker.CUBE, params.base_frame, "robot", (0.18, 0.46, 0.71, 0.9))
    body.frame_locked = True
    body.pose.position.z = robot.height / 2
    body.scale.x, body.scale.y, body.scale.z = robot.length, robot.width, robot.height
    return markers


def main() -> None:
    init_node("sim_bridge")
    try:
        node = SimBridgeNode()
    except (WorldError, ros_params.ParamError, ValueError) as exc:
        rospy.logfatal("sim_bridge: %s", exc)
        raise SystemExit(1)
    node.spin()
