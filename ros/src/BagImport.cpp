// A recorded ROS 1 bag as a mission folder: the clouds in the scanner frame, each with the
// navigation pose at its stamp, and no ground truth.
#include "pipescan/ros/BagImport.hpp"

#include <ros/exception.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "BagPoses.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/PoseJson.hpp"
#include "pipescan/core/Rpy.hpp"
#include "pipescan/ros/CloudMessage.hpp"

namespace pipescan::ros {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kCloudType = "sensor_msgs/PointCloud2";
constexpr const char* kOdometryType = "nav_msgs/Odometry";

using Topics = std::map<std::string, std::string>;  // topic -> message type

Topics bagTopics(const rosbag::Bag& bag) {
  rosbag::View all(bag);
  Topics topics;
  for (const rosbag::ConnectionInfo* c : all.getConnections()) topics[c->topic] = c->datatype;
  return topics;
}

std::string topicsOf(const Topics& topics, const std::string& type) {
  std::string out;
  for (const auto& [topic, t] : topics)
    if (type.empty() || t == type) out += (out.empty() ? "" : ", ") + topic;
  return out.empty() ? "none" : out;
}

// The topic given (checked), or the bag's only one of `type` ("" when it has none).
std::string chooseTopic(const Topics& topics, const std::string& given, const std::string& type,
                        const char* option, const std::string& bag) {
  const std::string flag = std::string(option).substr(0, std::string(option).find(' '));
  if (!given.empty()) {
    const auto it = topics.find(given);
    if (it == topics.end())
      throw core::InputError(core::str(flag, ": topic '", given, "' is not in the bag (its ", type,
                                       " topics: ", topicsOf(topics, type), ")"),
                             bag);
    if (it->second != type)
      throw core::InputError(
          core::str(flag, ": topic '", given, "' holds ", it->second, ", not ", type), bag);
    return given;
  }
  std::vector<std::string> found;
  for (const auto& [topic, t] : topics)
    if (t == type) found.push_back(topic);
  if (found.size() > 1)
    throw core::InputError(core::str(found.size(), " ", type, " topics (", topicsOf(topics, type),
                                     "): choose one with ", option),
                           bag);
  return found.empty() ? std::string() : found.front();
}

std::string stampText(const ::ros::Time& t) {
  char s[40];
  std::snprintf(s, sizeof s, "%u.%09u", t.sec, t.nsec);
  return s;
}

// The output folder is built beside its place and renamed onto it when whole.
class StagingFolder {
 public:
  explicit StagingFolder(const fs::path& out) : out_(out) {
    temp_ = out.parent_path() / (out.filename().string() + ".tmp-import");
    fs::remove_all(temp_);  // a killed import's leftovers
    fs::create_directories(temp_ / "scans");
  }
  ~StagingFolder() {
    std::error_code ec;
    if (!committed_) fs::remove_all(temp_, ec);
  }
  const fs::path& path() const { return temp_; }
  void commit() {
    if (fs::exists(out_)) fs::remove_all(out_);
    fs::rename(temp_, out_);
    committed_ = true;
  }

 private:
  fs::path out_, temp_;
  bool committed_ = false;
};

// A folder may be replaced only when empty or an earlier import's.
void checkOutput(const fs::path& out) {
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (!fs::is_directory(out, ec))
    throw core::InputError("exists and is not a folder", out.string());
  if (fs::is_empty(out, ec)) return;
  const fs::path manifest = out / "manifest.json";
  if (fs::is_regular_file(manifest, ec)) {
    const json j = json::parse(core::readFile(manifest), nullptr, false);
    if (j.is_object() && j.contains("source") && j.value("ground_truth", true) == false) return;
  }
  throw core::InputError("holds files that are not an imported mission; give a new folder",
                         out.string());
}

struct ScanRecord {
  double t_s = 0;
  std::size_t points = 0, dropped = 0;
};

std::string navigationCsv(const BagPoses& poses, const ::ros::Time& origin) {
  // No truth: the true pose's columns are NaN, the navigation's are the bag's pose.
  std::string csv = "t,x,y,z,roll,pitch,yaw,est_x,est_y,est_z,est_roll,est_pitch,est_yaw\n";
  double last = -INFINITY;
  char line[320];
  for (const ::ros::Time& stamp : poses.bodyStamps()) {
    Eigen::Isometry3d T;
    try {
      T = poses.lookup(poses.worldFrame(), poses.bodyFrame(), stamp);
    } catch (const core::InputError&) {
      continue;  // a sample before or after the rest of the chain's span
    }
    const double t = std::round((stamp - origin).toSec() * 1e6) / 1e6;
    if (!(t > last)) continue;
    last = t;
    const Eigen::Vector3d p = T.translation(), a = core::rpyFromRotation(T.linear()) * 180 / M_PI;
    std::snprintf(line, sizeof line, "%.6f,nan,nan,nan,nan,nan,nan,%.6f,%.6f,%.6f,%.5f,%.5f,%.5f\n",
                  t, p.x(), p.y(), p.z(), a.x(), a.y(), a.z());
    csv += line;
  }
  return csv;
}

}  // namespace

