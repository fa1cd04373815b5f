#include "rl_slam/core/mapper_options.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace rl_slam::core {
namespace {

TEST(MapperOptionsTest, NamedOptionsSetTheirFields) {
  MapperOptions options;
  SetNamedOption("particles", 12, &options);
  SetNamedOption("delta", 0.1, &options);
  SetNamedOption("lskip", 1, &options);
  SetNamedOption("angularUpdate", 0.5, &options);
  SetNamedOption("seed", 7, &options);
  EXPECT_EQ(options.num_particles, 12);
  EXPECT_DOUBLE_EQ(options.grid.resolution_meters, 0.1);
  EXPECT_EQ(options.matcher.beam_skip, 1);
  EXPECT_DOUBLE_EQ(options.angular_update_radians, 0.5);
  EXPECT_EQ(options.seed, 7u);
  EXPECT_NO_THROW(options.Validate());
}

TEST(MapperOptionsTest, EveryNameIsSettable) {
  for (const NamedOption& option : NamedOptions()) {
    MapperOptions options;
    EXPECT_NO_THROW(SetNamedOption(option.name, 1.0, &options)) << option.name;
  }
}

TEST(MapperOptionsTest, NamedOptionsRefuseBadValues) {
  MapperOptions options;
  const auto message = [&](const std::string& name, double value) {
    try {
      SetNamedOption(name, value, &options);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message("xmin", 1.0), "unknown mapper option 'xmin'");
  EXPECT_EQ(message("particles", 2.5), "particles must be an integer, got 2.5");
  EXPECT_EQ(message("seed", -1), "seed must be >= 0, got -1");
  EXPECT_NE(message("sigma", std::nan("")).find("sigma must be finite"), std::string::npos);
  EXPECT_EQ(options.num_particles, MapperOptions{}.num_particles);
}

}  // namespace
}  // namespace rl_slam::core
