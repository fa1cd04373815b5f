# Env-1-large: Env-1's layout scaled 1.5x, a training room for the Jackal (README "Training as the Jackal").
# Every position and size is Env-1's times 1.5; wall thickness and height are Env-1's. Schema: src/rl_slam/sim/world.py.
name: Env-1-large
description: Env-1 scaled 1.5x, 8.25 m x 6 m, for the Jackal (2.5 x 1.8 times the ROSbot's footprint).
size: [8.25, 6.0]
wall_thickness: 0.1
height: 0.5
walls:
  - {start: [-1.2, 3.0], end: [-1.2, 1.05], thickness: 0.1}
  - {start: [1.8, -3.0], end: [1.8, -1.35], thickness: 0.1}
boxes:
  - {center: [-2.85, -1.35], size: [1.05, 0.6]}
  - {center: [0.45, 0.6], size: [0.75, 0.75], yaw: 0.4}
  - {center: [3.15, 1.5], size: [0.6, 1.2]}
cylinders:
  - {center: [-2.85, 1.65], radius: 0.3}
  - {center: [-0.3, -1.65], radius: 0.375}
  - {center: [3.3, -1.65], radius: 0.225}
