#pragma once

#include <Eigen/Core>
#include <limits>
#include <memory>

#include "pipescan/sim/scene/Scene.hpp"

namespace pipescan::sim {

/// Where a ray met the scene, and the ground truth of what it met.
struct SurfaceHit {
  bool hit = false;
  double distance_m = std::numeric_limits<double>::infinity();  ///< along the unit direction
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();            ///< world
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< world, unit, facing the ray's origin
  unsigned label = 0;     ///< core::Label: class id 1..6, pipe, support, floor, wall
  unsigned instance = 0;  ///< object / pipe / support instance id; 0 for floor and walls
};

/// A scene assembled into Embree 3: each model mesh once, instanced per object; pipes,
/// supports, floor and walls as world meshes. Thread-safe for queries after construction.
class RayScene {
 public:
  explicit RayScene(const Scene& scene);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  /// Closest hit of the ray origin + t dir, t in [tnear, tfar]; dir need not be unit.
  SurfaceHit intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                       double tnear = 0.0,
                       double tfar = std::numeric_limits<double>::infinity()) const;
  /// True when anything lies on the segment origin + t dir, t in [tnear, tfar].
  bool occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tnear,
                double tfar) const;

  const Scene& scene() const;
  /// The Embree handles, for the scanner's packet tracing (sim-internal).
  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace pipescan::sim
