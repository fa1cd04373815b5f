"""evaluate_node: evaluates whatever planner serves the move_base action (move_base_msgs/MoveBaseAction) on a world's
fixed target list, through sim_bridge_node, and writes OUTPUT_DIR/episodes.csv and OUTPUT_DIR/summary.json as
`rosrun rl_slam evaluate` does (same records, same summarise()).

For each pair: sim_bridge/reset_episode with the pair's start and goal (and seed + i, as the ROS-free evaluator
reseeds episode i; repeated if the episode's first status does not come), the goal to `move_base` stamped with the
episode's first step, then a wait (wall clock) for the action's end or the bridge's end of the episode, whichever
comes first. The bridge judges on the true pose: its episode status gives the outcome (reached, collided, timed out)
and the number of actions (steps); a goal that ends while the bridge's episode still runs (the planner gave up, or
the wall-clock limit cancelled it) counts as timed out. With judge planner the planner decides instead, as a robot
without ground truth must: a goal is reached when the action succeeds with the true position within goal_tolerance
of the goal (the bridge's episodes then must not end at their goal); a collision or the bridge's time-out still ends
it. In realtime mode (for the real move_base) steps are control periods from the reset on, those before the
planner's first command included. Path length and minimum clearance come from sim_bridge/ground_truth (NaN where the
bridge published none).
"""

from __future__ import annotations

import json
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple

import actionlib
import numpy as np
import rospy
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import Point, Pose2D
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import Odometry

from rl_slam.eval.goal_execution import episode_outcome, planner_outcome, trajectory_metrics
from rl_slam.eval.metrics import EpisodeRecord, summarise, write_episodes_csv
from rl_slam.eval.targets import TargetList, TargetPair, targets_for
from rl_slam.msg import EpisodeStatus
from rl_slam.nodes import ros_params
from rl_slam.nodes.bridge_world import BridgeWorld
from rl_slam.nodes.start import init_node
from rl_slam.sim.navigation import EpisodeParams, Outcome
from rl_slam.sim.odometry import OdometryNoise
from rl_slam.sim.robot import RobotModel
from rl_slam.sim.world import World
from rl_slam.srv import ResetEpisode, ResetEpisodeRequest

JUDGES = ("bridge", "planner")
GRACE_S = 2.0
"""Wall-clock seconds to wait for messages that are already on their way: the episode's first status after a
reset, the bridge's final status after the action's result, the goal's result after a cancel."""


@dataclass(frozen=True)
class EvaluatorParams:
    episodes: int = 100
    """First N pairs of the world's target list."""
    output_dir: str = "~/.ros/rl_slam/evaluate"
    """Where episodes.csv and summary.json go."""
    seed: int = 0
    """Episode i resets the bridge with seed + i (its sensor and odometry noise), as `rosrun rl_slam evaluate`."""
    targets: str = ""
    """Target list file; empty: the world's (worlds/targets/<world>.yaml, else drawn once and stored)."""
    planner: str = "move_base"
    """Name of the planner under test, written into summary.json."""
    episode_timeout: float = 120.0
    """Wall-clock seconds per episode; past them the goal is cancelled and the episode counts as timed out."""
    server_timeout: float = 60.0
    """Wall-clock seconds to wait for the bridge's reset service and the move_base action server, and for an
    episode's first status (resetting again every 2 s until it comes)."""
    judge: str = "bridge"
    """bridge: the bridge's episode outcome (reached within its episode/goal_tolerance of the true pose, the paper's
    d_min, whatever the planner reports); planner: the planner's own result, checked against the true pose."""
    goal_tolerance: float = 0.2
    """judge planner: m from the goal the true position may lie when the action succeeds."""

    def __post_init__(self) -> None:
        if self.judge not in JUDGES:
            raise ValueError(f"judge must be one of {', '.join(JUDGES)}, got '{self.judge}'")
        if self.goal_tolerance <= 0.0:
            raise ValueError(f"goal_tolerance must be > 0, got {self.goal_tolerance}")


class EvaluationError(RuntimeError):
    """Something that stops the evaluation: no server, a refused reset, a bridge that stopped publishing."""


