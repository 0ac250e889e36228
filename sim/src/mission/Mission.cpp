#include "pipescan/sim/mission/Mission.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/core/OutputFolder.hpp"
#include "pipescan/core/Rpy.hpp"
#include "pipescan/core/Version.hpp"
#include "pipescan/sim/mission/MissionPictures.hpp"
#include "pipescan/sim/scanner/ScanOutput.hpp"
#include "pipescan/sim/scene/RayScene.hpp"
#include "scanner/WaterReturns.hpp"

namespace pipescan::sim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Every n-th point of a scan goes into the pictures (they need shape, not density).
constexpr std::size_t kPictureStride = 8;
// The vehicle's body origin keeps this far from the walls, the floor and the structure's box.
constexpr double kVehicleClearanceM = 0.5;

// What decides the bytes of the output: a rerun with the same key may resume.
json missionInputs(const Scene& scene, const MissionSpec& mission, const ScannerProfile& profile,
                   const MissionConfig& config) {
  return {{"pipescan", core::version()},
          {"scene", scene.file.string()},
          {"scene_fnv1a", core::fnv1a(core::readFile(scene.file))},
          {"trajectory", mission.file.string()},
          {"trajectory_fnv1a", core::fnv1a(mission.text)},
          {"profile", profileJson(profile)},
          {"profile_file", config.profile_file},
          {"models", config.models_dir.string()},
          {"seed", config.seed},
          {"deskew", deskewName(config.deskew)},
          {"noise_scale", config.noise_scale},
          {"reconstruction", reconstructionName(config.reconstruction)}};
}

void checkTrajectory(const Scene& scene, const MissionSpec& mission, const NavigationLog& log) {
  Eigen::AlignedBox3d keep_out = scene.structureBounds();
  keep_out.min().array() -= kVehicleClearanceM;
  keep_out.max().array() += kVehicleClearanceM;
  const Eigen::Vector3d half = 0.5 * scene.tank.size_m;
  for (const auto& s : log.samples) {
    const Eigen::Vector3d p = s.T_world_body_true.translation();
    const bool in_water = p.z() >= kVehicleClearanceM && p.z() <= scene.tank.size_m.z() &&
                          (!scene.tank.walls || (std::abs(p.x()) <= half.x() - kVehicleClearanceM &&
                                                 std::abs(p.y()) <= half.y() - kVehicleClearanceM));
    if (!in_water)
      throw core::InputError(core::str("the vehicle leaves the water of the tank at t = ", s.t_s,
                                       " s (", p.x(), ", ", p.y(), ", ", p.z(), ")"),
                             mission.file.string());
    if (keep_out.contains(p))
      throw core::InputError(core::str("the vehicle runs into the structure at t = ", s.t_s, " s (",
                                       p.x(), ", ", p.y(), ", ", p.z(), ")"),
                             mission.file.string());
  }
}

// roll, pitch, yaw in degrees, for people reading the log.
Eigen::Vector3d rpyDeg(const Eigen::Matrix3d& R) {
  return core::rpyFromRotation(R) * (180.0 / M_PI);
}

std::string navigationCsv(const NavigationLog& log) {
  std::string out = "t,x,y,z,roll,pitch,yaw,est_x,est_y,est_z,est_roll,est_pitch,est_yaw,dvl\n";
  char line[320];
  for (const auto& s : log.samples) {
    const Eigen::Vector3d p = s.T_world_body_true.translation();
    const Eigen::Vector3d a = rpyDeg(s.T_world_body_true.linear());
    const Eigen::Vector3d q = s.T_world_body_estimate.translation();
    const Eigen::Vector3d b = rpyDeg(s.T_world_body_estimate.linear());
    std::snprintf(line, sizeof line,
                  "%.3f,%.6f,%.6f,%.6f,%.5f,%.5f,%.5f,%.6f,%.6f,%.6f,%.5f,%.5f,%.5f,%d\n", s.t_s,
                  p.x(), p.y(), p.z(), a.x(), a.y(), a.z(), q.x(), q.y(), q.z(), b.x(), b.y(),
                  b.z(), s.dvl_valid ? 1 : 0);
    out += line;
  }
  return out;
}

