"""ROS-free move_base-like baseline with the map known: an A* global planner and a DWA local planner."""
