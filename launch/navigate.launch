<!-- A trained policy drives the robot, map-less, behind the move_base action and move_base_simple/goal (RViz's
     2D Nav Goal). On a real robot, e.g. a Jackal with its front laser and a policy trained with robot:=jackal:
       roslaunch rl_slam navigate.launch policy:=$HOME/.ros/rl_slam/train_slam_seed0/actor.pt robot:=jackal \
           scan:=front/scan odom:=jackal_velocity_controller/odom
     In the simulator: roslaunch rl_slam sim.launch demo:=false, then this with use_sim_time:=true. -->
<launch>
  <arg name="policy" default="" doc="actor.pt or checkpoint.pt written by training (required)"/>
  <arg name="config" default="$(find rl_slam)/config/ddpg_td3.yaml"
       doc="with an actor.pt: the DDPG parameter file it was trained with (train.launch's default)"/>
  <arg name="robot" default="rosbot" doc="the robot the policy was trained as (rosbot or jackal)"/>
  <arg name="scan" default="scan" doc="sensor_msgs/LaserScan topic of a scanner that sees the front 180 degrees"/>
  <arg name="odom" default="odom" doc="nav_msgs/Odometry topic: the executed velocity"/>
  <arg name="cmd_vel" default="cmd_vel" doc="geometry_msgs/Twist topic the base executes"/>
  <arg name="global_frame" default="odom" doc="frame goals are held in (odom: map-less; map: with a localizer)"/>
  <arg name="base_frame" default="base_link" doc="the robot's frame"/>
  <arg name="goal_tolerance" default="0.1"
       doc="m of the robot's own pose from the goal for success: 0.1 on odometry alone, 0.15 with a localizer (README)"/>
  <arg name="max_duration" default="120" doc="s after which a goal is aborted (0: none)"/>
  <arg name="collision_guard" default="true" doc="stop before a command would bring the robot into the scan's returns"/>
  <arg name="safety_margin" default="0.01" doc="m the footprint keeps from every scan return"/>
  <arg name="map" default="map" doc="nav_msgs/OccupancyGrid topic goals are checked against, where one is published"/>
  <arg name="use_sim_time" default="false" doc="true beside sim.launch or a bag"/>

  <param if="$(arg use_sim_time)" name="/use_sim_time" value="true"/>
  <node pkg="rl_slam" type="policy_navigator_node" name="policy_navigator" output="screen" required="true">
    <param name="policy" type="str" value="$(arg policy)"/>
    <param name="config" type="str" value="$(arg config)"/>
    <param name="robot" type="str" value="$(arg robot)"/>
    <param name="global_frame" type="str" value="$(arg global_frame)"/>
    <param name="base_frame" type="str" value="$(arg base_frame)"/>
    <param name="goal_tolerance" value="$(arg goal_tolerance)"/>
    <param name="max_duration" value="$(arg max_duration)"/>
    <param name="collision_guard" value="$(arg collision_guard)"/>
    <param name="safety_margin" value="$(arg safety_margin)"/>
    <remap from="scan" to="$(arg scan)"/>
    <remap from="odom" to="$(arg odom)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
    <remap from="map" to="$(arg map)"/>
  </node>
</launch>
