#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipescan/core/Connectivity.hpp"

namespace pipescan::core {

/// One object in view of a simulated scan, as its sidecar records it (the ground truth the
/// evaluation scores against).
struct ObjectInView {
  int instance = 0;
  std::string id;
  int class_id = 0;
  std::size_t points = 0;  ///< the object's points in the scan
  Eigen::Isometry3d T_scanner_object = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  int connected_pipes = 0;
  std::vector<int> pipe_instances;  ///< the connected pipes' instance ids (empty in old sidecars)
  Connectivity group = Connectivity::kOneOrNone;
};

/// A scan's JSON sidecar (`pipescan scan` and `pipescan mission` write it beside the PCD).
struct ScanSidecar {
  /// false for a real scan (an imported mission): no true pose, no objects in view.
  bool ground_truth = true;
  Eigen::Isometry3d T_world_scanner_true = Eigen::Isometry3d::Identity();  ///< identity without
                                                                           ///< ground truth
  Eigen::Isometry3d T_world_scanner_assumed = Eigen::Isometry3d::Identity();
  double t_start_s = 0.0;
  std::vector<ObjectInView> objects_in_view;  ///< missions only; empty for a single scan
};

/// Reads a sidecar; throws InputError naming the file and the key for anything malformed.
ScanSidecar readScanSidecar(const std::filesystem::path& file);
/// The sidecar beside a PCD (same stem, .json), when there is one.
std::optional<std::filesystem::path> sidecarOf(const std::filesystem::path& pcd);

/// One scan of a mission folder, paths absolute.
struct MissionScan {
  int index = 0;
  std::string stem;  ///< "scan-0007"
  std::filesystem::path cloud;
  std::filesystem::path sidecar;
};
/// The scans a mission's manifest.json lists, in order; throws InputError naming the manifest.
std::vector<MissionScan> readMissionScans(const std::filesystem::path& mission_dir);

}  // namespace pipescan::core
