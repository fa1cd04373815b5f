"""What the rostests that drive the bridge through the move_base action share: the latest message of each topic,
an episode started at a target pair, and the action client, each waited for on the wall clock."""

import threading

import actionlib
import rospy
from geometry_msgs.msg import Point, Pose2D
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal

from wall_clock import wait_for  # test/ros/wall_clock.py


class LatestMessages:
    """The last message of each subscribed topic, by key."""

    def __init__(self):
        self._lock = threading.Lock()
        self._messages = {}

    def subscribe(self, topic, msg_type, key):
        rospy.Subscriber(topic, msg_type, self._store, key, queue_size=10)

    def _store(self, msg, key):
        with self._lock:
            self._messages[key] = msg

    def get(self, key):
        with self._lock:
            return self._messages.get(key)

    def __getitem__(self, key):
        msg = self.get(key)
        if msg is None:
            raise KeyError(f"no message '{key}' yet")
        return msg


def action_client(name, timeout):
    """A move_base action client once its server answers; wait_for_server's own timeout runs on simulated time,
    which stands still in lockstep, so it is bounded on the wall clock."""
    client = actionlib.SimpleActionClient(name, MoveBaseAction)
    waiter = threading.Thread(target=client.wait_for_server, daemon=True)
    waiter.start()
    waiter.join(timeout)
    assert not waiter.is_alive(), f"no {name} action server"
    return client


def start_episode(reset, latest, pair, timeout):
    """The bridge's episode at the pair's start with its goal; its first episode status. `reset`: a proxy of
    sim_bridge/reset_episode; `latest`: LatestMessages with the bridge's status under 'status'."""
    response = reset(set_start=True, start=Pose2D(*pair.start), set_goal=True,
                     goal=Point(pair.goal[0], pair.goal[1], 0.0))
    assert response.success, response.message
    assert wait_for(lambda: latest.get("status") is not None and latest["status"].episode == response.episode,
                    timeout), f"no status of episode {response.episode}"
    return latest["status"]


def move_base_goal(xy, frame, stamp=None):
    """A MoveBaseGoal at (x, y) in `frame`; stamp None: zero, the latest transform."""
    goal = MoveBaseGoal()
    goal.target_pose.header.frame_id = frame
    if stamp is not None:
        goal.target_pose.header.stamp = stamp
    goal.target_pose.pose.position.x, goal.target_pose.pose.position.y = xy
    goal.target_pose.pose.orientation.w = 1.0
    return goal
