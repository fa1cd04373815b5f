<!-- The paper's training, end to end through ROS: simulator bridge (lockstep), mapper, reward server, DDPG agent.
     roslaunch rl_slam train.launch [reward:=slam|standard] [world:=Env-1] [episodes:=2000] [max_env_steps:=150000]
                                    [max_train_minutes:=52] [robot:=rosbot|jackal] [decay_rate:=0.25]
                                    [max_linear_speed:=0.25]
                                    [seed:=0] [output_dir:=...] [resume:=true] [gui:=true] [agent:=false]
                                    [repeatable:=true]
     By default the agent variant that learns here (config/ddpg_td3.yaml) for 1.5e5 steps or 52 minutes of training,
     whichever comes first, within the hour on 2 cores; the paper's agent exactly:
     config:=$(find rl_slam)/config/ddpg.yaml max_env_steps:=0 max_train_minutes:=0 (README "Training").
     Ends when training and the final evaluation are done; results in output_dir (actor.pt: the policy of the
     best validation). -->
<launch>
  <arg name="world" default="Env-1" doc="training world: shipped name or YAML path"/>
  <arg name="robot" default="rosbot" doc="rosbot or jackal"/>
  <arg name="reward" default="slam" doc="slam (shaped, eq. final_reward) or standard (eq. reward)"/>
  <arg name="decay_rate" default=""
       doc="the reward's gamma_r (1/m); empty: RewardParams' 0.25, chosen for a 5.5 m x 4 m room (scale it with the room)"/>
  <arg name="seed" default="0" doc="one seed for simulator, mapper and agent"/>
  <arg name="episodes" default="2000" doc="training episodes (the paper's 2000)"/>
  <arg name="max_env_steps" default="150000" doc="also stop after the episode that passes this many steps (0: none)"/>
  <arg name="max_train_minutes" default="52"
       doc="also stop after the episode that passes this many minutes of training (0: none; ignored with repeatable:=true)"/>
  <arg name="output_dir" default="$(env HOME)/.ros/rl_slam/train_$(arg reward)_seed$(arg seed)"/>
  <arg name="resume" default="false" doc="continue a killed run from output_dir/checkpoint.pt"/>
  <arg name="config" default="$(find rl_slam)/config/ddpg_td3.yaml"
       doc="DDPG hyper-parameters: the TD3 variant with 3-step returns; config/ddpg.yaml is the paper's agent"/>
  <arg name="max_linear_speed" default=""
       doc="the policy's speed cap (m/s); empty: the config's (0.25, the paper's, for a 5.5 m x 4 m room; scale it with the room)"/>
  <arg name="max_episode_steps" default="1000" doc="training episodes time out after this many steps"/>
  <arg name="eval_episodes" default="100" doc="seeded targets of the final map-less evaluation"/>
  <arg name="validate_every" default="20000" doc="steps between the map-less validations that choose actor.pt (0: none)"/>
  <arg name="validation_episodes" default="100" doc="start/goal pairs of each validation (not the evaluation's)"/>
  <arg name="mapper_scan_every" default="1" doc="publish the mapper's 360-beam scan every N steps"/>
  <arg name="mapper_config" default="$(find rl_slam)/config/mapper.yaml" doc="mapper parameter file (gmapping names)"/>
  <arg name="gui" default="false" doc="RViz (apt-get install rviz)"/>
  <arg name="agent" default="true" doc="false: the stack without ddpg_agent_node, for another agent on RosNavEnv"/>
  <arg name="repeatable" default="false"
       doc="true: each reward waits for the mapper's result of its step, and no time budget, so the same seed gives the same run (slower)"/>

  <param name="/use_sim_time" value="true"/>

  <node pkg="rl_slam" type="sim_bridge_node" name="sim_bridge" output="log" required="true">
    <param name="world" type="str" value="$(arg world)"/>
    <param name="robot" type="str" value="$(arg robot)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="mode" value="lockstep"/>
    <param name="mapper_scan_every" value="$(arg mapper_scan_every)"/>
    <param name="episode/max_steps" value="$(arg max_episode_steps)"/>
  </node>

  <!-- One mapper thread: the learner keeps the other core (results are identical for any thread count). -->
  <include file="$(find rl_slam)/launch/mapper.launch">
    <arg name="seed" value="$(arg seed)"/>
    <arg name="threads" value="1"/>
    <arg name="config" value="$(arg mapper_config)"/>
  </include>

  <node pkg="rl_slam" type="reward_server_node" name="reward_server" output="log" required="true">
    <param name="reward/shaped" value="$(eval reward == 'slam')"/>
    <param unless="$(eval decay_rate == '')" name="reward/decay_rate" value="$(arg decay_rate)"/>
    <param name="wait_for_mapper" value="$(arg repeatable)"/>
  </node>

  <node if="$(arg agent)" pkg="rl_slam" type="ddpg_agent_node" name="ddpg_agent" output="screen" required="true">
    <param name="episodes" value="$(arg episodes)"/>
    <param name="max_env_steps" value="$(arg max_env_steps)"/>
    <param name="max_train_minutes" value="$(eval 0 if repeatable else max_train_minutes)"/>
    <param name="output_dir" type="str" value="$(arg output_dir)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="resume" value="$(arg resume)"/>
    <param name="config" type="str" value="$(arg config)"/>
    <param unless="$(eval max_linear_speed == '')" name="ddpg/max_linear_speed" value="$(arg max_linear_speed)"/>
    <param name="eval_episodes" value="$(arg eval_episodes)"/>
    <param name="validate_every" value="$(arg validate_every)"/>
    <param name="validation_episodes" value="$(arg validation_episodes)"/>
  </node>

  <node if="$(arg gui)" pkg="rviz" type="rviz" name="rviz" args="-d $(find rl_slam)/config/sim.rviz"/>
</launch>