class EvaluatorNode:
    def __init__(self, params: EvaluatorParams, world: World, robot: RobotModel, control_period: float) -> None:
        self.params = params
        self.world = world
        self.robot = robot
        self.world_frame = rospy.get_param("sim_bridge/world_frame", "map")
        self.control_period = control_period
        self._lock = threading.Condition()
        # Statuses by episode index: the first (step 0, right after the reset), the latest, and the first one with
        # an outcome. Kept by index because the first may arrive before reset_episode's answer names the episode.
        self._first: Dict[int, EpisodeStatus] = {}
        self._latest: Dict[int, EpisodeStatus] = {}
        self._final: Dict[int, EpisodeStatus] = {}
        self._truth_xy: Dict[int, Tuple[float, float]] = {}  # true (x, y) by stamp (ns) since the last episode
        self.off_goal = 0
        """judge planner: goals whose action succeeded with the true position beyond goal_tolerance."""
        # Unbounded queues: a status or pose dropped while this node is starved of CPU would change a record.
        rospy.Subscriber("sim_bridge/episode_status", EpisodeStatus, self._on_status, queue_size=None,
                         tcp_nodelay=True)
        self._truth = rospy.Subscriber("sim_bridge/ground_truth", Odometry, self._on_truth, queue_size=None,
                                       tcp_nodelay=True)
        # The bridge's d_min (0: its episodes do not end at their goal), which judge bridge scores by.
        self.bridge_goal_tolerance = float(rospy.get_param("sim_bridge/episode/goal_tolerance",
                                                           EpisodeParams.goal_tolerance))
        if params.judge == "planner" and self.bridge_goal_tolerance > 0.0:
            raise EvaluationError("judge planner needs a bridge whose episodes do not end at their goal: set "
                                  "sim_bridge/episode/goal_tolerance to 0 (evaluate.launch judge:=planner does)")
        if params.judge == "bridge" and self.bridge_goal_tolerance == 0.0:
            raise EvaluationError("judge bridge needs a bridge whose episodes end at their goal, and "
                                  "sim_bridge/episode/goal_tolerance is 0 (a free-driving bridge, as sim.launch "
                                  "demo:=false): use judge planner")
        self._connect()

    def _connect(self) -> None:
        try:
            rospy.wait_for_service("sim_bridge/reset_episode", timeout=self.params.server_timeout)
        except rospy.ROSException:
            raise EvaluationError(f"no sim_bridge/reset_episode service within {self.params.server_timeout:.0f} s")
        self._reset = rospy.ServiceProxy("sim_bridge/reset_episode", ResetEpisode, persistent=True)
        self._client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        # wait_for_server's own timeout runs on simulated time, which in lockstep stands still: bound it on the wall.
        waiter = threading.Thread(target=self._client.wait_for_server, daemon=True)
        waiter.start()
        waiter.join(self.params.server_timeout)
        if waiter.is_alive():
            raise EvaluationError(f"no move_base action server within {self.params.server_timeout:.0f} s")

    def _on_status(self, msg: EpisodeStatus) -> None:
        with self._lock:
            if msg.step == 0:
                self._first.setdefault(msg.episode, msg)
            if msg.outcome != Outcome.RUNNING:
                self._final.setdefault(msg.episode, msg)
            self._latest[msg.episode] = msg
            self._lock.notify_all()

    def _on_truth(self, msg: Odometry) -> None:
        with self._lock:
            self._truth_xy[msg.header.stamp.to_nsec()] = (msg.pose.pose.position.x, msg.pose.pose.position.y)

    def _wait(self, predicate, timeout: float) -> bool:
        """Waits on the wall clock (lockstep time waits for the planner) until predicate() holds, under the lock."""
        deadline = time.monotonic() + timeout
        with self._lock:
            while not predicate():
                remaining = deadline - time.monotonic()
                if rospy.is_shutdown():
                    raise EvaluationError("ROS shut down")
                if remaining <= 0:
                    return False
                self._lock.wait(min(remaining, 0.1))
        return True

    # --- episodes -------------------------------------------------------------------------------------------

    def run(self, targets: TargetList) -> List[EpisodeRecord]:
        records: List[EpisodeRecord] = []
        started = time.monotonic()
        for index, pair in enumerate(targets.pairs):
            records.append(self.run_episode(index, pair))
            if (index + 1) % 10 == 0 or index + 1 == len(targets.pairs):
                summary = summarise(records)
                rospy.loginfo("evaluator: %d/%d episodes, success %.0f %%, %d collisions, %d time-outs, %.0f s",
                              len(records), len(targets.pairs), 100 * summary["success_ratio"],
                              summary["collisions"], summary["timeouts"], time.monotonic() - started)
        return records

    def run_episode(self, index: int, pair: TargetPair) -> EpisodeRecord:
        request = ResetEpisodeRequest(reseed=True, seed=self.params.seed + index, set_start=True,
                                      start=Pose2D(*pair.start), set_goal=True,
                                      goal=Point(pair.goal[0], pair.goal[1], 0.0))
        episode = self._start_episode(index, request)
        first_stamp = self._first[episode].header.stamp

        goal = MoveBaseGoal()
        goal.target_pose.header.frame_id = self.world_frame
        goal.target_pose.header.stamp = first_stamp  # the server uses no observation older than the reset
        goal.target_pose.pose.position.x, goal.target_pose.pose.position.y = pair.goal
        goal.target_pose.pose.orientation.w = 1.0
        action_done = threading.Event()
        at_result: List[EpisodeStatus] = []  # the bridge's latest status when the action ended
        self._client.send_goal(goal, done_cb=lambda state, result: self._notify(action_done, at_result, episode))
        in_time = self._wait(lambda: action_done.is_set() or episode in self._final, self.params.episode_timeout)
        if action_done.is_set():
            if self.params.judge == "planner":
                return self._record_planner_verdict(index, episode, first_stamp, at_result[0])
            # The server judged a step whose status, if it ended the episode, is on its way here too.
            self._wait(lambda: episode in self._final, GRACE_S)
        else:
            # The bridge ended the episode, or the wall clock ran out, while the planner still drives: stop it.
            if not in_time:
                rospy.logwarn("evaluator: episode %d: no result within %.0f s: cancelling the goal", index,
                              self.params.episode_timeout)
            self._client.cancel_goal()
            self._wait(action_done.is_set, GRACE_S)
        return self._record(index, episode, first_stamp)

    def _start_episode(self, index: int, request: ResetEpisodeRequest) -> int:
        """The bridge's episode for the request, once its first status is here. A status lost to a connection still
        being made (a rospy subscriber's first messages can be, from a bridge that does not latch its status as
        sim_bridge_node does in lockstep) is asked for again by the same reseeded reset, which starts the same
        episode; after ~server_timeout of that the evaluation stops."""
        deadline = time.monotonic() + self.params.server_timeout
        while True:
            response = self._reset(request)
            if not response.success:
                raise EvaluationError(f"episode {index}: sim_bridge/reset_episode refused the pair: "
                                      f"{response.message}")
            if self._wait(lambda: response.episode in self._first, GRACE_S):
                return response.episode
            if time.monotonic() > deadline:
                raise EvaluationError(f"episode {index}: no episode status from the bridge after its resets for "
                                      f"{self.params.server_timeout:.0f} s")
            rospy.logwarn("evaluator: episode %d: no episode status after the reset: resetting again", index)

    def _notify(self, event: threading.Event, at_result: List[EpisodeStatus], episode: int) -> None:
        with self._lock:
            at_result.append(self._latest[episode])
            event.set()
            self._lock.notify_all()

    def _record_planner_verdict(self, index: int, episode: int, first_stamp: rospy.Time,
                                at_result: EpisodeStatus) -> EpisodeRecord:
        """judge planner: the record of a goal the planner ended, judged by planner_outcome."""
        bridge_outcome = Outcome(at_result.outcome)
        state, text = self._client.get_state(), self._client.get_goal_status_text()
        outcome = planner_outcome(state == GoalStatus.SUCCEEDED, at_result.goal_distance, self.params.goal_tolerance,
                                  bridge_outcome)
        if bridge_outcome != Outcome.RUNNING:  # the bridge ended the episode first: up to its final status
            with self._lock:
                at_result = self._final[episode]
        elif state == GoalStatus.SUCCEEDED and outcome != "reached":
            self.off_goal += 1
            rospy.logwarn("evaluator: episode %d: the planner succeeded (%s) %.3f m from the goal: not reached",
                          index, text, at_result.goal_distance)
        elif outcome != "reached":
            rospy.loginfo("evaluator: episode %d: the goal ended %s: %s", index, GoalStatus.to_string(state), text)
        return self._record(index, episode, first_stamp, at_result, outcome)

    def _record(self, index: int, episode: int, first_stamp: rospy.Time, last: Optional[EpisodeStatus] = None,
                outcome: Optional[str] = None) -> EpisodeRecord:
        """The episode up to its final status (or `last`, with the given `outcome`, where the planner decided)."""
        with self._lock:
            final = self._final.get(episode)
            if last is None:
                last = final if final is not None else self._latest[episode]
            end = last.header.stamp.to_nsec()
        # The last step's pose comes on its own topic and may still be on its way.
        self._wait(lambda: end in self._truth_xy, GRACE_S if self._truth.get_num_connections() > 0 else 0.0)
        with self._lock:
            xy = np.array([self._truth_xy[s] for s in sorted(self._truth_xy) if first_stamp.to_nsec() <= s <= end])
            self._truth_xy = {s: p for s, p in self._truth_xy.items() if s > end}
        if final is None and outcome is None:
            rospy.logwarn("evaluator: episode %d: the goal ended (%s: %s) while the bridge's episode ran: counted "
                          "as timed out", index, GoalStatus.to_string(self._client.get_state()),
                          self._client.get_goal_status_text())
        if len(xy) == 0:
            rospy.logwarn_once("evaluator: no sim_bridge/ground_truth: path length and clearance are NaN")
        path_length, clearance = trajectory_metrics(self.world, self.robot.radius, xy)
        outcome = outcome or episode_outcome(Outcome(last.outcome))
        if outcome == "timed_out":  # how near it came tells a planner that gives up early from one that is lost
            rospy.loginfo("evaluator: episode %d timed out after %d actions, %.2f m from the goal", index, last.step,
                          last.goal_distance)
        return EpisodeRecord(index=index, outcome=outcome, actions=last.step, path_length_m=path_length,
                             time_s=last.step * self.control_period, min_clearance_m=clearance)


