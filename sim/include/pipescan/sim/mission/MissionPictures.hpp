#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "pipescan/core/Image.hpp"
#include "pipescan/sim/mission/Navigation.hpp"
#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan::sim {

/// A scan reduced for pictures: some of its points (scanner frame at its start) and both poses.
struct PlacedScan {
  Eigen::Isometry3d T_world_scanner_true = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_scanner_navigation = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3f> points;
  std::vector<unsigned> labels;
};

/// Top view of the mission: the structure's footprint, the tank walls in view, the true and
/// the estimated trajectory, where each scan started and where the estimate jumped.
core::Image renderMissionTopView(const Scene& scene, const NavigationLog& navigation,
                                 const std::vector<double>& scan_times);

/// The scans' points placed in the world by the navigation estimate (left) and by the true
/// poses (right), seen from the same viewpoint: the effect of the paper's Figure 12.
core::Image renderPlacedScans(const Scene& scene, const std::vector<PlacedScan>& scans);

}  // namespace pipescan::sim
