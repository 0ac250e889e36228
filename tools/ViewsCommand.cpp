#include <cstdio>
#include <filesystem>

#include "Cli.hpp"
#include "SimViewRenderer.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Paths.hpp"

namespace pipescan::tools {
namespace {

struct ViewsArgs {
  CommonOptions common;
  std::filesystem::path out;
  std::filesystem::path models = core::dataDir() / "models";
  std::filesystem::path profile;
  std::string mode = "ideal";
  int level = 1;
  double distance_m = 2.75;
  double resolution_m = 0.007;
  bool crops = false;
};

// Pipe stubs of crop views: longer than the crop radius (20 cm), so the crop meets no free end.
constexpr double kCropStubM = 0.4;

void runViews(const ViewsArgs& a) {
  core::ThreadLimit limit(a.common.threads);
  const sim::ScannerProfile profile = loadProfileOrDefault(a.profile);
  const sim::ObjectViewRenderer sim(a.models, viewMode(a.mode), profile, a.common.seed,
                                    a.crops ? kCropStubM : 0.0);
  const SimViewRenderer renderer(sim);
  recognition::DatabaseConfig config;
  config.classes = catalogClasses(sim);
  config.level = a.level;
  config.distance_m = a.distance_m;
  config.crop_views = a.crops;
  config.preprocess = recognition::atResolution(config.preprocess, a.resolution_m);
  config.descriptors = recognition::atResolution(config.descriptors, 0.007, a.resolution_m);
  auto progress = makeProgress(a.common, "views", 1);
  const auto db = recognition::buildDatabase(renderer, config, a.out, *progress);
  progress->finish();
  std::printf("wrote %s: %zu views of %zu classes (%s mode%s, level %d, %.2f m, %.1f mm voxels)\n",
              a.out.string().c_str(), db.views.size(), config.classes.size(), a.mode.c_str(),
              a.crops ? ", cut like crops" : "", a.level, a.distance_m, a.resolution_m * 1e3);
}

}  // namespace

void registerViewsCommand(CLI::App& app) {
  auto a = std::make_shared<ViewsArgs>();
  auto* cmd = app.add_subcommand(
      "views", "Build a recognition database: partial views of every model and their descriptors");
  cmd->add_option("--out", a->out, "Database folder (a killed build resumes into it)")->required();
  cmd->add_option("--models", a->models, "Model catalog folder")->capture_default_str();
  cmd->add_option("--mode", a->mode,
                  "ideal (noiseless, no refraction, like CAD renders) or scanner (full model)")
      ->check(CLI::IsMember({"ideal", "scanner"}))
      ->capture_default_str();
  cmd->add_option("--level", a->level, "Sphere subdivision: 12, 42, 162, 642 views per model")
      ->check(CLI::Range(0, 3))
      ->capture_default_str();
  cmd->add_option("--distance", a->distance_m, "Sensor to object centre, m")
      ->check(CLI::Range(0.5, 10.0))
      ->capture_default_str();
  cmd->add_option("--resolution", a->resolution_m, "Voxel grid of the stored descriptors, m")
      ->check(CLI::Range(0.001, 0.05))
      ->capture_default_str();
  cmd->add_option("--profile", a->profile, "Scanner profile YAML (default: the paper's device)");
  cmd->add_flag("--crops", a->crops,
                "Views of each object with pipe stubs at its ports, cut by the scan pipeline like "
                "a mission's crops (for 'pipescan recognize')");
  addSeedOption(cmd, a->common);
  addThreadsOption(cmd, a->common);
  addQuietOption(cmd, a->common);
  cmd->callback([a] { runViews(*a); });
}

}  // namespace pipescan::tools
