#include "pipescan/experiment/Calibration.hpp"

#include <nlohmann/json.hpp>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/core/JsonFile.hpp"
#include "pipescan/core/OutputFolder.hpp"
#include "pipescan/experiment/ScanInputs.hpp"
#include "pipescan/experiment/SimViewRenderer.hpp"
#include "pipescan/experiment/TrueStructure.hpp"
#include "pipescan/recognition/confusion/Confusion.hpp"
#include "pipescan/sim/scene/RandomScene.hpp"

namespace pipescan::experiment {

namespace fs = std::filesystem;
using recognition::DescriptorType;

std::vector<recognition::ObservationModel> loadObservationModels(
    const fs::path& dir, const std::vector<std::string>& names, const std::string& prefix) {
  std::vector<recognition::ObservationModel> out;
  for (const std::string& name : names)
    out.push_back(recognition::loadObservationModel(dir / core::str(prefix, name, ".json")));
  return out;
}

std::vector<recognition::ObservationModel> loadObservationModels(
    const fs::path& dir, const std::vector<DescriptorType>& types, const std::string& prefix) {
  return loadObservationModels(dir, pipelineSlots(types, {}), prefix);
}

std::vector<std::string> pipelineSlots(const std::vector<DescriptorType>& types,
                                       const std::vector<std::string>& classifiers) {
  std::vector<std::string> names;
  for (DescriptorType t : types) names.push_back(recognition::descriptorName(t));
  names.insert(names.end(), classifiers.begin(), classifiers.end());
  return names;
}

sim::MissionConfig missionConfig(const ClosedLoopExperiment& e, std::uint64_t seed) {
  sim::MissionConfig config;
  config.seed = seed;
  config.models_dir = e.models;
  config.deskew = sim::parseDeskew(e.scanner.deskew);
  config.noise_scale = e.scanner.noise_scale;
  config.reconstruction = sim::parseReconstruction(e.scanner.reconstruction);
  config.profile_file = e.scanner.profile.string();
  return config;
}

std::vector<recognition::ObservationModel> syntheticModels(const recognition::ViewDatabase& db,
                                                           const ClosedLoopExperiment& e,
                                                           const std::vector<DescriptorType>& types,
                                                           const sim::ScannerProfile& profile,
                                                           const fs::path& dir,
                                                           core::Progress& progress) {
  recognition::ConfusionConfig config =
      recognition::confusionDefaults(db, e.paper.confusion_resolution_m);
  config.seed = e.seed;
  const std::string key =
      core::hex64(core::fnv1a(core::str(core::readFile(db.dir / "database.key"), " seed ",
                                        config.seed, " views ", config.views_per_class)));
  core::claimOutputFolder(dir, key, "confusion.key", {});
  bool done = true;
  for (DescriptorType t : types)
    done = done &&
           fs::exists(dir / core::str("observation-", recognition::descriptorName(t), ".json"));
  if (!done) {
    const sim::ObjectViewRenderer sim(e.models, sim::ViewMode::kIdeal, profile, e.seed);
    const SimViewRenderer renderer(sim);
    for (const auto& m : recognition::computeConfusion(db, renderer, types, config, progress))
      recognition::writeConfusion(m, dir);
  }
  return loadObservationModels(dir, types, "observation-");
}

namespace {

// A calibration measured on the structure it then scores would grade the stack on its own
// training data.
void refuseScoredStructure(const std::string& hash, const std::string& scored_hash,
                           const std::string& what, const fs::path& dir) {
  if (!scored_hash.empty() && hash == scored_hash)
    throw core::InputError(
        core::str("calibration: ", what, " is the structure being scored (structure hash ", hash,
                  "); calibrate on other structures"),
        dir.string());
}

// The calibration structures' seeds: 1000 * the calibration seed (the run's when 0) + 1, + 2...
std::vector<std::uint64_t> calibrationSeeds(const ClosedLoopExperiment& e) {
  const std::uint64_t base = e.improved.calibration_seed ? e.improved.calibration_seed : e.seed;
  std::vector<std::uint64_t> seeds;
  for (int s = 1; s <= e.improved.calibration_structures; ++s)
    seeds.push_back(1000 * base + static_cast<std::uint64_t>(s));
  return seeds;
}

std::string databaseKey(const recognition::ViewDatabase& db) {
  return core::hex64(core::fnv1a(core::readFile(db.dir / "database.key")));
}

// One calibration structure: a random scene, a short orbit around it, every scan recognised;
// the crops' observations as the estimation reads them back.
std::vector<std::vector<recognition::Observation>> calibrationCrops(
    const recognition::ViewDatabase& db, const ClosedLoopExperiment& e,
    const recognition::RecognizeJob& base, const sim::ScannerProfile& profile,
    const sim::MissionSpec& orbit, std::uint64_t seed, const fs::path& here,
    const std::string& scored_hash, std::string& structure_hash, core::Progress& progress) {
  fs::create_directories(here);
  core::writeFileAtomic(here / "scene.yaml", sim::randomSceneYaml(seed, {}, e.models));
  sim::Scene scene = sim::loadScene(here / "scene.yaml", e.models);
  if (!e.water.empty()) scene.water = sim::loadWater(e.water);
  structure_hash = structureHash(scene);
  refuseScoredStructure(structure_hash, scored_hash, core::str("random structure ", seed), here);
  sim::MissionConfig mission = missionConfig(e, seed);
  mission.max_scans = e.improved.calibration_scans;
  sim::runMission(scene, orbit, profile, here / "mission", mission, progress);
  recognition::RecognizeJob job = base;
  job.scans = scanInputs(here / "mission");
  job.out = here / "recognize";
  job.png = false;
  job.poses = false;  // only the classes are counted here
  recognition::runRecognize(db, job, progress);
  std::vector<std::vector<recognition::Observation>> crops;
  for (const auto& scan : job.scans)
    crops.push_back(
        readObservations(job.out / (scan.stem + ".json"),
                         pipelineSlots(base.pipeline.descriptors,
                                       recognition::classifierNames(base.pipeline.classifiers))));
  return crops;
}

}  // namespace

CropModels cropModels(const recognition::ViewDatabase& db, const ClosedLoopExperiment& e,
                      const recognition::RecognizeJob& base,
                      const recognition::EstimationConfig& kept, const sim::ScannerProfile& profile,
                      const fs::path& dir, const std::string& scored_hash,
                      core::Progress& progress) {
  const sim::MissionSpec orbit = sim::loadMission(core::dataDir() / "scenes" / "random-orbit.yaml");
  std::vector<std::vector<recognition::Observation>> crops;
  std::string sources;
  nlohmann::json structures = nlohmann::json::array();
  for (std::uint64_t seed : calibrationSeeds(e)) {
    std::string hash;
    for (auto& scan :
         calibrationCrops(db, e, base, profile, orbit, seed, dir / core::str("structure-", seed),
                          scored_hash, hash, progress))
      crops.push_back(std::move(scan));
    structures.push_back({{"seed", seed}, {"structure_hash", hash}});
    sources += core::str(sources.empty() ? "" : ", ", "random structure ", seed);
  }
  const std::string source =
      core::str("crops of ", e.improved.calibration_scans, "-scan orbits around ", sources);
  CropModels out;
  const std::vector<std::string> slots = pipelineSlots(
      base.pipeline.descriptors, recognition::classifierNames(base.pipeline.classifiers));
  for (std::size_t d = 0; d < slots.size(); ++d) {
    const std::string& name = slots[d];
    out.every_view.push_back(recognition::measureObservationModel(crops, d, {}, {}, source));
    recognition::writeObservationModel(out.every_view.back(), name,
                                       dir / core::str("observation-crops-", name, ".json"));
    out.banded.push_back(recognition::measureObservationModel(
        crops, d, kept, {e.improved.sure_margin}, source + ", the kept views per margin band"));
    recognition::writeObservationModel(out.banded.back(), name,
                                       dir / core::str("observation-crops-bands-", name, ".json"));
  }
  nlohmann::json manifest = {{"database_key", databaseKey(db)},
                             {"structures", structures},
                             {"scans_per_structure", e.improved.calibration_scans},
                             {"sure_margin", e.improved.sure_margin}};
  core::writeFileAtomic(dir / "calibration.json", manifest.dump(1) + "\n");
  return out;
}

void refuseCalibrationOfScored(const ClosedLoopExperiment& e, const std::string& scored_hash) {
  sim::ModelLibrary library(e.models);
  for (std::uint64_t seed : calibrationSeeds(e)) {
    const sim::Scene scene =
        sim::parseScene(sim::randomSceneYaml(seed, {}, e.models), "calibration.yaml", library);
    refuseScoredStructure(structureHash(scene), scored_hash, core::str("random structure ", seed),
                          e.out);
  }
}

CropModels loadCalibration(const fs::path& dir, const recognition::ViewDatabase& db,
                           const std::vector<std::string>& slots, const std::string& scored_hash) {
  const fs::path file = dir / "calibration.json";
  const nlohmann::json j = core::readJsonFile(file);
  try {
    if (j.at("database_key").get<std::string>() != databaseKey(db))
      throw core::InputError(
          core::str("database_key: measured with another view database than ", db.dir.string()),
          file.string());
    for (const auto& s : j.at("structures"))
      refuseScoredStructure(s.at("structure_hash").get<std::string>(), scored_hash,
                            core::str("random structure ", s.at("seed").get<std::uint64_t>()), dir);
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(core::str("key missing or of the wrong type: ", e.what()),
                           file.string());
  }
  return {loadObservationModels(dir, slots, "observation-crops-"),
          loadObservationModels(dir, slots, "observation-crops-bands-")};
}

}  // namespace pipescan::experiment
