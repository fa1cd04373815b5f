# Env-1: the training room (the paper's "complex" environment). Schema: src/rl_slam/sim/world.py.
name: Env-1
description: Training room, 5.5 m x 4 m, two wall stubs, boxes and cylinders of mixed size.
size: [5.5, 4.0]
wall_thickness: 0.1
height: 0.5
walls:
  - {start: [-0.8, 2.0], end: [-0.8, 0.7], thickness: 0.1}
  - {start: [1.2, -2.0], end: [1.2, -0.9], thickness: 0.1}
boxes:
  - {center: [-1.9, -0.9], size: [0.7, 0.4]}
  - {center: [0.3, 0.4], size: [0.5, 0.5], yaw: 0.4}
  - {center: [2.1, 1.0], size: [0.4, 0.8]}
cylinders:
  - {center: [-1.9, 1.1], radius: 0.2}
  - {center: [-0.2, -1.1], radius: 0.25}
  - {center: [2.2, -1.1], radius: 0.15}
