#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pipescan/models/Mesh.hpp"

namespace pipescan::models {

/// Outer diameter of the PVC pipes of the paper's structure (§2.3).
constexpr double kPipeDiameterM = 0.064;

/// Class ids of the paper's Table 1 and Algorithms 4 and 5, used in labels, matrices, reports.
enum ClassId : int {
  kBallValve = 1,
  kElbow = 2,
  kRTee = 3,
  kRSocket = 4,
  kButterflyValve = 5,
  kThreeWayBallValve = 6,
};

/// Where a pipe connects: a point on the socket's end face, the outward axis of the socket.
struct Port {
  std::string name;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< model frame, metres
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();       ///< unit, pointing out of the object
  double pipe_diameter_m = kPipeDiameterM;               ///< outer diameter of the pipe it takes
};

/// A recognisable object: its class, mesh (model frame, metres, Z up) and ports.
struct Model {
  int class_id = 0;
  std::string slug;  ///< file name stem, e.g. "ball-valve"
  std::string name;  ///< display name, e.g. "Ball-Valve"
  TriangleMesh mesh;
  std::vector<Port> ports;
};

}  // namespace pipescan::models
