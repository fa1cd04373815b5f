# What the reward needs of the map posterior, published by mapper_node: the occupied cells of the best particle's
# map and the map confidence P. Sent only when P or the occupied cells changed by more than the node's thresholds
# (~posterior_update_threshold, ~occupied_change_threshold), not megabytes per step.
Header header                  # frame_id: ~map_frame; stamp: the scan that produced this map
uint32 sequence                # 1, 2, ... since the node started or was reset
float32 map_confidence         # P in [0.5, 1]: geometric mean of max(p, 1 - p) over the observed cells
float32 resolution             # [m] cell size
float32[] occupied_x           # [m] centres of the cells with p > ~occ_thresh, in ~map_frame
float32[] occupied_y
float64 pose_entropy           # [nats] of a Gaussian fitted to the weighted particle poses
float64 effective_sample_size  # Neff at the last integrated scan, in [1, ~particles]
