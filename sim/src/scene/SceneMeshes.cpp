#include "SceneMeshes.hpp"

#include <Eigen/Geometry>

#include "pipescan/core/Labels.hpp"
#include "pipescan/models/Builtin.hpp"

namespace pipescan::sim {
namespace {

models::TriangleMesh quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  models::TriangleMesh m;
  for (const auto& p : {a, b, c, d}) m.vertices.push_back(p.cast<float>());
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

}  // namespace

models::TriangleMesh cylinderBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                     double diameter_m) {
  models::TriangleMesh m = models::pipeMesh((b - a).norm(), diameter_m);
  const Eigen::Quaterniond q =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), (b - a).normalized());
  m.transform(q.toRotationMatrix(), a);
  return m;
}

models::TriangleMesh pipeWorldMesh(const ScenePipe& pipe) {
  return cylinderBetween(pipe.start_m, pipe.end_m, pipe.diameter_m);
}

models::TriangleMesh supportWorldMesh(const SceneSupport& s) {
  const Eigen::Vector3d base(s.position_m.x(), s.position_m.y(), 0.0);
  return cylinderBetween(base, base + Eigen::Vector3d(0, 0, s.height_m), s.diameter_m);
}

models::TriangleMesh objectWorldMesh(const SceneObject& object) {
  models::TriangleMesh m = object.model->mesh;
  m.transform(object.T_world_object.linear(), object.T_world_object.translation());
  return m;
}

models::TriangleMesh floorMesh(const Tank& tank) {
  const double x = 0.5 * tank.size_m.x(), y = 0.5 * tank.size_m.y();
  return quad({-x, -y, 0}, {x, -y, 0}, {x, y, 0}, {-x, y, 0});
}

models::TriangleMesh wallsMesh(const Tank& tank) {
  const double x = 0.5 * tank.size_m.x(), y = 0.5 * tank.size_m.y(), z = tank.size_m.z();
  models::TriangleMesh m;
  // Counter-clockwise seen from inside the tank.
  m.append(quad({-x, -y, 0}, {-x, -y, z}, {x, -y, z}, {x, -y, 0}));  // y = -y, faces +y
  m.append(quad({x, y, 0}, {x, y, z}, {-x, y, z}, {-x, y, 0}));      // y = +y, faces -y
  m.append(quad({-x, y, 0}, {-x, y, z}, {-x, -y, z}, {-x, -y, 0}));  // x = -x, faces +x
  m.append(quad({x, -y, 0}, {x, -y, z}, {x, y, z}, {x, y, 0}));      // x = +x, faces -x
  return m;
}

std::vector<LabelledMesh> sceneMeshes(const Scene& scene, bool with_tank) {
  std::vector<LabelledMesh> parts;
  for (const auto& o : scene.objects)
    parts.push_back({o.id, static_cast<unsigned>(o.model->class_id),
                     static_cast<unsigned>(o.instance), objectWorldMesh(o)});
  for (const auto& p : scene.pipes)
    parts.push_back(
        {p.name, core::kLabelPipe, static_cast<unsigned>(p.instance), pipeWorldMesh(p)});
  for (const auto& s : scene.supports)
    parts.push_back(
        {s.name, core::kLabelSupport, static_cast<unsigned>(s.instance), supportWorldMesh(s)});
  if (with_tank) {
    parts.push_back({"floor", core::kLabelFloor, 0, floorMesh(scene.tank)});
    if (scene.tank.walls) parts.push_back({"walls", core::kLabelWall, 0, wallsMesh(scene.tank)});
  }
  return parts;
}

}  // namespace pipescan::sim
