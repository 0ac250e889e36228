#include "pipescan/sim/scene/Render.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "Embree.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/Labels.hpp"
#include "pipescan/core/Parallel.hpp"
#include "pipescan/models/Builtin.hpp"

namespace pipescan::sim {
namespace {

struct CameraBasis {
  Eigen::Vector3d eye, forward, right, up;
  double tan_half_fov;
};

CameraBasis basis(const ViewCamera& c) {
  CameraBasis b;
  b.eye = c.eye_m;
  b.forward = (c.look_at_m - c.eye_m).normalized();
  b.right = b.forward.cross(c.up).normalized();
  b.up = b.right.cross(b.forward);
  b.tan_half_fov = std::tan(0.5 * c.fov_y_rad);
  return b;
}

}  // namespace

core::Rgb classColor(int label) {
  // Okabe-Ito-like palette: distinguishable, also for colour-blind readers.
  static const core::Rgb palette[] = {
      {230, 159, 0},    // 1 Ball-Valve
      {86, 180, 233},   // 2 Elbow
      {0, 158, 115},    // 3 R-Tee
      {240, 228, 66},   // 4 R-Socket
      {0, 114, 178},    // 5 Butterfly-Valve
      {213, 94, 0},     // 6 3-Way-Ball-Valve
      {204, 121, 167},  // 7
      {150, 150, 150},  // 8
      {120, 100, 80},   // 9
      {180, 180, 160},  // 10
  };
  if (label >= 1 && label <= 10) return palette[label - 1];
  return {128, 128, 128};
}

core::Rgb labelColor(unsigned label) {
  switch (label) {
    case core::kLabelPipe:
      return {225, 225, 220};
    case core::kLabelSupport:
      return {120, 100, 80};
    case core::kLabelFloor:
      return {170, 165, 150};
    case core::kLabelWall:
      return {150, 175, 190};
    default:
      return classColor(static_cast<int>(label));
  }
}

core::Image renderPoints(const std::vector<Eigen::Vector3f>& points,
                         const std::vector<core::Rgb>& colors, const ViewCamera& camera,
                         const RenderConfig& config, int splat_px) {
  PIPESCAN_CHECK_EQ(points.size(), colors.size());
  const CameraBasis b = basis(camera);
  const int w = config.width_px, h = config.height_px;
  const double aspect = double(w) / h;
  core::Image image(w, h, config.background);
  std::vector<float> depth(static_cast<std::size_t>(w) * h, std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d d = points[i].cast<double>() - b.eye;
    const double z = d.dot(b.forward);
    if (z <= 1e-6) continue;
    const int px =
        static_cast<int>((d.dot(b.right) / (z * b.tan_half_fov * aspect) + 1.0) * 0.5 * w);
    const int py = static_cast<int>((1.0 - d.dot(b.up) / (z * b.tan_half_fov)) * 0.5 * h);
    for (int dy = 0; dy < splat_px; ++dy)
      for (int dx = 0; dx < splat_px; ++dx) {
        const int x = px + dx, y = py + dy;
        if (x < 0 || y < 0 || x >= w || y >= h) continue;
        float& zb = depth[static_cast<std::size_t>(y) * w + x];
        if (z < zb) {
          zb = static_cast<float>(z);
          image.set(x, y, colors[i]);
        }
      }
  }
  return image;
}

core::Image render(const std::vector<RenderItem>& items, const ViewCamera& camera,
                   const RenderConfig& config) {
  PIPESCAN_CHECK_GE(config.supersample, 1);
  embree::Scene scene(embree::sharedDevice());
  std::vector<const RenderItem*> by_geometry;
  for (const auto& item : items) {
    PIPESCAN_CHECK(item.mesh != nullptr);
    if (item.mesh->triangles.empty()) continue;
    PIPESCAN_CHECK_EQ(scene.addMesh(*item.mesh), by_geometry.size());
    by_geometry.push_back(&item);
  }
  scene.commit();

  const CameraBasis b = basis(camera);
  const Eigen::Vector3d key_light = (b.up * 0.8 - b.right * 0.5 - b.forward * 0.3).normalized();
  const int w = config.width_px, h = config.height_px, s = config.supersample;
  const double aspect = double(w) / h;
  core::Image image(w, h, config.background);
  core::parallelFor(static_cast<std::size_t>(h), [&](std::size_t row) {
    embree::setFlushDenormals();
    const int y = static_cast<int>(row);
    for (int x = 0; x < w; ++x) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int sy = 0; sy < s; ++sy) {
        for (int sx = 0; sx < s; ++sx) {
          const double px = ((x + (sx + 0.5) / s) / w * 2.0 - 1.0) * b.tan_half_fov * aspect;
          const double py = (1.0 - (y + (sy + 0.5) / s) / h * 2.0) * b.tan_half_fov;
          const Eigen::Vector3d dir = (b.forward + px * b.right + py * b.up).normalized();
          RTCRayHit rh;
          float tnear = 0.0f;
          Eigen::Vector3d n;
          // Culled back faces let the ray go on through them (a few at most: the walls).
          for (int pass = 0; pass < 8; ++pass) {
            rh = embree::intersect(
                scene, embree::makeRayHit(b.eye.cast<float>(), dir.cast<float>(), tnear));
            if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) break;
            n = Eigen::Vector3d(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z).normalized();
            if (!(by_geometry[rh.hit.geomID]->cull_back_faces && n.dot(dir) > 0)) break;
            tnear = rh.ray.tfar * 1.0001f + 1e-5f;
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          }
          Eigen::Vector3d c(config.background[0], config.background[1], config.background[2]);
          if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
            if (n.dot(dir) > 0) n = -n;  // back faces shade like front faces
            const double head = std::max(0.0, -n.dot(dir));
            const double key = std::max(0.0, n.dot(key_light));
            const double shade = 0.18 + 0.55 * head + 0.35 * key;
            const core::Rgb base = by_geometry[rh.hit.geomID]->color;
            c = Eigen::Vector3d(base[0], base[1], base[2]) * std::min(shade, 1.15);
          }
          sum += c;
        }
      }
      sum /= double(s * s);
      image.set(x, y,
                {static_cast<std::uint8_t>(std::clamp(sum.x(), 0.0, 255.0)),
                 static_cast<std::uint8_t>(std::clamp(sum.y(), 0.0, 255.0)),
                 static_cast<std::uint8_t>(std::clamp(sum.z(), 0.0, 255.0))});
    }
  });
  return image;
}

