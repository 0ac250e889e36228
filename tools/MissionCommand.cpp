#include <cstdio>
#include <filesystem>

#include "Cli.hpp"
#include "Commands.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Paths.hpp"
#include "pipescan/sim/mission/Mission.hpp"

namespace pipescan::tools {
namespace {

struct MissionArgs {
  CommonOptions common;
  std::filesystem::path scene;
  std::filesystem::path trajectory;
  std::filesystem::path out;
  ScannerOptions scanner;
  std::filesystem::path models = core::dataDir() / "models";
  std::string deskew = "none";
  int max_scans = -1;
};

void runMissionCommand(const MissionArgs& a) {
  core::ThreadLimit limit(a.common.threads);
  const sim::Scene scene = sim::loadScene(a.scene, a.models);
  const sim::MissionSpec mission = sim::loadMission(a.trajectory);
  const sim::ScannerProfile profile = scannerProfile(a.scanner);
  sim::MissionConfig config;
  config.deskew = sim::parseDeskew(a.deskew);
  config.reconstruction = sim::parseReconstruction(a.scanner.reconstruction);
  config.noise_scale = a.scanner.noise_scale;
  config.seed = a.common.seed;
  config.max_scans = a.max_scans;
  config.profile_file = a.scanner.profile.string();
  config.models_dir = a.models;
  auto progress = makeProgress(a.common, "mission", 1);
  const sim::MissionSummary s = sim::runMission(scene, mission, profile, a.out, config, *progress);
  progress->finish();
  if (!a.common.quiet)
    std::printf(
        "wrote %s: %d scans (%d resumed), %zu points, %.1f MB of PCD, %zu navigation jumps\n",
        a.out.string().c_str(), s.scans, s.resumed, s.points, s.cloud_bytes / 1e6, s.jumps);
}

}  // namespace

void registerMissionCommand(CLI::App& app) {
  auto a = std::make_shared<MissionArgs>();
  auto* cmd = app.add_subcommand("mission", commandDescription("mission"));
  cmd->add_option("SCENE", a->scene, "Scene YAML")->required()->check(inputFile());
  cmd->add_option("--trajectory", a->trajectory, "Mission YAML: trajectory, mount, navigation")
      ->required()
      ->check(inputFile());
  cmd->add_option("--out", a->out, "Output folder (a killed run resumes into it)")
      ->required()
      ->check(outputFolder());
  addDeskewOption(cmd, a->deskew);
  addScannerOptions(cmd, a->scanner);
  cmd->add_option("--scans", a->max_scans, "Only the first N scans (default: all)")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--models", a->models, "Model catalog folder")
      ->check(inputFolder())
      ->capture_default_str();
  addSeedOption(cmd, a->common);
  addThreadsOption(cmd, a->common);
  addQuietOption(cmd, a->common);
  cmd->callback([a] { runMissionCommand(*a); });
}

}  // namespace pipescan::tools
