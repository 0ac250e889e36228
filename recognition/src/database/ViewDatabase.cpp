#include "pipescan/recognition/database/ViewDatabase.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/JsonFile.hpp"
#include "pipescan/core/LabelledCloud.hpp"
#include "pipescan/core/OutputFolder.hpp"
#include "pipescan/core/Parallel.hpp"
#include "pipescan/core/PoseJson.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/core/Version.hpp"
#include "pipescan/recognition/scan/ViewCrop.hpp"

namespace pipescan::recognition {

// The settings as the manifest stores them, key for key (nlohmann's to_json / from_json).
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(PreprocessConfig, voxel_m, outlier_neighbours, outlier_sigma,
                                   normal_radius_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(DescriptorConfig, eps_angle_rad, curvature_threshold,
                                   cluster_tolerance_m, normal_radius_m, min_points, axis_ratio,
                                   min_axis_value, refine_clusters, normalize_bins)

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kFormatVersion = 1;

json configJson(const DatabaseConfig& c) {
  json classes = json::array();
  for (const auto& k : c.classes) {
    json ports = json::array();
    for (const auto& p : k.ports)
      ports.push_back({{"name", p.name},
                       {"position_m", {p.position_m.x(), p.position_m.y(), p.position_m.z()}},
                       {"axis", {p.axis.x(), p.axis.y(), p.axis.z()}}});
    classes.push_back({{"id", k.id}, {"name", k.name}, {"slug", k.slug}, {"ports", ports}});
  }
  json out = {{"classes", classes},           {"level", c.level},
              {"distances_m", c.distances_m}, {"crop_views", c.crop_views},
              {"preprocess", c.preprocess},   {"descriptors", c.descriptors}};
  // Only a database of fewer descriptors says which (the others keep their key and bytes).
  if (c.types.size() != kAllDescriptors.size()) {
    json names = json::array();
    for (DescriptorType t : c.types) names.push_back(descriptorName(t));
    out["descriptor_types"] = names;
  }
  return out;
}

// The stored descriptors' types in kAllDescriptors' order, each once; refused when none.
std::vector<DescriptorType> orderedTypes(const std::vector<DescriptorType>& types,
                                         const std::string& source) {
  std::vector<DescriptorType> out;
  for (DescriptorType t : kAllDescriptors)
    if (std::find(types.begin(), types.end(), t) != types.end()) out.push_back(t);
  if (out.empty()) throw core::InputError("descriptor_types: no descriptor to store", source);
  return out;
}

std::vector<DescriptorType> typesFromJson(const json& config, const std::string& source) {
  if (!config.contains("descriptor_types")) return {kAllDescriptors.begin(), kAllDescriptors.end()};
  std::vector<DescriptorType> types;
  for (const auto& name : config.at("descriptor_types")) {
    const auto t = parseDescriptor(name.get<std::string>());
    if (!t)
      throw core::InputError(
          core::str("descriptor_types: '", core::printable(name.get<std::string>()),
                    "' is not cvfh, ourcvfh, vfh or esf"),
          source);
    types.push_back(*t);
  }
  return orderedTypes(types, source);
}

std::string viewStem(const ObjectClass& k, int index) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "-%03d", index);
  return k.slug + buffer;
}