// The objects the scan saw (at least one point), with their true pose in the scan's frame.
json objectsInView(const Scan& scan, const std::vector<ObjectTruth>& truth) {
  std::map<unsigned, std::size_t> points;
  for (const auto& q : scan.points)
    if (q.label >= 1 && q.label <= 6) ++points[q.instance];
  const Eigen::Isometry3d T_scanner_world = scan.T_world_scanner_true.inverse();
  json out = json::array();
  for (const auto& o : truth) {
    const auto it = points.find(static_cast<unsigned>(o.instance));
    if (it == points.end()) continue;
    json j = {{"instance", o.instance},
              {"id", o.id},
              {"class_id", o.class_id},
              {"class", core::labelName(static_cast<unsigned>(o.class_id))},
              {"points", it->second},
              {"T_scanner_object", poseJson(T_scanner_world * o.T_world_object)},
              {"T_world_object", poseJson(o.T_world_object)},
              {"connected_pipes", o.connected_pipes},
              {"pipe_instances", o.pipe_instances},
              {"collinear", o.collinear},
              {"group", connectivityName(o.group)}};
    out.push_back(j);
  }
  return out;
}

PlacedScan placeForPicture(const core::LabelledCloud& cloud, const json& sidecar) {
  PlacedScan p;
  p.T_world_scanner_true = poseFromJson(sidecar.at("T_world_scanner_true"));
  p.T_world_scanner_navigation = poseFromJson(sidecar.at("T_world_scanner_assumed"));
  for (std::size_t i = 0; i < cloud.size(); i += kPictureStride) {
    const auto& q = cloud[i];
    if (q.label == core::kLabelFloor || q.label == core::kLabelWall) continue;
    p.points.emplace_back(q.x, q.y, q.z);
    p.labels.push_back(q.label);
  }
  return p;
}

std::string scanStem(int index) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "scan-%04d", index);
  return buffer;
}

}  // namespace

VehicleTrajectory missionTrajectory(const MissionSpec& mission, std::uint64_t seed) {
  return VehicleTrajectory(WaypointTrajectory(mission.waypoints), mission.station_keeping, seed);
}

namespace {

// The sidecar of a scan an earlier run finished, or nothing when the scan must be simulated
// again: the sidecar is written after its cloud and records the cloud's size and checksum, so a
// scan is kept only when both are there, agree, and the sidecar holds every key read below.
std::optional<json> finishedScanSidecar(const fs::path& cloud_path, const fs::path& sidecar_path) {
  try {
    json sidecar = json::parse(core::readFile(sidecar_path));
    if (!core::matchesRecord(cloud_path, sidecar.at("cloud_bytes").get<std::uintmax_t>(),
                             sidecar.at("cloud_fnv1a").get<std::string>()))
      return std::nullopt;
    (void)sidecar.at("t_start_s").get<double>();
    if (!sidecar.at("objects_in_view").is_array()) return std::nullopt;
    (void)poseFromJson(sidecar.at("T_world_scanner_true"));
    (void)poseFromJson(sidecar.at("T_world_scanner_assumed"));
    return sidecar;
  } catch (const std::exception&) {
    return std::nullopt;  // missing, unreadable, edited or from an older format: redo it
  }
}

// Scans of an earlier run with more of them (--scans 3, then --scans 2): the folder holds what
// its manifest lists, nothing more.
void removeScansFrom(const fs::path& scan_dir, std::size_t count) {
  if (!fs::is_directory(scan_dir)) return;
  for (const auto& entry : fs::directory_iterator(scan_dir)) {
    const std::string name = entry.path().filename().string();
    int index = -1;
    if (std::sscanf(name.c_str(), "scan-%d.", &index) == 1 && index >= 0 &&
        static_cast<std::size_t>(index) >= count)
      fs::remove(entry.path());
  }
}

}  // namespace

