#!/usr/bin/env python3
"""mapper_node behind the simulator bridge: it publishes map, map -> odom and the posterior, and serves
dynamic_map and ~reset."""

import math
import threading
import unittest

import dynamic_reconfigure.client
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import Point, Pose2D, Twist
from nav_msgs.msg import OccupancyGrid
from nav_msgs.srv import GetMap
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from wall_clock import TIMEOUT, wait_for  # test/ros/wall_clock.py

from rl_slam.msg import EpisodeStatus, MapPosterior
from rl_slam.srv import ResetEpisode, ResetEpisodeRequest



class MapperNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("mapper_node_test")
        cls.latest = {}
        cls.history = {}
        cls.lock = threading.Lock()
        for name, kind in (("map", OccupancyGrid), ("mapper/map_posterior", MapPosterior),
                           ("mapper/entropy", Float64), ("sim_bridge/episode_status", EpisodeStatus)):
            rospy.Subscriber(name, kind, cls._store, callback_args=name, queue_size=10)
        cls.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=10)
        rospy.wait_for_service("sim_bridge/reset_episode", timeout=TIMEOUT)
        rospy.wait_for_service("mapper/reset", timeout=TIMEOUT)
        cls.reset_episode = rospy.ServiceProxy("sim_bridge/reset_episode", ResetEpisode)
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)
        assert wait_for(lambda: cls.cmd_pub.get_num_connections() > 0)

    @classmethod
    def _store(cls, msg, name):
        with cls.lock:
            cls.latest[name] = msg
            cls.history.setdefault(name, []).append(msg)

    def get(self, name):
        with self.lock:
            return self.latest.get(name)

    def drive(self, steps, v=0.2, w=0.4):
        for _ in range(steps):
            before = self.get("sim_bridge/episode_status")
            self.cmd_pub.publish(Twist(linear=Point(v, 0, 0), angular=Point(0, 0, w)))
            self.assertTrue(wait_for(lambda: self.get("sim_bridge/episode_status") is not before))

    def start(self):
        response = self.reset_episode(ResetEpisodeRequest(set_start=True, start=Pose2D(-2.0, -1.2, 0.0),
                                                          set_goal=True, goal=Point(2.3, 1.6, 0.0)))
        self.assertTrue(response.success, response.message)

    def test_1_map_posterior_and_transform(self):
        self.start()
        self.drive(150)  # a slow circle: several integrated scans
        self.assertTrue(wait_for(lambda: self.get("map") is not None), "no map")
        grid = self.get("map")
        self.assertEqual(grid.header.frame_id, "map")
        self.assertAlmostEqual(grid.info.resolution, 0.05, places=5)
        # The room is 5.5 x 4 m: the map covers a good part of it, and not much more.
        self.assertGreater(grid.info.width * 0.05, 3.0)
        self.assertLess(grid.info.width * 0.05, 9.0)
        occupied = sum(1 for v in grid.data if v == 100)
        free = sum(1 for v in grid.data if v == 0)
        self.assertGreater(occupied, 100)
        self.assertGreater(free, 10 * occupied / 4)

        self.assertTrue(wait_for(lambda: self.get("mapper/map_posterior") is not None), "no posterior")
        posterior = self.get("mapper/map_posterior")
        self.assertGreaterEqual(posterior.sequence, 1)
        self.assertTrue(0.5 <= posterior.map_confidence <= 1.0)
        self.assertEqual(len(posterior.occupied_x), len(posterior.occupied_y))
        self.assertGreater(len(posterior.occupied_x), 100)
        # Occupied cells lie on the room's walls and obstacles: inside the room's outline (+ a margin).
        self.assertLess(max(abs(x) for x in posterior.occupied_x), 3.3)
        self.assertLess(max(abs(y) for y in posterior.occupied_y), 2.6)
        self.assertTrue(wait_for(lambda: self.get("mapper/entropy") is not None))

        stamp = self.get("sim_bridge/episode_status").header.stamp
        self.assertTrue(wait_for(lambda: self.tf_buffer.can_transform("map", "odom", stamp)), "no map -> odom")
        correction = self.tf_buffer.lookup_transform("map", "odom", stamp).transform.translation
        self.assertLess(math.hypot(correction.x, correction.y), 0.5)

        # The mapper may still integrate the last scans of the drive: the service must settle on the
        # map last published on the topic.
        dynamic_map = rospy.ServiceProxy("dynamic_map", GetMap)
        self.assertTrue(wait_for(lambda: dynamic_map().map.info == self.get("map").info),
                        "dynamic_map does not answer the published map")

    def test_2_reset_starts_a_new_map(self):
        response = rospy.ServiceProxy("mapper/reset", Trigger)()
        self.assertTrue(response.success)
        with self.lock:
            self.history["mapper/map_posterior"] = []
        self.start()
        self.drive(20)
        self.assertTrue(wait_for(lambda: self.history["mapper/map_posterior"]))
        with self.lock:
            sequences = [m.sequence for m in self.history["mapper/map_posterior"]]
        self.assertEqual(sequences, list(range(1, len(sequences) + 1)))


    def test_3_reconfigure_changes_tunable_parameters_while_mapping(self):
        client = dynamic_reconfigure.client.Client("mapper", timeout=TIMEOUT)
        config = client.update_configuration({"linearUpdate": 0.1, "srr": 0.05})
        self.assertAlmostEqual(config["linearUpdate"], 0.1)
        self.assertAlmostEqual(rospy.get_param("mapper/srr"), 0.05)
        with self.lock:
            self.history["mapper/entropy"] = []
        self.drive(30, v=0.2, w=0.0)  # 0.6 m straight: several scans at the new 0.1 m threshold
        self.assertTrue(wait_for(lambda: len(self.history["mapper/entropy"]) >= 3))


if __name__ == "__main__":
    rostest.rosrun("rl_slam", "mapper_node_test", MapperNodeTest)
