// What the closed loop's tracking, estimation and report stage is told about the run, and the
// lines the command prints after it.
#include "ClosedLoopReport.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/core/OutputFolder.hpp"
#include "pipescan/experiment/ClosedLoopExperiment.hpp"
#include "pipescan/experiment/ScanInputs.hpp"
#include "pipescan/experiment/TrueStructure.hpp"
#include "pipescan/recognition/pose/ModelCloud.hpp"

namespace pipescan::experiment {

namespace fs = std::filesystem;

namespace {

// metrics.json's `settings`: what the run was, `pipescan merge`'s columns.
std::vector<std::pair<std::string, std::string>> runSettings(const ClosedLoopExperiment& e,
                                                             const sim::Scene& scene,
                                                             const fs::path& scene_file,
                                                             const fs::path& trajectory_file,
                                                             const recognition::ViewDatabase& db) {
  const std::string db_mode =
      nlohmann::json::parse(db.renderer).value("mode", std::string("unknown"));
  std::vector<std::pair<std::string, std::string>> settings = {
      {"scene", !scene.name.empty() ? scene.name : scene_file.stem().string()},
      {"scene_file", scene_file.filename().string()},
      {"scene_fnv1a",
       scene_file.empty() ? std::string() : core::hex64(core::fnv1a(core::readFile(scene_file)))},
      {"objects", std::to_string(scene.objects.size())},
      {"trajectory", trajectory_file.filename().string()},
      {"seed", std::to_string(e.seed)},
      {"setup", e.setup},
      {"descriptor", e.descriptor},
      {"association", e.association},
      {"noise_scale", core::str(e.scanner.noise_scale)},
      {"deskew", e.scanner.deskew},
      {"reconstruction", e.scanner.reconstruction},
      {"profile", e.scanner.profile.empty() ? "built-in" : e.scanner.profile.filename().string()},
      {"database",
       core::str(db_mode, db.config.crop_views ? "-crops" : "", "-level", db.config.level)},
      {"database_views", std::to_string(db.views.size())},
      {"scans_limit", e.max_scans < 0 ? "all" : std::to_string(e.max_scans)}};
  if (!e.mission.empty())  // a given mission folder, not one simulated here
    settings.insert(settings.begin() + 3,
                    {"mission", e.mission.lexically_normal().filename().string()});
  return settings;
}

}  // namespace

// Everything but the set-ups and the recognition folder, which the stages before fill in.
ClosedLoopJob closedLoopJob(const ClosedLoopExperiment& e, const sim::Scene& scene,
                            const fs::path& scene_file, const fs::path& trajectory_file,
                            const recognition::ViewDatabase& db) {
  const bool paper = e.setup == "paper";
  ClosedLoopJob loop;
  const fs::path mission = e.mission.empty() ? e.out / "mission" : e.mission;
  loop.scans = core::readMissionScans(mission);
  loop.navigation = mission / "navigation.csv";
  loop.descriptors = pipelineDescriptors(e.descriptor);
  loop.classifiers = recognition::classifierNames(e.classifiers);
  loop.classes = db.config.classes;
  loop.association = *recognition::parseAssociation(e.association);
  loop.out = e.out;
  loop.title = e.mission.empty()
                   ? core::str("Closed loop: ", scene_file.filename().string(), " with ",
                               trajectory_file.filename().string(), ", seed ", e.seed)
                   : core::str("Closed loop: the mission in ", e.mission.string(),
                               scene_file.empty() ? "" : " of " + scene_file.filename().string(),
                               ", seed ", e.seed);
  loop.notes = {core::str(
      "Database: ", paper ? "ideal views (the paper's set-up)" : "scanner views cut like crops",
      ", ", db.views.size(), " views. Made by `pipescan closed-loop`.")};
  loop.settings = runSettings(e, scene, scene_file, trajectory_file, db);
  // Poses per track and the structure rebuilt from them, scored against the scene.
  loop.models = recognition::buildModelClouds(db);
  loop.environment.name = core::str(
      "twin-of-", !scene.name.empty()   ? scene.name
                  : !scene_file.empty() ? scene_file.stem().string()
                                        : e.mission.lexically_normal().filename().string());
  loop.environment.tank_size_m = scene.tank.size_m;
  loop.environment.walls = scene.tank.walls;
  loop.environment.refractive_index = scene.water.refractive_index;
  loop.environment.attenuation_per_m = scene.water.attenuation_per_m;
  loop.truth = trueStructure(scene);
  const fs::path models_dir = e.models;
  loop.check_scene = [models_dir](const fs::path& file) { return sceneProblem(file, models_dir); };
  return loop;
}

std::string closedLoopSummary(const ClosedLoopExperiment& e, const ClosedLoopResult& r) {
  std::vector<std::string> titles;  // per slot: the descriptors', then the classifiers'
  for (auto t : pipelineDescriptors(e.descriptor))
    titles.push_back(recognition::descriptorTitle(t));
  for (const auto& name : recognition::classifierNames(e.classifiers)) titles.push_back(name);
  char line[512];
  if (!r.scored) {
    const auto& tracks =
        r.tracking[static_cast<int>(*recognition::parseAssociation(e.association))];
    std::string out = core::str("wrote ", e.out.string(), ": ", r.scans, " scans, ", r.observations,
                                " detections, ", tracks.tracks.size(),
                                " tracks; no ground truth, nothing scored\n");
    for (std::size_t d = 0; d < titles.size(); ++d) {
      std::map<int, int> per_class;
      for (std::size_t t = 0; t < tracks.tracks.size(); ++t)
        if (tracks.tracks[t].observations.size() >= 2) ++per_class[r.track_class[d][t]];
      out += core::str("  ", titles[d], " classes of the tracks seen twice or more:");
      for (const auto& [c, n] : per_class) out += core::str(" class ", c, " x", n);
      out += "\n";
    }
    return out;
  }
  std::string out = core::str("wrote ", e.out.string(), ": ", r.scans, " scans, ", r.observations,
                              " observations, ", r.false_detections, " false detections\n");
  const char* names[] = {"ijcbb", "icnn", "truth", "slam"};
  for (std::size_t t = 0; t < r.tracking_scores.size() && t < 4; ++t) {
    const auto& s = r.tracking_scores[t];
    std::snprintf(line, sizeof line,
                  "  tracking %-5s  pairings correct %6.2f %% (%d made, %d possible), purity "
                  "%.3f, fragmentation %.2f\n",
                  names[t], 100 * s.pairing_precision, s.pairings, s.pairings_possible, s.purity,
                  s.fragmentation);
    out += line;
  }
  for (const auto& [name, t] : r.trajectories) {
    std::snprintf(line, sizeof line,
                  "  trajectory %-15s ATE %.3f m RMSE (max %.3f), aligned %.3f m, RPE %.3f m\n",
                  name.c_str(), t.ate_rmse_m, t.ate_max_m, t.ate_aligned_rmse_m, t.rpe_rmse_m);
    out += line;
  }
  for (std::size_t d = 0; d < r.twins.size(); ++d) {
    if (!r.twin_scores[d]) continue;
    const auto& t = *r.twin_scores[d];
    std::snprintf(line, sizeof line,
                  "  rebuilt %-8s objects %d (true %d), F1 %.3f, median error %.1f mm / %.2f deg "
                  "(%d objects seen >= 5 times), pipe connections F1 %.3f (%d right of %d, %d "
                  "true), scene %s\n",
                  titles[d].c_str(), t.twin_objects, t.true_objects, t.f1,
                  1000 * t.all.median_position_m, t.all.median_angle_rad * 180 / M_PI,
                  t.all.objects, t.connection_f1, t.connections_right, t.twin_connections,
                  t.true_connections, r.twin_check[d].empty() ? "valid" : "invalid");
    out += line;
    if (!r.twin_check[d].empty()) out += "    " + r.twin_check[d] + "\n";
  }
  for (std::size_t s = 0; s < r.scores.size(); ++s)
    for (std::size_t d = 0; d < titles.size(); ++d) {
      const auto& m = r.scores[s][d];
      std::snprintf(line, sizeof line,
                    "  %-28s %-8s average recognition: descriptor %5.1f %%, Bayesian %5.1f %%, "
                    "semantic %5.1f %%\n",
                    r.setups[s].c_str(), titles[d].c_str(), m.descriptor.mean_recall_percent,
                    m.bayesian.mean_recall_percent, m.semantic.mean_recall_percent);
      out += line;
    }
  return out;
}

}  // namespace pipescan::experiment
