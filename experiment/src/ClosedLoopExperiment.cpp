#include "pipescan/experiment/ClosedLoopExperiment.hpp"

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>
#include <optional>

#include "ClosedLoopReport.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/core/JsonFile.hpp"
#include "pipescan/core/OutputFolder.hpp"
#include "pipescan/core/Parallel.hpp"
#include "pipescan/experiment/Calibration.hpp"
#include "pipescan/experiment/ScanInputs.hpp"
#include "pipescan/experiment/SimViewRenderer.hpp"
#include "pipescan/experiment/TrueStructure.hpp"
#include "pipescan/recognition/pose/ModelCloud.hpp"

namespace pipescan::experiment {

namespace fs = std::filesystem;
using recognition::DescriptorType;

namespace {

// The classifiers in an output folder's key: known by their names and, when they have one,
// their fingerprints (none: the key as before).
std::string classifiersKey(const ClosedLoopExperiment& e) {
  if (e.classifiers.empty()) return {};
  std::string key =
      " classifiers " + nlohmann::json(recognition::classifierNames(e.classifiers)).dump();
  if (const auto f = recognition::classifierFingerprints(e.classifiers); !f.empty())
    key += " fingerprints " + nlohmann::json(f).dump();
  return key;
}

// Seconds per stage (never written into data files).
class StageClock {
 public:
  explicit StageClock(StageTimes* times) : times_(times) {}
  /// The time since the last lap; `part_s` of it, timed inside, as a stage of its own.
  void lap(const std::string& stage, const std::string& part = "", double part_s = 0) {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    if (times_ && !part.empty()) times_->push_back({part, part_s});
    if (times_) times_->push_back({stage, s - part_s});
    last_ = now;
  }

