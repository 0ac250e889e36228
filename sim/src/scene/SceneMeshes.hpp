#pragma once

// World-space meshes of a scene's parts, shared by the ray scene, the glTF export and pictures.

#include <vector>

#include "pipescan/models/Mesh.hpp"
#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan::sim {

/// A capped cylinder between two world points.
models::TriangleMesh cylinderBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                     double diameter_m);
models::TriangleMesh pipeWorldMesh(const ScenePipe& pipe);
models::TriangleMesh supportWorldMesh(const SceneSupport& support);
models::TriangleMesh objectWorldMesh(const SceneObject& object);
/// The floor (a quad at z = 0 facing up) and the walls (quads facing into the tank).
models::TriangleMesh floorMesh(const Tank& tank);
models::TriangleMesh wallsMesh(const Tank& tank);

/// Every part of a scene as a labelled world mesh.
struct LabelledMesh {
  std::string name;
  unsigned label = 0;
  unsigned instance = 0;
  models::TriangleMesh mesh;
};
std::vector<LabelledMesh> sceneMeshes(const Scene& scene, bool with_tank);

}  // namespace pipescan::sim
