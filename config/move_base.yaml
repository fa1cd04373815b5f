# ROS move_base (Noetic names) set up like our baseline (src/rl_slam/baseline/planner.py, PlannerParams), for
# `roslaunch rl_slam evaluate.launch planner:=move_base` with the ROSbot. Debian packages no move_base, so this file
# is untested here. Start move_base beside evaluate.launch, in the same ROS master:
#   <node pkg="move_base" type="move_base" name="move_base" output="screen">
#     <rosparam file="$(find rl_slam)/config/move_base.yaml" command="load"/>
#   </node>
# It subscribes `scan` (the bridge's 360-beam, 8 m scan) and `odom` and publishes `cmd_vel`; tf comes from the bridge
# (odom -> base_link -> laser) and evaluate.launch (identity map -> odom).
# Differences from the baseline that stay: move_base sees the room through the scan (there is no map of the world to
# serve; with a map, e.g. one from mapper_node saved by map_server, add a static_layer to global_costmap), its
# costs are costmap_2d's 0-252 (occdist_scale is ours divided by 252), and its inflation keeps the inscribed radius.

controller_frequency: 10.0        # Hz: the paper's and the baseline's control rate
planner_frequency: 0.0            # plan once per goal (and on recovery), as the baseline
controller_patience: 5.0          # s
planner_patience: 5.0             # s
oscillation_timeout: 5.0          # s: the baseline's stuck_steps (50 periods)
oscillation_distance: 0.05        # m: the baseline's stuck_progress
recovery_behavior_enabled: true
clearing_rotation_allowed: true   # the baseline's recovery turns in place towards the path
shutdown_costmaps: false
base_global_planner: global_planner/GlobalPlanner
base_local_planner: dwa_local_planner/DWAPlannerROS

GlobalPlanner:
  use_dijkstra: false             # A*, as the baseline
  use_grid_path: true             # a cell path, as the baseline's A* (before its string pulling)
  default_tolerance: 0.0

DWAPlannerROS:
  # Velocities: the policy's caps (NavEnv's action scale, PlannerParams max_linear_speed / max_angular_speed);
  # forward only, as the agent.
  max_vel_x: 0.25
  min_vel_x: 0.0
  max_vel_y: 0.0
  min_vel_y: 0.0
  max_vel_trans: 0.25
  min_vel_trans: 0.0
  max_vel_theta: 1.0
  min_vel_theta: 0.0
  # Accelerations: the ROSbot's (src/rl_slam/sim/robot.py ROSBOT: 1.0 m/s^2, 4.0 rad/s^2).
  acc_lim_x: 1.0
  acc_lim_y: 0.0
  acc_lim_trans: 1.0
  acc_lim_theta: 4.0
  # Goals: the bridge's ~episode/goal_tolerance; the targets have no orientation, so any heading is accepted.
  xy_goal_tolerance: 0.2
  yaw_goal_tolerance: 6.3
  latch_xy_goal_tolerance: true
  # Forward simulation: PlannerParams sim_time, sim_step, linear_samples, angular_samples.
  sim_time: 1.7
  sim_granularity: 0.05
  angular_sim_granularity: 0.05
  vx_samples: 7
  vy_samples: 1
  vth_samples: 21
  # Scoring: PlannerParams path_distance_bias, goal_distance_bias (both per metre in DWA as in ours),
  # occdist_scale (ours 0.6 on a 0-1 cost; DWA's cost runs to 252), forward_point_distance.
  path_distance_bias: 0.6
  goal_distance_bias: 1.0
  occdist_scale: 0.0024
  forward_point_distance: 0.325
  stop_time_buffer: 0.2
  oscillation_reset_dist: 0.05
  prune_plan: true
  holonomic_robot: false

# Both costmaps: the ROSbot's 0.200 x 0.235 m box, the baseline's inflation (PlannerParams inflation_radius,
# cost_scaling_factor) and the scan as the obstacle source.
global_costmap:
  global_frame: map
  robot_base_frame: base_link
  update_frequency: 5.0
  publish_frequency: 1.0
  transform_tolerance: 0.5
  rolling_window: false
  width: 6.0                      # m: the paper's rooms are 5.5 x 4 m, centred on the origin
  height: 6.0
  origin_x: -3.0
  origin_y: -3.0
  resolution: 0.05                # m: PlannerParams grid_resolution
  footprint: [[0.1, 0.1175], [0.1, -0.1175], [-0.1, -0.1175], [-0.1, 0.1175]]
  plugins:
    - {name: obstacle_layer, type: "costmap_2d::ObstacleLayer"}
    - {name: inflation_layer, type: "costmap_2d::InflationLayer"}
  obstacle_layer:
    observation_sources: scan
    scan: {sensor_frame: laser, data_type: LaserScan, topic: scan, marking: true, clearing: true,
           obstacle_range: 7.5, raytrace_range: 8.0, inf_is_valid: true}
  inflation_layer:
    inflation_radius: 0.55
    cost_scaling_factor: 10.0

local_costmap:
  global_frame: odom
  robot_base_frame: base_link
  update_frequency: 10.0
  publish_frequency: 2.0
  transform_tolerance: 0.5
  rolling_window: true
  width: 4.0                      # m: covers the 1.7 s rollouts (0.43 m at 0.25 m/s) with room to spare
  height: 4.0
  resolution: 0.025
  footprint: [[0.1, 0.1175], [0.1, -0.1175], [-0.1, -0.1175], [-0.1, 0.1175]]
  plugins:
    - {name: obstacle_layer, type: "costmap_2d::ObstacleLayer"}
    - {name: inflation_layer, type: "costmap_2d::InflationLayer"}
  obstacle_layer:
    observation_sources: scan
    scan: {sensor_frame: laser, data_type: LaserScan, topic: scan, marking: true, clearing: true,
           obstacle_range: 3.0, raytrace_range: 3.5, inf_is_valid: true}
  inflation_layer:
    inflation_radius: 0.55
    cost_scaling_factor: 10.0
