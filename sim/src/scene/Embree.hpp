#pragma once

// RAII handles over the Embree 3 C API. Private to sim: no public header mentions Embree.

#include <embree3/rtcore.h>

#include <Eigen/Core>
#include <limits>
#include <vector>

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

/// The process's Embree device: Embree wants one per application (its thread pool and kernel
/// selection are per device).
const Device& sharedDevice();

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

/// One ray-hit query with every field set (Embree reads them all; docs/building.md).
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

/// Farthest a ray may start from the world origin, m. Embree's BVH asserts (abort) on rays that
/// are not finite; a ray from farther than this (a pose of 1e300 m) is a miss instead, and the
/// options and files that set poses refuse such values before they get here.
inline constexpr float kMaxRayCoordinate = 1e5f;

/// Whether Embree may be given this ray: finite, from within kMaxRayCoordinate, a direction.
inline bool traceable(const Eigen::Vector3f& org, const Eigen::Vector3f& dir) {
  return org.allFinite() && dir.allFinite() && org.cwiseAbs().maxCoeff() <= kMaxRayCoordinate &&
         dir.squaredNorm() > 0.0f;
}

/// Closest hit along a ray; geomID is RTC_INVALID_GEOMETRY_ID on a miss.
inline RTCRayHit intersect(const Scene& scene, RTCRayHit rh) {
  if (!traceable({rh.ray.org_x, rh.ray.org_y, rh.ray.org_z},
                 {rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z}) ||
      !(rh.ray.tnear <= rh.ray.tfar))
    return rh;  // the miss it was initialised as
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcIntersect1(scene.get(), &context, &rh);
  return rh;
}

/// What a hit struck in the top scene: the instance, or a mesh of the top scene itself.
inline unsigned topId(unsigned geom, unsigned inst) {
  return inst != RTC_INVALID_GEOMETRY_ID ? inst : geom;
}

/// One ray's closest hit, as RayScene's single queries resolve it.
struct Hit {
  float t = 0.0f;                           ///< distance along the (unit) direction
  unsigned geom = RTC_INVALID_GEOMETRY_ID;  ///< geometry id (in the instanced scene if inst is set)
  unsigned inst = RTC_INVALID_GEOMETRY_ID;  ///< instance id in the top scene
  float ng[3] = {0, 0, 0};                  ///< unnormalised geometric normal (instance frame)
  bool hit() const { return geom != RTC_INVALID_GEOMETRY_ID; }
  unsigned top() const { return topId(geom, inst); }  ///< what it struck (topId)
};

/// The closest hits of a batch of rays as arrays, one entry per ray (the layout the vectorised
/// passes over a fan read).
struct BatchHits {
  std::vector<float> t;                 ///< distance along the (unit) direction
  std::vector<unsigned> top;            ///< topId(), RTC_INVALID_GEOMETRY_ID where no hit
  std::vector<float> ng_x, ng_y, ng_z;  ///< unnormalised geometric normal (instance frame)
  std::vector<unsigned> prim;           ///< the triangle struck, in its mesh
  std::vector<float> u, v;              ///< its barycentric coordinates there (Embree's)
};

/// Closest hits of n rays, traced as coherent 16-wide packets (the fast path for a fan).
/// Directions must be unit; rays with a zero direction are skipped (no hit). `out` is sized n.
void intersectBatch(const Scene& scene, const Eigen::Vector3f* origins,
                    const Eigen::Vector3f* directions, std::size_t n, BatchHits& out);

/// Occlusion of n segments origin + t dir, t in (tnear, tfar[i]), as 16-wide packets.
void occludedBatch(const Scene& scene, const Eigen::Vector3f* origins,
                   const Eigen::Vector3f* directions, const float* tfar, std::size_t n, float tnear,
                   bool* occluded);

/// Sets flush-to-zero and denormals-are-zero on the calling thread (Embree's advice).
void setFlushDenormals();

}  // namespace pipescan::sim::embree
