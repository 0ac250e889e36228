#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

namespace pipescan::ros {

/// How a recorded ROS 1 bag becomes a mission folder. Topics and frames left empty are found
/// in the bag when only one candidate exists (the error lists them otherwise).
struct BagImportConfig {
  std::string cloud_topic;     ///< sensor_msgs/PointCloud2 topic; empty: the bag's only one
  std::string odometry_topic;  ///< nav_msgs/Odometry of the vehicle; empty: the only one, or tf
  /// Pose from /tf and /tf_static alone, world frame first: {world, scanner}; empty: the
  /// odometry when there is one, else the root of the clouds' tf tree.
  std::string tf_world_frame, tf_scanner_frame;
  /// The clouds' frame when their header's frame_id is wrong or empty; empty: the header's.
  std::string scanner_frame;
  /// Only clouds stamped from `start_s` to `end_s` seconds after the bag's first message.
  double start_s = 0;
  std::optional<double> end_s;
};

struct BagImportSummary {
  std::size_t scans = 0, points = 0, dropped_points = 0;  ///< dropped: NaN coordinates
  std::size_t navigation_samples = 0;
  std::string cloud_topic, pose_source;  ///< what was used ("odometry /nav" or "tf world->laser")
  double duration_s = 0;                 ///< first to last scan
};

/// Reads `bag_file` and writes `out_dir`, a mission folder without ground truth
/// (manifest.json with `"ground_truth": false`, navigation.csv from the pose source, and per
/// cloud a PCD in the scanner frame with a sidecar holding its navigation pose at the cloud's
/// stamp). Everything is read and checked before anything is written, and the folder appears
/// whole or not at all. Throws core::InputError naming the bag and the topic, frame or stamp
/// for bad input; std::runtime_error with the path when the disk fails.
BagImportSummary importMissionBag(const std::filesystem::path& bag_file,
                                  const std::filesystem::path& out_dir,
                                  const BagImportConfig& config = {});

}  // namespace pipescan::ros
