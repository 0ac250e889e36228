#include <cstdio>
#include <filesystem>

#include "Cli.hpp"
#include "Commands.hpp"
#include "pipescan/ros/MissionBag.hpp"

namespace pipescan::tools {
namespace {

namespace fs = std::filesystem;

struct RosbagArgs {
  CommonOptions common;
  fs::path mission, out;
  ros::MissionBagConfig config;
};

void runRosbag(const RosbagArgs& a) {
  const ros::MissionBagSummary s = ros::writeMissionBag(a.mission, a.out, a.config);
  if (!a.common.quiet)
    std::printf(
        "wrote %s: %zu clouds (%zu points), %zu odometry, %zu tf, %zu tf_static messages, "
        "%.1f MB\n",
        a.out.string().c_str(), s.clouds, s.points, s.odometry, s.tf, s.tf_static, s.bytes / 1e6);
}

}  // namespace

void registerExportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("export", commandDescription("export"));
  cmd->require_subcommand(1);
  auto a = std::make_shared<RosbagArgs>();
  auto* bag = cmd->add_subcommand("rosbag",
                                  "A mission folder as a ROS 1 bag: PointCloud2 per scan, "
                                  "Odometry (true and navigation), tf and tf_static");
  bag->add_option("MISSION_DIR", a->mission, "A `pipescan mission` output folder")
      ->required()
      ->check(inputFolder());
  bag->add_option("--out", a->out, "The bag file (written atomically)")
      ->required()
      ->check(outputFile());
  bag->add_option("--stamp-offset", a->config.stamp_offset_s,
                  "ROS time of the mission's t = 0, s (ROS reserves time 0)")
      ->check(CLI::Range(1e-9, 1e9))
      ->capture_default_str();
  bag->add_flag("--lz4", a->config.lz4, "Compress the bag's chunks with LZ4");
  addQuietOption(bag, a->common);
  bag->callback([a] { runRosbag(*a); });
}

}  // namespace pipescan::tools
