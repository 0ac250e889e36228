#include "pipescan/sim/scene/RandomScene.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "pipescan/core/Error.hpp"
#include "pipescan/core/Random.hpp"
#include "pipescan/models/Builtin.hpp"
#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan::sim {
namespace {

constexpr double kMinClearanceM = 0.05;  // between the floor and the structure's underside

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  std::string s = buf;
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

struct PlannedObject {
  std::string id, slug;
  // Root: position and yaw. Others: attachment.
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw_deg = 0;
  std::string port, to;
  double pipe_length = 0, roll_deg = 0;
};

struct PlannedSupport {
  Eigen::Vector2d position;
  double height;
};

std::string emit(std::uint64_t seed, const RandomSceneConfig& c,
                 const std::vector<PlannedObject>& objects,
                 const std::vector<PlannedSupport>& supports) {
  YAML::Emitter out;
  out << YAML::Comment("pipescan random structure, seed " + std::to_string(seed));
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << "random-" + std::to_string(seed);
  out << YAML::Key << "tank" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "size" << YAML::Value << YAML::Flow << YAML::BeginSeq << num(c.tank_m.x())
      << num(c.tank_m.y()) << num(c.tank_m.z()) << YAML::EndSeq;
  out << YAML::EndMap;
  out << YAML::Key << "objects" << YAML::Value << YAML::BeginSeq;
  for (const auto& o : objects) {
    out << YAML::BeginMap << YAML::Key << "id" << YAML::Value << o.id;
    out << YAML::Key << "model" << YAML::Value << o.slug;
    if (o.to.empty()) {
      out << YAML::Key << "position" << YAML::Value << YAML::Flow << YAML::BeginSeq
          << num(o.position.x()) << num(o.position.y()) << num(o.position.z()) << YAML::EndSeq;
      out << YAML::Key << "rotation_deg" << YAML::Value << YAML::Flow << YAML::BeginSeq << "0"
          << "0" << num(o.yaw_deg) << YAML::EndSeq;
    } else {
      out << YAML::Key << "attach" << YAML::Value << YAML::Flow << YAML::BeginMap;
      out << YAML::Key << "port" << YAML::Value << o.port;
      out << YAML::Key << "to" << YAML::Value << o.to;
      out << YAML::Key << "pipe_length" << YAML::Value << num(o.pipe_length);
      out << YAML::Key << "roll_deg" << YAML::Value << num(o.roll_deg);
      out << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  if (!supports.empty()) {
    out << YAML::Key << "supports" << YAML::Value << YAML::BeginSeq;
    for (const auto& s : supports) {
      out << YAML::Flow << YAML::BeginMap;
      out << YAML::Key << "position" << YAML::Value << YAML::Flow << YAML::BeginSeq
          << num(s.position.x()) << num(s.position.y()) << YAML::EndSeq;
      out << YAML::Key << "height" << YAML::Value << num(s.height);
      out << YAML::Key << "diameter" << YAML::Value << "0.04";
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

int pickClass(core::Rng& rng, const std::array<double, 6>& weights, bool need_two_ports) {
  double total = 0;
  for (int i = 0; i < 6; ++i)
    if (!(need_two_ports && i + 1 == models::kRSocket)) total += weights[i];
  double u = rng.uniform() * total;
  for (int i = 0; i < 6; ++i) {
    if (need_two_ports && i + 1 == models::kRSocket) continue;
    if (u < weights[i]) return i + 1;
    u -= weights[i];
  }
  return 6;
}

// The structure's extent must fit the requested box (it is centred afterwards), leaving
// room under it for legs.
bool fits(const Scene& scene, const RandomSceneConfig& c) {
  const Eigen::Vector3d extent = scene.structureBounds().sizes();
  return extent.x() <= c.size_m.x() && extent.y() <= c.size_m.y() &&
         extent.z() <= c.size_m.z() - kMinClearanceM - 0.001;
}

// Attaches objects to random free ports until the plan has c.objects or attempts run out.
void growStructure(core::Rng& rng, const RandomSceneConfig& c, ModelLibrary& library,
                   std::uint64_t seed, std::vector<PlannedObject>& plan, Scene& scene) {
  const std::filesystem::path name = "random.yaml";
  const int max_attempts = 20 * c.objects;
  for (int attempt = 0; attempt < max_attempts && static_cast<int>(plan.size()) < c.objects;
       ++attempt) {
    std::vector<std::pair<int, int>> free;
    for (std::size_t i = 0; i < scene.objects.size(); ++i)
      for (std::size_t p = 0; p < scene.objects[i].model->ports.size(); ++p) {
        bool used = false;
        for (const auto& pipe : scene.pipes)
          used = used || (pipe.from.object == int(i) && pipe.from.port == int(p)) ||
                 (pipe.to.object == int(i) && pipe.to.port == int(p));
        if (!used) free.push_back({int(i), int(p)});
      }
    if (free.empty()) return;
    const auto [obj, port] = free[rng.below(free.size())];
    const int remaining = c.objects - static_cast<int>(plan.size());
    // A leaf (R-Socket) ends a branch: avoid it while the structure could run out of ports.
    const bool need_two = free.size() <= 1 && remaining > 1;
    const auto info = *models::findBuiltin(pickClass(rng, c.class_weights, need_two));
    const auto new_model = models::buildBuiltin(info.class_id);
    PlannedObject o;
    o.id = "o" + std::to_string(plan.size() + 1);
    o.slug = info.slug;
    o.port = new_model.ports[rng.below(new_model.ports.size())].name;
    o.to = scene.objects[obj].id + "." + scene.objects[obj].model->ports[port].name;
    o.pipe_length = std::round(rng.uniform(c.min_pipe_m, c.max_pipe_m) * 100.0) / 100.0;
    o.roll_deg = 90.0 * static_cast<double>(rng.below(4));
    plan.push_back(o);
    try {
      Scene candidate = parseScene(emit(seed, c, plan, {}), name, library);
      if (!fits(candidate, c)) throw core::InputError("does not fit the size box");
      scene = std::move(candidate);
    } catch (const core::InputError&) {
      plan.pop_back();  // overlapping, crossing or too large: draw another placement
    }
  }
}

}  // namespace

std::string randomSceneYaml(std::uint64_t seed, const RandomSceneConfig& c,
                            const std::filesystem::path& models_dir) {
  if (c.objects < 1 || c.objects > 40)
    throw core::InputError(core::str("--objects must be 1 to 40 (got ", c.objects, ")"));
  if (!(c.min_pipe_m > 0 && c.max_pipe_m >= c.min_pipe_m))
    throw core::InputError(core::str("pipe lengths must satisfy 0 < --min-pipe <= --max-pipe (got ",
                                     c.min_pipe_m, " and ", c.max_pipe_m, " m)"));
  double weight_sum = 0;
  for (double w : c.class_weights) {
    if (!(w >= 0)) throw core::InputError("--classes: class weights must not be negative");
    weight_sum += w;
  }
  if (!(weight_sum > 0))
    throw core::InputError("--classes: at least one class weight must be positive");

  core::Rng rng(seed, 0x5CE4E);
  ModelLibrary library(models_dir);
  const std::filesystem::path name = "random.yaml";
  std::vector<PlannedObject> plan;
  Scene scene;
  // A structure can grow into a dead end (every free port points out of the box): start
  // again, drawing on from the same stream, so the result still depends on the seed alone.
  constexpr int kRestarts = 20;
  for (int restart = 0; restart < kRestarts; ++restart) {
    plan.clear();
    PlannedObject root;
    root.id = "o1";
    root.slug = models::findBuiltin(pickClass(rng, c.class_weights, c.objects > 1))->slug;
    root.position = {0, 0, 0.5 * c.tank_m.z()};  // moved once the structure is grown
    root.yaw_deg = 90.0 * static_cast<double>(rng.below(4));
    plan.push_back(root);
    scene = parseScene(emit(seed, c, plan, {}), name, library);
    if (!fits(scene, c)) throw core::InputError("the first object does not fit the size box");
    growStructure(rng, c, library, seed, plan, scene);
    if (static_cast<int>(plan.size()) == c.objects) break;
  }
  if (static_cast<int>(plan.size()) < c.objects)
    // What was asked for does not fit (pipes longer than the box, too many objects): the
    // input's fault, named by its options.
    throw core::InputError(core::str("could place only ", plan.size(), " of ", c.objects,
                                     " objects with pipes of ", c.min_pipe_m, " to ", c.max_pipe_m,
                                     " m in a box of ", c.size_m.x(), " x ", c.size_m.y(), " x ",
                                     c.size_m.z(),
                                     " m: ask for fewer --objects, a larger --size "
                                     "or shorter pipes (--min-pipe, --max-pipe)"));

  // Centre the structure on x = y = 0 and stand it above the floor, room left for legs.
  const auto box = scene.structureBounds();
  // 1 mm below the box top leaves room for rounding the root position to millimetres.
  const double bottom = std::clamp(0.25, kMinClearanceM, c.size_m.z() - box.sizes().z() - 0.001);
  plan[0].position -= Eigen::Vector3d(box.center().x(), box.center().y(), box.min().z() - bottom);
  plan[0].position = (plan[0].position * 1000.0).array().round() / 1000.0;
  scene = parseScene(emit(seed, c, plan, {}), name, library);

  // Legs under the lowest horizontal pipes, each kept only if the scene still validates.
  std::vector<PlannedSupport> supports;
  std::vector<const ScenePipe*> horizontal;
  for (const auto& p : scene.pipes)
    if (std::abs(p.end_m.z() - p.start_m.z()) < 1e-6 && p.length() > 0.1) horizontal.push_back(&p);
  std::stable_sort(
      horizontal.begin(), horizontal.end(),
      [](const ScenePipe* a, const ScenePipe* b) { return a->start_m.z() < b->start_m.z(); });
  for (const ScenePipe* p : horizontal) {
    if (static_cast<int>(supports.size()) >= c.max_supports) break;
    const Eigen::Vector3d mid = 0.5 * (p->start_m + p->end_m);
    supports.push_back({{std::round(mid.x() * 1000) / 1000, std::round(mid.y() * 1000) / 1000},
                        std::round((mid.z() - 0.5 * p->diameter_m) * 1000) / 1000});
    try {
      parseScene(emit(seed, c, plan, supports), name, library);
    } catch (const core::InputError&) {
      supports.pop_back();
    }
  }
  return emit(seed, c, plan, supports);
}

}  // namespace pipescan::sim
