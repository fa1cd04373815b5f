<?xml version="1.0"?>
<package format="3">
  <name>rl_slam</name>
  <version>0.1.0</version>
  <description>
    Map-less DDPG navigation trained with a reward shaped by a live Rao-Blackwellized particle filter map
    (Botteghi et al., "On Reward Shaping for Mobile Robot Navigation: A Reinforcement Learning and SLAM Based
    Approach"): a PyBullet simulator bridge, an RBPF grid mapper, a reward server and a DDPG agent.
  </description>
  <maintainer email="rl_slam@example.com">rl_slam developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend condition="$ROS_PYTHON_VERSION == 3">python3-setuptools</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <build_depend>eigen</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>dynamic_reconfigure</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>rosbag</depend>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>tf2</depend>
  <depend>tf2_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>visualization_msgs</depend>

  <exec_depend>rospy</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>actionlib_msgs</exec_depend>
  <exec_depend>move_base_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pybullet-pip</exec_depend>
  <exec_depend>python3-gymnasium-pip</exec_depend>
  <!-- torch: tools/setup.sh installs the CPU build (pip wheel on Debian 12, python3-torch on Debian 13) -->
  <exec_depend>python3-pytorch-pip</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>gtest</test_depend>
</package>
