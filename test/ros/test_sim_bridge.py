#!/usr/bin/env python3
"""sim_bridge_node on a real master: topics with their types and frames, tf, lockstep /clock, services."""

import math
import subprocess
import sys
import threading
import time
import unittest

import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import Point, Pose2D, PoseStamped, PoseWithCovarianceStamped, Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from visualization_msgs.msg import MarkerArray

from wall_clock import TIMEOUT, WARM_UP_TIMEOUT, repeat_until, wait_for  # test/ros/wall_clock.py

from rl_slam.msg import EpisodeStatus
from rl_slam.srv import LoadWorld, ResetEpisode, ResetEpisodeRequest


# A node of its own, so that its subscriptions are connections of their own; prints each topic's first stamp.
LATE_SUBSCRIBER = """
import sys, threading, rospy
from nav_msgs.msg import Odometry
from rl_slam.msg import EpisodeStatus
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
TOPICS = {"/clock": Clock, "scan": LaserScan, "agent_scan": LaserScan, "odom": Odometry,
          "sim_bridge/ground_truth": Odometry, "sim_bridge/episode_status": EpisodeStatus}
rospy.init_node("late_subscriber", anonymous=True)
stamps, arrived = {}, threading.Event()
def store(msg, topic):
    stamps.setdefault(topic, msg.clock if topic == "/clock" else msg.header.stamp)
    if len(stamps) == len(TOPICS):
        arrived.set()
subscribers = [rospy.Subscriber(topic, kind, store, topic) for topic, kind in TOPICS.items()]
if not arrived.wait(%.0f):
    sys.exit("late subscriber: nothing on " + ", ".join(sorted(set(TOPICS) - set(stamps))))
print(" ".join(str(stamps[topic].to_nsec()) for topic in TOPICS))
""" % WARM_UP_TIMEOUT


class SimBridgeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("sim_bridge_test")
        cls.latest = {}
        cls.clock_stamps = []
        cls.lock = threading.Lock()
        topics = {"scan": LaserScan, "agent_scan": LaserScan, "odom": Odometry,
                  "sim_bridge/ground_truth": Odometry, "sim_bridge/episode_status": EpisodeStatus,
                  "sim_bridge/goal": PoseStamped, "sim_bridge/markers": MarkerArray,
                  "initialpose": PoseWithCovarianceStamped}
        cls.subscribers = [rospy.Subscriber(name, kind, cls._store, callback_args=name, queue_size=100)
                           for name, kind in topics.items()]
        cls.subscribers.append(rospy.Subscriber("/clock", Clock, cls._on_clock, queue_size=1000))
        cls.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=10)
        rospy.wait_for_service("sim_bridge/reset_episode", timeout=TIMEOUT)
        cls.reset = rospy.ServiceProxy("sim_bridge/reset_episode", ResetEpisode, persistent=True)
        cls.load_world = rospy.ServiceProxy("sim_bridge/load_world", LoadWorld)
        # Messages published before a subscriber connects are lost, and a rospy subscriber counts a connection
        # before it is made (a failed connect is retried after 1, 2, 4... s): step and reset until every topic,
        # initialpose (sent only at resets) among them, has delivered.
        assert wait_for(lambda: cls.cmd_pub.get_num_connections() > 0)
        assert repeat_until(lambda: len(cls.latest) == len(topics) and cls.clock_stamps,
                            lambda: (cls.reset(ResetEpisodeRequest()), cls.cmd_pub.publish(Twist()))), \
            f"topics never delivered: {sorted(set(topics) - set(cls.latest))}, /clock: {bool(cls.clock_stamps)}"
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)

    @classmethod
    def _store(cls, msg, name):
        with cls.lock:
            cls.latest[name] = msg

    @classmethod
    def _on_clock(cls, msg):
        with cls.lock:
            cls.clock_stamps.append(msg.clock.to_nsec())

    def status(self):
        with self.lock:
            return self.latest.get("sim_bridge/episode_status")

    def step(self, v=0.1, w=0.0):
        """One lockstep step: publish a command, wait until the status of the next step arrives."""
        before = self.status()
        self.cmd_pub.publish(Twist(linear=Point(v, 0, 0), angular=Point(0, 0, w)))
        self.assertTrue(wait_for(lambda: self.status() is not before and self.status().header.stamp
                                 > before.header.stamp), "no episode_status after cmd_vel")
        return self.status()

    def start_episode(self, **fields):
        response = self.reset(ResetEpisodeRequest(**fields))
        self.assertTrue(response.success, response.message)
        self.assertTrue(wait_for(lambda: self.status() is not None and self.status().episode == response.episode
                                 and self.status().step == 0))
        return response

    def test_topics_types_and_frames(self):
        self.start_episode()
        self.step()
        with self.lock:
            latest = dict(self.latest)
        self.assertEqual(latest["scan"].header.frame_id, "laser")
        self.assertEqual(len(latest["scan"].ranges), 360)
        self.assertEqual(len(latest["agent_scan"].ranges), 40)
        self.assertAlmostEqual(latest["agent_scan"].angle_max - latest["agent_scan"].angle_min, math.pi, places=5)
        self.assertAlmostEqual(latest["agent_scan"].range_min, 0.2, places=5)
        self.assertAlmostEqual(latest["agent_scan"].range_max, 2.0, places=5)
        for ranges, scan in ((r, latest["agent_scan"]) for r in latest["agent_scan"].ranges):
            self.assertTrue(math.isinf(ranges) or scan.range_min <= ranges <= scan.range_max)
        self.assertEqual((latest["odom"].header.frame_id, latest["odom"].child_frame_id), ("odom", "base_link"))
        truth = latest["sim_bridge/ground_truth"]
        self.assertEqual((truth.header.frame_id, truth.child_frame_id), ("map", "base_link"))
        self.assertEqual(latest["sim_bridge/goal"].header.frame_id, "map")
        self.assertGreater(len(latest["sim_bridge/markers"].markers), 4)
        stamp = latest["odom"].header.stamp
        self.assertTrue(wait_for(lambda: self.tf_buffer.can_transform("odom", "base_link", stamp)))
        self.assertTrue(wait_for(lambda: self.tf_buffer.can_transform("base_link", "laser", rospy.Time(0))))

    def test_lockstep_advances_clock_by_one_control_period_per_step(self):
        self.start_episode()
        start = self.status().header.stamp.to_nsec()
        with self.lock:
            self.clock_stamps.clear()
        for i in range(1, 21):
            status = self.step(0.2, 0.3)
            self.assertEqual(status.header.stamp.to_nsec() - start, i * 100_000_000)
            self.assertTrue(status.mapper_scan)  # ~mapper_scan_every 1: a mapper scan with every step
        self.assertTrue(wait_for(lambda: len(self.clock_stamps) >= 20))
        with self.lock:
            stamps = list(self.clock_stamps)
        self.assertEqual([b - a for a, b in zip(stamps, stamps[1:])], [100_000_000] * (len(stamps) - 1))
        # Nothing moves while nobody commands.
        before = self.status()
        time.sleep(0.3)
        self.assertIs(self.status(), before)

    def test_lockstep_hands_a_late_subscriber_the_last_step(self):
        # Another process subscribes after the step, while nothing is commanded: in lockstep no further step comes,
        # so it has the step only if the bridge hands it on connecting.
        stamp = self.step().header.stamp
        late = subprocess.run([sys.executable, "-c", LATE_SUBSCRIBER], capture_output=True, text=True,
                              timeout=WARM_UP_TIMEOUT + 30)
        self.assertEqual(late.returncode, 0, late.stderr)
        self.assertEqual(late.stdout.split(), [str(stamp.to_nsec())] * 6)  # /clock, both scans, odom, truth, status
        self.assertEqual(self.status().header.stamp, stamp)  # nothing stepped meanwhile

    def test_reset_with_seed_repeats_the_episode(self):
        first = self.start_episode(reseed=True, seed=11)
        second = self.start_episode(reseed=True, seed=11)
        other = self.start_episode(reseed=True, seed=12)
        self.assertEqual((first.start, first.goal), (second.start, second.goal))
        self.assertNotEqual((first.start, first.goal), (other.start, other.goal))
        self.assertGreater(second.episode, first.episode)

    def test_reset_with_given_start_and_goal(self):
        response = self.start_episode(set_start=True, start=Pose2D(-2.3, 0.0, 0.0), set_goal=True,
                                      goal=Point(2.3, 0.0, 0.0))
        self.assertAlmostEqual(response.goal.x, 2.3)
        self.assertTrue(wait_for(lambda: "sim_bridge/ground_truth" in self.latest
                                 and abs(self.latest["sim_bridge/ground_truth"].pose.pose.position.x + 2.3) < 1e-6))
        # The teleport is announced to the mapper: the true start pose, in the room's frame, at the reset's stamp.
        reset_stamp = self.status().header.stamp
        self.assertTrue(wait_for(lambda: self._latest_initial_pose_x() == -2.3),
                        f"no initialpose at the start pose; the latest: {self.latest.get('initialpose')}")
        initial = self.latest["initialpose"]
        self.assertEqual(initial.header.stamp, reset_stamp)
        self.assertEqual(initial.header.frame_id, "map")
        self.assertAlmostEqual(initial.pose.pose.orientation.w, 1.0)

    def _latest_initial_pose_x(self):
        with self.lock:
            initial = self.latest.get("initialpose")
        return None if initial is None else round(initial.pose.pose.position.x, 6)

    def test_reset_refuses_goal_inside_obstacle_or_outside_room(self):
        before = self.start_episode()
        inside = self.reset(ResetEpisodeRequest(set_goal=True, goal=Point(-1.9, -0.9, 0.0)))  # an Env-1 box
        self.assertFalse(inside.success)
        self.assertIn("inside an obstacle", inside.message)
        outside = self.reset(ResetEpisodeRequest(set_goal=True, goal=Point(9.0, 0.0, 0.0)))
        self.assertFalse(outside.success)
        self.assertIn("outside the room", outside.message)
        self.assertEqual(self.status().episode, before.episode)  # the running episode is kept
        self.step()

    def test_non_finite_command_stops_the_robot(self):
        # A fixed start with open floor ahead: a random one (the episode index depends on how many resets set-up
        # took) can end the episode within these steps, and a finished episode counts no more steps.
        self.start_episode(set_start=True, start=Pose2D(-2.3, 0.0, 0.0), set_goal=True, goal=Point(2.3, 0.0, 0.0))
        for _ in range(5):
            self.step(0.25, 0.0)
        status = self.step(float("nan"), 0.0)
        self.assertEqual((status.step, status.outcome), (6, EpisodeStatus.RUNNING))
        for _ in range(3):
            self.step(float("inf"), float("nan"))
        with self.lock:
            self.assertEqual(self.latest["odom"].twist.twist.linear.x, 0.0)

    def test_load_world_refuses_unknown_world(self):
        response = self.load_world("no_such_world")
        self.assertFalse(response.success)
        self.assertIn("unknown world", response.message)


if __name__ == "__main__":
    rostest.rosrun("rl_slam", "sim_bridge_test", SimBridgeTest)
