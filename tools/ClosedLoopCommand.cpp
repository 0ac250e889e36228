#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "Cli.hpp"
#include "CliScans.hpp"
#include "Commands.hpp"
#include "SimViewRenderer.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/OutputFolder.hpp"
#include "pipescan/core/Paths.hpp"
#include "pipescan/core/ScanSidecar.hpp"
#include "pipescan/recognition/closedloop/ClosedLoop.hpp"
#include "pipescan/recognition/confusion/Confusion.hpp"
#include "pipescan/recognition/pose/ModelCloud.hpp"
#include "pipescan/recognition/scan/RecognizeJob.hpp"
#include "pipescan/sim/mission/Mission.hpp"
#include "pipescan/sim/scene/RandomScene.hpp"

namespace pipescan::tools {
namespace {

namespace fs = std::filesystem;
using recognition::DescriptorType;

// The improved set-up's second margin band starts here. On the default mission's calibration
// crops CVFH is right on 96 % of the kept views with a margin of 1.2 or more and on 52 % of
// those from 1.05 to 1.2 (OUR-CVFH 96 and 57 %); one P(Z|X) for both made every view count
// as an average one.
constexpr double kSureMargin = 1.2;

struct ClosedLoopArgs {
  CommonOptions common;
  fs::path scene, trajectory, out, db, confusion;
  fs::path models = core::dataDir() / "models";
  ScannerOptions scanner;
  std::string descriptor = "all", association = "ijcbb", setup = "improved", deskew = "none";
  // Five orbits of 30 scans (about 1300 crops for 36 cells): a sixth cost 12 s of the 3-minute
  // budget once the database's views were rendered at three distances.
  int calibration_structures = 5;
  int calibration_scans = 30;
  int max_scans = -1;
  bool png = false;
  fs::path twin;  ///< also write the first descriptor's rebuilt scene here
};

// The scene as built, as recognition's scoring sees it.
recognition::TrueStructure trueStructure(const sim::Scene& scene) {
  recognition::TrueStructure out;
  for (const auto& o : scene.objects) {
    recognition::TrueObject t{o.instance, o.id, o.model->class_id, o.T_world_object, {}};
    for (const auto& p : o.model->ports) t.ports.push_back({p.name, p.position_m, p.axis});
    out.objects.push_back(t);
  }
  auto portName = [&](const sim::PortRef& r) {
    return scene.objects[r.object].model->ports[r.port].name;
  };
  for (const auto& p : scene.pipes) {
    if (!p.from.valid()) continue;
    recognition::TruePipe t{p.from.object, portName(p.from), -1, ""};
    if (p.to.valid()) t.object_b = p.to.object, t.port_b = portName(p.to);
    out.pipes.push_back(t);
  }
  return out;
}

std::vector<recognition::ObservationModel> loadModels(const fs::path& dir,
                                                      const std::vector<DescriptorType>& types,
                                                      const std::string& prefix) {
  std::vector<recognition::ObservationModel> out;
  for (DescriptorType t : types)
    out.push_back(recognition::loadObservationModel(
        dir / core::str(prefix, recognition::descriptorName(t), ".json")));
  return out;
}

// The mission's scanning as the options ask (the scored mission and the calibration ones).
sim::MissionConfig missionConfig(const ClosedLoopArgs& a, std::uint64_t seed) {
  sim::MissionConfig config;
  config.seed = seed;
  config.models_dir = a.models;
  config.deskew = parseDeskew(a.deskew);
  config.noise_scale = a.scanner.noise_scale;
  config.reconstruction = reconstructionModel(a.scanner);
  config.profile_file = a.scanner.profile.string();
  return config;
}

// The isolated-view SYN matrices of `db` (the paper's P(Z|X)), made once into `dir`.
std::vector<recognition::ObservationModel> syntheticModels(const recognition::ViewDatabase& db,
                                                           const ClosedLoopArgs& a,
                                                           const std::vector<DescriptorType>& types,
                                                           const sim::ScannerProfile& profile,
                                                           const fs::path& dir,
                                                           core::Progress& progress) {
  recognition::ConfusionConfig config = recognition::confusionDefaults(db, 0.007);
  config.seed = a.common.seed;
  const std::string key =
      core::hex64(core::fnv1a(core::str(core::readFile(db.dir / "database.key"), " seed ",
                                        config.seed, " views ", config.views_per_class)));
  core::claimOutputFolder(dir, key, "confusion.key", {});
  bool done = true;
  for (DescriptorType t : types)
    done = done &&
           fs::exists(dir / core::str("observation-", recognition::descriptorName(t), ".json"));
  if (!done) {
    const sim::ObjectViewRenderer sim(a.models, sim::ViewMode::kIdeal, profile, a.common.seed);
    const SimViewRenderer renderer(sim);
    for (const auto& m : recognition::computeConfusion(db, renderer, types, config, progress))
      recognition::writeConfusion(m, dir);
  }
  return loadModels(dir, types, "observation-");
}

// The crops' observation models: P(Z|X) measured on the pipeline's own crops, from missions
// around random structures (seeds of their own, so never the structure being scored),
// recognised with the same database.
struct CropModels {
  std::vector<recognition::ObservationModel> every_view;  ///< every described crop
  std::vector<recognition::ObservationModel> banded;      ///< kept crops, per margin band
};

CropModels cropModels(const recognition::ViewDatabase& db, const ClosedLoopArgs& a,
                      const recognition::RecognizeJob& base,
                      const recognition::EstimationConfig& kept, const sim::ScannerProfile& profile,
                      const fs::path& dir, core::Progress& progress) {
  const sim::MissionSpec orbit = sim::loadMission(core::dataDir() / "scenes" / "random-orbit.yaml");
  std::vector<std::vector<recognition::Observation>> crops;
  std::string sources;
  for (int s = 1; s <= a.calibration_structures; ++s) {
    const std::uint64_t seed = 1000 * a.common.seed + static_cast<std::uint64_t>(s);
    const fs::path here = dir / core::str("structure-", seed);
    fs::create_directories(here);
    const std::string yaml = sim::randomSceneYaml(seed, {}, a.models);
    core::writeFileAtomic(here / "scene.yaml", yaml);
    const sim::Scene scene = sim::loadScene(here / "scene.yaml", a.models);
    sim::MissionConfig mission = missionConfig(a, seed);
    mission.max_scans = a.calibration_scans;
    sim::runMission(scene, orbit, profile, here / "mission", mission, progress);
    recognition::RecognizeJob job = base;
    job.scans = scanInputs(here / "mission");
    job.out = here / "recognize";
    job.png = false;
    job.poses = false;  // only the classes are counted here
    recognition::runRecognize(db, job, progress);
    // Read back as the scored mission's are, so margins and classes are the estimation's.
    for (const auto& scan : job.scans)
      crops.push_back(recognition::readObservations(job.out / (scan.stem + ".json"),
                                                    base.pipeline.descriptors));
    sources += core::str(sources.empty() ? "" : ", ", "random structure ", seed);
  }
  const std::string source =
      core::str("crops of ", a.calibration_scans, "-scan orbits around ", sources);
  CropModels out;
  for (std::size_t d = 0; d < base.pipeline.descriptors.size(); ++d) {
    const std::string name = recognition::descriptorName(base.pipeline.descriptors[d]);
    out.every_view.push_back(recognition::measureObservationModel(crops, d, {}, {}, source));
    recognition::writeObservationModel(out.every_view.back(), name,
                                       dir / core::str("observation-crops-", name, ".json"));
    out.banded.push_back(recognition::measureObservationModel(
        crops, d, kept, {kSureMargin}, source + ", the kept views per margin band"));
    recognition::writeObservationModel(out.banded.back(), name,
                                       dir / core::str("observation-crops-bands-", name, ".json"));
  }
  return out;
}

// Seconds per stage, for `pipescan bench closed-loop` (never written into data files).
class StageClock {
 public:
  explicit StageClock(StageTimes* times) : times_(times) {}
  void lap(const std::string& stage) {
    const auto now = std::chrono::steady_clock::now();
    if (times_) times_->push_back({stage, std::chrono::duration<double>(now - last_).count()});
    last_ = now;
  }

