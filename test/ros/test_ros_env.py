#!/usr/bin/env python3
"""RosNavEnv through the ROS stack passes gymnasium's environment checker (seeded steps compared without their
info), an episode driven through it ends the way the bridge says, with the reward server's reward, it starts
even when the first messages are lost, its checkpoints find a mapper that comes after them, it hands the
mapper a ROS-free run's map, and the baseline demonstrates through it on the bridge's true state."""

import unittest
import warnings
from unittest import mock

import numpy as np
import rospy
import rostest
from gymnasium.utils import env_checker

from rl_slam.env.nav_env import NavEnv
from rl_slam.env.rbpf_map import FILTER_ALONE, RbpfMap, find_filter
from rl_slam.env.wander import wander
from rl_slam.eval.runner import BaselinePolicy
from rl_slam.nodes.ros_env import RosNavEnv
from rl_slam.reward.params import RewardParams
from rl_slam.sim.navigation import Outcome
from rl_slam.sim.world import load_world
from rl_slam.srv import GetMapperState, GetMapperStateResponse, SetMapperState, SetMapperStateResponse


class RosEnvTest(unittest.TestCase):
    checked_steps = False

    @classmethod
    def setUpClass(cls):
        rospy.init_node("ros_env_test")
        cls.env = RosNavEnv()

    def test_1_passes_gymnasiums_env_checker(self):
        # The checker reports most problems as warnings of gymnasium's logger ("WARN: ..."); rospy's own threads
        # warn too, about deprecations, hence no simplefilter("error"). Its step-determinism check compares the
        # info dicts too, and ours carry the episode counter, stamps and the live map's P, which outlive resets:
        # the step's observation, reward and flags are compared below instead.
        with warnings.catch_warnings(record=True) as caught, \
                mock.patch.object(env_checker, "check_step_determinism", self._check_step_determinism):
            warnings.simplefilter("always")
            env_checker.check_env(self.env, skip_render_check=True)
        self.assertEqual([str(w.message) for w in caught if "WARN:" in str(w.message)], [])
        self.assertTrue(self.checked_steps)

    def _check_step_determinism(self, env):
        results = []
        for _ in range(2):
            env.reset(seed=123)
            observation, reward, terminated, truncated, _ = env.step(np.array([1.0, 0.5], np.float32))
            results.append((observation, reward, terminated, truncated))
        np.testing.assert_array_equal(results[0][0], results[1][0])
        self.assertEqual(results[0][1:], results[1][1:])
        self.checked_steps = True

    def test_2_an_episode_ends_with_the_bridges_outcome_and_the_servers_rewards(self):
        observation, info = self.env.reset(seed=7)
        self.assertTrue(self.env.observation_space.contains(observation))
        standing = np.array([0.0, 0.0], np.float32)
        for step in range(1, 41):
            observation, reward, terminated, truncated, info = self.env.step(standing)
            self.assertEqual(info["terms"].step, step)
            self.assertAlmostEqual(reward, info["terms"].reward, places=6)
            if terminated or truncated:
                break
        # Standing still for the bridge's 40-step budget: a time-out, which truncates and does not terminate.
        self.assertEqual((step, info["outcome"], terminated, truncated), (40, Outcome.TIMED_OUT, False, True))

    def test_3_a_start_up_that_loses_messages_probes_again(self):
        # What a subscriber that rospy counted but had not yet connected does to the first steps.
        class StatusesLost(RosNavEnv):
            statuses_lost = 0

            def _store(self, msg, key):
                if key == "status" and self.statuses_lost < 3:
                    self.statuses_lost += 1
                    return
                super()._store(msg, key)

        env = StatusesLost()
        try:
            self.assertEqual(env.statuses_lost, 3)
            observation, _ = env.reset(seed=7)
            self.assertTrue(env.observation_space.contains(observation))
        finally:
            env.close()

    def test_4_a_mapper_that_comes_later_is_found(self):
        live_map = RbpfMap(particles=2)
        try:
            saved = RbpfMap.filter_state(live_map.save_state())
        finally:
            live_map.close()
        env = RosNavEnv(mapper="late_mapper")
        try:
            self.assertIsNone(env.save_state())  # no such mapper yet: the checkpoint keeps no map
            with self.assertRaisesRegex(RuntimeError, "no late_mapper/set_state service"):
                env.load_state(saved)
            given = []
            services = [rospy.Service("late_mapper/get_state", GetMapperState,
                                      lambda _: GetMapperStateResponse(True, "", b"its map")),
                        rospy.Service("late_mapper/set_state", SetMapperState,
                                      lambda request: given.append(request.state) or SetMapperStateResponse(True, ""))]
            try:
                self.assertEqual(env.save_state(), b"its map")
                env.load_state(saved)
                self.assertEqual(given, [saved])
            finally:
                for service in services:
                    service.shutdown()
        finally:
            env.close()

    def test_5_a_ros_free_runs_map_goes_to_the_mapper(self):
        # A ROS-free run's checkpoint (NavEnv.save_state: RbpfMap's filter, its change filter and posterior) resumed
        # through ROS: the filter goes to mapper_node (10 particles, as ros_env.test starts it), which keeps it.
        ros_free = NavEnv(load_world("Env-1"), reward=RewardParams(shaped=True), map_source=RbpfMap(particles=10),
                          seed=0)
        try:
            list(wander(ros_free, 50, 0))
            state = ros_free.save_state()
        finally:
            ros_free.close()
        self.assertNotEqual(find_filter(state)[0], FILTER_ALONE)
        self.env.load_state(state)
        self.assertEqual(self.env.save_state(), RbpfMap.filter_state(state))  # no scan since: the same filter
        with self.assertRaisesRegex(RuntimeError, "not a mapper's state"):
            self.env.load_state(b"junk")

    def test_6_the_ground_truth_baseline_demonstrates_through_it(self):
        # Training's demonstrator through ROS (DDPGParams.demonstration_steps): the baseline on the bridge's true
        # state drives to a goal 0.8 m away, 0.6 rad off its heading, within the launch's 40-step episodes.
        env = RosNavEnv(ground_truth=True)
        try:
            world, robot, control_period = env.known_world()  # the bridge's parameters
            self.assertEqual((world.name, robot.name, control_period), ("Env-1", "rosbot", 0.1))
            demonstrator = BaselinePolicy()
            start, goal = (-1.0, 0.0, 0.6), (-0.2, 0.0)
            observation, info = env.reset(options={"start": start, "goal": goal})
            pose, velocity = env.true_state()
            np.testing.assert_allclose(pose, start, atol=1e-6)
            self.assertEqual(velocity, (0.0, 0.0))
            demonstrator.reset(info["start"], info["goal"], env)
            for steps in range(1, 41):
                action = demonstrator.act(observation, env)
                self.assertTrue(env.action_space.contains(action.astype(np.float32)), action)
                observation, _, terminated, truncated, info = env.step(action)
                if terminated or truncated:
                    break
            self.assertEqual(info["outcome"], Outcome.REACHED, f"after {steps} steps at {env.true_state()}")
            self.assertLess(np.hypot(*np.subtract(env.true_state()[0][:2], goal)), 0.25)
        finally:
            env.close()


if __name__ == "__main__":
    rostest.rosrun("rl_slam", "ros_env_test", RosEnvTest)
