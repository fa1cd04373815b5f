<!-- The RBPF mapper alone, on `scan` and tf (odom -> laser): a drop-in for slam_gmapping.
     roslaunch rl_slam mapper.launch [seed:=0] [particles:=30] [threads:=0] [config:=<yaml>] -->
<launch>
  <arg name="seed" default="0" doc="mapper RNG seed: same input and seed give the same map"/>
  <arg name="particles" default="30"/>
  <arg name="config" default="$(find rl_slam)/config/mapper.yaml" doc="parameter file (gmapping names)"/>
  <arg name="scan" default="scan" doc="laser topic"/>
  <arg name="threads" default="0" doc="worker threads for the particles; 0: one per core"/>

  <node pkg="rl_slam" type="mapper_node" name="mapper" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="particles" value="$(arg particles)"/>
    <param name="num_threads" value="$(arg threads)"/>
    <remap from="scan" to="$(arg scan)"/>
  </node>
</launch>
