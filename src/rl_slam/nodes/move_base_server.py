"""move_base_server_node: our planners behind the standard move_base action (move_base_msgs/MoveBaseAction), so
that one evaluator (evaluate_node) drives them and the real ROS move_base alike.

~planner `baseline`: the move_base-like planner (rl_slam.baseline.planner: A* + DWA on the known map of the bridge's
world) on the true pose from sim_bridge/ground_truth, odometry where the bridge publishes none. ~planner `policy`: a
trained actor, map-less, on the observation RosNavEnv builds (agent_scan, odom, goal, executed velocity).

Frames: a goal's target_pose may be in `map` or `odom`. With sim_bridge_node both are taken as the world frame,
without a tf lookup: `map` is the room's frame and odometry restarts at the true pose at every episode start, so an
`odom` goal is off by the odometry's drift since the reset. The goal's orientation is ignored (the task has none);
its stamp says which observations are recent enough: none older than it is used. Whether the goal is reached is
judged on the true pose where the bridge publishes it (as the bridge judges its episodes), for both planners.

Control: one action per simulator step, at the bridge's 10 Hz. The server publishes cmd_vel (once the bridge's
subscriber is connected), then waits (wall clock) for that step's agent_scan, odom, episode status and ground truth
before the next action. In lockstep mode that is what advances the simulation; in realtime mode the bridge's own
steps set the pace.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Optional, Tuple

import actionlib
import rospy
from geometry_msgs.msg import PoseStamped, Twist
from move_base_msgs.msg import MoveBaseAction, MoveBaseFeedback, MoveBaseResult
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan

from rl_slam.baseline.planner import BaselinePlanner
from rl_slam.eval.goal_execution import (SUCCEEDED, action_to_command, judge_goal, policy_observation,
                                         server_goal_tolerance)
from rl_slam.eval.runner import load_actor
from rl_slam.msg import EpisodeStatus
from rl_slam.nodes import ros_params
from rl_slam.nodes.bridge_world import BridgeWorld
from rl_slam.nodes.geometry import planar_pose
from rl_slam.nodes.start import init_node
from rl_slam.sim.lidar import AGENT_LIDAR
from rl_slam.sim.navigation import EpisodeParams, Outcome
from rl_slam.sim.odometry import Pose2D
from rl_slam.sim.robot import RobotModel
from rl_slam.sim.world import World

STATUS_PERIOD_S = 0.2
"""Wall-clock period of the action's status messages; actionlib's own status timer runs on simulated time, which in
lockstep stands still between steps, so clients would otherwise wait for the server forever."""


@dataclass(frozen=True)
class MoveBaseServerParams:
    planner: str = "baseline"
    """baseline (A* + DWA on the known map, true pose) or policy (a trained actor, map-less)."""
    policy: str = ""
    """planner policy: actor.pt or checkpoint.pt written by training."""
    config: str = ""
    """planner policy with an actor.pt: the DDPG parameter file it was trained with; empty: the paper's values."""
    max_actions: int = 300
    """Actions after which a goal is aborted (the paper's 300 in evaluation)."""
    goal_tolerance: float = 0.2
    """A goal succeeds when the robot's centre is this close (m); default: the bridge's ~episode/goal_tolerance, or
    0.2 where the bridge's episodes do not end at their goal (goal_execution.server_goal_tolerance)."""
    step_timeout: float = 10.0
    """Wall-clock seconds to wait for a step's observation (or, at a goal's start, for the bridge's cmd_vel
    subscriber) before the goal is aborted."""

    def __post_init__(self) -> None:
        if self.max_actions < 1 or self.goal_tolerance <= 0.0 or self.step_timeout <= 0.0:
            raise ValueError(f"~max_actions must be >= 1 and ~goal_tolerance and ~step_timeout > 0, got "
                             f"{self.max_actions}, {self.goal_tolerance} and {self.step_timeout}")


@dataclass(frozen=True)
class Observation:
    """What the bridge published for one step, all with one stamp."""

    stamp: rospy.Time
    ranges: Tuple[float, ...]
    """agent_scan ranges (m)."""
    odom_pose: Pose2D
    velocity: Tuple[float, float]
    """Executed (v m/s, w rad/s) from odometry."""
    pose: Pose2D
    """The true pose where the bridge publishes ground truth, else odom_pose."""
    pose_msg: Odometry
    """The message `pose` comes from, for feedback."""
    status: EpisodeStatus


