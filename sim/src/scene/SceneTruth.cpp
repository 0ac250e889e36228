#include <cmath>

#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan::sim {

std::vector<ObjectTruth> objectTruth(const Scene& scene) {
  std::vector<ObjectTruth> truth;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    ObjectTruth t;
    t.instance = o.instance;
    t.class_id = o.model->class_id;
    t.id = o.id;
    t.T_world_object = o.T_world_object;
    std::vector<Eigen::Vector3d> axes;
    for (const auto& p : scene.pipes)
      for (const PortRef& r : {p.from, p.to})
        if (r.object == static_cast<int>(i)) {
          axes.push_back(o.portAxis(r.port));
          t.pipe_instances.push_back(p.instance);
        }
    t.connected_pipes = static_cast<int>(axes.size());
    for (std::size_t a = 0; a < axes.size(); ++a)
      for (std::size_t b = a + 1; b < axes.size(); ++b)
        t.collinear = t.collinear || std::abs(axes[a].dot(axes[b])) > 0.999;
    t.group = core::connectivityGroup(t.connected_pipes, t.collinear);
    truth.push_back(t);
  }
  return truth;
}

}  // namespace pipescan::sim
