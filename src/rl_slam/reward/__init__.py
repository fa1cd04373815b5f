"""ROS-free reward: the paper's standard reward and its SLAM-shaped variant (numpy only)."""
