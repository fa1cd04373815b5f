<!-- The simulator bridge on its own: realtime by default, driven by the demo driver, RViz with gui:=true.
     roslaunch rl_slam sim.launch [world:=Env-3] [robot:=jackal] [demo:=false] [gui:=true] [mode:=lockstep] -->
<launch>
  <arg name="world" default="Env-1" doc="shipped world name (Env-1, Env-2, Env-3) or world YAML path"/>
  <arg name="robot" default="rosbot" doc="rosbot or jackal"/>
  <arg name="seed" default="0" doc="seeds episodes, lidar and odometry noise"/>
  <arg name="mode" default="realtime" doc="realtime (wall-clock paced) or lockstep (one step per cmd_vel)"/>
  <arg name="realtime_factor" default="1.0" doc="realtime mode: simulated seconds per wall-clock second"/>
  <arg name="demo" default="true"
       doc="drive the robot with the reactive demo driver to the bridge's goals (false: yours on cmd_vel, e.g. navigate.launch or teleop; episodes then end only at a collision)"/>
  <arg name="gui" default="false" doc="start RViz (apt-get install rviz)"/>
  <arg name="mapper" default="false" doc="run mapper_node (false: an identity map -> odom stands in for it)"/>

  <param name="/use_sim_time" value="true"/>

  <node pkg="rl_slam" type="sim_bridge_node" name="sim_bridge" output="screen" required="true">
    <param name="world" type="str" value="$(arg world)"/>
    <param name="robot" type="str" value="$(arg robot)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="mode" type="str" value="$(arg mode)"/>
    <param name="realtime_factor" value="$(arg realtime_factor)"/>
    <param name="auto_reset" value="true"/>
    <!-- Without the demo driver the bridge's goals mean nothing: episodes neither end at them nor time out, so
         the robot is not put elsewhere while your planner drives it (a collision still starts a new episode). -->
    <param unless="$(arg demo)" name="episode/goal_tolerance" value="0.0"/>
    <param unless="$(arg demo)" name="episode/max_steps" value="0"/>
  </node>

  <node unless="$(arg mapper)" pkg="tf2_ros" type="static_transform_publisher" name="map_to_odom"
        args="0 0 0 0 0 0 map odom"/>
  <include if="$(arg mapper)" file="$(find rl_slam)/launch/mapper.launch">
    <arg name="seed" value="$(arg seed)"/>
  </include>
  <node if="$(arg demo)" pkg="rl_slam" type="demo_driver_node" name="demo_driver" output="screen"/>
  <node if="$(arg gui)" pkg="rviz" type="rviz" name="rviz" args="-d $(find rl_slam)/config/sim.rviz"/>
</launch>
