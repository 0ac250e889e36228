#pragma once

#include <map>
#include <mutex>
#include <vector>

#include "Embree.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/sim/scene/RayScene.hpp"

namespace pipescan::sim {

/// What a top-level geometry id stands for.
struct GeometryTruth {
  unsigned label = 0;
  unsigned instance = 0;
  Eigen::Matrix3d R_world_geometry = Eigen::Matrix3d::Identity();  ///< turns Ng into world
};

struct RayScene::Impl {
  const Scene& scene;
  const embree::Device& device = embree::sharedDevice();
  std::vector<std::unique_ptr<embree::Scene>> model_scenes;  // one per distinct model
  embree::Scene top;
  std::vector<GeometryTruth> truth;                  // by top-level geometry id
  std::vector<models::TriangleMesh> part_meshes;     // the scene's own (pipes, supports, tank)
  std::vector<const models::TriangleMesh*> mesh_of;  // by top-level id, in its own frame

  explicit Impl(const Scene& s) : scene(s), top(device) {}

  /// Smooth shading normals (models::cornerNormals) of each top-level geometry's triangles,
  /// computed on first use (one crease angle per scene; meshes shared by instances once).
  const std::vector<const std::vector<Eigen::Vector3f>*>& cornerNormals(double crease_rad) const;

  /// What a hit struck, by its top-level id (topId(); it must have hit).
  const GeometryTruth& truthOf(unsigned top_id) const {
    PIPESCAN_CHECK_LT(top_id, truth.size());
    return truth[top_id];
  }

  /// Ground truth and world normal of a hit (it must have hit).
  SurfaceHit resolve(const embree::Hit& hit, const Eigen::Vector3d& origin,
                     const Eigen::Vector3d& unit_dir) const;

 private:
  mutable std::mutex corner_mutex_;
  mutable double corner_crease_ = -1.0;
  mutable std::map<const models::TriangleMesh*, std::vector<Eigen::Vector3f>> corner_by_mesh_;
  mutable std::vector<const std::vector<Eigen::Vector3f>*> corner_of_;
};

}  // namespace pipescan::sim