 private:
  StageTimes* times_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

// What the experiment reads, all of it before anything is written: a bad input stops the run
// with nothing half-made.
struct Inputs {
  fs::path scene_file, trajectory_file;  // empty with --mission when not known
  fs::path mission_dir;                  // the mission to run: given, or simulated into out
  bool ground_truth = true;              // the mission's sidecars hold the truth
  sim::Scene scene;
  sim::MissionSpec mission;
  std::vector<DescriptorType> types;
  std::optional<recognition::ViewDatabase> given_db;
  std::vector<recognition::ObservationModel> given_syn;
  sim::ScannerProfile profile;
};

// A file a simulated mission's manifest names, when it still holds the bytes it was run with.
fs::path unchangedInput(const nlohmann::json& inputs, const char* key, const char* hash_key) {
  const fs::path file = inputs.value(key, std::string());
  std::error_code ec;
  if (file.empty() || !fs::is_regular_file(file, ec) || !inputs.contains(hash_key)) return {};
  const std::uint64_t recorded = inputs.at(hash_key).get<std::uint64_t>();
  const std::string text = core::readFile(file);
  const bool same = std::string(key) == "trajectory"
                        ? core::fnv1a(sim::loadMission(file).text) == recorded
                        : core::fnv1a(text) == recorded;
  return same ? file : fs::path();
}

// --mission: the folder's scans, and what is known of how it was made.
void readGivenMission(const ClosedLoopExperiment& e, Inputs& in) {
  in.mission_dir = e.mission;
  (void)scanInputs(e.mission);  // a folder that is no mission, or lists no scans: refused here
  const nlohmann::json manifest = core::readJsonFile(e.mission / "manifest.json");
  in.ground_truth = manifest.value("ground_truth", true);
  const nlohmann::json inputs = manifest.value("inputs", nlohmann::json::object());
  in.scene_file = !e.scene.empty()  ? e.scene
                  : in.ground_truth ? unchangedInput(inputs, "scene", "scene_fnv1a")
                                    : fs::path();
  in.trajectory_file = !e.trajectory.empty() ? e.trajectory
                       : in.ground_truth ? unchangedInput(inputs, "trajectory", "trajectory_fnv1a")
                                         : fs::path();
  if (!in.ground_truth && e.association == "truth")
    throw core::InputError("association: 'truth' needs ground truth, which this mission has not",
                           (e.mission / "manifest.json").string());
}

Inputs readInputs(const ClosedLoopExperiment& e) {
  Inputs in;
  if (e.mission.empty()) {
    std::tie(in.scene_file, in.trajectory_file) = sceneFiles(e);
    in.mission_dir = e.out / "mission";
  } else {
    readGivenMission(e, in);
  }
  if (!in.scene_file.empty()) in.scene = sim::loadScene(in.scene_file, e.models);
  if (!e.water.empty()) in.scene.water = sim::loadWater(e.water);
  if (!in.trajectory_file.empty()) in.mission = sim::loadMission(in.trajectory_file);
  in.types = pipelineDescriptors(e.descriptor);
  if (!e.db.empty()) in.given_db = recognition::loadDatabase(e.db);
  if (!e.confusion.empty())
    in.given_syn = loadObservationModels(e.confusion, in.types, "observation-");
  in.profile = sim::loadProfileOrBuiltin(e.scanner.profile);
  return in;
}

// The output folder's key: every setting that changes a byte of the outputs.
std::string experimentKey(const ClosedLoopExperiment& e, const Inputs& in) {
  const std::string profile_text =
      e.scanner.profile.empty() ? "" : core::readFile(e.scanner.profile);
  auto text = [](const fs::path& f) { return f.empty() ? std::string() : core::readFile(f); };
  return core::hex64(core::fnv1a(core::str(
      text(in.scene_file), "\n", text(in.trajectory_file), "\nmission ",
      e.mission.empty() ? std::string() : text(e.mission / "manifest.json"), "\nseed ", e.seed,
      " setup ", e.setup, " descriptor ", e.descriptor, " db ", e.db.string(), " calibration ",
      e.improved.calibration_structures, "x", e.improved.calibration_scans, " scans ", e.max_scans,
      " noise ", e.scanner.noise_scale, " deskew ", e.scanner.deskew, " reconstruction ",
      e.scanner.reconstruction, " calibration seed ", e.improved.calibration_seed,
      " calibration folder ", e.calibration.string(), classifiersKey(e), "\nprofile ", profile_text,
      "\nwater ", e.water.empty() ? std::string() : core::readFile(e.water))));
}

// The database: given, or the paper's ideal views, or scanner views cut like crops.
recognition::ViewDatabase viewDatabase(const ClosedLoopExperiment& e, const Inputs& in,
                                       core::Progress& progress) {
  if (in.given_db) return *in.given_db;
  const bool paper = e.setup == "paper";
  ViewDatabaseOptions views{e.models};
  views.mode = paper ? "ideal" : "scanner";
  views.crops = !paper;
  views.distances_m = paper ? e.paper.view_distances_m : e.improved.view_distances_m;
  views.seed = e.seed;
  views.types = in.types;  // only the descriptors matched (VFH and ESF are not)
  return buildViewDatabase(views, in.profile, e.out / (paper ? "views" : "views-scanner-crops"),
                           progress);
}

// The paper's estimation (§4.3 with the SYN P(Z|X) of Table 3).
std::vector<EstimationSetup> paperSetups(const ClosedLoopExperiment& e, const Inputs& in,
                                         const recognition::ViewDatabase& db,
                                         core::Progress& progress) {
  auto syn = in.given_syn.empty()
                 ? syntheticModels(db, e, in.types, in.profile, e.out / "confusion", progress)
                 : in.given_syn;
  return {{"paper", "P(Z|X) from the isolated-view SYN matrix, every described view", syn, {}}};
}

// Ours, a step at a time so that each shows in the report on its own.
std::vector<EstimationSetup> improvedSetups(const ClosedLoopExperiment& e, const Inputs& in,
                                            const recognition::ViewDatabase& db,
                                            const recognition::RecognizeJob& job,
                                            core::Progress& progress) {
  std::vector<EstimationSetup> setups;
  if (!in.given_syn.empty())
    setups.push_back({"SYN model",
                      "P(Z|X) from the isolated-view SYN matrix (--confusion), "
                      "every described view",
                      in.given_syn,
                      {}});
  const recognition::EstimationConfig reject = keptViews(e.improved);
  recognition::EstimationConfig robust = reject;
  robust.reject = false;
  const std::string scored = in.scene_file.empty() ? std::string() : structureHash(in.scene);
  const CropModels crops =
      e.calibration.empty()
          ? cropModels(db, e, job, reject, in.profile, e.out / "calibration", scored, progress)
          : loadCalibration(e.calibration, db,
                            pipelineSlots(in.types, recognition::classifierNames(e.classifiers)),
                            scored);
  setups.push_back({"crop model",
                    "P(Z|X) measured on crops of other structures, every "
                    "described view",
                    crops.every_view,
                    {}});
  setups.push_back(
      {"crop model + robust semantic",
       core::str("as 'crop model', a Table 4 group restricting a track only once "
                 "seen ",
                 e.improved.min_group_observations == 2
                     ? std::string("twice")
                     : core::str(e.improved.min_group_observations, " times"),
                 " and in ", 100 * e.improved.min_group_share, " % of its observations"),
       crops.every_view, robust});
  setups.push_back({"rejection",
                    "as 'crop model + robust semantic', views with too few points or no "
                    "margin between the best two classes left out (§5.4.4); a track with "
                    "none kept yet gives the descriptor's class",
                    crops.every_view, reject});
  setups.push_back({"improved",
                    core::str("as 'rejection', P(Z|X) measured on the crops' kept views per "
                              "band of the margin (under ",
                              e.improved.sure_margin, " and from it)"),
                    crops.banded, reject});
  return setups;
}

// The navigation model's noise as the SLAM's odometry factors read it.
recognition::NavigationNoise navigationNoise(const sim::NavigationConfig& n) {
  recognition::NavigationNoise out;
  out.rate_hz = n.rate_hz;
  out.dvl_noise_mps = n.dvl_noise_mps;
  out.dvl_bias_mps = n.dvl_bias_mps.norm();
  out.heading_noise_rad = n.heading_noise_rad;
  out.attitude_noise_rad = n.attitude_noise_rad;
  out.depth_noise_m = n.depth_noise_m;
  out.jump_sigma_m = n.jump_sigma_m;
  out.jump_rate_per_s = std::max(n.jump_rate_per_s, n.jump_rate_near_wall_per_s);
  return out;
}

}  // namespace

void validateExperiment(const ClosedLoopExperiment& e) {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw core::InputError(what);
  };
  need(!e.out.empty(), "out: an output folder is needed");
  need(e.setup == "paper" || e.setup == "improved",
       core::str("setup: '", core::printable(e.setup), "' is not paper or improved"));
  if (const std::string problem = descriptorListProblem(e.descriptor, true); !problem.empty())
    need(false, "descriptor: " + problem);
  need(recognition::parseAssociation(e.association).has_value(),
       core::str("association: '", core::printable(e.association),
                 "' is not ijcbb, icnn, truth or slam"));
  (void)sim::parseDeskew(e.scanner.deskew);
  (void)sim::parseReconstruction(e.scanner.reconstruction);
  need(e.scanner.noise_scale >= 0 && e.scanner.noise_scale <= 1e6,
       core::str("noise_scale must be 0 to 1e6 (got ", e.scanner.noise_scale, ")"));
  const auto& c = e.improved;
  need(c.calibration_structures >= 1 && c.calibration_structures <= 20,
       core::str("calibration_structures must be 1 to 20 (got ", c.calibration_structures, ")"));
  need(c.calibration_scans >= 1 && c.calibration_scans <= 1000,
       core::str("calibration_scans must be 1 to 1000 (got ", c.calibration_scans, ")"));
  need(e.max_scans == -1 || (e.max_scans >= 1 && e.max_scans <= 1000000),
       core::str("scans must be 1 to 1000000, or -1 for all (got ", e.max_scans, ")"));
  need(e.threads >= 0, core::str("threads must be 0 or more (got ", e.threads, ")"));
  need(e.calibration.empty() || e.setup == "improved",
       "calibration: only the improved set-up uses a calibration folder");
  std::vector<std::string> names;
  for (const auto& c : e.classifiers) {
    const std::string problem = recognition::classifierNameProblem(c.name);
    need(problem.empty(), "classifiers: " + problem);
    need(std::find(names.begin(), names.end(), c.name) == names.end(),
         core::str("classifiers: two are named '", c.name, "'"));
    need(static_cast<bool>(c.classify), core::str("classifiers: '", c.name, "' has no function"));
    names.push_back(c.name);
  }
  need(e.classifiers.empty() || (e.setup == "improved" && e.confusion.empty()),
       "classifiers: only the improved set-up without --confusion calibrates them (the paper's "
       "SYN matrices are the descriptors' own)");
}

recognition::EstimationConfig keptViews(const ImprovedSetup& improved) {
  recognition::EstimationConfig kept;
  kept.min_group_observations = improved.min_group_observations;
  kept.min_group_share = improved.min_group_share;
  kept.reject = true;
  return kept;
}

void runCalibration(const ClosedLoopExperiment& e, core::Progress& progress) {
  validateExperiment(e);
  core::ThreadLimit limit(e.threads);
  Inputs in;
  in.types = pipelineDescriptors(e.descriptor);
  if (!e.db.empty()) in.given_db = recognition::loadDatabase(e.db);
  in.profile = sim::loadProfileOrBuiltin(e.scanner.profile);
  if (!e.water.empty()) (void)sim::loadWater(e.water);  // refused before anything is written
  const std::string profile_text =
      e.scanner.profile.empty() ? "" : core::readFile(e.scanner.profile);
  core::claimOutputFolder(
      e.out,
      core::hex64(core::fnv1a(
          core::str("calibrate seed ", e.seed, " ", e.improved.calibration_seed, " descriptor ",
                    e.descriptor, " db ", e.db.string(), " ", e.improved.calibration_structures,
                    "x", e.improved.calibration_scans, " noise ", e.scanner.noise_scale, " deskew ",
                    e.scanner.deskew, " reconstruction ", e.scanner.reconstruction,
                    classifiersKey(e), "\nprofile ", profile_text, "\nwater ",
                    e.water.empty() ? std::string() : core::readFile(e.water)))),
      "calibrate.key", {});
  const recognition::ViewDatabase db = viewDatabase(e, in, progress);
  recognition::RecognizeJob base;
  base.pipeline.descriptors = in.types;
  base.pipeline.classifiers = e.classifiers;
  (void)cropModels(db, e, base, keptViews(e.improved), in.profile, e.out, "", progress);
  progress.finish();
}

std::pair<fs::path, fs::path> sceneFiles(const ClosedLoopExperiment& e) {
  const fs::path scenes = core::dataDir() / "scenes";
  const fs::path scene = e.scene.empty() ? scenes / "test-structure.yaml" : e.scene;
  const fs::path trajectory = !e.trajectory.empty() ? e.trajectory
                              : e.scene.empty()     ? scenes / "test-mission.yaml"
                                                    : scenes / "random-orbit.yaml";
  return {scene, trajectory};
}

ClosedLoopResult runClosedLoopExperiment(const ClosedLoopExperiment& e, core::Progress& progress,
                                         StageTimes* times) {
  validateExperiment(e);
  core::ThreadLimit limit(e.threads);
  StageClock clock(times);
  const Inputs in = readInputs(e);
  if (e.setup == "improved" && e.calibration.empty() && !in.scene_file.empty())
    refuseCalibrationOfScored(e, structureHash(in.scene));
  core::claimOutputFolder(e.out, experimentKey(e, in), "closed-loop.key", {});

  const recognition::ViewDatabase db = viewDatabase(e, in, progress);
  clock.lap("view database");
  if (e.mission.empty()) {
    sim::MissionConfig mission_config = missionConfig(e, e.seed);
    mission_config.max_scans = e.max_scans;
    sim::runMission(in.scene, in.mission, in.profile, in.mission_dir, mission_config, progress);
    clock.lap("mission");
  }
  recognition::RecognizeJob job;
  job.scans = scanInputs(in.mission_dir);
  if (!e.mission.empty() && e.max_scans >= 0 &&
      job.scans.size() > static_cast<std::size_t>(e.max_scans))
    job.scans.resize(static_cast<std::size_t>(e.max_scans));
  job.out = e.out / "recognize";
  job.png = e.png;
  job.pipeline.descriptors = in.types;
  job.pipeline.classifiers = e.classifiers;
  recognition::runRecognize(db, job, progress);
  clock.lap("scan pipeline");
  const bool paper = e.setup == "paper";
  ClosedLoopJob loop = closedLoopJob(e, in.scene, in.scene_file, in.trajectory_file, db);
  loop.scans.resize(job.scans.size());
  loop.ground_truth = in.ground_truth;
  if (in.scene_file.empty() || !in.ground_truth) loop.truth.reset();
  loop.slam.navigation = navigationNoise(in.mission.navigation);
  loop.setups = paper ? paperSetups(e, in, db, progress) : improvedSetups(e, in, db, job, progress);
  clock.lap(paper ? "SYN confusion" : "calibration (P(Z|X) from crops)");
  progress.finish();
  loop.recognize_dir = job.out;
  const auto result = runClosedLoop(loop);
  if (!e.twin.empty()) {
    const fs::path from =
        e.out / core::str("twin-", recognition::descriptorName(in.types.front()), ".yaml");
    core::writeFileAtomic(e.twin, core::readFile(from));
  }
  clock.lap("tracking, estimation, report", "object SLAM (pose graph)", result.slam_seconds);
  return result;
}

}  // namespace pipescan::experiment
