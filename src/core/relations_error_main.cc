// relations_error: relation-based error of a trajectory (Kümmerle et al. 2009).

#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include "rl_slam/core/relation_error.h"

int main(int argc, char** argv) {
  if (argc != 3 || std::string(argv[1]) == "--help") {
    std::cerr << "usage: relations_error TRAJECTORY RELATIONS\n"
                 "  TRAJECTORY: 'timestamp x y theta' per line; RELATIONS: "
                 "'t1 t2 x y z roll pitch yaw' per line\n";
    return argc == 2 && std::string(argv[1]) == "--help" ? 0 : 2;
  }
  try {
    const auto trajectory = rl_slam::core::ReadTrajectory(argv[1]);
    const auto relations = rl_slam::core::ReadRelations(argv[2]);
    const auto error = rl_slam::core::ComputeRelationError(trajectory, relations);
    if (error.num_relations_used == 0) {
      std::cerr << "relations_error: none of the " << relations.size()
                << " relations has both timestamps in " << argv[1] << "\n";
      return 1;
    }
    std::printf("relations used %zu, missing %zu\n", error.num_relations_used,
                error.num_relations_missing);
    std::printf("translational error   %.4f +- %.4f m (max %.4f m)\n",
                error.translation_meters.mean, error.translation_meters.stddev,
                error.max_translation_meters);
    std::printf("translational error^2 %.5f +- %.5f m^2\n", error.translation_squared.mean,
                error.translation_squared.stddev);
    std::printf("rotational error      %.3f +- %.3f deg\n", error.rotation_degrees.mean,
                error.rotation_degrees.stddev);
    std::printf("rotational error^2    %.3f +- %.3f deg^2\n", error.rotation_squared.mean,
                error.rotation_squared.stddev);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "relations_error: " << e.what() << "\n";
    return 1;
  }
}
