"""Driving a real robot with a trained policy: the ROS-free parts of policy_navigator_node."""
