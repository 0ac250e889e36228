#include "pipescan/recognition/scoring/TrajectoryScore.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "pipescan/core/Error.hpp"

namespace pipescan::recognition {

namespace {

double rms(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return v.empty() ? 0 : std::sqrt(s / static_cast<double>(v.size()));
}

double largest(const std::vector<double>& v) {
  return v.empty() ? 0 : *std::max_element(v.begin(), v.end());
}

}  // namespace

TrajectoryErrors scoreTrajectory(const std::vector<Eigen::Isometry3d>& T_map_scanner,
                                 const std::vector<Eigen::Isometry3d>& T_world_scanner_true) {
  PIPESCAN_CHECK_EQ(T_map_scanner.size(), T_world_scanner_true.size());
  TrajectoryErrors e;
  const auto n = static_cast<Eigen::Index>(T_map_scanner.size());
  e.scans = static_cast<int>(n);
  if (n == 0) return e;
  Eigen::Matrix3Xd est(3, n), truth(3, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    est.col(k) = T_map_scanner[k].translation();
    truth.col(k) = T_world_scanner_true[k].translation();
    e.ate_m.push_back((est.col(k) - truth.col(k)).norm());
  }
  e.ate_rmse_m = rms(e.ate_m);
  e.ate_max_m = largest(e.ate_m);
  // Three points fix a rigid transform; with fewer the unaligned figures stand.
  std::vector<double> aligned = e.ate_m;
  if (n >= 3) {
    const Eigen::Matrix4d T = Eigen::umeyama(est, truth, false);
    const Eigen::Matrix3Xd moved =
        (T.topLeftCorner<3, 3>() * est).colwise() + T.topRightCorner<3, 1>();
    for (Eigen::Index k = 0; k < n; ++k) aligned[k] = (moved.col(k) - truth.col(k)).norm();
  }
  e.ate_aligned_rmse_m = rms(aligned);
  e.ate_aligned_max_m = largest(aligned);
  std::vector<double> rpe_t, rpe_r;
  for (Eigen::Index k = 1; k < n; ++k) {
    const Eigen::Isometry3d d_est = T_map_scanner[k - 1].inverse() * T_map_scanner[k];
    const Eigen::Isometry3d d_true =
        T_world_scanner_true[k - 1].inverse() * T_world_scanner_true[k];
    const Eigen::Isometry3d d = d_true.inverse() * d_est;
    rpe_t.push_back(d.translation().norm());
    rpe_r.push_back(Eigen::AngleAxisd(d.rotation()).angle());
  }
  e.rpe_rmse_m = rms(rpe_t);
  e.rpe_rmse_rad = rms(rpe_r);
  return e;
}

}  // namespace pipescan::recognition
