# Env-2: unseen, simpler than Env-1, fewer obstacles. Schema: src/rl_slam/sim/world.py.
name: Env-2
description: Evaluation room, 5.5 m x 4 m, three well separated obstacles.
size: [5.5, 4.0]
wall_thickness: 0.1
height: 0.5
boxes:
  - {center: [-1.3, 0.6], size: [0.6, 0.6]}
  - {center: [1.8, 1.1], size: [0.5, 0.3], yaw: -0.3}
cylinders:
  - {center: [0.7, -0.7], radius: 0.3}
