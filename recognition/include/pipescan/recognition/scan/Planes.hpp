#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "pipescan/recognition/database/Preprocess.hpp"

namespace pipescan::recognition {

/// Plane segmentation (§2.2): the tank's floor and walls found by RANSAC and removed.
struct PlaneConfig {
  double voxel_m = 0.03;  ///< voxel grid of the copy RANSAC runs on (planes are large)
  /// Inlier band, m. A scan made while the vehicle moves bends a wall by a few centimetres
  /// (§2.2: "slightly curved but almost flat"), so the band is wider than the noise.
  double distance_threshold_m = 0.04;
  /// A plane is kept while it holds more than this share of the voxelised points: the floor
  /// and walls do, the pipe structure's flat patches do not.
  double min_share = 0.08;
  double normal_radius_m = 0.09;  ///< normals of the voxel copy (about 3 voxels)
  /// RANSAC's inlier test: distance plus normal_weight x the normal's angle (rad).
  double normal_weight = 0.2;
  int max_planes = 6;        ///< at most this many planes per scan
  int max_iterations = 300;  ///< RANSAC iterations per plane
  /// Points closer than this to a plane but far from its inliers are kept: the infinite
  /// plane's band may cross the structure far from the wall that made it.
  double support_radius_m = 0.1;
};

struct Plane {
  Eigen::Vector4f coefficients = Eigen::Vector4f::Zero();  ///< n.x + d = 0, |n| = 1
  std::size_t points = 0;                                  ///< scan points removed with it
};

struct PlaneResult {
  std::vector<Plane> planes;           ///< in the order found (largest first)
  std::vector<std::int8_t> plane_of;   ///< per scan point: index into planes, -1 for none
  std::vector<std::size_t> remaining;  ///< indices of the points on no plane, ascending
};

/// Repeats a RANSAC plane fit on a voxelised copy of `points` while the plane found holds more
/// than `min_share` of it, then removes from the full cloud the points within the band of a
/// plane that lie near its voxel inliers. Deterministic (PCL's fixed RANSAC seed).
PlaneResult segmentPlanes(const Points& points, const PlaneConfig& config = {});

}  // namespace pipescan::recognition
