"""ROS-free simulator core: worlds, robots, lidars, odometry, episodes (PyBullet, headless)."""
