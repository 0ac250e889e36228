#include "Embree.hpp"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "pipescan/core/Error.hpp"

namespace pipescan::sim::embree {
namespace {

void onError(void*, RTCError code, const char* message) {
  // Embree reports programmer errors (bad buffers, wrong call order) this way.
  ::pipescan::core::detail::checkFailed(__FILE__, __LINE__,
                                        core::str("Embree error ", int(code), ": ", message));
}

// Sets every field of lane k of a 16-wide ray (the one place packet rays are filled).
void setLane(RTCRay16& ray, int k, const Eigen::Vector3f& org, const Eigen::Vector3f& dir,
             float tnear, float tfar) {
  ray.org_x[k] = org.x();
  ray.org_y[k] = org.y();
  ray.org_z[k] = org.z();
  ray.dir_x[k] = dir.x();
  ray.dir_y[k] = dir.y();
  ray.dir_z[k] = dir.z();
  ray.tnear[k] = tnear;
  ray.tfar[k] = tfar;
  ray.time[k] = 0.0f;
  ray.mask[k] = 0xFFFFFFFFu;
  ray.id[k] = static_cast<unsigned>(k);
  ray.flags[k] = 0;
}

}  // namespace

// Embree picks its kernels by the processor (SSE, AVX, AVX2 with FMA, AVX-512) and their hit
// distances and barycentrics differ in the last bits between them: the same scan on two
// machines gave other points. The SSE2 kernels exist on every x86-64 processor and cost about
// 5 % of a scan's time here, so every machine traces with them and computes the same bytes.
constexpr const char* kDeviceConfig = "isa=sse2";

Device::Device() : device_(rtcNewDevice(kDeviceConfig)) {
  if (!device_) throw std::runtime_error("cannot create an Embree device");
  rtcSetDeviceErrorFunction(device_, onError, nullptr);
}

Device::~Device() {
  rtcReleaseDevice(device_);
}

const Device& sharedDevice() {
  static const Device device;
  return device;
}

Scene::Scene(const Device& device) : device_(device), scene_(rtcNewScene(device.get())) {
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
}

Scene::~Scene() {
  rtcReleaseScene(scene_);
}

unsigned Scene::addMesh(const models::TriangleMesh& mesh) {
  RTCGeometry geometry = rtcNewGeometry(device_.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                               RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                               mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    std::memcpy(vertices + 3 * i, mesh.vertices[i].data(), 3 * sizeof(float));
  auto* indices = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                              3 * sizeof(unsigned), mesh.triangles.size()));
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
    std::memcpy(indices + 3 * i, mesh.triangles[i].data(), 3 * sizeof(unsigned));
  rtcCommitGeometry(geometry);
  const unsigned id = rtcAttachGeometry(scene_, geometry);
  rtcReleaseGeometry(geometry);
  return id;
}

void Scene::commit() {
  rtcCommitScene(scene_);
}

void intersectBatch(const Scene& scene, const Eigen::Vector3f* o, const Eigen::Vector3f* d,
                    std::size_t n, BatchHits& out) {
  for (auto* v : {&out.t, &out.ng_x, &out.ng_y, &out.ng_z, &out.u, &out.v}) v->resize(n);
  out.top.resize(n);
  out.prim.resize(n);
  RTCIntersectContext context;
  for (std::size_t base = 0; base < n; base += 16) {
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    for (int k = 0; k < 16; ++k) {
      const std::size_t i = base + k;
      const bool use = i < n && traceable(o[i], d[i]);
      valid[k] = use ? -1 : 0;
      const Eigen::Vector3f org = use ? o[i] : Eigen::Vector3f::Zero();
      const Eigen::Vector3f dir = use ? d[i] : Eigen::Vector3f::UnitZ();
      setLane(rh.ray, k, org, dir, 0.0f, std::numeric_limits<float>::infinity());
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect16(valid, scene.get(), &context, &rh);
    const int lanes = static_cast<int>(std::min<std::size_t>(16, n - base));
    for (int k = 0; k < lanes; ++k) {
      const std::size_t i = base + k;
      out.top[i] =
          valid[k] ? topId(rh.hit.geomID[k], rh.hit.instID[0][k]) : RTC_INVALID_GEOMETRY_ID;
      out.t[i] = rh.ray.tfar[k];
      out.ng_x[i] = rh.hit.Ng_x[k];
      out.ng_y[i] = rh.hit.Ng_y[k];
      out.ng_z[i] = rh.hit.Ng_z[k];
      out.prim[i] = rh.hit.primID[k];
      out.u[i] = rh.hit.u[k];
      out.v[i] = rh.hit.v[k];
    }
  }
}

void occludedBatch(const Scene& scene, const Eigen::Vector3f* o, const Eigen::Vector3f* d,
                   const float* tfar, std::size_t n, float tnear, bool* occluded) {
  RTCIntersectContext context;
  for (std::size_t base = 0; base < n; base += 16) {
    alignas(64) RTCRay16 ray;
    alignas(64) int valid[16];
    for (int k = 0; k < 16; ++k) {
      const std::size_t i = base + k;
      const bool use = i < n && tfar[i] > tnear && traceable(o[i], d[i]);
      valid[k] = use ? -1 : 0;
      const Eigen::Vector3f org = use ? o[i] : Eigen::Vector3f::Zero();
      const Eigen::Vector3f dir = use ? d[i] : Eigen::Vector3f::UnitZ();
      setLane(ray, k, org, dir, tnear, use ? tfar[i] : 0.0f);
    }
    rtcInitIntersectContext(&context);
    // Visibility rays start on scattered surface points, so they are not flagged coherent
    // (flagged, Embree 3.13.5 was seen to stall in rtcOccluded16 in the test suite).
    rtcOccluded16(valid, scene.get(), &context, &ray);
    // Embree sets tfar to -inf where something blocks the segment.
    for (int k = 0; k < 16 && base + k < n; ++k)
      occluded[base + k] = valid[k] && ray.tfar[k] < 0.0f;
  }
}

void setFlushDenormals() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

}  // namespace pipescan::sim::embree
