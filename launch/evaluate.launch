<!-- Evaluates a planner through the standard move_base action on a world's fixed target list; ends when done.
     roslaunch rl_slam evaluate.launch [planner:=baseline|policy|move_base] [policy:=ACTOR.pt] [world:=Env-1]
                                       [episodes:=100] [output_dir:=...] [seed:=0] [perfect_odometry:=true]
                                       [judge:=planner] [mapper:=true] [gui:=true]
     Results in output_dir: episodes.csv and summary.json, as `rosrun rl_slam evaluate` writes them.
     planner:=move_base starts no planner: run your own move_base node (named move_base, e.g. with
     config/move_base.yaml) beside this launch. It runs on ROS time at its own rates, so the bridge then steps in
     realtime mode (wall-clock paced, times realtime_factor) instead of lockstep.
     judge:=planner: the planner decides when it has arrived, as a robot without ground truth must (the bridge's
     episodes do not end at the goal; success: the action succeeded with the true position within goal_tolerance).
     mapper:=true: mapper_node's map -> odom instead of the identity, for a planner that localizes on its map. -->
<launch>
  <arg name="world" default="Env-1" doc="shipped world name (Env-1, Env-2, Env-3) or world YAML path"/>
  <arg name="robot" default="rosbot" doc="rosbot or jackal"/>
  <arg name="planner" default="baseline" doc="baseline, policy (a trained actor) or move_base (yours, started separately)"/>
  <arg name="policy" default="" doc="planner:=policy: actor.pt or checkpoint.pt written by training"/>
  <arg name="config" default="" doc="planner:=policy with an actor.pt: its DDPG parameter file (empty: the paper's)"/>
  <arg name="episodes" default="100" doc="first N pairs of the world's target list"/>
  <arg name="max_actions" default="300" doc="actions per episode (the paper's 300)"/>
  <arg name="output_dir" default="$(env HOME)/.ros/rl_slam/evaluate_$(arg planner)_$(arg world)"/>
  <arg name="seed" default="0" doc="episode i: sensor and odometry noise seeded with seed + i"/>
  <arg name="episode_timeout" default="120" doc="wall-clock seconds per episode before its goal is cancelled"/>
  <arg name="realtime_factor" default="1.0" doc="planner:=move_base: simulated seconds per wall-clock second"/>
  <arg name="perfect_odometry" default="false"
       doc="true: odometry that does not drift, so the goal the policy sees is the true one (a diagnosis, not the paper's test)"/>
  <arg name="goal_tolerance" default="0.2" doc="m from the goal (true position) for success: the paper's d_min"/>
  <arg name="judge" default="bridge"
       doc="bridge: the bridge's episode ends at goal_tolerance of the true pose; planner: the planner's own result, checked against the true pose"/>
  <arg name="mapper" default="false" doc="run mapper_node (false: an identity map -> odom)"/>
  <arg name="gui" default="false" doc="RViz (apt-get install rviz)"/>

  <param name="/use_sim_time" value="true"/>

  <node pkg="rl_slam" type="sim_bridge_node" name="sim_bridge" output="log" required="true">
    <param name="world" type="str" value="$(arg world)"/>
    <param name="robot" type="str" value="$(arg robot)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="mode" value="$(eval 'realtime' if planner == 'move_base' else 'lockstep')"/>
    <param name="realtime_factor" value="$(arg realtime_factor)"/>
    <!-- The bridge ends an episode at the same action count as the planner: it records the time-out. -->
    <param name="episode/max_steps" value="$(arg max_actions)"/>
    <param name="episode/goal_tolerance" value="$(eval 0.0 if judge == 'planner' else goal_tolerance)"/>
    <param if="$(arg perfect_odometry)" name="odometry/translation_std" value="0.0"/>
    <param if="$(arg perfect_odometry)" name="odometry/rotation_per_translation_std" value="0.0"/>
    <param if="$(arg perfect_odometry)" name="odometry/rotation_std" value="0.0"/>
  </node>

  <!-- No mapper: the identity map -> odom, as in sim.launch (odometry restarts at the true pose every episode). -->
  <node unless="$(arg mapper)" pkg="tf2_ros" type="static_transform_publisher" name="map_to_odom"
        args="0 0 0 0 0 0 map odom"/>
  <include if="$(arg mapper)" file="$(find rl_slam)/launch/mapper.launch">
    <arg name="seed" value="$(arg seed)"/>
  </include>

  <node unless="$(eval planner == 'move_base')" pkg="rl_slam" type="move_base_server_node" name="move_base"
        output="screen" required="true">
    <param name="planner" type="str" value="$(arg planner)"/>
    <param name="policy" type="str" value="$(arg policy)"/>
    <param name="config" type="str" value="$(arg config)"/>
    <param name="max_actions" value="$(arg max_actions)"/>
    <param name="goal_tolerance" value="$(arg goal_tolerance)"/>
  </node>

  <node pkg="rl_slam" type="evaluate_node" name="evaluator" output="screen" required="true">
    <param name="episodes" value="$(arg episodes)"/>
    <param name="output_dir" type="str" value="$(arg output_dir)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="planner" type="str" value="$(arg planner)"/>
    <param name="episode_timeout" value="$(arg episode_timeout)"/>
    <param name="judge" type="str" value="$(arg judge)"/>
    <param name="goal_tolerance" value="$(arg goal_tolerance)"/>
  </node>

  <node if="$(arg gui)" pkg="rviz" type="rviz" name="rviz" args="-d $(find rl_slam)/config/sim.rviz"/>
</launch>
