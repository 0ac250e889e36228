#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>

namespace pipescan::sim {

struct RandomSceneConfig {
  int objects = 10;                                       ///< objects in the structure (1 to 40)
  Eigen::Vector3d size_m{1.4, 1.4, 1.2};                  ///< box the structure fits in (floor up)
  std::array<double, 6> class_weights{1, 1, 1, 1, 1, 1};  ///< relative frequency of ids 1..6
  double min_pipe_m = 0.1;                                ///< shortest pipe between objects
  double max_pipe_m = 0.4;                                ///< longest pipe between objects
  Eigen::Vector3d tank_m{16.0, 8.0, 5.0};                 ///< tank length, width, water depth
  int max_supports = 4;  ///< legs under the lowest horizontal pipes
};

/// A seeded random pipe structure as scene YAML: objects attached port to port through pipes
/// (axis-aligned, as real structures are), grown from a root object at the centre, each
/// placement kept only when the whole scene validates. Same seed and config, same text.
/// Throws std::runtime_error when the config cannot be met (too many objects for the box).
std::string randomSceneYaml(std::uint64_t seed, const RandomSceneConfig& config,
                            const std::filesystem::path& models_dir);

}  // namespace pipescan::sim
