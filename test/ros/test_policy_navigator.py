#!/usr/bin/env python3
"""policy_navigator_node with a trained policy on the realtime bridge: a goal reached through the move_base action,
RViz's move_base_simple/goal preempted by a cancel, a goal in a frame tf does not know, goals the map says cannot be
reached, a scan that never comes, comes late, from a scanner too narrow for the policy or without a frame, and one
that puts an obstacle all around the robot."""

import contextlib
import math
import threading
import time
import unittest

import numpy as np

import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import LaserScan

from bridge_client import LatestMessages, action_client, move_base_goal, start_episode  # test/ros/bridge_client.py
from wall_clock import TIMEOUT, WARM_UP_TIMEOUT, wait_for  # test/ros/wall_clock.py

from rl_slam.eval.targets import targets_for
from rl_slam.msg import EpisodeStatus
from rl_slam.nodes.policy_navigator import PolicyNavigatorParams
from rl_slam.sim.robot import ROSBOT
from rl_slam.sim.world import load_world
from rl_slam.srv import ResetEpisode

SHORT_PAIR = 81
"""An Env-1 target the committed policy reached in 42 actions in its evaluation."""
LONGER_PAIR = 1
"""One it needed 189 actions for: time to cancel it mid-way."""
MAP_RESOLUTION = 0.05
BRAKING_M = 0.035
"""The ROSbot's travel while it stops from 0.25 m/s at 1 m/s^2 (3.1 cm)."""


def true_map(world):
    """The world's interior as an OccupancyGrid in the map frame (100: an obstacle's cell, 0: free)."""
    occupied = world.occupancy_grid(MAP_RESOLUTION)
    grid = OccupancyGrid()
    grid.header.frame_id = "map"
    grid.info.resolution = MAP_RESOLUTION
    grid.info.height, grid.info.width = occupied.shape
    grid.info.origin.position.x, grid.info.origin.position.y = -world.size[0] / 2.0, -world.size[1] / 2.0
    grid.info.origin.orientation.w = 1.0
    grid.data = np.where(occupied, 100, 0).astype(int).ravel().tolist()
    return grid


def scan_around(robot, clearance, beams=360):
    """A 360-degree scan from the laser mount whose every return lies `clearance` outside the robot's footprint."""
    mount_x, mount_y = robot.laser_offset[:2]
    half_x, half_y = robot.length / 2.0 + clearance, robot.width / 2.0 + clearance
    angles = -math.pi + 2.0 * math.pi * np.arange(beams) / beams
    ranges = []
    for angle in angles:
        dx, dy = math.cos(angle), math.sin(angle)
        exits = [(math.copysign(half_x, dx) - mount_x) / dx if abs(dx) > 1e-12 else math.inf,
                 (math.copysign(half_y, dy) - mount_y) / dy if abs(dy) > 1e-12 else math.inf]
        ranges.append(min(exits))
    return LaserScan(angle_min=-math.pi, angle_increment=2.0 * math.pi / beams, range_min=0.05, range_max=8.0,
                     ranges=ranges)


class PolicyNavigatorTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("policy_navigator_test")
        cls.targets = targets_for(load_world("Env-1"), ROSBOT)
        cls.latest = LatestMessages()
        cls.latest.subscribe("sim_bridge/episode_status", EpisodeStatus, "status")
        cls.latest.subscribe("cmd_vel", Twist, "cmd_vel")
        cls.latest.subscribe("policy_navigator/policy_scan", LaserScan, "policy_scan")
        rospy.wait_for_service("sim_bridge/reset_episode", timeout=WARM_UP_TIMEOUT)
        cls.reset = rospy.ServiceProxy("sim_bridge/reset_episode", ResetEpisode)
        cls.client = action_client("move_base", WARM_UP_TIMEOUT)
        cls.simple_goal = rospy.Publisher("move_base_simple/goal", PoseStamped, queue_size=1, latch=True)
        cls.world_map = rospy.Publisher("map", OccupancyGrid, queue_size=1, latch=True)
        cls.world_map.publish(true_map(load_world("Env-1")))
        cls.silent = action_client("silent/move_base", WARM_UP_TIMEOUT)
        cls.fake_scan = rospy.Publisher("nobody/scan", LaserScan, queue_size=1, latch=True)

    def start_episode(self, pair):
        """The bridge's episode at the pair's start with its goal (an episode that ends only at a collision)."""
        start_episode(self.reset, self.latest, pair, WARM_UP_TIMEOUT)

    def stopped(self):
        twist = self.latest.get("cmd_vel")
        return twist is not None and (twist.linear.x, twist.angular.z) == (0.0, 0.0)

    def test_a_goal_in_the_map_frame_is_reached(self):
        pair = self.targets.pairs[SHORT_PAIR]
        self.start_episode(pair)
        feedback, done = [], threading.Event()
        self.client.send_goal(move_base_goal(pair.goal, "map"), done_cb=lambda *_: done.set(), feedback_cb=feedback.append)
        self.assertTrue(wait_for(done.is_set, 60.0), "no result within 60 s")
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED, self.client.get_goal_status_text())
        self.assertIn("goal reached", self.client.get_goal_status_text())
        self.assertTrue(wait_for(self.stopped), "no zero velocity at the goal")
        # Odometry without drift: the true pose is there too, braking from at most 0.25 m/s at 1 m/s^2 included.
        tolerance = rospy.get_param("policy_navigator/goal_tolerance", PolicyNavigatorParams.goal_tolerance)
        self.assertLessEqual(self.latest["status"].goal_distance, tolerance + BRAKING_M)
        self.assertEqual(self.latest["status"].outcome, EpisodeStatus.RUNNING)
        self.assertGreater(len(feedback), 10)
        self.assertEqual(feedback[-1].base_position.header.frame_id, "odom")
        view = self.latest["policy_scan"]
        self.assertEqual((len(view.ranges), view.header.frame_id), (40, "base_link"))
        self.assertTrue(any(0.2 <= r <= 2.0 for r in view.ranges), "the policy saw no obstacle in Env-1")

    def test_a_simple_goal_drives_and_a_cancel_stops_the_robot(self):
        pair = self.targets.pairs[LONGER_PAIR]
        self.start_episode(pair)
        target = PoseStamped()
        target.header.frame_id = "map"
        target.pose.position.x, target.pose.position.y = pair.goal
        target.pose.orientation.w = 1.0
        self.simple_goal.publish(target)
        self.assertTrue(wait_for(lambda: self.latest.get("cmd_vel") is not None and not self.stopped()
                                 and self.latest["status"].step > 5), "the robot did not start")
        self.client.cancel_all_goals()
        self.assertTrue(wait_for(self.stopped), "no zero velocity after the cancel")
        self.assertEqual(self.latest["status"].outcome, EpisodeStatus.RUNNING)  # cancelled before the goal

    def test_a_goal_in_an_unknown_frame_is_aborted(self):
        self.client.send_goal(move_base_goal((1.0, 0.0), "nowhere"))
        self.assertTrue(wait_for(lambda: self.client.get_state() == GoalStatus.ABORTED, TIMEOUT))
        self.assertIn("no transform odom -> nowhere", self.client.get_goal_status_text())

    def test_a_goal_the_map_says_cannot_be_reached_is_refused(self):
        """Env-1's true map on `map`: a goal in a box, one beside a cylinder, one outside the room (the goals of
        the other tests are reached with this map there)."""
        self.aborted_with(self.client, (0.3, 0.4), "map", "the goal (0.30, 0.40) in map cannot be reached: it lies "
                                                          "in an occupied cell of the map on /map")
        self.aborted_with(self.client, (2.2, -0.88), "map", "an occupied cell of the map lies 0.0")
        self.aborted_with(self.client, (3.0, 0.0), "odom", "it lies outside the map (110 x 80 cells of 0.05 m)")

    def test_without_a_usable_scan_or_with_an_obstacle_all_around_a_goal_is_aborted_and_says_why(self):
        """The second navigator's scan topic: silent, then an old scan, then fresh ones of a 90-degree scanner, with
        and then without a frame; last, a 360-degree scan with an obstacle 1 cm from the footprint all around:
        whatever the policy commands, the collision guard stops it."""
        self.aborted_with(self.silent, (1.0, 0.0), "odom", "no message on /nobody/scan yet")
        narrow = LaserScan(angle_min=-math.pi / 4.0, angle_increment=math.pi / 180.0, range_min=0.1, range_max=8.0,
                           ranges=[1.0] * 91)
        narrow.header.frame_id = "laser"
        narrow.header.stamp = rospy.Time.now() - rospy.Duration(1.0)
        self.fake_scan.publish(narrow)
        self.aborted_with(self.silent, (1.0, 0.0), "odom", "s old (input_timeout 0.5 s)")
        with self.publishing(narrow):
            self.aborted_with(self.silent, (1.0, 0.0), "odom", "covers 20 of the policy's 40 beams")
            narrow.header.frame_id = ""
            self.aborted_with(self.silent, (1.0, 0.0), "odom",
                              "scan on /nobody/scan: an empty frame_id, where a frame tf links to base_link is needed")
        ring = scan_around(ROSBOT, 0.01)
        ring.header.frame_id = "laser"
        with self.publishing(ring):
            self.aborted_with(self.silent, (1.0, 0.0), "odom", "stopped before a collision: the command (")
        self.assertIn("would bring the footprint within 0.01 m of the scan return at",
                      self.silent.get_goal_status_text())

    def aborted_with(self, client, goal, frame, text):
        """A goal is aborted with `text`; retried while the navigator still holds the scan or map before (messages
        to a node take a moment, and a new subscriber's first ones longer)."""
        def answer():
            client.send_goal(move_base_goal(goal, frame))
            self.assertTrue(wait_for(lambda: client.get_state() == GoalStatus.ABORTED, TIMEOUT))
            return client.get_goal_status_text()

        said = answer()
        for _ in range(int(WARM_UP_TIMEOUT / 0.5)):
            if text in said:
                break
            time.sleep(0.5)
            said = answer()
        self.assertIn(text, said)

    @contextlib.contextmanager
    def publishing(self, scan):
        """`scan` on the second navigator's scan topic every 0.1 s of wall clock, stamped with the (realtime)
        simulated time."""
        stop_publishing = threading.Event()

        def publish_fresh():
            while not stop_publishing.is_set():
                scan.header.stamp = rospy.Time.now()
                self.fake_scan.publish(scan)
                stop_publishing.wait(0.1)

        publisher = threading.Thread(target=publish_fresh, daemon=True)
        publisher.start()
        try:
            yield
        finally:
            stop_publishing.set()
            publisher.join()


if __name__ == "__main__":
    rostest.rosrun("rl_slam", "policy_navigator_test", PolicyNavigatorTest)
