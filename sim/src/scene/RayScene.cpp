#include "pipescan/sim/scene/RayScene.hpp"

#include "RaySceneImpl.hpp"
#include "SceneMeshes.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Labels.hpp"

namespace pipescan::sim {

SurfaceHit RayScene::Impl::resolve(const embree::Hit& hit, const Eigen::Vector3d& origin,
                                   const Eigen::Vector3d& unit_dir) const {
  const GeometryTruth& g = truthOf(hit.top());
  SurfaceHit h;
  h.hit = true;
  h.distance_m = hit.t;
  h.point_m = origin + h.distance_m * unit_dir;
  // Embree's Ng is unnormalised and, for instances, in the instance's frame.
  h.normal = (g.R_world_geometry * Eigen::Vector3d(hit.ng[0], hit.ng[1], hit.ng[2])).normalized();
  if (h.normal.dot(unit_dir) > 0) h.normal = -h.normal;
  h.label = g.label;
  h.instance = g.instance;
  return h;
}

RayScene::RayScene(const Scene& scene) : impl_(std::make_unique<Impl>(scene)) {
  Impl& m = *impl_;
  std::map<const models::Model*, RTCScene> by_model;
  for (const auto& o : scene.objects) {
    RTCScene child;
    const auto it = by_model.find(o.model.get());
    if (it == by_model.end()) {
      m.model_scenes.push_back(std::make_unique<embree::Scene>(m.device));
      m.model_scenes.back()->addMesh(o.model->mesh);
      m.model_scenes.back()->commit();
      child = by_model[o.model.get()] = m.model_scenes.back()->get();
    } else {
      child = it->second;
    }
    RTCGeometry instance = rtcNewGeometry(m.device.get(), RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(instance, child);
    const Eigen::Matrix<float, 3, 4> T = o.T_world_object.matrix().topRows<3>().cast<float>();
    rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, T.data());
    rtcCommitGeometry(instance);
    const unsigned id = rtcAttachGeometry(m.top.get(), instance);
    rtcReleaseGeometry(instance);
    PIPESCAN_CHECK_EQ(id, m.truth.size());
    m.truth.push_back({static_cast<unsigned>(o.model->class_id), static_cast<unsigned>(o.instance),
                       o.T_world_object.linear()});
    m.mesh_of.push_back(&o.model->mesh);
  }
  for (auto& part : sceneMeshes(scene, true)) {
    if (part.label >= 1 && part.label <= 6) continue;  // objects are instanced above
    PIPESCAN_CHECK_EQ(m.top.addMesh(part.mesh), m.truth.size());
    m.truth.push_back({part.label, part.instance, Eigen::Matrix3d::Identity()});
    m.part_meshes.push_back(std::move(part.mesh));
  }
  // The parts' meshes are in place now (their vector no longer grows).
  for (const auto& mesh : m.part_meshes) m.mesh_of.push_back(&mesh);
  m.top.commit();
}

const std::vector<const std::vector<Eigen::Vector3f>*>& RayScene::Impl::cornerNormals(
    double crease_rad) const {
  const std::lock_guard<std::mutex> lock(corner_mutex_);
  if (corner_crease_ != crease_rad) {
    corner_by_mesh_.clear();
    corner_of_.clear();
    for (const models::TriangleMesh* mesh : mesh_of) {
      auto it = corner_by_mesh_.find(mesh);
      if (it == corner_by_mesh_.end())
        it = corner_by_mesh_.emplace(mesh, models::cornerNormals(*mesh, crease_rad)).first;
      corner_of_.push_back(&it->second);
    }
    corner_crease_ = crease_rad;
  }
  return corner_of_;
}

RayScene::~RayScene() = default;

const Scene& RayScene::scene() const {
  return impl_->scene;
}

SurfaceHit RayScene::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                               double tnear, double tfar) const {
  const double scale = dir.norm();
  const Eigen::Vector3d unit = dir / scale;
  const RTCRayHit rh = embree::intersect(
      impl_->top, embree::makeRayHit(origin.cast<float>(), unit.cast<float>(),
                                     static_cast<float>(tnear * scale),
                                     static_cast<float>(std::min(tfar * scale, 1e30))));
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return {};
  embree::Hit hit;
  hit.t = rh.ray.tfar;
  hit.geom = rh.hit.geomID;
  hit.inst = rh.hit.instID[0];
  hit.ng[0] = rh.hit.Ng_x;
  hit.ng[1] = rh.hit.Ng_y;
  hit.ng[2] = rh.hit.Ng_z;
  return impl_->resolve(hit, origin, unit);
}

bool RayScene::occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tnear,
                        double tfar) const {
  RTCRayHit rh = embree::makeRayHit(origin.cast<float>(), dir.cast<float>(),
                                    static_cast<float>(tnear), static_cast<float>(tfar));
  if (!embree::traceable(origin.cast<float>(), dir.cast<float>())) return false;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcOccluded1(impl_->top.get(), &context, &rh.ray);
  return rh.ray.tfar < 0.0f;  // Embree sets tfar to -inf on an occlusion
}

}  // namespace pipescan::sim
