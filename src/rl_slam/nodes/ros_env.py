"""RosNavEnv: the navigation task as a gymnasium.Env whose step and reset go through ROS, in the style of
openai_ros: cmd_vel to sim_bridge_node (lockstep), then the step's agent_scan, odom, episode status and
reward_server_node's reward, all with the step's stamp. Any gymnasium agent (e.g. Stable-Baselines3) can train on
the ROS stack through it; spaces and observation are NavEnv's."""

from __future__ import annotations

import math
import threading
import time
from typing import Any, Dict, Optional, Tuple

import gymnasium
import numpy as np
import rospy
from geometry_msgs.msg import Point, Pose2D, Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan

from rl_slam.env.nav_env import goal_polar
from rl_slam.env.rbpf_map import MapperLibraryError, RbpfMap
from rl_slam.msg import EpisodeStatus, RewardTerms
from rl_slam.nodes.bridge_world import BridgeWorld
from rl_slam.nodes.geometry import planar_pose
from rl_slam.sim.lidar import AGENT_LIDAR, to_observation
from rl_slam.sim.navigation import Outcome
from rl_slam.sim.robot import RobotModel
from rl_slam.sim.world import World
from rl_slam.srv import GetMapperState, ResetEpisode, ResetEpisodeRequest, SetMapperState


STARTUP_TIMEOUT_S = 90.0
"""How long the first whole step may take to come back: rospy's connect retries back off to 16 s and more."""
STARTUP_RETRY_S = 1.0
"""Reset again after this long without the probe step's messages."""
MAPPER_SERVICE_WAIT_S = 5.0
"""How long save_state and load_state first wait for the mapper's services (a stack may run another mapper)."""
MAPPER_SERVICE_CHECK_S = 0.1
"""After that, one look per call: a stack without them loses no time per checkpoint, a mapper started later is
still found."""


