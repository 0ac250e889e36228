#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <vector>

namespace pipescan::core {

/// One row of a mission's navigation.csv: the true vehicle pose and the navigation's estimate.
struct NavigationRow {
  double t_s = 0;     ///< mission time
  bool truth = true;  ///< false in a real mission's log: its true columns are NaN
  Eigen::Isometry3d T_world_body_true = Eigen::Isometry3d::Identity();  ///< identity without
  Eigen::Isometry3d T_world_body_navigation = Eigen::Isometry3d::Identity();
  bool dvl_locked = true;  ///< the DVL had bottom lock over the step to this sample
};

/// Seconds without DVL bottom lock in (t0, t1]: each unlocked sample counts the step to it.
double dvlLostSeconds(const std::vector<NavigationRow>& log, double t0_s, double t1_s);

/// Reads navigation.csv (header `t,x,y,z,roll,pitch,yaw,est_x,...,est_yaw,dvl`, metres and
/// degrees, times increasing; `dvl` 1 with bottom lock, 0 without, and may be absent; the six
/// true columns all `nan` in an imported mission, which has no ground truth). Throws
/// InputError naming the file and line.
std::vector<NavigationRow> readNavigationLog(const std::filesystem::path& file);

}  // namespace pipescan::core
