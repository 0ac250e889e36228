#include <cstdio>
#include <filesystem>

#include "Cli.hpp"
#include "Commands.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/ros/BagImport.hpp"

namespace pipescan::tools {
namespace {

namespace fs = std::filesystem;

struct ImportArgs {
  CommonOptions common;
  fs::path bag, out;
  std::string tf_frames;
  ros::BagImportConfig config;
  double end_s = -1;
};

void runImport(ImportArgs a) {
  if (!a.tf_frames.empty()) {
    const auto comma = a.tf_frames.find(',');
    if (comma == std::string::npos || comma == 0 || comma + 1 == a.tf_frames.size() ||
        a.tf_frames.find(',', comma + 1) != std::string::npos)
      throw core::InputError(
          core::str("--tf-frames: '", a.tf_frames, "' is not WORLD,SCANNER (two frame names)"));
    a.config.tf_world_frame = a.tf_frames.substr(0, comma);
    a.config.tf_scanner_frame = a.tf_frames.substr(comma + 1);
  }
  if (a.end_s >= 0) a.config.end_s = a.end_s;
  const ros::BagImportSummary s = ros::importMissionBag(a.bag, a.out, a.config);
  if (!a.common.quiet)
    std::printf(
        "wrote %s: %zu scans over %.1f s from %s (%zu points, %zu NaN points dropped), %zu "
        "navigation samples from %s; no ground truth\n",
        a.out.string().c_str(), s.scans, s.duration_s, s.cloud_topic.c_str(), s.points,
        s.dropped_points, s.navigation_samples, s.pose_source.c_str());
}

}  // namespace

void registerImportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("import", commandDescription("import"));
  cmd->require_subcommand(1);
  auto a = std::make_shared<ImportArgs>();
  auto* bag = cmd->add_subcommand(
      "rosbag",
      "A recorded ROS 1 bag as a mission folder without ground truth: every PointCloud2 a scan, "
      "posed by the odometry or tf at its stamp");
  bag->add_option("BAG", a->bag, "The ROS 1 bag (.bag)")->required()->check(largeInputFile());
  bag->add_option("--out", a->out, "The mission folder (appears whole, or not at all)")
      ->required()
      ->check(outputFolder());
  bag->add_option("--cloud-topic", a->config.cloud_topic,
                  "sensor_msgs/PointCloud2 topic (default: the bag's only one)");
  bag->add_option("--odometry-topic", a->config.odometry_topic,
                  "nav_msgs/Odometry topic of the vehicle (default: the bag's only one; none: tf)");
  bag->add_option("--tf-frames", a->tf_frames,
                  "WORLD,SCANNER: pose the clouds by tf alone, from WORLD to SCANNER");
  bag->add_option("--scanner-frame", a->config.scanner_frame,
                  "The clouds' frame, when their header names none or the wrong one");
  bag->add_option("--start", a->config.start_s,
                  "Only clouds from this many seconds after the bag's first message")
      ->check(CLI::Range(0.0, 1e9));
  bag->add_option("--end", a->end_s, "... up to this many seconds (default: the bag's end)")
      ->check(CLI::Range(0.0, 1e9));
  addQuietOption(bag, a->common);
  bag->callback([a] { runImport(*a); });
}

}  // namespace pipescan::tools
