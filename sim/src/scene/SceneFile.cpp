#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <set>

#include "SceneCheck.hpp"
#include "YamlReader.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Rpy.hpp"
#include "pipescan/models/ModelFile.hpp"
#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan::sim {
namespace {

using core::InputError;
using core::str;

constexpr double kDeg = M_PI / 180.0;

// A unit vector orthogonal to `axis`, as close as possible to `preferred` (or `fallback` when
// `preferred` is nearly parallel to the axis).
Eigen::Vector3d orthogonalTo(const Eigen::Vector3d& axis, const Eigen::Vector3d& preferred,
                             const Eigen::Vector3d& fallback) {
  Eigen::Vector3d u = preferred - preferred.dot(axis) * axis;
  if (u.norm() < 0.1) u = fallback - fallback.dot(axis) * axis;
  return u.normalized();
}

// Rotation taking the model's port axis onto `target` while keeping the model's Z as close to
// the world's Z as it can (so valves stand upright), then turning it by `roll` about target.
Eigen::Matrix3d attachRotation(const Eigen::Vector3d& port_axis_model,
                               const Eigen::Vector3d& target_world, double roll_rad) {
  const Eigen::Vector3d a = port_axis_model.normalized(), t = target_world.normalized();
  const Eigen::Vector3d um = orthogonalTo(a, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
  const Eigen::Vector3d uw = orthogonalTo(t, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
  Eigen::Matrix3d model_frame, world_frame;
  model_frame << a, um, a.cross(um);
  world_frame << t, uw, t.cross(uw);
  return Eigen::AngleAxisd(roll_rad, t).toRotationMatrix() * world_frame * model_frame.transpose();
}

class SceneParser {
 public:
  SceneParser(const std::filesystem::path& file, ModelLibrary& library)
      : reader_(file.string()), file_(file), library_(library) {}

  Scene parse(const std::string& text) {
    const YAML::Node root = mapping(text, "a scene");
    reader_.allowKeys(root, {"name", "tank", "water", "objects", "pipes", "supports"}, "scene");
    scene_.file = file_;
    scene_.name = root["name"] ? reader_.text(root["name"], "name") : file_.stem().string();
    if (root["tank"]) parseTank(root["tank"]);
    if (root["water"]) parseWater(root["water"]);
    if (!root["objects"] || !root["objects"].IsSequence() || root["objects"].size() == 0)
      reader_.fail(root["objects"] ? root["objects"] : root, "a scene needs a list of objects");
    for (const auto& n : root["objects"]) parseObject(n);
    if (root["pipes"]) {
      if (!root["pipes"].IsSequence()) reader_.fail(root["pipes"], "pipes must be a list");
      for (const auto& n : root["pipes"]) parsePipe(n);
    }
    if (root["supports"]) {
      if (!root["supports"].IsSequence()) reader_.fail(root["supports"], "supports must be a list");
      for (const auto& n : root["supports"]) parseSupport(n);
    }
    // Instance ids: objects, then pipes, then supports, in file order.
    int next = 1;
    for (auto& o : scene_.objects) o.instance = next++;
    for (auto& p : scene_.pipes) p.instance = next++;
    for (auto& s : scene_.supports) s.instance = next++;
    checkScene(scene_);
    return std::move(scene_);
  }

  // A file holding only a scene's `water:` mapping, the keys of the scene format's.
  Water parseWaterFile(const std::string& text) {
    const YAML::Node root = mapping(text, "a water file");
    reader_.allowKeys(root, {"water"}, "water file");
    if (!root["water"]) reader_.fail(root, "a water file needs a water: mapping");
    parseWater(root["water"]);
    return scene_.water;
  }

 private:
  // The file's YAML, which must be a mapping; `what` names the file's kind in the error.
  YAML::Node mapping(const std::string& text, const char* what) const {
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw InputError(str("YAML syntax: ", e.msg), file_.string(), e.mark.line + 1);
    }
    if (!root.IsMap()) throw InputError(str(what, " must be a YAML mapping"), file_.string());
    return root;
  }

  void parseTank(const YAML::Node& n) {
    reader_.allowKeys(n, {"size", "walls"}, "tank");
    if (n["size"]) {
      scene_.tank.size_m = reader_.vector(n["size"], 3, "tank size");
      if ((scene_.tank.size_m.array() <= 0).any())
        reader_.fail(n["size"], "tank size must be positive");
    }
    if (n["walls"]) scene_.tank.walls = n["walls"].as<bool>();
  }

  void parseWater(const YAML::Node& n) {
    reader_.allowKeys(
        n,
        {"refractive_index", "attenuation_per_m", "scattering_per_m", "scattering_asymmetry",
         "forward_scatter_deg", "particles_per_litre", "particle_diameter_mm"},
        "water");
    Water& w = scene_.water;
    if (n["refractive_index"]) {
      w.refractive_index = reader_.number(n["refractive_index"], "refractive_index");
      if (w.refractive_index < 1.0)
        reader_.fail(n["refractive_index"], "refractive_index must be at least 1");
    }
    auto notNegative = [&](const char* key, double scale = 1.0) {
      const double v = reader_.number(n[key], key);
      if (v < 0) reader_.fail(n[key], str(key, " must not be negative"));
      return v * scale;
    };
    if (n["attenuation_per_m"]) {
      w.attenuation_per_m = notNegative("attenuation_per_m");
      // The murkiest harbour water measured is near 10 /m; at 100 /m the beam keeps e^-100
      // of itself over one metre, and a scan would hold no point.
      if (w.attenuation_per_m > 100.0)
        reader_.fail(n["attenuation_per_m"], "attenuation_per_m must be at most 100 (per metre)");
    }
    if (n["scattering_per_m"]) {
      w.scattering_per_m = notNegative("scattering_per_m");
      // c = a + b: the light scattered is part of the light the beam loses.
      if (w.scattering_per_m > w.attenuation_per_m)
        reader_.fail(
            n["scattering_per_m"],
            str("scattering_per_m (", w.scattering_per_m, ") must not exceed attenuation_per_m (",
                w.attenuation_per_m, "): c = absorption + scattering"));
    }
    if (n["scattering_asymmetry"]) {
      w.scattering_asymmetry = reader_.number(n["scattering_asymmetry"], "scattering_asymmetry");
      if (!(w.scattering_asymmetry > -1.0 && w.scattering_asymmetry < 1.0))
        reader_.fail(n["scattering_asymmetry"], "scattering_asymmetry must lie in (-1, 1)");
    }
    if (n["forward_scatter_deg"]) {
      const double deg = reader_.positive(n["forward_scatter_deg"], "forward_scatter_deg");
      if (deg > 45.0)
        reader_.fail(n["forward_scatter_deg"],
                     "forward_scatter_deg must be at most 45 (a small-angle law)");
      w.forward_scatter_rad = deg * M_PI / 180.0;
    }
    if (n["particles_per_litre"]) {
      w.particles_per_m3 = notNegative("particles_per_litre", 1000.0);
      // Past this the sheet is a wall of particles, not water with particles in it (and the
      // draws per scan would grow without bound).
      if (w.particles_per_m3 > 1e6)
        reader_.fail(n["particles_per_litre"], "particles_per_litre must be at most 1000");
    }
    if (n["particle_diameter_mm"]) {
      const double mm = reader_.positive(n["particle_diameter_mm"], "particle_diameter_mm");
      if (mm > 20.0)
        reader_.fail(n["particle_diameter_mm"], "particle_diameter_mm must be at most 20");
      w.particle_diameter_m = mm * 1e-3;
    }
  }

  std::shared_ptr<const models::Model> model(const YAML::Node& n) {
    try {
      if (n["model"]) return library_.catalogModel(reader_.text(n["model"], "model"));
      if (n["file"]) {
        std::optional<std::filesystem::path> sidecar;
        if (n["sidecar"]) sidecar = file_.parent_path() / reader_.text(n["sidecar"], "sidecar");
        return library_.fileModel(file_.parent_path() / reader_.text(n["file"], "file"), sidecar);
      }
    } catch (const InputError& e) {
      reader_.fail(n["model"] ? n["model"] : n["file"],
                   e.file().empty() ? e.reason() : str("model: ", e.what()));
    }
    reader_.fail(n, "an object needs 'model' (a catalog slug) or 'file' (a mesh)");
  }

  PortRef portRef(const YAML::Node& n, const char* what) {
    const std::string text = reader_.text(n, what);
    const auto dot = text.rfind('.');
    if (dot == std::string::npos)
      reader_.fail(n, str(what, " must be OBJECT.PORT, e.g. tee1.c (got '", text, "')"));
    const std::string object = text.substr(0, dot), port = text.substr(dot + 1);
    const auto it = object_index_.find(object);
    if (it == object_index_.end())
      reader_.fail(n, str("unknown object '", object, "' (objects must be listed before use)"));
    const auto& ports = scene_.objects[it->second].model->ports;
    for (std::size_t i = 0; i < ports.size(); ++i)
      if (ports[i].name == port) return {it->second, static_cast<int>(i)};
    std::string known;
    for (const auto& p : ports) known += (known.empty() ? "" : ", ") + p.name;
    reader_.fail(n, str("object '", object, "' has no port '", port, "' (ports: ", known, ")"));
  }

  void usePort(const PortRef& ref, const YAML::Node& at) {
    const auto [it, fresh] = used_ports_.insert({ref.object, ref.port});
    (void)it;
    if (!fresh) {
      const auto& o = scene_.objects[ref.object];
      reader_.fail(at, str("port ", o.id, ".", o.model->ports[ref.port].name,
                           " is used twice (one pipe per port)"));
    }
  }

  void parseObject(const YAML::Node& n) {
    reader_.allowKeys(n, {"id", "model", "file", "sidecar", "position", "rotation_deg", "attach"},
                      "object");
    SceneObject o;
    o.line = n.Mark().line + 1;
    if (!n["id"]) reader_.fail(n, "an object needs an id");
    o.id = reader_.text(n["id"], "id");
    if (object_index_.count(o.id))
      reader_.fail(n["id"], str("object id '", o.id, "' is used twice"));
    o.model = model(n);
    o.source = n["model"] ? n["model"].as<std::string>() : n["file"].as<std::string>();
    if (n["attach"] && (n["position"] || n["rotation_deg"]))
      reader_.fail(n, "give either attach or position/rotation_deg, not both");
    if (n["attach"]) {
      attach(o, n["attach"]);
    } else {
      if (!n["position"]) reader_.fail(n, str("object '", o.id, "' needs a position or attach"));
      Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
      if (n["rotation_deg"]) rpy = reader_.vector(n["rotation_deg"], 3, "rotation_deg") * kDeg;
      o.T_world_object.linear() = core::rotationFromRpy(rpy.x(), rpy.y(), rpy.z());
      o.T_world_object.translation() = reader_.vector(n["position"], 3, "position");
      object_index_[o.id] = static_cast<int>(scene_.objects.size());
      scene_.objects.push_back(std::move(o));
    }
  }

  // Places `o` so that its port faces the given port of an earlier object, a pipe between.
  void attach(SceneObject& o, const YAML::Node& n) {
    reader_.allowKeys(n, {"port", "to", "pipe_length", "roll_deg"}, "attach");
    if (!n["port"] || !n["to"] || !n["pipe_length"])
      reader_.fail(n, "attach needs port, to and pipe_length");
    const std::string port_name = reader_.text(n["port"], "attach port");
    int port = -1;
    for (std::size_t i = 0; i < o.model->ports.size(); ++i)
      if (o.model->ports[i].name == port_name) port = static_cast<int>(i);
    if (port < 0) reader_.fail(n["port"], str("model has no port '", port_name, "'"));
    const PortRef to = portRef(n["to"], "attach to");
    const double length = reader_.positive(n["pipe_length"], "pipe_length");
    const double roll = n["roll_deg"] ? reader_.number(n["roll_deg"], "roll_deg") * kDeg : 0.0;
    const SceneObject& other = scene_.objects[to.object];
    const Eigen::Vector3d p_other = other.portPosition(to.port), a_other = other.portAxis(to.port);
    const models::Port& mine = o.model->ports[port];
    o.T_world_object.linear() = attachRotation(mine.axis, -a_other, roll);
    o.T_world_object.translation() =
        p_other + length * a_other - o.T_world_object.linear() * mine.position_m;
    object_index_[o.id] = static_cast<int>(scene_.objects.size());
    scene_.objects.push_back(std::move(o));
    const PortRef from{static_cast<int>(scene_.objects.size()) - 1, port};
    addPipe(str(scene_.objects.back().id, "-attach"), to, from, std::nullopt, n);
  }

  void addPipe(const std::string& name, const PortRef& from, const PortRef& to,
               std::optional<double> free_length, const YAML::Node& at) {
    usePort(from, at);
    ScenePipe p;
    p.name = name;
    p.line = at.Mark().line + 1;
    p.from = from;
    const SceneObject& a = scene_.objects[from.object];
    p.start_m = a.portPosition(from.port);
    const double d_from = a.model->ports[from.port].pipe_diameter_m;
    if (std::abs(d_from - p.diameter_m) > 5e-4)
      reader_.fail(at, str("diameter mismatch: port ", a.id, ".", a.model->ports[from.port].name,
                           " takes ", d_from * 1e3, " mm, pipes are ", p.diameter_m * 1e3, " mm"));
    if (free_length) {
      p.end_m = p.start_m + *free_length * a.portAxis(from.port);
    } else {
      usePort(to, at);
      p.to = to;
      const SceneObject& b = scene_.objects[to.object];
      p.end_m = b.portPosition(to.port);
      const double d_to = b.model->ports[to.port].pipe_diameter_m;
      if (std::abs(d_to - d_from) > 5e-4)
        reader_.fail(at,
                     str("diameter mismatch: ", d_from * 1e3, " mm and ", d_to * 1e3, " mm ports"));
      checkFacing(a, from.port, b, to.port, at);
    }
    scene_.pipes.push_back(p);
  }

  void checkFacing(const SceneObject& a, int pa, const SceneObject& b, int pb,
                   const YAML::Node& at) {
    const Eigen::Vector3d d = b.portPosition(pb) - a.portPosition(pa);
    const double length = d.norm();
    const Eigen::Vector3d axis_a = a.portAxis(pa), axis_b = b.portAxis(pb);
    if (!(length > 1e-4)) reader_.fail(at, "pipe has zero length (the two ports touch)");
    const double off_axis = (d - d.dot(axis_a) * axis_a).norm();
    // 1 mm off the axis or 0.5 degree between axes is beyond any real fitting's play.
    if (d.dot(axis_a) <= 0 || off_axis > 1e-3 || axis_a.dot(-axis_b) < std::cos(0.5 * kDeg))
      reader_.fail(at, str("ports ", a.id, ".", a.model->ports[pa].name, " and ", b.id, ".",
                           b.model->ports[pb].name, " are not collinear and facing (",
                           off_axis * 1e3, " mm off axis, axes at ",
                           std::acos(std::clamp(axis_a.dot(-axis_b), -1.0, 1.0)) / kDeg, " deg)"));
  }

  void parsePipe(const YAML::Node& n) {
    reader_.allowKeys(n, {"name", "from", "to", "length"}, "pipe");
    if (!n["from"]) reader_.fail(n, "a pipe needs from: OBJECT.PORT");
    if (n["to"] && n["length"])
      reader_.fail(n, "give a pipe either to (a port) or length (a free end)");
    if (!n["to"] && !n["length"])
      reader_.fail(n, "a pipe needs to (a port) or length (a free end)");
    const std::string name =
        n["name"] ? reader_.text(n["name"], "name") : str("pipe", scene_.pipes.size() + 1);
    const PortRef from = portRef(n["from"], "from");
    if (n["to"])
      addPipe(name, from, portRef(n["to"], "to"), std::nullopt, n);
    else
      addPipe(name, from, {}, reader_.positive(n["length"], "length"), n);
  }

  void parseSupport(const YAML::Node& n) {
    reader_.allowKeys(n, {"name", "position", "height", "diameter"}, "support");
    SceneSupport s;
    s.line = n.Mark().line + 1;
    s.name =
        n["name"] ? reader_.text(n["name"], "name") : str("support", scene_.supports.size() + 1);
    if (!n["position"] || !n["height"])
      reader_.fail(n, "a support needs position [x, y] and height");
    s.position_m = reader_.vector(n["position"], 2, "support position");
    s.height_m = reader_.positive(n["height"], "support height");
    if (n["diameter"]) s.diameter_m = reader_.positive(n["diameter"], "support diameter");
    scene_.supports.push_back(s);
  }

  Reader reader_;
  std::filesystem::path file_;
  ModelLibrary& library_;
  Scene scene_;
  std::map<std::string, int> object_index_;
  std::set<std::pair<int, int>> used_ports_;
};

}  // namespace

Eigen::Vector3d SceneObject::portPosition(std::size_t port) const {
  return T_world_object * model->ports.at(port).position_m;
}

Eigen::Vector3d SceneObject::portAxis(std::size_t port) const {
  return T_world_object.linear() * model->ports.at(port).axis;
}

ModelLibrary::ModelLibrary(std::filesystem::path models_dir) : dir_(std::move(models_dir)) {}

std::shared_ptr<const models::Model> ModelLibrary::catalogModel(const std::string& slug) {
  if (const auto it = cache_.find(slug); it != cache_.end()) return it->second;
  if (!catalog_read_) {
    catalog_ = models::readCatalog(dir_);
    catalog_read_ = true;
  }
  for (const auto& e : catalog_)
    if (e.slug == slug)
      return cache_[slug] = std::make_shared<models::Model>(models::loadModel(dir_ / e.file));
  std::string known;
  for (const auto& e : catalog_) known += (known.empty() ? "" : ", ") + e.slug;
  throw InputError(str("unknown model '", slug, "' (catalog: ", known, ")"));
}

std::shared_ptr<const models::Model> ModelLibrary::fileModel(
    const std::filesystem::path& mesh, const std::optional<std::filesystem::path>& sidecar) {
  // A ':' cannot start a path component here, so it separates the two names safely.
  const std::string key = "file:" + mesh.string() + "|" + (sidecar ? sidecar->string() : "");
  if (const auto it = cache_.find(key); it != cache_.end()) return it->second;
  return cache_[key] = std::make_shared<models::Model>(models::loadModel(mesh, sidecar));
}

Scene parseScene(const std::string& yaml_text, const std::filesystem::path& file,
                 ModelLibrary& library) {
  return translateYamlErrors(file.string(),
                             [&] { return SceneParser(file, library).parse(yaml_text); });
}

Water loadWater(const std::filesystem::path& file) {
  core::checkInputFile(file);
  ModelLibrary library(file.parent_path());  // never asked for a model
  return translateYamlErrors(file.string(), [&] {
    return SceneParser(file, library).parseWaterFile(core::readFile(file));
  });
}

Scene loadScene(const std::filesystem::path& file, const std::filesystem::path& models_dir) {
  core::checkInputFile(file);  // a regular file within the size limit, named in the error
  ModelLibrary library(models_dir);
  return parseScene(core::readFile(file), file, library);
}

}  // namespace pipescan::sim
