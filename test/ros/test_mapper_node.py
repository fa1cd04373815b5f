#!/usr/bin/env python3
"""mapper_node behind the simulator bridge: it publishes map, map -> odom, the posterior and a correction per scan,
and serves dynamic_map, ~reset (which the bridge calls when it loads another world), ~set_initial_pose, and
~get_state / ~set_state."""

import math
import re
import shutil
import subprocess
import tempfile
import threading
import unittest
from pathlib import Path

import dynamic_reconfigure.client
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import Point, Pose2D, PoseWithCovarianceStamped, Twist
from nav_msgs.msg import OccupancyGrid, Odometry
from nav_msgs.srv import GetMap
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from wall_clock import TIMEOUT, repeat_until, wait_for  # test/ros/wall_clock.py

from rl_slam.agent.ddpg import DDPGAgent
from rl_slam.agent.params import DDPGParams
from rl_slam.env.rbpf_map import RbpfMap
from rl_slam.msg import EpisodeStatus, MapCorrection, MapPosterior
from rl_slam.srv import GetMapperState, LoadWorld, ResetEpisode, ResetEpisodeRequest, SetInitialPose, \
    SetMapperState

START = ResetEpisodeRequest(set_start=True, start=Pose2D(-2.0, -1.2, 0.0), set_goal=True, goal=Point(2.3, 1.6, 0.0))
# Topics with a message every step (the map and the posterior come at intervals).
PER_STEP_TOPICS = ("sim_bridge/episode_status", "sim_bridge/ground_truth", "scan", "mapper/map_correction")


def mapper_state(action, path):
    return subprocess.run(["rosrun", "rl_slam", "mapper_state", action, str(path)], capture_output=True, text=True,
                          timeout=TIMEOUT)


class MapperNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("mapper_node_test")
        cls.latest = {}
        cls.history = {}
        cls.lock = threading.Lock()
        subscribers = [rospy.Subscriber(name, kind, cls._store, callback_args=name, queue_size=10)
                       for name, kind in (("map", OccupancyGrid), ("mapper/map_posterior", MapPosterior),
                                          ("mapper/entropy", Float64), ("sim_bridge/episode_status", EpisodeStatus),
                                          ("sim_bridge/ground_truth", Odometry), ("scan", LaserScan),
                                          ("mapper/map_correction", MapCorrection))]
        cls.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=10)
        rospy.wait_for_service("sim_bridge/reset_episode", timeout=TIMEOUT)
        rospy.wait_for_service("mapper/reset", timeout=TIMEOUT)
        cls.reset_episode = rospy.ServiceProxy("sim_bridge/reset_episode", ResetEpisode)
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)
        # Messages published before a subscriber connects are lost, and a rospy subscriber counts a connection
        # before it is made (wall_clock.WARM_UP_TIMEOUT): a lost command would stall the lockstep bridge. Step and
        # reset until every per-step topic has delivered.
        assert wait_for(lambda: cls.cmd_pub.get_num_connections() > 0
                        and all(s.get_num_connections() > 0 for s in subscribers))
        assert repeat_until(lambda: all(name in cls.latest for name in PER_STEP_TOPICS),
                            lambda: (cls.reset_episode(START), cls.cmd_pub.publish(Twist()))), \
            f"topics never delivered: {sorted(set(PER_STEP_TOPICS) - set(cls.latest))}"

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

    def start_in_step_with_the_mapper(self):
        """A new episode, once the mapper has corrected its first scan."""
        self.start()
        self.assertTrue(wait_for(lambda: self.get("sim_bridge/episode_status").step == 0))
        reset = self.get("sim_bridge/episode_status").header.stamp
        self.assertTrue(wait_for(lambda: self.get("mapper/map_correction").header.stamp == reset))

    def drive_in_step_with_the_mapper(self, steps, v=0.2, w=0.4):
        """Each step once the mapper has corrected the last one, as reward_server_node keeps training: driven
        faster, a busy mapper may drop scans from its queue of 5. Returns the last step's stamp."""
        for _ in range(steps):
            self.drive(1, v, w)
            step = self.get("sim_bridge/episode_status").header.stamp
            self.assertTrue(wait_for(lambda: self.get("mapper/map_correction").header.stamp == step),
                            f"no correction for the scan at {step.to_sec():.2f}; the latest is at "
                            f"{self.get('mapper/map_correction').header.stamp.to_sec():.2f}")
        return step

    @staticmethod
    def distance(transform, truth):
        return math.hypot(transform.translation.x - truth.pose.pose.position.x,
                          transform.translation.y - truth.pose.pose.position.y)

    def filter_error(self, truth):
        """Distance (m) of the filter's base_link in map from the true pose at the same stamp."""
        self.assertTrue(wait_for(lambda: self.tf_buffer.can_transform("map", "base_link", truth.header.stamp)),
                        "no map -> base_link")
        return self.distance(self.tf_buffer.lookup_transform("map", "base_link", truth.header.stamp).transform, truth)

    def start(self):
        response = self.reset_episode(START)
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

        # The filter's pose (map -> odom -> base_link) follows the truth while the odometry drifts.
        self.assertLess(self.filter_error(self.get("sim_bridge/ground_truth")), 0.1)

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

    def test_4_teleporting_resets_do_not_lose_the_filter(self):
        # Each reset puts the robot metres away and restarts its odometry there; the bridge tells the mapper
        # (~set_initial_pose), which must go on tracking in the map it has (without it, the filter is lost within a few
        # episodes and the shaped reward's goal distance with it).
        starts = [Pose2D(2.2, -1.5, 2.5), Pose2D(-2.2, 1.5, -0.7), Pose2D(1.0, 1.6, -2.0), Pose2D(-0.5, -1.5, 1.2),
                  Pose2D(2.3, 0.2, 3.0), Pose2D(-2.3, -0.3, 0.3)]
        for start in starts:
            response = self.reset_episode(ResetEpisodeRequest(set_start=True, start=start, set_goal=True,
                                                              goal=Point(0.0, 0.2, 0.0)))
            self.assertTrue(response.success, response.message)
            self.drive(100, v=0.15, w=0.6)  # the odometry's heading drifts: see mapper_node.test
            error = self.filter_error(self.get("sim_bridge/ground_truth"))
            self.assertLess(error, 0.1, f"filter {error:.2f} m off after a reset to {start}")

    def test_5_bad_initial_poses_are_ignored(self):
        publisher = rospy.Publisher("initialpose", PoseWithCovarianceStamped, queue_size=2)
        self.assertTrue(wait_for(lambda: publisher.get_num_connections() > 0))  # the mapper
        self.start()  # a known pose, whatever the tests before did: 0.8 m from the bottom wall
        in_odom = PoseWithCovarianceStamped()
        in_odom.header.frame_id = "odom"
        in_odom.pose.pose.position.x, in_odom.pose.pose.orientation.w = 1.5, 1.0
        not_finite = PoseWithCovarianceStamped()
        not_finite.header.frame_id = "map"
        not_finite.pose.pose.position.x, not_finite.pose.pose.orientation.w = float("nan"), 1.0
        for pose in (in_odom, not_finite):
            publisher.publish(pose)
            self.drive(10, v=0.1, w=0.5)
            self.assertLess(self.filter_error(self.get("sim_bridge/ground_truth")), 0.1)
        # A good pose sent after them on the same connection is taken, so they arrived and were ignored, not lost:
        # 1 m further along the bottom wall (+x), where the scan fits that wall as well: the matcher, which pulls a
        # pose to where its scan fits, has nothing to pull it back along the wall with; then back on the robot.
        truth = self.get("sim_bridge/ground_truth")
        for offset, taken in ((1.0, lambda error: error > 0.5), (0.0, lambda error: error < 0.1)):
            good = PoseWithCovarianceStamped()
            good.header.frame_id = "map"
            good.pose.pose.position.x = truth.pose.pose.position.x + offset
            good.pose.pose.position.y = truth.pose.pose.position.y
            good.pose.pose.orientation = truth.pose.pose.orientation
            publisher.publish(good)
            self.drive(3, v=0.0, w=0.0)
            error = self.filter_error(self.get("sim_bridge/ground_truth"))
            self.assertTrue(taken(error), f"filter {error:.2f} m from the truth after a pose {offset} m from it")

        set_initial_pose = rospy.ServiceProxy("mapper/set_initial_pose", SetInitialPose)
        for pose, reason in ((in_odom, "it must be in 'map'"), (not_finite, "non-finite")):
            answer = set_initial_pose(pose)
            self.assertFalse(answer.success)
            self.assertIn(reason, answer.message)

    def test_5a_a_saved_state_brings_the_map_back(self):
        get_state = rospy.ServiceProxy("mapper/get_state", GetMapperState)
        set_state = rospy.ServiceProxy("mapper/set_state", SetMapperState)
        saved = get_state()  # the map of the drives so far
        self.assertTrue(saved.success, saved.message)
        refused = set_state(state=b"not a state")
        self.assertFalse(refused.success)
        self.assertIn("not a saved mapper state", refused.message)
        # The same through `rosrun rl_slam mapper_state` and a file (nothing moved meanwhile: the same bytes).
        folder = Path(tempfile.mkdtemp(prefix="mapper_state_"))
        self.addCleanup(shutil.rmtree, folder, ignore_errors=True)
        written = mapper_state("save", folder / "map.state")
        self.assertEqual(written.returncode, 0, written.stderr)
        self.assertEqual((folder / "map.state").read_bytes(), saved.state)
        (folder / "junk.state").write_bytes(b"junk")
        junk = mapper_state("load", folder / "junk.state")
        self.assertEqual(junk.returncode, 1)
        self.assertEqual(len(junk.stderr.strip().splitlines()), 1, junk.stderr)
        self.assertTrue(junk.stderr.startswith(f"mapper_state: {folder / 'junk.state'}: not a mapper's state, a "
                                               f"ROS-free run's map or a checkpoint"), junk.stderr)

        self.assertTrue(rospy.ServiceProxy("mapper/reset", Trigger)().success)
        with self.lock:
            self.history["mapper/map_posterior"] = []
        self.start()
        self.drive(5)  # a new map, of what the start pose sees
        self.assertTrue(wait_for(lambda: self.history["mapper/map_posterior"]))
        with self.lock:
            new_map = self.history["mapper/map_posterior"][-1]
            self.history["mapper/map_posterior"] = []
        loaded = mapper_state("load", folder / "map.state")
        self.assertEqual(loaded.returncode, 0, loaded.stderr)
        self.assertGreater(int(re.search(r"(\d+) scans integrated", loaded.stdout).group(1)), 50, loaded.stdout)
        self.assertTrue(wait_for(lambda: self.history["mapper/map_posterior"]), "no posterior after the load")
        with self.lock:
            loaded_map = self.history["mapper/map_posterior"][0]
        self.assertGreater(loaded_map.sequence, new_map.sequence)
        self.assertGreater(len(loaded_map.occupied_x), len(new_map.occupied_x))
        # Elsewhere in the room: the bridge's initial pose places the robot in the loaded map, which tracks it.
        response = self.reset_episode(ResetEpisodeRequest(set_start=True, start=Pose2D(2.2, -1.5, 2.5),
                                                          set_goal=True, goal=Point(0.0, 0.2, 0.0)))
        self.assertTrue(response.success, response.message)
        self.drive(50, v=0.15, w=0.6)
        self.assertLess(self.filter_error(self.get("sim_bridge/ground_truth")), 0.1)

    def test_5b_a_ros_free_runs_map_or_a_checkpoints_loads_too(self):
        saved = rospy.ServiceProxy("mapper/get_state", GetMapperState)()
        self.assertTrue(saved.success, saved.message)
        folder = Path(tempfile.mkdtemp(prefix="mapper_state_"))
        self.addCleanup(shutil.rmtree, folder, ignore_errors=True)
        # The same filter as a ROS-free run keeps it (RbpfMap, with this node's options), and in checkpoints.
        live_map = RbpfMap(seed=1, particles=10)
        live_map.load_state(saved.state)
        (folder / "live_map.npz").write_bytes(live_map.save_state())
        agent = DDPGAgent(44, DDPGParams())
        agent.save(folder / "checkpoint.pt", {}, environment_state=live_map.save_state())
        agent.save(folder / "ros_checkpoint.pt", {}, environment_state=saved.state)
        agent.save(folder / "no_map.pt", {})
        self.assertTrue(rospy.ServiceProxy("mapper/reset", Trigger)().success)
        scans = None
        for name in ("live_map.npz", "checkpoint.pt", "ros_checkpoint.pt"):
            loaded = mapper_state("load", folder / name)
            self.assertEqual(loaded.returncode, 0, loaded.stderr)
            integrated = int(re.search(r"(\d+) scans integrated", loaded.stdout).group(1))
            self.assertEqual(integrated, scans or integrated, f"{name}: {loaded.stdout}")
            self.assertGreater(integrated, 50, loaded.stdout)
            scans = integrated
        refused = mapper_state("load", folder / "no_map.pt")
        self.assertEqual(refused.returncode, 1)
        self.assertEqual(refused.stderr.strip(), f"mapper_state: {folder / 'no_map.pt'}: a checkpoint without a map "
                                                 f"(its run trained on the true map or none)")
        self.assertEqual(rospy.ServiceProxy("mapper/get_state", GetMapperState)().state, saved.state)

    def test_6_one_correction_per_scan(self):
        self.start_in_step_with_the_mapper()
        with self.lock:
            self.history["scan"], self.history["mapper/map_correction"] = [], []
        step = self.drive_in_step_with_the_mapper(30, v=0.2, w=0.3)
        self.assertTrue(wait_for(lambda: self.get("scan").header.stamp == step))
        with self.lock:
            scans = [m.header.stamp for m in self.history["scan"]]
            corrections = list(self.history["mapper/map_correction"])
        self.assertEqual([c.header.stamp for c in corrections], scans)
        self.assertTrue(any(c.integrated for c in corrections))
        latest = corrections[-1]
        self.assertEqual(latest.posterior_sequence, self.get("mapper/map_posterior").sequence)
        on_tf_stamp = latest.header.stamp + rospy.Duration(0.1)  # ~transform_tolerance, default 0.1 s
        self.assertTrue(wait_for(lambda: self.tf_buffer.can_transform("map", "odom", on_tf_stamp)))
        on_tf = self.tf_buffer.lookup_transform("map", "odom", on_tf_stamp).transform
        self.assertAlmostEqual(on_tf.translation.x, latest.map_to_odom.x, places=6)
        self.assertAlmostEqual(on_tf.translation.y, latest.map_to_odom.y, places=6)

    def test_7_mapper_probe_scores_the_running_filter(self):
        probe = subprocess.Popen(["rosrun", "rl_slam", "mapper_probe", "--duration", str(TIMEOUT)],
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        listening = probe.stdout.readline()  # once connected to all three topics: no step is lost from here on
        if listening.strip() != "mapper_probe: listening":
            self.fail(listening + probe.communicate(timeout=TIMEOUT)[0])
        self.start_in_step_with_the_mapper()
        self.drive_in_step_with_the_mapper(100)  # every step corrected: the probe must score them all
        output, _ = probe.communicate(timeout=TIMEOUT)  # it ends 5 s after the last correction
        self.assertEqual(probe.returncode, 0, output)
        steps = int(re.search(r"(\d+) steps in", output).group(1))
        filter_median = float(re.search(r"filter ([\d.]+) /", output).group(1))
        self.assertGreaterEqual(steps, 100, output)
        self.assertLess(filter_median, 0.1, output)

    def test_8_loading_a_world_starts_a_new_map(self):
        self.assertGreater(self.get("mapper/map_posterior").sequence, 1)  # the map of Env-2 so far
        with self.lock:
            self.history["mapper/map_posterior"] = []
        response = rospy.ServiceProxy("sim_bridge/load_world", LoadWorld)(world="Env-3")
        self.assertTrue(response.success, response.message)
        self.drive(3, v=0.0, w=0.3)  # turning in place: no collision wherever the episode starts
        self.assertTrue(wait_for(lambda: self.history["mapper/map_posterior"]))
        with self.lock:
            sequences = [m.sequence for m in self.history["mapper/map_posterior"]]
        self.assertEqual(sequences, list(range(1, len(sequences) + 1)))


if __name__ == "__main__":
    rostest.rosrun("rl_slam", "mapper_node_test", MapperNodeTest)
