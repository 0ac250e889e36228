#include <cstdio>
#include <filesystem>

#include "Cli.hpp"
#include "Commands.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Paths.hpp"
#include "pipescan/experiment/SimViewRenderer.hpp"

namespace pipescan::tools {
namespace {

struct ViewsArgs {
  CommonOptions common;
  std::filesystem::path out;
  std::filesystem::path profile;
  experiment::ViewDatabaseOptions db{core::dataDir() / "models"};
};

void runViews(const ViewsArgs& a) {
  core::ThreadLimit limit(a.common.threads);
  const sim::ScannerProfile profile = sim::loadProfileOrBuiltin(a.profile);
  experiment::ViewDatabaseOptions o = a.db;
  o.seed = a.common.seed;
  auto progress = makeProgress(a.common, "views", 1);
  const auto db = experiment::buildViewDatabase(o, profile, a.out, *progress);
  progress->finish();
  if (!a.common.quiet) {
    std::string distances;
    for (double d : o.distances_m) distances += core::str(distances.empty() ? "" : ", ", d);
    std::printf("wrote %s: %zu views of %zu classes (%s mode%s, level %d, %s m, %.1f mm voxels)\n",
                a.out.string().c_str(), db.views.size(), db.config.classes.size(), o.mode.c_str(),
                o.crops ? ", cut like crops" : "", o.level, distances.c_str(),
                o.resolution_m * 1e3);
  }
}

}  // namespace

void registerViewsCommand(CLI::App& app) {
  auto a = std::make_shared<ViewsArgs>();
  auto* cmd = app.add_subcommand("views", commandDescription("views"));
  cmd->add_option("--out", a->out, "Database folder (a killed build resumes into it)")
      ->required()
      ->check(outputFolder());
  cmd->add_option("--models", a->db.models, "Model catalog folder")
      ->check(inputFolder())
      ->capture_default_str();
  cmd->add_option("--mode", a->db.mode,
                  "ideal (noiseless, no refraction, like CAD renders) or scanner (full model)")
      ->check(CLI::IsMember({"ideal", "scanner"}))
      ->capture_default_str();
  cmd->add_option("--level", a->db.level, "Sphere subdivision: 12, 42, 162, 642 views per model")
      ->check(CLI::Range(0, 3))
      ->capture_default_str();
  cmd->add_option("--distance", a->db.distances_m,
                  "Sensor to object centre, m; several (2,2.75,3.5) give a ring of views at each")
      ->delimiter(',')
      ->check(CLI::Range(0.5, 10.0))
      ->expected(1, 8)
      ->capture_default_str();
  cmd->add_option("--resolution", a->db.resolution_m, "Voxel grid of the stored descriptors, m")
      ->check(CLI::Range(0.001, 0.05))
      ->capture_default_str();
  cmd->add_option("--profile", a->profile, "Scanner profile YAML (default: the paper's device)")
      ->check(inputFile());
  cmd->add_flag("--crops", a->db.crops,
                "Views of each object with pipe stubs at its ports, cut by the scan pipeline like "
                "a mission's crops (for 'pipescan recognize')");
  addSeedOption(cmd, a->common);
  addThreadsOption(cmd, a->common);
  addQuietOption(cmd, a->common);
  cmd->callback([a] { runViews(*a); });
}

}  // namespace pipescan::tools
