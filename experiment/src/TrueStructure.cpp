#include "pipescan/experiment/TrueStructure.hpp"

#include <algorithm>
#include <cmath>

#include "pipescan/core/Error.hpp"
#include "pipescan/core/Format.hpp"
#include "pipescan/core/OutputFolder.hpp"

namespace pipescan::experiment {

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

std::string structureHash(const sim::Scene& scene) {
  // Millimetres and milliradians, sorted: the same structure written in another order, with
  // other names or other water hashes the same.
  std::vector<std::string> lines;
  for (const auto& o : scene.objects) {
    const Eigen::Vector3d p = o.T_world_object.translation() * 1000.0;
    const Eigen::Matrix3d R = o.T_world_object.rotation();
    lines.push_back(core::str(o.model->class_id, " ", std::lround(p.x()), " ", std::lround(p.y()),
                              " ", std::lround(p.z()), " ", std::lround(1000 * R(0, 0)), " ",
                              std::lround(1000 * R(1, 1)), " ", std::lround(1000 * R(2, 2))));
  }
  std::sort(lines.begin(), lines.end());
  std::string all = core::str(scene.pipes.size(), " pipes\n");
  for (const auto& l : lines) all += l + "\n";
  return core::hex64(core::fnv1a(all));
}

std::string sceneProblem(const std::filesystem::path& file,
                         const std::filesystem::path& models_dir) {
  try {
    (void)sim::loadScene(file, models_dir);
    return "";
  } catch (const core::InputError& e) {
    std::string why = e.what();
    const std::string path = file.string();
    const std::string name = file.filename().string();
    for (auto at = why.find(path); at != std::string::npos; at = why.find(path, at + name.size()))
      why.replace(at, path.size(), name);
    return why;
  }
}

}  // namespace pipescan::experiment
