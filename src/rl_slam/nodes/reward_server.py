"""reward_server_node: the reward of every step, from the bridge's episode status, the mapper's posterior and the
particle filter's pose (map -> base_link), published as a topic synchronised with the step (same stamp).

With ~wait_for_mapper, the server waits for the mapper's result of the step's scan (its ~map_correction, and the
~map_posterior that names): in lockstep the simulated world stands still meanwhile, so every run of a seed gets the
same rewards, however the processes were scheduled."""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import Callable, NamedTuple, Optional, Tuple

import numpy as np
import rospy
import tf2_ros

from rl_slam.msg import EpisodeStatus, MapCorrection, MapPosterior, RewardTerms
from rl_slam.nodes import ros_params
from rl_slam.nodes.geometry import quaternion_yaw
from rl_slam.nodes.start import init_node
from rl_slam.reward.params import RewardParams
from rl_slam.reward.reward_fn import compute_reward, occupied_cells_in_view
from rl_slam.sim.odometry import compose
from rl_slam.sim.outcome import Outcome

# Wall clock: simulated time stands still while the agent waits for the reward.
TRANSFORM_WAIT_S = 1.0
MAPPER_WAIT_S = 10.0  # above the mapper's own wait for a scan's odometry (1 s), so that a skipped scan answers too
MAPPER_SLOW_S = 1.0


@dataclass(frozen=True)
class RewardServerParams:
    map_frame: str = "map"
    """Frame of the mapper's map and of the goal."""
    odom_frame: str = "odom"
    base_frame: str = "base_link"
    use_particle_filter_pose: bool = True
    """True: goal distance from map -> base_link (the mapper's correction of odometry), as the paper; False: from
    odometry alone (odom -> base_link)."""
    wait_for_mapper: bool = False
    """True: the reward of a step waits for the mapper's result of that step's scan, so that the same seed gives the
    same run; False: it takes the mapper's latest result, and the mapper works beside the agent instead of before it
    (about twice the steps per second in train.launch)."""


class _Posterior(NamedTuple):
    sequence: int
    cells: np.ndarray
    """(N, 2) centres of the occupied cells, in the map frame."""
    confidence: float


_NO_MAP = _Posterior(0, np.zeros((0, 2)), 0.0)


