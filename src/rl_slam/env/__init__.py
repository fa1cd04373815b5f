"""gymnasium environments of the navigation task (ROS-free here; the ROS one lives in rl_slam.nodes)."""
