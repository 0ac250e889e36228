#include "pipescan/core/ScanSidecar.hpp"

#include <nlohmann/json.hpp>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/JsonFile.hpp"
#include "pipescan/core/PoseJson.hpp"

namespace pipescan::core {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json parseFile(const fs::path& file) {
  return readJsonFile(file);
}

Connectivity groupFromName(const std::string& name, const fs::path& file) {
  if (const auto c = parseConnectivity(name)) return *c;
  throw InputError(str("objects_in_view: unknown group '", name, "'"), file.string());
}

}  // namespace

ScanSidecar readScanSidecar(const fs::path& file) {
  const json j = parseFile(file);
  ScanSidecar s;
  const char* key = "";
  try {
    key = "ground_truth";
    s.ground_truth = j.value(key, true);
    key = "T_world_scanner_true";
    if (s.ground_truth) s.T_world_scanner_true = poseFromJson(j.at(key));
    key = "T_world_scanner_assumed";
    s.T_world_scanner_assumed = poseFromJson(j.at(key));
    key = "t_start_s";
    s.t_start_s = j.value(key, 0.0);
    key = "objects_in_view";
    if (j.contains(key))
      for (const json& o : j.at(key)) {
        ObjectInView v;
        v.instance = o.at("instance").get<int>();
        v.id = o.value("id", std::string());
        v.class_id = o.at("class_id").get<int>();
        v.points = o.at("points").get<std::size_t>();
        v.T_scanner_object = poseFromJson(o.at("T_scanner_object"));
        v.T_world_object = poseFromJson(o.at("T_world_object"));
        v.connected_pipes = o.value("connected_pipes", 0);
        v.pipe_instances = o.value("pipe_instances", std::vector<int>());
        v.group = groupFromName(
            o.value("group", std::string(connectivityName(Connectivity::kOneOrNone))), file);
        s.objects_in_view.push_back(std::move(v));
      }
  } catch (const json::exception& e) {
    throw InputError(str(key, ": ", e.what()), file.string());
  }
  return s;
}

std::optional<fs::path> sidecarOf(const fs::path& pcd) {
  fs::path json_path = pcd;
  json_path.replace_extension(".json");
  std::error_code ec;
  if (fs::is_regular_file(json_path, ec)) return json_path;
  return std::nullopt;
}

std::vector<MissionScan> readMissionScans(const fs::path& mission_dir) {
  const fs::path manifest = mission_dir / "manifest.json";
  const json j = parseFile(manifest);
  std::vector<MissionScan> out;
  try {
    if (j.at("format").get<std::string>() != "pipescan-mission")
      throw InputError("not a mission manifest (format is not pipescan-mission)",
                       manifest.string());
    for (const json& s : j.at("scans")) {
      MissionScan m;
      m.index = s.at("index").get<int>();
      m.cloud = mission_dir / s.at("cloud").get<std::string>();
      m.sidecar = mission_dir / s.at("sidecar").get<std::string>();
      m.stem = m.cloud.stem().string();
      out.push_back(std::move(m));
    }
  } catch (const json::exception& e) {
    throw InputError(str("scans: ", e.what()), manifest.string());
  }
  return out;
}

}  // namespace pipescan::core