namespace {

struct Opened {
  Topics topics;
  std::string cloud_topic;
  PoseSourceChoice choice;
};

Opened chooseSources(const rosbag::Bag& bag, const BagImportConfig& config,
                     const std::string& name) {
  Opened o;
  o.topics = bagTopics(bag);
  if (o.topics.empty()) throw core::InputError("the bag holds no messages", name);
  o.cloud_topic = chooseTopic(o.topics, config.cloud_topic, kCloudType, "--cloud-topic", name);
  if (o.cloud_topic.empty())
    throw core::InputError(core::str("no ", kCloudType, " topic in the bag (its topics: ",
                                     topicsOf(o.topics, ""), ")"),
                           name);
  const bool tf_only = !config.tf_world_frame.empty();
  if (tf_only && !config.odometry_topic.empty())
    throw core::InputError("give --odometry-topic or --tf-frames, not both");
  if (!tf_only)
    o.choice.odometry_topic = chooseTopic(o.topics, config.odometry_topic, kOdometryType,
                                          "--odometry-topic (or --tf-frames)", name);
  o.choice.world_frame = config.tf_world_frame;
  if (o.choice.odometry_topic.empty() && !o.topics.count("/tf") && !o.topics.count("/tf_static"))
    throw core::InputError(core::str("no pose source: no ", kOdometryType,
                                     " topic and no /tf (its "
                                     "topics: ",
                                     topicsOf(o.topics, ""), ")"),
                           name);
  return o;
}

// One cloud message: its frame's poses at its stamp, decoded and written to the staging folder.
ScanRecord importCloud(const sensor_msgs::PointCloud2& msg, const ::ros::Time& stamp,
                       const ::ros::Time& origin, std::size_t index, BagPoses& poses,
                       const std::string& frame, const std::string& topic, const fs::path& dir,
                       const std::string& bag) {
  const std::string at = core::str(topic, " at stamp ", stampText(stamp));
  const Eigen::Isometry3d T_world_body = poses.lookup(poses.worldFrame(), poses.bodyFrame(), stamp);
  const Eigen::Isometry3d T_body_scanner = poses.lookup(poses.bodyFrame(), frame, stamp);
  core::LabelledCloud cloud;
  try {
    cloud = decodeCloud(msg);
  } catch (const core::InputError& e) {
    throw core::InputError(core::str(at, ": ", e.reason()), bag);
  }
  ScanRecord r;
  r.t_s = (stamp - origin).toSec();
  r.points = cloud.size();
  r.dropped = std::size_t{msg.width} * msg.height - cloud.size();
  char stem[32];
  std::snprintf(stem, sizeof stem, "scan-%04zu", index);
  core::writePcd(cloud, dir / "scans" / (std::string(stem) + ".pcd"));
  const json sidecar = {
      {"ground_truth", false},
      {"source", {{"topic", topic}, {"stamp", stampText(stamp)}, {"frame_id", frame}}},
      {"scan_index", index},
      {"t_start_s", r.t_s},
      {"T_body_scanner", core::poseJson(T_body_scanner)},
      {"T_world_body_navigation", core::poseJson(T_world_body)},
      {"T_world_scanner_assumed", core::poseJson(T_world_body * T_body_scanner)},
      {"objects_in_view", json::array()}};
  core::writeFileAtomic(dir / "scans" / (std::string(stem) + ".json"), sidecar.dump(2) + "\n");
  return r;
}

}  // namespace