 private:
  StageTimes* times_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

recognition::ClosedLoopResult runClosedLoopStages(const ClosedLoopArgs& a, StageTimes* times) {
  core::ThreadLimit limit(a.common.threads);
  StageClock clock(times);
  const bool paper = a.setup == "paper";
  // Inputs first: a bad one stops the run before anything is written.
  const fs::path scene_file =
      a.scene.empty() ? core::dataDir() / "scenes" / "test-structure.yaml" : a.scene;
  const fs::path trajectory_file = !a.trajectory.empty() ? a.trajectory
                                   : a.scene.empty()
                                       ? core::dataDir() / "scenes" / "test-mission.yaml"
                                       : core::dataDir() / "scenes" / "random-orbit.yaml";
  const sim::Scene scene = sim::loadScene(scene_file, a.models);
  const sim::MissionSpec mission = sim::loadMission(trajectory_file);
  const std::vector<DescriptorType> types = pipelineDescriptors(a.descriptor);
  std::optional<recognition::ViewDatabase> given_db;
  if (!a.db.empty()) given_db = recognition::loadDatabase(a.db);
  std::vector<recognition::ObservationModel> given_syn;
  if (!a.confusion.empty()) given_syn = loadModels(a.confusion, types, "observation-");
  const sim::ScannerProfile profile = scannerProfile(a.scanner);
  const std::string profile_text =
      a.scanner.profile.empty() ? "" : core::readFile(a.scanner.profile);

  const std::string key = core::hex64(core::fnv1a(
      core::str(core::readFile(scene_file), "\n", core::readFile(trajectory_file), "\nseed ",
                a.common.seed, " setup ", a.setup, " descriptor ", a.descriptor, " db ",
                a.db.string(), " calibration ", a.calibration_structures, "x", a.calibration_scans,
                " scans ", a.max_scans, " noise ", a.scanner.noise_scale, " deskew ", a.deskew,
                " reconstruction ", a.scanner.reconstruction, "\nprofile ", profile_text)));
  core::claimOutputFolder(a.out, key, "closed-loop.key", {});
  auto progress = makeProgress(a.common, "closed-loop", 1);

  // 1. The database: given, or the paper's ideal views, or views cut like crops. The crops'
  // views are rendered by the scanner model (noise, refraction, threshold), as the mission's
  // crops are: against ideal views cut like crops, CVFH of the crops rose on the default
  // mission and four random structures by 1.4 to 12 points (recognition/README.md).
  // Their views are rendered at three distances (the confusion matrices' 2 to 3.5 m, ends and
  // middle): a crop's descriptor changes with range, and a mission sees its objects from 2 to
  // 4 m (against 2.75 m alone, CVFH of the crops 74.6 -> 77.7 % over eight structures).
  ViewDatabaseOptions views{a.models};
  views.mode = paper ? "ideal" : "scanner";
  views.crops = !paper;
  if (!paper) views.distances_m = {2.0, 2.75, 3.5};
  views.seed = a.common.seed;
  const recognition::ViewDatabase db =
      given_db ? *given_db
               : buildViewDatabase(views, profile,
                                   a.out / (paper ? "views" : "views-scanner-crops"), *progress);
  clock.lap("view database");
  // 2. The mission.
  sim::MissionConfig mission_config = missionConfig(a, a.common.seed);
  mission_config.max_scans = a.max_scans;
  sim::runMission(scene, mission, profile, a.out / "mission", mission_config, *progress);
  clock.lap("mission");
  // 3. The scan pipeline on every scan.
  recognition::RecognizeJob job;
  job.scans = scanInputs(a.out / "mission");
  job.out = a.out / "recognize";
  job.png = a.png;
  job.pipeline.descriptors = types;
  recognition::runRecognize(db, job, *progress);
  clock.lap("scan pipeline");
  // 4. The observation models and the estimation set-ups.
  std::vector<recognition::EstimationSetup> setups;
  if (paper) {
    auto syn = given_syn.empty()
                   ? syntheticModels(db, a, types, profile, a.out / "confusion", *progress)
                   : given_syn;
    setups.push_back(
        {"paper", "P(Z|X) from the isolated-view SYN matrix, every described view", syn, {}});
  } else {
    if (!given_syn.empty())
      setups.push_back({"SYN model",
                        "P(Z|X) from the isolated-view SYN matrix (--confusion), "
                        "every described view",
                        given_syn,
                        {}});
    recognition::EstimationConfig robust;
    robust.min_group_observations = 2;
    robust.min_group_share = 0.4;
    recognition::EstimationConfig reject = robust;
    reject.reject = true;
    const CropModels crops =
        cropModels(db, a, job, reject, profile, a.out / "calibration", *progress);
    setups.push_back({"crop model",
                      "P(Z|X) measured on crops of other structures, every "
                      "described view",
                      crops.every_view,
                      {}});
    setups.push_back({"crop model + robust semantic",
                      "as 'crop model', a Table 4 group restricting a track only once seen "
                      "twice and in 40 % of its observations",
                      crops.every_view, robust});
    setups.push_back({"rejection",
                      "as 'crop model + robust semantic', views with too few points or no "
                      "margin between the best two classes left out (§5.4.4); a track with "
                      "none kept yet gives the descriptor's class",
                      crops.every_view, reject});
    setups.push_back({"improved",
                      core::str("as 'rejection', P(Z|X) measured on the crops' kept views per "
                                "band of the margin (under ",
                                kSureMargin, " and from it)"),
                      crops.banded, reject});
  }
  clock.lap(paper ? "SYN confusion" : "calibration (P(Z|X) from crops)");
  progress->finish();
  // 5. Tracking, estimation, scoring, report.
  recognition::ClosedLoopJob loop;
  loop.scans = core::readMissionScans(a.out / "mission");
  loop.recognize_dir = job.out;
  loop.descriptors = types;
  loop.classes = db.config.classes;
  loop.association = *recognition::parseAssociation(a.association);
  loop.setups = setups;
  loop.out = a.out;
  loop.title = core::str("Closed loop: ", scene_file.filename().string(), " with ",
                         trajectory_file.filename().string(), ", seed ", a.common.seed);
  loop.notes = {core::str(
      "Database: ", paper ? "ideal views (the paper's set-up)" : "scanner views cut like crops",
      ", ", db.views.size(), " views. Made by `pipescan closed-loop`.")};
  const std::string db_mode =
      nlohmann::json::parse(db.renderer).value("mode", std::string("unknown"));
  loop.settings = {
      {"scene", scene.name.empty() ? scene_file.stem().string() : scene.name},
      {"scene_file", scene_file.filename().string()},
      {"scene_fnv1a", core::hex64(core::fnv1a(core::readFile(scene_file)))},
      {"objects", std::to_string(scene.objects.size())},
      {"trajectory", trajectory_file.filename().string()},
      {"seed", std::to_string(a.common.seed)},
      {"setup", a.setup},
      {"descriptor", a.descriptor},
      {"association", a.association},
      {"noise_scale", core::str(a.scanner.noise_scale)},
      {"deskew", a.deskew},
      {"reconstruction", a.scanner.reconstruction},
      {"profile", a.scanner.profile.empty() ? "built-in" : a.scanner.profile.filename().string()},
      {"database",
       core::str(db_mode, db.config.crop_views ? "-crops" : "", "-level", db.config.level)},
      {"database_views", std::to_string(db.views.size())},
      {"scans_limit", a.max_scans < 0 ? "all" : std::to_string(a.max_scans)}};
  // Issue 17: poses per track and the structure rebuilt, scored against the scene.
  loop.models = recognition::buildModelClouds(db);
  loop.environment.name =
      core::str("twin-of-", scene.name.empty() ? scene_file.stem().string() : scene.name);
  loop.environment.tank_size_m = scene.tank.size_m;
  loop.environment.walls = scene.tank.walls;
  loop.environment.refractive_index = scene.water.refractive_index;
  loop.environment.attenuation_per_m = scene.water.attenuation_per_m;
  loop.truth = trueStructure(scene);
  const fs::path models_dir = a.models;
  loop.check_scene = [models_dir](const fs::path& file) -> std::string {
    try {
      (void)sim::loadScene(file, models_dir);
      return "";
    } catch (const core::InputError& e) {
      // Named by its file name: metrics.json must not depend on where the folder is.
      std::string why = e.what();
      const std::string path = file.string();
      for (auto at = why.find(path); at != std::string::npos; at = why.find(path))
        why.replace(at, path.size(), file.filename().string());
      return why;
    }
  };
  const auto r = recognition::runClosedLoop(loop);
  if (!a.twin.empty()) {
    fs::path from = a.out / core::str("twin-", recognition::descriptorName(types.front()), ".yaml");
    core::writeFileAtomic(a.twin, core::readFile(from));
  }
  clock.lap("tracking, estimation, report");
  return r;
}

void runClosedLoopCommand(const ClosedLoopArgs& a) {
  const auto r = runClosedLoopStages(a, nullptr);
  if (a.common.quiet) return;
  const auto types = pipelineDescriptors(a.descriptor);
  if (!a.common.quiet)
    std::printf("wrote %s: %d scans, %d observations, %d false detections\n",
                a.out.string().c_str(), r.scans, r.observations, r.false_detections);
  const char* names[] = {"ijcbb", "icnn", "truth"};
  for (std::size_t t = 0; t < r.tracking_scores.size(); ++t)
    std::printf(
        "  tracking %-5s  pairings correct %6.2f %% (%d made, %d possible), purity %.3f, "
        "fragmentation %.2f\n",
        names[t], 100 * r.tracking_scores[t].pairing_precision, r.tracking_scores[t].pairings,
        r.tracking_scores[t].pairings_possible, r.tracking_scores[t].purity,
        r.tracking_scores[t].fragmentation);
  for (std::size_t d = 0; d < r.twins.size(); ++d)
    if (r.twin_scores[d]) {
      const auto& t = *r.twin_scores[d];
      std::printf(
          "  rebuilt %-8s objects %d (true %d), F1 %.3f, median error %.1f mm / %.2f deg "
          "(%d objects seen >= 5 times), pipe connections F1 %.3f (%d right of %d, %d true), "
          "scene %s\n",
          recognition::descriptorTitle(types[d]), t.twin_objects, t.true_objects, t.f1,
          1000 * t.all.median_position_m, t.all.median_angle_rad * 180 / M_PI, t.all.objects,
          t.connection_f1, t.connections_right, t.twin_connections, t.true_connections,
          r.twin_check[d].empty() ? "valid" : r.twin_check[d].c_str());
    }
  for (std::size_t s = 0; s < r.scores.size(); ++s)
    for (std::size_t d = 0; d < types.size(); ++d) {
      const auto& m = r.scores[s][d];
      std::printf(
          "  %-28s %-8s average recognition: descriptor %5.1f %%, Bayesian %5.1f %%, "
          "semantic %5.1f %%\n",
          r.setups[s].c_str(), recognition::descriptorTitle(types[d]),
          m.descriptor.mean_recall_percent, m.bayesian.mean_recall_percent,
          m.semantic.mean_recall_percent);
    }
}

}  // namespace

StageTimes timeDefaultClosedLoop(const std::filesystem::path& out, int threads) {
  ClosedLoopArgs a;
  a.out = out;
  a.common.threads = threads;
  a.common.quiet = true;
  StageTimes times;
  runClosedLoopStages(a, &times);
  return times;
}

void registerClosedLoopCommand(CLI::App& app) {
  auto a = std::make_shared<ClosedLoopArgs>();
  auto* cmd = app.add_subcommand("closed-loop", commandDescription("closed-loop"));
  cmd->add_option("SCENE", a->scene,
                  "Scene YAML (default: the test structure and the test mission)")
      ->check(inputFile());
  cmd->add_option("--trajectory", a->trajectory,
                  "Mission YAML (default with a SCENE: scenes/random-orbit.yaml, an orbit "
                  "around the tank's axis, where random structures stand)")
      ->check(inputFile());
  cmd->add_option("--out", a->out, "Output folder (a killed run resumes into it)")
      ->required()
      ->check(outputFolder());
  cmd->add_option("--db", a->db, "View database (default: built into the output folder)")
      ->check(inputFolder());
  cmd->add_option("--confusion", a->confusion,
                  "Folder with `pipescan confusion`'s observation-<d>.json (the SYN P(Z|X)); "
                  "default with --setup paper: computed into the output folder")
      ->check(inputFolder());
  cmd->add_option("--descriptor", a->descriptor, "cvfh, ourcvfh or all")
      ->check(CLI::IsMember({"cvfh", "ourcvfh", "all"}))
      ->capture_default_str();
  cmd->add_option("--association", a->association,
                  "What feeds the estimation: ijcbb, icnn (dead reckoning) or truth (labels)")
      ->check(CLI::IsMember({"ijcbb", "icnn", "truth"}))
      ->capture_default_str();
  cmd->add_option(
         "--setup", a->setup,
         "paper: ideal database and the SYN P(Z|X); improved: scanner views cut like crops, "
         "P(Z|X) measured on crops of random structures, unrecognisable views left out")
      ->check(CLI::IsMember({"paper", "improved"}))
      ->capture_default_str();
  cmd->add_option("--calibration-structures", a->calibration_structures,
                  "improved: random structures whose crops give P(Z|X)")
      ->check(CLI::Range(1, 20))
      ->capture_default_str();
  cmd->add_option("--calibration-scans", a->calibration_scans,
                  "improved: scans of the orbit around each")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--scans", a->max_scans, "Only the mission's first N scans (default: all)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--models", a->models, "Model catalog folder")
      ->check(inputFolder())
      ->capture_default_str();
  addScannerOptions(cmd, a->scanner);
  addDeskewOption(cmd, a->deskew);
  cmd->add_flag("--png", a->png, "Also a picture per scan like the paper's Figure 6");
  cmd->add_option("--twin", a->twin,
                  "Also write the rebuilt structure (first descriptor's) to this scene YAML "
                  "(always in the output folder as twin-<descriptor>.yaml)")
      ->check(outputFile());
  addSeedOption(cmd, a->common);
  addThreadsOption(cmd, a->common);
  addQuietOption(cmd, a->common);
  cmd->callback([a] { runClosedLoopCommand(*a); });
}

}  // namespace pipescan::tools
