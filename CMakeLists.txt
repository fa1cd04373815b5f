cmake_minimum_required(VERSION 3.10)
project(rl_slam)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED COMPONENTS
  dynamic_reconfigure
  geometry_msgs
  message_generation
  nav_msgs
  rosbag
  roscpp
  sensor_msgs
  std_msgs
  std_srvs
  tf2
  tf2_msgs
  tf2_ros
  visualization_msgs
)

catkin_python_setup()

add_message_files(FILES EpisodeStatus.msg MapCorrection.msg MapPosterior.msg RewardTerms.msg)
add_service_files(FILES GetMapperState.srv LoadWorld.srv ResetEpisode.srv SetInitialPose.srv SetMapperState.srv)
generate_messages(DEPENDENCIES geometry_msgs std_msgs)
generate_dynamic_reconfigure_options(cfg/Mapper.cfg cfg/Reward.cfg)

catkin_package(
  CATKIN_DEPENDS dynamic_reconfigure geometry_msgs message_runtime nav_msgs roscpp sensor_msgs std_msgs std_srvs
                 visualization_msgs
)

# The mapper: a ROS-free core (Eigen only; no catkin include paths reach it, so #include <ros/ros.h> fails there)
# with its offline tools, then the ROS glue and the node.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
add_library(rl_slam_core
  src/core/carmen_log.cc
  src/core/grid_map.cc
  src/core/map_io.cc
  src/core/map_posterior.cc
  src/core/mapper_options.cc
  src/core/motion_model.cc
  src/core/parallel_executor.cc
  src/core/particle_weights.cc
  src/core/rbpf_mapper.cc
  src/core/relation_error.cc
  src/core/scan_matcher.cc
  src/core/trajectory_fill.cc
)
target_include_directories(rl_slam_core PUBLIC include)
target_link_libraries(rl_slam_core PUBLIC Eigen3::Eigen Threads::Threads)
target_compile_options(rl_slam_core PRIVATE -Wall -Wextra)

# The core behind a C interface, loaded by the ROS-free Python environment (rl_slam.env.rbpf_map) through ctypes.
add_library(rl_slam_mapper_c SHARED src/core/mapper_c.cc)
target_link_libraries(rl_slam_mapper_c PRIVATE rl_slam_core)
target_compile_options(rl_slam_mapper_c PRIVATE -Wall -Wextra)

add_executable(relations_error src/core/relations_error_main.cc)
target_link_libraries(relations_error PRIVATE rl_slam_core)

add_library(rl_slam_ros src/ros/bag_log.cc src/ros/mapper_ros.cc src/ros/msg_conversion.cc src/ros/param_loading.cc)
target_include_directories(rl_slam_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_include_directories(rl_slam_ros PUBLIC src/ros)
target_link_libraries(rl_slam_ros PUBLIC rl_slam_core ${catkin_LIBRARIES})
add_dependencies(rl_slam_ros ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg)

# CARMEN logs with the core alone; rosbags too, with the ROS-side bag reader linked in.
add_executable(rbpf_offline src/core/rbpf_offline_main.cc)
target_link_libraries(rbpf_offline PRIVATE rl_slam_ros)
target_compile_definitions(rbpf_offline PRIVATE RL_SLAM_WITH_ROSBAG)
target_compile_options(rbpf_offline PRIVATE -Wall -Wextra)

add_executable(mapper_node src/mapper_node.cc)
target_link_libraries(mapper_node PRIVATE rl_slam_ros)

install(TARGETS mapper_node rbpf_offline relations_error RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS rl_slam_core rl_slam_mapper_c rl_slam_ros
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})

# Python executables: thin shims over rl_slam.nodes / rl_slam tools. catkin writes devel-space relays that run
# them with the interpreter this workspace was configured with (the one that sees Debian's ROS).
catkin_install_python(PROGRAMS
  scripts/bench_agent
  scripts/bench_env
  scripts/bench_sim
  scripts/bench_slam
  scripts/ddpg_agent_node
  scripts/demo_driver_node
  scripts/evaluate
  scripts/evaluate_node
  scripts/mapper_probe
  scripts/mapper_state
  scripts/move_base_server_node
  scripts/policy_navigator_node
  scripts/render_worlds
  scripts/reproduce
  scripts/reward_landscape
  scripts/reward_server_node
  scripts/sim_bridge_node
  scripts/tune_reward
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)
install(DIRECTORY config launch worlds DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(roslaunch REQUIRED)
  find_package(rostest REQUIRED)
  roslaunch_add_file_check(launch)
  # The mapper core: no ROS, no roscore.
  catkin_add_gtest(rl_slam_core_test
    test/core/grid_map_test.cc test/core/map_posterior_test.cc test/core/mapper_options_test.cc
    test/core/motion_model_test.cc test/core/rbpf_mapper_test.cc
    test/core/real_data_test.cc test/core/relation_error_test.cc test/core/scan_matcher_test.cc
    test/core/test_main.cc)
  target_link_libraries(rl_slam_core_test rl_slam_core)
  # Message conversion: ROS headers, no roscore.
  catkin_add_gtest(ros_glue_test test/ros/bag_log_test.cc test/ros/msg_conversion_test.cc)
  target_link_libraries(ros_glue_test rl_slam_ros GTest::gtest_main)
  # The bridge node on a real master: topics, frames, lockstep /clock, reset_episode.
  add_rostest(test/ros/sim_bridge.test)
  # The mapper behind the bridge: map, map -> odom, posterior, dynamic_map, ~reset.
  add_rostest(test/ros/mapper_node.test)
  # RosNavEnv over the bridge, mapper and reward server, under gymnasium's environment checker.
  add_rostest(test/ros/ros_env.test)
  # train.launch with a tiny budget: CSV, checkpoint, plots, summary; then a resumed run.
  add_rostest(test/ros/train_launch.test)
  # evaluate.launch: the baseline through the move_base action on a few Env-2 targets; a goal cancelled mid-way.
  add_rostest(test/ros/evaluate_launch.test)
  # policy_navigator_node: a trained policy on the realtime bridge's 360-degree scan and tf, through move_base.
  add_rostest(test/ros/policy_navigator.test)
  # ROS-free Python cores (simulator, reward, agent): pytest, no roscore. Two workers (pytest-xdist): the learning
  # test takes one for its minutes while the other runs the rest; more would only add torch imports.
  set(pytest_xml ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-python.xml)
  catkin_run_tests_target("pytest" "python" "pytest-python.xml"
    COMMAND "${PYTHON_EXECUTABLE} -m pytest ${PROJECT_SOURCE_DIR}/test/python -q -p no:cacheprovider -n 2 --junitxml=${pytest_xml}"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
