// A mission folder as a ROS 1 bag: what a lab's ROS stack would have recorded from
// the vehicle, written with Debian's rosbag storage library and message packages.
#include "pipescan/ros/MissionBag.hpp"

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cstring>
#include <map>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/JsonFile.hpp"
#include "pipescan/core/LabelledCloud.hpp"
#include "pipescan/core/NavigationLog.hpp"
#include "pipescan/core/PoseJson.hpp"
#include "pipescan/core/ScanSidecar.hpp"

namespace pipescan::ros {

namespace fs = std::filesystem;

namespace {

struct ScanPoses {
  Eigen::Isometry3d T_body_scanner;
  core::NavigationRow row;  // the vehicle at the scan's start, true and as navigated
};

ScanPoses readScanPoses(const fs::path& sidecar) {
  const nlohmann::json j = core::readJsonFile(sidecar);
  try {
    ScanPoses p;
    p.T_body_scanner = core::poseFromJson(j.at("T_body_scanner"));
    p.row.t_s = j.at("t_start_s").get<double>();
    p.row.T_world_body_navigation =
        j.contains("T_world_body_navigation")
            ? core::poseFromJson(j.at("T_world_body_navigation"))
            : core::poseFromJson(j.at("T_world_scanner_assumed")) * p.T_body_scanner.inverse();
    p.row.truth = j.value("ground_truth", true);
    if (p.row.truth) p.row.T_world_body_true = core::poseFromJson(j.at("T_world_body_true"));
    return p;
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(core::str("not a mission scan's sidecar: ", e.what()), sidecar.string());
  }
}

// The navigation samples and the vehicle at every scan's start, in time order. At a scan's very
// start the sidecar's pose stands for the sample (navigation.csv rounds to the micrometre, and
// a reader interpolating at the cloud's stamp must find the pose the scan was assembled with).
std::vector<core::NavigationRow> timeline(const std::vector<core::NavigationRow>& log,
                                          const std::vector<ScanPoses>& poses) {
  std::vector<core::NavigationRow> rows;
  for (const ScanPoses& p : poses) rows.push_back(p.row);
  rows.insert(rows.end(), log.begin(), log.end());
  std::stable_sort(rows.begin(), rows.end(),
                   [](const auto& a, const auto& b) { return a.t_s < b.t_s; });
  rows.erase(std::unique(rows.begin(), rows.end(),
                         [](const auto& a, const auto& b) { return b.t_s - a.t_s < 1e-9; }),
             rows.end());
  return rows;
}

::ros::Time stamp(double t_s, const MissionBagConfig& config) {
  return ::ros::Time(t_s + config.stamp_offset_s);
}

geometry_msgs::Transform transformMsg(const Eigen::Isometry3d& T) {
  geometry_msgs::Transform m;
  m.translation.x = T.translation().x();
  m.translation.y = T.translation().y();
  m.translation.z = T.translation().z();
  const Eigen::Quaterniond q(T.linear());
  m.rotation.x = q.x(), m.rotation.y = q.y(), m.rotation.z = q.z(), m.rotation.w = q.w();
  return m;
}

geometry_msgs::TransformStamped transformStamped(const Eigen::Isometry3d& T, double t_s,
                                                 const std::string& parent,
                                                 const std::string& child,
                                                 const MissionBagConfig& config) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = stamp(t_s, config);
  m.header.frame_id = parent;
  m.child_frame_id = child;
  m.transform = transformMsg(T);
  return m;
}

// Odometry at sample k: the pose, and the body-frame twist by central differences of the
// neighbouring samples (one-sided at the ends).
nav_msgs::Odometry odometry(const std::vector<core::NavigationRow>& log, std::size_t k, bool truth,
                            const MissionBagConfig& config) {
  auto pose = [&](std::size_t i) {
    return truth ? log[i].T_world_body_true : log[i].T_world_body_navigation;
  };
  nav_msgs::Odometry m;
  m.header.stamp = stamp(log[k].t_s, config);
  m.header.frame_id = config.world_frame;
  m.child_frame_id = config.body_frame;
  const Eigen::Isometry3d T = pose(k);
  const geometry_msgs::Transform t = transformMsg(T);
  m.pose.pose.position.x = t.translation.x;
  m.pose.pose.position.y = t.translation.y;
  m.pose.pose.position.z = t.translation.z;
  m.pose.pose.orientation = t.rotation;
  if (log.size() >= 2) {
    const std::size_t a = k == 0 ? 0 : k - 1, b = std::min(k + 1, log.size() - 1);
    const double dt = log[b].t_s - log[a].t_s;
    const Eigen::Isometry3d delta = pose(a).inverse() * pose(b);  // in the body frame
    const Eigen::AngleAxisd w(delta.linear());
    const Eigen::Vector3d v = delta.translation() / dt, omega = w.axis() * w.angle() / dt;
    m.twist.twist.linear.x = v.x(), m.twist.twist.linear.y = v.y(), m.twist.twist.linear.z = v.z();
    m.twist.twist.angular.x = omega.x(), m.twist.twist.angular.y = omega.y(),
    m.twist.twist.angular.z = omega.z();
  }
  return m;
}

sensor_msgs::PointCloud2 cloudMsg(const core::LabelledCloud& cloud, double t_s,
                                  const MissionBagConfig& config) {
  sensor_msgs::PointCloud2 m;
  m.header.stamp = stamp(t_s, config);
  m.header.frame_id = config.scanner_frame;
  m.height = 1;
  m.width = static_cast<std::uint32_t>(cloud.size());
  m.is_bigendian = false;
  m.is_dense = true;
  using F = sensor_msgs::PointField;
  const std::pair<const char*, std::uint8_t> fields[] = {
      {"x", F::FLOAT32},    {"y", F::FLOAT32},       {"z", F::FLOAT32},   {"intensity", F::FLOAT32},
      {"label", F::UINT32}, {"instance", F::UINT32}, {"line", F::UINT32}, {"t", F::FLOAT32}};
  std::uint32_t offset = 0;
  for (const auto& [name, type] : fields) {
    F f;
    f.name = name;
    f.offset = offset;
    f.datatype = type;
    f.count = 1;
    m.fields.push_back(f);
    offset += 4;
  }
  m.point_step = offset;
  m.row_step = m.point_step * m.width;
  m.data.resize(static_cast<std::size_t>(m.row_step));
  std::uint8_t* out = m.data.data();
  for (const core::LabelledPoint& p : cloud) {
    // Little-endian 4-byte fields in the order above (the struct's own first 32 bytes).
    std::memcpy(out + 0, &p.x, 4);
    std::memcpy(out + 4, &p.y, 4);
    std::memcpy(out + 8, &p.z, 4);
    std::memcpy(out + 12, &p.intensity, 4);
    std::memcpy(out + 16, &p.label, 4);
    std::memcpy(out + 20, &p.instance, 4);
    std::memcpy(out + 24, &p.line, 4);
    std::memcpy(out + 28, &p.t, 4);
    out += 32;
  }
  return m;
}

}  // namespace

