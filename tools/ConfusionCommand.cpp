#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "Cli.hpp"
#include "Commands.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Paths.hpp"
#include "pipescan/experiment/SimViewRenderer.hpp"
#include "pipescan/recognition/confusion/Confusion.hpp"

namespace pipescan::tools {
namespace {

struct ConfusionArgs {
  CommonOptions common;
  std::filesystem::path db;
  std::filesystem::path out;
  std::filesystem::path models = core::dataDir() / "models";
  std::filesystem::path profile;
  std::string descriptor = "all";
  std::string mode;  // default: the database's
  double noise_m = 0.00625;
  double resolution_m = 0.007;
  int views = 100;
  int k = 1;
  std::vector<double> sweep_noise, sweep_resolution;
  bool unmatched = false;
  // Overrides of the database's (scaled) settings; negative: keep.
  double normal_radius_m = -1, curvature = -1, eps_angle_deg = -1, cluster_tolerance_m = -1;
  int min_points = -1;
};

void applyOverrides(const ConfusionArgs& a, recognition::ConfusionConfig& c) {
  if (a.normal_radius_m > 0)
    c.preprocess.normal_radius_m = c.descriptors.normal_radius_m = a.normal_radius_m;
  if (a.curvature > 0) c.descriptors.curvature_threshold = a.curvature;
  if (a.eps_angle_deg > 0) c.descriptors.eps_angle_rad = a.eps_angle_deg * M_PI / 180.0;
  if (a.cluster_tolerance_m > 0) c.descriptors.cluster_tolerance_m = a.cluster_tolerance_m;
  if (a.min_points > 0) c.descriptors.min_points = a.min_points;
}

std::string databaseMode(const recognition::ViewDatabase& db) {
  try {
    return nlohmann::json::parse(db.renderer).at("mode").get<std::string>();
  } catch (const nlohmann::json::exception&) {
    throw core::InputError("was not built by 'pipescan views' (give --mode)", db.dir.string());
  }
}

void runConfusion(const ConfusionArgs& a) {
  core::ThreadLimit limit(a.common.threads);
  const recognition::ViewDatabase db = recognition::loadDatabase(a.db);
  const std::string mode = a.mode.empty() ? databaseMode(db) : a.mode;
  if (mode != "ideal" && mode != "scanner")
    throw core::InputError(core::str("unknown view mode '", mode, "'"), a.db.string());
  const sim::ScannerProfile profile = sim::loadProfileOrBuiltin(a.profile);
  const sim::ObjectViewRenderer sim(a.models, experiment::viewMode(mode), profile, a.common.seed);
  const experiment::SimViewRenderer renderer(sim);
  std::vector<recognition::DescriptorType> types;
  if (a.descriptor == "all")
    types.assign(recognition::kAllDescriptors.begin(), recognition::kAllDescriptors.end());
  else
    types.push_back(*recognition::parseDescriptor(a.descriptor));

  std::vector<double> noises = a.sweep_noise, resolutions = a.sweep_resolution;
  const bool sweep = !noises.empty() || !resolutions.empty();
  if (noises.empty()) noises = {a.noise_m};
  if (resolutions.empty()) resolutions = {a.resolution_m};
  for (double n : noises)
    if (!(n >= 0)) throw core::InputError(core::str("--sweep-noise: ", n, " is negative"));
  for (double r : resolutions)
    if (!(r > 0)) throw core::InputError(core::str("--sweep-resolution: ", r, " is not positive"));

  std::vector<recognition::SweepResult> results;
  auto progress = makeProgress(a.common, "confusion", 1);
  for (double r : resolutions)
    for (double n : noises) {
      recognition::ConfusionConfig config = recognition::confusionDefaults(db, r);
      applyOverrides(a, config);
      config.noise_m = n;
      config.match_noise = !a.unmatched;
      config.views_per_class = a.views;
      config.seed = a.common.seed;
      config.k = a.k;
      auto matrices = recognition::computeConfusion(db, renderer, types, config, *progress);
      const std::filesystem::path dir =
          sweep ? a.out / "sweep" / core::str("noise-", n * 1e3, "mm-res-", r * 1e3, "mm") : a.out;
      std::filesystem::create_directories(dir);
      for (const auto& m : matrices) {
        recognition::writeConfusion(m, dir);
        if (!sweep && !a.common.quiet) std::printf("%s\n", recognition::confusionTable(m).c_str());
      }
      results.push_back({n, r, std::move(matrices)});
    }
  progress->finish();
  if (sweep) {
    std::string csv = "noise_m,resolution_m,descriptor,mean_recall_percent\n";
    for (const auto& s : results)
      for (const auto& m : s.matrices)
        csv += core::str(s.noise_m, ",", s.resolution_m, ",",
                         recognition::descriptorName(m.descriptor), ",", m.meanDiagonal(), "\n");
    core::writeFileAtomic(a.out / "recall-sweep.csv", csv);
    core::writePng(recognition::renderRecallPlot(results), a.out / "recall-sweep.png");
    if (!a.common.quiet) std::printf("%s", csv.c_str());
  }
  if (!a.common.quiet) std::printf("wrote %s\n", a.out.string().c_str());
}

}  // namespace

void registerConfusionCommand(CLI::App& app) {
  auto a = std::make_shared<ConfusionArgs>();
  auto* cmd = app.add_subcommand("confusion", commandDescription("confusion"));
  cmd->add_option("--db", a->db, "View database folder (pipescan views)")
      ->required()
      ->check(inputFolder());
  cmd->add_option("--out", a->out, "Output folder")->required()->check(outputFolder());
  cmd->add_option("--descriptor", a->descriptor, "cvfh, ourcvfh, vfh, esf or all")
      ->check(CLI::IsMember({"cvfh", "ourcvfh", "vfh", "esf", "all"}))
      ->capture_default_str();
  cmd->add_option("--noise", a->noise_m, "Gaussian noise of the test points, m")
      ->check(CLI::Range(0.0, 0.1))
      ->capture_default_str();
  cmd->add_option("--resolution", a->resolution_m, "Voxel grid of test views and database, m")
      ->check(CLI::Range(0.001, 0.05))
      ->capture_default_str();
  cmd->add_option("--views", a->views, "Test views per class")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--k", a->k, "Nearest database views that vote (1: the nearest decides)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--mode", a->mode, "Test views: ideal or scanner (default: the database's)")
      ->check(CLI::IsMember({"ideal", "scanner"}));
  cmd->add_option("--sweep-noise", a->sweep_noise, "Noise values to sweep, m (comma-separated)")
      ->delimiter(',');
  cmd->add_option("--sweep-resolution", a->sweep_resolution,
                  "Resolutions to sweep, m (comma-separated)")
      ->delimiter(',');
  cmd->add_flag("--unmatched", a->unmatched,
                "Keep the database views clean (default: the test noise is added to them too)");
  // Unset they keep the database's settings; set, they must be in range (0 was once ignored).
  cmd->add_option("--normal-radius", a->normal_radius_m, "Normal estimation radius, m")
      ->check(CLI::Range(1e-4, 1.0));
  cmd->add_option("--curvature", a->curvature, "CVFH/OUR-CVFH curvature threshold")
      ->check(CLI::Range(1e-6, 1.0));
  cmd->add_option("--eps-angle", a->eps_angle_deg, "CVFH/OUR-CVFH smooth-region angle, degrees")
      ->check(CLI::Range(1e-3, 180.0));
  cmd->add_option("--cluster-tolerance", a->cluster_tolerance_m,
                  "Smooth-region neighbour distance, m")
      ->check(CLI::Range(1e-4, 1.0));
  cmd->add_option("--min-points", a->min_points, "Smallest smooth region, points")
      ->check(CLI::Range(3, 1000000));
  cmd->add_option("--models", a->models, "Model catalog folder")
      ->check(inputFolder())
      ->capture_default_str();
  cmd->add_option("--profile", a->profile, "Scanner profile YAML (as the database was built)")
      ->check(inputFile());
  addSeedOption(cmd, a->common);
  addThreadsOption(cmd, a->common);
  addQuietOption(cmd, a->common);
  cmd->callback([a] { runConfusion(*a); });
}

}  // namespace pipescan::tools
