# Published by mapper_node once for every scan it receives (used, below its update thresholds, or skipped): its
# map -> odom correction after that scan, as on tf, and which ~map_posterior holds its map. A consumer that must
# stay in step with the mapper (reward_server_node in lockstep training) waits for the one of a given scan.
Header header                  # frame_id: ~map_frame; stamp: the scan's (tf's map -> odom is ~transform_tolerance later)
string child_frame_id          # ~odom_frame
geometry_msgs/Pose2D map_to_odom
uint32 posterior_sequence      # sequence of the latest ~map_posterior; 0: none since the node started or was reset
bool integrated                # the scan was integrated into the maps