class RosNavEnv(gymnasium.Env):
    metadata = {"render_modes": []}

    def __init__(self, max_linear_speed: float = 0.25, max_angular_speed: float = 1.0, timeout: float = 30.0,
                 mapper: str = "mapper", ground_truth: bool = False) -> None:
        """mapper: the namespace of mapper_node's services, whose filter save_state and load_state carry.
        ground_truth: each step also waits for the bridge's sim_bridge/ground_truth, for true_state()."""
        self.timeout = timeout
        self._observed = ("scan", "odom", "status") + (("truth",) if ground_truth else ())
        self._mapper = mapper
        self._mapper_services: Optional[Dict[str, rospy.ServiceProxy]] = None
        self._mapper_missed = False
        self._bridge_world = BridgeWorld()
        self.action_scale = np.array([max_linear_speed, max_angular_speed])
        self.lidar = AGENT_LIDAR
        high = np.concatenate([np.full(40, self.lidar.max_range), [10.0, math.pi], self.action_scale])
        low = np.concatenate([np.full(40, self.lidar.min_range), [0.0, -math.pi], [0.0, -max_angular_speed]])
        self.observation_space = gymnasium.spaces.Box(low.astype(np.float32), high.astype(np.float32))
        self.action_space = gymnasium.spaces.Box(np.array([0.0, -1.0], np.float32), np.array([1.0, 1.0], np.float32))
        self._latest: Dict[str, Any] = {}
        self._arrived = threading.Condition()
        self._subscribers = [
            rospy.Subscriber("agent_scan", LaserScan, self._store, "scan", queue_size=5, tcp_nodelay=True),
            rospy.Subscriber("odom", Odometry, self._store, "odom", queue_size=5, tcp_nodelay=True),
            rospy.Subscriber("sim_bridge/episode_status", EpisodeStatus, self._store, "status", queue_size=5,
                             tcp_nodelay=True),
            rospy.Subscriber("reward_server/reward", RewardTerms, self._store, "reward", queue_size=5,
                             tcp_nodelay=True)]
        if ground_truth:
            self._subscribers.append(rospy.Subscriber("sim_bridge/ground_truth", Odometry, self._store, "truth",
                                                      queue_size=5, tcp_nodelay=True))
        self._cmd = rospy.Publisher("cmd_vel", Twist, queue_size=1, tcp_nodelay=True)
        rospy.wait_for_service("sim_bridge/reset_episode", timeout=timeout)
        self._reset = rospy.ServiceProxy("sim_bridge/reset_episode", ResetEpisode, persistent=True)
        self.last_reward: Optional[RewardTerms] = None
        self._wait_for_a_whole_step()

    def _store(self, msg, key: str) -> None:
        with self._arrived:
            self._latest[key] = msg
            self._arrived.notify_all()

    def _wait_for_a_whole_step(self) -> None:
        """A rospy subscriber counts a connection before it is made and retries a failed connect after 1, 2, 4... s,
        so the first messages of the stack's nodes to each other can be lost, and with them a step's observation or
        reward. Reset and step until one whole step comes back, resetting again after each silent second. Training
        reseeds every episode's reset, so this probe moves no episode's start or goal (its scans do enter the map)."""
        self._wait(lambda: self._cmd.get_num_connections() > 0, "cmd_vel subscriber (the bridge)")
        deadline = time.monotonic() + STARTUP_TIMEOUT_S
        while True:
            try:
                self._start_episode(ResetEpisodeRequest(), STARTUP_RETRY_S)
                self._advance(np.zeros(2), STARTUP_RETRY_S)
                return
            except TimeoutError as exc:
                if time.monotonic() > deadline:
                    raise TimeoutError(f"the bridge and reward server: {exc} after {STARTUP_TIMEOUT_S:.0f} s of "
                                       "resets and steps") from None

    def _wait(self, predicate, what: str, timeout: Optional[float] = None) -> None:
        timeout = self.timeout if timeout is None else timeout
        deadline = time.monotonic() + timeout  # wall clock: simulated time waits for us
        with self._arrived:
            while not predicate():
                if rospy.is_shutdown():
                    raise RuntimeError("ROS shut down")
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise TimeoutError(f"no {what} within {timeout:.0f} s")
                self._arrived.wait(min(remaining, 0.1))

    def _observation_at(self, stamp) -> bool:
        msgs = [self._latest.get(k) for k in self._observed]
        return all(m is not None and m.header.stamp == stamp for m in msgs)

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        options = options or {}
        request = ResetEpisodeRequest(reseed=seed is not None, seed=seed or 0)
        if options.get("start") is not None:
            request.set_start, request.start = True, Pose2D(*options["start"])
        if options.get("goal") is not None:
            request.set_goal, request.goal = True, Point(options["goal"][0], options["goal"][1], 0.0)
        response = self._start_episode(request)
        info = {"start": (response.start.x, response.start.y, response.start.theta),
                "goal": (response.goal.x, response.goal.y), "episode": response.episode}
        return self._observation(), info

    def _start_episode(self, request: ResetEpisodeRequest, timeout: Optional[float] = None):
        response = self._reset(request)
        if not response.success:
            raise ValueError(f"reset_episode refused: {response.message}")
        self._wait(lambda: (self._latest.get("status") is not None
                            and self._latest["status"].episode == response.episode
                            and self._latest["status"].step == 0
                            and self._observation_at(self._latest["status"].header.stamp)), "first observation",
                   timeout)
        return response

    def step(self, action):
        outcome = self._advance(action)
        info = {"outcome": outcome, "map_confidence": self.last_reward.map_confidence, "terms": self.last_reward}
        return (self._observation(), float(self.last_reward.reward), outcome in (Outcome.REACHED, Outcome.COLLIDED),
                outcome == Outcome.TIMED_OUT, info)

    def _advance(self, action, timeout: Optional[float] = None) -> Outcome:
        action = np.clip(np.asarray(action, dtype=np.float64), self.action_space.low, self.action_space.high)
        command = action * self.action_scale
        with self._arrived:
            before = self._latest["status"].header.stamp
        twist = Twist()
        twist.linear.x, twist.angular.z = float(command[0]), float(command[1])
        self._cmd.publish(twist)

        def complete() -> bool:
            status, reward = self._latest.get("status"), self._latest.get("reward")
            return (status.header.stamp > before and self._observation_at(status.header.stamp)
                    and reward is not None and reward.header.stamp == status.header.stamp)

        self._wait(complete, "step result (scan, odom, status and reward)", timeout)
        status, self.last_reward = self._latest["status"], self._latest["reward"]
        return Outcome(status.outcome)

    def _observation(self) -> np.ndarray:
        scan, odom, status = self._latest["scan"], self._latest["odom"], self._latest["status"]
        ranges = to_observation(np.asarray(scan.ranges), self.lidar)
        distance, bearing = goal_polar(planar_pose(odom.pose.pose), (status.goal.x, status.goal.y))
        velocity = [odom.twist.twist.linear.x, odom.twist.twist.angular.z]
        return np.concatenate([ranges, [distance, bearing], velocity]).astype(np.float32)

    def known_world(self) -> Tuple[World, RobotModel, float]:
        """The bridge's world, robot and control period (BridgeWorld), for a planner on the known map (the baseline
        as training's demonstrator)."""
        return self._bridge_world()

    def true_state(self) -> Tuple[Tuple[float, float, float], Tuple[float, float]]:
        """The step's true pose (x, y, yaw) in the world frame and executed velocity (v m/s, w rad/s), from
        sim_bridge/ground_truth (an env made with ground_truth=True): for a demonstrator, never for the policy."""
        truth = self._latest["truth"]
        return planar_pose(truth.pose.pose), (truth.twist.twist.linear.x, truth.twist.twist.angular.z)

    def save_state(self) -> Optional[bytes]:
        """mapper_node's filter (its ~get_state), for a training checkpoint; None where the stack has no such
        mapper. Raises RuntimeError if the mapper fails to give it."""
        services = self._mapper_state_services()
        if services is None:
            return None
        try:
            response = services["get"]()
        except rospy.ServiceException as exc:
            raise RuntimeError(f"{self._mapper}/get_state failed: {exc}") from None
        if not response.success:
            raise RuntimeError(f"{self._mapper}/get_state failed: {response.message}")
        return bytes(response.state)

    def load_state(self, state: bytes) -> None:
        """Hands a filter save_state gave to mapper_node (its ~set_state), or the filter of a ROS-free run's RbpfMap
        state (NavEnv.save_state). Raises RuntimeError if the mapper refuses it or is not there."""
        try:
            state = RbpfMap.filter_state(state)
        except MapperLibraryError as exc:
            raise RuntimeError(f"not a mapper's state: {exc}") from None
        services = self._mapper_state_services()
        if services is None:
            raise RuntimeError(f"no {self._mapper}/set_state service to give the map to")
        try:
            response = services["set"](state=state)
        except rospy.ServiceException as exc:
            raise RuntimeError(f"{self._mapper}/set_state failed: {exc}") from None
        if not response.success:
            raise RuntimeError(f"{self._mapper}/set_state refused the map: {response.message}")

    def _mapper_state_services(self) -> Optional[Dict[str, rospy.ServiceProxy]]:
        if self._mapper_services is None:
            names = {"get": f"{self._mapper}/get_state", "set": f"{self._mapper}/set_state"}
            wait = MAPPER_SERVICE_CHECK_S if self._mapper_missed else MAPPER_SERVICE_WAIT_S
            try:
                for name in names.values():
                    rospy.wait_for_service(name, timeout=wait)
            except rospy.ROSException:
                if not self._mapper_missed:
                    rospy.logwarn("RosNavEnv: no %s services yet: checkpoints keep no map", self._mapper)
                self._mapper_missed = True
                return None
            self._mapper_services = {"get": rospy.ServiceProxy(names["get"], GetMapperState),
                                     "set": rospy.ServiceProxy(names["set"], SetMapperState)}
            if self._mapper_missed:
                rospy.loginfo("RosNavEnv: %s services found: checkpoints keep its map", self._mapper)
        return self._mapper_services

    def close(self) -> None:
        for subscriber in self._subscribers:
            subscriber.unregister()
        self._cmd.unregister()