MissionBagSummary writeMissionBag(const fs::path& mission_dir, const fs::path& bag_file,
                                  const MissionBagConfig& config) {
  // Everything is read and checked before the bag is opened.
  const std::vector<core::MissionScan> scans = core::readMissionScans(mission_dir);
  std::vector<ScanPoses> poses;
  for (const auto& s : scans) poses.push_back(readScanPoses(s.sidecar));
  const std::vector<core::NavigationRow> log =
      timeline(core::readNavigationLog(mission_dir / "navigation.csv"), poses);
  if (config.stamp_offset_s + log.front().t_s <= 0)
    throw core::InputError("the stamp offset puts the mission before ROS time 0");
  // A real (imported) mission has no truth: tf then carries the navigation's pose.
  const bool truth = std::all_of(log.begin(), log.end(), [](const auto& r) { return r.truth; });

  // tf world -> body: every navigation sample and every scan's start, in time order.
  std::multimap<double, Eigen::Isometry3d> tf_poses;
  for (const auto& row : log)
    tf_poses.emplace(row.t_s, truth ? row.T_world_body_true : row.T_world_body_navigation);

  if (!bag_file.parent_path().empty()) fs::create_directories(bag_file.parent_path());
  core::AtomicFile file(bag_file);
  MissionBagSummary summary;
  try {
    rosbag::Bag bag;
    bag.open(file.tempPath().string(), rosbag::bagmode::Write);
    bag.setCompression(config.lz4 ? rosbag::compression::LZ4 : rosbag::compression::Uncompressed);
    const double t0 = log.front().t_s;
    if (!poses.empty()) {
      // tf_static, latched as a ROS node would publish it.
      // A connection header given to rosbag replaces its own, so it names the type too.
      using Traits = tf2_msgs::TFMessage;
      auto latched = boost::make_shared<::ros::M_string>();
      (*latched)["type"] = ::ros::message_traits::datatype<Traits>();
      (*latched)["md5sum"] = ::ros::message_traits::md5sum<Traits>();
      (*latched)["message_definition"] = ::ros::message_traits::definition<Traits>();
      (*latched)["latching"] = "1";
      (*latched)["callerid"] = "/pipescan";
      tf2_msgs::TFMessage tf_static;
      tf_static.transforms.push_back(transformStamped(
          poses[0].T_body_scanner, t0, config.body_frame, config.scanner_frame, config));
      bag.write("/tf_static", stamp(t0, config), tf_static, latched);
      ++summary.tf_static;
    }
    // Messages in time order: rosbag indexes any order, but players and readers stream it.
    std::size_t next_nav = 0, next_scan = 0;
    auto next_tf = tf_poses.begin();
    while (next_nav < log.size() || next_scan < scans.size() || next_tf != tf_poses.end()) {
      const double t_nav = next_nav < log.size() ? log[next_nav].t_s : INFINITY;
      const double t_scan = next_scan < scans.size() ? poses[next_scan].row.t_s : INFINITY;
      const double t_tf = next_tf != tf_poses.end() ? next_tf->first : INFINITY;
      if (t_tf <= t_nav && t_tf <= t_scan) {
        tf2_msgs::TFMessage tf;
        tf.transforms.push_back(
            transformStamped(next_tf->second, t_tf, config.world_frame, config.body_frame, config));
        bag.write("/tf", stamp(t_tf, config), tf);
        ++summary.tf;
        ++next_tf;
      } else if (t_nav <= t_scan) {
        if (truth)
          bag.write(config.true_odometry_topic, stamp(t_nav, config),
                    odometry(log, next_nav, true, config));
        bag.write(config.navigation_odometry_topic, stamp(t_nav, config),
                  odometry(log, next_nav, false, config));
        summary.odometry += truth ? 2 : 1;
        ++next_nav;
      } else {
        const core::LabelledCloud cloud = core::readPcd(scans[next_scan].cloud);
        bag.write(config.cloud_topic, stamp(t_scan, config), cloudMsg(cloud, t_scan, config));
        ++summary.clouds;
        summary.points += cloud.size();
        ++next_scan;
      }
    }
    bag.close();
  } catch (const rosbag::BagException& e) {
    // The disk, not the input: exit 1 with the path (the temporary goes with `file`).
    throw std::runtime_error(core::str(bag_file.string(), ": cannot write (", e.what(), ")"));
  }
  file.commit();
  summary.bytes = fs::file_size(bag_file);
  return summary;
}

}  // namespace pipescan::ros
