# The reward of one step, published by reward_server_node after every episode status of the bridge.
Header header              # stamp: the step's (= its EpisodeStatus stamp); frame_id: the map frame
uint32 episode
uint32 step
uint8 event                # rl_slam/EpisodeStatus outcome of the step (0 running, 1 reached, 2 collided, 3 timed out)
float32 reward             # what the agent learns from
float32 distance_term      # 1 - exp(decay_rate * d), before dense_scale
float32 map_term           # r_m = P * mean exp(-c_j) over the occupied cells in view (0 for the standard reward)
float32 event_term         # r_reached, r_crashed, the time-out reward, or 0
float32 goal_distance      # [m] d, from the particle filter's pose (map -> base_link)
float32 map_confidence     # P of the latest map posterior (0 before the first one)
uint32 occupied_in_view    # k
uint32 posterior_sequence  # of the map posterior used (0: none yet)
