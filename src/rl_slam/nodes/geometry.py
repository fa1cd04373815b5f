"""Plane geometry of ROS messages."""

import math


def quaternion_yaw(q) -> float:
    """The rotation about z of a geometry_msgs Quaternion (rad)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
