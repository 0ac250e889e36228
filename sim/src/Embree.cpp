#include "Embree.hpp"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <cstring>
#include <stdexcept>

#include "pipescan/core/Error.hpp"

namespace pipescan::sim::embree {
namespace {

void onError(void*, RTCError code, const char* message) {
  // Embree reports programmer errors (bad buffers, wrong call order) this way.
  ::pipescan::core::detail::checkFailed(__FILE__, __LINE__,
                                        core::str("Embree error ", int(code), ": ", message));
}

}  // namespace

Device::Device() : device_(rtcNewDevice(nullptr)) {
  if (!device_) throw std::runtime_error("cannot create an Embree device");
  rtcSetDeviceErrorFunction(device_, onError, nullptr);
}

Device::~Device() {
  rtcReleaseDevice(device_);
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

void setFlushDenormals() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

}  // namespace pipescan::sim::embree