BagImportSummary importMissionBag(const fs::path& bag_file, const fs::path& out_dir,
                                  const BagImportConfig& config) {
  const std::string name = bag_file.string();
  (void)core::checkInputFile(bag_file, std::numeric_limits<std::uintmax_t>::max());
  if (config.end_s && !(*config.end_s >= config.start_s))
    throw core::InputError(
        core::str("--end ", *config.end_s, " s is before --start ", config.start_s, " s"));
  checkOutput(out_dir);
  BagImportSummary summary;
  try {
    rosbag::Bag bag;
    bag.open(name, rosbag::bagmode::Read);
    const Opened o = chooseSources(bag, config, name);
    BagPoses poses(bag, name, o.choice);
    const ::ros::Time origin = rosbag::View(bag).getBeginTime();
    StagingFolder staging(out_dir);
    json scans = json::array(), files = {"navigation.csv"};
    std::string frame;
    json T_body_scanner;
    double first_t = 0;
    rosbag::View clouds(bag, rosbag::TopicQuery(o.cloud_topic));
    for (const rosbag::MessageInstance& m : clouds) {
      const auto msg = m.instantiate<sensor_msgs::PointCloud2>();
      if (!msg) continue;
      const ::ros::Time stamp = msg->header.stamp.isZero() ? m.getTime() : msg->header.stamp;
      const double t = (stamp - origin).toSec();
      if (t < config.start_s || (config.end_s && t > *config.end_s)) continue;
      const std::string f = !config.scanner_frame.empty()      ? config.scanner_frame
                            : !config.tf_scanner_frame.empty() ? config.tf_scanner_frame
                                                               : msg->header.frame_id;
      if (f.empty())
        throw core::InputError(core::str(o.cloud_topic, " at stamp ", stampText(stamp),
                                         ": the cloud names no frame (give --scanner-frame)"),
                               name);
      if (frame.empty()) {
        // A frame given on the command line that tf does not know: the option is what is wrong.
        const char* option = !config.scanner_frame.empty()    ? "--scanner-frame"
                             : !config.tf_world_frame.empty() ? "--tf-frames"
                                                              : "";
        try {
          poses.resolveFrames(frame = f);
          (void)poses.lookup(poses.worldFrame(), frame, stamp);
        } catch (const core::InputError& e) {
          if (*option == '\0') throw;
          throw core::InputError(core::str(option, ": ", e.reason()), name);
        }
      }
      if (f != frame)
        throw core::InputError(
            core::str(o.cloud_topic, " at stamp ", stampText(stamp), ": the cloud is in frame '", f,
                      "', the first in '", frame, "'"),
            name);
      const std::size_t index = summary.scans++;
      const ScanRecord r = importCloud(*msg, stamp, origin, index, poses, frame, o.cloud_topic,
                                       staging.path(), name);
      char stem[32];
      std::snprintf(stem, sizeof stem, "scans/scan-%04zu", index);
      scans.push_back({{"index", index},
                       {"t_start_s", r.t_s},
                       {"cloud", std::string(stem) + ".pcd"},
                       {"sidecar", std::string(stem) + ".json"},
                       {"points", r.points},
                       {"dropped_points", r.dropped},
                       {"objects_in_view", 0}});
      files.push_back(std::string(stem) + ".pcd");
      files.push_back(std::string(stem) + ".json");
      if (T_body_scanner.is_null())
        T_body_scanner = core::poseJson(poses.lookup(poses.bodyFrame(), frame, stamp));
      summary.points += r.points;
      summary.dropped_points += r.dropped;
      if (index == 0) first_t = r.t_s;
      summary.duration_s = r.t_s - first_t;
    }
    if (summary.scans == 0)
      throw core::InputError(
          core::str("no cloud on ", o.cloud_topic,
                    config.start_s > 0 || config.end_s ? " between --start and --end" : ""),
          name);
    const std::string csv = navigationCsv(poses, origin);
    summary.navigation_samples =
        static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')) - 1;
    if (summary.navigation_samples == 0)
      throw core::InputError(core::str("no pose sample of '", poses.bodyFrame(), "' in '",
                                       poses.worldFrame(), "' from ", summary.pose_source),
                             name);
    core::writeFileAtomic(staging.path() / "navigation.csv", csv);
    summary.cloud_topic = o.cloud_topic;
    summary.pose_source = poses.describe();
    files.push_back("manifest.json");
    const json manifest = {
        {"format", "pipescan-mission"},
        {"version", 1},
        {"name", bag_file.stem().string()},
        {"ground_truth", false},
        {"source",
         {{"bag", bag_file.filename().string()},
          {"cloud_topic", o.cloud_topic},
          {"pose_source", summary.pose_source},
          {"scanner_frame", frame},
          {"time_origin_stamp", stampText(origin)}}},
        {"T_body_scanner", T_body_scanner},
        {"navigation", {{"file", "navigation.csv"}, {"samples", summary.navigation_samples}}},
        {"scans", scans},
        {"points", summary.points},
        {"files", files}};
    core::writeFileAtomic(staging.path() / "manifest.json", manifest.dump(2) + "\n");
    staging.commit();
  } catch (const rosbag::BagException& e) {
    throw core::InputError(core::str("not a readable ROS 1 bag (", e.what(), ")"), name);
  } catch (const ::ros::Exception& e) {
    throw core::InputError(core::str("a message cannot be read (", e.what(), ")"), name);
  }
  return summary;
}

}  // namespace pipescan::ros
