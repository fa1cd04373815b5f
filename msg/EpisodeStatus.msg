# State of the current navigation episode, published by sim_bridge_node after every step and reset.
uint8 RUNNING=0
uint8 REACHED=1      # within ~goal_tolerance of the goal
uint8 COLLIDED=2     # touched a wall or an obstacle (terminal)
uint8 TIMED_OUT=3    # ~max_episode_steps executed (a truncation, not a terminal state)

Header header                 # stamp: simulated time of the step; frame_id: ~world_frame
uint32 episode                # index of the episode since the node started
uint32 step                   # steps executed in this episode (0 right after a reset)
uint8 outcome
float32 goal_distance         # [m] ground-truth distance robot-goal, for evaluation only
geometry_msgs/Point goal      # [m] in ~world_frame (z = 0)
bool mapper_scan              # a `scan` for the mapper went out with this step (see ~mapper_scan_every)