void drawLegend(core::Image& image, const std::vector<LegendEntry>& entries) {
  const int line_h = 22, x0 = 10, y0 = 10;
  int width = 0;
  for (const auto& e : entries) width = std::max(width, static_cast<int>(e.text.size()) * 12);
  image.fillRect(x0, y0, width + 50, line_h * static_cast<int>(entries.size()) + 10,
                 {255, 255, 255});
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const int y = y0 + 6 + line_h * static_cast<int>(i);
    image.fillRect(x0 + 6, y, 24, 16, entries[i].color);
    image.drawText(x0 + 38, y + 1, entries[i].text, {20, 20, 20}, 2);
  }
}

ViewCamera threeQuarterView(const Eigen::Vector3d& min_m, const Eigen::Vector3d& max_m,
                            double fov_y_rad, double aspect) {
  ViewCamera c;
  c.look_at_m = 0.5 * (min_m + max_m);
  const double radius = 0.5 * (max_m - min_m).norm();
  // Distance at which the bounding sphere fits the narrower field of view.
  const double half = 0.5 * fov_y_rad * std::min(1.0, aspect);
  const double distance = radius / std::sin(half) * 0.85;
  const Eigen::Vector3d dir = Eigen::Vector3d(1.0, -1.3, 0.9).normalized();
  c.eye_m = c.look_at_m + distance * dir;
  c.fov_y_rad = fov_y_rad;
  return c;
}

core::Image renderModelPreview(const models::Model& model, const RenderConfig& config) {
  const models::Bounds bb = models::bounds(model.mesh);
  // Each port is shown as a short stub of pipe, so the connections can be checked by eye.
  std::vector<models::TriangleMesh> stubs;
  for (const auto& port : model.ports) {
    models::TriangleMesh stub = models::pipeMesh(0.03, port.pipe_diameter_m * 0.5);
    const Eigen::Quaterniond q =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), port.axis);
    stub.transform(q.toRotationMatrix(), port.position_m);
    stubs.push_back(std::move(stub));
  }
  std::vector<RenderItem> items{{&model.mesh, classColor(model.class_id)}};
  for (const auto& s : stubs) items.push_back({&s, {200, 30, 30}});
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(0.03);
  const ViewCamera camera = threeQuarterView(bb.min - margin, bb.max + margin, 0.6,
                                             double(config.width_px) / config.height_px);
  core::Image image = render(items, camera, config);
  const Eigen::Vector3d size = bb.size() * 1e3;
  image.drawText(12, 12, core::str(model.class_id, " ", model.name), {30, 30, 30}, 3);
  char dims[96];
  std::snprintf(dims, sizeof dims, "%.1f x %.1f x %.1f mm (x y z), %zu triangles", size.x(),
                size.y(), size.z(), model.mesh.triangles.size());
  image.drawText(12, 44, dims, {60, 60, 60}, 2);
  image.drawText(12, config.height_px - 28, "red: ports (pipe connections)", {200, 30, 30}, 2);
  return image;
}

}  // namespace pipescan::sim