// A view's record as a killed run left it, when it is whole: it parses, and a described view's
// cloud has the size and checksum recorded.
std::optional<json> completeView(const fs::path& json_path, const fs::path& dir) {
  if (!fs::exists(json_path)) return std::nullopt;
  try {
    json j = json::parse(core::readFile(json_path));
    if (j.contains("skipped")) return j;
    if (!core::matchesRecord(dir / j.at("cloud").get<std::string>(),
                             j.at("cloud_bytes").get<std::uintmax_t>(),
                             j.at("cloud_fnv1a").get<std::string>()))
      return std::nullopt;
    return j;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

json viewJson(const DatabaseView& v, const std::vector<DescriptorType>& types) {
  json descriptors = json::object();
  for (DescriptorType t : types) descriptors[descriptorName(t)] = v.of(t);
  return {{"class_id", v.class_id},
          {"index", v.index},
          {"direction", {v.direction.x(), v.direction.y(), v.direction.z()}},
          {"distance_m", v.distance_m},
          {"T_sensor_object", core::poseJson(v.T_sensor_object)},
          {"cloud", v.cloud},
          {"points", v.points},
          {"descriptors", descriptors}};
}

DatabaseView viewFromJson(const json& j, const std::vector<DescriptorType>& types,
                          const std::string& source) {
  DatabaseView v;
  try {
    v.class_id = j.at("class_id").get<int>();
    v.index = j.at("index").get<int>();
    const auto d = j.at("direction").get<std::vector<double>>();
    if (d.size() != 3) throw core::InputError("direction must have 3 numbers", source);
    v.direction = Eigen::Vector3d(d[0], d[1], d[2]);
    v.distance_m = j.at("distance_m").get<double>();
    v.T_sensor_object = core::poseFromJson(j.at("T_sensor_object"));
    v.cloud = j.at("cloud").get<std::string>();
    v.points = j.at("points").get<std::size_t>();
    for (DescriptorType t : types) {
      auto& out = v.descriptors[static_cast<std::size_t>(t)];
      out = j.at("descriptors").at(descriptorName(t)).get<Descriptors>();
      if (out.empty())
        throw core::InputError(core::str("no ", descriptorTitle(t), " descriptor"), source);
      for (const auto& h : out)
        if (h.size() != descriptorBins(t))
          throw core::InputError(
              core::str("a ", descriptorTitle(t), " descriptor has ", h.size(), " bins, not ",
                        descriptorBins(t), " (descriptor type mismatch)"),
              source);
    }
  } catch (const json::exception& e) {
    throw core::InputError(core::str("not a database view: ", e.what()), source);
  }
  return v;
}

bool validDistances(const std::vector<double>& distances_m) {
  return !distances_m.empty() && distances_m.size() <= 8 &&
         std::all_of(distances_m.begin(), distances_m.end(),
                     [](double d) { return std::isfinite(d) && d > 0 && d <= 100; });
}

json readJson(const fs::path& file) {
  return core::readJsonFile(file);
}

// A class without views could never be recognised: refuse the database.
void requireEveryClass(const ViewDatabase& db, const std::string& source) {
  for (const auto& k : db.config.classes) {
    const bool any = std::any_of(db.views.begin(), db.views.end(),
                                 [&](const DatabaseView& v) { return v.class_id == k.id; });
    if (!any)
      throw core::InputError(core::str("the database has no view of class ", k.id, " ", k.name),
                             source);
  }
}

struct ViewTask {
  const ObjectClass* object;
  int index;
  Eigen::Vector3d direction;
  double distance_m;
};

}  // namespace

std::vector<Eigen::Vector3d> tessellatedSphere(int level) {
  PIPESCAN_CHECK(level >= 0 && level <= 6);
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<std::array<int, 3>> faces = {
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      const int index = static_cast<int>(v.size()) - 1;
      midpoint.emplace(key, index);
      return index;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& f : faces) {
      const int ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      next.push_back({f[0], ab, ca});
      next.push_back({f[1], bc, ab});
      next.push_back({f[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    faces = std::move(next);
  }
  return v;
}

const ObjectClass& ViewDatabase::objectClass(int class_id) const {
  for (const auto& k : config.classes)
    if (k.id == class_id) return k;
  throw core::InputError(core::str("the database has no class ", class_id), dir.string());
}

std::array<Descriptors, kAllDescriptors.size()> describeAll(
    const PreparedCloud& cloud, const DescriptorConfig& config,
    const std::vector<DescriptorType>& types, const std::string& source) {
  std::array<Descriptors, kAllDescriptors.size()> out;
  for (DescriptorType t : types)
    out[static_cast<std::size_t>(t)] = describe(cloud, t, config, source);
  return out;
}

void requireDescriptor(const ViewDatabase& db, DescriptorType type) {
  if (db.config.holds(type)) return;
  std::string held;
  for (DescriptorType t : db.config.types)
    held += core::str(held.empty() ? "" : ", ", descriptorName(t));
  throw core::InputError(
      core::str("the database stores no ", descriptorTitle(type), " descriptors (only ", held,
                "); build one with 'pipescan views'"),
      db.dir.string());
}

ViewDatabase buildDatabase(const ViewRenderer& renderer, const DatabaseConfig& config,
                           const fs::path& dir, core::Progress& progress) {
  PIPESCAN_CHECK(!config.classes.empty());
  PIPESCAN_CHECK(validDistances(config.distances_m));
  PIPESCAN_CHECK(!config.types.empty());
  const std::vector<DescriptorType> types = orderedTypes(config.types, dir.string());
  const json inputs = {{"pipescan", core::version()},
                       {"config", configJson(config)},
                       {"renderer", renderer.description()}};
  core::claimOutputFolder(dir, core::hex64(core::fnv1a(inputs.dump())), "database.key", {"views"});

  const auto sphere = tessellatedSphere(config.level);
  std::vector<ViewTask> tasks;
  for (const auto& k : config.classes)
    for (std::size_t d = 0; d < config.distances_m.size(); ++d)
      for (std::size_t i = 0; i < sphere.size(); ++i)
        tasks.push_back(
            {&k, static_cast<int>(d * sphere.size() + i), sphere[i], config.distances_m[d]});

  std::vector<DatabaseView> views(tasks.size());
  std::vector<std::string> skipped(tasks.size());
  progress.reset("views", tasks.size());
  core::parallelFor(tasks.size(), [&](std::size_t n) {
    const ViewTask& task = tasks[n];
    const std::string stem = viewStem(*task.object, task.index);
    const fs::path json_path = dir / "views" / (stem + ".json");
    // Written last, with its cloud's size and checksum: a view is kept when its record reads
    // and its cloud matches it; anything else a killed or failed run left is done again.
    if (const std::optional<json> j = completeView(json_path, dir)) {
      if (j->contains("skipped"))
        skipped[n] = j->at("skipped").get<std::string>();
      else
        views[n] = viewFromJson(*j, types, json_path.string());
      progress.advance();
      return;
    }
    const auto rendered = renderer.render(task.object->id, task.direction, task.distance_m,
                                          (static_cast<std::uint64_t>(task.object->id) << 20) |
                                              static_cast<std::uint64_t>(task.index));
    DatabaseView& v = views[n];
    v.class_id = task.object->id;
    v.index = task.index;
    v.direction = task.direction;
    v.distance_m = task.distance_m;
    v.T_sensor_object = rendered.T_sensor_object;
    v.cloud = "views/" + stem + ".pcd";
    Points points = rendered.points;
    if (config.crop_views)
      points = cropLikeScan(points, rendered.T_sensor_object.translation().cast<float>());
    try {
      if (points.empty())
        throw core::InputError("the scan pipeline found no object in the view", stem);
      const PreparedCloud prepared = preprocess(points, config.preprocess, stem);
      v.points = prepared.points.size();
      v.descriptors = describeAll(prepared, config.descriptors, types, stem);
    } catch (const core::InputError& e) {
      // A view with nothing describable (an object seen edge-on, say) is left out, on record.
      skipped[n] = e.what();
      core::writeFileAtomic(json_path, json{{"skipped", skipped[n]}}.dump() + "\n");
      progress.advance();
      return;
    }
    core::LabelledCloud cloud;
    cloud.reserve(points.size());
    for (const auto& p : points) {
      core::LabelledPoint q;
      q.x = p.x();
      q.y = p.y();
      q.z = p.z();
      q.label = static_cast<std::uint32_t>(v.class_id);
      q.gx = p.x();
      q.gy = p.y();
      q.gz = p.z();
      cloud.push_back(q);
    }
    core::writePcd(cloud, dir / v.cloud);
    json record = viewJson(v, types);
    const core::FileFingerprint written = core::fingerprint(dir / v.cloud);
    record["cloud_bytes"] = written.bytes;
    record["cloud_fnv1a"] = written.fnv1a;
    core::writeFileAtomic(json_path, record.dump() + "\n");
    progress.advance();
  });

  ViewDatabase db;
  db.dir = dir;
  db.config = config;
  db.config.types = types;
  db.renderer = renderer.description();
  json list = json::array(), skipped_list = json::array();
  for (std::size_t n = 0; n < tasks.size(); ++n) {
    const std::string stem = viewStem(*tasks[n].object, tasks[n].index);
    if (!skipped[n].empty()) {
      skipped_list.push_back({{"view", stem}, {"reason", skipped[n]}});
      continue;
    }
    db.views.push_back(views[n]);
    list.push_back("views/" + stem + ".json");
  }
  requireEveryClass(db, dir.string());
  const json manifest = {{"format", "pipescan-view-database"},
                         {"version", kFormatVersion},
                         {"inputs", inputs},
                         {"views", list},
                         {"skipped", skipped_list}};
  core::writeFileAtomic(dir / "manifest.json", manifest.dump(2) + "\n");
  return db;
}

ViewDatabase loadDatabase(const fs::path& dir) {
  const fs::path manifest_path = dir / "manifest.json";
  if (!fs::exists(manifest_path))
    throw core::InputError(
        "is not a view database (no manifest.json; build one with "
        "'pipescan views')",
        dir.string());
  const json manifest = readJson(manifest_path);
  ViewDatabase db;
  db.dir = dir;
  try {
    if (manifest.at("format") != "pipescan-view-database")
      throw core::InputError("is not a view database manifest", manifest_path.string());
    const json& config = manifest.at("inputs").at("config");
    for (const auto& k : config.at("classes")) {
      ObjectClass c{k.at("id").get<int>(),
                    k.at("name").get<std::string>(),
                    k.at("slug").get<std::string>(),
                    {}};
      for (const auto& p : k.value("ports", json::array())) {
        const auto position = p.at("position_m").get<std::vector<double>>();
        const auto axis = p.at("axis").get<std::vector<double>>();
        if (position.size() != 3 || axis.size() != 3)
          throw core::InputError(core::str("class ", c.id,
                                           ": a port's position_m or axis is not "
                                           "3 numbers"),
                                 manifest_path.string());
        ObjectPort port{p.at("name").get<std::string>(),
                        {position[0], position[1], position[2]},
                        {axis[0], axis[1], axis[2]}};
        if (!port.position_m.allFinite() || !port.axis.allFinite() ||
            std::abs(port.axis.norm() - 1.0) > 1e-3)
          throw core::InputError(core::str("class ", c.id, " port ", port.name,
                                           ": position_m must be finite and axis a unit vector"),
                                 manifest_path.string());
        c.ports.push_back(port);
      }
      db.config.classes.push_back(c);
    }
    db.config.level = config.at("level").get<int>();
    // Databases made before several distances hold one, as "distance_m".
    db.config.distances_m = config.contains("distances_m")
                                ? config.at("distances_m").get<std::vector<double>>()
                                : std::vector<double>{config.at("distance_m").get<double>()};
    db.config.crop_views = config.value("crop_views", false);
    db.config.preprocess = config.at("preprocess").get<PreprocessConfig>();
    validatePreprocess(db.config.preprocess, manifest_path.string());
    db.config.descriptors = config.at("descriptors").get<DescriptorConfig>();
    validateDescriptors(db.config.descriptors, manifest_path.string());
    db.config.types = typesFromJson(config, manifest_path.string());
    if (!(db.config.level >= 0 && db.config.level <= 3) || !validDistances(db.config.distances_m))
      throw core::InputError("level must be 0 to 3 and distances_m 1 to 8 values in (0, 100] m",
                             manifest_path.string());
    db.renderer = manifest.at("inputs").at("renderer").get<std::string>();
    for (const auto& file : manifest.at("views")) {
      const fs::path path = dir / file.get<std::string>();
      std::error_code ec;  // (a name too long throws from the plain exists(): a CI fuzz finding)
      if (!fs::exists(path, ec))
        throw core::InputError("view listed in the manifest is missing", path.string());
      db.views.push_back(viewFromJson(readJson(path), db.config.types, path.string()));
    }
  } catch (const json::exception& e) {
    throw core::InputError(core::str("not a view database manifest: ", e.what()),
                           manifest_path.string());
  }
  if (db.config.classes.size() < 2)
    throw core::InputError("a database needs at least two classes", manifest_path.string());
  requireEveryClass(db, manifest_path.string());
  for (const auto& v : db.views) db.objectClass(v.class_id);  // every view of a listed class
  return db;
}

PreprocessConfig atResolution(PreprocessConfig config, double voxel_m) {
  if (!(std::isfinite(voxel_m) && voxel_m > 0))
    throw core::InputError(
        core::str("the resolution must be a positive voxel size (got ", voxel_m, " m)"));
  config.normal_radius_m *= voxel_m / config.voxel_m;
  config.voxel_m = voxel_m;
  return config;
}

DescriptorConfig atResolution(DescriptorConfig config, double from_voxel_m, double to_voxel_m) {
  const double f = to_voxel_m / from_voxel_m;
  config.cluster_tolerance_m *= f;
  config.normal_radius_m *= f;
  return config;
}

ViewDatabase redescribe(const ViewDatabase& db, const PreprocessConfig& preprocess,
                        const DescriptorConfig& descriptors, double noise_m, std::uint64_t seed) {
  ViewDatabase out = db;
  out.config.preprocess = preprocess;
  out.config.descriptors = descriptors;
  core::parallelFor(out.views.size(), [&](std::size_t n) {
    DatabaseView& v = out.views[n];
    const fs::path path = db.dir / v.cloud;
    Points points = cloudPoints(core::readPcd(path));
    if (noise_m > 0) {
      core::Rng rng(seed, (std::uint64_t{2} << 40) | n);
      for (auto& p : points)
        p += (noise_m * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal())).cast<float>();
    }
    const PreparedCloud prepared = recognition::preprocess(points, preprocess, path.string());
    v.points = prepared.points.size();
    v.descriptors = describeAll(prepared, descriptors, out.config.types, path.string());
  });
  return out;
}

}  // namespace pipescan::recognition
