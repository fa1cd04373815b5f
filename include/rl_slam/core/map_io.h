#ifndef RL_SLAM_CORE_MAP_IO_H_
#define RL_SLAM_CORE_MAP_IO_H_

#include <string>

#include "rl_slam/core/grid_map.h"

namespace rl_slam::core {

// Writes DIRECTORY/BASENAME.pgm and .yaml as map_server's map_saver does:
// occupied 0, free 254, unknown 205; first image row = highest y.
// Throws std::runtime_error if a file cannot be written.
void WriteMapServerFiles(const DenseGrid& grid, const std::string& directory,
                         const std::string& basename);

}  // namespace rl_slam::core

#endif  // RL_SLAM_CORE_MAP_IO_H_
