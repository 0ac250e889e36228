#pragma once

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

namespace pipescan::core {

/// A pose as JSON: position (m), quaternion (x, y, z, w) and roll/pitch/yaw (degrees, Z-Y-X,
/// for people). Sidecars, manifests and databases all write poses this way.
nlohmann::json poseJson(const Eigen::Isometry3d& T);
/// Reads poseJson's position and quaternion back; throws nlohmann::json::exception when either
/// is absent, not 3 (4) numbers, or the quaternion is zero.
Eigen::Isometry3d poseFromJson(const nlohmann::json& j);

}  // namespace pipescan::core
