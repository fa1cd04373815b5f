# Env-3: unseen, more cluttered than Env-1: narrower passages, more obstacles. Schema: src/rl_slam/sim/world.py.
name: Env-3
description: Evaluation room, 5.5 m x 4 m, a wall stub and eleven obstacles with passages down to 0.55 m.
size: [5.5, 4.0]
wall_thickness: 0.1
height: 0.5
walls:
  - {start: [0.0, 2.0], end: [0.0, 1.0], thickness: 0.1}
boxes:
  - {center: [-2.0, 1.3], size: [0.5, 0.4]}
  - {center: [-1.0, 0.3], size: [0.4, 0.7], yaw: 0.3}
  - {center: [-2.1, -1.1], size: [0.5, 0.5]}
  - {center: [1.0, 0.9], size: [0.6, 0.3], yaw: -0.5}
  - {center: [2.2, -0.2], size: [0.4, 0.6]}
  - {center: [0.6, -1.4], size: [0.5, 0.4]}
cylinders:
  - {center: [-1.0, 1.5], radius: 0.15}
  - {center: [-0.9, -1.2], radius: 0.25}
  - {center: [0.3, -0.1], radius: 0.2}
  - {center: [1.9, 1.4], radius: 0.2}
  - {center: [1.5, -0.8], radius: 0.15}
