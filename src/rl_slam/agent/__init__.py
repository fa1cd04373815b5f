"""ROS-free DDPG agent (torch): networks, exploration noise, replay buffer, updates, checkpoints."""
