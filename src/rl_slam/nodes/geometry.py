"""Plane geometry of ROS messages."""

import math
from typing import Tuple


def quaternion_yaw(q) -> float:
    """The rotation about z of a geometry_msgs Quaternion (rad)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def planar_pose(pose) -> Tuple[float, float, float]:
    """(x, y, yaw) of a geometry_msgs Pose."""
    return pose.position.x, pose.position.y, quaternion_yaw(pose.orientation)
