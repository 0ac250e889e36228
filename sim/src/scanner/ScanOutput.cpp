#include "pipescan/sim/scanner/ScanOutput.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/core/OutputFolder.hpp"

namespace pipescan::sim {
namespace {

// Blue (0) to red (1) through green and yellow.
core::Rgb errorColor(double f) {
  f = std::clamp(f, 0.0, 1.0);
  const double r = std::clamp(1.5 - std::abs(4.0 * f - 3.0), 0.0, 1.0);
  const double g = std::clamp(1.5 - std::abs(4.0 * f - 2.0), 0.0, 1.0);
  const double b = std::clamp(1.5 - std::abs(4.0 * f - 1.0), 0.0, 1.0);
  return {static_cast<std::uint8_t>(255 * r), static_cast<std::uint8_t>(255 * g),
          static_cast<std::uint8_t>(255 * b)};
}

}  // namespace

void writeScan(const Scan& scan, const std::filesystem::path& cloud_path, nlohmann::json metadata) {
  const bool ply = cloud_path.extension() == ".ply";
  metadata["format"] = "pipescan-scan";
  metadata["version"] = 1;
  metadata["cloud"] = cloud_path.filename().string();
  metadata["fields"] = "x y z intensity label instance line t gx gy gz";
  metadata["frame"] = "scanner frame at the scan's start (z optical axis, x columns, y rows)";
  metadata["points"] = scan.points.size();
  metadata["t_start_s"] = scan.t_start;
  metadata["T_world_scanner_true"] = poseJson(scan.T_world_scanner_true);
  metadata["T_world_scanner_assumed"] = poseJson(scan.T_world_scanner_assumed);
  metadata["laser_rays"] = scan.laser_rays;
  auto sidecar = cloud_path;
  sidecar.replace_extension(".json");
  // Cloud first, sidecar last: a sidecar present means its cloud is complete.
  if (ply)
    core::writePly(scan.points, cloud_path);
  else
    core::writePcd(scan.points, cloud_path);
  // What the cloud's bytes were: a resumed mission redoes a scan whose cloud no longer matches.
  const core::FileFingerprint written = core::fingerprint(cloud_path);
  metadata["cloud_bytes"] = written.bytes;
  metadata["cloud_fnv1a"] = written.fnv1a;
  core::writeFileAtomic(sidecar, metadata.dump(2) + "\n");
}

core::Image renderScan(const Scan& scan, ScanColor color, const RenderConfig& config,
                       double max_error_m) {
  std::vector<Eigen::Vector3f> points;
  std::vector<core::Rgb> colors;
  std::set<unsigned> labels;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& q : scan.points) {
    const Eigen::Vector3d x = scan.T_world_scanner_assumed * Eigen::Vector3d(q.x, q.y, q.z);
    points.push_back(x.cast<float>());
    centroid += x;
    if (color == ScanColor::kLabel) {
      colors.push_back(labelColor(q.label));
      labels.insert(q.label);
    } else {
      const double e = (Eigen::Vector3d(q.x, q.y, q.z) - Eigen::Vector3d(q.gx, q.gy, q.gz)).norm();
      colors.push_back(errorColor(e / max_error_m));
    }
  }
  if (!points.empty()) centroid /= static_cast<double>(points.size());
  // From behind the scanner, raised, looking at the cloud's centroid.
  const Eigen::Isometry3d& T = scan.T_world_scanner_assumed;
  ViewCamera camera;
  camera.look_at_m = centroid;
  const Eigen::Vector3d back = T.translation() - 0.8 * (centroid - T.translation()).normalized();
  camera.eye_m = back + Eigen::Vector3d(0, 0, 1.2);
  camera.fov_y_rad = 0.75;
  core::Image image = renderPoints(points, colors, camera, config);
  std::vector<LegendEntry> legend;
  if (color == ScanColor::kLabel) {
    for (unsigned l : labels) legend.push_back({labelColor(l), core::labelName(l)});
  } else {
    for (int i = 0; i <= 4; ++i)
      legend.push_back({errorColor(i / 4.0), core::str("|xyz - g| ", i * max_error_m * 1e3 / 4,
                                                       " mm", i == 4 ? "+" : "")});
  }
  drawLegend(image, legend);
  return image;
}

}  // namespace pipescan::sim
