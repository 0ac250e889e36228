#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "pipescan/core/Image.hpp"
#include "pipescan/sim/Render.hpp"
#include "pipescan/sim/Scanner.hpp"

namespace pipescan::sim {

/// A pose as JSON: position (m), quaternion (x, y, z, w) and roll/pitch/yaw (degrees, for people).
nlohmann::json poseJson(const Eigen::Isometry3d& T);
/// Reads poseJson's position and quaternion back.
Eigen::Isometry3d poseFromJson(const nlohmann::json& j);

/// Writes the scan's cloud (binary PCD, or binary PLY when the path ends in .ply) and, beside
/// it, `<stem>.json`: `metadata` plus the true and assumed scan poses, point count and fields.
void writeScan(const Scan& scan, const std::filesystem::path& cloud_path, nlohmann::json metadata);

enum class ScanColor { kLabel, kError };

/// A picture of the scan placed in the world by its assumed pose, seen from behind and above
/// the scanner: points coloured by label, or by their error |xyz - g| (0 to `max_error_m`).
core::Image renderScan(const Scan& scan, ScanColor color, const RenderConfig& config = {},
                       double max_error_m = 0.02);

}  // namespace pipescan::sim