class BaselineDriver:
    """The move_base-like baseline on the robot's pose, on the bridge's world (BridgeWorld: a new map after its
    ~load_world); its speed caps are the policy's (0.25 m/s, 1 rad/s)."""

    def __init__(self) -> None:
        self._bridge_world = BridgeWorld()
        self._use_world(self._bridge_world())  # an unknown world stops the node at its start

    def _use_world(self, known_world: Tuple[World, RobotModel, float]) -> None:
        world, robot, control_period = self._known_world = known_world
        self.planner = BaselinePlanner(world, robot, control_period=control_period)

    def start(self, observation: Observation, goal: Tuple[float, float]) -> None:
        """Plans from the current pose; raises PlanningError or WorldError (ValueErrors) if there is no plan."""
        known_world = self._bridge_world()
        if known_world is not self._known_world:  # the bridge's ~load_world changed rooms: plan on the new map
            self._use_world(known_world)
            rospy.loginfo("move_base_server: planning on world %s", known_world[0].name)
        self.planner.reset(observation.pose, goal)

    def command(self, observation: Observation) -> Tuple[float, float]:
        return self.planner.command(observation.pose, observation.velocity)


class PolicyDriver:
    """A trained actor, deterministic, on NavEnv's observation from agent_scan, odom and the goal."""

    def __init__(self, policy_path: str, config_path: str) -> None:
        from rl_slam.agent.ddpg import configure_torch  # torch only for this planner: the baseline starts faster

        self._configure_torch = configure_torch
        configure_torch()
        self.agent = load_actor(Path(policy_path).expanduser(), Path(config_path).expanduser() if config_path
                                else None)
        self.goal = (0.0, 0.0)

    def start(self, observation: Observation, goal: Tuple[float, float]) -> None:
        self._configure_torch()  # in the action server's thread, which acts
        self.goal = goal

    def command(self, observation: Observation) -> Tuple[float, float]:
        state = policy_observation(observation.ranges, AGENT_LIDAR, observation.odom_pose, observation.velocity,
                                   self.goal)
        params = self.agent.params
        return action_to_command(self.agent.act(state, explore=False), params.max_linear_speed,
                                 params.max_angular_speed)


