"""What every rl_slam node does first."""

import sys

import rospy


def init_node(name: str, **kwargs) -> None:
    """rospy.init_node, with stdout written line by line: rospy logs to stdout without a flush, so where stdout is a
    pipe or a file (`roslaunch ... | tee`, a test reading a node's output) a node's progress would otherwise come a
    buffer at a time, or only at its exit."""
    if hasattr(sys.stdout, "reconfigure"):  # a TextIOWrapper (not a replacement that a caller installed)
        sys.stdout.reconfigure(line_buffering=True)
    rospy.init_node(name, **kwargs)
