"""reward_server_node: the reward of every step, from the bridge's episode status, the mapper's posterior and the
particle filter's pose (tf map -> base_link), published as a topic synchronised with the step (same stamp)."""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np
import rospy
import tf2_ros

from rl_slam.msg import EpisodeStatus, MapPosterior, RewardTerms
from rl_slam.nodes import ros_params
from rl_slam.reward.params import RewardParams
from rl_slam.reward.reward_fn import compute_reward, occupied_cells_in_view
from rl_slam.sim.outcome import Outcome

TRANSFORM_WAIT_S = 1.0  # wall clock: simulated time stands still while the agent waits for this reward


@dataclass(frozen=True)
class RewardServerParams:
    map_frame: str = "map"
    """Frame of the mapper's map and of the goal."""
    odom_frame: str = "odom"
    base_frame: str = "base_link"
    use_particle_filter_pose: bool = True
    """True: goal distance from map -> base_link (the mapper's correction of odometry), as the paper; False: from
    odometry alone (odom -> base_link)."""


def _quaternion_yaw(q) -> float:
    return float(np.arctan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z)))


class RewardServerNode:
    def __init__(self) -> None:
        self.reward = ros_params.load(RewardParams, "~reward")
        self.params = ros_params.load(RewardServerParams, "~", nested=("reward",))
        self._cells = np.zeros((0, 2))
        self._confidence = 0.0
        self._sequence = 0
        self._tf = tf2_ros.Buffer()
        self._tf_listener = tf2_ros.TransformListener(self._tf)
        self._pub = rospy.Publisher("~reward", RewardTerms, queue_size=10, tcp_nodelay=True)
        rospy.Subscriber("mapper/map_posterior", MapPosterior, self._on_posterior, queue_size=1)
        rospy.Subscriber("sim_bridge/episode_status", EpisodeStatus, self._on_status, queue_size=10,
                         tcp_nodelay=True)
        self._start_reconfigure()
        rospy.loginfo("reward_server: %s reward, pose from %s", "shaped" if self.reward.shaped else "standard",
                      "the particle filter" if self.params.use_particle_filter_pose else "odometry")

    def _start_reconfigure(self) -> None:
        from dynamic_reconfigure.server import Server

        from rl_slam.cfg import RewardConfig

        # The server starts from the parameter server: put the loaded values there, so that RewardParams stays
        # the one source of defaults.
        for name in ("shaped", "reached_reward", "collision_reward", "timeout_reward", "decay_rate", "dense_scale"):
            rospy.set_param("~reward/" + name, getattr(self.reward, name))
        self._reconfigure = Server(RewardConfig, self._on_reconfigure, namespace="~reward")

    def _on_reconfigure(self, config, level):
        fields = {f.name for f in dataclasses.fields(RewardParams)}
        try:
            self.reward = dataclasses.replace(self.reward, **{k: v for k, v in config.items() if k in fields})
        except ValueError as exc:
            rospy.logwarn("reward_server: reconfiguration refused: %s", exc)
        return config

    def _on_posterior(self, msg: MapPosterior) -> None:
        self._cells = np.stack([np.asarray(msg.occupied_x), np.asarray(msg.occupied_y)], axis=1)
        self._confidence = float(msg.map_confidence)
        self._sequence = msg.sequence

    def _robot_pose(self, stamp):
        p = self.params
        deadline = time.monotonic() + TRANSFORM_WAIT_S
        while not self._tf.can_transform(p.odom_frame, p.base_frame, stamp):
            if time.monotonic() > deadline or rospy.is_shutdown():
                return None
            time.sleep(0.0002)
        odom_to_base = self._tf.lookup_transform(p.odom_frame, p.base_frame, stamp).transform
        x, y = odom_to_base.translation.x, odom_to_base.translation.y
        yaw = _quaternion_yaw(odom_to_base.rotation)
        if p.use_particle_filter_pose:
            # The latest correction: the mapper integrates scans only after enough motion, and may lag a step.
            try:
                correction = self._tf.lookup_transform(p.map_frame, p.odom_frame, rospy.Time(0)).transform
            except tf2_ros.TransformException:
                rospy.logwarn_throttle(10.0, "reward_server: no %s -> %s yet: using odometry" %
                                       (p.map_frame, p.odom_frame))
                return x, y, yaw
            c_yaw = _quaternion_yaw(correction.rotation)
            c, s = np.cos(c_yaw), np.sin(c_yaw)
            x, y = correction.translation.x + c * x - s * y, correction.translation.y + s * x + c * y
            yaw += c_yaw
        return x, y, yaw

    def _on_status(self, status: EpisodeStatus) -> None:
        if status.step == 0:
            return  # a reset: no action was taken, no reward is due
        pose = self._robot_pose(status.header.stamp)
        if pose is None:
            rospy.logwarn_throttle(5.0, "reward_server: no %s -> %s at %.2f: step %d of episode %d gets no reward"
                                   % (self.params.odom_frame, self.params.base_frame, status.header.stamp.to_sec(),
                                      status.step, status.episode))
            return
        distance = float(np.hypot(status.goal.x - pose[0], status.goal.y - pose[1]))
        occupied = occupied_cells_in_view(self._cells, pose, self.reward)
        terms = compute_reward(distance, Outcome(status.outcome), occupied, self._confidence, self.reward)
        msg = RewardTerms(episode=status.episode, step=status.step, event=status.outcome, reward=terms.total,
                          distance_term=terms.distance_term, map_term=terms.map_term, event_term=terms.event_term,
                          goal_distance=distance, map_confidence=self._confidence,
                          occupied_in_view=terms.occupied_in_view, posterior_sequence=self._sequence)
        msg.header.stamp = status.header.stamp
        msg.header.frame_id = self.params.map_frame
        self._pub.publish(msg)


def main() -> None:
    rospy.init_node("reward_server")
    try:
        RewardServerNode()
    except (ros_params.ParamError, ValueError) as exc:
        rospy.logfatal("reward_server: %s", exc)
        raise SystemExit(1)
    rospy.spin()
