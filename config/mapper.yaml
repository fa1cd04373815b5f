# mapper_node settings for the simulator's 360-beam scan in a 5.5 m x 4 m room (slam_gmapping's names; every
# parameter is documented in the README under mapper_node). Anything not set keeps the node's default.
particles: 30
delta: 0.05               # m per cell
maxRange: 8.0             # m: the simulated scanner's range; longer readings are dropped
maxUrange: 8.0            # m: beams up to this long are used for matching and mapping
lskip: 1                  # match every 2nd beam (all 360 still map): half the mapper's CPU, same pose error (README)
linearUpdate: 0.25        # m: integrate a scan after this much translation ...
angularUpdate: 0.5        # rad: ... or this much rotation (gmapping's: half the scans of 0.25, same pose error: README)
temporalUpdate: -1.0      # s: or after this long (< 0: off)
map_update_interval: 2.0  # s (simulated) between map publications
posterior_update_threshold: 0.25  # publish ~map_posterior when P changed by more than this (the paper's 0.25) ...
occupied_change_threshold: 0.25   # ... or when this fraction of the occupied cells changed
