#pragma once

#include <Eigen/Geometry>
#include <optional>

#include "pipescan/sim/scanner/Scanner.hpp"
#include "pipescan/sim/scene/RayScene.hpp"
#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan::sim {

/// One scan from a pose, with optional constant motion: what `pipescan scan` and the Python
/// module's `scan()` make, so both give the same points.
struct SingleScanRequest {
  /// Scanner position at the scan's start, world frame, m; default: 3 m off the structure
  /// (0.8, -2.75, 1.0 from the centre of its bounding box).
  std::optional<Eigen::Vector3d> from_m;
  std::optional<Eigen::Vector3d> look_at_m;  ///< where the optical axis aims; default: the centre
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();  ///< constant, world frame
  double yaw_rate_rad_s = 0.0;                             ///< about world z
  ScanConfig config;                                       ///< noise, reconstruction, deskew, seed
};

/// T_world_scanner at the scan's start. Throws core::InputError when the two points coincide.
Eigen::Isometry3d singleScanPose(const Scene& scene, const SingleScanRequest& request);

/// The scan; `rays` must be `scene` assembled (RayScene(scene)).
Scan singleScan(const Scene& scene, const RayScene& rays, const Scanner& scanner,
                const SingleScanRequest& request);

}  // namespace pipescan::sim
