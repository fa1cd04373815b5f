"""rl_slam: map-less DDPG navigation trained with a SLAM-shaped reward."""
