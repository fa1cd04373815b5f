# The ROS-free mapper core (Eigen only) and its offline tools.
# Included by the package's CMakeLists.txt after catkin_package(); paths are
# relative to this file so it can be included from any project.
get_filename_component(RL_SLAM_CORE_ROOT "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

add_library(rl_slam_core
  ${RL_SLAM_CORE_ROOT}/src/core/carmen_log.cc
  ${RL_SLAM_CORE_ROOT}/src/core/grid_map.cc
  ${RL_SLAM_CORE_ROOT}/src/core/map_io.cc
  ${RL_SLAM_CORE_ROOT}/src/core/mapper_options.cc
  ${RL_SLAM_CORE_ROOT}/src/core/motion_model.cc
  ${RL_SLAM_CORE_ROOT}/src/core/parallel_executor.cc
  ${RL_SLAM_CORE_ROOT}/src/core/particle_weights.cc
  ${RL_SLAM_CORE_ROOT}/src/core/rbpf_mapper.cc
  ${RL_SLAM_CORE_ROOT}/src/core/relation_error.cc
  ${RL_SLAM_CORE_ROOT}/src/core/scan_matcher.cc
  ${RL_SLAM_CORE_ROOT}/src/core/trajectory_fill.cc
)
target_include_directories(rl_slam_core PUBLIC ${RL_SLAM_CORE_ROOT}/include)
target_link_libraries(rl_slam_core PUBLIC Eigen3::Eigen Threads::Threads)
target_compile_features(rl_slam_core PUBLIC cxx_std_17)
set_target_properties(rl_slam_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(rl_slam_core PRIVATE -Wall -Wextra)
endif()
# The mapper is the hot path: keep it optimised even in a default
# (build-type-less) catkin build.
if(NOT CMAKE_BUILD_TYPE)
  target_compile_options(rl_slam_core PRIVATE -O2)
endif()

foreach(tool rbpf_offline relations_error)
  add_executable(${tool} ${RL_SLAM_CORE_ROOT}/src/core/${tool}_main.cc)
  target_link_libraries(${tool} PRIVATE rl_slam_core)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${tool} PRIVATE -Wall -Wextra)
  endif()
endforeach()
