#pragma once

// RAII handles over the Embree 3 C API. Private to sim: no public header mentions Embree.

#include <embree3/rtcore.h>

#include <Eigen/Core>
#include <limits>

#include "pipescan/models/Mesh.hpp"

namespace pipescan::sim::embree {

class Device {
 public:
  Device();
  ~Device();
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;
  RTCDevice get() const { return device_; }

 private:
  RTCDevice device_;
};

/// A committed-on-demand scene of triangle meshes (the meshes are copied into Embree buffers).
class Scene {
 public:
  explicit Scene(const Device& device);
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  /// Adds a mesh; returns its geometry id (0, 1, 2, ... in call order).
  unsigned addMesh(const models::TriangleMesh& mesh);
  void commit();
  RTCScene get() const { return scene_; }

 private:
  const Device& device_;
  RTCScene scene_;
};

/// One ray-hit query with every field set (Embree reads them all; build-notes.md traps).
inline RTCRayHit makeRayHit(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                            float tnear = 0.0f,
                            float tfar = std::numeric_limits<float>::infinity()) {
  RTCRayHit rh;
  rh.ray.org_x = origin.x();
  rh.ray.org_y = origin.y();
  rh.ray.org_z = origin.z();
  rh.ray.dir_x = direction.x();
  rh.ray.dir_y = direction.y();
  rh.ray.dir_z = direction.z();
  rh.ray.tnear = tnear;
  rh.ray.tfar = tfar;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.Ng_x = rh.hit.Ng_y = rh.hit.Ng_z = 0.0f;
  rh.hit.u = rh.hit.v = 0.0f;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

/// Closest hit along a ray; geomID is RTC_INVALID_GEOMETRY_ID on a miss.
inline RTCRayHit intersect(const Scene& scene, RTCRayHit rh) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcIntersect1(scene.get(), &context, &rh);
  return rh;
}

/// Sets flush-to-zero and denormals-are-zero on the calling thread (Embree's advice).
void setFlushDenormals();

}  // namespace pipescan::sim::embree
