#!/usr/bin/env python3
"""The move_base action interface: move_base_server_node (baseline) answers feedback, cancel and a goal in a foreign
frame on this test's master, beside a free-driving bridge keeps the paper's tolerance, and refuses bad parameters in
one line; evaluate_node refuses a judge that does not fit the bridge; evaluate.launch drives the baseline through the
server on Env-2 targets and scores the same episodes as the ROS-free evaluator."""

import contextlib
import csv
import dataclasses
import json
import math
import os
import shutil
import subprocess
import tempfile
import threading
import time
import unittest
from pathlib import Path
from types import SimpleNamespace

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import Twist
from move_base_msgs.msg import MoveBaseAction, MoveBaseResult
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan

from bridge_client import LatestMessages, action_client, move_base_goal, start_episode  # test/ros/bridge_client.py
from own_master import roslaunch  # test/ros/own_master.py
from wall_clock import TIMEOUT, wait_for  # test/ros/wall_clock.py

from rl_slam.env.nav_env import NavEnv
from rl_slam.eval.runner import BaselinePolicy, evaluate_to_dir
from rl_slam.eval.targets import targets_for
from rl_slam.msg import EpisodeStatus
from rl_slam.sim.lidar import AGENT_LIDAR
from rl_slam.sim.navigation import EpisodeParams
from rl_slam.sim.robot import ROSBOT
from rl_slam.sim.world import load_world
from rl_slam.srv import LoadWorld, ResetEpisode, ResetEpisodeResponse

EPISODES = 3
LONG_PAIR = 1
"""Env-2's pair that takes the baseline longest among the first few (187 actions): time to cancel it mid-way."""


def read_rows(path):
    with path.open() as stream:
        return list(csv.DictReader(stream))


@contextlib.contextmanager
def free_driving_bridge_parameter():
    """The bridge's episode/goal_tolerance as a free-driving bridge has it (0), for nodes started meanwhile; the
    running bridge read its own (here its default: no parameter) at its start."""
    name = "sim_bridge/episode/goal_tolerance"
    kept = rospy.get_param(name, None)
    rospy.set_param(name, 0.0)
    try:
        yield
    finally:
        if kept is None:
            rospy.delete_param(name)
        else:
            rospy.set_param(name, kept)


class MoveBaseActionTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("evaluate_launch_test")
        cls.targets = targets_for(load_world("Env-2"), ROSBOT)
        cls.latest = LatestMessages()
        cls.latest.subscribe("sim_bridge/episode_status", EpisodeStatus, "status")
        cls.latest.subscribe("cmd_vel", Twist, "cmd_vel")
        rospy.wait_for_service("sim_bridge/reset_episode", timeout=TIMEOUT)
        cls.reset = rospy.ServiceProxy("sim_bridge/reset_episode", ResetEpisode)
        cls.client = action_client("move_base", TIMEOUT)

    def start_episode(self, pair):
        return start_episode(self.reset, self.latest, pair, TIMEOUT)

    def goal(self, pair, frame, stamp):
        return move_base_goal(pair.goal, frame, stamp)

    def test_feedback_then_cancel_stops_the_robot(self):
        pair = self.targets.pairs[LONG_PAIR]
        first = self.start_episode(pair)
        feedback = []
        done = threading.Event()
        self.client.send_goal(self.goal(pair, "map", first.header.stamp), done_cb=lambda *_: done.set(),
                              feedback_cb=feedback.append)
        self.assertTrue(wait_for(lambda: len(feedback) >= 3), "no feedback")
        self.assertEqual(feedback[0].base_position.header.frame_id, "map")  # the true pose, in the world frame
        self.client.cancel_goal()
        self.assertTrue(wait_for(done.is_set), "no result after the cancel")
        self.assertEqual(self.client.get_state(), GoalStatus.PREEMPTED, self.client.get_goal_status_text())
        self.assertTrue(wait_for(lambda: (self.latest["cmd_vel"].linear.x, self.latest["cmd_vel"].angular.z)
                                 == (0.0, 0.0)), "no zero velocity after the cancel")
        status = self.latest["status"]
        self.assertEqual(status.outcome, EpisodeStatus.RUNNING)  # cancelled well before the goal
        self.assertLess(status.step, 150)

    def test_goal_in_a_foreign_frame_is_aborted(self):
        pair = self.targets.pairs[0]
        first = self.start_episode(pair)
        self.client.send_goal(self.goal(pair, "base_link", first.header.stamp))
        self.assertTrue(wait_for(lambda: self.client.get_state() == GoalStatus.ABORTED))
        self.assertIn("frame 'base_link'", self.client.get_goal_status_text())

    def test_a_judge_that_does_not_fit_the_bridges_episodes_is_refused(self):
        output_dir = tempfile.mkdtemp(prefix="refused_evaluation_")
        self.addCleanup(shutil.rmtree, output_dir, ignore_errors=True)

        def refusal(judge):
            run = subprocess.run(["rosrun", "rl_slam", "evaluate_node", "__name:=refused_evaluator",
                                  f"_judge:={judge}", f"_output_dir:={output_dir}"], capture_output=True, text=True,
                                 timeout=TIMEOUT)
            self.assertNotEqual(run.returncode, 0)
            return run.stdout + run.stderr

        # This master's bridge ends its episodes at the goal.
        self.assertIn("judge planner needs a bridge whose episodes do not end at their goal", refusal("planner"))
        with free_driving_bridge_parameter():
            self.assertIn("judge bridge needs a bridge whose episodes end at their goal", refusal("bridge"))

    def test_beside_a_free_driving_bridge_the_server_falls_back_to_the_papers_tolerance(self):
        with free_driving_bridge_parameter():
            # Without PYTHONUNBUFFERED, which CI sets and a bare machine does not: the node's own line buffering
            # (rl_slam.nodes.start) must hand over its first log line, which rospy writes without a flush.
            server = subprocess.Popen(["rosrun", "rl_slam", "move_base_server_node", "__ns:=tolerance_check"],
                                      stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                      env={k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"})
            try:
                started = next(line for line in server.stdout if "move_base_server:" in line)
            finally:
                server.kill()  # only its first line was wanted
                server.wait(timeout=TIMEOUT)
        self.assertIn("goals reached within 0.20 m", started)

    def test_the_server_refuses_bad_parameters_in_one_line(self):
        def refusal(param):
            # A name of its own each: a private parameter given with _name:= stays on the parameter server.
            name = "refused_server_" + param.split(":=")[0].strip("_")
            run = subprocess.run(["rosrun", "rl_slam", "move_base_server_node", f"__name:={name}", param],
                                 capture_output=True, text=True, timeout=TIMEOUT)
            self.assertNotEqual(run.returncode, 0, param)
            fatal = [line for line in (run.stdout + run.stderr).splitlines() if "[FATAL]" in line]
            self.assertEqual(len(fatal), 1, run.stdout + run.stderr)
            return fatal[0]

        self.assertIn("~max_actions must be >= 1", refusal("_max_actions:=0"))
        self.assertIn("got 300, -0.1 and 10.0", refusal("_goal_tolerance:=-0.1"))
        self.assertIn("got 300, 0.2 and 0.0", refusal("_step_timeout:=0.0"))
        self.assertIn("~planner must be baseline or policy, got 'dwa'", refusal("_planner:=dwa"))
        self.assertIn("~planner policy needs ~policy", refusal("_planner:=policy"))

    def test_the_first_command_waits_for_a_late_cmd_vel_subscriber(self):
        """A goal may come as soon as the bridge's reset service is up, before its cmd_vel subscriber has connected
        (CI saw it: the first command was lost and, in lockstep, the episode stood still). This test plays such a
        bridge for a server of its own: one observation, the goal, and only then a cmd_vel subscriber."""
        namespace = "late_bridge"
        server = subprocess.Popen(["rosrun", "rl_slam", "move_base_server_node", f"__ns:={namespace}"],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.addCleanup(server.wait, TIMEOUT)
        self.addCleanup(server.kill)
        pair = targets_for(load_world("Env-1"), ROSBOT).pairs[0]  # the server's world without a bridge's parameter
        stamp = rospy.Time(1000)
        pose = Odometry()
        pose.header.stamp, pose.header.frame_id = stamp, "map"
        pose.pose.pose.position.x, pose.pose.pose.position.y = pair.start[:2]
        half_yaw = pair.start[2] / 2
        pose.pose.pose.orientation.z, pose.pose.pose.orientation.w = math.sin(half_yaw), math.cos(half_yaw)
        scan = LaserScan(ranges=[AGENT_LIDAR.max_range] * AGENT_LIDAR.num_beams)
        scan.header.stamp = stamp
        status = EpisodeStatus(outcome=EpisodeStatus.RUNNING, goal_distance=1.0)
        status.header.stamp = stamp
        status.goal.x, status.goal.y = pair.goal
        observation = [(rospy.Publisher(f"{namespace}/{topic}", type(msg), queue_size=1), msg) for topic, msg in
                       (("agent_scan", scan), ("odom", pose), ("sim_bridge/episode_status", status),
                        ("sim_bridge/ground_truth", pose))]
        # A publisher counts a subscriber once its connection is made: then the server gets the observation.
        self.assertTrue(wait_for(lambda: all(pub.get_num_connections() > 0 for pub, _ in observation)))
        for publisher, msg in observation:
            publisher.publish(msg)
        client = action_client(f"{namespace}/move_base", TIMEOUT)
        client.send_goal(self.goal(pair, "map", stamp))
        self.assertTrue(wait_for(lambda: client.get_state() == GoalStatus.ACTIVE))
        time.sleep(1.0)  # the late bridge: the server has planned and would have sent its first command by now

        commands = LatestMessages()
        commands.subscribe(f"{namespace}/cmd_vel", Twist, "cmd_vel")
        self.assertTrue(wait_for(lambda: commands.get("cmd_vel") is not None), "the first command was lost")
        self.assertEqual(client.get_state(), GoalStatus.ACTIVE, client.get_goal_status_text())
        first = commands["cmd_vel"]
        self.assertNotEqual((first.linear.x, first.angular.z), (0.0, 0.0))  # a command to drive, not a stop

    def test_a_lost_first_status_is_asked_for_again(self):
        """evaluate_node beside a bridge played by this test, whose first reset's status is lost (as a subscriber's
        first messages can be): the evaluator resets again, to the same pair and seed, and scores the episode."""
        namespace = "lossy_bridge"
        statuses = rospy.Publisher(f"{namespace}/sim_bridge/episode_status", EpisodeStatus, queue_size=10)
        resets = []

        def status(step, outcome):
            msg = EpisodeStatus(episode=len(resets), step=step, outcome=outcome)
            msg.header.stamp = rospy.Time(10 * len(resets) + step)
            return msg

        def reset(request):
            resets.append(request)
            if len(resets) > 1:  # the first one's status is lost
                assert wait_for(lambda: statuses.get_num_connections() > 0)
                statuses.publish(status(0, EpisodeStatus.RUNNING))
            return ResetEpisodeResponse(success=True, episode=len(resets))

        def one_step_to_the_goal(goal):
            statuses.publish(status(1, EpisodeStatus.REACHED))
            planner.set_succeeded(MoveBaseResult())

        service = rospy.Service(f"{namespace}/sim_bridge/reset_episode", ResetEpisode, reset)
        self.addCleanup(service.shutdown)
        planner = actionlib.SimpleActionServer(f"{namespace}/move_base", MoveBaseAction, one_step_to_the_goal,
                                               auto_start=False)
        planner.start()
        output_dir = self.temporary_dir("lossy_bridge_")
        run = subprocess.run(["rosrun", "rl_slam", "evaluate_node", f"__ns:={namespace}", "_episodes:=1",
                              f"_output_dir:={output_dir}"], capture_output=True, text=True, timeout=TIMEOUT)
        self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
        self.assertIn("no episode status after the reset: resetting again", run.stdout + run.stderr)
        self.assertEqual(len(resets), 2)
        self.assertEqual(resets[0], resets[1])  # the same pair and seed: the same episode
        summary = json.loads((output_dir / "summary.json").read_text())
        self.assertEqual((summary["episodes"], summary["success_ratio"]), (1, 1.0))

    def test_load_world_moves_the_baseline_to_the_new_room(self):
        load = rospy.ServiceProxy("sim_bridge/load_world", LoadWorld)
        try:
            self.assertTrue(load("Env-3").success)
            self.assertTrue(wait_for(lambda: rospy.get_param("sim_bridge/world") == "Env-3"))
            inside_an_env3_box = SimpleNamespace(goal=(2.2, -0.2))  # free floor in Env-2
            self.client.send_goal(self.goal(inside_an_env3_box, "map", self.latest["status"].header.stamp))
            self.assertTrue(wait_for(lambda: self.client.get_state() == GoalStatus.ABORTED))
            self.assertIn("inside an obstacle of 'Env-3'", self.client.get_goal_status_text())
        finally:
            self.assertTrue(load("Env-2").success)

    def temporary_dir(self, prefix):
        path = Path(tempfile.mkdtemp(prefix=prefix))
        self.addCleanup(shutil.rmtree, path, ignore_errors=True)
        return path

    def run_evaluate_launch(self, *args):
        """evaluate.launch on Env-2 with `args`, on a master of its own: (its summary, its output folder)."""
        output_dir = self.temporary_dir("evaluate_launch_")
        run = roslaunch("evaluate.launch", ["world:=Env-2", f"output_dir:={output_dir}", "seed:=0", *args], 120)
        self.assertIn("evaluator: done", run.stdout, run.stdout[-3000:])
        return json.loads((output_dir / "summary.json").read_text()), output_dir

    def test_evaluate_launch_scores_as_the_ros_free_evaluator(self):
        summary, output_dir = self.run_evaluate_launch(f"episodes:={EPISODES}")
        self.assertGreater(summary["success_ratio"], 0.0)
        self.assertEqual(summary["episodes"], EPISODES)
        self.assertEqual((summary["planner"], summary["world"], summary["max_actions"], summary["odometry"]),
                         ("baseline", "Env-2", 300, "drifting"))
        rows = read_rows(output_dir / "episodes.csv")
        self.assertEqual(len(rows), EPISODES)

        # The same pairs without ROS: the baseline reads only the true pose, so the episodes must be equal.
        free_dir = self.temporary_dir("evaluate_free_")
        world = load_world("Env-2")
        targets = dataclasses.replace(self.targets, pairs=self.targets.pairs[:EPISODES])
        free = evaluate_to_dir(NavEnv(world, ROSBOT, episode=EpisodeParams(max_steps=300)), BaselinePolicy(),
                               targets, free_dir, 300, 0)
        self.assertEqual(summary["success_ratio"], free["success_ratio"])
        for ours, theirs in zip(rows, read_rows(free_dir / "episodes.csv")):
            self.assertEqual((ours["outcome"], ours["actions"]), (theirs["outcome"], theirs["actions"]))
            self.assertAlmostEqual(float(ours["path_length_m"]), float(theirs["path_length_m"]), places=6)
            self.assertAlmostEqual(float(ours["min_clearance_m"]), float(theirs["min_clearance_m"]), places=6)

    def test_judged_by_the_planner_the_baseline_scores_the_same(self):
        """judge:=planner: the bridge's episodes run on past the goal and the baseline's own success, on the true
        pose at 0.2 m as the bridge's, decides: the same outcomes as the bridge's verdicts; the action counts may be
        one more, where the step the server's stop command executes arrives before the action's result."""
        summary, output_dir = self.run_evaluate_launch("episodes:=2", "judge:=planner")
        self.assertEqual((summary["judge"], summary["goal_tolerance"], summary["planner_succeeded_off_goal"]),
                         ("planner", 0.2, 0))
        free_dir = self.temporary_dir("evaluate_free_")
        targets = dataclasses.replace(self.targets, pairs=self.targets.pairs[:2])
        evaluate_to_dir(NavEnv(load_world("Env-2"), ROSBOT, episode=EpisodeParams(max_steps=300)), BaselinePolicy(),
                        targets, free_dir, 300, 0)
        for ours, theirs in zip(read_rows(output_dir / "episodes.csv"), read_rows(free_dir / "episodes.csv")):
            self.assertEqual(ours["outcome"], theirs["outcome"])
            self.assertIn(int(ours["actions"]) - int(theirs["actions"]), (0, 1))

    def test_evaluate_launch_with_perfect_odometry_says_so(self):
        summary, _ = self.run_evaluate_launch("episodes:=1", "perfect_odometry:=true")
        self.assertEqual((summary["episodes"], summary["odometry"]), (1, "perfect"))


if __name__ == "__main__":
    rostest.rosrun("rl_slam", "evaluate_launch_test", MoveBaseActionTest)
