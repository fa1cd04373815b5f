"""demo_driver_node: a reactive goal seeker that drives the simulated robot, to show the bridge working before a
policy exists. It sees what a policy sees (agent_scan, odom, the goal), steers towards the goal and turns away
from whatever is close ahead. It is a demo, not a baseline."""

from __future__ import annotations

import math
from typing import Optional

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan

from rl_slam.env.nav_env import goal_polar
from rl_slam.msg import EpisodeStatus
from rl_slam.nodes.geometry import planar_pose
from rl_slam.nodes.start import init_node


class DemoDriverNode:
    MAX_SPEED = 0.25  # m/s, the paper's action limit
    MAX_TURN = 1.0  # rad/s
    SLOW_DOWN = 0.6  # m: free space ahead below which the robot slows and turns away
    STOP = 0.25  # m
    HALF_WIDTH = 0.2  # m: half the ROSbot's width plus a margin

    def __init__(self) -> None:
        self._odom: Optional[Odometry] = None
        self._goal: Optional[PoseStamped] = None
        self._episode = -1
        self._results = {EpisodeStatus.REACHED: 0, EpisodeStatus.COLLIDED: 0, EpisodeStatus.TIMED_OUT: 0}
        self._cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber("odom", Odometry, self._on_odom, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber("sim_bridge/goal", PoseStamped, self._on_goal, queue_size=1)
        rospy.Subscriber("sim_bridge/episode_status", EpisodeStatus, self._on_status, queue_size=10)
        rospy.Subscriber("agent_scan", LaserScan, self._on_scan, queue_size=1, tcp_nodelay=True)

    def _on_odom(self, msg: Odometry) -> None:
        self._odom = msg

    def _on_goal(self, msg: PoseStamped) -> None:
        self._goal = msg

    def _on_status(self, msg: EpisodeStatus) -> None:
        if msg.outcome in self._results and msg.episode != self._episode:
            self._episode = msg.episode
            self._results[msg.outcome] += 1
            done = sum(self._results.values())
            rospy.loginfo("demo_driver: episode %d %s after %d steps | reached %d/%d, collided %d, timed out %d",
                          msg.episode, {1: "reached", 2: "collided", 3: "timed out"}[msg.outcome], msg.step,
                          self._results[EpisodeStatus.REACHED], done, self._results[EpisodeStatus.COLLIDED],
                          self._results[EpisodeStatus.TIMED_OUT])

    def _on_scan(self, scan: LaserScan) -> None:
        if self._odom is None or self._goal is None:
            self._cmd_pub.publish(Twist())  # lockstep: a first command gets the first step going
            return
        ranges = np.nan_to_num(np.asarray(scan.ranges), nan=scan.range_max, posinf=scan.range_max,
                               neginf=scan.range_min)
        angles = scan.angle_min + np.arange(len(ranges)) * scan.angle_increment
        goal = self._goal.pose.position
        _, bearing = goal_polar(planar_pose(self._odom.pose.pose), (goal.x, goal.y))
        # Obstacle points in the robot's frame; "ahead" is the free length of the corridor the body sweeps.
        xs, ys = ranges * np.cos(angles), ranges * np.sin(angles)
        in_corridor = (np.abs(ys) < self.HALF_WIDTH) & (xs > 0.0)
        ahead = float(xs[in_corridor].min()) if in_corridor.any() else float(scan.range_max)
        turn = 1.5 * bearing
        if ahead < self.SLOW_DOWN or ranges.min() < self.STOP:
            left, right = ranges[angles > 0].mean(), ranges[angles < 0].mean()
            turn = self.MAX_TURN if left > right else -self.MAX_TURN
        speed = self.MAX_SPEED * float(np.clip((ahead - self.STOP) / (self.SLOW_DOWN - self.STOP), 0.0, 1.0))
        speed *= max(0.0, math.cos(bearing))
        cmd = Twist()
        cmd.linear.x = speed
        cmd.angular.z = float(np.clip(turn, -self.MAX_TURN, self.MAX_TURN))
        try:
            self._cmd_pub.publish(cmd)
        except rospy.ROSException:
            pass  # the node is shutting down


def main() -> None:
    init_node("demo_driver")
    DemoDriverNode()
    rospy.spin()
