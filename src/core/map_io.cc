#include "rl_slam/core/map_io.h"

#include <fstream>
#include <stdexcept>

namespace rl_slam::core {

void WriteMapServerFiles(const DenseGrid& grid, const std::string& directory,
                         const std::string& basename) {
  const std::string image_path = directory + "/" + basename + ".pgm";
  std::ofstream image(image_path, std::ios::binary);
  if (!image) throw std::runtime_error(image_path + ": cannot write");
  image << "P5\n# rl_slam rbpf map, " << grid.resolution_meters << " m/pix\n"
        << grid.width << " " << grid.height << "\n255\n";
  for (int row = grid.height - 1; row >= 0; --row) {
    for (int col = 0; col < grid.width; ++col) {
      const int8_t value = grid.occupancy[static_cast<size_t>(row) * grid.width + col];
      const unsigned char pixel = value < 0 ? 205 : (value == 100 ? 0 : 254);
      image.put(static_cast<char>(pixel));
    }
  }
  if (!image) throw std::runtime_error(image_path + ": write failed");

  const std::string yaml_path = directory + "/" + basename + ".yaml";
  std::ofstream yaml(yaml_path);
  if (!yaml) throw std::runtime_error(yaml_path + ": cannot write");
  yaml << "image: " << basename << ".pgm\n"
       << "resolution: " << grid.resolution_meters << "\n"
       << "origin: [" << grid.origin_x_meters << ", " << grid.origin_y_meters << ", 0.0]\n"
       << "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  if (!yaml) throw std::runtime_error(yaml_path + ": write failed");
}

}  // namespace rl_slam::core
