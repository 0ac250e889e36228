#pragma once

#include <Eigen/Geometry>
#include <vector>

namespace pipescan::recognition {

/// How far an estimated trajectory is from the true one (Sturm et al.'s absolute trajectory
/// and relative pose errors), over the scans' poses.
struct TrajectoryErrors {
  int scans = 0;
  /// Absolute position error with the map frame taken as the world (the map is anchored by the
  /// first scan's navigation pose only), m.
  double ate_rmse_m = 0, ate_max_m = 0;
  /// ... after the rigid transform (Umeyama, no scale) that best lays the positions on the
  /// truth, m.
  double ate_aligned_rmse_m = 0, ate_aligned_max_m = 0;
  /// Relative error of each scan-to-scan motion: translation (m) and rotation (rad), RMSE.
  double rpe_rmse_m = 0, rpe_rmse_rad = 0;
  std::vector<double> ate_m;  ///< per scan, unaligned
};

TrajectoryErrors scoreTrajectory(const std::vector<Eigen::Isometry3d>& T_map_scanner,
                                 const std::vector<Eigen::Isometry3d>& T_world_scanner_true);

}  // namespace pipescan::recognition