MissionSummary runMission(const Scene& scene, const MissionSpec& mission,
                          const ScannerProfile& profile, const fs::path& out_dir,
                          const MissionConfig& config, core::Progress& progress) {
  validateNoiseScale(config.noise_scale);
  const json inputs = missionInputs(scene, mission, profile, config);
  const std::string key = core::hex64(core::fnv1a(inputs.dump()));
  std::vector<double> scan_times = mission.scanTimes();
  if (config.max_scans >= 0 && static_cast<std::size_t>(config.max_scans) < scan_times.size())
    scan_times.resize(static_cast<std::size_t>(config.max_scans));

  // Navigation over the whole mission: cheap, so recomputed (identically) on every run.
  const VehicleTrajectory truth = missionTrajectory(mission, config.seed);
  const double t0 = truth.commanded().startTime();
  const double t1 = std::max(truth.commanded().endTime(),
                             mission.scanTimes().back() + profile.lines * profile.linePeriod());
  const NavigationLog navigation =
      simulateNavigation(truth, t0, t1, scene.tank, mission.navigation, config.seed);
  checkTrajectory(scene, mission, navigation);
  checkParticleLoad(scene, profile);  // before anything is written
  const NavigationEstimate estimate(navigation);
  // Built before anything is written: a profile that cannot be calibrated is refused here.
  const RayScene rays(scene);
  const Scanner scanner(profile, scene.water, config.reconstruction);

  core::claimOutputFolder(out_dir, key, "mission.key", {"scans"});
  const fs::path scan_dir = out_dir / "scans";
  removeScansFrom(scan_dir, scan_times.size());
  core::writeFileAtomic(out_dir / "navigation.csv", navigationCsv(navigation));
  const std::vector<ObjectTruth> truths = objectTruth(scene);
  MissionSummary summary;
  summary.jumps = navigation.jumps.size();
  std::vector<PlacedScan> placed;
  json scan_list = json::array();
  std::vector<std::string> files = {"mission.key", "navigation.csv"};
  progress.reset("mission", scan_times.size());
  for (std::size_t i = 0; i < scan_times.size(); ++i) {
    const std::string stem = scanStem(static_cast<int>(i));
    const fs::path cloud_path = scan_dir / (stem + ".pcd");
    const fs::path sidecar_path = scan_dir / (stem + ".json");
    core::LabelledCloud cloud;
    std::optional<json> sidecar = finishedScanSidecar(cloud_path, sidecar_path);
    if (sidecar) {
      cloud = core::readPcd(cloud_path);
      ++summary.resumed;
    } else {
      ScanConfig sc;
      sc.noise_scale = config.noise_scale;
      sc.reconstruction = config.reconstruction;
      sc.deskew = config.deskew;
      sc.seed = config.seed;
      sc.scan_index = i;
      const double t = scan_times[i];
      Scan scan = scanner.scan(rays, truth, mission.T_body_scanner, t, sc, &estimate);
      json meta = {{"mission", mission.name},
                   {"scan_index", i},
                   {"scene", scene.file.string()},
                   {"trajectory", mission.file.string()},
                   {"profile", profileJson(profile)},
                   {"profile_file", config.profile_file},
                   {"seed", config.seed},
                   {"noise_scale", config.noise_scale},
                   {"reconstruction", inputs.at("reconstruction")},
                   {"deskew", deskewName(config.deskew)},
                   {"T_body_scanner", poseJson(mission.T_body_scanner)},
                   {"T_world_body_true", poseJson(truth.T_world_body(t))},
                   {"T_world_body_navigation", poseJson(estimate.T_world_body(t))},
                   {"objects_in_view", objectsInView(scan, truths)}};
      writeScan(scan, cloud_path, meta);
      cloud = std::move(scan.points);
      sidecar = json::parse(core::readFile(sidecar_path));
    }
    placed.push_back(placeForPicture(cloud, *sidecar));
    summary.points += cloud.size();
    summary.cloud_bytes += fs::file_size(cloud_path);
    scan_list.push_back({{"index", i},
                         {"t_start_s", sidecar->at("t_start_s")},
                         {"cloud", "scans/" + stem + ".pcd"},
                         {"sidecar", "scans/" + stem + ".json"},
                         {"points", cloud.size()},
                         {"objects_in_view", sidecar->at("objects_in_view").size()}});
    files.push_back("scans/" + stem + ".pcd");
    files.push_back("scans/" + stem + ".json");
    progress.advance();
  }
  summary.scans = static_cast<int>(scan_times.size());

  core::writePng(renderMissionTopView(scene, navigation, scan_times), out_dir / "trajectory.png");
  core::writePng(renderPlacedScans(scene, placed), out_dir / "scans-world.png");
  files.push_back("trajectory.png");
  files.push_back("scans-world.png");

  json jumps = json::array(), dropouts = json::array();
  for (const auto& j : navigation.jumps)
    jumps.push_back(
        {{"t_s", j.t_s}, {"offset_m", {j.offset_m.x(), j.offset_m.y(), j.offset_m.z()}}});
  for (const auto& d : navigation.dropouts)
    dropouts.push_back({{"start_s", d.first}, {"end_s", d.second}});
  json manifest = {{"format", "pipescan-mission"},
                   {"version", 1},
                   {"name", mission.name},
                   {"key", key},
                   {"inputs", inputs},
                   {"T_body_scanner", poseJson(mission.T_body_scanner)},
                   {"navigation",
                    {{"file", "navigation.csv"},
                     {"samples", navigation.samples.size()},
                     {"jumps", jumps},
                     {"dvl_dropouts", dropouts}}},
                   {"scans", scan_list},
                   {"points", summary.points},
                   {"cloud_bytes", summary.cloud_bytes},
                   {"pictures", {"trajectory.png", "scans-world.png"}}};
  files.push_back("manifest.json");
  manifest["files"] = files;
  core::writeFileAtomic(out_dir / "manifest.json", manifest.dump(2) + "\n");
  progress.finish();
  return summary;
}

}  // namespace pipescan::sim