def write_results(output_dir: Path, records: List[EpisodeRecord], extra: Dict[str, Any]) -> Dict[str, Any]:
    """output_dir/episodes.csv and output_dir/summary.json (summarise() plus `extra`); returns the summary."""
    output_dir.mkdir(parents=True, exist_ok=True)
    write_episodes_csv(output_dir / "episodes.csv", records)
    summary = {**summarise(records), **extra}
    (output_dir / "summary.json").write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
    return summary


def _bridge_odometry() -> str:
    """perfect or drifting, as `rosrun rl_slam evaluate` records it: from the bridge's ~odometry parameters."""
    return ros_params.load(OdometryNoise, "sim_bridge/odometry").label


def main() -> None:
    init_node("evaluator")
    started = time.monotonic()
    try:
        params = ros_params.load(EvaluatorParams, "~")
        world, robot, control_period = BridgeWorld()()
        targets = targets_for(world, robot, params.targets or None)
        targets = targets.first(params.episodes)
        output_dir = Path(params.output_dir).expanduser()
        rospy.loginfo("evaluator: %s on %d pairs of %s through the move_base action, seed %d, into %s",
                      params.planner, len(targets.pairs), world.name, params.seed, output_dir)
        evaluator = EvaluatorNode(params, world, robot, control_period)
        records = evaluator.run(targets)
        judged = ({"judge": "planner", "goal_tolerance": params.goal_tolerance,
                   "planner_succeeded_off_goal": evaluator.off_goal} if params.judge == "planner" else
                  {"judge": "bridge", "goal_tolerance": evaluator.bridge_goal_tolerance})
        summary = write_results(output_dir, records, {
            **judged, "world": world.name, "robot": robot.name, "planner": params.planner, "seed": params.seed,
            "max_actions": rospy.get_param("sim_bridge/episode/max_steps", EpisodeParams.max_steps),
            "odometry": _bridge_odometry(), "interface": "move_base_msgs/MoveBaseAction",
            "wall_time_s": round(time.monotonic() - started, 1)})
    except (EvaluationError, ValueError, OSError, rospy.ROSException, rospy.ServiceException) as exc:
        rospy.logfatal("evaluator: %s", exc)
        rospy.signal_shutdown("evaluation failed")
        raise SystemExit(1)
    actions = ("%.1f +- %.1f actions" % (summary["actions_mean"], summary["actions_std"])
               if summary["actions_mean"] is not None else "no success")
    rospy.loginfo("evaluator: done in %.0f s: success %.0f %%, %s; %s", summary["wall_time_s"],
                  100 * summary["success_ratio"], actions, output_dir / "summary.json")
    rospy.signal_shutdown("evaluation finished")
