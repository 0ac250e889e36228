#include "pipescan/experiment/CropDataset.hpp"

#include <charconv>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "DatasetConditions.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/core/OutputFolder.hpp"
#include "pipescan/core/Parallel.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/core/Rpy.hpp"
#include "pipescan/recognition/scan/RecognizeJob.hpp"
#include "pipescan/sim/mission/Mission.hpp"

namespace pipescan::experiment {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// One crop's row: what it is and what it was seen in.
struct CropRow {
  int scan = 0, crop = 0, class_id = 0, instance = -1;
  double purity = 0, completeness = 0, range_m = 0;
  std::size_t points = 0;
  std::vector<float> input;
  std::vector<std::uint8_t> labels;  ///< per input point: its surface's core::Label
  /// The matched object's true pose (T_scanner_object), when the crop has a class.
  Eigen::Isometry3d T_scanner_object = Eigen::Isometry3d::Identity();
};

// The crops of one scan the pipeline described, each labelled by the object it was matched to
// (class 0: a false detection, or a crop mostly of something else).
std::vector<CropRow> scanCrops(const core::MissionScan& scan, const CropDatasetConfig& config) {
  const core::LabelledCloud cloud = core::readPcd(scan.cloud);
  const core::ScanSidecar truth = core::readScanSidecar(scan.sidecar);
  const recognition::Points points = recognition::cloudPoints(cloud);
  if (points.empty()) return {};  // nothing came back (turbid water, the structure out of view)
  recognition::PipelineConfig pipeline;
  pipeline.descriptors.clear();  // only the front end's crops; the database is not asked
  const recognition::ViewDatabase no_views;  // its preprocessing decides what is describable
  const recognition::ScanRecognition r =
      recognition::recognizeScan(points, no_views, pipeline, scan.cloud.string());
  const recognition::ScanEvaluation e = recognition::evaluateScan(cloud, truth.objects_in_view, r);
  std::vector<CropRow> rows;
  for (std::size_t k = 0; k < r.objects.size(); ++k) {
    const recognition::RecognisedObject& o = r.objects[k];
    if (!o.not_described.empty()) continue;
    recognition::Points crop;
    for (std::size_t i : o.candidate.crop) crop.push_back(points[i]);
    CropRow row;
    std::vector<std::size_t> chosen;
    row.input = recognition::cropNetworkInput(crop, config.input, &chosen);
    if (row.input.empty()) continue;
    for (std::size_t j : chosen)
      row.labels.push_back(static_cast<std::uint8_t>(cloud[o.candidate.crop[j]].label));
    row.scan = scan.index;
    row.crop = static_cast<int>(k);
    row.points = crop.size();
    row.range_m = o.candidate.position.norm();
    for (const recognition::ObjectMatch& m : e.matches)
      if (m.candidate == static_cast<int>(k)) {
        row.purity = m.purity;
        row.completeness = m.completeness;
        if (m.purity >= config.min_purity) row.class_id = m.class_id, row.instance = m.instance;
      }
    for (const core::ObjectInView& t : truth.objects_in_view)
      if (row.class_id > 0 && t.instance == row.instance) row.T_scanner_object = t.T_scanner_object;
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string rowsCsv(const std::vector<CropRow>& rows, std::uint64_t seed) {
  std::string csv =
      "structure_seed,scan,crop,class_id,instance,purity,completeness,points,range_m,"
      "object_x_m,object_y_m,object_z_m,object_roll_deg,object_pitch_deg,object_yaw_deg\n";
  for (const CropRow& r : rows) {
    const Eigen::Vector3d t = r.T_scanner_object.translation();
    const Eigen::Vector3d rpy = core::rpyFromRotation(r.T_scanner_object.rotation()) * 180 / M_PI;
    csv += core::str(seed, ",", r.scan, ",", r.crop, ",", r.class_id, ",", r.instance, ",",
                     core::fixed(r.purity, 4), ",", core::fixed(r.completeness, 4), ",", r.points,
                     ",", core::fixed(r.range_m, 4));
    for (int k = 0; k < 3; ++k) csv += "," + core::fixed(t[k], 4);
    for (int k = 0; k < 3; ++k) csv += "," + core::fixed(rpy[k], 3);
    csv += "\n";
  }
  return csv;
}

// The class column of a finished structure's crops.csv, or nothing when there is none or it
// does not read as one (edited, or not ours): the structure is then made again.
std::optional<std::vector<int>> finishedClasses(const fs::path& file) {
  if (!fs::is_regular_file(file)) return std::nullopt;
  std::istringstream in(core::readFile(file));
  std::string line;
  if (!std::getline(in, line) || line.rfind("structure_seed,scan,crop,class_id,", 0) != 0)
    return std::nullopt;
  std::vector<int> classes;
  while (std::getline(in, line)) {
    std::size_t field = 0;
    for (int comma = 0; comma < 3 && field != std::string::npos; ++comma) {
      field = line.find(',', field);
      if (field != std::string::npos) ++field;
    }
    int id = -1;
    if (field == std::string::npos ||
        std::from_chars(line.data() + field, line.data() + line.size(), id).ec != std::errc() ||
        id < 0 || id > 6)
      return std::nullopt;
    classes.push_back(id);
  }
  return classes;
}

// One structure: the scene and mission of its conditions, every scan's crops, then the
// structure's files (crops.csv last: it marks the structure done). Returns its rows' classes,
// or a reason it was skipped.
struct StructureOutcome {
  std::vector<int> classes;
  std::string skipped;
  bool reused = false;
};

StructureOutcome buildStructure(const CropDatasetConfig& config, const DatasetConditions& c,
                                const fs::path& here) {
  StructureOutcome out;
  const fs::path done = here / "crops.csv";
  if (fs::exists(here / "conditions.json")) {
    if (auto classes = finishedClasses(done)) {
      out.classes = std::move(*classes);
      out.reused = true;
      return out;
    }
  }
  if (fs::exists(here / "skipped.txt")) {
    out.skipped = core::readFile(here / "skipped.txt");
    out.reused = true;
    return out;
  }
  fs::create_directories(here);
  try {
    const sim::Scene scene = conditionsScene(c, config.models, here);
    const sim::MissionSpec orbit = conditionsOrbit(c, here);
    sim::MissionConfig mission = conditionsMissionConfig(c, config);
    sim::runMission(scene, orbit, conditionsProfile(c), here / "mission", mission);
  } catch (const std::exception& e) {  // an impossible draw: a box too small, a collision
    // Without the folder's own path: the card is the same wherever the dataset is made.
    out.skipped = core::printable(e.what());
    for (std::size_t at; (at = out.skipped.find(here.string() + "/")) != std::string::npos;)
      out.skipped.erase(at, here.string().size() + 1);
    core::writeFileAtomic(here / "skipped.txt", out.skipped);
    fs::remove_all(here / "mission");
    return out;
  }
  const std::vector<core::MissionScan> scans = core::readMissionScans(here / "mission");
  std::vector<std::vector<CropRow>> per_scan(scans.size());
  core::parallelFor(scans.size(),
                    [&](std::size_t i) { per_scan[i] = scanCrops(scans[i], config); });
  std::vector<CropRow> rows;
  for (auto& s : per_scan)
    for (auto& r : s) rows.push_back(std::move(r));
  std::string floats, labels;
  for (const CropRow& r : rows) {
    floats.append(reinterpret_cast<const char*>(r.input.data()), r.input.size() * sizeof(float));
    labels.append(r.labels.begin(), r.labels.end());
    out.classes.push_back(r.class_id);
  }
  core::writeFileAtomic(here / "crops.f32", floats);
  core::writeFileAtomic(here / "crops.labels", labels);
  core::writeFileAtomic(here / "conditions.json", conditionsJson(c).dump(1) + "\n");
  core::writeFileAtomic(done, rowsCsv(rows, c.structure_seed));
  // The scans are remade from the conditions when needed.
  if (!config.keep_scans) fs::remove_all(here / "mission");
  return out;
}

void validate(const CropDatasetConfig& c) {
  if (c.structures < 1 || c.structures > 100000)
    throw core::InputError(core::str("--structures ", c.structures, ": 1 to 100000"));
  if (c.scans < 1 || c.scans > 1000)
    throw core::InputError(core::str("--scans ", c.scans, ": 1 to 1000"));
  if (!(c.min_purity > 0 && c.min_purity <= 1))
    throw core::InputError(core::str("--min-purity ", c.min_purity, ": above 0, at most 1"));
  if (c.input.points < 16 || c.input.points > 4096)
    throw core::InputError(core::str("--points ", c.input.points, ": 16 to 4096"));
}

}  // namespace

CropDatasetResult buildCropDataset(const CropDatasetConfig& config, core::Progress& progress) {
  validate(config);
  // Structure k's files depend on its seed and these settings, not on how many structures
  // were asked for: a longer run extends a shorter one's folder.
  json settings = {{"format", "pipescan-crop-dataset 1"},
                   {"first_seed", config.first_seed},
                   {"scans", config.scans},
                   {"randomise", config.randomise},
                   {"seed", config.seed},
                   {"min_purity", config.min_purity},
                   {"points", config.input.points},
                   {"min_points", config.input.min_points},
                   {"models", core::hex64(core::fnv1a(modelsFingerprint(config.models)))}};
  const std::string key = core::hex64(core::fnv1a(settings.dump()));
  settings["structures"] = config.structures;
  core::claimOutputFolder(config.out, key, "dataset.key", {});
  CropDatasetResult result;
  std::vector<json> structures;
  progress.reset("dataset", static_cast<std::size_t>(config.structures));
  for (int k = 0; k < config.structures; ++k) {
    const DatasetConditions c = drawConditions(config, config.first_seed + k);
    const fs::path here = config.out / core::str("structure-", c.structure_seed);
    const StructureOutcome o = buildStructure(config, c, here);
    json s = conditionsJson(c);
    if (o.skipped.empty()) {
      ++result.structures;
      s["crops"] = o.classes.size();
      for (int id : o.classes) ++result.per_class.at(static_cast<std::size_t>(id));
      result.crops += o.classes.size();
    } else {
      ++result.skipped;
      s["skipped"] = o.skipped;
    }
    result.reused += o.reused ? 1 : 0;
    structures.push_back(std::move(s));
    progress.advance();
  }
  progress.finish();
  writeDataCard(config.out, settings, structures, result);
  return result;
}

}  // namespace pipescan::experiment
