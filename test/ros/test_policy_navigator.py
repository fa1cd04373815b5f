#!/usr/bin/env python3
"""policy_navigator_node with a trained policy on the realtime bridge: a goal reached through the move_base action,
RViz's move_base_simple/goal preempted by a cancel, a goal in a frame tf does not know, a scan that never comes,
comes late, from a scanner too narrow for the policy or without a frame."""

import math
import threading
import time
import unittest

import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseStamped, Twist
from sensor_msgs.msg import LaserScan

from bridge_client import LatestMessages, action_client, move_base_goal, start_episode  # test/ros/bridge_client.py
from wall_clock import TIMEOUT, WARM_UP_TIMEOUT, wait_for  # test/ros/wall_clock.py

from rl_slam.eval.targets import targets_for
from rl_slam.msg import EpisodeStatus
from rl_slam.sim.robot import ROSBOT
from rl_slam.sim.world import load_world
from rl_slam.srv import ResetEpisode

SHORT_PAIR = 81
"""An Env-1 target the committed policy reached in 42 actions in its evaluation."""
LONGER_PAIR = 1
"""One it needed 189 actions for: time to cancel it mid-way."""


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

    def start_episode(self, pair):
        """The bridge's episode at the pair's start with its goal (the bridge holds the robot once it is reached)."""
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
        self.assertEqual(self.latest["status"].outcome, EpisodeStatus.REACHED)  # the true pose is there too
        self.assertGreater(len(feedback), 10)
        self.assertEqual(feedback[-1].base_position.header.frame_id, "odom")
        self.assertTrue(wait_for(self.stopped), "no zero velocity at the goal")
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

    def test_without_a_usable_scan_a_goal_is_aborted_and_says_why(self):
        """The second navigator's scan topic: silent, then an old scan, then fresh ones of a 90-degree scanner, with
        and then without a frame."""
        client = action_client("silent/move_base", WARM_UP_TIMEOUT)
        fake_scan = rospy.Publisher("nobody/scan", LaserScan, queue_size=1, latch=True)

        def aborted_with(text):
            """A goal is aborted with `text`; retried while the navigator still holds the scan before (messages
            to a node take a moment, and a new subscriber's first ones longer)."""
            def answer():
                client.send_goal(move_base_goal((1.0, 0.0), "odom"))
                self.assertTrue(wait_for(lambda: client.get_state() == GoalStatus.ABORTED, TIMEOUT))
                return client.get_goal_status_text()

            said = answer()
            for _ in range(int(WARM_UP_TIMEOUT / 0.5)):
                if text in said:
                    break
                time.sleep(0.5)
                said = answer()
            self.assertIn(text, said)

        aborted_with("no message on /nobody/scan yet")
        narrow = LaserScan(angle_min=-math.pi / 4.0, angle_increment=math.pi / 180.0, range_min=0.1, range_max=8.0,
                           ranges=[1.0] * 91)
        narrow.header.frame_id = "laser"
        narrow.header.stamp = rospy.Time.now() - rospy.Duration(1.0)
        fake_scan.publish(narrow)
        aborted_with("s old (input_timeout 0.5 s)")
        stop_publishing = threading.Event()

        def publish_fresh():  # every 0.1 s of wall clock, stamped with the (realtime) simulated time
            while not stop_publishing.is_set():
                narrow.header.stamp = rospy.Time.now()
                fake_scan.publish(narrow)
                stop_publishing.wait(0.1)

        publisher = threading.Thread(target=publish_fresh, daemon=True)
        publisher.start()
        try:
            aborted_with("covers 20 of the policy's 40 beams")
            narrow.header.frame_id = ""
            aborted_with("scan on /nobody/scan: an empty frame_id, where a frame tf links to base_link is needed")
        finally:
            stop_publishing.set()
            publisher.join()


if __name__ == "__main__":
    rostest.rosrun("rl_slam", "policy_navigator_test", PolicyNavigatorTest)
