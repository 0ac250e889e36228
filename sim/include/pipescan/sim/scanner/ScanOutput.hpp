#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "pipescan/core/Image.hpp"
#include "pipescan/core/PoseJson.hpp"
#include "pipescan/sim/scanner/Scanner.hpp"
#include "pipescan/sim/scene/Render.hpp"

namespace pipescan::sim {

// Poses in sidecars are written as everywhere else in pipescan.
using core::poseFromJson;
using core::poseJson;

/// Writes the scan's cloud (binary PCD, or binary PLY when the path ends in .ply) and, beside
/// it, `<stem>.json`: `metadata` plus the true and assumed scan poses, point count and fields.
void writeScan(const Scan& scan, const std::filesystem::path& cloud_path, nlohmann::json metadata);

enum class ScanColor { kLabel, kError };

/// A picture of the scan placed in the world by its assumed pose, seen from behind and above
/// the scanner: points coloured by label, or by their error |xyz - g| (0 to `max_error_m`).
core::Image renderScan(const Scan& scan, ScanColor color, const RenderConfig& config = {},
                       double max_error_m = 0.02);

}  // namespace pipescan::sim
