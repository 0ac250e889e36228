#include "pipescan/experiment/TrueStructure.hpp"

#include "pipescan/core/Error.hpp"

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