class MoveBaseServerNode:
    def __init__(self, params: MoveBaseServerParams, driver: Any) -> None:
        self.params = params
        self.driver = driver
        self._goal_frames = {rospy.get_param("sim_bridge/world_frame", "map"),
                             rospy.get_param("sim_bridge/odom_frame", "odom")}
        self._latest: Dict[str, Any] = {}
        self._arrived = threading.Condition()
        rospy.Subscriber("agent_scan", LaserScan, self._store, "scan", queue_size=5, tcp_nodelay=True)
        rospy.Subscriber("odom", Odometry, self._store, "odom", queue_size=5, tcp_nodelay=True)
        rospy.Subscriber("sim_bridge/episode_status", EpisodeStatus, self._store, "status", queue_size=5,
                         tcp_nodelay=True)
        self._truth = rospy.Subscriber("sim_bridge/ground_truth", Odometry, self._store, "truth", queue_size=5,
                                       tcp_nodelay=True)
        self._cmd = rospy.Publisher("cmd_vel", Twist, queue_size=1, tcp_nodelay=True)
        self._server = actionlib.SimpleActionServer("move_base", MoveBaseAction, self._execute, auto_start=False)
        self._server.start()
        threading.Thread(target=self._publish_status, daemon=True).start()
        rospy.loginfo("move_base_server: %s planner on the move_base action, at most %d actions per goal, goals "
                      "reached within %.2f m", params.planner, params.max_actions, params.goal_tolerance)

    def _store(self, msg, key: str) -> None:
        with self._arrived:
            self._latest[key] = msg
            self._arrived.notify_all()

    def _publish_status(self) -> None:
        while not rospy.is_shutdown():
            try:
                self._server.action_server.publish_status()
            except rospy.ROSException:
                return  # publishers closed: the node is shutting down
            time.sleep(STATUS_PERIOD_S)

    # --- goals ----------------------------------------------------------------------------------------------

    def _execute(self, goal_msg) -> None:
        target = goal_msg.target_pose
        if target.header.frame_id not in self._goal_frames:
            self._server.set_aborted(MoveBaseResult(), f"target_pose frame '{target.header.frame_id}' is none of "
                                                       f"{', '.join(sorted(self._goal_frames))}")
            return
        goal = (target.pose.position.x, target.pose.position.y)
        use_truth = self._truth.get_num_connections() > 0
        try:
            observation = self._wait_for_observation(target.header.stamp, use_truth, newer=False)
            self.driver.start(observation, goal)
        except (TimeoutError, ValueError) as exc:
            self._server.set_aborted(MoveBaseResult(), str(exc))
            return
        if not self._wait_for_command_subscriber():
            self._server.set_aborted(MoveBaseResult(), f"no subscriber of {self._cmd.resolved_name} (the bridge) "
                                                       f"within {self.params.step_timeout:.0f} s")
            return
        rospy.loginfo("move_base_server: goal (%.2f, %.2f) in %s from (%.2f, %.2f)", goal[0], goal[1],
                      target.header.frame_id, observation.pose[0], observation.pose[1])
        actions = 0
        while True:
            status = observation.status
            verdict = judge_goal(observation.pose, goal, self.params.goal_tolerance, actions, self.params.max_actions,
                                 Outcome(status.outcome), (status.goal.x, status.goal.y))
            if verdict is not None:
                self._finish(verdict.state == SUCCEEDED, verdict.text, status)
                return
            if self._server.is_preempt_requested() or rospy.is_shutdown():
                self._cmd.publish(Twist())
                rospy.loginfo("move_base_server: preempted after %d actions", actions)
                self._server.set_preempted(MoveBaseResult(), f"preempted after {actions} actions")
                return
            twist = Twist()
            twist.linear.x, twist.angular.z = self.driver.command(observation)
            self._cmd.publish(twist)
            actions += 1
            try:
                observation = self._wait_for_observation(observation.stamp, use_truth, newer=True)
            except TimeoutError as exc:
                self._finish(False, str(exc), status)
                return
            feedback = MoveBaseFeedback()
            feedback.base_position = PoseStamped(header=observation.pose_msg.header,
                                                 pose=observation.pose_msg.pose.pose)
            self._server.publish_feedback(feedback)

    def _finish(self, succeeded: bool, text: str, status: EpisodeStatus) -> None:
        # Stop the robot as move_base does; an episode the bridge has ended holds the robot already, and in
        # lockstep a command would execute one more step.
        if status.outcome == Outcome.RUNNING:
            self._cmd.publish(Twist())
        rospy.loginfo("move_base_server: %s", text)
        if succeeded:
            self._server.set_succeeded(MoveBaseResult(), text)
        else:
            self._server.set_aborted(MoveBaseResult(), text)

    def _wait_for_command_subscriber(self) -> bool:
        """Whether the bridge's cmd_vel subscriber is connected, waiting up to ~step_timeout (wall clock): a goal
        can come as soon as the bridge's reset service is up, before its cmd_vel subscriber has connected, and in
        lockstep a first command lost that way leaves the episode standing (a publisher counts a subscriber only
        once its connection is made, so a connected one gets every command)."""
        deadline = time.monotonic() + self.params.step_timeout
        while self._cmd.get_num_connections() == 0:
            if rospy.is_shutdown() or time.monotonic() > deadline:
                return False
            time.sleep(0.01)
        return True

    # --- observations ---------------------------------------------------------------------------------------

    def _wait_for_observation(self, stamp: rospy.Time, use_truth: bool, newer: bool) -> Observation:
        """The latest complete observation stamped after `stamp` (newer) or not before it; TimeoutError after
        ~step_timeout of wall clock (simulated time waits for us in lockstep)."""
        keys = ("scan", "odom", "status", "truth") if use_truth else ("scan", "odom", "status")

        def complete() -> bool:
            msgs = [self._latest.get(k) for k in keys]
            if any(m is None for m in msgs) or any(m.header.stamp != msgs[0].header.stamp for m in msgs):
                return False
            return msgs[0].header.stamp > stamp if newer else msgs[0].header.stamp >= stamp

        deadline = time.monotonic() + self.params.step_timeout
        with self._arrived:
            while not complete():
                remaining = deadline - time.monotonic()
                if rospy.is_shutdown() or remaining <= 0:
                    raise TimeoutError(
                        f"no observation ({', '.join(keys)} at one stamp) within {self.params.step_timeout:.0f} s; "
                        f"in lockstep mode the bridge publishes only after a step or a sim_bridge/reset_episode")
                self._arrived.wait(min(remaining, 0.1))
            scan, odom, status = self._latest["scan"], self._latest["odom"], self._latest["status"]
            truth = self._latest["truth"] if use_truth else odom
        return Observation(stamp=status.header.stamp, ranges=tuple(scan.ranges),
                           odom_pose=planar_pose(odom.pose.pose),
                           velocity=(odom.twist.twist.linear.x, odom.twist.twist.angular.z),
                           pose=planar_pose(truth.pose.pose), pose_msg=truth, status=status)


def main() -> None:
    init_node("move_base")
    try:
        bridge_tolerance = float(rospy.get_param("sim_bridge/episode/goal_tolerance", EpisodeParams.goal_tolerance))
        params = ros_params.load(MoveBaseServerParams, "~",
                                 MoveBaseServerParams(goal_tolerance=server_goal_tolerance(bridge_tolerance)))
        if params.planner == "baseline":
            driver: Any = BaselineDriver()
        elif params.planner == "policy":
            if not params.policy:
                raise ros_params.ParamError("~planner policy needs ~policy: the path of an actor.pt or checkpoint.pt")
            driver = PolicyDriver(params.policy, params.config)
        else:
            raise ros_params.ParamError(f"~planner must be baseline or policy, got '{params.planner}'")
    except (ValueError, OSError) as exc:  # ParamError, WorldError and a bad actor file are ValueErrors
        rospy.logfatal("move_base_server: %s", exc)
        raise SystemExit(1)
    MoveBaseServerNode(params, driver)
    rospy.spin()
