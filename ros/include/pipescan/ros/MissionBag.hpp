#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace pipescan::ros {

/// How a mission folder becomes a ROS 1 bag.
struct MissionBagConfig {
  /// ROS time of the mission's t = 0, s. ROS reserves time 0 for "no time" (rosbag refuses
  /// it), so the mission's clock is shifted by this much; never a wall-clock time.
  double stamp_offset_s = 1.0;
  std::string world_frame = "world";      ///< tf parent of the vehicle
  std::string body_frame = "body";        ///< the vehicle (true pose)
  std::string scanner_frame = "scanner";  ///< the clouds' frame (at each scan's start)
  std::string cloud_topic = "/pipescan/scan";
  std::string true_odometry_topic = "/pipescan/odometry/true";
  std::string navigation_odometry_topic = "/pipescan/odometry/navigation";
  bool lz4 = false;  ///< compress the bag's chunks with LZ4 (rosbag play reads both)
};

struct MissionBagSummary {
  std::size_t clouds = 0, odometry = 0, tf = 0, tf_static = 0;  ///< messages per kind
  std::size_t points = 0;                                       ///< over all clouds
  std::size_t bytes = 0;                                        ///< the bag's size
};

/// Writes `mission_dir` (a `pipescan mission` folder: manifest.json, navigation.csv, the scans
/// and their sidecars) as a ROS 1 bag, atomically: sensor_msgs/PointCloud2 per scan (fields x
/// y z intensity label instance line t, scanner frame, stamped with the scan's start),
/// nav_msgs/Odometry for the true pose and for the navigation estimate at every navigation
/// sample and every scan start, tf world -> body (true pose) at the same times, and
/// tf_static body -> scanner (latched). Throws core::InputError naming the file for a mission
/// folder it cannot read.
MissionBagSummary writeMissionBag(const std::filesystem::path& mission_dir,
                                  const std::filesystem::path& bag_file,
                                  const MissionBagConfig& config = {});

}  // namespace pipescan::ros
