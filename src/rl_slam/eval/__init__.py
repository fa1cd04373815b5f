"""ROS-free evaluation: fixed target lists, episode metrics, and a runner for any policy in a NavEnv."""
