#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <vector>

namespace pipescan::core {

/// One row of a mission's navigation.csv: the true vehicle pose and the navigation's estimate.
struct NavigationRow {
  double t_s = 0;  ///< mission time
  Eigen::Isometry3d T_world_body_true = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_body_navigation = Eigen::Isometry3d::Identity();
};

/// Reads navigation.csv (header `t,x,y,z,roll,pitch,yaw,est_x,...,est_yaw`, metres and
/// degrees, times increasing). Throws InputError naming the file and line.
std::vector<NavigationRow> readNavigationLog(const std::filesystem::path& file);

}  // namespace pipescan::core
