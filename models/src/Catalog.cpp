#include "pipescan/models/Catalog.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "Rounding.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/models/Builtin.hpp"
#include "pipescan/models/ModelFile.hpp"

namespace pipescan::models {
std::vector<Model> generateBuiltinCatalog(const std::filesystem::path& dir) {
  std::vector<Model> models;
  for (const auto& info : builtinModels()) {
    models.push_back(buildBuiltin(info.class_id));
    writeModelGlb(models.back(), dir / (std::string(info.slug) + ".glb"));
  }
  writeCatalog(models, dir);
  return models;
}

void writeCatalog(const std::vector<Model>& models, const std::filesystem::path& dir) {
  nlohmann::json list = nlohmann::json::array();
  for (const Model& m : models) {
    nlohmann::json entry = modelMetadata(m, false);
    const Bounds b = bounds(m.mesh);
    const Eigen::Vector3d size = b.size(), centre = b.center();
    entry["file"] = m.slug + ".glb";
    entry["size_m"] = {roundMicro(size.x()), roundMicro(size.y()), roundMicro(size.z())};
    // The axis-aligned box in the model frame (the origin is where the port axes meet, not
    // the box's centre): what a crop of the object must hold.
    entry["bounds_center_m"] = {roundMicro(centre.x()), roundMicro(centre.y()),
                                roundMicro(centre.z())};
    entry["triangles"] = m.mesh.triangles.size();
    list.push_back(entry);
  }
  const nlohmann::json catalog = {
      {"format", "pipescan-model-catalog"},
      {"version", 1},
      {"frame",
       "model frame: metres, Z up, origin where the port axes meet; .glb files hold "
       "glTF's Y-up axes: (x, y, z) = (x_gltf, -z_gltf, y_gltf)"},
      {"pipe", {{"outer_diameter_m", kPipeDiameterM}}},
      {"models", list}};
  core::writeFileAtomic(dir / "catalog.json", catalog.dump(2) + "\n");
}

std::vector<CatalogEntry> readCatalog(const std::filesystem::path& dir) {
  const auto path = dir / "catalog.json";
  const std::string text = core::readFile(path);
  std::vector<CatalogEntry> entries;
  try {
    const auto j = nlohmann::json::parse(text);
    if (j.value("format", "") != "pipescan-model-catalog")
      throw core::InputError("not a pipescan model catalog (format key)", path.string());
    for (const auto& m : j.at("models")) {
      CatalogEntry e;
      e.class_id = m.at("class_id").get<int>();
      e.slug = m.at("slug").get<std::string>();
      e.name = m.at("name").get<std::string>();
      e.file = m.at("file").get<std::string>();
      const auto s = m.at("size_m").get<std::vector<double>>();
      if (s.size() == 3) e.size_m = {s[0], s[1], s[2]};
      const auto c = m.value("bounds_center_m", std::vector<double>{0, 0, 0});
      if (c.size() == 3) e.bounds_center_m = {c[0], c[1], c[2]};
      e.triangles = m.value("triangles", std::size_t{0});
      for (const auto& p : m.at("ports")) {
        const auto pos = p.at("position_m").get<std::vector<double>>();
        const auto axis = p.at("axis").get<std::vector<double>>();
        if (pos.size() != 3 || axis.size() != 3)
          throw core::InputError(core::str("model ", e.slug, ": port vectors need 3 numbers"),
                                 path.string());
        e.ports.push_back({p.at("name").get<std::string>(),
                           {pos[0], pos[1], pos[2]},
                           Eigen::Vector3d(axis[0], axis[1], axis[2]).normalized(),
                           p.at("pipe_diameter_m").get<double>()});
      }
      entries.push_back(std::move(e));
    }
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(core::str("malformed catalog (", e.what(), ")"), path.string());
  }
  return entries;
}

Model loadCatalogModel(const std::filesystem::path& dir, const std::string& slug) {
  for (const auto& e : readCatalog(dir))
    if (e.slug == slug) return loadModel(dir / e.file);
  throw core::InputError(core::str("no model '", slug, "' in the catalog"),
                         (dir / "catalog.json").string());
}

}  // namespace pipescan::models
