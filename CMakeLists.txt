cmake_minimum_required(VERSION 3.10)
project(rl_slam)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED COMPONENTS
  geometry_msgs
  message_generation
  nav_msgs
  sensor_msgs
  std_msgs
  visualization_msgs
)

catkin_python_setup()

add_message_files(FILES EpisodeStatus.msg)
add_service_files(FILES LoadWorld.srv ResetEpisode.srv)
generate_messages(DEPENDENCIES geometry_msgs std_msgs)

catkin_package(
  CATKIN_DEPENDS geometry_msgs message_runtime nav_msgs sensor_msgs std_msgs visualization_msgs
)

# Python executables: thin shims over rl_slam.nodes / rl_slam tools. catkin writes devel-space relays that run
# them with the interpreter this workspace was configured with (the one that sees Debian's ROS).
catkin_install_python(PROGRAMS
  scripts/bench_sim
  scripts/demo_driver_node
  scripts/render_worlds
  scripts/sim_bridge_node
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)
install(DIRECTORY config launch worlds DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(roslaunch REQUIRED)
  find_package(rostest REQUIRED)
  roslaunch_add_file_check(launch)
  # The bridge node on a real master: topics, frames, lockstep /clock, reset_episode.
  add_rostest(test/ros/sim_bridge.test)
  # ROS-free Python cores (simulator; later reward and agent): pytest, no roscore.
  set(pytest_xml ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-python.xml)
  catkin_run_tests_target("pytest" "python" "pytest-python.xml"
    COMMAND "${PYTHON_EXECUTABLE} -m pytest ${PROJECT_SOURCE_DIR}/test/python -q -p no:cacheprovider --junitxml=${pytest_xml}"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