class RewardServerNode:
    def __init__(self) -> None:
        self.reward = ros_params.load(RewardParams, "~reward")
        self.params = ros_params.load(RewardServerParams, "~", nested=("reward",))
        self._posterior: Optional[_Posterior] = None
        self._correction: Optional[MapCorrection] = None
        self._tf = tf2_ros.Buffer()
        self._tf_listener = tf2_ros.TransformListener(self._tf)
        # Latched like the bridge's step topics: in lockstep the last step's reward is all there is until the next.
        self._pub = rospy.Publisher("~reward", RewardTerms, queue_size=10, tcp_nodelay=True, latch=True)
        rospy.Subscriber("mapper/map_posterior", MapPosterior, self._on_posterior, queue_size=5)
        self._correction_sub = rospy.Subscriber("mapper/map_correction", MapCorrection, self._on_correction,
                                                queue_size=10, tcp_nodelay=True)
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
        cells = np.stack([np.asarray(msg.occupied_x), np.asarray(msg.occupied_y)], axis=1)
        self._posterior = _Posterior(msg.sequence, cells, float(msg.map_confidence))

    def _on_correction(self, msg: MapCorrection) -> None:
        self._correction = msg

    def _mapper_result(self, status: EpisodeStatus) -> Tuple[Optional[MapCorrection], Optional[_Posterior]]:
        """The mapper's correction and posterior after the step's scan; the latest ones for a step without a scan,
        without a mapper, or when the mapper does not answer in time. The posterior is None before the mapper's
        first one (or its first since a reset): no map yet."""
        needed = self.params.wait_for_mapper and (self.reward.shaped or self.params.use_particle_filter_pose)
        if needed and status.mapper_scan:
            waited = _poll(lambda: self._mapper_answered(status), MAPPER_WAIT_S)
            if waited is None:
                correction, posterior = self._correction, self._posterior
                rospy.logwarn_throttle(
                    5.0, "reward_server: no mapper result for the scan at %.2f within %.0f s (latest: correction at "
                    "%s for posterior %s, posterior %s): using the latest" % (
                        status.header.stamp.to_sec(), MAPPER_WAIT_S,
                        "%.2f" % correction.header.stamp.to_sec() if correction else "none",
                        correction.posterior_sequence if correction else "-",
                        posterior.sequence if posterior else "none"))
            elif waited > MAPPER_SLOW_S:
                rospy.logwarn_throttle(5.0, "reward_server: the mapper took %.1f s for the scan at %.2f"
                                       % (waited, status.header.stamp.to_sec()))
        correction, posterior = self._correction, self._posterior
        if correction is not None and correction.posterior_sequence == 0:
            posterior = None
        return correction, posterior

    def _mapper_answered(self, status: EpisodeStatus) -> bool:
        """Whether the correction of the status's scan and the posterior it names are in (or no mapper listens)."""
        if self._correction_sub.get_num_connections() == 0:
            return True
        correction, posterior = self._correction, self._posterior
        return correction is not None and correction.header.stamp >= status.header.stamp and (
            correction.posterior_sequence == 0
            or (posterior is not None and posterior.sequence == correction.posterior_sequence))

    def _robot_pose(self, stamp, correction: Optional[MapCorrection]):
        p = self.params
        if _poll(lambda: self._tf.can_transform(p.odom_frame, p.base_frame, stamp), TRANSFORM_WAIT_S) is None:
            return None
        odom_to_base = self._tf.lookup_transform(p.odom_frame, p.base_frame, stamp).transform
        pose = (odom_to_base.translation.x, odom_to_base.translation.y, quaternion_yaw(odom_to_base.rotation))
        if not p.use_particle_filter_pose:
            return pose
        if correction is None:
            rospy.logwarn_throttle(10.0, "reward_server: no map correction from the mapper yet: using odometry")
            return pose
        c = correction.map_to_odom
        return compose((c.x, c.y, c.theta), pose)

    def _on_status(self, status: EpisodeStatus) -> None:
        if status.step == 0:
            return  # a reset: no action was taken, no reward is due
        correction, posterior = self._mapper_result(status)
        pose = self._robot_pose(status.header.stamp, correction)
        if pose is None:
            rospy.logwarn_throttle(5.0, "reward_server: no %s -> %s at %.2f: step %d of episode %d gets no reward"
                                   % (self.params.odom_frame, self.params.base_frame, status.header.stamp.to_sec(),
                                      status.step, status.episode))
            return
        posterior = posterior or _NO_MAP
        distance = float(np.hypot(status.goal.x - pose[0], status.goal.y - pose[1]))
        occupied = occupied_cells_in_view(posterior.cells, pose, self.reward)
        terms = compute_reward(distance, Outcome(status.outcome), occupied, posterior.confidence, self.reward)
        msg = RewardTerms(episode=status.episode, step=status.step, event=status.outcome, reward=terms.total,
                          distance_term=terms.distance_term, map_term=terms.map_term, event_term=terms.event_term,
                          goal_distance=distance, map_confidence=posterior.confidence,
                          occupied_in_view=terms.occupied_in_view, posterior_sequence=posterior.sequence)
        msg.header.stamp = status.header.stamp
        msg.header.frame_id = self.params.map_frame
        self._pub.publish(msg)


def _poll(ready: Callable[[], bool], timeout_s: float) -> Optional[float]:
    """Checks `ready` every 0.2 ms of wall time: the seconds waited once it holds; None after timeout_s, or at
    shutdown."""
    start = time.monotonic()
    while not ready():
        if time.monotonic() - start > timeout_s or rospy.is_shutdown():
            return None
        time.sleep(0.0002)
    return time.monotonic() - start


def main() -> None:
    init_node("reward_server")
    try:
        RewardServerNode()
    except (ros_params.ParamError, ValueError) as exc:
        rospy.logfatal("reward_server: %s", exc)
        raise SystemExit(1)
    rospy.spin()
